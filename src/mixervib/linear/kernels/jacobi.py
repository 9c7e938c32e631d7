"""Eigenvalues of many small symmetric matrices D K D by cyclic Jacobi in lockstep.

The rotations of 32 variants at once are one vector loop. Jacobi is backward stable and,
with the relative stopping test used here, gives the small eigenvalues of a positive
definite matrix D A D (A well conditioned, D any scaling: a stiffness matrix scaled by
masses) to full relative accuracy, where LAPACK's QR route gives them only to eps times
the largest (Demmel and Veselic, SIAM J. Matrix Anal. Appl. 13, 1992). Lanes that do not
converge are reported, and :func:`mixervib.linear.batch.batched_modes` sends them to
LAPACK. The numpy twin is LAPACK (``numpy.linalg.eigvalsh``) for every lane.
"""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import inlined, njit

JACOBI_LANES = 32  # variants rotated together: one vector loop per rotation, in L1


def _load_lanes_py(K, d, v0, nb, A, scale):  # pragma: no cover - compiled
    """The lanes' D K D, each scaled to a largest entry of 1 (no overflow in the squares);
    idle lanes carry the identity, already diagonal."""
    n, L = A.shape[0], A.shape[2]
    for lane in range(L):
        if lane < nb:
            mx = 0.0
            for i in range(n):
                for j in range(n):
                    x = d[v0 + lane, i] * K[v0 + lane, i, j] * d[v0 + lane, j]
                    A[i, j, lane] = x
                    mx = max(mx, abs(x))
            scale[lane] = mx if mx > 0.0 else 1.0
        else:
            for i in range(n):
                for j in range(n):
                    A[i, j, lane] = 1.0 if i == j else 0.0
            scale[lane] = 1.0
    for i in range(n):
        for j in range(n):
            for lane in range(L):
                A[i, j, lane] /= scale[lane]


def _off_diagonal_small_py(A, tol) -> bool:  # pragma: no cover - compiled
    """Whether every |a_pq| <= tol sqrt(|a_pp a_qq|) in every lane (the relative test)."""
    n, L = A.shape[0], A.shape[2]
    worst = 0.0
    for p in range(n - 1):
        for q in range(p + 1, n):
            for lane in range(L):
                r = A[p, q, lane] * A[p, q, lane] - tol * tol * abs(A[p, p, lane]
                                                                    * A[q, q, lane])
                worst = max(worst, r)
    return worst <= 0.0


def _sweep_py(A, c, s):  # pragma: no cover - compiled
    """One cyclic sweep of Jacobi rotations over every (p, q), all lanes at once."""
    n, L = A.shape[0], A.shape[2]
    for p in range(n - 1):
        for q in range(p + 1, n):
            for lane in range(L):
                # t = tan of the angle that zeroes a_pq, the smaller root
                apq = A[p, q, lane]
                dd = A[q, q, lane] - A[p, p, lane]
                den = abs(dd) + np.sqrt(dd * dd + 4.0 * apq * apq)
                sign = 1.0 if dd >= 0.0 else -1.0
                t = 2.0 * apq * sign / den if den != 0.0 else 0.0
                cc = 1.0 / np.sqrt(1.0 + t * t)
                c[lane] = cc
                s[lane] = t * cc
                A[p, p, lane] -= t * apq
                A[q, q, lane] += t * apq
                A[p, q, lane] = 0.0
                A[q, p, lane] = 0.0
            for r in range(n):
                if r == p or r == q:
                    continue
                for lane in range(L):
                    arp = A[r, p, lane]
                    arq = A[r, q, lane]
                    x = c[lane] * arp - s[lane] * arq
                    y = s[lane] * arp + c[lane] * arq
                    A[r, p, lane] = x
                    A[p, r, lane] = x
                    A[r, q, lane] = y
                    A[q, r, lane] = y


def _store_py(A, scale, v0, nb, done, lam, converged):  # pragma: no cover - compiled
    """The diagonal, scaled back and sorted ascending, into ``lam`` for each live lane."""
    n = A.shape[0]
    for lane in range(nb):
        v = v0 + lane
        converged[v] = done
        for i in range(n):
            lam[v, i] = A[i, i, lane] * scale[lane]
        for i in range(1, n):  # insertion sort, ascending
            x = lam[v, i]
            j = i - 1
            while j >= 0 and lam[v, j] > x:
                lam[v, j + 1] = lam[v, j]
                j -= 1
            lam[v, j + 1] = x


_load_lanes, _off_diagonal_small, _sweep, _store = inlined(
    _load_lanes_py, _off_diagonal_small_py, _sweep_py, _store_py)


def _symmetric_eigvals(K, d, tol, max_sweeps, lam, converged):  # pragma: no cover
    """Ascending eigenvalues ``lam[v]`` of S = diag(d[v]) K[v] diag(d[v]) (K[v]
    symmetric), ``converged[v]`` false where ``max_sweeps`` sweeps did not bring every
    |s_pq| under tol sqrt(|s_pp s_qq|)."""
    nv, n, _ = K.shape
    L = JACOBI_LANES
    A = np.empty((n, n, L))
    c = np.empty(L)
    s = np.empty(L)
    scale = np.empty(L)
    for v0 in range(0, nv, L):
        nb = min(L, nv - v0)
        _load_lanes(K, d, v0, nb, A, scale)
        done = False
        for _ in range(max_sweeps):
            if _off_diagonal_small(A, tol):
                done = True
                break
            _sweep(A, c, s)
        _store(A, scale, v0, nb, done, lam, converged)


# contraction to FMA only: the rotations stay as written, so lanes do not differ
symmetric_eigvals_compiled = (njit(cache=True, nogil=True, error_model="numpy",
                                   fastmath={"contract"})(_symmetric_eigvals)
                              if njit is not None else None)


def symmetric_eigvals_numpy(K, d, tol, max_sweeps, lam, converged):
    """LAPACK's eigenvalues for every lane (converged everywhere)."""
    lam[:] = np.linalg.eigvalsh(K * d[:, :, None] * d[:, None, :])
    converged[:] = True
