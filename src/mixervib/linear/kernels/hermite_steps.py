"""The hermite integrator's steps compiled (:func:`mixervib.linear.kernels.corrected.step_numpy`
written as loops): a whole step by the model's real matrices, a part-step by its modal
form, the 2|S| equations of the ends' terms by Gaussian elimination. Used by the run in
:mod:`mixervib.linear.kernels.hermite`."""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import helpers


def _phi_gains(lam, tau, out, i):
    """e^(lambda tau), psi_0..psi_3 and the hold shapes of one eigenvalue into out[:, i]:
    rows e, psi0, psi1, h00, tau h10, h01, tau h11."""
    z = lam * tau
    e = np.exp(z)
    if abs(z) < 1.0:
        s4 = 0.0 + 0.0j
        term = 1.0 / 24.0 + 0.0j
        for j in range(1, 24):
            s4 += term
            term = term * z / (j + 4)
            if abs(term.real) + abs(term.imag) < 1e-18:
                break
        p3 = 1.0 / 6.0 + z * s4
        p2 = 0.5 + z * p3
        p1 = 1.0 + z * p2
        p4 = s4
    else:
        p1 = (e - 1.0) / z
        p2 = (p1 - 1.0) / z
        p3 = (p2 - 0.5) / z
        p4 = (p3 - 1.0 / 6.0) / z
    q0, q1, q2, q3 = tau * p1, tau * p2, 2.0 * tau * p3, 6.0 * tau * p4
    out[0, i] = e
    out[1, i] = q0
    out[2, i] = q1
    out[3, i] = q0 - 3.0 * q2 + 2.0 * q3
    out[4, i] = tau * (q1 - 2.0 * q2 + q3)
    out[5, i] = 3.0 * q2 - 2.0 * q3
    out[6, i] = tau * (q3 - q2)


def _dot(a, b):
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


def _active(reg, init, term, S):
    r = 0
    for j in range(reg.shape[0]):
        if reg[j] != init[j] and term[j, reg[j]] >= 0:
            S[r] = term[j, reg[j]]
            r += 1
    return r


def _term_ends(Rx, Rw, RxA, RxB, RxU, S, r, x, w, wd, c, cd):
    """c = Rx x + Rw w and c' = RxA x + RxB w + RxU c + Rw wd of the active terms."""
    for i in range(r):
        t = S[i]
        c[i] = _dot(Rx[t], x) + _dot(Rw[t], w)
    for i in range(r):
        t = S[i]
        acc = _dot(RxA[t], x) + _dot(RxB[t], w) + _dot(Rw[t], wd)
        for l in range(r):
            acc += RxU[t, S[l]] * c[l]
        cd[i] = acc


def _lu(G, piv, m):
    """G[:m, :m] = its LU factors in place, partial pivots (row k swapped with piv[k])."""
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(G[i, k]) > abs(G[p, k]):
                p = i
        piv[k] = p
        if p != k:
            for j in range(m):
                G[k, j], G[p, j] = G[p, j], G[k, j]
        for i in range(k + 1, m):
            G[i, k] /= G[k, k]
            f = G[i, k]
            for j in range(k + 1, m):
                G[i, j] -= f * G[k, j]


def _lu_solve(G, piv, b, m):
    """b[:m] = G^-1 b from :func:`_lu`'s factors."""
    for k in range(m):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for k in range(m):
        for i in range(k + 1, m):
            b[i] -= G[i, k] * b[k]
    for k in range(m - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, m):
            acc -= G[k, j] * b[j]
        b[k] = acc / G[k, k]


def _system(G, RxU, S, r, piv):
    """G = [[I - P, -Q], [-(RxU + Pd), I - Qd]] from P, Q, Pd, Qd already in G's blocks,
    factored."""
    for i in range(2 * r):
        for j in range(2 * r):
            G[i, j] = -G[i, j]
        G[i, i] += 1.0
    for i in range(r):
        for j in range(r):
            G[r + i, j] -= RxU[S[i], S[j]]
    _lu(G, piv, 2 * r)


