"""Is a closed loop stable? The eigenvalues against their own rounding error.

At a huge gain a pole the theory puts on the imaginary axis (or at the origin) comes out
of the eigensolver a rounding error away from it; :func:`stability` calls the loop stable
when every real part is negative or within its Wilkinson bound, and says which it was.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from mixervib.control.rootlocus import ORIGIN_TOL


def _bound(A: np.ndarray, kappa: np.ndarray) -> np.ndarray:
    """Wilkinson's first-order bound n eps ||A||_F kappa_i (kappa capped at 1e12)."""
    norm = np.linalg.norm(A, axis=(-2, -1))[..., None]
    return A.shape[-1] * np.finfo(float).eps * norm * np.minimum(kappa, 1e12)


def eigen_rounding(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` and a bound on each one's rounding error (1/s):
    n eps ||A||_F kappa_i, kappa_i = 1 / |y_i^H x_i| the eigenvalue's condition number
    (unit left and right vectors; Wilkinson's first-order bound)."""
    ev, vl, vr = linalg.eig(A, left=True, right=True)
    dot = np.abs(np.sum(vl.conj() * vr, axis=0))
    norms = np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0)
    kappa = np.where(dot > 0, norms / np.maximum(dot, 1e-300), np.inf)
    return ev, _bound(A, kappa)


def _uncontrollable(A: np.ndarray, B: np.ndarray, lam: complex, scale: float) -> bool:
    """PBH: no input moves the mode of ``lam`` (rank [lam I - A, B] < n)."""
    n = A.shape[0]
    pbh = np.hstack([lam * np.eye(n) - A, B])
    return bool(np.linalg.matrix_rank(pbh, tol=1e-8 * scale) < n)


def stability(A: np.ndarray, B: np.ndarray) -> dict:
    """Asymptotic stability of x' = A x + B u, allowing uncontrollable poles at the origin,
    decided against each eigenvalue's rounding bound (:func:`eigen_rounding`).

    The pure integrator of IFF leaves a pole at s = 0 whose state (xi - m_P x_P') no
    input can move: it is the integrator's drift, not a vibration. Such a pole is
    reported, not counted as unstable. Any other pole whose real part exceeds its
    rounding bound is unstable. A pole whose real part is within its bound of zero cannot
    be told from the imaginary axis in double precision: the loop is then reported
    stable with ``within_rounding`` set and the bound given (at a huge IFF gain the seat's
    slow pole, -k/g, sinks below the rounding of a spectrum that reaches -g).
    """
    ev, bound = eigen_rounding(A)
    origin = np.abs(ev) <= np.maximum(ORIGIN_TOL, bound)
    scale = max(1.0, float(np.abs(ev).max()))
    harmless = np.zeros(ev.size, dtype=bool)
    for k in np.flatnonzero(origin):
        harmless[k] = _uncontrollable(A, B, ev[k], scale)
    rest = ~harmless
    re, b = ev[rest].real, bound[rest]
    max_re = float(re.max()) if re.size else -np.inf
    worst = int(np.argmax(re)) if re.size else None
    unstable = bool(np.any(re > b))
    # a pole taken for the origin only by its rounding bound, or one on the axis within it
    within = bool(np.any(np.abs(re) <= b) or np.any(origin & (np.abs(ev) > ORIGIN_TOL)))
    if within:
        near = np.flatnonzero(origin & (np.abs(ev) > ORIGIN_TOL))
        worst_bound = float(bound[near].max()) if near.size else None
    rb = None if worst is None else float(b[worst])
    if within and worst_bound is not None:
        rb = worst_bound if rb is None else max(rb, worst_bound)
    return {"stable": not unstable, "max_real_part": max_re,
            "rounding_bound": rb,
            "within_rounding": within and not unstable,
            "origin_poles": int(origin.sum()),
            "uncontrollable_origin_poles": int(harmless.sum())}


def stable_stack(A: np.ndarray, B: np.ndarray, ev: np.ndarray, V: np.ndarray,
                 Vinv: np.ndarray) -> np.ndarray:
    """``stability(A[v], B[v])["stable"]`` for every system of a stack, from its known
    eigen-decomposition A = V diag(ev) V^-1 (the residue form's, no second one): the same
    rounding bounds, each left eigenvector being the row of V^-1 (y_i^H x_i = 1, so
    kappa_i = ||V^-1 row i|| ||V column i||), and the same PBH test of the poles at the
    origin; a system with a non-finite pole is not stable. Equal verdicts to
    :func:`stability` case by case (tested)."""
    kappa = np.linalg.norm(Vinv, axis=-1) * np.linalg.norm(V, axis=-2)
    bound = _bound(A, kappa)
    origin = np.abs(ev) <= np.maximum(ORIGIN_TOL, bound)
    scale = np.maximum(1.0, np.abs(ev).max(axis=-1))
    harmless = np.zeros(ev.shape, dtype=bool)
    for v, k in zip(*np.nonzero(origin), strict=True):
        harmless[v, k] = _uncontrollable(A[v], B[v], ev[v, k], scale[v])
    return ~np.any(~harmless & (ev.real > bound), axis=-1) & np.isfinite(ev).all(axis=-1)


__all__ = ["eigen_rounding", "stability", "stable_stack"]
