"""Time response of a linear model with contacts that open and close, exact between events.

A *contact* carries a force ``max(0, P + S + R)`` while its spring is compressed and
nothing otherwise: P a preload, S its spring's and R its damper's force, affine in the
states and inputs. Two kinds: a tyre, which the linear model applies always (with P its
static load, S = k (road - axle), R = c (road' - axle')): while it is off the ground the
correction f = -(P + S + R) cancels it; and a stop (a bump, rebound or end stop), which the
linear model does not have (S = k (deflection - gap), P = 0): while it is engaged the
correction f = +(P + S + R) adds it. While the set of flipped contacts (the *mode*) stays
the same the whole system is linear, with its own state matrix, so each step is the exact
discretisation of that mode (first-order hold of the inputs, the inputs' slope and the
preloads as inputs held over the step): no integration error between events.

Events are located inside the step: a contact that acts lets go when its force P + S + R
falls through zero; one that does not act takes hold when both its spring's P + S and its
force come above zero (the damper cannot pull, and the ground cannot be entered). The step
is cut at the earliest crossing, found by Brent's method on the exact solution to 1e-12 of
the step, and the rest of the step continues in the new mode. A contact that changes and
changes back within one step is not seen: the step is the resolution of short events, as
a sample rate is (the result reports each event's time). With no contact changing, the
response is the linear model's, step for step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from mixervib.errors import AnalysisInputError

MAX_EVENTS_PER_STEP = 16  # more is a contact chattering on its threshold


@dataclass(frozen=True)
class Contact:
    """One unilateral contact, in the coordinates z = [x; u; u'; 1] of the first-order
    model (x its states, u its inputs): ``spring`` and ``force`` are the affine functions
    P + S and P + S + R; ``state`` and ``out`` the columns through which a force on it enters
    the states and the outputs. ``added``: a stop (the linear model does not apply it);
    otherwise a tyre (it does)."""

    name: str
    spring: np.ndarray
    force: np.ndarray
    state: np.ndarray
    out: np.ndarray
    added: bool = False
    fixed: bool = False  # never changes (its force reported, the linear model's)

    @property
    def sign(self) -> float:
        """The correction's sign while the contact is flipped from the linear model."""
        return 1.0 if self.added else -1.0

    def acting(self, flipped: bool) -> bool:
        return flipped if self.added else not flipped


@dataclass
class SwitchedResult:
    """States' outputs at the samples, each contact's force and open time, the events."""

    y: np.ndarray
    forces: np.ndarray  # (contacts, samples): the contact's total force, N
    open_s: np.ndarray  # time each contact spent flipped (a tyre off, a stop engaged), s
    events: list = field(default_factory=list)  # (time s, contact, acting after it)


class _Modes:
    """The linear system of each mode (tuple of open flags), discretised on demand."""

    def __init__(self, A, Bw, contacts, n_x):
        self.A, self.Bw, self.contacts, self.n_x = A, Bw, contacts, n_x
        self._cache = {}

    def matrices(self, mode):
        A, Bw = self.A.copy(), self.Bw.copy()
        for c, flipped in zip(self.contacts, mode, strict=True):
            if flipped:  # f = -+(P + S + R), through the contact's state column
                A += c.sign * np.outer(c.state, c.force[:self.n_x])
                Bw += c.sign * np.outer(c.state, c.force[self.n_x:])
        return A, Bw

    def step(self, mode, h: float):
        """(Phi, G0, G1) of the exact first-order-hold step of length h in ``mode``."""
        key = (mode, h)
        if key not in self._cache:
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[key] = _foh(*self.matrices(mode), h)
        return self._cache[key]


def _foh(A, B, h):
    """x(h) = Phi x(0) + G0 w(0) + G1 w(h) for an input w linear over [0, h] (exact)."""
    n, m = B.shape
    blk = np.zeros((n + 2 * m, n + 2 * m))
    blk[:n, :n] = A * h
    blk[:n, n:n + m] = B * h
    blk[n:n + m, n + m:] = np.eye(m)
    E = expm(blk)
    phi, g1, g2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    return phi, g1 - g2, g2


def simulate_switched(A, Bw, C, Dw, contacts: list[Contact], u: np.ndarray, dt: float,
                      x0: np.ndarray, u_dot: np.ndarray) -> SwitchedResult:
    """Step the first-order model x' = A x + Bw w, y = C x + Dw w (w = [u; u'; 1]) with the
    ``contacts`` through the samples of ``u`` (m, N), starting from ``x0``, every contact
    closed. ``u_dot`` (m, N): the inputs' slope for the outputs at the samples (the
    dynamics use each step's own slope, exact for the first-order hold). A ``fixed``
    contact never changes: its force is reported as the linear model's."""
    n_x, N = A.shape[0], u.shape[1]
    modes = _Modes(A, Bw, contacts, n_x)
    mode = tuple(False for _ in contacts)
    x = np.array(x0, dtype=float)
    zs = np.empty((n_x + Bw.shape[1], N))  # z at each sample, and the mode there
    open_at = np.zeros((len(contacts), N), dtype=bool)
    events: list = []
    for k in range(N):
        if k > 0:
            slope = (u[:, k] - u[:, k - 1]) / dt
            wa = np.concatenate([u[:, k - 1], slope, [1.0]])
            wb = np.concatenate([u[:, k], slope, [1.0]])
            x, mode = _advance(modes, mode, x, wa, wb, dt, (k - 1) * dt, events)
        zs[:, k] = np.concatenate([x, u[:, k], u_dot[:, k], [1.0]])
        open_at[:, k] = mode
    return _outputs(C, Dw, contacts, zs, open_at, dt, events, n_x)


def _outputs(C, Dw, contacts, zs, open_at, dt, events, n_x) -> SwitchedResult:
    y = np.hstack([C, Dw]) @ zs
    forces = np.empty((len(contacts), zs.shape[1]))
    for j, c in enumerate(contacts):
        total = c.force @ zs
        f = np.where(open_at[j], c.sign * total, 0.0)  # the correction of a flipped one
        y += np.outer(c.out, f)
        forces[j] = np.where([c.acting(o) for o in open_at[j]], total, 0.0)
    return SwitchedResult(y, forces, open_at.sum(axis=1) * dt, events)


def _advance(modes, mode, x, wa, wb, h, t0, events):
    """One sample step from x with inputs wa -> wb, cut at every event inside it."""
    done = 0.0
    for _ in range(MAX_EVENTS_PER_STEP):
        rest = h - done
        phi, g0, g1 = modes.step(mode, rest)
        x_end = phi @ x + g0 @ wa + g1 @ wb
        hit = _first_event(modes, mode, x, wa, wb, rest, x_end)
        if hit is None:
            return x_end, mode
        tau, j = hit
        w_tau = wa + (wb - wa) * (tau / rest)
        phi, g0, g1 = _foh(*modes.matrices(mode), tau)
        x = phi @ x + g0 @ wa + g1 @ w_tau
        wa, done = w_tau, done + tau
        mode = tuple(not o if i == j else o for i, o in enumerate(mode))
        c = modes.contacts[j]
        events.append((t0 + done, c.name, c.acting(mode[j])))
    raise AnalysisInputError(f"more than {MAX_EVENTS_PER_STEP} contact changes in one step "
                             f"at t = {t0:.6g} s: a contact chatters on its threshold; "
                             "accepted: a smaller time step")


def _switch(c: Contact, flipped: bool, z: np.ndarray) -> float:
    """Positive while the contact stays as it is, crossing zero when it changes."""
    if c.acting(flipped):
        return c.force @ z
    return -min(c.spring @ z, c.force @ z)


def _first_event(modes, mode, x, wa, wb, h, x_end):
    """(tau, contact) of the earliest change within (0, h], or None."""
    z_end = np.concatenate([x_end, wb])
    crossed = [j for j, c in enumerate(modes.contacts)
               if not c.fixed and _switch(c, mode[j], z_end) < 0]
    if not crossed:
        return None
    A, Bw = modes.matrices(mode)

    def state(tau):
        if tau <= 0.0:
            return x
        phi, g0, g1 = _foh(A, Bw, tau)
        return phi @ x + g0 @ wa + g1 @ (wa + (wb - wa) * (tau / h))

    best = None
    for j in crossed:
        c = modes.contacts[j]

        def g(tau, c=c, j=j):
            return _switch(c, mode[j], np.concatenate([state(tau), wa + (wb - wa) * (tau / h)]))

        start = g(0.0)
        if start < 0.0:  # already past its threshold: change now
            tau = 0.0
        else:
            a = 0.0 if start > 0.0 else 1e-9 * h  # just changed here: look past it
            tau = a if g(a) < 0.0 else brentq(g, a, h, xtol=1e-12 * h,
                                              rtol=4 * np.finfo(float).eps)
        if best is None or tau < best[0]:
            best = (tau, j)
    return best
