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

``symmetric_eigvals`` gives the eigenvalues of many small symmetric matrices
D K D by cyclic Jacobi rotations run in lockstep over lanes of variants (the rotations
of 32 variants at once are one vector loop); Jacobi is backward stable and, with the
relative stopping test used here, gives even the small eigenvalues to full relative
accuracy (Demmel and Veselic 1992). Lanes that do not converge are reported, and
:func:`mixervib.linear.batch.batched_modes` sends them to LAPACK.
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


JACOBI_LANES = 32  # variants rotated together: one vector loop per rotation, in L1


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
        for lane in range(L):
            if lane < nb:
                mx = 0.0
                for i in range(n):
                    for j in range(n):
                        x = d[v0 + lane, i] * K[v0 + lane, i, j] * d[v0 + lane, j]
                        A[i, j, lane] = x
                        mx = max(mx, abs(x))
                scale[lane] = mx if mx > 0.0 else 1.0
            else:  # idle lanes carry the identity, already diagonal
                for i in range(n):
                    for j in range(n):
                        A[i, j, lane] = 1.0 if i == j else 0.0
                scale[lane] = 1.0
        for i in range(n):  # unit scale: no overflow in the squares below
            for j in range(n):
                for lane in range(L):
                    A[i, j, lane] /= scale[lane]
        done = False
        for _ in range(max_sweeps):
            worst = 0.0
            for p in range(n - 1):
                for q in range(p + 1, n):
                    for lane in range(L):
                        r = (A[p, q, lane] * A[p, q, lane]
                             - tol * tol * abs(A[p, p, lane] * A[q, q, lane]))
                        worst = max(worst, r)
            if worst <= 0.0:
                done = True
                break
            for p in range(n - 1):
                for q in range(p + 1, n):
                    for lane in range(L):
                        # t = tan of the angle that zeroes s_pq, the smaller root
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


# contraction to FMA only: the rotations stay as written, so lanes do not differ
symmetric_eigvals = (njit(cache=True, nogil=True, error_model="numpy",
                          fastmath={"contract"})(_symmetric_eigvals)
                     if njit is not None else None)


def available() -> bool:
    """True when the compiled loops can be used."""
    return modal_recursion is not None
