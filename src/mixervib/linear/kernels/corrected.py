"""The hermite integrator's run (:mod:`mixervib.linear.corrected`): every step of a
record, the events inside them included, in one loop.

A step of length tau from x with the active terms S (the elements away from their first
regime) and the input w going linearly from w0 to w1 (rate wd):

- c0 = Rx x + Rw w0 and its rate c0' = RxA x + RxB w0 + RxU c0 + Rw wd;
- the end x1 = a + M2 c1 + M3 tau c1', a the free part (the linear model's step and the
  hold's c0, c0' shapes), and c1, c1' solve the 2|S| equations c1 = Rx x1 + Rw w1,
  c1' = RxA x1 + RxB w1 + RxU c1 + Rw wd;
- the whole step (tau = h) by the model's real matrices, a part-step by its modal form
  (the phi-functions of each eigenvalue at tau).

A crossed guard's zero is found on the cubic Hermite interpolant of its rows over the step
(their values and rates at both ends) by bisection, to 1e-12 of the step. The compiled
run and its numpy twin take the same arrays and give the same events and states (tested).
"""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels.events import guard_of

SAME_INSTANT = 1e-9  # of the step: elements changing within it change together
ROOT_TOL = 1e-12  # of the step: the bisection's width


def phis(ev, tau):
    """(e^(lambda tau), psi_0..psi_3): psi_k = int_0^tau e^(lambda (tau - s)) (s / tau)^k
    ds = tau k! phi_(k+1)(lambda tau), by the series below |lambda tau| = 1 (the recurrence
    upward from phi_4), by the exponential above."""
    z = ev * tau
    e = np.exp(z)
    small = np.abs(z) < 1.0
    zs = np.where(small, 1.0, z)
    p1 = (e - 1.0) / zs
    p2 = (p1 - 1.0) / zs
    p3 = (p2 - 0.5) / zs
    p4 = (p3 - 1.0 / 6.0) / zs
    s4 = np.zeros_like(z)
    term = np.ones_like(z) / 24.0
    for j in range(1, 20):
        s4 = s4 + term
        term = term * z / (j + 4)
    s3 = 1.0 / 6.0 + z * s4
    s2 = 0.5 + z * s3
    s1 = 1.0 + z * s2
    p1, p2 = np.where(small, s1, p1), np.where(small, s2, p2)
    p3, p4 = np.where(small, s3, p3), np.where(small, s4, p4)
    return e, tau * p1, tau * p2, 2.0 * tau * p3, 6.0 * tau * p4


def hermite_shapes(ev, tau):
    """The four hold shapes' gains per eigenvalue over tau: h00, tau h10, h01, tau h11."""
    e, q0, q1, q2, q3 = phis(ev, tau)
    return e, q0, q1, (q0 - 3 * q2 + 2 * q3, tau * (q1 - 2 * q2 + q3), 3 * q2 - 2 * q3,
                       tau * (q3 - q2))


def _solve_ends(P, Q, Pd, Qd, RxU, ra, rb):
    """c1, c1' from [[I - P, -Q], [-(RxU + Pd), I - Qd]] [c1; c1'] = [ra; rb]."""
    r = ra.shape[0]
    S = np.eye(2 * r)
    S[:r, :r] -= P
    S[:r, r:] -= Q
    S[r:, :r] -= RxU + Pd
    S[r:, r:] -= Qd
    sol = np.linalg.solve(S, np.concatenate((ra, rb)))
    return sol[:r], sol[r:]


def step_numpy(m, S, x, w0, w1, wd, tau, whole):
    """(x1, x1') of one step of length tau (``whole``: tau = h, by the real matrices)."""
    c0 = m.Rx[S] @ x + m.Rw[S] @ w0
    cd0 = m.RxA[S] @ x + m.RxB[S] @ w0 + m.RxU[np.ix_(S, S)] @ c0 + m.Rw[S] @ wd
    if whole:
        a = m.phi @ x + m.ga @ w0 + m.gb @ w1 + m.M[0][:, S] @ c0 + m.M[1][:, S] @ cd0
        P, Q, Pd, Qd = (k[np.ix_(S, S)] for k in m.K)
        ra, rad = m.Rx[S] @ a, m.RxA[S] @ a
    else:
        e, q0, q1, H = hermite_shapes(m.ev, tau)
        Uq, Rq = m.Uq[:, S], m.Rq[S]
        aq = (e * (m.Vinv @ x) + q0 * (m.Bq @ w0) + q1 * (m.Bq @ (w1 - w0))
              + H[0] * (Uq @ c0) + H[1] * (Uq @ cd0))
        P, Q = ((Rq * H[2]) @ Uq).real, ((Rq * H[3]) @ Uq).real
        Pd, Qd = ((Rq * (m.ev * H[2])) @ Uq).real, ((Rq * (m.ev * H[3])) @ Uq).real
        ra, rad = (Rq @ aq).real, (Rq @ (m.ev * aq)).real
    c1, cd1 = _solve_ends(P, Q, Pd, Qd, m.RxU[np.ix_(S, S)], ra + m.Rw[S] @ w1,
                          rad + m.RxB[S] @ w1 + m.Rw[S] @ wd)
    if whole:
        x1 = a + m.M[2][:, S] @ c1 + m.M[3][:, S] @ cd1
    else:
        x1 = (m.V @ (aq + H[2] * (Uq @ c1) + H[3] * (Uq @ cd1))).real
    return x1, m.A0 @ x1 + m.B0 @ w1 + m.U[:, S] @ c1


