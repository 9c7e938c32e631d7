"""The frequency response of a mechanical model by its second-order solve, 32 frequencies
in lockstep.

(K + s C + s^2 M) X = F0 + s F1 at each s = j w by Givens QR (no pivoting, so every
frequency takes the same steps and each rotation is one vector loop; a unitary
factorisation is backward stable with no growth factor), skipping the rotations that meet
structural zeros, and the outputs formed from the sparse output maps in the same pass.
The numpy twin solves the same complex systems with LAPACK (``numpy.linalg.solve``) and
forms the same outputs; both flag an exactly singular matrix (an undamped pole on the
grid) in ``singular_at``.
"""

from __future__ import annotations

import functools

import numpy as np

from mixervib.linear.kernels._numba import inlined, njit

FRF_LANES = 32  # frequencies solved together: each rotation is one vector loop


def givens_pattern(pattern: np.ndarray) -> np.ndarray:
    """The (column, row) pairs of the Givens QR sequence of a matrix whose structural
    nonzeros are ``pattern`` (n, n) that meet a nonzero (fill-in included); the others
    are identities and are skipped. Shape (n_rotations, 2), int64, read-only (one array
    per pattern, kept: a model's every frequency response asks for the same one)."""
    nz = np.array(pattern, dtype=bool)
    return _pattern(nz.shape[0], nz.tobytes())


@functools.lru_cache(maxsize=64)
def _pattern(n: int, bits: bytes) -> np.ndarray:
    nz = np.frombuffer(bits, dtype=bool).reshape(n, n).copy()
    pairs = []
    for c in range(n):
        for r in range(c + 1, n):
            if nz[r, c]:
                pairs.append((c, r))
                nz[c, c:] |= nz[r, c:]
                nz[r, c:] |= nz[c, c:]
                nz[r, c] = False
    out = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    out.flags.writeable = False
    return out


def _rotate_rows_py(Ar, Ai, c, r, j0, j1, cg, sr, si):  # pragma: no cover - compiled
    """Rows c and r of the complex lanes (Ar + j Ai)[:, j0:j1, :] times the rotation
    [[cg, s], [-conj(s), cg]] (s = sr + j si per lane)."""
    for j in range(j0, j1):
        for lane in range(Ar.shape[2]):
            xr = Ar[c, j, lane]
            xi = Ai[c, j, lane]
            yr = Ar[r, j, lane]
            yi = Ai[r, j, lane]
            Ar[c, j, lane] = cg[lane] * xr + sr[lane] * yr - si[lane] * yi
            Ai[c, j, lane] = cg[lane] * xi + sr[lane] * yi + si[lane] * yr
            Ar[r, j, lane] = cg[lane] * yr - sr[lane] * xr - si[lane] * xi
            Ai[r, j, lane] = cg[lane] * yi - sr[lane] * xi + si[lane] * xr


_rotate_rows = (njit(cache=True, nogil=True, fastmath={"contract"}, inline="always")(
    _rotate_rows_py) if njit is not None else None)


def _load_py(K, C, M, F0, F1, w, k0, nb, wl, Zr, Zi, Xr, Xi):  # pragma: no cover
    """The lanes' matrices K - w^2 M + j w C and right-hand sides F0 + j w F1 (the last
    frequency repeated in the idle lanes)."""
    n, b, L = K.shape[0], F0.shape[1], wl.shape[0]
    for lane in range(L):
        wl[lane] = w[k0 + min(lane, nb - 1)]
    for i in range(n):
        for j in range(n):
            for lane in range(L):
                Zr[i, j, lane] = K[i, j] - wl[lane] * wl[lane] * M[i, j]
                Zi[i, j, lane] = wl[lane] * C[i, j]
        for j in range(b):
            for lane in range(L):
                Xr[i, j, lane] = F0[i, j]
                Xi[i, j, lane] = wl[lane] * F1[i, j]


