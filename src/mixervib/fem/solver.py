"""The finite elements' sparse symmetric positive definite solver, chosen here and nowhere
else: PARDISO (Intel MKL's, through ``pypardiso``, its SPD mode on the upper triangle)
where it is installed (the ``fem`` extra on x86-64), else SuperLU (scipy). One factor a
matrix, reused by every solve with it (each step of the shift-invert Lanczos iteration,
and the static solve it preconditions: :func:`mixervib.fem.elasticity.constrained` keeps
it on the assembly), and freed when collected. MKL runs PARDISO on one thread: on two its parallel
factorisation summed in a different order from run to run (modes moved by 1e-10), and
the same model must give the same answer to the last digit.
``MIXERVIB_FE_SOLVER=superlu`` forces the fallback (the tests compare the two).
"""

from __future__ import annotations

import os

import numpy as np

try:  # PARDISO is optional: SuperLU gives the same answers, slower
    import pypardiso
except ImportError:  # pragma: no cover - where MKL has no wheel
    pypardiso = None

SOLVER = "pardiso" if pypardiso is not None and os.environ.get(
    "MIXERVIB_FE_SOLVER", "").lower() != "superlu" else "superlu"
"""The solver in use: ``pardiso`` or ``superlu``."""


def _mkl_rt_from_wheel() -> str | None:
    """The path of MKL's runtime library as the ``mkl`` wheel's own file list names it
    (10-20 ms), or None where MKL came another way."""
    from importlib import metadata

    try:
        files = metadata.files("mkl") or []
    except metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name.startswith(("libmkl_rt.so", "mkl_rt")):
            path = f.locate()
            if os.path.isfile(path):
                return os.path.normpath(str(path))
    return None


def _pardiso_solver():
    """A new PARDISO handle for a real symmetric positive definite matrix. Without the
    variable ``PYPARDISO_MKL_RT``, pypardiso looks for MKL's library by walking every
    folder of the environment on every handle (0.4-0.9 s each here, in every process);
    the path is taken from the mkl wheel's file list instead, or else from the first
    handle's search, and set in that variable, which pypardiso reads first."""
    if not os.environ.get("PYPARDISO_MKL_RT"):
        path = _mkl_rt_from_wheel()
        if path:
            os.environ["PYPARDISO_MKL_RT"] = path
    solver = pypardiso.PyPardisoSolver(mtype=2)
    path = getattr(solver.libmkl, "_name", None)
    if path and not os.environ.get("PYPARDISO_MKL_RT"):
        os.environ["PYPARDISO_MKL_RT"] = path
    return solver


class Factor:
    """A factor of the sparse SPD matrix A (N/m or its shifted form); ``solve(b)`` gives
    A^-1 b for a vector or the columns of a matrix."""

    def __init__(self, A, solver: str = SOLVER):
        from scipy import sparse

        self.solver = solver
        if solver == "pardiso":
            self._upper = sparse.triu(A, format="csr")
            self._upper.sort_indices()
            self._pardiso = _pardiso_solver()
            self._pardiso.libmkl.MKL_Set_Num_Threads(1)  # reproducible to the last digit
            self._pardiso.factorize(self._upper)
        else:
            from scipy.sparse.linalg import splu

            self._lu = splu(sparse.csc_matrix(A))

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.solver == "pardiso":
            if self._pardiso is None:
                raise ValueError("this factor was freed")
            x = self._pardiso.solve(self._upper, np.asarray(b, dtype=float))
            return x.reshape(np.shape(b))
        return self._lu.solve(np.asarray(b, dtype=float))

    def free(self) -> None:
        """Release PARDISO's memory of this factor (MKL keeps it per handle until asked,
        and pypardiso does not ask when its solver is collected: a factor of the default
        truck left about 25 MB behind, every one, measured). Called when the factor
        is collected; idempotent."""
        solver, self._pardiso = getattr(self, "_pardiso", None), None
        if solver is not None:
            solver.free_memory(everything=True)

    def __del__(self):
        try:
            self.free()
        except Exception:  # noqa: BLE001 - at interpreter exit MKL may already be unloaded
            pass