def _cubic(f0, d0, f1, d1, tau, s):
    """The cubic Hermite interpolant at s of values f0, f1 and rates d0, d1 over tau."""
    t = s / tau
    return ((2 * t**3 - 3 * t**2 + 1) * f0 + (t**3 - 2 * t**2 + t) * tau * d0
            + (3 * t**2 - 2 * t**3) * f1 + (t**3 - t**2) * tau * d1)


def first_zero(kind, a, b, lo, hi, tau, just):
    """The first s in (0, tau] where the guard of rows' interpolants a, b ((f0, d0, f1, d1)
    each) is negative, or -1.0 (``just`` changed: no crossing after it was positive
    again: a grazing touch). 0.0 where it is negative at the start (and not ``just``)."""
    def g(s):
        return guard_of(kind, _cubic(*a, tau, s), _cubic(*b, tau, s), lo, hi)

    if not just and g(0.0) < 0.0:
        return 0.0
    lo_s, seen = 0.0, not just
    hi_s = -1.0
    for i in range(1, 17):
        s = tau * i / 16
        v = g(s)
        if v >= 0.0:
            seen, lo_s = True, s
        elif seen:
            hi_s = s
            break
    if hi_s < 0.0:
        return -1.0
    while hi_s - lo_s > ROOT_TOL * tau:
        mid = 0.5 * (lo_s + hi_s)
        if g(mid) < 0.0:
            hi_s = mid
        else:
            lo_s = mid
    return hi_s


def after(kind, regime, init, a, lo, hi):
    """The regime an element enters from ``regime`` on its threshold, a its guard's first
    row there: a toggle (contacts); the interval v = a is nearer the edge of (dampers); a
    stuck element slips the way its force pushes, a slipping or clamped one sticks."""
    if kind == 0:
        return 1 - regime
    if kind == 1:
        return regime - 1 if abs(a - lo) < abs(hi - a) else regime + 1
    if regime != 0:
        return 0
    return 1 if a > 0.0 else 2



def project_numpy(m, reg, x, w):
    """A slipping slider's force is its slip force and a clamped actuator's force its
    limit, exactly: their own state (``held``) is set so (the hold's error in it removed;
    the row and the limit are the stuck regime's guard)."""
    for j in range(reg.size):
        i = m.held[j]
        if i >= 0 and reg[j] != 0:
            row = m.g0[j, 0]
            target = m.glo[j, 0] if reg[j] == 1 else -m.glo[j, 0]
            x[i] += (target - row @ np.concatenate((x, w))) / row[i]
    return x


def _guard_rows(m, j, r, z, zd):
    """(a-row value, a-row rate, b-row value, b-row rate) of element j's guard in r."""
    return m.g0[j, r] @ z, m.g0[j, r] @ zd, m.g1[j, r] @ z, m.g1[j, r] @ zd


def _active(m, reg):
    return np.array([m.term[j, reg[j]] for j in range(reg.size)
                     if reg[j] != m.init[j] and m.term[j, reg[j]] >= 0], dtype=np.int64)


