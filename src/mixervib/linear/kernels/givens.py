"""The frequency response of a mechanical model by its second-order solve, 32 frequencies
in lockstep.

(K + s C + s^2 M) X = F0 + s F1 at each s = j w by Givens QR (no pivoting, so every
frequency takes the same steps and each rotation is one vector loop; a unitary
factorisation is backward stable with no growth factor), the unknowns in an order of
little fill-in, each rotation taking only the columns where its rows have a structural
nonzero (the plan: :mod:`~mixervib.linear.kernels.frf_plan`), and the outputs formed
from the sparse output maps in the same pass. A large result allocated by
:func:`frf_result` (on a cache line) is written by non-temporal stores, in whole lines
(:data:`STREAM_BYTES`).
The numpy twin solves the same complex systems with LAPACK (``numpy.linalg.solve``) and
forms the same outputs; both flag an exactly singular matrix (an undamped pole on the
grid) in ``singular_at``.
"""

from __future__ import annotations

import threading

import numpy as np

from mixervib.linear.kernels._numba import (
    address,
    claim,
    inlined,
    njit,
    store_fence,
    stream_complex,
)
from mixervib.linear.kernels.lanes import rotate4, scale4, submul4

FRF_LANES = 32  # frequencies solved together: each rotation is one vector loop
assert FRF_LANES % 4 == 0  # the lanes are taken four at a time (kernels.lanes)
STREAM_BYTES = 2 ** 21
"""The size of H from which it is streamed to memory (non-temporal stores), not written
through the cache, which reads each line before writing it. The kernel on one
thread against cached stores, alternating, on this 2-core VM (1 MB of L2 in all): 12.5 MB
(the 8x4's 49 x 8 x 2,000) 0.80x the time, 25 MB (the 3-D) 0.68x, 4.5 MB (the half-car)
0.9-1.0x, 0.16-1.6 MB 1.00-1.02x (and a small H stays in the cache for its reader). Only
a 64-byte aligned H streams: a line written in part costs more than a cached store."""
FRF_ALIGN = 64  # bytes: a cache line
_TWIN_CLAIM = threading.Lock()


def frf_result(shape: tuple[int, int, int]) -> np.ndarray:
    """An uninitialised complex H of ``shape`` (outputs, inputs, frequencies), its first
    element on a 64-byte line. Where four divides the number of frequencies, every row
    then starts a line too, and so does each block of 32 frequencies (512 bytes): the
    kernel's streamed stores write whole lines. Any other H is written through the
    cache."""
    nbytes = int(np.prod(shape)) * 16
    raw = np.empty(nbytes + FRF_ALIGN, dtype=np.uint8)
    skip = -raw.ctypes.data % FRF_ALIGN
    return raw[skip:skip + nbytes].view(np.complex128).reshape(shape)


def _rotate_rows_py(Ar, Ai, c, r, cols, q0, q1, cg, sr, si):  # pragma: no cover - compiled
    """Rows c and r of the complex lanes (Ar + j Ai)[:, cols[q0:q1], :] times the
    rotation [[cg, s], [-conj(s), cg]] (s = sr + j si per lane)."""
    for q in range(q0, q1):
        for lane in range(0, Ar.shape[2], 4):
            rotate4(Ar, Ai, c, r, cols[q], lane, cg, sr, si)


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


def _triangularise_py(Zr, Zi, Xr, Xi, plan, cg, sr, si):  # pragma: no cover - compiled
    """Givens QR of the lanes: the rotations of the plan (:func:`givens_plan`), applied
    to the right-hand sides too, each to the columns it meets."""
    L = Zr.shape[2]
    rot_c, rot_r, z_start, z_cols, x_start, x_cols = plan[0], plan[1], plan[2], plan[3], \
        plan[4], plan[5]
    for e in range(rot_c.shape[0]):
        c = rot_c[e]
        r = rot_r[e]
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
        _rotate_rows(Zr, Zi, c, r, z_cols, z_start[e], z_start[e + 1], cg, sr, si)
        _rotate_rows(Xr, Xi, c, r, x_cols, x_start[e], x_start[e + 1], cg, sr, si)


