"""The driver's ride: the truck on an ISO 8608 road, with engine and drum, per ISO 2631-1.

Two routes to the same a_w, both offered and cross-checked by the tests:

- ``spectral``: output PSD = |H_F + H_R e^(-j w L / v)|^2 G_z(f) for the road (the rear
  tyre runs on the same profile L / v later, so the front-rear cross-spectrum is
  exact), G_z(f) = G_d(f / v) / v the road's PSD in time; plus the mean square of each
  engine and drum harmonic; then weighted and integrated. The VDV is the standard's
  estimate eVDV = 1.4 a_w T^(1/4) (Gaussian vibration); peaks and maxima need the time
  route and are null here.
- ``time``: the road generated as a profile (sum of sinusoids, seeded), both tyres
  driven with the wheelbase delay, the engine and drum forces added, the response
  simulated by exact discretisation at 2 kHz, weighted by the digital Wk (0.07 dB
  from the analogue in band at 2 kHz), the first 5 s discarded (start-up).

Both cover the same spatial band, 0.011 cycles/m (ISO 8608's lower limit) up. Any
vehicle: every tyre gets the road at its own x (the delays between all axles). A spatial
vehicle runs on two tracks with a coherence between them (:mod:`mixervib.excitation.
tracks`): the spectral route adds |H_road|^2 G (1 + gamma) / 2 + |H_roll|^2 G (1 - gamma)
/ 2, the time route drives the left and right tyres with the two generated tracks. Where
the vehicle gives the seat's fore-aft and lateral accelerations, they are weighted too
(:mod:`mixervib.comfort.ride_result`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from mixervib.comfort import metrics
from mixervib.comfort.equivalent import check_nonlinear, equivalent_vehicle
from mixervib.comfort.options import CONTROLS, GD_N0_RANGE, METHODS
from mixervib.comfort.ride_result import (
    AXES,
    GAIN_UNITS,
    Axis,
    RideResult,
    governing,
    nonlinear_summary,
)
from mixervib.comfort.weighting import WEIGHTINGS, weight_signal
from mixervib.control.iff import IFFController, closed_loop
from mixervib.control.performance import skyhook_closed_loop
from mixervib.errors import AnalysisInputError
from mixervib.excitation.road import class_level, iso8608_profile, road_psd
from mixervib.excitation.sources import Drum, Engine, harmonic_signal
from mixervib.excitation.tracks import Coherence, TwoTrackProfile, two_track_profile
from mixervib.linear.frequency import frequency_response
from mixervib.linear.inputs import input_names
from mixervib.linear.time import simulate, time_grid
from mixervib.vehicles.nonlinear import (
    simulate_nonlinear,
    tyre_load_name,
)

N_MIN = 0.011  # cycles/m
FS_TIME_HZ = 2000.0
SETTLE_S = 5.0
DEFAULT_GAINS = {"none": 0.0, "iff": 20.0, "skyhook": 2000.0}
"""Gain of each controller when none is given: IFF g in rad/s (the paper's), skyhook
c_sky in N s/m."""
SKYHOOK_MAX = 1.0e6  # N s/m


def _system(car, control: str, gain: float, leg: str):

    ss = car.state_space()
    if control == "none":
        return ss
    if control == "iff":
        return closed_loop(ss, IFFController(gain, leg=leg))
    if control == "skyhook":
        if not (math.isfinite(gain) and 0 <= gain <= SKYHOOK_MAX):
            raise AnalysisInputError(f"gain = {gain!r} N s/m; accepted: 0 to {SKYHOOK_MAX:g} "
                                     "N s/m for skyhook")
        return skyhook_closed_loop(ss, gain, leg)
    raise AnalysisInputError(f"control = {control!r}; accepted: {', '.join(CONTROLS)}")


def ride(car, road_class: str = "C", speed_kmh: float = 60.0, *, duration_s: float = 60.0,
         seed: int = 0, engine_rpm: float | None = None, drum_rpm: float | None = None,
         control: str = "none", gain: float | None = None, method: str = "spectral",
         exposure_h: float = 8.0, gd_n0: float | None = None, engine: Engine | None = None,
         drum: Drum | None = None, speed_end_kmh: float | None = None,
         profile=None, leg: str = "seat", coherence: Coherence | None = None,
         nonlinear: Sequence[str] = (), integrator: str = "hermite") -> RideResult:
    """The driver's whole-body vibration for one road, speed and controller.

    Parameters
    ----------
    car : HalfCar or Vehicle
    road_class : str
        ISO 8608 class A to H (or give ``gd_n0``, m^3).
    speed_kmh : float
        Truck speed, km/h, 1 to 120.
    duration_s : float
        Length of the record (time route) or of the exposure sample for eVDV, s.
    engine_rpm, drum_rpm : float, optional
        Add the engine's second-order force and the drum's unbalance at these speeds.
    control : {"none", "iff", "skyhook"}
        The controller of the actuator leg ``leg`` (the seat's by default); ``gain`` is g
        (rad/s) for IFF, c_sky (N s/m) for skyhook (default :data:`DEFAULT_GAINS`).
    method : {"spectral", "time"}
    exposure_h : float
        Hours a day for A(8) and the daily VDV.
    engine, drum : Engine, Drum, optional
        Fully specified sources (instead of ``engine_rpm`` / ``drum_rpm``).
    speed_end_kmh : float, optional
        Time route: the speed changes linearly from ``speed_kmh`` to this over the run.
    profile : RoadProfile or TwoTrackProfile, optional
        Time route: a measured road (``read_profile_csv``, ``read_two_track_csv``)
        instead of the ISO 8608 class.
    coherence : Coherence, optional
        A spatial vehicle's two tracks (default: the isotropic road's).
    nonlinear : sequence of str
        Time route: the nonlinear elements (:data:`mixervib.vehicles.nonlinear.ELEMENTS`):
        tyres that lift off, stops, asymmetric dampers, leaf friction, and (with
        ``control="iff"``) the actuator's saturation with anti-windup.
    integrator : {"hermite", "exact"}
        Time route with ``nonlinear``: :data:`mixervib.vehicles.nonlinear.INTEGRATORS`.
    """
    gain, level = _checked(method, speed_kmh, duration_s, exposure_h, control, gain, gd_n0,
                           road_class, speed_end_kmh, profile)
    check_nonlinear(nonlinear, method, control, int((duration_s + SETTLE_S) * FS_TIME_HZ) + 1)
    spatial = "road_roll" in input_names(car.state_space())
    if coherence is not None and not spatial:
        raise AnalysisInputError("coherence needs a spatial vehicle (two wheel tracks); this "
                                 "one is planar: one profile under every tyre")
    engine = engine or (Engine(engine_rpm) if engine_rpm is not None else None)
    drum = drum or (Drum(drum_rpm) if drum_rpm is not None else None)
    harmonics = [h for src in (engine, drum) if src is not None for h in src.harmonics()]
    tracks = _Tracks(coherence or Coherence(), track_width(car)) if spatial else None
    equivalent = None
    if method == "spectral" and nonlinear:
        car, equivalent = equivalent_vehicle(
            car, lambda c: _system(c, control, gain, leg),
            lambda sys_, outs_: _spectra(sys_, speed_kmh / 3.6, level, outs_, tracks)[:2],
            nonlinear)
    system = _system(car, control, gain, leg)
    outs = _outputs(system)
    f, psd, w2 = _spectra(system, speed_kmh / 3.6, level, outs, tracks)
    run = _Run(method, road_class if gd_n0 is None else None, float(speed_kmh),
               float(duration_s), control, float(gain), float(exposure_h), level, leg,
               None if tracks is None else tracks.describe(), tuple(nonlinear), integrator)
    if method == "spectral":
        result = _spectral(run, system, harmonics, f, psd, w2, outs)
        return result if equivalent is None else replace(
            result, nonlinear={"nonlinear": list(nonlinear), **equivalent})
    return _time(run, car, system, harmonics, outs, f, w2 * psd["seat_acc"], seed,
                 speed_end_kmh, gd_n0, profile, tracks)


@dataclass(frozen=True)
class _Tracks:
    """A spatial vehicle's two tracks: their coherence and distance apart (m)."""

    coherence: Coherence
    width_m: float

    def describe(self) -> str:
        return f"{self.width_m:.3g} m apart, coherence {self.coherence.describe()}"


def track_width(car) -> float:
    """The distance between the left and right tracks, m: the mean over the axles of the
    distance between their left and right tyres."""
    widths = []
    tyres = car.tyres()
    for t in tyres:
        if t.side == "left":
            right = [u for u in tyres if u.side == "right" and u.x_m == t.x_m]
            if right:
                widths.append(t.y_m - right[0].y_m)
    return float(np.mean(widths)) if widths else 0.0


def _outputs(system) -> list[str]:
    """The seat, the floor under it, every suspension's deflection, the horizontal axes and
    the actuator force, as the system has them."""
    outs = ["seat_acc", "seat_mount_acc", "seat_disp"]
    outs += [o for o in system.outputs if o.endswith("_susp_defl")]
    outs += [o for o in ("seat_acc_x", "seat_acc_y", "actuator_force") if o in system.outputs]
    return outs


def _number_in(name: str, value, lo: float, hi: float, unit: str, lo_open: bool = False):
    ok = isinstance(value, int | float) and not isinstance(value, bool) \
        and math.isfinite(value) and (lo < value if lo_open else lo <= value) and value <= hi
    if not ok:
        rel = "above " if lo_open else ""
        raise AnalysisInputError(f"{name} = {value!r} {unit}; accepted: {rel}{lo:g} to {hi:g} "
                                 f"{unit}")


def _checked(method, speed_kmh, duration_s, exposure_h, control, gain, gd_n0, road_class,
             speed_end_kmh, profile) -> tuple[float, float]:
    """Every option checked before any work; returns the gain and the road's G_d(n0)."""
    if method not in METHODS:
        raise AnalysisInputError(f"method = {method!r}; accepted: {', '.join(METHODS)}")
    _number_in("speed", speed_kmh, 1, 120, "km/h")
    _number_in("duration", duration_s, 1, 36000, "s")
    _number_in("exposure", exposure_h, 0, 24, "h", lo_open=True)
    if control not in CONTROLS:
        raise AnalysisInputError(f"control = {control!r}; accepted: {', '.join(CONTROLS)}")
    if gd_n0 is not None:
        lo, hi = GD_N0_RANGE
        if isinstance(gd_n0, bool) or not isinstance(gd_n0, int | float) \
                or not math.isfinite(gd_n0) or not lo <= gd_n0 <= hi:
            raise AnalysisInputError(f"G_d(n0) = {gd_n0!r} m^3; accepted: {lo:g} to {hi:g} "
                                     "m^3 (ISO 8608 classes: 16e-6 to 0.26 m^3)")
    level = class_level(road_class) if gd_n0 is None else gd_n0
    if method == "spectral" and (speed_end_kmh is not None or profile is not None):
        raise AnalysisInputError("a varying speed or a measured profile needs method 'time' "
                                 "(the spectral route needs one speed and a road PSD)")
    if speed_end_kmh is not None:
        _number_in("end speed", speed_end_kmh, 1, 120, "km/h")
    return DEFAULT_GAINS[control] if gain is None else gain, level


@dataclass(frozen=True)
class _Run:
    """What both routes report about the run itself."""

    method: str
    road_class: str | None
    speed_kmh: float
    duration_s: float
    control: str
    gain: float
    exposure_h: float
    level: float
    leg: str = "seat"
    tracks: str | None = None
    nonlinear: tuple = ()
    integrator: str = "hermite"


def output_psds(system, v: float, level: float, outs: list[str], tracks=None):
    """The spectral route's grid (Hz) and each output's PSD on the road of level ``level``
    (G_d(n0), m^3) at ``v`` m/s (one profile under every tyre, or two ``tracks``)."""
    f, psd, _ = _spectra(system, v, level, outs, tracks)
    return f, psd


def _spectra(system, v: float, level: float, outs: list[str], tracks: _Tracks | None):
    """The grid (Hz), each output's PSD on the road at speed ``v`` (m/s), and Wk^2: one
    profile under every tyre, or (``tracks``) two tracks, their half sum on ``road`` and
    half difference on ``road_roll``."""
    f = np.geomspace(max(N_MIN * v, 0.02), 200.0, 3000)
    fr = frequency_response(system, "road", outs, 2 * np.pi * f, speed_m_s=v)
    gz = road_psd(f / v, level) / v  # m^2/Hz
    if tracks is None:
        psd = {o: np.abs(fr.H[k, 0]) ** 2 * gz for k, o in enumerate(outs)}
    else:
        gam = np.clip(tracks.coherence(f / v, tracks.width_m), -1.0, 1.0)
        roll = frequency_response(system, "road_roll", outs, 2 * np.pi * f, speed_m_s=v)
        psd = {o: (np.abs(fr.H[k, 0]) ** 2 * (1 + gam) + np.abs(roll.H[k, 0]) ** 2
                   * (1 - gam)) * 0.5 * gz for k, o in enumerate(outs)}
    return f, psd, WEIGHTINGS["Wk"].magnitude(f) ** 2


def _harmonic_ms(system, harmonics, output: str, weighting: str | None) -> float:
    """The mean square of ``output`` from the engine and drum harmonics (weighted by
    ``weighting``, or not)."""
    total = 0.0
    for h in harmonics:
        hk = frequency_response(system, h.input, output, [h.omega_rad_s])()[0]
        gain_w = (WEIGHTINGS[weighting].magnitude(h.omega_rad_s / (2 * np.pi)) if weighting
                  else 1.0)
        total += (abs(hk) * h.amplitude_n * gain_w) ** 2 / 2
    return total


def _spectral(run: _Run, system, harmonics, f, psd, w2, outs) -> RideResult:
    weighted_psd = w2 * psd["seat_acc"]

    def rms(output, weighting):
        w = 1.0 if weighting is None else WEIGHTINGS[weighting].magnitude(f) ** 2
        return math.sqrt(np.trapezoid(w * psd[output], f) + _harmonic_ms(
            system, harmonics, output, weighting))

    axes = {}
    for name, (output, weighting, _) in AXES.items():
        if output in outs:
            aw = rms(output, weighting)
            axes[name] = Axis(name, aw, 1.4 * aw * run.duration_s**0.25)  # eVDV
    floor = rms("seat_mount_acc", "Wk")
    exp = governing(axes, run.duration_s, run.exposure_h)
    aw = axes["z"].a_w_rms
    return RideResult(run.method, run.road_class, run.speed_kmh, run.duration_s, run.control,
                      run.gain, exp, None, None, rms("seat_disp", None), None, None,
                      100 * aw / floor if floor > 0 else 0.0, f, weighted_psd,
                      gd_n0_m3=run.level, axes=axes, tracks=run.tracks, leg=run.leg)


def _distances(t, run: _Run, speed_end_kmh):
    """The distance travelled at each sample of ``t`` (s): the speed ramps from the run's
    to ``speed_end_kmh`` after the settling time."""
    dt = t[1] - t[0]
    v = run.speed_kmh / 3.6
    v_end = v if speed_end_kmh is None else speed_end_kmh / 3.6
    ramp = np.clip((t - SETTLE_S) / run.duration_s, 0.0, 1.0)
    speed = v + (v_end - v) * ramp
    return np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * dt)]), min(
        v, v_end) * dt


