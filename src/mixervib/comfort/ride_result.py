"""What a ride analysis reports, and the axes at the seat (ISO 2631-1).

The seat's vertical acceleration (z) is weighted by Wk; where the vehicle gives them, its
fore-aft (x, from the pitch of the part under the seat at the seat's height) and lateral
(y, from its roll) accelerations by Wd. For health the standard multiplies the horizontal
axes by k = 1.4 (vertical 1); the vector sum a_v = sqrt(sum (k a_w)^2) combines them, and
the EU directive 2002/44/EC takes the daily exposure A(8) (and the daily VDV) from the
highest of 1.4 a_wx, 1.4 a_wy, a_wz: the axis that governs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mixervib.comfort import metrics
from mixervib.comfort.records import write_csv
from mixervib.comfort.spinal import spinal_dose
from mixervib.display import Result
from mixervib.errors import AnalysisInputError
from mixervib.plotting import panels
from mixervib.vehicles.nonlinear import tyre_load_name

AXES = {"z": ("seat_acc", "Wk", 1.0), "x": ("seat_acc_x", "Wd", 1.4),
        "y": ("seat_acc_y", "Wd", 1.4)}
"""Axis: (output, weighting, k for health)."""
GAIN_UNITS = {"none": "", "iff": "rad/s", "skyhook": "N s/m"}


@dataclass(frozen=True)
class Axis:
    """One axis at the seat: its weighted r.m.s. (m/s^2) and VDV (m/s^1.75)."""

    name: str
    a_w_rms: float
    vdv: float

    @property
    def weighting(self) -> str:
        return AXES[self.name][1]

    @property
    def k(self) -> float:
        return AXES[self.name][2]

    def to_dict(self) -> dict:
        return {"a_w_rms": self.a_w_rms, "vdv": self.vdv, "weighting": self.weighting,
                "k": self.k, "k_a_w_rms": self.k * self.a_w_rms}


def governing(axes: dict, duration_s: float, exposure_h: float) -> metrics.Exposure:
    """The daily exposure the directive judges: the highest k a_w and k VDV of the axes."""
    return metrics.Exposure(max(a.k * a.a_w_rms for a in axes.values()),
                            max(a.k * a.vdv for a in axes.values()), duration_s, exposure_h)


@dataclass(frozen=True, eq=False, repr=False)
class RideResult(Result):
    """Ride comfort of one run (see :mod:`mixervib.comfort.ride` for the two methods)."""

    method: str
    road_class: str
    speed_kmh: float
    duration_s: float
    control: str
    gain: float
    exposure: metrics.Exposure
    crest_factor: float | None
    mtvv: float | None
    seat_rms_disp_m: float
    max_suspension_defl_m: float | None
    max_actuator_force_n: float | None
    seat_pct: float
    f_hz: np.ndarray
    weighted_psd: np.ndarray
    t_s: np.ndarray | None = None
    a_w_t: np.ndarray | None = None
    gd_n0_m3: float | None = None
    axes: dict = field(default_factory=dict)
    tracks: str | None = None
    leg: str = "seat"
    nonlinear: dict | None = None  # the time route's elements, lift-off and stop impacts
    record: dict | None = None  # the time route's unweighted accelerations, settling included

    def write_record(self, path):
        """The time route's seat and floor accelerations (m/s^2, unweighted, the settling
        before t = 0 included) as a CSV that ``mixervib comfort FILE --start 0`` reads back
        to this result's numbers."""
        if self.record is None:
            raise AnalysisInputError("the record needs the time route (method time)")
        rec = dict(self.record)
        return write_csv(path, rec.pop("t_s"), rec)

    @property
    def road_label(self) -> str:
        """The road in words: its ISO 8608 class, its level, or a measured profile."""
        if self.road_class == "measured":
            return "measured profile"
        if self.road_class is None:
            return f"G_d(n0) = {self.gd_n0_m3:g} m^3"
        return f"class {self.road_class}"

    @property
    def a_v_rms(self) -> float:
        """The vector sum sqrt(sum (k a_w)^2) over the axes, m/s^2."""
        return math.sqrt(sum((a.k * a.a_w_rms) ** 2 for a in self.axes.values()))

    @property
    def governing_axis(self) -> str:
        return max(self.axes.values(), key=lambda a: a.k * a.a_w_rms).name

    def summary(self) -> str:
        """The result as the command line prints it."""
        d = self.to_dict()

        def opt(x, fmt_):
            return "n/a (time route only)" if x is None else fmt_.format(x)

        gain = "" if self.control == "none" else \
            f" (gain {self.gain:g} {GAIN_UNITS[self.control]})"
        lines = [
            f"{self.road_label}, {self.speed_kmh:g} km/h, control {self.control}{gain}, "
            f"{self.method} route",
            f"  a_w = {d['a_w_rms']:.3g} m/s^2, VDV = {d['vdv']:.3g} m/s^1.75 in "
            f"{self.duration_s:g} s, crest factor {opt(d['crest_factor'], '{:.3g}')}, "
            f"MTVV {opt(d['mtvv'], '{:.3g} m/s^2')}"]
        if len(self.axes) > 1:
            lines.append("  axes: " + ", ".join(
                f"{a.name} {a.a_w_rms:.3g} m/s^2 ({a.weighting}, k {a.k:g})"
                for a in self.axes.values())
                + f"; a_v = {self.a_v_rms:.3g} m/s^2, {self.governing_axis} governs")
        lines += [
            f"  {d['exposure_h']:g} h a day: A(8) = {d['a8']:.3g} m/s^2, daily VDV = "
            f"{d['vdv_daily']:.3g} m/s^1.75; action value "
            f"{'EXCEEDED' if d['action_value_exceeded'] else 'not exceeded'}, limit value "
            f"{'EXCEEDED' if d['limit_value_exceeded'] else 'not exceeded'}",
            f"  SEAT {d['seat_effective_amplitude_transmissibility_pct']:.0f} %, seat r.m.s. "
            f"displacement {1e3 * d['seat_rms_disp_m']:.3g} mm"]
        if self.tracks:
            lines.append(f"  two tracks: {self.tracks}")
        lines += self._nonlinear_lines()
        if d["crest_factor_warning"]:
            lines.append("  crest factor above 9: the r.m.s. method may underestimate; judge "
                         "by the VDV and MTVV (ISO 2631-1, 6.3)")
        return "\n".join(lines)

    def _nonlinear_lines(self) -> list[str]:
        n = self.nonlinear or {}
        if "equivalent" in n:
            return [f"  equivalent linearisation of {', '.join(n['nonlinear'])} "
                    f"({n['iterations']} iterations): " + ", ".join(
                        f"{k} k {v['k_n_m']:.4g} N/m c {v['c_n_s_m']:.4g} N s/m"
                        for k, v in n["equivalent"].items())]
        if not n:
            return []
        hits = sum(v["count"] for v in n["stop_impacts"].values())
        off = max(n["lift_off_s"].values(), default=0.0)
        return [f"  {', '.join(n['nonlinear'])}: stops closed {hits} times, a tyre off the "
                f"ground up to {off:.3g} s, peak tyre load {n['peak_tyre_load_n']:.4g} N; "
                f"ISO 2631-5 Se {n['se_mpa']:.3g} MPa, Sed {n['sed_mpa']:.3g} MPa "
                f"({self.exposure.exposure_h:g} h)"]

    def to_dict(self) -> dict:
        e = self.exposure.to_dict()
        z = self.axes["z"]
        return {
            "method": self.method, "road_class": self.road_class, "gd_n0_m3": self.gd_n0_m3,
            "speed_kmh": self.speed_kmh,
            "duration_s": self.duration_s, "control": self.control, "gain": self.gain,
            "a_w_rms": z.a_w_rms, "vdv": z.vdv, "crest_factor": self.crest_factor,
            "crest_factor_warning": (self.crest_factor is not None
                                     and self.crest_factor > metrics.CREST_WARNING),
            "mtvv": self.mtvv, "a8": e["a8"], "vdv_daily": e["vdv_daily"],
            "exposure_h": e["exposure_h"],
            "action_value_exceeded": e["action_value_exceeded"],
            "limit_value_exceeded": e["limit_value_exceeded"],
            "time_to_action_h": e["time_to_action_h"], "time_to_limit_h": e["time_to_limit_h"],
            "seat_rms_disp_m": self.seat_rms_disp_m,
            "max_suspension_defl_m": self.max_suspension_defl_m,
            "max_actuator_force_n": self.max_actuator_force_n,
            "seat_effective_amplitude_transmissibility_pct": self.seat_pct,
            "axes": {a.name: a.to_dict() for a in self.axes.values()},
            "a_v_rms": self.a_v_rms, "governing_axis": self.governing_axis,
            "tracks": self.tracks, "leg": self.leg,
            **({} if self.nonlinear is None else self.nonlinear),
        }

    def headline(self) -> str:
        return (f"{self.road_label}, {self.speed_kmh:g} km/h, control {self.control}: a_w = "
                f"{self.axes['z'].a_w_rms:.3g} m/s^2, A(8) = {self.exposure.a8:.3g} m/s^2")

    def plot(self, ax=None):
        """The weighted seat spectrum (and the weighted record, time route)."""

        n = 2 if self.t_s is not None else 1
        fig, axes = panels(ax, 1, n, (6 * n, 3.8))
        ax = axes[0]
        ax.loglog(self.f_hz, self.weighted_psd)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("Wk-weighted seat PSD ((m/s^2)^2/Hz)")
        ax.set_title(f"{self.road_label}, {self.speed_kmh:g} km/h, control "
                     f"{self.control}: a_w = {self.axes['z'].a_w_rms:.3g} m/s^2", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if self.t_s is not None and axes[1] is not None:
            ax = axes[1]
            ax.plot(self.t_s, self.a_w_t, lw=0.5)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("weighted seat acceleration (m/s^2)")
            ax.grid(True, alpha=0.3)
        fig.tight_layout()
        return fig


def nonlinear_summary(tr, elements, car, keep, fs_hz: float, exposure_h: float) -> dict | None:
    """What the nonlinear elements did over the record ``tr`` (settling included), the
    largest tyre load (N), and the ISO 2631-5 spinal dose of the seat's record after the
    settling (samples ``keep``): Se, and Sed for ``exposure_h`` hours of such driving."""
    if not elements:
        return None
    seat = {axis: tr[o][keep] for axis, (o, _, _) in AXES.items() if o in tr.outputs}
    dose = spinal_dose(seat, fs_hz)
    return {"nonlinear": list(elements), "lift_off_s": tr.lift_off_s,
            "stop_impacts": tr.stop_impacts, "leaf_friction": tr.leaf_friction,
            "saturation": tr.saturation,
            "peak_tyre_load_n": float(max(tr[tyre_load_name(ty.input)].max()
                                          for ty in car.tyres())),
            "se_mpa": dose.se_mpa, "sed_mpa": dose.sed_mpa(exposure_h=exposure_h)}