def _whole(phi, ga, gb, Mt, K, Rx, Rw, RxA, RxB, RxU, S, r, x, w0, w1, wd, c, cd, a, G, b,
           x1, Gw, pw, fresh):
    """x1 = the whole step's end (the model's real matrices); Gw, pw: the factors of its
    system, made again where ``fresh`` (the active terms changed since)."""
    n = x.shape[0]
    _term_ends(Rx, Rw, RxA, RxB, RxU, S, r, x, w0, wd, c, cd)
    for i in range(n):
        acc = _dot(phi[i], x) + _dot(ga[i], w0) + _dot(gb[i], w1)
        a[i] = acc
    for l in range(r):
        t = S[l]
        for i in range(n):
            a[i] += Mt[0, t, i] * c[l] + Mt[1, t, i] * cd[l]
    for i in range(r):
        b[i] = _dot(Rx[S[i]], a) + _dot(Rw[S[i]], w1)
        b[r + i] = _dot(RxA[S[i]], a) + _dot(RxB[S[i]], w1) + _dot(Rw[S[i]], wd)
    if fresh:
        for i in range(r):
            for j in range(r):
                Gw[i, j] = K[0, S[i], S[j]]
                Gw[i, r + j] = K[1, S[i], S[j]]
                Gw[r + i, j] = K[2, S[i], S[j]]
                Gw[r + i, r + j] = K[3, S[i], S[j]]
        _system(Gw, RxU, S, r, pw)
    _lu_solve(Gw, pw, b, 2 * r)
    for i in range(n):
        x1[i] = a[i]
    for l in range(r):
        t = S[l]
        for i in range(n):
            x1[i] += Mt[2, t, i] * b[l] + Mt[3, t, i] * b[r + l]


def _part(ev, V, Vinv, Bq, Uqt, Rq, RU, Rx, Rw, RxA, RxB, RxU, S, r, x, w0, w1, wd, tau, c,
          cd, G, b, gains, aq, x1, piv):
    """x1 = the end of a part-step of length tau (the modal form: the kept modes, V and Rq
    weighted, so that each sum's real part is the whole one)."""
    n, q, nw = x.shape[0], ev.shape[0], w0.shape[0]
    _term_ends(Rx, Rw, RxA, RxB, RxU, S, r, x, w0, wd, c, cd)
    for i in range(q):
        _phi_gains(ev[i], tau, gains, i)
        eta = 0.0j
        for j in range(n):
            eta += Vinv[i, j] * x[j]
        f0, f1 = 0.0j, 0.0j
        for j in range(nw):
            f0 += Bq[i, j] * w0[j]
            f1 += Bq[i, j] * (w1[j] - w0[j])
        h0, h1 = 0.0j, 0.0j
        for l in range(r):
            h0 += Uqt[S[l], i] * c[l]
            h1 += Uqt[S[l], i] * cd[l]
        aq[i] = (gains[0, i] * eta + gains[1, i] * f0 + gains[2, i] * f1 + gains[3, i] * h0
                 + gains[4, i] * h1)
        gains[7, i] = ev[i] * gains[5, i]
        gains[8, i] = ev[i] * gains[6, i]
    for i in range(r):
        ti = S[i]
        ra, rad = 0.0, 0.0
        for m in range(q):
            ra += (Rq[ti, m] * aq[m]).real
            rad += (Rq[ti, m] * ev[m] * aq[m]).real
        b[i] = ra + _dot(Rw[ti], w1)
        b[r + i] = rad + _dot(RxB[ti], w1) + _dot(Rw[ti], wd)
        for j in range(r):
            p, pq, pd, qd = 0.0, 0.0, 0.0, 0.0
            ru = RU[ti, S[j]]
            for m in range(q):
                p += (ru[m] * gains[5, m]).real
                pq += (ru[m] * gains[6, m]).real
                pd += (ru[m] * gains[7, m]).real
                qd += (ru[m] * gains[8, m]).real
            G[i, j], G[i, r + j], G[r + i, j], G[r + i, r + j] = p, pq, pd, qd
    _system(G, RxU, S, r, piv)
    _lu_solve(G, piv, b, 2 * r)
    for m in range(q):
        h0, h1 = 0.0j, 0.0j
        for l in range(r):
            h0 += Uqt[S[l], m] * b[l]
            h1 += Uqt[S[l], m] * b[r + l]
        aq[m] += gains[5, m] * h0 + gains[6, m] * h1
    for i in range(n):
        acc = 0.0
        for m in range(q):
            acc += (V[i, m] * aq[m]).real
        x1[i] = acc


def _rate(A0, B0, Ut, S, r, x, w, c, xd):
    """xd = A0 x + B0 w + U_S c."""
    for i in range(x.shape[0]):
        xd[i] = _dot(A0[i], x) + _dot(B0[i], w)
    for l in range(r):
        for i in range(x.shape[0]):
            xd[i] += Ut[S[l], i] * c[l]


# The products' sums reassociated (vectorised: the whole step 2x quicker), not the
# phi-functions' differences, which cancel.
_dot, _active = helpers(_dot, _active, reassociate=True)
_phi_gains = helpers(_phi_gains)[0]
(_term_ends, _lu, _lu_solve, _system, _whole, _part, _rate) = helpers(
    _term_ends, _lu, _lu_solve, _system, _whole, _part, _rate, reassociate=True)
active, phi_gains, term_ends, whole, part, rate = (_active, _phi_gains, _term_ends, _whole,
                                                   _part, _rate)
