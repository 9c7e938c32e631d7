"""Ride comfort of a measured record: what :func:`mixervib.comfort.ride` reports for a
simulation, from accelerations read by :mod:`mixervib.comfort.records`.

Per location and axis (ISO 2631-1): the weighted r.m.s. a_w (Wk vertical, Wd horizontal,
k = 1.4 on the horizontal axes for health), the VDV, the MTVV (1 s running r.m.s.), the
crest factor and the peak; per location the vector sum a_v and the daily exposure (A(8),
daily VDV, EU directive 2002/44/EC) of its governing axis. With a seat and a floor channel
of the same axis, SEAT = 100 a_w(seat) / a_w(floor) (ISO 10326-1; also by VDV). For the
seat, the ISO 2631-5 spinal dose (Se, the daily Sed for the exposure and the R factor) of
its unweighted accelerations. The weighting filters run over the whole record; the
metrics use the samples from ``start_s`` on, so that a filter's start-up can be left out
as the ride analysis's time route leaves out its settling.

The same code as the simulation route computes each number (the weighting filter, the
metrics, the dose); a test runs a simulated ride written as CSV through here and gets the
simulation's numbers.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from mixervib.comfort import metrics
from mixervib.comfort.ride_result import AXES, Axis, governing
from mixervib.comfort.spinal import r_factor, spinal_dose
from mixervib.comfort.weighting import digital_sos, get_weighting, third_octave_centres
from mixervib.comfort.weighting import weight_signal as _weight
from mixervib.display import Result
from mixervib.errors import AnalysisInputError, MeasurementWarning, suggest
from mixervib.plotting import panels

SHORT_S = 10.0
"""Analysed records shorter than this get a warning: a VDV, an MTVV or a dose from a few
seconds says little about a day."""


@dataclass(frozen=True)
class AxisMetrics:
    """One axis of one location: ISO 2631-1's numbers of its weighted acceleration."""

    axis: Axis
    mtvv: float
    crest_factor: float
    peak_m_s2: float

    def to_dict(self) -> dict:
        return {**self.axis.to_dict(), "mtvv": self.mtvv, "crest_factor": self.crest_factor,
                "crest_factor_warning": self.crest_factor > metrics.CREST_WARNING,
                "peak_weighted_m_s2": self.peak_m_s2}


