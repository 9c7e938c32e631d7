"""What the IFF loop does for the driver: transmissibility, settling, actuator demand.

Also the two references a seat designer compares IFF with: the passive seat damper
that minimises the same peak, and ideal skyhook damping (F_a = -c_sky x_P').
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from mixervib.control.iff import (
    ACTUATOR_OUTPUT,
    IFFController,
    check_leg,
    closed_loop,
    closed_loop_affine,
    iff_controller,
    loop_matrices,
)
from mixervib.control.rootlocus import ORIGIN_TOL, damping_ratio, track
from mixervib.control.stability import eigen_rounding, stability, stable_stack  # noqa: F401
from mixervib.display import Result
from mixervib.errors import AnalysisInputError
from mixervib.linear.feedback import Controller, feedback, feedback_matrices
from mixervib.linear.frequency import frequency_response
from mixervib.linear.inputs import input_terms
from mixervib.linear.modal import modes
from mixervib.linear.peaks import WINDOW_POINTS, peak_of
from mixervib.linear.residues import decomposed
from mixervib.linear.signals import bump
from mixervib.linear.statespace import StateSpace
from mixervib.linear.time import simulate, time_grid
from mixervib.plotting.control import iff_performance_plot
from mixervib.vehicles.halfcar import HalfCar

REFERENCE_BUMP = {"height_m": 0.05, "length_m": 0.5, "speed_m_s": 10.0, "duration_s": 8.0,
                  "dt_s": 5.0e-4}
"""The bump after which settling times are measured: a half-sine on the road (rear
tyre delayed by wheelbase / speed), seat displacement, 2 % band of its peak."""

WINDOW = (0.5, 2.0)
"""The peak-reduction window, in multiples of the seat mode's natural frequency (the
paper's mode 1; on a real truck the body's bounce and pitch lie below it)."""


@dataclass(frozen=True)
class ActuatorLimits:
    """Force and stroke limits of the seat actuator (N, m).

    The default is an assumption, not a datasheet: a large moving-coil voice-coil
    actuator of the size of the biggest catalogue units (for example BEI Kimco's
    LA-series), 1,000 N peak for a few seconds, 300 N continuous, +-15 mm stroke.
    Give your unit's values for a real design.
    """

    name: str = "assumed large moving-coil voice-coil actuator (BEI Kimco LA-series class)"
    peak_force_n: float = 1000.0
    continuous_force_n: float = 300.0
    stroke_m: float = 0.015

    def __post_init__(self):
        for field in ("peak_force_n", "continuous_force_n", "stroke_m"):
            v = getattr(self, field)
            if not (isinstance(v, int | float) and np.isfinite(v) and v > 0):
                raise AnalysisInputError(f"actuator {field} = {v!r}; accepted: a number > 0")


def leg_dof(car, leg: str = "seat") -> str:
    """The DOF the leg moves: its part's (vertical) first DOF; ``seat`` for the seat."""
    part = car.leg_part(leg) if hasattr(car, "leg_part") else "seat"
    return next(d for d in car.dofs if d == part or d == f"{part}_bounce")


def seat_window(car: HalfCar, leg: str = "seat") -> tuple[int, float, float, float]:
    """The leg's mode (1-based index, the mode with the largest share of kinetic energy
    in the DOF the leg moves: the seat's mode for the seat leg), its natural frequency
    (rad/s) and the peak window [0.5, 2] x that."""
    m = modes(car)
    k = m.find(leg_dof(car, leg))
    w = float(m.omega_rad_s[k])
    return k + 1, w, WINDOW[0] * w, WINDOW[1] * w


