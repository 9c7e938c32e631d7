"""Many variants at once: stacked matrices, modes and frequency responses.

The symbolic assembly (the same components that give the numbers and the printed
equations) is evaluated with arrays of parameter values, so thousands of variants are
assembled without a Python loop per variant; eigenproblems and residue sums then run on
stacked arrays.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from mixervib.errors import AnalysisInputError
from mixervib.linear import kernels
from mixervib.linear.engine import first_order, mass_reduced
from mixervib.linear.modal import energy_fractions, generalized_eigh
from mixervib.linear.residues import Residues

JACOBI_TOL = np.finfo(float).eps  # |s_pq| <= eps sqrt(|s_pp s_qq|): relative accuracy
JACOBI_MAX_SWEEPS = 30  # 6 x 6 half-car matrices converge in 5 or 6
JACOBI_MAX_N = 10
"""Above this size the stacked LAPACK solver (``numpy.linalg.eigvalsh``) is faster than
the Jacobi kernel (measured: 1.5 against 3.0 us a matrix at 6 x 6, even at 10 x 10, 37.6
against 17.5 us at 17 x 17, one core)."""


def stacked_matrices(car, values: Mapping[str, np.ndarray], n: int | None = None
                     ) -> dict[str, np.ndarray]:
    """M, C, K, F0, F1 and the output maps of ``car``'s model for every variant.

    ``values`` maps parameter names to arrays (one entry per variant); the others keep
    ``car``'s values; ``n``, the number of variants, is needed only when ``values`` is
    empty. The vehicle turns them into its model's coefficients (``car.coefficient_env``:
    the half-car's parameters as they are, a vehicle file's through its load case and
    lever arms). Returns arrays of shape (n_variants, rows, cols).
    """
    sym = car.symbolic_model()
    sizes = {np.asarray(v).shape for v in values.values()} | ({(n,)} if n is not None else set())
    if len(sizes) != 1 or len(next(iter(sizes))) != 1:
        raise AnalysisInputError("variant values must be 1-D arrays of one common length")
    (nv,) = next(iter(sizes))
    env = car.coefficient_env(values, nv)

    def stack(mat):
        rows = len(mat)
        cols = len(mat[0]) if rows else 0
        out = np.zeros((nv, rows, cols))
        for i in range(rows):
            for j in range(cols):
                if not mat[i][j].is_zero():
                    out[:, i, j] = mat[i][j].evaluate(env)
        return out

    return {name: stack(getattr(sym, name)) for name in ("M", "C", "K", "F0", "F1", "Yq",
                                                          "Yv", "Ya", "Y0", "Y1")}


def batched_modes(M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Undamped natural frequencies (rad/s) of stacked (nv, n, n) M and K, ascending.

    Solves the symmetric eigenproblem of M^-1/2 K M^-1/2 for all variants in one call
    (diagonal M) or through a stacked Cholesky factor (general M). A variant with a
    non-finite entry gets NaN frequencies; the others are unaffected.
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    if M.shape != K.shape or M.ndim != 3:
        raise AnalysisInputError("M and K must be stacks of equal square matrices")
    m_diag = np.einsum("vii->vi", M)
    if np.abs(M).sum() == np.abs(m_diag).sum():  # diagonal M (the half-car's)
        S, d = K, 1.0 / np.sqrt(m_diag)  # the kernel scales K by d on the fly
    else:
        S, d = mass_reduced(K, M)[0], np.ones(m_diag.shape)
    lam = _symmetric_eigvals(S, d)
    return np.sqrt(np.clip(lam, 0.0, None))


def batched_mode_energy(M: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undamped natural frequencies (rad/s, ascending, (nv, n)) and the kinetic-energy
    fraction of each DOF in each of those modes ((nv, n_dofs, n_modes)) of stacked M and K:
    the single model's :func:`~mixervib.linear.modal.generalized_eigh` and
    :func:`~mixervib.linear.modal.energy_fractions` on the stack (the shapes are needed to
    know which mode is whose, where :func:`batched_modes` gives the frequencies alone)."""
    lam, phi = generalized_eigh(np.asarray(K, dtype=float), np.asarray(M, dtype=float))
    return np.sqrt(np.clip(lam, 0.0, None)), energy_fractions(phi, M)


def _symmetric_eigvals(K: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Ascending eigenvalues of diag(d) K diag(d) for each variant: the Jacobi kernel
    (compiled, or its numpy twin) up to :data:`JACOBI_MAX_N` DOFs, stacked LAPACK
    (``numpy.linalg.eigvalsh``) above it and for the variants Jacobi does not converge
    on; NaN for a variant with a non-finite entry."""

    K = np.ascontiguousarray(K, dtype=float)
    d = np.ascontiguousarray(d, dtype=float)
    finite = np.isfinite(K).all(axis=(1, 2)) & np.isfinite(d).all(axis=1)
    lam = np.full(d.shape, np.nan)  # a variant with a non-finite entry has no spectrum
    converged = np.ones(d.shape[0], dtype=np.bool_)
    if d.shape[1] > JACOBI_MAX_N:
        converged[:] = False  # all by LAPACK, below
    elif finite.all():
        kernels.symmetric_eigvals(K, d, JACOBI_TOL, JACOBI_MAX_SWEEPS, lam, converged)
    elif finite.any():
        part, conv = np.empty((int(finite.sum()), d.shape[1])), np.empty(int(finite.sum()),
                                                                         np.bool_)
        kernels.symmetric_eigvals(K[finite], d[finite], JACOBI_TOL, JACOBI_MAX_SWEEPS, part,
                                  conv)
        lam[finite], converged[finite] = part, conv
    redo = finite & ~converged
    if redo.any():
        Kr, dr = K[redo], d[redo]
        lam[redo] = np.linalg.eigvalsh(Kr * dr[:, :, None] * dr[:, None, :])
    return lam


def state_matrices(mats: dict[str, np.ndarray], inputs: Sequence[int], output_row: np.ndarray):
    """A, B, C, D of stacked mechanical models, for the outputs ``output_row`` (indices
    into the model's outputs) and the ``inputs`` (indices).

    The inputs' derivative (tyre dampers, F1) enters B and D as in the single model; an
    output that would read the input's derivative itself (D_dot, such as an axle's
    acceleration or a damped tyre's force) has no place in (A, B, C, D) and is refused.
    """
    fo = first_order(mats["M"], mats["C"], mats["K"], mats["F0"][:, :, inputs],
                     F1=mats["F1"][:, :, inputs], Yq=mats["Yq"][:, output_row],
                     Yv=mats["Yv"][:, output_row], Ya=mats["Ya"][:, output_row],
                     Y0=mats["Y0"][:, output_row][:, :, inputs],
                     Y1=mats["Y1"][:, output_row][:, :, inputs])
    if np.any(fo.D_dot):
        raise AnalysisInputError("an output reads the road's velocity directly (D_dot); the "
                                 "batched state form takes outputs without it")
    return fo.A, fo.B, fo.C, fo.D


def batched_frf(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                omega_rad_s) -> np.ndarray:
    """H[v, output, input, frequency] of stacked systems, in residue form.

    One stacked eigen-decomposition; each variant's response is C V diag(1/(jw - l))
    V^-1 B + D, with the residue form's guard (:class:`~mixervib.linear.residues.Residues`:
    frequencies where the sum may lose digits are solved directly).
    """
    return Residues.of(A, B, C, D).response(np.asarray(omega_rad_s, dtype=float))
