"""The switched integrator's event search inside one step, in a mode's modal form.

A mode's solution over a step of length h from x, the input w going linearly from wa to
wb, is x(tau) = Re(V eta(tau)) + W xi(tau) with eta(tau) = e^(lambda tau) Vinv x + c0(tau)
ba + c1(tau) (tau / h) bd, ba = VB wa, bd = VB (wb - wa) (c0, c1 the first-order hold's
gains), and xi the slow block's, xi' = T0 xi + WB w, by its exponential series
(:func:`slow_series`; see :mod:`mixervib.linear.switched_modes`). Each element's
switching function is its guard (:mod:`mixervib.linear.kernels.switched`) on
z(tau) = [x(tau); w(tau)].

:func:`locate` takes the elements whose guard is negative at the step's end (``x_end``;
written there from the modal form unless ``have_end``),
finds each one's first zero in (0, h] by Brent's method (to 1e-12 of the step) and returns
the earliest time, marks every element that changes within 1e-9 of the step then, and
writes x there. ``flags``: 0 an element to watch, 1 one that has just changed (it sits on
its threshold: only a later crossing counts), 2 one held to the step's end. The compiled
search and its numpy twin (scipy's ``brentq``) take the same arrays and give the same
events to the root's tolerance (tested).
"""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import helpers, njit

EPS = float(np.finfo(float).eps)


def guard_of(kind, a, b, lo, hi):
    """A guard's value from its two rows' values a, b (positive while the regime holds)."""
    if kind == 0:
        return a
    if kind == 1:
        return -min(a, b)
    if kind == 2:
        return min(a - lo, hi - a)
    return lo - abs(a)


def _dot(a, b):
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


def _gains(lam, tau):
    """The first-order hold's e^(lambda tau), c0 and c1 for one mode (series near 0, exact
    at tau = 0)."""
    z = lam * tau
    if abs(z) < 1e-3:
        return (np.exp(z), tau * (1 + z / 2 + z * z / 6 + z * z * z / 24),
                tau * (0.5 + z / 6 + z * z / 24 + z * z * z / 120))
    em1 = np.exp(z) - 1.0
    return em1 + 1.0, em1 / lam, (em1 - z) / (lam * lam * tau)


def _slow(T0, xi0, b, c, tau, out):
    """xi(tau) into ``out``: sum over k of T0^k (xi0 tau^k / k! + b tau^(k+1) / (k+1)! +
    c tau^(k+2) / (k+2)!), the exact solution of xi' = T0 xi + b + c t, to rounding."""
    p = xi0.shape[0]
    ta, tb, tc = xi0.copy(), b * tau, c * (0.5 * tau * tau)
    for i in range(p):
        out[i] = ta[i] + tb[i] + tc[i]
    na, nb, nc = np.empty(p), np.empty(p), np.empty(p)
    for k in range(1, 200):
        size, total = 0.0, 0.0
        for i in range(p):
            sa, sb, sc = 0.0, 0.0, 0.0
            for j in range(p):
                sa += T0[i, j] * ta[j]
                sb += T0[i, j] * tb[j]
                sc += T0[i, j] * tc[j]
            na[i], nb[i], nc[i] = sa * tau / k, sb * tau / (k + 1), sc * tau / (k + 2)
        for i in range(p):
            ta[i], tb[i], tc[i] = na[i], nb[i], nc[i]
            out[i] += ta[i] + tb[i] + tc[i]
            size = max(size, abs(ta[i]) + abs(tb[i]) + abs(tc[i]))
            total = max(total, abs(out[i]))
        if size <= 1e-17 * total or size == 0.0:
            break


def _switch(kind, ev, tau, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1, wa, wb,
            lo, hi, xi):
    """The guard's value at tau: rows p on the modal states, s on the slow block's, q on
    the inputs (``xi`` scratch for the slow block's state)."""
    r = tau / h
    a, b = 0.0, 0.0
    for i in range(ev.shape[0]):
        e, c0, c1 = _gains(ev[i], tau)
        et = e * eta[i] + c0 * ba[i] + c1 * r * bd[i]
        a += (p0[i] * et).real
        b += (p1[i] * et).real
    if xi.shape[0]:
        _slow(T0, xi0, bx, cx, tau, xi)
        a += _dot(s0, xi)
        b += _dot(s1, xi)
    for j in range(q0.shape[0]):
        w = wa[j] + (wb[j] - wa[j]) * r
        a += q0[j] * w
        b += q1[j] * w
    return _value(kind, a, b, lo, hi)


