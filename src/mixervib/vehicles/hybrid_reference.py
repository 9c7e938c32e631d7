"""The nonlinear truck integrated by scipy's ``solve_ivp``, for the tests and the bench:
the equations written out (:func:`mixervib.vehicles.reference.nonlinear_rhs`: tyres that
lift off, stops, asymmetric dampers, leaf sliders) and, optionally, the seat's IFF loop
with its integrator clamped at the actuator's force limit and the actuator's stroke ends.
Nothing of the switched integrator is used: the sliders' stick and slip and the clamp's
hold and release are solve_ivp's own terminal events, the integration restarted in the
new mode at each (a *hybrid* solution); the contacts and dampers switch inside the
right-hand side (solve_ivp steps across them, ``max_step`` one sample).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from mixervib.vehicles.leaf import iwan_from_fancher
from mixervib.vehicles.reference import nonlinear_rhs, reference_model, slider_events


@dataclass(frozen=True)
class IFFLoop:
    """The seat's IFF loop as the file gives it: the leg's deflection vector ``d`` (its
    part's rise), spring ``k`` N/m and damper ``c`` N s/m, the gain g and leak rad/s, the
    force limit N and the stroke m (its ends ``k_end`` N/m stiff, outside the sensor)."""

    d: np.ndarray
    k: float
    c: float
    gain: float
    leak: float
    limit: float
    stroke: float
    k_end: float


def seat_iff(text: str, gain: float, leak: float, end_factor: float = 50.0) -> IFFLoop:
    """The seat suspension's IFF loop from the vehicle file's text."""
    d, tab = reference_model(text, "full", links=True)["seat.suspension"]
    return IFFLoop(d, tab["k_n_m"], tab["c_n_s_m"], gain, leak, tab["actuator_force_max_n"],
                   tab["actuator_stroke_mm"] * 1e-3, end_factor * tab["k_n_m"])


def leaves_of(text: str) -> list[tuple]:
    """(d, [(k N/m, slip N), ...]) of each leaf pack with friction in the file's text: its
    deflection vector and the Iwan elements fitted to its Fancher parameters."""
    links = reference_model(text, "full", links=True)
    return [(d, iwan_from_fancher(tab["friction_kn"] * 1e3, tab["friction_beta_mm"] * 1e-3))
            for d, tab in links.values() if "friction_kn" in tab]


def hybrid_solution(car, t, u, *, stops=(), dampers=(), leaves=(), iff: IFFLoop | None = None,
                    method: str = "Radau", rtol: float = 1e-10, atol: float = 1e-13):
    """The states [q, q', slider positions, (the IFF integrator)] at the samples ``t``, the
    road ``u`` (inputs, samples) held linearly between them; from rest, every slider stuck
    and the integrator free."""
    rhs0, _ = nonlinear_rhs(car, t, u, stops, dampers, leaves)
    n = car.model.M.shape[0]
    Minv = np.linalg.inv(car.model.M)
    flat = [(d, k) for d, e in leaves for k, _ in e]
    slips = [s for _, e in leaves for _, s in e]
    n_s = len(flat)

    def rhs(tt, s, modes, clamp):
        out = rhs0(tt, s[:2 * n + n_s], modes)
        if iff is not None:
            rise, xi = iff.d @ s[:n], s[-1]
            end = iff.k_end * (max(0.0, rise - iff.stroke) + min(0.0, rise + iff.stroke))
            out[n:2 * n] += Minv @ (iff.d * (-iff.gain * xi - end))
            out = np.append(out, 0.0 if clamp else _free(iff, s, n))
        return out

    modes, clamp = [0] * n_s, 0
    state, t0, cols, first = np.zeros(2 * n + n_s + (iff is not None)), t[0], [], True
    while True:
        events = slider_events(leaves, n, modes) + _clamp_events(iff, n, clamp)
        grid = t[t >= t0] if first else t[t > t0]
        first = False
        sol = solve_ivp(lambda tt, s, m=tuple(modes), c=clamp: rhs(tt, s, m, c), (t0, t[-1]),
                        state, method=method, rtol=rtol, atol=atol, t_eval=grid,
                        events=events, max_step=t[1] - t[0])
        if not sol.success:
            raise RuntimeError(f"solve_ivp: {sol.message}")
        cols.append(np.asarray(sol.y).reshape(state.size, -1))
        hit = [j for j, te in enumerate(sol.t_events) if te.size]
        if not hit:
            break
        j = min(hit, key=lambda j: sol.t_events[j][0])
        t0, state = sol.t_events[j][0], sol.y_events[j][0]
        i = getattr(events[j], "slider", None)
        if i is None:  # the clamp holds or lets go
            clamp = 0 if clamp else int(np.sign(-iff.gain * state[-1]))
        else:
            d, k = flat[i]
            modes[i] = 0 if modes[i] else int(np.sign(k * (d @ state[:n] - state[2 * n + i])))
        _settle(modes, state, flat, slips, n)
    y = np.hstack(cols)
    assert y.shape[1] == t.size
    return y


def _free(iff: IFFLoop, s, n: int) -> float:
    """The integrator's rate were it free: the leg's force F = -k d.q - c d.q' - g xi
    (the actuator's own force in the leg), less the leak."""
    q, v, xi = s[:n], s[n:2 * n], s[-1]
    return -iff.k * (iff.d @ q) - iff.c * (iff.d @ v) - iff.gain * xi - iff.leak * xi


def _clamp_events(iff, n: int, clamp: int) -> list:
    """The clamp's terminal events: a free integrator is clamped when its force -g xi
    reaches +-limit; a clamped one lets go when it would pull the force back inside."""
    if iff is None:
        return []
    if clamp == 0:
        out = [lambda tt, s, a=a: iff.limit - a * (-iff.gain * s[-1]) for a in (1.0, -1.0)]
    else:
        out = [lambda tt, s: clamp * (-iff.gain) * _free(iff, s, n)]
    for e in out:
        e.terminal, e.direction = True, -1
    return out


def _settle(modes, state, flat, slips, n):
    """Other sliders that change with the one whose event ended the segment (a common
    reversal sticks every slider of a leaf; a symmetric bogie's two packs slip together):
    an event at the segment's start would not be seen by solve_ivp."""
    for i, (d, k) in enumerate(flat):
        rate = d @ state[n:2 * n]
        force = k * (d @ state[:n] - state[2 * n + i])
        if modes[i] and modes[i] * rate < 1e-9:  # m/s
            modes[i] = 0
        elif not modes[i] and abs(force) > slips[i] * (1 - 1e-9) and force * rate > 0 \
                and abs(rate) > 1e-9:
            modes[i] = int(np.sign(force))
