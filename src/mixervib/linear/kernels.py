"""Compiled loops (numba, extra ``fast``), cached on disk so compilation is paid once.

``modal_recursion`` runs the modal recursion over one block of a record; the block's
forcing (inputs times the modal input gains) and outputs (modal states times the output
gains) are matrix products that BLAS does at its full vector speed, so the compiled loop
does only the 4 n multiply-adds a step that depend on the step before. Without numba,
:mod:`mixervib.linear.modal_time` runs the same recursion through ``scipy.signal.lfilter``
(correct, slower).

``second_order_frf`` solves (K + s C + s^2 M) X = F0 + s F1 at each s = j w by
Gaussian elimination with partial pivoting (LAPACK getrf's algorithm, so it is as
backward stable as the solve python-control runs), skipping the structural zeros of
the mechanical matrices, and forms the outputs from the sparse output maps in the
same pass. Without numba :mod:`mixervib.linear.frequency` takes its numpy paths.

``window_peak`` finds max |H(j w)| of residue-form responses over a log grid and refines
it by golden section, many cases in one call (the study engine's peak transmissibility);
without numba :mod:`mixervib.study.evaluate` runs the same search with stacked arrays.
"""

from __future__ import annotations

import numpy as np

try:  # numba is optional: the fallback gives the same numbers
    from numba import njit
except ImportError:  # pragma: no cover - exercised where numba is absent
    njit = None


def _modal_recursion(pr, pi, F, E, er, ei):  # pragma: no cover - compiled
    """eta_k+1 = phi eta_k + f_k over one block: E[k] = eta_k, F[k] = f_k, both as
    (real parts of the n modes, imaginary parts); ``er``, ``ei`` carry the state in and
    out of the block."""
    n = pr.shape[0]
    for k in range(F.shape[0]):
        for i in range(n):
            E[k, i] = er[i]
            E[k, n + i] = ei[i]
            r = pr[i] * er[i] - pi[i] * ei[i] + F[k, i]
            ei[i] = pr[i] * ei[i] + pi[i] * er[i] + F[k, n + i]
            er[i] = r


# fastmath lets the compiler reorder the short sums (agreement stays at 1e-12, tested)
modal_recursion = (njit(cache=True, nogil=True, fastmath=True)(_modal_recursion)
                   if njit is not None else None)


def _second_order_frf(K, C, M, F0, F1, nz_out, nz_row, nz_order, nz_coef, w, H,
                      singular_at):  # pragma: no cover - compiled
    """H[k, o, 2 j : 2 j + 2] (float view of complex) += sum over the nonzeros of the
    output maps of coef * s^order * X[row, j], with X's rows n.. n + b the identity (the
    direct input terms); ``singular_at[k]`` set where K + s C + s^2 M is singular."""
    n = K.shape[0]
    b = F0.shape[1]
    Z = np.empty((n, n), dtype=np.complex128)
    X = np.empty((n, b), dtype=np.complex128)
    # X, s X and s^2 X as real pairs, with the identity below X for direct terms
    XS = np.zeros((3, n + b, 2 * b))
    for k in range(w.shape[0]):
        wk = w[k]  # s = j w: real part K - w^2 M, imaginary part w C
        w2 = wk * wk
        for i in range(n):
            for j in range(n):
                Z[i, j] = complex(K[i, j] - w2 * M[i, j], wk * C[i, j])
            for j in range(b):
                X[i, j] = complex(F0[i, j], wk * F1[i, j])
        singular = False
        for c in range(n):
            piv = c
            best = abs(Z[c, c].real) + abs(Z[c, c].imag)
            for r in range(c + 1, n):
                v = abs(Z[r, c].real) + abs(Z[r, c].imag)
                if v > best:
                    best = v
                    piv = r
            if best == 0.0:
                singular = True
                break
            if piv != c:
                for j in range(c, n):
                    t = Z[c, j]
                    Z[c, j] = Z[piv, j]
                    Z[piv, j] = t
                for j in range(b):
                    t = X[c, j]
                    X[c, j] = X[piv, j]
                    X[piv, j] = t
            inv = 1.0 / Z[c, c]
            for r in range(c + 1, n):
                f = Z[r, c] * inv
                if f != 0:
                    for j in range(c + 1, n):
                        Z[r, j] -= f * Z[c, j]
                    for j in range(b):
                        X[r, j] -= f * X[c, j]
        if singular:  # a pole on the grid, for the caller to report
            singular_at[k] = True
            continue
        for c in range(n - 1, -1, -1):
            for r in range(c + 1, n):
                z = Z[c, r]
                if z != 0:
                    for j in range(b):
                        X[c, j] -= z * X[r, j]
            inv = 1.0 / Z[c, c]
            for j in range(b):
                X[c, j] *= inv
        for j in range(b):
            for d in range(n):
                xr = X[d, j].real
                xi = X[d, j].imag
                XS[0, d, 2 * j] = xr
                XS[0, d, 2 * j + 1] = xi
                XS[1, d, 2 * j] = -wk * xi
                XS[1, d, 2 * j + 1] = wk * xr
                XS[2, d, 2 * j] = -w2 * xr
                XS[2, d, 2 * j + 1] = -w2 * xi
            XS[0, n + j, 2 * j] = 1.0
            XS[1, n + j, 2 * j + 1] = wk
        for e in range(nz_out.shape[0]):
            o = nz_out[e]
            d = nz_row[e]
            order = nz_order[e]
            cf = nz_coef[e]
            for j in range(2 * b):
                H[k, o, j] += cf * XS[order, d, j]


