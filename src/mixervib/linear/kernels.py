"""Compiled loops (numba, extra ``fast``), cached on disk so compilation is paid once.

``modal_recursion`` runs the modal recursion over one block of a record; the block's
forcing (inputs times the modal input gains) and outputs (modal states times the output
gains) are matrix products that BLAS does at its full vector speed, so the compiled loop
does only the 4 n multiply-adds a step that depend on the step before. Without numba,
:mod:`mixervib.linear.modal_time` runs the same recursion through ``scipy.signal.lfilter``
(correct, slower).

``second_order_frf`` solves (K + s C + s^2 M) X = F0 + s F1 at each s = j w by Givens
QR, 32 frequencies in lockstep (no pivoting, so every frequency takes the same steps
and each rotation is one vector loop; a unitary factorisation is backward stable with
no growth factor, which partial-pivoting LU only has in practice), skipping the
rotations that meet structural zeros of the mechanical matrices, and forms the outputs
from the sparse output maps in the same pass. Without numba
:mod:`mixervib.linear.frequency` takes its numpy paths.

``window_peak`` finds max |H(j w)| of residue-form responses over a log grid and refines
it by golden section, many cases in one call (the study engine's peak transmissibility);
without numba :mod:`mixervib.study.evaluate` runs the same search with stacked arrays.

``residue_spectra`` integrates weighted |H(j w)|^2 of residue-form responses over a
grid (the study engine's spectral ride metrics: a_w, r.m.s. travel and force on a
road), the rear input delayed per case; without numba the same sums run on stacked
arrays.

``symmetric_eigvals`` gives the eigenvalues of many small symmetric matrices
D K D by cyclic Jacobi rotations run in lockstep over lanes of variants (the rotations
of 32 variants at once are one vector loop); Jacobi is backward stable and, with the
relative stopping test used here, gives the small eigenvalues of a positive definite
matrix D A D (A well conditioned, D any scaling: a stiffness matrix scaled by masses)
to full relative accuracy, where LAPACK's QR route gives them only to eps times the
largest (Demmel and Veselic, SIAM J. Matrix Anal. Appl. 13, 1992). Lanes that do not
converge are reported, and :func:`mixervib.linear.batch.batched_modes` sends them to
LAPACK.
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


FRF_LANES = 32  # frequencies solved together: each rotation is one vector loop


def givens_pattern(pattern: np.ndarray) -> np.ndarray:
    """The (column, row) pairs of the Givens QR sequence of a matrix whose structural
    nonzeros are ``pattern`` (n, n) that meet a nonzero (fill-in included); the others
    are identities and are skipped. Shape (n_rotations, 2), int64."""
    n = pattern.shape[0]
    nz = np.array(pattern, dtype=bool)
    pairs = []
    for c in range(n):
        for r in range(c + 1, n):
            if nz[r, c]:
                pairs.append((c, r))
                nz[c, c:] |= nz[r, c:]
                nz[r, c:] |= nz[c, c:]
                nz[r, c] = False
    return np.array(pairs, dtype=np.int64).reshape(-1, 2)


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


def _second_order_frf(K, C, M, F0, F1, pairs, nz_out, nz_row, nz_order, nz_coef, w, H,
                      singular_at):  # pragma: no cover - compiled
    """H[o, j, k] (a float (..., 2) view of complex) = sum over the nonzeros of the
    output maps of coef * s^order * X[row, j] at s = j w[k], X solving
    (K + s C + s^2 M) X = F0 + s F1, with X's rows n .. n + b the identity (the direct
    input terms); ``singular_at[k]`` set where the matrix is singular. ``pairs`` are the
    Givens rotations (column, row) that meet a structural nonzero."""
    n = K.shape[0]
    b = F0.shape[1]
    nw = w.shape[0]
    L = FRF_LANES
    Zr = np.empty((n, n, L))
    Zi = np.empty((n, n, L))
    Xr = np.zeros((n + b, b, L))
    Xi = np.zeros((n + b, b, L))
    wl = np.empty(L)
    cg = np.empty(L)
    sr = np.empty(L)
    si = np.empty(L)
    n_out = H.shape[0]
    acc = np.empty((n_out, b, 2, L))
    fr = np.zeros((3, L))
    fi = np.zeros((3, L))
    for lane in range(L):
        fr[0, lane] = 1.0
    for j in range(b):
        for lane in range(L):
            Xr[n + j, j, lane] = 1.0
    for k0 in range(0, nw, L):
        nb = min(L, nw - k0)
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
        for o in range(n_out):
            for j in range(b):
                for lane in range(L):
                    acc[o, j, 0, lane] = 0.0
                    acc[o, j, 1, lane] = 0.0
        for lane in range(L):  # s^0, s^1 = j w, s^2 = -w^2
            fr[1, lane] = 0.0
            fi[1, lane] = wl[lane]
            fr[2, lane] = -wl[lane] * wl[lane]
        for e in range(nz_out.shape[0]):
            o = nz_out[e]
            d = nz_row[e]
            order = nz_order[e]
            cf = nz_coef[e]
            for j in range(b):
                for lane in range(L):
                    xr = Xr[d, j, lane]
                    xi = Xi[d, j, lane]
                    acc[o, j, 0, lane] += cf * (fr[order, lane] * xr - fi[order, lane] * xi)
                    acc[o, j, 1, lane] += cf * (fr[order, lane] * xi + fi[order, lane] * xr)
        for o in range(n_out):
            for j in range(b):
                for lane in range(nb):
                    H[o, j, k0 + lane, 0] = acc[o, j, 0, lane]
                    H[o, j, k0 + lane, 1] = acc[o, j, 1, lane]


# an exact zero on R's diagonal (an undamped pole on the grid) is flagged for the caller
# to report; contraction to FMA only, so every lane computes the same expression
second_order_frf = (njit(cache=True, nogil=True, error_model="numpy",
                         fastmath={"contract"})(_second_order_frf)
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


SPECTRA_BLOCK = 64  # frequencies per vector loop of the spectra kernel


def _residue_spectra(lam, left, right, D, delay_of, cos_d, sin_d, omega, weight,
                     out):  # pragma: no cover - compiled
    """out[v, p] = sum_k weight[p, k] |H_p(j omega_k)|^2 for each case v, where
    H_p = sum_i left[v, p, i] (right[v, i, 0] + right[v, i, 1] e_k) / (j omega_k - lam[v, i])
    + D[v, p, 0] + D[v, p, 1] e_k and e_k = cos_d[t, k] - j sin_d[t, k], t = delay_of[v]
    (the delay of the second input; cases share a row when they share the delay).
    ``weight`` carries the quadrature weights."""
    nv, m = lam.shape
    n_rows = left.shape[1]
    nf = omega.shape[0]
    B = SPECTRA_BLOCK
    hr = np.empty((n_rows, B))
    hi = np.empty((n_rows, B))
    cr = np.empty(B)
    ci = np.empty(B)
    for v in range(nv):
        t = delay_of[v]
        for p in range(n_rows):
            out[v, p] = 0.0
        for k0 in range(0, nf, B):
            kb = min(B, nf - k0)
            for p in range(n_rows):
                for k in range(kb):
                    er = cos_d[t, k0 + k]
                    ei = -sin_d[t, k0 + k]
                    hr[p, k] = D[v, p, 0] + D[v, p, 1] * er
                    hi[p, k] = D[v, p, 1] * ei
            for i in range(m):
                lr = lam[v, i].real
                li = lam[v, i].imag
                r0r = right[v, i, 0].real
                r0i = right[v, i, 0].imag
                r1r = right[v, i, 1].real
                r1i = right[v, i, 1].imag
                if r0r == 0.0 and r0i == 0.0 and r1r == 0.0 and r1i == 0.0:
                    continue  # a mode the inputs do not reach (the idle integrator)
                for k in range(kb):
                    er = cos_d[t, k0 + k]
                    ei = -sin_d[t, k0 + k]
                    # u = right_0 + right_1 e, g = 1 / (j w - lam), c = g u
                    ur = r0r + r1r * er - r1i * ei
                    ui = r0i + r1r * ei + r1i * er
                    dr = -lr
                    di = omega[k0 + k] - li
                    q = 1.0 / (dr * dr + di * di)
                    gr = dr * q
                    gi = -di * q
                    cr[k] = gr * ur - gi * ui
                    ci[k] = gr * ui + gi * ur
                for p in range(n_rows):
                    pr = left[v, p, i].real
                    pim = left[v, p, i].imag
                    for k in range(kb):
                        hr[p, k] += pr * cr[k] - pim * ci[k]
                        hi[p, k] += pr * ci[k] + pim * cr[k]
            for p in range(n_rows):
                acc = 0.0
                for k in range(kb):
                    acc += weight[p, k0 + k] * (hr[p, k] * hr[p, k] + hi[p, k] * hi[p, k])
                out[v, p] += acc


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


# the sums over frequency may be reordered (vectorised); agreement is tested to 1e-12
residue_spectra = (njit(cache=True, nogil=True, error_model="numpy",
                        fastmath={"contract", "reassoc"})(_residue_spectra)
                   if njit is not None else None)

# contraction to FMA only: the rotations stay as written, so lanes do not differ
symmetric_eigvals = (njit(cache=True, nogil=True, error_model="numpy",
                          fastmath={"contract"})(_symmetric_eigvals)
                     if njit is not None else None)


def available() -> bool:
    """True when the compiled loops can be used."""
    return modal_recursion is not None