def _brent(kind, ev, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1, wa, wb, lo, hi,
           xi, a, fa, b, fb):
    """The zero of the switching function between a (fa > 0) and b (fb < 0): Brent's
    method (bisection, secant and inverse quadratic interpolation), to 1e-12 of h."""
    xtol = 1e-12 * h
    c, fc, d = a, fa, b - a
    e = d
    for _ in range(200):
        if fb * fc > 0.0:  # keep the zero between b and c
            c, fc, d = a, fa, b - a
            e = d
        if abs(fc) < abs(fb):  # b the best estimate
            a, fa, b, fb, c, fc = b, fb, c, fc, b, fb
        tol = 2.0 * EPS * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:  # inverse quadratic
                qa, r = fa / fc, fb / fc
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0))
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d, e = m, m
        else:
            d, e = m, m
        a, fa = b, fb
        b += d if abs(d) > tol else (tol if m > 0.0 else -tol)
        fb = _switch(kind, ev, b, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1,
                     wa, wb, lo, hi, xi)
    return b


_value, _dot, _gains, _slow, _switch, _brent = helpers(guard_of, _dot, _gains, _slow,
                                                        _switch, _brent)


def _locate(types, r0, r1, lo, hi, ev, V, Vinv, VB, T0, W, Winv, WB, x, x_end, have_end, wa,
            wb, h, flags, x_tau, changed):  # pragma: no cover - compiled
    n, q, p, nw, n_el = x.shape[0], ev.shape[0], T0.shape[0], wa.shape[0], types.shape[0]
    eta, ba, bd = np.zeros(q, np.complex128), np.zeros(q, np.complex128), np.zeros(q, np.complex128)
    for i in range(q):
        for j in range(n):
            eta[i] += Vinv[i, j] * x[j]
        for j in range(nw):
            ba[i] += VB[i, j] * wa[j]
            bd[i] += VB[i, j] * (wb[j] - wa[j])
    xi0, bx, cx, xi = np.zeros(p), np.zeros(p), np.zeros(p), np.zeros(p)
    for i in range(p):
        xi0[i] = _dot(Winv[i], x)
        for j in range(nw):
            bx[i] += WB[i, j] * wa[j]
            cx[i] += WB[i, j] * (wb[j] - wa[j]) / h
    if not have_end:
        _state(ev, h, h, eta, ba, bd, V, T0, xi0, bx, cx, W, xi, x_end)
    taus = np.full(n_el, np.inf)
    p0, p1 = np.empty(q, np.complex128), np.empty(q, np.complex128)
    s0, s1 = np.empty(p), np.empty(p)
    for k in range(n_el):
        if types[k] < 0 or flags[k] == 2:
            continue
        a_end = _dot(r0[k, :n], x_end) + _dot(r0[k, n:], wb)
        b_end = _dot(r1[k, :n], x_end) + _dot(r1[k, n:], wb)
        if _value(types[k], a_end, b_end, lo[k], hi[k]) >= 0.0:
            continue
        _rows(r0[k, :n], V, p0)
        _rows(r1[k, :n], V, p1)
        _rows(r0[k, :n], W, s0)
        _rows(r1[k, :n], W, s1)
        taus[k] = _first_zero(types[k], flags[k], ev, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx,
                              s0, s1, r0[k, n:], r1[k, n:], wa, wb, lo[k], hi[k], xi)
    first = taus.min()
    if first == np.inf:
        return -1.0
    for k in range(n_el):
        changed[k] = 1 if taus[k] <= first + 1e-9 * h else 0
    _state(ev, first, h, eta, ba, bd, V, T0, xi0, bx, cx, W, xi, x_tau)
    return first


def _rows(row, M, out):
    """out = row @ M (a guard's row taken into a basis)."""
    for i in range(M.shape[1]):
        out[i] = 0.0
        for j in range(M.shape[0]):
            out[i] += row[j] * M[j, i]


def _first_zero(kind, flag, ev, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1, wa,
                wb, lo, hi, xi):
    """The first zero in [0, h] of a switching function negative at h."""
    start = 0.0 if flag == 1 else _switch(kind, ev, 0.0, h, eta, ba, bd, p0, p1, T0, xi0, bx,
                                          cx, s0, s1, q0, q1, wa, wb, lo, hi, xi)
    if start < 0.0:  # already past its threshold: change now
        return 0.0
    a = 0.0 if start > 0.0 else 1e-9 * h  # just changed here: look past it
    fa = _switch(kind, ev, a, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1, wa, wb,
                 lo, hi, xi)
    if fa < 0.0:
        return a
    fb = _switch(kind, ev, h, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1, wa, wb,
                 lo, hi, xi)
    if fb >= 0.0:  # crossed at the end by the step's own matrices, not yet here: the end
        return h
    return _brent(kind, ev, h, eta, ba, bd, p0, p1, T0, xi0, bx, cx, s0, s1, q0, q1, wa, wb, lo,
                  hi, xi, a, fa, h, fb)


