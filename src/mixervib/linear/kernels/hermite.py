"""The hermite integrator's run compiled: :func:`mixervib.linear.kernels.corrected.run_numpy`
written as loops (its steps in :mod:`~mixervib.linear.kernels.hermite_steps`), the same
steps in the same order (tested against it). Resumable: it returns where it stopped, with
a status (0 the record's end, 1 the event buffers full, 2 a step with more than
``max_events`` changes), and starts again from there."""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import helpers, njit
from mixervib.linear.kernels.corrected import ROOT_TOL, SAME_INSTANT, after, guard_of, step_room
from mixervib.linear.kernels.hermite_steps import active, part, rate, term_ends, whole


def _row(g, x, w):
    n = x.shape[0]
    acc = 0.0
    for i in range(n):
        acc += g[i] * x[i]
    for j in range(w.shape[0]):
        acc += g[n + j] * w[j]
    return acc


def _project(held, g0, glo, reg, x, w):
    """:func:`mixervib.linear.kernels.corrected.project_numpy`, in place."""
    for j in range(reg.shape[0]):
        i = held[j]
        if i >= 0 and reg[j] != 0:
            target = glo[j, 0] if reg[j] == 1 else -glo[j, 0]
            x[i] += (target - _row(g0[j, 0], x, w)) / g0[j, 0, i]


def _cubic(f0, d0, f1, d1, tau, s):
    t = s / tau
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * tau * d0
            + (3 * t2 - 2 * t3) * f1 + (t3 - t2) * tau * d1)


def _zero(kind, a0, ad0, a1, ad1, b0, bd0, b1, bd1, lo, hi, tau, just):
    """:func:`mixervib.linear.kernels.corrected.first_zero`, scalar arguments."""
    if not just and _guard_of(kind, a0, b0, lo, hi) < 0.0:
        return 0.0
    lo_s, hi_s, seen = 0.0, -1.0, not just
    for i in range(1, 17):
        s = tau * i / 16
        v = _guard_of(kind, _cubic(a0, ad0, a1, ad1, tau, s), _cubic(b0, bd0, b1, bd1, tau, s),
                     lo, hi)
        if v >= 0.0:
            seen, lo_s = True, s
        elif seen:
            hi_s = s
            break
    if hi_s < 0.0:
        return -1.0
    while hi_s - lo_s > ROOT_TOL * tau:
        mid = 0.5 * (lo_s + hi_s)
        v = _guard_of(kind, _cubic(a0, ad0, a1, ad1, tau, mid),
                     _cubic(b0, bd0, b1, bd1, tau, mid), lo, hi)
        if v < 0.0:
            hi_s = mid
        else:
            lo_s = mid
    return hi_s


_row, _cubic, _guard_of, _after, _project = helpers(_row, _cubic, guard_of, after, _project)
_zero = helpers(_zero)[0]
_step_room = helpers(step_room)[0]


def _crossed(gtype, gi, gv, gn, glo, ghi, reg, flags, x1, wb, z1, taus, h):
    """Whether a watched element's guard is negative at the step's end x1 (each such one's
    taus -1, the others' 2h): the guards' sparse rows on z1 = [x1; wb]."""
    n = x1.shape[0]
    for i in range(n):
        z1[i] = x1[i]
    for i in range(wb.shape[0]):
        z1[n + i] = wb[i]
    crossed = False
    for j in range(reg.shape[0]):
        rj = reg[j]
        k = gtype[j, rj]
        taus[j] = 2.0 * h
        if k < 0 or flags[j] == 2:
            continue
        va = 0.0
        for i in range(gn[j, rj, 0]):
            va += gv[j, rj, 0, i] * z1[gi[j, rj, 0, i]]
        bb = 0.0
        if k == 1:
            for i in range(gn[j, rj, 1]):
                bb += gv[j, rj, 1, i] * z1[gi[j, rj, 1, i]]
        if _guard_of(k, va, bb, glo[j, rj], ghi[j, rj]) < 0.0:
            taus[j] = -1.0
            crossed = True
    return crossed


