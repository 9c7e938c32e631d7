"""Time response of a linear model with elements that switch (contacts that open and
close, dampers with knees, leaf sliders that stick and slip, an actuator at its limit:
:mod:`mixervib.linear.elements`), exact between events. Described here for contacts; the
others follow the same pattern (each element's regimes, switching function and the terms
it adds to the model).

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
response is the linear model's, step for step. Steps without an event run in a compiled
loop (:func:`mixervib.linear.kernels.quiet_steps`), the search inside a step with an event
in another (:func:`mixervib.linear.kernels.locate`), on each mode's solution in modal form
with its slow part apart (:mod:`mixervib.linear.switched_modes`); a mode without one
(none is known) is searched by the matrix exponential.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mixervib.errors import AnalysisInputError
from mixervib.linear import kernels
from mixervib.linear.elements import Clamp, Contact, Damper, Slider
from mixervib.linear.switched_modes import Modes

__all__ = ["Clamp", "Contact", "Damper", "Slider", "SwitchedResult", "simulate_switched"]

MAX_EVENTS_PER_STEP = 16  # more is an element chattering on its threshold
OUTPUT_BLOCK = 65536  # samples of the elements' corrections computed at once (memory)


@dataclass
class SwitchedResult:
    """States' outputs at the samples, each element's force and time away from its first
    regime, the events."""

    y: np.ndarray
    forces: np.ndarray  # (elements, samples): the element's force, N
    open_s: np.ndarray  # time each element spent flipped (a tyre off, a stop closed), s
    events: list = field(default_factory=list)  # (time s, element, regime after it)
    states: np.ndarray | None = None  # (states, samples)
    corrections: np.ndarray | None = None  # (elements, samples): each one's f, N
    regimes: np.ndarray | None = None  # (elements, samples): each one's regime
    grazings: list = field(default_factory=list)  # (time s, element) held to a step's end
    integrator: str = "exact"  # which integrator made it


def simulate_switched(A, Bw, C, Dw, elements: list, u: np.ndarray, dt: float,
                      x0: np.ndarray, u_dot: np.ndarray) -> SwitchedResult:
    """Step the first-order model x' = A x + Bw w, y = C x + Dw w (w = [u; u'; 1]) with the
    ``elements`` (contacts, dampers) through the samples of ``u`` (m, N), starting from
    ``x0`` at rest, each element in its first regime. ``u_dot`` (m, N): the inputs' slope
    for the outputs at the samples (the dynamics use each step's own slope, exact for the
    first-order hold). A ``fixed`` element never changes."""
    n_x, N = A.shape[0], u.shape[1]
    modes = Modes(A, Bw, elements, n_x)
    mode = modes.initial
    x = np.array(x0, dtype=float)
    X = np.empty((n_x, N))  # the states at each sample, and the mode there
    X[:, 0] = x
    regimes = np.zeros((len(elements), N), dtype=int)
    regimes[:, 0] = mode
    events: list = []
    grazings: list = []
    k = 1
    while k < N:
        phi, g0, g1 = modes.step(mode, dt)  # the quiet steps, compiled where it can be
        stop = kernels.quiet_steps(phi, g0, g1, x, u, dt, k, *modes.guards(mode), X)
        regimes[:, k:stop] = np.array(mode)[:, None]
        quiet, steps, k = mode, stop - k, stop
        if k >= N:
            break
        slope = (u[:, k] - u[:, k - 1]) / dt  # a step with an event: located in Python
        wa = np.concatenate([u[:, k - 1], slope, [1.0]])
        wb = np.concatenate([u[:, k], slope, [1.0]])
        x, mode = _advance(modes, mode, x, wa, wb, dt, (k - 1) * dt, events, grazings)
        X[:, k] = x
        regimes[:, k] = mode
        modes.settle(quiet, dt, steps)
        k += 1
    zs = np.vstack([X, u, u_dot, np.ones((1, N))])
    out = switched_result(C, Dw, elements, zs, regimes, dt, events)
    out.grazings = grazings
    return out


def switched_result(C, Dw, elements, zs, regimes, dt, events) -> SwitchedResult:
    """The result of either integrator from the states and inputs z at the samples (zs) and
    each element's regime there: the outputs with the elements' corrections, each
    element's force and time away from its first regime."""
    y = np.hstack([C, Dw]) @ zs
    corrections = np.zeros((len(elements), zs.shape[1]))
    rows, at = [], []  # each element's correction in each regime it visited
    for j, e in enumerate(elements):
        for r in np.flatnonzero(np.bincount(regimes[j])):
            c = e.correction(int(r))
            if c is not None:
                rows.append(c)
                at.append((j, int(r)))
    rows = np.array(rows)
    for k in range(0, zs.shape[1] if len(rows) else 0, OUTPUT_BLOCK):
        block = slice(k, k + OUTPUT_BLOCK)  # one product for all of them, block by block
        for (j, r), v in zip(at, rows @ zs[:, block], strict=True):
            here = regimes[j, block] == r
            corrections[j, block][here] = v[here]
    outs = [(j, e.out) for j, e in enumerate(elements) if getattr(e, "out", None) is not None]
    if outs:  # a clamp adds no force of its own
        y += np.array([o for _, o in outs]).T @ corrections[[j for j, _ in outs]]
    forces = np.array([e.reported(regimes[j], zs) for j, e in enumerate(elements)])
    forces = forces.reshape(len(elements), zs.shape[1])
    away = np.array([np.count_nonzero(regimes[j] != getattr(e, "initial", 0)) * dt
                     for j, e in enumerate(elements)])
    return SwitchedResult(y, forces, away, events, zs[:C.shape[1]], corrections, regimes)