def _tyre_roads(car, t, run: _Run, speed_end_kmh, seed, gd_n0, profile, tracks):
    """The road under every tyre at the samples ``t`` (s): the foremost tyre meets each
    point of the profile first, a tyre b metres behind it b metres later; on two tracks
    each tyre runs on its side's."""
    s, dx = _distances(t, run, speed_end_kmh)
    tyres = car.tyres()
    span = max(ty.behind_m for ty in tyres)
    need = s[-1] + span
    if profile is None:
        road = _generated(run, gd_n0, need + 1.0, dx, seed, tracks)
    else:
        road = profile
        length = road.x_m[-1] - road.x_m[0]
        if length < need:
            raise AnalysisInputError(
                f"the measured profile is {length:.1f} m long; the run needs {need:.1f} m "
                "(shorten the duration or lower the speed)")
        s = s + road.x_m[0]
    out = {}
    for ty in tyres:
        at = s + span - ty.behind_m
        out[ty.input] = road.at(at, ty.side) if isinstance(road, TwoTrackProfile) else \
            road.at(at)
    return out


def _generated(run: _Run, gd_n0, length_m, dx, seed, tracks):
    if tracks is None:
        return iso8608_profile(None if gd_n0 else run.road_class, length_m, dx, seed=seed,
                               gd_n0=gd_n0, n_min=N_MIN)
    n_samples = int(round(length_m / dx))
    return two_track_profile(lambda n: road_psd(n, run.level), n_samples, dx, tracks.width_m,
                             tracks.coherence, seed=seed, n_min=N_MIN,
                             name=f"ISO 8608 {run.road_class or 'level'}")


