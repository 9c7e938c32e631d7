"""Residue-form responses of many cases at once: the responses themselves, their peak
over a window and their weighted spectra.

``window_peak`` finds max |H(j w)| over a log grid and refines it by golden section, for
each case (the study's peak transmissibility, and the single-case peak search with one
case). ``residue_spectra`` integrates weighted |H(j w)|^2 over a grid, each input
delayed per case (the study's spectral ride metrics: every tyre at its own distance).
``residue_sums`` forms the responses and their rounding bounds on a grid (every
frequency response in residue form: :class:`mixervib.linear.residues.Residues`). Each
compiled kernel (numba) has a numpy twin with the same arguments that gives the
same numbers (1e-12, tested).
"""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import inlined, njit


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
    window_peak_compiled = njit(cache=True, nogil=True, error_model="numpy")(_window_peak)
else:  # pragma: no cover - exercised where numba is absent
    window_peak_compiled = None


def _mag2_numpy(lam, res, d, x):
    """|d + sum_i res_i / (j x - lam_i)|^2 for every case (rows) at x (nv,) or (nv, k)."""
    x = np.asarray(x, dtype=float)
    xx = x[:, None, :] if x.ndim == 2 else x[:, None, None]
    h = d[:, None] + np.sum(res[:, :, None] / (1j * xx - lam[:, :, None]), axis=1)
    h = h if x.ndim == 2 else h[:, 0]
    return h.real * h.real + h.imag * h.imag


def window_peak_numpy(lam, res, d, lo, unit_grid, golden_steps, peak, where):
    """:func:`_window_peak` with stacked arrays, case by case in blocks."""
    ratio = (5.0 ** 0.5 - 1.0) / 2.0
    n = unit_grid.size
    for v0 in range(0, lam.shape[0], 32):
        sl = slice(v0, v0 + 32)
        L, R, Dd, lo_ = lam[sl], res[sl], d[sl], lo[sl]
        grid = lo_[:, None] * unit_grid[None, :]
        m2 = _mag2_numpy(L, R, Dd, grid)
        kb = np.argmax(m2, axis=1)
        idx = np.arange(kb.size)
        best, at = m2[idx, kb], grid[idx, kb]
        a = lo_ * unit_grid[np.maximum(kb - 1, 0)]
        b = lo_ * unit_grid[np.minimum(kb + 1, n - 1)]
        c, e = b - ratio * (b - a), a + ratio * (b - a)
        fc, fe = _mag2_numpy(L, R, Dd, c), _mag2_numpy(L, R, Dd, e)
        for _ in range(golden_steps):
            left = fc > fe  # the maximum lies in [a, e]
            b = np.where(left, e, b)
            a = np.where(left, a, c)
            c, e = b - ratio * (b - a), a + ratio * (b - a)
            fc, fe = _mag2_numpy(L, R, Dd, c), _mag2_numpy(L, R, Dd, e)
        x = 0.5 * (a + b)
        fx = _mag2_numpy(L, R, Dd, x)
        better = fx > best
        peak[sl] = np.sqrt(np.where(better, fx, best))
        where[sl] = np.where(better, x, at)


SPECTRA_BLOCK = 64  # frequencies per vector loop of the spectra kernel


def _mode_block(lam_i, right_i, er, ei, omega, k0, kb, cr, ci):  # pragma: no cover
    """c_k = u_k / (j omega_k - lam_i), u_k = sum_j right_i[j] e_jk, for one block of
    frequencies, in real arithmetic."""
    dr = -lam_i.real
    for k in range(kb):
        ur = 0.0
        ui = 0.0
        for j in range(right_i.shape[0]):
            rr = right_i[j].real
            ri = right_i[j].imag
            ur += rr * er[j, k] - ri * ei[j, k]
            ui += rr * ei[j, k] + ri * er[j, k]
        di = omega[k0 + k] - lam_i.imag
        q = 1.0 / (dr * dr + di * di)
        cr[k] = dr * q * ur + di * q * ui
        ci[k] = dr * q * ui - di * q * ur