def _triangularise_py(Zr, Zi, Xr, Xi, pairs, cg, sr, si):  # pragma: no cover - compiled
    """Givens QR of the lanes: the rotations ``pairs`` (column, row), applied to the
    right-hand sides too."""
    n, b, L = Zr.shape[0], Xr.shape[1], Zr.shape[2]
    for e in range(pairs.shape[0]):
        c = pairs[e, 0]
        r = pairs[e, 1]
        for lane in range(L):
            ar = Zr[c, c, lane]
            ai = Zi[c, c, lane]
            br = Zr[r, c, lane]
            bi = Zi[r, c, lane]
            na = np.sqrt(ar * ar + ai * ai)
            rho = np.sqrt(ar * ar + ai * ai + br * br + bi * bi)
            inv_na = 1.0 / na if na > 0.0 else 0.0
            ur = ar * inv_na if na > 0.0 else 1.0
            ui = ai * inv_na
            inv_rho = 1.0 / rho if rho > 0.0 else 0.0
            cg[lane] = na * inv_rho if rho > 0.0 else 1.0
            # s = u conj(b) / rho
            sr[lane] = (ur * br + ui * bi) * inv_rho
            si[lane] = (ui * br - ur * bi) * inv_rho
            Zr[c, c, lane] = ur * rho
            Zi[c, c, lane] = ui * rho
            Zr[r, c, lane] = 0.0
            Zi[r, c, lane] = 0.0
        _rotate_rows(Zr, Zi, c, r, c + 1, n, cg, sr, si)
        _rotate_rows(Xr, Xi, c, r, 0, b, cg, sr, si)


def _back_substitute_py(Zr, Zi, Xr, Xi, cg, sr, singular_at, k0, nb):  # pragma: no cover
    """X = R^-1 (Q^H F) in place; ``singular_at`` set where R has an exact zero pivot."""
    n, b, L = Zr.shape[0], Xr.shape[1], Zr.shape[2]
    for c in range(n - 1, -1, -1):
        for r in range(c + 1, n):
            for j in range(b):
                for lane in range(L):
                    zr = Zr[c, r, lane]
                    zi = Zi[c, r, lane]
                    Xr[c, j, lane] -= zr * Xr[r, j, lane] - zi * Xi[r, j, lane]
                    Xi[c, j, lane] -= zr * Xi[r, j, lane] + zi * Xr[r, j, lane]
        for lane in range(L):  # 1 / R_cc
            dr = Zr[c, c, lane]
            di = Zi[c, c, lane]
            den = dr * dr + di * di
            if den == 0.0 and lane < nb:
                singular_at[k0 + lane] = True
            cg[lane] = dr / den
            sr[lane] = -di / den
        for j in range(b):
            for lane in range(L):
                xr = Xr[c, j, lane]
                xi = Xi[c, j, lane]
                Xr[c, j, lane] = xr * cg[lane] - xi * sr[lane]
                Xi[c, j, lane] = xr * sr[lane] + xi * cg[lane]


def _outputs_py(Xr, Xi, wl, nz_out, nz_row, nz_order, nz_coef, ar, ai, fr, fi, H, k0,
                nb):  # pragma: no cover - compiled
    """The outputs sum coef s^order X[row] over the output maps' nonzeros, into H. The
    sums' real and imaginary parts in arrays of their own (``ar``, ``ai``: outputs,
    inputs, lanes) and each row taken as a slice before its lane loop: the compiler then
    vectorises the lanes (twice as fast as one array of both parts indexed in the loop)."""
    n_out, b, L = H.shape[0], Xr.shape[1], wl.shape[0]
    ar[:] = 0.0
    ai[:] = 0.0
    for lane in range(L):  # s^0, s^1 = j w, s^2 = -w^2
        fr[1, lane] = 0.0
        fi[1, lane] = wl[lane]
        fr[2, lane] = -wl[lane] * wl[lane]
    for e in range(nz_out.shape[0]):
        o = nz_out[e]
        d = nz_row[e]
        cf = nz_coef[e]
        f_r = fr[nz_order[e]]
        f_i = fi[nz_order[e]]
        for j in range(b):
            x_r = Xr[d, j]
            x_i = Xi[d, j]
            a_r = ar[o, j]
            a_i = ai[o, j]
            for lane in range(L):
                a_r[lane] += cf * (f_r[lane] * x_r[lane] - f_i[lane] * x_i[lane])
                a_i[lane] += cf * (f_r[lane] * x_i[lane] + f_i[lane] * x_r[lane])
    for o in range(n_out):
        for j in range(b):
            h = H[o, j]
            a_r = ar[o, j]
            a_i = ai[o, j]
            for lane in range(nb):
                h[k0 + lane, 0] = a_r[lane]
                h[k0 + lane, 1] = a_i[lane]


