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


def _pardiso_solver():
    """A new PARDISO handle for a real symmetric positive definite matrix. pypardiso looks
    for MKL's library by searching the environment's folders on every handle (0.4 s each
    here, 3.5 s of a report); the first handle's library is handed to the later ones
    through the variable pypardiso reads first."""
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