(_mode_block_c,) = inlined(_mode_block)


def _residue_spectra(lam, left, right, D, delay_of, cos_d, sin_d, omega, weight, cond,
                     out, lost):  # pragma: no cover - compiled
    """out[v, p] = sum_k weight[p, k] |H_p(j omega_k)|^2 for each case v, where
    H_p = sum_i left[v, p, i] u_ik / (j omega_k - lam[v, i]) + sum_j D[v, p, j] e_jk,
    u_ik = sum_j right[v, i, j] e_jk and e_jk = cos_d[t, k] - j sin_d[t, k] with
    t = delay_of[v, j] (input j's delay; cases and inputs share a row when they share
    the delay, the undelayed inputs the row of delay 0). ``weight`` carries the
    quadrature weights. ``lost[v]``: the sums' rounding bound, eps cond sum_k weight 2 |H|
    sum_i |terms_i|, exceeds GUARD of a result (the caller redoes that case with the
    guarded residue form)."""
    nv, m = lam.shape
    n_rows = left.shape[1]
    n_in = right.shape[2]
    nf = omega.shape[0]
    B = SPECTRA_BLOCK
    hr = np.empty((n_rows, B))
    hi = np.empty((n_rows, B))
    ts = np.empty((n_rows, B))
    er = np.empty((n_in, B))
    ei = np.empty((n_in, B))
    err = np.empty(n_rows)
    cr = np.empty(B)
    ci = np.empty(B)
    for v in range(nv):
        for p in range(n_rows):
            out[v, p] = 0.0
            err[p] = 0.0
        for k0 in range(0, nf, B):
            kb = min(B, nf - k0)
            for j in range(n_in):
                t = delay_of[v, j]
                for k in range(kb):
                    er[j, k] = cos_d[t, k0 + k]
                    ei[j, k] = -sin_d[t, k0 + k]
            for p in range(n_rows):
                for k in range(kb):
                    hr[p, k] = 0.0
                    hi[p, k] = 0.0
                    ts[p, k] = 0.0
                for j in range(n_in):
                    dj = D[v, p, j]
                    if dj != 0.0:
                        for k in range(kb):
                            hr[p, k] += dj * er[j, k]
                            hi[p, k] += dj * ei[j, k]
            for i in range(m):
                reached = False
                for j in range(n_in):
                    if right[v, i, j].real != 0.0 or right[v, i, j].imag != 0.0:
                        reached = True
                if not reached:
                    continue  # a mode the inputs do not reach (the idle integrator)
                _mode_block_c(lam[v, i], right[v, i], er, ei, omega, k0, kb, cr, ci)
                for p in range(n_rows):
                    pr = left[v, p, i].real
                    pim = left[v, p, i].imag
                    pa = (pr * pr + pim * pim) ** 0.5
                    for k in range(kb):
                        hr[p, k] += pr * cr[k] - pim * ci[k]
                        hi[p, k] += pr * ci[k] + pim * cr[k]
                        ts[p, k] += pa * (cr[k] * cr[k] + ci[k] * ci[k]) ** 0.5
            for p in range(n_rows):
                acc = 0.0
                bound = 0.0
                for k in range(kb):
                    h2 = hr[p, k] * hr[p, k] + hi[p, k] * hi[p, k]
                    acc += weight[p, k0 + k] * h2
                    bound += weight[p, k0 + k] * 2.0 * h2 ** 0.5 * ts[p, k]
                out[v, p] += acc
                err[p] += bound
        lost[v] = False
        for p in range(n_rows):
            if 2.2e-16 * cond[v] * err[p] > 1e-9 * out[v, p]:
                lost[v] = True


# the sums over frequency may be reordered (vectorised); agreement is tested to 1e-12
residue_spectra_compiled = (njit(cache=True, nogil=True, error_model="numpy",
                                 fastmath={"contract", "reassoc"})(_residue_spectra)
                            if njit is not None else None)