_load, _triangularise, _back_substitute, _outputs = inlined(
    _load_py, _triangularise_py, _back_substitute_py, _outputs_py)


def _second_order_frf(K, C, M, F0, F1, pairs, nz_out, nz_row, nz_order, nz_coef, w, H,
                      singular_at):  # pragma: no cover - compiled
    """H[o, j, k] (a float (..., 2) view of complex) = sum over the nonzeros of the
    output maps of coef * s^order * X[row, j] at s = j w[k], X solving
    (K + s C + s^2 M) X = F0 + s F1, with X's rows n .. n + b the identity (the direct
    input terms); ``singular_at[k]`` set where the matrix is singular. ``pairs`` are the
    Givens rotations (column, row) that meet a structural nonzero."""
    n = K.shape[0]
    b = F0.shape[1]
    L = FRF_LANES
    Zr = np.empty((n, n, L))
    Zi = np.empty((n, n, L))
    Xr = np.zeros((n + b, b, L))
    Xi = np.zeros((n + b, b, L))
    wl = np.empty(L)
    cg = np.empty(L)
    sr = np.empty(L)
    si = np.empty(L)
    ar = np.empty((H.shape[0], b, L))
    ai = np.empty((H.shape[0], b, L))
    fr = np.zeros((3, L))
    fi = np.zeros((3, L))
    for lane in range(L):
        fr[0, lane] = 1.0
    for j in range(b):
        for lane in range(L):
            Xr[n + j, j, lane] = 1.0
    for k0 in range(0, w.shape[0], L):
        nb = min(L, w.shape[0] - k0)
        _load(K, C, M, F0, F1, w, k0, nb, wl, Zr, Zi, Xr, Xi)
        _triangularise(Zr, Zi, Xr, Xi, pairs, cg, sr, si)
        _back_substitute(Zr, Zi, Xr, Xi, cg, sr, singular_at, k0, nb)
        _outputs(Xr, Xi, wl, nz_out, nz_row, nz_order, nz_coef, ar, ai, fr, fi, H, k0, nb)


# an exact zero on R's diagonal (an undamped pole on the grid) is flagged for the caller
# to report; contraction to FMA only, so every lane computes the same expression
second_order_frf_compiled = (njit(cache=True, nogil=True, error_model="numpy",
                                  fastmath={"contract"})(_second_order_frf)
                             if njit is not None else None)


def second_order_frf_numpy(K, C, M, F0, F1, pairs, nz_out, nz_row, nz_order, nz_coef, w, H,
                           singular_at):
    """The same responses by one LAPACK solve per frequency (``pairs`` is not needed)."""
    n, b = K.shape[0], F0.shape[1]
    s = 1j * w
    Z = K[None] + s[:, None, None] * C[None] + (s * s)[:, None, None] * M[None]
    rhs = F0[None] + s[:, None, None] * F1[None]
    det_zero = np.linalg.cond(Z) > 1.0 / np.finfo(float).eps
    singular_at |= det_zero
    Z[det_zero] = np.eye(n)  # a placeholder: the caller reports these frequencies
    X = np.concatenate([np.linalg.solve(Z, rhs),
                        np.broadcast_to(np.eye(b), (w.size, b, b))], axis=1)  # (nw, n+b, b)
    powers = np.stack([np.ones_like(s), s, s * s])  # (3, nw)
    out = np.zeros((H.shape[0], b, w.size), dtype=complex)
    for o, d, order, cf in zip(nz_out, nz_row, nz_order, nz_coef, strict=True):
        out[o] += cf * powers[order][None, :] * X[:, d, :].T
    H[..., 0], H[..., 1] = out.real, out.imag
