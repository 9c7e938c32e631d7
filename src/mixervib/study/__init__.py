"""Design studies: sweeps, Monte Carlo and robust optimisation over the half-car.

:mod:`~mixervib.study.spec` reads and checks a study file, :mod:`~mixervib.study.evaluate`
evaluates a chunk of cases with stacked arrays, :mod:`~mixervib.study.runner` runs the
chunks here or on Dask into Parquet (resumable), :mod:`~mixervib.study.optimise` finds a
robust optimum, :mod:`~mixervib.study.report` plots the results.
"""