def peak_in_window(ss: StateSpace, lo: float, hi: float, n: int = WINDOW_POINTS, *,
                   output: str = "seat_disp", input: str = "road_heave") -> tuple[float, float]:
    """max |H| over [lo, hi] rad/s and where: the one peak search of the engine
    (:func:`mixervib.linear.peaks.window_peak`: a log grid, then golden section)."""
    weights = {}
    for idx, gain, delay in input_terms(ss, input):
        if delay:
            raise AnalysisInputError(f"input {input!r} is delayed: a peak search needs an "
                                     "input without delay (road_heave, or one tyre)")
        weights[ss.inputs[idx]] = weights.get(ss.inputs[idx], 0.0) + gain
    return peak_of(ss, lo, hi, output, weights, n)


def stable_gains(ss: StateSpace, gains, *, sensor: str = "total", leak_rad_s: float = 0.0,
                 leg: str = "seat") -> np.ndarray:
    """Is the IFF loop stable at each gain? ``stability(closed_loop(ss, IFFController(g,
    sensor, leak_rad_s, leg)))["stable"]`` for every g of ``gains`` (rad/s), from one
    stacked eigen-decomposition of the closed loops (the engine's feedback matrices with a
    gain per system, :func:`~mixervib.control.stability.stable_stack`)."""
    g = np.asarray(gains, dtype=float).ravel()
    for extreme in (g.min(), g.max()) if g.size else ():
        IFFController(float(extreme), sensor, leak_rad_s, leg)  # the gain's range, one line
    loop_matrices(ss, sensor, leg)  # the sensor's checks
    ctrl = IFFController(1.0, sensor, leak_rad_s, leg)
    A, B, _, _ = feedback_matrices(ss.A, ss.B, ss.C, ss.D,
                                   ss.input_index(ctrl.actuator_input),
                                   ss.output_index(ctrl.sensor_output),
                                   iff_controller(g, leak_rad_s))
    return stable_stack(A, B, *decomposed(A))


def skyhook_closed_loop(ss: StateSpace, c_sky: float, leg: str = "seat") -> StateSpace:
    """Ideal skyhook: F_a = -c_sky v (N s/m), v the absolute velocity of the leg's moving
    end (the seat's, x_P', for the seat leg), fed back to the leg's actuator (one
    :func:`~mixervib.linear.feedback.feedback`, a static controller)."""
    check_leg(ss, leg)
    name = f"{leg}_vel"
    v = ss.output_index(name)
    if np.any(ss.D[v]) or np.any(ss.D_dot[v]):
        raise AnalysisInputError(f"skyhook needs {name} without feedthrough")
    return feedback(ss, name, f"{leg}_actuator", Controller.static(-c_sky, ACTUATOR_OUTPUT))


def bump_response(ss: StateSpace, outputs, bump_spec: dict | None = None):
    """Response to the reference bump (or ``bump_spec``) on the road, rear delayed."""
    b = {**REFERENCE_BUMP, **(bump_spec or {})}
    t = time_grid(b["duration_s"], b["dt_s"])
    return simulate(ss, t, {"road": bump(b["height_m"], b["length_m"], b["speed_m_s"])},
                    outputs=outputs, speed_m_s=b["speed_m_s"])


def mode_shifts(ss: StateSpace, controller: IFFController, n_gains: int = 80) -> list[dict]:
    """Each open-loop mode's pole followed continuously from g = 0 to the controller's gain."""
    lm = loop_matrices(ss, controller.sensor, controller.leg)
    g, sign = abs(controller.gain), np.sign(controller.gain) or 1.0
    gains = (np.concatenate([[0.0], np.geomspace(min(1e-3, g * 1e-3), g, n_gains)])
             if g > 0 else np.zeros(2))
    A0, E = closed_loop_affine(lm, controller.leak_rad_s)  # closed_loop_matrix, bit for bit
    branches = track(lambda x: A0 + (sign * x) * E, gains).branches
    start, end = branches[:, 0], branches[:, -1]
    up = np.flatnonzero(start.imag > 1e-9 * np.maximum(1.0, np.abs(start)))
    up = up[np.argsort(np.abs(start[up]))]
    out = []
    for mode, b in enumerate(up, 1):
        out.append({"mode": mode, "omega_open_rad_s": float(abs(start[b])),
                    "omega_closed_rad_s": float(abs(end[b])),
                    "zeta_open": float(damping_ratio(start[b])),
                    "zeta_closed": float(damping_ratio(end[b])),
                    "omega_change_percent": float(100 * (abs(end[b]) / abs(start[b]) - 1))})
    return out


