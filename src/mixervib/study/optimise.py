"""Robust optimisation of a design over a study's scatter and load cases.

The design variables replace their grids; every other grid, the load cases and the
study's samples of the distributions are the scenarios. The objective is the mean, a
quantile or the maximum of one metric over those scenarios (the same samples at every
design: common random numbers, so the objective is a deterministic function of the
design); each constraint holds for the same statistic of its metric. Solved by SLSQP
(scipy.optimize) in variables scaled to [0, 1], from the middle of the box.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mixervib.study.spec import Grid, Study, StudyError

PENALTY = 1.0e12  # the objective where a scenario is invalid or unstable


@dataclass(frozen=True)
class OptimisationResult:
    """The optimum found, its objective and its constraint margins."""

    variables: dict
    objective_metric: str
    statistic: str
    objective: float
    constraints: list
    all_cases_ok: bool
    success: bool
    message: str
    evaluations: int
    start: dict
    start_objective: float

    def to_dict(self) -> dict:
        return {"optimum": self.variables, "objective_metric": self.objective_metric,
                "statistic": self.statistic, "objective": self.objective,
                "constraints": self.constraints, "all_cases_ok": self.all_cases_ok,
                "success": self.success, "message": self.message,
                "evaluations": self.evaluations, "start": self.start,
                "start_objective": self.start_objective}


def _statistic(values: np.ndarray, how: str, q: float) -> float:
    if how == "mean":
        return float(np.mean(values))
    if how == "max":
        return float(np.max(values))
    return float(np.quantile(values, q))


def optimise(study: Study, progress: bool = False) -> OptimisationResult:
    """Minimise the study's ``[optimise]`` objective subject to its constraints."""
    from scipy.optimize import minimize

    from mixervib.study.evaluate import evaluate_cases

    opt = study.optimise
    if not opt:
        raise StudyError(f"{study.source} has no [optimise] table; accepted: objective, "
                         "statistic, variables = { name = [low, high] }")
    names = list(opt["variables"])
    lo = np.array([opt["variables"][n][0] for n in names])
    hi = np.array([opt["variables"][n][1] for n in names])
    others = tuple(g for g in study.grids if g.name not in names)
    dists = tuple(d for d in study.distributions if d.name not in names)
    stat, q = opt["statistic"], opt["quantile"]
    cache: dict[tuple, dict] = {}

    def evaluate(z):
        key = tuple(np.round(z, 14))
        if key not in cache:
            x = lo + (hi - lo) * np.clip(z, 0.0, 1.0)
            grids = tuple(Grid(n, (float(v),)) for n, v in zip(names, x, strict=True))
            s = replace(study, grids=grids + others, distributions=dists)
            cols = evaluate_cases(s, range(s.n_cases))
            ok = np.array([st == "ok" for st in cols["status"]])
            res = {"ok": bool(ok.all()), "x": x}

            def metric(name):
                v = np.array([np.nan if a is None else a for a in cols[name]], dtype=float)
                return _statistic(v[ok], stat, q) if ok.any() else np.nan

            res["objective"] = metric(opt["objective"])
            res["constraints"] = [(c, metric(c.metric)) for c in study.constraints]
            cache[key] = res
            if progress:
                import sys

                sys.stderr.write(f"\revaluation {len(cache)}: objective "
                                 f"{res['objective']:.6g}   ")
                sys.stderr.flush()
        return cache[key]

    def fun(z):
        r = evaluate(z)
        return r["objective"] if r["ok"] and np.isfinite(r["objective"]) else PENALTY

    def con(i):
        def g(z):
            c, v = evaluate(z)["constraints"][i]
            return float(c.margin(v)) if np.isfinite(v) else -PENALTY
        return g

    z0 = np.full(len(names), 0.5)
    start = evaluate(z0)
    res = minimize(fun, z0, method="SLSQP", bounds=[(0.0, 1.0)] * len(names),
                   constraints=[{"type": "ineq", "fun": con(i)}
                                for i in range(len(study.constraints))],
                   options={"maxiter": opt["maxiter"], "ftol": 1e-9, "eps": 1e-5})
    best = evaluate(res.x)
    if progress:
        import sys

        sys.stderr.write("\n")
    cons = [{"metric": c.metric, "kind": "max" if c.max is not None else "min",
             "limit": c.max if c.max is not None else c.min, "value": v,
             "margin": float(c.margin(v))} for c, v in best["constraints"]]
    feasible = all(c["margin"] >= -1e-9 * max(1.0, abs(c["limit"])) for c in cons)
    return OptimisationResult(
        {n: float(v) for n, v in zip(names, best["x"], strict=True)}, opt["objective"], stat,
        float(best["objective"]), cons, best["ok"], bool(res.success and feasible
                                                          and best["ok"]),
        str(res.message) if feasible else f"{res.message} (a constraint is not met)",
        len(cache), {n: float(v) for n, v in zip(names, start["x"], strict=True)},
        float(start["objective"]))