def _first(gtype, g0, g1, glo, ghi, reg, flags, x, w0, xd0, x1, wb, xd1, wd, tau, taus, t,
           graz, counts, h):
    """The earliest zero in (0, tau] of the crossed elements' guards: each one's zero into
    taus (2h for one that grazes: held, listed at t, counts[1] the grazings so far)."""
    first = 2.0 * h
    for j in range(reg.shape[0]):
        if taus[j] != -1.0:
            continue
        rj = reg[j]
        s = _zero(gtype[j, rj], _row(g0[j, rj], x, w0), _row(g0[j, rj], xd0, wd),
                  _row(g0[j, rj], x1, wb), _row(g0[j, rj], xd1, wd),
                  _row(g1[j, rj], x, w0), _row(g1[j, rj], xd0, wd),
                  _row(g1[j, rj], x1, wb), _row(g1[j, rj], xd1, wd),
                  glo[j, rj], ghi[j, rj], tau, flags[j] == 1)
        if s < 0.0:
            flags[j] = 2
            g = counts[1]
            graz[g, 0], graz[g, 1] = t, j
            counts[1] += 1
            taus[j] = 2.0 * h
        else:
            taus[j] = s
            first = min(first, s)
    return first


_crossed, _first = helpers(_crossed, _first)


def _change(kind, init, g0, glo, ghi, reg, flags, taus, cut, x, w, events, counts, t,
            version, h):
    """Every element whose zero is within SAME_INSTANT of ``cut`` enters its next regime
    (read on its threshold at x, w), listed as an event at t (counts[0] the events so
    far): how many changed."""
    for j in range(reg.shape[0]):
        if flags[j] == 1:
            flags[j] = 0
    count = 0
    for j in range(reg.shape[0]):
        if taus[j] <= cut + SAME_INSTANT * h:
            rj = reg[j]
            reg[j] = _after(kind[j], rj, init[j], _row(g0[j, rj], x, w), glo[j, rj], ghi[j, rj])
            e = counts[0]
            events[e, 0], events[e, 1], events[e, 2] = t, j, reg[j]
            counts[0] += 1
            count += 1
            flags[j] = 1
            version[1] += 1
    return count


_change = helpers(_change)[0]