@dataclass(frozen=True, eq=False, repr=False)
class MeasuredComfort(Result):
    """Everything the ride analysis reports, for a measured record."""

    source: str
    fs_hz: float
    duration_s: float
    start_s: float
    exposure_h: float
    locations: dict  # location -> {axis: AxisMetrics}
    exposures: dict  # location -> metrics.Exposure
    seat: str
    floor: str
    seat_pct: float | None
    seat_vdv_pct: float | None
    spinal: dict | None
    weighted: dict  # location_axis -> weighted samples (analysed part)
    t_s: np.ndarray

    def _a_v(self, loc: str) -> float:
        return math.sqrt(sum((m.axis.k * m.axis.a_w_rms) ** 2
                             for m in self.locations[loc].values()))

    def _governing(self, loc: str) -> str:
        axes = self.locations[loc].values()
        return max(axes, key=lambda m: m.axis.k * m.axis.a_w_rms).axis.name

    @property
    def judged(self) -> str:
        """The location whose exposure is the driver's: the seat, else the first."""
        return self.seat if self.seat in self.locations else next(iter(self.locations))

    def headline(self) -> str:
        loc = self.judged
        e = self.exposures[loc].to_dict()
        return (f"{self.source}: {loc} a_v = {self._a_v(loc):.3g} m/s^2, A(8) = {e['a8']:.3g} "
                f"m/s^2 over {self.exposure_h:g} h ({self.duration_s:.4g} s at "
                f"{self.fs_hz:g} Hz)")

    def summary(self) -> str:
        lines = [self.headline()]
        for loc, axes in self.locations.items():
            e = self.exposures[loc].to_dict()
            lines.append(f"  {loc}: " + ", ".join(
                f"{a}: a_w {m.axis.a_w_rms:.3g} m/s^2 ({m.axis.weighting}), VDV "
                f"{m.axis.vdv:.3g} m/s^1.75, MTVV {m.mtvv:.3g} m/s^2, crest {m.crest_factor:.3g}"
                for a, m in axes.items()))
            lines.append(
                f"    a_v {self._a_v(loc):.3g} m/s^2, {self._governing(loc)} governs: A(8) "
                f"{e['a8']:.3g} m/s^2, daily VDV {e['vdv_daily']:.3g} m/s^1.75; action value "
                f"{'EXCEEDED' if e['action_value_exceeded'] else 'not exceeded'}, limit value "
                f"{'EXCEEDED' if e['limit_value_exceeded'] else 'not exceeded'}")
        if self.seat_pct is not None:
            lines.append(f"  SEAT {self.seat_pct:.0f} % ({self.seat}_z over {self.floor}_z, "
                         f"Wk r.m.s.), by VDV {self.seat_vdv_pct:.0f} %")
        if self.spinal:
            s = self.spinal
            lines.append(f"  ISO 2631-5 ({self.seat}): Se {s['se_mpa']:.3g} MPa, Sed "
                         f"{s['sed_mpa']:.3g} MPa for {self.exposure_h:g} h a day, R "
                         f"{s['r_factor']:.3g}")
        if any(m.crest_factor > metrics.CREST_WARNING for axes in self.locations.values()
               for m in axes.values()):
            lines.append("  a crest factor above 9: the r.m.s. method may underestimate; judge "
                         "by the VDV and MTVV (ISO 2631-1, 6.3)")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        loc = self.judged
        z = self.locations[loc].get("z")
        locations = {}
        for name, axes in self.locations.items():
            locations[name] = {"axes": {a: m.to_dict() for a, m in axes.items()},
                               "a_v_rms": self._a_v(name), "governing_axis": self._governing(name),
                               **self.exposures[name].to_dict()}
        return {"source": self.source, "fs_hz": self.fs_hz, "duration_s": self.duration_s,
                "start_s": self.start_s, "judged_location": loc,
                "a_w_rms": None if z is None else z.axis.a_w_rms,
                "vdv": None if z is None else z.axis.vdv,
                "mtvv": None if z is None else z.mtvv,
                "crest_factor": None if z is None else z.crest_factor,
                "a_v_rms": self._a_v(loc), "governing_axis": self._governing(loc),
                **self.exposures[loc].to_dict(),
                "seat_effective_amplitude_transmissibility_pct": self.seat_pct,
                "seat_vdv_pct": self.seat_vdv_pct, "iso2631_5": self.spinal,
                "locations": locations, "third_octave": self.third_octave()}

    def third_octave(self) -> dict:
        """The weighted r.m.s. in each one-third-octave band, per channel, m/s^2."""
        centres = third_octave_centres(0.5, min(80.0, self.fs_hz / 2.5))
        out = {"f_hz": centres.tolist()}
        for name, x in self.weighted.items():
            spec = np.abs(np.fft.rfft(x)) ** 2
            f = np.fft.rfftfreq(x.size, 1.0 / self.fs_hz)
            # Parseval: sum |X_k|^2 over both halves of the spectrum equals N sum x^2
            power = 2.0 * spec / x.size**2
            power[0] /= 2.0
            if x.size % 2 == 0:
                power[-1] /= 2.0
            lo, hi = centres * 2 ** (-1 / 6), centres * 2 ** (1 / 6)
            out[name] = [float(np.sqrt(power[(f >= a) & (f < b)].sum()))
                         for a, b in zip(lo, hi, strict=True)]
        return out

    def plot(self, ax=None):
        """Weighted time histories, running r.m.s. and the one-third-octave spectrum."""
        fig, axes = panels(ax, 1, 3, (16, 4))
        for name, x in self.weighted.items():
            axes[0].plot(self.t_s, x, lw=0.5, label=name)
        axes[0].set(xlabel="time (s)", ylabel="weighted acceleration (m/s^2)",
                    title=f"{self.source}: weighted records")
        if axes[1] is not None:
            for name, x in self.weighted.items():
                axes[1].plot(self.t_s, metrics.running_rms(x, self.fs_hz), lw=0.8, label=name)
            axes[1].set(xlabel="time (s)", ylabel="running r.m.s., 1 s (m/s^2)",
                        title="running r.m.s. (its maximum is the MTVV)")
        if axes[2] is not None:
            bands = self.third_octave()
            for name in self.weighted:
                axes[2].semilogx(bands["f_hz"], bands[name], marker="o", ms=3, label=name)
            axes[2].set(xlabel="one-third-octave band centre (Hz)",
                        ylabel="weighted r.m.s. (m/s^2)", title="one-third-octave spectrum")
        for a in axes:
            if a is not None:
                a.grid(True, which="both", alpha=0.3)
                a.legend(fontsize=7)
        fig.tight_layout()
        return fig