def _secs(x) -> str:
    return "not settled" if x is None else f"{x:.3g} s"


def _poles(A: np.ndarray) -> list[dict]:
    ev = np.linalg.eigvals(A)
    ev = ev[(ev.imag >= 0) & (np.abs(ev) > ORIGIN_TOL)]
    ev = ev[np.argsort(np.abs(ev))]
    return [{"omega_rad_s": float(abs(p)), "zeta": float(damping_ratio(p)),
             "re": float(p.real), "im": float(p.imag)} for p in ev]


@dataclass(frozen=True, eq=False, repr=False)
class IFFPerformance(Result):
    """IFF at one gain against the passive seat (see :func:`iff_performance`)."""

    gain: float
    sensor: str
    leak_rad_s: float
    stable: bool
    stability: dict
    mode1_rad_s: float
    seat_mode: int
    seat_mode_rad_s: float
    window_rad_s: tuple[float, float]
    peak_passive: float
    peak_active: float
    peak_reduction_db: float
    settling_time_passive_s: float | None
    settling_time_active_s: float | None
    poles: list
    mode_shifts: list
    max_actuator_force_n: float
    max_stroke_m: float
    actuator: ActuatorLimits
    bump_height_m: float
    omega_rad_s: np.ndarray
    T_passive: np.ndarray
    T_active: np.ndarray
    t_s: np.ndarray
    seat_passive: np.ndarray
    seat_active: np.ndarray
    leg: str = "seat"
    window_mode: int | None = None
    window_dof: str = "seat"

    @property
    def force_limit_bump_m(self) -> float:
        """Bump height (m) at which the actuator force reaches its peak rating."""
        return self.bump_height_m * self.actuator.peak_force_n / max(self.max_actuator_force_n,
                                                                     1e-300)

    @property
    def stroke_limit_bump_m(self) -> float:
        """Bump height (m) at which the seat's relative stroke reaches the actuator's."""
        return self.bump_height_m * self.actuator.stroke_m / max(self.max_stroke_m, 1e-300)

    def to_dict(self) -> dict:
        return {
            "gain": self.gain, "sensor": self.sensor, "leak_rad_s": self.leak_rad_s,
            "stable": self.stable, "stability": self.stability,
            "mode1_rad_s": self.mode1_rad_s, "seat_mode": self.seat_mode,
            "seat_mode_rad_s": self.seat_mode_rad_s, "window_rad_s": list(self.window_rad_s),
            "peak_passive": self.peak_passive, "peak_active": self.peak_active,
            "peak_reduction_db": self.peak_reduction_db,
            "settling_time_passive_s": self.settling_time_passive_s,
            "settling_time_active_s": self.settling_time_active_s,
            "poles": self.poles, "mode_shifts": self.mode_shifts,
            "max_actuator_force_n": self.max_actuator_force_n,
            "max_stroke_m": self.max_stroke_m, "bump_height_m": self.bump_height_m,
            "actuator": {"name": self.actuator.name,
                         "peak_force_n": self.actuator.peak_force_n,
                         "continuous_force_n": self.actuator.continuous_force_n,
                         "stroke_m": self.actuator.stroke_m},
            "force_limit_bump_m": self.force_limit_bump_m,
            "stroke_limit_bump_m": self.stroke_limit_bump_m,
            "leg": self.leg, "window_dof": self.window_dof,
            "window_mode": self.window_mode or self.seat_mode,
        }

    def describe_controller(self) -> str:
        ctrl = "g/s" if self.leak_rad_s == 0 else f"g/(s + {self.leak_rad_s:g})"
        where = "" if self.leg == "seat" else f" on the {self.leg} leg"
        return f"IFF ({self.sensor} force){where}, F_a = -{ctrl} F, g = {self.gain:g} rad/s"

    def summary(self) -> str:
        """The result in words, as the command line prints it."""
        st = self.stability
        head = self.describe_controller()
        if not self.stable:
            return (f"{head}: UNSTABLE (largest real part of a pole {st['max_real_part']:.4g} "
                    f"1/s, above its rounding bound {st['rounding_bound']:.2g} 1/s)")
        verdict = "stable"
        if st.get("within_rounding"):
            verdict += (f" (the slowest poles lie within {st['rounding_bound']:.2g} 1/s of the "
                        "axis, the eigenvalues' rounding at this gain: stable as the theory "
                        "says, not measurable beyond)")
        mode = self.window_mode or self.seat_mode
        which = f"mode {mode} at {self.window_rad_s[0] / WINDOW[0]:.4g} rad/s" + (
            "" if mode == 1 else f" (mode 1, at {self.mode1_rad_s:.4g} rad/s, lies below)")
        whose = "the seat's mode" if self.window_dof == "seat" else (
            f"the {self.window_dof} mode, ground to seat")
        return "\n".join([
            f"{head}: {verdict}",
            f"  peak reduction at {whose}, {which}: {self.peak_reduction_db:.2f} dB",
            f"  seat settling after the bump: {_secs(self.settling_time_passive_s)} passive, "
            f"{_secs(self.settling_time_active_s)} active",
            f"  actuator: {self.max_actuator_force_n:.4g} N peak, stroke "
            f"{1e3 * self.max_stroke_m:.4g} mm for a {1e3 * self.bump_height_m:g} mm bump "
            f"(limits {self.actuator.peak_force_n:g} N, {1e3 * self.actuator.stroke_m:g} mm)"])

    def headline(self) -> str:
        if not self.stable:
            return f"{self.describe_controller()}: UNSTABLE"
        return (f"{self.describe_controller()}: {self.peak_reduction_db:.3g} dB less at "
                f"{'the seat' if self.window_dof == 'seat' else self.window_dof}'s mode "
                f"(mode {self.window_mode or self.seat_mode})")

    def plot(self, ax=None):
        """The paper's Fig. 7: transmissibility and the seat after the bump."""

        return iff_performance_plot(self, ax=ax)