def _back_substitute_py(Zr, Zi, Xr, Xi, plan, cg, sr, singular_at, k0,
                        nb):  # pragma: no cover - compiled
    """X = R^-1 (Q^H F) in place, over R's nonzeros (the plan's ``r_start``,
    ``r_cols``); ``singular_at`` set where R has an exact zero pivot."""
    n, b, L = Zr.shape[0], Xr.shape[1], Zr.shape[2]
    r_start, r_cols = plan[6], plan[7]
    for c in range(n - 1, -1, -1):
        for q in range(r_start[c], r_start[c + 1]):
            r = r_cols[q]
            for j in range(b):
                for lane in range(0, L, 4):
                    submul4(Xr, Xi, c, r, j, Zr, Zi, lane)  # X[c, j] -= R[c, r] X[r, j]
        for lane in range(L):  # 1 / R_cc
            dr = Zr[c, c, lane]
            di = Zi[c, c, lane]
            den = dr * dr + di * di
            if den == 0.0 and lane < nb:
                singular_at[k0 + lane] = True
            cg[lane] = dr / den
            sr[lane] = -di / den
        for j in range(b):
            for lane in range(0, L, 4):
                scale4(Xr, Xi, c, j, cg, sr, lane)  # X[c, j] /= R[c, c]


def _outputs_py(Xf_r, Xf_i, wl, nz_start, nz_row, nz_order, nz_coef, f1, f2, ar, ai, H,
                k0, nb, stream):  # pragma: no cover - compiled
    """The outputs sum coef s^order X[row] over the output maps' nonzeros (output o's
    are ``nz_start[o]`` to ``nz_start[o + 1]``), into H[:, :, k0:k0 + nb].

    X's rows are read flat (``Xf_r``, ``Xf_i``: rows, inputs x lanes). An output of one
    nonzero (a DOF's displacement, velocity or acceleration: 32 of the 8x4's 49) is
    written straight from its row; any other is summed in a buffer of the same shape
    (``ar``, ``ai``: 2 KB each for eight inputs, so they stay in L1), each nonzero one
    loop over every input and lane, then written. The powers of s = j w are real factors
    per lane (``f1`` = w, ``f2`` = -w^2, repeated for each input): s X = j w X takes its
    real part from X's imaginary one. Where ``stream`` (the caller's test, see
    :data:`STREAM_BYTES`) and the block is whole, H is written by streamed stores: on the
    8x4 the writing of H (12.5 MB) through the cache took as long as the solve and the
    sums together, bound by the memory (each line read before it is written), not the
    core."""
    n_out, b, L = H.shape[0], H.shape[1], wl.shape[0]
    whole = stream and nb == L
    for j in range(b):
        for lane in range(L):
            f1[j * L + lane] = wl[lane]
            f2[j * L + lane] = -wl[lane] * wl[lane]
    for o in range(n_out):
        e0, e1 = nz_start[o], nz_start[o + 1]
        if e1 - e0 == 1:  # one nonzero: written straight from X's row
            _scaled(H, o, k0, nb, L, Xf_r[nz_row[e0]], Xf_i[nz_row[e0]], f1, f2,
                    nz_coef[e0], nz_order[e0], whole)
            continue
        ar[:] = 0.0
        ai[:] = 0.0
        for e in range(e0, e1):
            _accumulate(ar, ai, Xf_r[nz_row[e]], Xf_i[nz_row[e]], f1, f2, nz_coef[e],
                        nz_order[e])
        for j in range(b):  # sliced first: the indices below are then known >= 0
            h = H[o, j, k0:k0 + nb]
            a_r = ar[j * L:j * L + nb]
            a_i = ai[j * L:j * L + nb]
            for lane in range(nb):
                _store(h, lane, a_r[lane], a_i[lane], whole)


def _accumulate_py(ar, ai, x_r, x_i, f1, f2, cf, p):  # pragma: no cover - compiled
    """(ar + j ai) += cf s^p (x_r + j x_i), elementwise (``f1`` = w, ``f2`` = -w^2)."""
    n = ar.shape[0]
    if p == 0:
        for m in range(n):
            ar[m] += cf * x_r[m]
        for m in range(n):
            ai[m] += cf * x_i[m]
    elif p == 1:
        for m in range(n):
            ar[m] -= cf * f1[m] * x_i[m]
        for m in range(n):
            ai[m] += cf * f1[m] * x_r[m]
    else:
        for m in range(n):
            ar[m] += cf * f2[m] * x_r[m]
        for m in range(n):
            ai[m] += cf * f2[m] * x_i[m]