def _check(record, start_s: float, exposure_h: float) -> np.ndarray:
    """The samples analysed (a mask), after every check that needs no computing."""
    if not (math.isfinite(exposure_h) and 0 < exposure_h <= 24):
        raise AnalysisInputError(f"--exposure-h {exposure_h!r}; accepted: 0 < h <= 24")
    for name in record.channels:
        axis = name[-1]
        digital_sos(get_weighting(AXES[axis][1]), record.fs_hz)  # a rate too low: one line
    t = record.t()
    keep = t >= start_s - 0.5 / record.fs_hz
    if not math.isfinite(start_s) or keep.sum() < 2:
        raise AnalysisInputError(f"--start {start_s:g} s leaves {int(keep.sum())} samples of a "
                                 f"record from {t[0]:.6g} to {t[-1]:.6g} s; accepted: a start "
                                 "that leaves at least two")
    return keep


def measured_comfort(record, *, exposure_h: float = 8.0, start_s: float | None = None,
                     seat: str = "seat", floor: str = "floor") -> MeasuredComfort:
    """ISO 2631-1, 10326-1 and 2631-5 numbers of a :class:`~mixervib.comfort.records.Record`.

    ``start_s``: the first time analysed (default: the record's first sample); ``seat``,
    ``floor``: the locations for the exposure, SEAT and the spinal dose."""
    start = record.t0_s if start_s is None else float(start_s)
    keep = _check(record, start, exposure_h)
    found = record.channel_names()
    for flag, name, default in (("--seat", seat, "seat"), ("--floor", floor, "floor")):
        if name != default and name not in found:  # a location asked for by name
            raise AnalysisInputError(f"{flag} {name!r} is not a location of {record.source}"
                                     f"{suggest(name, found)}; accepted: {', '.join(found)}")
    n = int(keep.sum())
    fs = record.fs_hz
    span = (n - 1) / fs
    if span < SHORT_S:
        warnings.warn(f"{record.source}: {span:.3g} s analysed; a VDV, MTVV or spinal dose of "
                      f"under {SHORT_S:g} s says little about a day", MeasurementWarning,
                      stacklevel=2)
    weighted = {name: _weight(a, fs, AXES[name[-1]][1])[keep]
                for name, a in record.channels.items()}
    locations, exposures = {}, {}
    for loc, names in record.channel_names().items():
        axes = {}
        for axis in (a for a in ("z", "x", "y") if a in names):
            x = weighted[names[axis]]
            axes[axis] = AxisMetrics(Axis(axis, metrics.rms(x), metrics.vdv(x, fs)),
                                     metrics.mtvv(x, fs), metrics.crest_factor(x),
                                     float(np.max(np.abs(x))))
        locations[loc] = axes
        exposures[loc] = governing({a: m.axis for a, m in axes.items()}, span, exposure_h)
    seat_pct = seat_vdv = None
    if "z" in locations.get(seat, {}) and "z" in locations.get(floor, {}):
        s, f = locations[seat]["z"].axis, locations[floor]["z"].axis
        seat_pct = 100 * s.a_w_rms / f.a_w_rms if f.a_w_rms > 0 else None
        seat_vdv = 100 * s.vdv / f.vdv if f.vdv > 0 else None
    spinal = None
    if seat in locations:
        raw = {a: record.channels[name][keep]
               for a, name in record.channel_names()[seat].items()}
        dose = spinal_dose(raw, fs)
        sed = dose.sed_mpa(exposure_h=exposure_h)
        spinal = {**dose.to_dict(), "sed_mpa": sed, "r_factor": r_factor(sed)}
    return MeasuredComfort(record.source, fs, span, start, float(exposure_h), locations,
                           exposures, seat, floor, seat_pct, seat_vdv, spinal, weighted,
                           record.t()[keep])