def iff_performance(car: HalfCar, controller: IFFController, *,
                    actuator: ActuatorLimits | None = None,
                    bump_spec: dict | None = None) -> IFFPerformance:
    """IFF at ``controller.gain`` against the passive seat.

    Peak reduction: 20 log10(max |T_passive| / max |T_active|), T the ground (both
    tyres) to seat displacement transmissibility, maxima over [0.5, 2] x the natural
    frequency of the seat's mode (:func:`seat_window`; the paper's mode 1). Settling
    times: 2 % band after the reference bump. Actuator
    demand: peak |F_a| and peak seat stroke |x_P - x_mount| during that bump.
    An unstable loop gets no time response (its settling time is None).
    """
    actuator = actuator or ActuatorLimits()
    ss = car.state_space()
    cl = closed_loop(ss, controller)
    stab = stability(cl.A, cl.B)
    seat_mode, ws_seat, _, _ = seat_window(car)
    window_mode, ws, lo, hi = seat_window(car, controller.leg)
    w1 = float(modes(car).omega_rad_s[0])
    peak_p, _ = peak_in_window(ss, lo, hi)
    w = np.geomspace(0.1 * ws, 50 * ws, 1500)
    Tp = frequency_response(ss, "road_heave", "seat_disp", w).mag()
    if stab["stable"]:
        peak_a, _ = peak_in_window(cl, lo, hi)
        Ta = frequency_response(cl, "road_heave", "seat_disp", w).mag()
    else:
        peak_a, Ta = float("inf"), np.full_like(w, np.inf)
    b = {**REFERENCE_BUMP, **(bump_spec or {})}
    passive = bump_response(ss, ["seat_disp"], b)
    ts_p = passive.settling_time("seat_disp", reference="peak")
    stroke_out = f"{controller.leg}_rel_disp"
    if stab["stable"]:
        active = bump_response(cl, ["seat_disp", stroke_out, ACTUATOR_OUTPUT], b)
        ts_a = active.settling_time("seat_disp", reference="peak")
        f_max = float(np.max(np.abs(active[ACTUATOR_OUTPUT])))
        stroke = float(np.max(np.abs(active[stroke_out])))
        seat_a = active["seat_disp"]
        reduction = float(20 * np.log10(peak_p / peak_a))
    else:
        ts_a, f_max, stroke, reduction = None, float("inf"), float("inf"), float("-inf")
        seat_a = np.full_like(passive.t_s, np.nan)
    return IFFPerformance(
        controller.gain, controller.sensor, controller.leak_rad_s, stab["stable"], stab, w1,
        seat_mode, ws_seat, (lo, hi), peak_p, peak_a, reduction, ts_p, ts_a, _poles(cl.A),
        mode_shifts(ss, controller) if stab["stable"] else [], f_max, stroke, actuator,
        b["height_m"], w, Tp, Ta, passive.t_s, passive["seat_disp"], seat_a,
        controller.leg, window_mode, leg_dof(car, controller.leg),
    )