def _scaled_py(H, o, k0, nb, L, x_r, x_i, f1, f2, cf, p, whole):  # pragma: no cover
    """H[o, j, k0:k0 + nb] = cf s^p (x_r + j x_i)[j L:j L + nb] for every input j: the
    value the sums give for one nonzero (cf x rounded once either way)."""
    for j in range(H.shape[1]):
        h = H[o, j, k0:k0 + nb]
        a = j * L
        if p == 0:
            for lane in range(nb):
                _store(h, lane, cf * x_r[a + lane], cf * x_i[a + lane], whole)
        elif p == 1:
            for lane in range(nb):
                g = cf * f1[a + lane]
                _store(h, lane, -(g * x_i[a + lane]), g * x_r[a + lane], whole)
        else:
            for lane in range(nb):
                g = cf * f2[a + lane]
                _store(h, lane, g * x_r[a + lane], g * x_i[a + lane], whole)


def _store_py(h, lane, re, im, stream):  # pragma: no cover - compiled
    """h[lane] = re + j im, streamed to memory where ``stream``."""
    if stream:
        stream_complex(h, lane, re, im)
    else:
        h[lane] = complex(re, im)


_store, _accumulate, _scaled = inlined(_store_py, _accumulate_py, _scaled_py)


_load, _triangularise, _back_substitute, _outputs = inlined(
    _load_py, _triangularise_py, _back_substitute_py, _outputs_py)


def _second_order_frf(K, C, M, F0, F1, plan, nz_start, nz_row, nz_order, nz_coef, w, H,
                      singular_at, claimed):  # pragma: no cover - compiled
    """H[o, j, k] (complex) = sum over output o's nonzeros of
    the output maps (``nz_start[o]`` to ``nz_start[o + 1]`` of the table ``nz_row``,
    ``nz_order``, ``nz_coef``) of coef * s^order * X[row, j] at s = j w[k], X solving
    (K + s C + s^2 M) X = F0 + s F1, with X's rows n .. n + b the identity (the direct
    input terms); ``singular_at[k]`` set where the matrix is singular. ``plan`` is the
    Givens QR's (:func:`givens_plan` of the matrices' and F0, F1's patterns). H from
    :func:`frf_result` is written by streamed stores where it is large; any other H
    through the cache, with the same values.

    The blocks of 32 frequencies are claimed one at a time from ``claimed`` (int64, one
    element, 0 at first): threads that run this on the same arrays and counter share
    the grid out among themselves as they go."""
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
    Xf_r = Xr.reshape(n + b, b * L)  # the same memory, read flat by the outputs
    Xf_i = Xi.reshape(n + b, b * L)
    f1 = np.empty(b * L)
    f2 = np.empty(b * L)
    ar = np.empty(b * L)
    ai = np.empty(b * L)
    for j in range(b):
        for lane in range(L):
            Xr[n + j, j, lane] = 1.0
    # streamed where H is large and every 32-frequency block of it starts a cache line
    stream = H.size * 16 >= STREAM_BYTES and H.strides[2] == 16 and (
        address(H) | H.strides[0] | H.strides[1]) % FRF_ALIGN == 0
    while True:
        k0 = claim(claimed) * L
        if k0 >= w.shape[0]:
            break
        nb = min(L, w.shape[0] - k0)
        _load(K, C, M, F0, F1, w, k0, nb, wl, Zr, Zi, Xr, Xi)
        _triangularise(Zr, Zi, Xr, Xi, plan, cg, sr, si)
        _back_substitute(Zr, Zi, Xr, Xi, plan, cg, sr, singular_at, k0, nb)
        _outputs(Xf_r, Xf_i, wl, nz_start, nz_row, nz_order, nz_coef, f1, f2, ar, ai, H, k0,
                 nb, stream)
    if stream:
        store_fence()


# an exact zero on R's diagonal (an undamped pole on the grid) is flagged for the caller
# to report; contraction to FMA only, so every lane computes the same expression
second_order_frf_compiled = (njit(cache=True, nogil=True, error_model="numpy",
                                  fastmath={"contract"})(_second_order_frf)
                             if njit is not None else None)


def second_order_frf_numpy(K, C, M, F0, F1, plan, nz_start, nz_row, nz_order, nz_coef,
                           w, H, singular_at, claimed):
    """The same responses by one LAPACK solve per frequency (``plan`` is not needed), all
    of them by the first thread to claim the grid (the others then find none left)."""
    with _TWIN_CLAIM:
        if claimed[0] * FRF_LANES >= w.size:
            return
        claimed[0] = -(-w.size // FRF_LANES)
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
    nz_out = np.repeat(np.arange(H.shape[0]), np.diff(nz_start))
    for o, d, order, cf in zip(nz_out, nz_row, nz_order, nz_coef, strict=True):
        out[o] += cf * powers[order][None, :] * X[:, d, :].T
    H[...] = out