def _advance(modes, mode, x, wa, wb, h, t0, events, grazings):
    """One sample step from x with inputs wa -> wb, cut at every event inside it. The
    elements that change at the same instant (a leaf's sliders sticking together) change
    together; one that would change back at the very instant it changed (a grazing
    touch: its threshold's rate is zero there) keeps its new regime to the step's end
    (listed in ``grazings``: an error of at most one step for it)."""
    done, names, last = 0.0, [], {}
    flags = np.zeros(len(modes.elements), dtype=np.int8)  # 1 just changed, 2 held
    for _ in range(MAX_EVENTS_PER_STEP):
        rest = h - done
        x_end = None
        if done == 0.0:  # the end as the quiet steps saw it
            phi, g0, g1 = modes.step(mode, rest)
            x_end = phi @ x + g0 @ wa + g1 @ wb
        hit = modes.locate(mode, x, x_end, wa, wb, rest, flags)
        if hit is False:  # no modal form: by the exponential
            x_end = modes.state_at(mode, x, wa, wb, rest, rest) if x_end is None else x_end
            hit = _first_event(modes, mode, x, wa, wb, rest, x_end, flags)
        if hit is None or hit[0] is None:
            return (x_end if hit is None else hit[1]), mode
        tau, changed, x = hit
        wa, done = wa + (wb - wa) * (tau / rest), done + tau
        z = np.concatenate([x, wa])  # on the threshold: the side it crosses to from here
        new = {j: modes.elements[j].after(mode[j], z) for j in changed}
        mode = list(mode)
        for j, r in new.items():
            mode[j] = r
        mode = tuple(mode)
        flags[flags == 1] = 0
        flags[changed] = 1
        for j in changed:
            if j in last and done - last[j] <= 1e-9 * h:  # back again at once: grazing
                flags[j] = 2
                grazings.append((t0 + done, modes.elements[j].name))
            last[j] = done
        events += [(t0 + done, modes.elements[j].name, new[j]) for j in changed]
        names += [modes.elements[j].name for j in changed]
    chatter = ", ".join(dict.fromkeys(names))
    raise AnalysisInputError(f"more than {MAX_EVENTS_PER_STEP} changes of the nonlinear "
                             f"elements in one step at t = {t0:.6g} s ({chatter}): an element "
                             "chatters on its threshold; accepted: a smaller time step")


def _first_event(modes, mode, x, wa, wb, h, x_end, flags):
    """(tau, elements, x(tau)) of the earliest change within (0, h] and every element that
    changes then (within 1e-9 of the step), or None, by the matrix exponential (a mode
    without a modal form); ``flags`` as :func:`mixervib.linear.kernels.locate` takes them."""
    from scipy.optimize import brentq  # this search only: scipy.optimize off the import path

    crossed = [j for j in modes.crossed(mode, np.concatenate([x_end, wb])) if flags[j] != 2]
    if not crossed:
        return None

    def g(tau, j):
        z = np.concatenate([modes.state_at(mode, x, wa, wb, h, tau), wa + (wb - wa) * (tau / h)])
        return modes.elements[j].switch(mode[j], z)

    taus = {}
    for j in crossed:
        start = 0.0 if flags[j] == 1 else g(0.0, j)
        a = 0.0 if start > 0.0 else 1e-9 * h  # just changed here: look past it
        if start < 0.0:  # already past its threshold: change now
            taus[j] = 0.0
        elif g(a, j) < 0.0:
            taus[j] = a
        elif g(h, j) >= 0.0:  # crossed by the step's own matrices, not yet here: the end
            taus[j] = h
        else:
            taus[j] = brentq(g, a, h, args=(j,), xtol=1e-12 * h, rtol=4 * np.finfo(float).eps)
    first = min(taus.values())
    changed = sorted(j for j, t in taus.items() if t <= first + 1e-9 * h)
    return first, changed, modes.state_at(mode, x, wa, wb, h, first)