# a zero pivot (an undamped pole on the grid) is flagged for the caller to report; the
# fast-math flags exclude "no NaN / no inf" so that a near-singular case stays defined
second_order_frf = (njit(cache=True, nogil=True, error_model="numpy",
                         fastmath={"contract", "reassoc", "nsz", "arcp"})(_second_order_frf)
                    if njit is not None else None)


def _residue_mag2(lam, res, d, x):  # pragma: no cover - compiled
    """|d + sum_i res_i / (j x - lam_i)|^2 in real arithmetic (no complex division)."""
    hr = d
    hi = 0.0
    for i in range(lam.shape[0]):
        dr = -lam[i].real
        di = x - lam[i].imag
        q = 1.0 / (dr * dr + di * di)
        rr = res[i].real
        ri = res[i].imag
        hr += (rr * dr + ri * di) * q
        hi += (ri * dr - rr * di) * q
    return hr * hr + hi * hi


def _window_peak(lam, res, d, lo, unit_grid, golden_steps, peak, where):  # pragma: no cover
    """For each case v: the grid lo[v] * unit_grid, the largest |H| on it, then golden
    section on the bracket of its two neighbours; ``peak[v]``, ``where[v]`` get the better
    of the grid point and the refined one (the search of the numpy path, point for point).
    """
    n = unit_grid.shape[0]
    m = lam.shape[1]
    hr = np.empty(n)
    hi = np.empty(n)
    ratio = (5.0 ** 0.5 - 1.0) / 2.0
    for v in range(lam.shape[0]):
        for k in range(n):
            hr[k] = d[v]
            hi[k] = 0.0
        for i in range(m):
            lr = lam[v, i].real
            li = lam[v, i].imag
            rr = res[v, i].real
            ri = res[v, i].imag
            for k in range(n):  # poles outer, grid inner: the inner loop vectorises
                dr = -lr
                di = lo[v] * unit_grid[k] - li
                q = 1.0 / (dr * dr + di * di)
                hr[k] += (rr * dr + ri * di) * q
                hi[k] += (ri * dr - rr * di) * q
        best = -1.0
        kb = 0
        for k in range(n):
            m2 = hr[k] * hr[k] + hi[k] * hi[k]
            if m2 > best:
                best = m2
                kb = k
        a = lo[v] * unit_grid[max(kb - 1, 0)]
        b = lo[v] * unit_grid[min(kb + 1, n - 1)]
        at = lo[v] * unit_grid[kb]
        c = b - ratio * (b - a)
        e = a + ratio * (b - a)
        fc = _residue_mag2_c(lam[v], res[v], d[v], c)
        fe = _residue_mag2_c(lam[v], res[v], d[v], e)
        for _ in range(golden_steps):
            if fc > fe:  # the maximum lies in [a, e]
                b = e
            else:
                a = c
            c = b - ratio * (b - a)
            e = a + ratio * (b - a)
            fc = _residue_mag2_c(lam[v], res[v], d[v], c)
            fe = _residue_mag2_c(lam[v], res[v], d[v], e)
        x = 0.5 * (a + b)
        fx = _residue_mag2_c(lam[v], res[v], d[v], x)
        if fx > best:
            peak[v] = fx ** 0.5
            where[v] = x
        else:
            peak[v] = best ** 0.5
            where[v] = at


if njit is not None:
    # numpy's error model: a division by zero gives inf (an undamped pole on the grid, a
    # true infinite peak) instead of a Python check per division that stops vectorising
    _residue_mag2_c = njit(cache=True, nogil=True, error_model="numpy")(_residue_mag2)
    window_peak = njit(cache=True, nogil=True, error_model="numpy")(_window_peak)
else:  # pragma: no cover - exercised where numba is absent
    window_peak = None


def available() -> bool:
    """True when the compiled loops can be used."""
    return modal_recursion is not None