def _advance(m, reg, flags, x, wa, wb, wd, t0, ws, events, graz, counts, max_events):
    """One sample step from x (in place), cut at every event (listed, counts updated):
    False where it chattered (more than ``max_events`` changes). Each pass steps from
    ``done`` to ``target``: the step's end, or the first change found on the way (then
    made)."""
    (A0, B0, Ut, Rx, Rw, RxA, RxB, RxU, phi, ga, gb, Mt, K, ev, V, Vinv, Bq, Uqt, Rq, RU,
     kind, init, term, gtype, g0, g1, glo, ghi, gi, gv, gn, held, h) = m
    S, c, cd, a, G, b, gains, aq, x1, xd0, xd1, w0, wev, taus, piv, Gw, pw, version, z1 = ws
    for j in range(reg.shape[0]):
        flags[j] = 0
    done, target, cut, changes = 0.0, h, 0.0, 0
    for _ in range(4 * max_events + 4):  # each pass ends the step, cuts it or changes
        for i in range(w0.shape[0]):
            w0[i] = wa[i] + (wb[i] - wa[i]) * (done / h)
            wev[i] = wa[i] + (wb[i] - wa[i]) * (target / h)
        r = active(reg, init, term, S)
        if done == 0.0 and target == h:
            whole(phi, ga, gb, Mt, K, Rx, Rw, RxA, RxB, RxU, S, r, x, w0, wb, wd, c, cd, a,
                  G, b, x1, Gw, pw, version[0] != version[1])
            version[0] = version[1]
        else:
            part(ev, V, Vinv, Bq, Uqt, Rq, RU, Rx, Rw, RxA, RxB, RxU, S, r, x, w0, wev, wd,
                 target - done, c, cd, G, b, gains, aq, x1, piv)
        _project(held, g0, glo, reg, x1, wev)
        if target < h:  # at the first change: make it, then on to the step's end
            for i in range(x.shape[0]):
                x[i] = x1[i]
            done, target = target, h
            changes += _change(kind, init, g0, glo, ghi, reg, flags, taus, cut, x, wev, events,
                               counts, t0 + done, version, h)
            _project(held, g0, glo, reg, x, wev)
            if changes > max_events:
                return False
            continue
        if not _crossed(gtype, gi, gv, gn, glo, ghi, reg, flags, x1, wb, z1, taus, h):
            for i in range(x.shape[0]):
                x[i] = x1[i]
            return True
        c1 = b[:r].copy()
        rate(A0, B0, Ut, S, r, x1, wb, c1, xd1)
        term_ends(Rx, Rw, RxA, RxB, RxU, S, r, x, w0, wd, c, cd)
        rate(A0, B0, Ut, S, r, x, w0, c, xd0)
        cut = _first(gtype, g0, g1, glo, ghi, reg, flags, x, w0, xd0, x1, wb, xd1, wd, h - done,
                     taus, t0 + done, graz, counts, h)
        if cut == 0.0:  # a change at once: no step to it
            changes += _change(kind, init, g0, glo, ghi, reg, flags, taus, cut, x, w0, events,
                               counts, t0 + done, version, h)
            _project(held, g0, glo, reg, x, w0)
            if changes > max_events:
                return False
        elif cut <= h:
            target = done + cut
    return False


def _run(m, u, dt, k0, x, reg, X, R, events, graz, max_events):  # pragma: no cover
    n, nu, N = x.shape[0], u.shape[0], u.shape[1]
    T, n_el, nw, q = m[3].shape[0], reg.shape[0], 2 * u.shape[0] + 1, m[13].shape[0]
    ws = (np.zeros(T, np.int64), np.zeros(T), np.zeros(T), np.zeros(n),
          np.zeros((2 * T, 2 * T)), np.zeros(2 * T), np.zeros((9, q), np.complex128),
          np.zeros(q, np.complex128), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(nw),
          np.zeros(nw), np.zeros(n_el), np.zeros(2 * T, np.int64), np.zeros((2 * T, 2 * T)),
          np.zeros(2 * T, np.int64), np.array([-1, 0], np.int64), np.zeros(n + nw))
    flags = np.zeros(n_el, np.int8)
    wa, wb, wd = np.zeros(nw), np.zeros(nw), np.zeros(nw)
    counts = np.zeros(2, np.int64)  # events, grazings (an array: one compiled signature)
    ev_room, gz_room = _step_room(max_events, n_el)
    for k in range(k0, N):
        if counts[0] + ev_room > events.shape[0] or counts[1] + gz_room > graz.shape[0]:
            return k, 1, counts[0], counts[1]
        for i in range(nu):
            s = (u[i, k] - u[i, k - 1]) / dt
            wa[i], wb[i], wa[nu + i], wb[nu + i], wd[i] = u[i, k - 1], u[i, k], s, s, s
        wa[nw - 1], wb[nw - 1] = 1.0, 1.0
        if not _advance(m, reg, flags, x, wa, wb, wd, (k - 1) * dt, ws, events, graz, counts,
                        max_events):
            return k, 2, 0, counts[1]
        for i in range(n):
            X[i, k] = x[i]
        for j in range(n_el):
            R[j, k] = reg[j]
    return N, 0, counts[0], counts[1]


_advance = helpers(_advance)[0]
run_compiled = (njit(cache=True, nogil=True, error_model="numpy")(_run)
                if njit is not None else None)