def advance_numpy(m, reg, x, wa, wb, wd, t0, events, grazings, max_events):
    """One sample step from x (h, inputs wa -> wb), cut at every event; ``reg`` updated in
    place, the events and grazings appended as (time, element, regime). Returns x(h), or
    None after ``max_events`` changes in the step (chattering)."""
    h = m.h
    done, changes = 0.0, 0
    flags = np.zeros(reg.size, dtype=np.int8)  # 1 just changed, 2 held to the step's end
    for _ in range(4 * max_events + 4):  # each pass ends the step, or changes, or holds
        tau = h - done
        w0 = wa + (wb - wa) * (done / h)
        S = _active(m, reg)
        x1, xd1 = step_numpy(m, S, x, w0, wb, wd, tau, done == 0.0)
        x1 = project_numpy(m, reg, x1, wb)
        z1, zd1 = np.concatenate((x1, wb)), np.concatenate((xd1, wd))
        crossed = [j for j in range(reg.size) if m.gtype[j, reg[j]] >= 0 and flags[j] != 2
                   and guard_of(m.gtype[j, reg[j]], m.g0[j, reg[j]] @ z1, m.g1[j, reg[j]] @ z1,
                                m.glo[j, reg[j]], m.ghi[j, reg[j]]) < 0.0]
        if not crossed:
            return x1
        xd0 = m.A0 @ x + m.B0 @ w0 + m.U[:, S] @ (m.Rx[S] @ x + m.Rw[S] @ w0)
        z0, zd0 = np.concatenate((x, w0)), np.concatenate((xd0, wd))
        taus = {}
        for j in crossed:
            r = reg[j]
            a0, ad0, b0, bd0 = _guard_rows(m, j, r, z0, zd0)
            a1, ad1, b1, bd1 = _guard_rows(m, j, r, z1, zd1)
            s = first_zero(m.gtype[j, r], (a0, ad0, a1, ad1), (b0, bd0, b1, bd1),
                           m.glo[j, r], m.ghi[j, r], tau, flags[j] == 1)
            if s < 0.0:  # back at once: a grazing touch, held to the step's end
                flags[j] = 2
                grazings.append((t0 + done, j))
            else:
                taus[j] = s
        if not taus:
            continue
        first = min(taus.values())
        changed = [j for j, s in taus.items() if s <= first + SAME_INSTANT * h]
        if first > 0.0:
            w_ev = wa + (wb - wa) * ((done + first) / h)
            x, _ = step_numpy(m, S, x, w0, w_ev, wd, first, False)
        done += first
        z = np.concatenate((x, wa + (wb - wa) * (done / h)))
        changes += len(changed)
        if changes > max_events:
            return None
        for j in changed:
            r = reg[j]
            reg[j] = after(m.kind[j], r, m.init[j], m.g0[j, r] @ z, m.glo[j, r], m.ghi[j, r])
            events.append((t0 + done, j, int(reg[j])))
        x = project_numpy(m, reg, x, z[x.size:])
        flags[flags == 1] = 0
        flags[changed] = 1
    return None


FIELDS = ("A0", "B0", "Ut", "Rx", "Rw", "RxA", "RxB", "RxU", "phi", "ga", "gb", "Mt", "K",
          "ev", "V", "Vinv", "Bq", "Uqt", "Rq", "RU", "kind", "init", "term", "gtype", "g0",
          "g1", "glo", "ghi", "gi", "gv", "gn", "held", "h")
"""The model's arrays in the order both runs take them (transposed: Ut, Mt, Uqt)."""


class _Model:
    def __init__(self, arrays):
        for name, a in zip(FIELDS, arrays, strict=True):
            setattr(self, name, a)
        self.U, self.Uq, self.M = self.Ut.T, self.Uqt.T, self.Mt.transpose(0, 2, 1)


def step_room(max_events: int, n_elements: int) -> tuple[int, int]:
    """The buffer rows one step may fill: events, grazings. A step stops after more than
    ``max_events`` changes, and its last cut may change every element at once; an element
    grazes once a step at most (it is then held to the step's end). A run stops for more
    room before a step that might not have it."""
    return max_events + n_elements, n_elements


def run_numpy(arrays, u, dt, k0, x, reg, X, R, events, graz, max_events):
    """Steps k0.. of the record u (inputs, samples) from x with the regimes ``reg`` (both
    updated in place): the states into X, the regimes into R, each event (time, element,
    regime) and grazing (time, element) into the buffers. Returns (the sample it stopped
    at, status, events, grazings): status 0 the record's end, 1 the buffers full, 2 a
    step with more than ``max_events`` changes."""
    m = _Model(arrays)
    N, nu = u.shape[1], u.shape[0]
    evs, gzs = [], []
    ev_room, gz_room = step_room(max_events, reg.size)
    for k in range(k0, N):
        if len(evs) + ev_room > events.shape[0] or len(gzs) + gz_room > graz.shape[0]:
            break
        slope = (u[:, k] - u[:, k - 1]) / dt
        wa = np.concatenate((u[:, k - 1], slope, [1.0]))
        wb = np.concatenate((u[:, k], slope, [1.0]))
        wd = np.concatenate((slope, np.zeros(nu + 1)))
        x1 = advance_numpy(m, reg, x, wa, wb, wd, (k - 1) * dt, evs, gzs, max_events)
        if x1 is None:
            return k, 2, 0, len(gzs)
        x[:] = x1
        X[:, k], R[:, k] = x, reg
    else:
        k = N
    events[:len(evs)] = np.array(evs).reshape(-1, 3)
    graz[:len(gzs)] = np.array(gzs).reshape(-1, 2)
    return k, (0 if k == N else 1), len(evs), len(gzs)
