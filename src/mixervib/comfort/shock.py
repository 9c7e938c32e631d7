"""A single road shock met by a vehicle, and what it does to the driver's spine.

A pothole, hump or kerb is met at a speed by every tyre in turn; the seat's accelerations
(the vehicle's linear model, or with its nonlinear elements) give the peak accelerations,
the VDV (ISO 2631-1: Wk vertical, Wd horizontal) and the spinal dose of ISO 2631-5
(:mod:`mixervib.comfort.spinal`): Se of the event, the daily dose Sed for N events a day
and the R factor over a working life.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mixervib.checks import one_of, within
from mixervib.comfort import metrics, spinal
from mixervib.comfort.options import EVENTS, HEIGHT_MAX_M
from mixervib.comfort.ride_result import AXES
from mixervib.comfort.weighting import weight_signal
from mixervib.display import Result
from mixervib.errors import AnalysisInputError
from mixervib.excitation.events import DEFAULT_LENGTH_M, excitation
from mixervib.linear.time import time_grid
from mixervib.plotting import panels
from mixervib.vehicles.nonlinear import check_nonlinear_steps, simulate_nonlinear

FS_HZ = 1000.0
AFTER_S = 2.5
"""The record runs this long after the last axle has met the event, s."""


@dataclass(frozen=True, repr=False)
class ShockResult(Result):
    """A road event's effect at the seat: peaks (m/s^2), VDV (m/s^1.75), ISO 2631-5's
    doses; the records for plots."""

    description: str
    speed_kmh: float
    elements: tuple
    events_per_day: float
    peaks: dict
    vdv: dict
    dose: spinal.SpinalDose
    sed_mpa: float
    r: float
    career: dict
    t_s: np.ndarray = field(repr=False)
    seat: dict = field(repr=False)
    nonlinear: dict = field(default_factory=dict)

    def headline(self) -> str:
        return (f"{self.description}: peak {self.peaks['z']:.3g} m/s^2, Se "
                f"{self.dose.se_mpa:.3g} MPa, Sed {self.sed_mpa:.3g} MPa for "
                f"{self.events_per_day:g} a day, R {self.r:.3g}")

    def summary(self) -> str:
        axes = ", ".join(f"{k} {v:.3g}" for k, v in self.peaks.items())
        vdv = ", ".join(f"{k} {v:.3g}" for k, v in self.vdv.items())
        c = self.career
        lines = [f"{self.description}, elements: {', '.join(self.elements) or 'none (linear)'}",
                 f"  seat peak acceleration (m/s^2): {axes}; VDV (m/s^1.75): {vdv}",
                 "  ISO 2631-5 (2004, method 1): D " + ", ".join(
                     f"{k} {v:.3g}" for k, v in self.dose.doses.items()) + " m/s^2, Se "
                 f"{self.dose.se_mpa:.3g} MPa per event",
                 f"  {self.events_per_day:g} events a day: Sed {self.sed_mpa:.3g} MPa "
                 f"({spinal.reading(self.sed_mpa, spinal.SED_LOW_MPA, spinal.SED_HIGH_MPA)})",
                 f"  R {self.r:.3g} over {c['years']} years of {c['days_per_year']:g} days from "
                 f"age {c['start_age']:g} "
                 f"({spinal.reading(self.r, spinal.R_LOW, spinal.R_HIGH)})"]
        for k, v in self.nonlinear.get("stop_impacts", {}).items():
            if v["count"]:
                lines.append(f"  {k}: closed {v['count']} times, peak {v['peak_force_n']:.4g} N")
        off = {k: v for k, v in self.nonlinear.get("lift_off_s", {}).items() if v}
        if off:
            lines.append("  off the ground: " + ", ".join(
                f"{k.removeprefix('road_')} {1e3 * v:.0f} ms" for k, v in off.items()))
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"event": self.description, "speed_kmh": self.speed_kmh,
                "nonlinear": list(self.elements), "peak_acc_m_s2": dict(self.peaks),
                "vdv_m_s175": dict(self.vdv), "iso2631_5": self.dose.to_dict(),
                "events_per_day": self.events_per_day, "sed_mpa": self.sed_mpa,
                "sed_reading": spinal.reading(self.sed_mpa, spinal.SED_LOW_MPA,
                                              spinal.SED_HIGH_MPA),
                "r_factor": self.r, "r_reading": spinal.reading(self.r, spinal.R_LOW,
                                                                spinal.R_HIGH),
                "career": dict(self.career), **self.nonlinear}

    def plot(self, ax=None):
        """The seat's vertical acceleration, and the spine's response with its peaks."""
        fig, (a, b) = panels(ax, 2, 1, (7.5, 5.2))
        a.plot(self.t_s, self.seat["z"], color="C0", lw=0.8)
        a.set_ylabel("seat acceleration z (m/s^2)")
        a.set_title(self.headline(), fontsize=8)
        a.grid(True, alpha=0.3)
        if b is not None:
            resp = self.dose.responses["z"]
            t160 = np.arange(resp.size) / spinal.FS_HZ
            b.plot(t160, resp, color="C3", lw=0.8, label="spine's response (ISO 2631-5)")
            b.axhline(0.0, color="k", lw=0.5)
            b.set_xlabel("time (s)")
            b.set_ylabel("lumbar response z (m/s^2)")
            b.legend(fontsize=7)
            b.grid(True, alpha=0.3)
        fig.tight_layout()
        return fig


def shock(car, event: str, height_m: float, speed_kmh: float, *,
          elements: Sequence[str] = (), events_per_day: float = 1.0,
          length_m: float | None = None, days_per_year: float = 240.0, years: int = 40,
          start_age: float = 20.0, controller=None, integrator: str = "hermite") -> ShockResult:
    """``car`` meets ``event`` (pothole, hump, kerb) of ``height_m`` (a pothole's depth, a
    kerb's rise) at ``speed_kmh``, its tyres in turn; the seat's response at 1 kHz with
    the nonlinear ``elements`` (and an IFF ``controller``); the doses for
    ``events_per_day`` such events on ``days_per_year`` days over ``years`` from
    ``start_age``; ``integrator``: :data:`mixervib.vehicles.nonlinear.INTEGRATORS`."""
    one_of("event", event, tuple(EVENTS))
    within("height", height_m, 1e-3, HEIGHT_MAX_M[event], "m")
    within("speed", speed_kmh, 1.0, 120.0, "km/h")
    within("events a day", events_per_day, 1.0, 1.0e6)
    if event == "kerb" and length_m is not None:
        raise AnalysisInputError(f"length = {length_m:g} m for a kerb; accepted: a length for "
                                 "a pothole or hump only (a kerb ramps over the tyre's 0.2 m)")
    ex = excitation(EVENTS[event], "road", amplitude=height_m, speed_kmh=speed_kmh,
                    length_m=length_m)
    v = speed_kmh / 3.6
    span = max(ty.behind_m for ty in car.tyres())
    length = 0.2 if event == "kerb" else (length_m or DEFAULT_LENGTH_M[EVENTS[event]])
    t = time_grid((length + span) / v + AFTER_S, 1.0 / FS_HZ)
    check_nonlinear_steps(t.size)
    outs = [o for o, _, _ in AXES.values() if o in car.state_space().outputs]
    tr = simulate_nonlinear(car, t, {"road": ex.signal}, outs, speed_m_s=v,
                            elements=tuple(elements), controller=controller,
                            integrator=integrator)
    seat = {axis: tr[o] for axis, (o, _, _) in AXES.items() if o in outs}
    peaks = {axis: float(np.abs(a).max()) for axis, a in seat.items()}
    vdv = {axis: metrics.vdv(weight_signal(seat[axis], FS_HZ, AXES[axis][1]), FS_HZ)
           for axis in seat}
    dose = spinal.spinal_dose(seat, FS_HZ)
    sed = dose.sed_mpa(events_per_day=events_per_day)
    career = {"days_per_year": days_per_year, "years": years, "start_age": start_age}
    r = spinal.r_factor(sed, **career)
    if not np.isfinite(dose.se_mpa):
        raise AnalysisInputError("the spinal dose is not finite: the record is not")
    nl = {k: v for k, v in tr.to_dict().items()
          if k in ("lift_off_s", "stop_impacts", "leaf_friction", "saturation")}
    return ShockResult(ex.description, speed_kmh, tuple(elements), events_per_day, peaks,
                       vdv, dose, sed, r, career, t, seat, nl if elements else {})