def residue_spectra_numpy(lam, left, right, D, delay_of, cos_d, sin_d, omega, weight, cond,
                          out, lost):
    """:func:`_residue_spectra` with stacked arrays, 32 cases at a time."""
    for v0 in range(0, lam.shape[0], 32):
        sl = slice(v0, v0 + 32)
        t = delay_of[sl]  # (nb, n_in)
        e = cos_d[t] - 1j * sin_d[t]  # (nb, n_in, nf)
        u = np.einsum("bij,bjf->bif", right[sl], e)
        g = 1.0 / (1j * omega[None, None, :] - lam[sl][:, :, None])  # (nb, m, nf)
        c = g * u
        H = np.einsum("bpi,bif->bpf", left[sl], c) + np.einsum("bpj,bjf->bpf", D[sl], e)
        ts = np.einsum("bpi,bif->bpf", np.abs(left[sl]), np.abs(c))
        h2 = H.real ** 2 + H.imag ** 2
        out[sl] = np.sum(weight[None] * h2, axis=2)
        bound = np.sum(weight[None] * 2.0 * np.sqrt(h2) * ts, axis=2)
        lost[sl] = np.any(2.2e-16 * cond[sl][:, None] * bound > 1e-9 * out[sl], axis=1)


def _residue_sums(lam, terms, omega, H, bound):  # pragma: no cover - compiled
    """H[v, q, k] = sum_i terms[v, q, i] / d_ik, d_ik = j omega[v, k] - lam[v, i] (H: the
    float view of a complex array, (nv, nq, nw, 2)), and the sum's rounding bound over
    eps, bound[v, q, k] = sum_i |terms[v, q, i]| (|Re d_ik| + |Im d_ik|) / |d_ik|^2, which
    is at least sum_i |terms| / |d_ik| and at most sqrt(2) times it (no square root in the
    loop); in real arithmetic, each pole's 1 / d formed once for every pair."""
    nv, nq, m = terms.shape
    nw = omega.shape[1]
    gr = np.empty(nw)
    gi = np.empty(nw)
    ga = np.empty(nw)
    for v in range(nv):
        for q in range(nq):
            for k in range(nw):
                H[v, q, k, 0] = 0.0
                H[v, q, k, 1] = 0.0
                bound[v, q, k] = 0.0
        for i in range(m):
            dr = -lam[v, i].real
            for k in range(nw):  # 1 / (j w - lam) = (dr - j di) / (dr^2 + di^2)
                di = omega[v, k] - lam[v, i].imag
                den = 1.0 / (dr * dr + di * di)
                gr[k] = dr * den
                gi[k] = -di * den
                ga[k] = (abs(dr) + abs(di)) * den
            for q in range(nq):
                tr = terms[v, q, i].real
                ti = terms[v, q, i].imag
                ta = (tr * tr + ti * ti) ** 0.5
                if ta == 0.0:
                    continue  # a mode this pair does not see
                for k in range(nw):
                    H[v, q, k, 0] += tr * gr[k] - ti * gi[k]
                    H[v, q, k, 1] += tr * gi[k] + ti * gr[k]
                    bound[v, q, k] += ta * ga[k]


# numpy's error model: a pole exactly on the grid gives a non-finite response (inf or
# NaN), as the numpy twin does, instead of a Python check per division
residue_sums_compiled = (njit(cache=True, nogil=True, error_model="numpy",
                              fastmath={"contract"})(_residue_sums)
                         if njit is not None else None)


def residue_sums_numpy(lam, terms, omega, H, bound):
    """:func:`_residue_sums` by complex matrix products over the stack."""
    d = 1j * omega[:, None, :] - lam[:, :, None]  # (nv, m, nw)
    den = 1.0 / (d.real * d.real + d.imag * d.imag)
    Hc = np.matmul(terms, d.conj() * den)
    H[..., 0], H[..., 1] = Hc.real, Hc.imag
    bound[...] = np.matmul(np.abs(terms), (np.abs(d.real) + np.abs(d.imag)) * den)