def _time(run: _Run, car, system, harmonics, outs, f, weighted_psd, seed, speed_end_kmh,
          gd_n0, profile, tracks) -> RideResult:
    t = time_grid(run.duration_s + SETTLE_S, 1.0 / FS_TIME_HZ)
    inputs = _tyre_roads(car, t, run, speed_end_kmh, seed, gd_n0, profile, tracks)
    inputs.update(harmonic_signal(harmonics, t))
    if run.nonlinear:
        ctrl = IFFController(run.gain, leg=run.leg) if run.control == "iff" else None
        loads = [tyre_load_name(ty.input) for ty in car.tyres()]
        tr = simulate_nonlinear(car, t, inputs, outs + loads, elements=run.nonlinear,
                                controller=ctrl, integrator=run.integrator)
    else:
        tr = simulate(system, t, inputs, outputs=outs)
    keep = t >= SETTLE_S
    weighted = {name: weight_signal(tr[output], FS_TIME_HZ, weighting)[keep]
                for name, (output, weighting, _) in AXES.items() if output in outs}
    a_w = weighted["z"]
    axes = {name: Axis(name, metrics.rms(x), metrics.vdv(x, FS_TIME_HZ))
            for name, x in weighted.items()}
    floor = weight_signal(tr["seat_mount_acc"], FS_TIME_HZ, "Wk")[keep]
    exp = governing(axes, run.duration_s, run.exposure_h)
    defl = max(float(np.max(np.abs(tr[o][keep]))) for o in outs if o.endswith("_susp_defl"))
    act = (float(np.max(np.abs(tr["actuator_force"][keep]))) if "actuator_force" in outs
           else 0.0)
    return RideResult(run.method, "measured" if profile is not None else run.road_class,
                      run.speed_kmh, run.duration_s, run.control, run.gain, exp,
                      metrics.crest_factor(a_w), metrics.mtvv(a_w, FS_TIME_HZ),
                      float(np.std(tr["seat_disp"][keep])), defl, act,
                      100 * metrics.rms(a_w) / metrics.rms(floor), f, weighted_psd,
                      t[keep] - SETTLE_S, a_w, None if profile is not None else run.level,
                      axes=axes, tracks=run.tracks, leg=run.leg,
                      nonlinear=nonlinear_summary(tr, run.nonlinear, car, keep,
                                                  FS_TIME_HZ, run.exposure_h),
                      record=_record(t, tr, outs))


def _record(t, tr, outs) -> dict:
    """The unweighted seat (z, and x, y where the vehicle gives them) and floor (z)
    accelerations over the whole run, t = 0 where the analysis starts."""
    rec = {"t_s": t - SETTLE_S, "seat_z": tr["seat_acc"], "floor_z": tr["seat_mount_acc"]}
    for axis in ("x", "y"):
        if AXES[axis][0] in outs:
            rec[f"seat_{axis}"] = tr[AXES[axis][0]]
    return rec


__all__ = ["CONTROLS", "GAIN_UNITS", "METHODS", "RideResult", "ride"]