def iff(car: HalfCar, gain: float, *, sensor: str = "total", leak_rad_s: float = 0.0,
        actuator: ActuatorLimits | None = None, leg: str = "seat") -> IFFPerformance:
    """IFF of a leg (the seat's by default) at ``gain`` (rad/s) against the passive truck:
    ``mv.iff(car, 20)`` (see :func:`iff_performance`)."""
    return iff_performance(car, IFFController(gain, sensor, leak_rad_s, leg),
                           actuator=actuator)


def skyhook(ss: StateSpace, c_sky: float, leg: str = "seat") -> StateSpace:
    """The skyhook closed loop (N s/m); see :func:`skyhook_closed_loop`."""
    return skyhook_closed_loop(ss, c_sky, leg)


def passive_optimum(car: HalfCar) -> dict:
    """The seat damper that minimises the same peak (the seat mode's window, as IFF).

    Searched between 1 % and 200 % of critical damping of the seat on a rigid base; the
    damper is the half-car's c_P or a vehicle's seat damping (``car.seat_damping``).
    """
    name, k, m = car.seat_damping, car.seat_stiffness(), car.seat_mass()
    c_crit = 2 * np.sqrt(k * m)
    _, _, lo, hi = seat_window(car)

    def peak(log_c):
        return peak_in_window(car.with_values({name: 10.0**log_c}).state_space(), lo, hi,
                              201)[0]

    res = minimize_scalar(peak, bounds=(np.log10(0.01 * c_crit), np.log10(2.0 * c_crit)),
                          method="bounded", options={"xatol": 1e-4})
    c_opt = float(10.0**res.x)
    base = peak_in_window(car.state_space(), lo, hi)[0]
    best = peak_in_window(car.with_values({name: c_opt}).state_space(), lo, hi)[0]
    at_bound = bool(res.x > np.log10(2.0 * c_crit) - 1e-3)
    return {"c_P_opt": c_opt, "parameter": name, "zeta_seat": c_opt / c_crit, "peak": best,
            "peak_reduction_db": float(20 * np.log10(base / best)), "at_search_bound": at_bound}


def transmissibility_at(ss: StateSpace, omegas) -> list[float]:
    """|ground-to-seat| at the given frequencies (rad/s)."""
    return frequency_response(ss, "road_heave", "seat_disp", np.asarray(omegas)).mag().tolist()