def _state(ev, tau, h, eta, ba, bd, V, T0, xi0, bx, cx, W, xi, out):
    """x(tau) into ``out``."""
    n, q = V.shape
    r = tau / h
    for j in range(n):
        out[j] = 0.0
    for i in range(q):
        e, c0, c1 = _gains(ev[i], tau)
        et = e * eta[i] + c0 * ba[i] + c1 * r * bd[i]
        for j in range(n):
            out[j] += (V[j, i] * et).real
    if xi.shape[0]:
        _slow(T0, xi0, bx, cx, tau, xi)
        for j in range(n):
            out[j] += _dot(W[j], xi)


_rows, _first_zero, _state = helpers(_rows, _first_zero, _state)
locate_compiled = (njit(cache=True, nogil=True, error_model="numpy")(_locate)
                   if njit is not None else None)


def _hold(ev, tau):
    z = ev * tau
    small = np.abs(z) < 1e-3
    zs, lam = np.where(small, 1.0, z), np.where(small, 1.0, ev)
    c0 = np.where(small, tau * (1 + z / 2 + z * z / 6 + z**3 / 24), np.expm1(zs) / lam)
    c1 = np.where(small, tau * (0.5 + z / 6 + z * z / 24 + z**3 / 120),
                  (np.expm1(zs) - zs) / (lam**2 * tau))
    return np.exp(z), c0, c1


def slow_series(T0, xi0, b, c, tau):
    """xi(tau) of xi' = T0 xi + b + c t from xi0 (numpy; xi0, b and c vectors or matrices
    of as many columns): phi0 xi0 + tau phi1 b + tau^2 phi2 c (:func:`slow_phis`)."""
    e, f, g = slow_phis(T0, tau)
    return e @ xi0 + (tau * f) @ b + (tau * tau * g) @ c


def slow_phis(T0, tau):
    """The slow block's phi-functions at P = T0 tau by their series, exact to rounding for
    the small |P| of a slow block: phi0 = e^P = sum P^k / k!, phi1 = sum P^k / (k + 1)!,
    phi2 = sum P^k / (k + 2)!."""
    p = T0.shape[0]
    P, term = T0 * tau, np.eye(p)
    e, f, g = term.copy(), term.copy(), term * 0.5
    for k in range(1, 200):
        term = (P @ term) / k
        e, f, g = e + term, f + term / (k + 1), g + term / ((k + 1) * (k + 2))
        if not p or np.abs(term).max() <= 1e-17 * np.abs(e).max():
            break
    return e, f, g


def locate_numpy(types, r0, r1, lo, hi, ev, V, Vinv, VB, T0, W, Winv, WB, x, x_end, have_end,
                 wa, wb, h, flags, x_tau, changed):
    """The same search with numpy's products and scipy's ``brentq``."""
    from scipy.optimize import brentq  # the twin only: scipy.optimize off the import path

    n = x.shape[0]
    eta, ba, bd = Vinv @ x, VB @ wa, VB @ (wb - wa)
    xi0, bx, cx = Winv @ x, WB @ wa, WB @ (wb - wa) / h

    def state(tau):
        e, c0, c1 = _hold(ev, tau) if tau > 0.0 else (1.0, 0.0, 0.0)
        et = e * eta + c0 * ba + c1 * (tau / h) * bd
        return (V @ et).real + W @ slow_series(T0, xi0, bx, cx, tau)

    def switch(tau, k):
        xs, w = state(tau), wa + (wb - wa) * (tau / h)
        return guard_of(types[k], r0[k, :n] @ xs + r0[k, n:] @ w,
                        r1[k, :n] @ xs + r1[k, n:] @ w, lo[k], hi[k])

    if not have_end:
        x_end[:] = state(h)
    z_end = np.concatenate([x_end, wb])
    taus = np.full(types.shape[0], np.inf)
    for k in np.flatnonzero((types >= 0) & (flags != 2)):
        if guard_of(types[k], r0[k] @ z_end, r1[k] @ z_end, lo[k], hi[k]) >= 0.0:
            continue
        start = 0.0 if flags[k] == 1 else switch(0.0, k)
        a = 0.0 if start > 0.0 else 1e-9 * h
        if start < 0.0:  # already past its threshold: change now
            taus[k] = 0.0
        elif switch(a, k) < 0.0:
            taus[k] = a
        elif switch(h, k) >= 0.0:
            taus[k] = h
        else:
            taus[k] = brentq(switch, a, h, args=(k,), xtol=1e-12 * h, rtol=4 * EPS)
    first = taus.min()
    if first == np.inf:
        return -1.0
    changed[:] = taus <= first + 1e-9 * h
    x_tau[:] = state(first)
    return float(first)
