"""A virtual seat bench (ISO 10326-1): the vehicle's seat on a platform that moves as its
cab floor does.

The seat part of a vehicle file (its mass with the driver's, its suspension link: spring,
damper, end stops, asymmetric damper, friction, actuator with its limits) is put on a
platform, a 200 t mass on a centring spring and damper of 0.05 Hz, so every element of
:mod:`mixervib.vehicles.nonlinear` acts on the bench as in the truck. A force M a(t) drives
the platform with a random record a(t) of the cab floor's vertical acceleration: its PSD
computed from the vehicle on an ISO 8608 road at a speed (the ``seat_mount_acc`` output,
spectral route), or a measured PSD. As on a real rig, the seat's reaction moves the table
a little (by its force over 200 t); SEAT is taken from the table's actual acceleration.
Reported:

- SEAT = 100 a_w(seat) / a_w(floor), the Wk-weighted r.m.s. ratio of ISO 10326-1 (and the
  ratio of the VDVs, for records with shocks);
- the end stops' impacts (count, peak force) on the bench record;
- the transmissibility |seat acc / floor acc|: the linear bench model's, and the record's
  (H1 = P_fs / P_ff, Welch) where the elements act.

The driver is a rigid mass here (the file's seat mass includes the driver); a biodynamic
driver model (ISO 5982) is the obvious next element.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps

from mixervib.checks import within
from mixervib.comfort import metrics
from mixervib.comfort.ride import output_psds
from mixervib.comfort.weighting import weight_signal
from mixervib.display import Result
from mixervib.errors import AnalysisInputError, ImplausibleParameterWarning
from mixervib.excitation.road import class_level
from mixervib.files import read_two_columns
from mixervib.linear.frequency import frequency_response
from mixervib.linear.time import time_grid
from mixervib.plotting import panels
from mixervib.vehicles.nonlinear import check_nonlinear_steps, simulate_nonlinear
from mixervib.vehicles.reader import read_vehicle_text
from mixervib.vehicles.vehicle import Vehicle

FS_HZ = 500.0
PLATFORM_KG, PLATFORM_HZ = 2.0e5, 0.05
F_LOW_HZ, F_HIGH_HZ = 0.5, 80.0
"""The floor record's band, Hz (below 0.5 Hz a floor's displacement would drift)."""
_SI = {"k": "n_m", "c": "n_s_m", "gap": "m", "gap2": "m", "k2": "n_m", "up_c": "n_s_m",
       "down_c": "n_s_m", "blow_off_v": "m_s", "blow_off_c": "n_s_m", "friction": "n",
       "friction_beta": "m", "actuator_force_max": "n", "actuator_stroke": "m"}


def _unit(stem: str) -> str:
    return _SI[stem.split("_stop_")[-1] if "_stop_" in stem else stem]


def bench_vehicle(car) -> Vehicle:
    """The seat of ``car`` (a vehicle file's part named ``seat`` and that part's suspension
    link; a half-car's m_P, k_P, c_P) on the bench's platform, as a vehicle."""
    name, mass, actuator, items = _seat_of(car)
    w0 = 2 * np.pi * PLATFORM_HZ
    text = "\n".join([
        "[vehicle]", 'name = "seat-bench"', 'kind = "planar"', 'frame = "platform"',
        f'description = "the seat of {name} on a bench platform"', "",
        "[platform]", 'type = "mass"', f"mass_kg = {PLATFORM_KG!r}", "x_m = 0.0", "",
        "[platform.tyre]", 'label = "platform"',  # the centring spring and damper
        f"k_n_m = {PLATFORM_KG * w0 ** 2!r}", f"c_n_s_m = {2 * 0.7 * PLATFORM_KG * w0!r}", "",
        "[forces.table_force]", 'on = "platform"', 'description = "the shaker"', "",
        "[seat]", 'type = "mass"', 'on = "platform"', f"mass_kg = {mass!r}",
        "x_m = 0.0", "", "[seat.suspension]", 'label = "seat"',
        f"actuator = {'true' if actuator else 'false'}", *items, ""])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)  # the 200 t table
        return Vehicle(read_vehicle_text(text, f"the seat bench of {name}"))


def _seat_of(car) -> tuple[str, float, bool, list[str]]:
    """(name, seat mass kg, actuated, the seat link's items in SI keys) of ``car``."""
    spec = getattr(car, "spec", None)
    if spec is None:  # a half-car: its seat's mass, spring and damper, and its actuator
        p = car.params.to_dict(resolved=True)
        return ("the half-car", p["m_P"], True,
                [f"k_n_m = {p['k_P']!r}", f"c_n_s_m = {p['c_P']!r}"])
    link = next((k for k in spec.links if k.part == "seat" and k.type == "link"), None)
    if link is None:
        raise AnalysisInputError(f"seat-bench needs a part named seat on a spring and damper "
                                 f"link; {spec.name} has none")
    v = spec.values
    stems = [key.removeprefix(link.name + ".") for key in v if key.startswith(link.name + ".")]
    items = [f"{st}_{_unit(st)} = {v[link.name + '.' + st]!r}" for st in stems
             if st not in ("x", "y", "track")]
    return spec.name, v["seat.mass"], link.actuator, items


def floor_psd(car, road_class: str, speed_kmh: float):
    """(f Hz, PSD (m/s^2)^2/Hz) of the cab floor under the seat (``seat_mount_acc``) with
    ``car`` on an ISO 8608 road at ``speed_kmh``."""
    within("speed", speed_kmh, 1.0, 120.0, "km/h")
    f, psd = output_psds(car.state_space(), speed_kmh / 3.6, class_level(road_class),
                         ["seat_mount_acc"])
    return f, psd["seat_mount_acc"]


def read_floor_psd(path) -> tuple[np.ndarray, np.ndarray]:
    """A measured floor PSD from a CSV file: a header line, then rows of frequency (Hz,
    rising) and the vertical acceleration's PSD ((m/s^2)^2/Hz, not negative); one line
    naming the row and what is wrong otherwise."""
    f, p = read_two_columns(path, "floor PSD file", "f_hz, psd_m2_s4_hz", 2)
    if np.any(f < 0) or np.any(p < 0):
        raise AnalysisInputError(f"floor PSD file {str(path)!r}: a negative frequency or PSD; "
                                 "accepted: not negative")
    if np.any(np.diff(f) <= 0):
        raise AnalysisInputError(f"floor PSD file {str(path)!r}: frequencies not rising; "
                                 "accepted: one row per frequency, rising")
    if f[-1] < 2 * F_LOW_HZ or not np.any(p > 0):
        raise AnalysisInputError(f"floor PSD file {str(path)!r}: no power between "
                                 f"{F_LOW_HZ:g} and {F_HIGH_HZ:g} Hz; accepted: a floor PSD "
                                 "over the ride band")
    return f, p


def floor_record(f_hz, psd, duration_s: float, seed: int = 0):
    """A random floor acceleration (m/s^2) at :data:`FS_HZ` with the PSD ``psd``
    ((m/s^2)^2/Hz at ``f_hz``) between :data:`F_LOW_HZ` and :data:`F_HIGH_HZ`: random
    phases on the FFT grid."""
    n = int(round(duration_s * FS_HZ))
    freq = np.fft.rfftfreq(n, 1.0 / FS_HZ)
    s = np.interp(freq, f_hz, psd, left=0.0, right=0.0)
    s[(freq < F_LOW_HZ) | (freq > F_HIGH_HZ)] = 0.0
    phase = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, freq.size)
    amp = np.sqrt(2.0 * s * freq[1]) * n / 2.0  # a one-sided PSD's cosines
    return np.fft.irfft(amp * np.exp(1j * phase), n)


@dataclass(frozen=True, repr=False)
class SeatBenchResult(Result):
    """SEAT (%), the end stops' impacts and the transmissibility of a seat on the bench."""

    source: str
    elements: tuple
    seat_pct: float
    seat_vdv_pct: float
    a_w_floor: float
    a_w_seat: float
    impacts: dict
    f_hz: np.ndarray = field(repr=False)
    linear: np.ndarray = field(repr=False)
    measured: np.ndarray = field(repr=False)
    saturation: dict = field(default_factory=dict)

    def headline(self) -> str:
        hits = sum(v["count"] for v in self.impacts.values())
        return (f"seat on the bench ({self.source}): SEAT {self.seat_pct:.0f} %, end-stop "
                f"impacts {hits}")

    def summary(self) -> str:
        lines = [self.headline(),
                 f"  a_w floor {self.a_w_floor:.3g} m/s^2, seat {self.a_w_seat:.3g} m/s^2 "
                 f"(Wk); SEAT by VDV {self.seat_vdv_pct:.0f} %; elements: "
                 f"{', '.join(self.elements) or 'none (linear)'}"]
        k = int(np.argmax(self.linear))
        lines.append(f"  transmissibility peak {self.linear[k]:.3g} at {self.f_hz[k]:.3g} Hz "
                     "(linear bench)")
        for name, v in self.impacts.items():
            lines.append(f"  {name}: {v['count']} impacts, peak {v['peak_force_n']:.4g} N")
        for name, v in self.saturation.items():
            lines.append(f"  {name}: at its limit {v['count']} times")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"source": self.source, "nonlinear": list(self.elements),
                "seat_pct": self.seat_pct, "seat_vdv_pct": self.seat_vdv_pct,
                "a_w_floor": self.a_w_floor, "a_w_seat": self.a_w_seat,
                "end_stop_impacts": dict(self.impacts), "saturation": dict(self.saturation),
                "transmissibility": {"f_hz": self.f_hz.tolist(),
                                     "linear": self.linear.tolist(),
                                     "measured": self.measured.tolist()}}

    def plot(self, ax=None):
        fig, (a,) = panels(ax, 1, 1, (6.5, 4.0))
        a.loglog(self.f_hz, self.linear, label="linear bench model")
        a.loglog(self.f_hz, self.measured, lw=0.8, label="bench record (H1)")
        a.axhline(1.0, color="k", lw=0.5)
        a.set_xlabel("frequency (Hz)")
        a.set_ylabel("|seat acc / floor acc|")
        a.set_title(self.headline(), fontsize=9)
        a.legend(fontsize=8)
        a.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        return fig


def seat_bench(car, *, road_class: str = "C", speed_kmh: float = 60.0, psd=None,
               duration_s: float = 60.0, seed: int = 0,
               elements: Sequence[str] = ("stops", "dampers", "friction"),
               controller=None, integrator: str = "hermite") -> SeatBenchResult:
    """The seat of ``car`` on the bench, driven by its cab floor on ``road_class`` at
    ``speed_kmh`` (or by ``psd``: (f Hz, (m/s^2)^2/Hz) of a measured floor) for
    ``duration_s`` with the nonlinear ``elements`` of its seat (lift-off has no meaning
    here and is left out); ``integrator``: :data:`mixervib.vehicles.nonlinear.INTEGRATORS`."""
    within("duration", duration_s, 5.0, 3600.0, "s")
    bench = bench_vehicle(car)
    if psd is None:
        f, s = floor_psd(car, road_class, speed_kmh)
        name = car.spec.name if getattr(car, "spec", None) else "the half-car"
        source = f"{name}'s cab floor, class {road_class} at {speed_kmh:g} km/h"
    else:
        f, s = psd
        source = "a measured floor PSD"
    t = time_grid(duration_s, 1.0 / FS_HZ)
    check_nonlinear_steps(t.size)
    a = floor_record(f, s, duration_s, seed)
    a = np.append(a, a[0])[:t.size]  # the record is periodic
    used = tuple(e for e in elements if e != "lift-off")
    tr = simulate_nonlinear(bench, t, {"table_force": PLATFORM_KG * a},
                            ["seat_acc", "platform_acc"], elements=used, controller=controller,
                            integrator=integrator)
    seat_w = weight_signal(tr["seat_acc"], FS_HZ, "Wk")
    floor_w = weight_signal(tr["platform_acc"], FS_HZ, "Wk")
    fw, pff = sps.welch(tr["platform_acc"], FS_HZ, nperseg=2048)
    _, pfs = sps.csd(tr["platform_acc"], tr["seat_acc"], FS_HZ, nperseg=2048)
    band = (fw >= F_LOW_HZ) & (fw <= F_HIGH_HZ)
    fr = frequency_response(bench.state_space(), "table_force",
                            ["seat_acc", "platform_acc"], 2 * np.pi * fw[band])
    linear = np.abs(fr.H[0, 0] / fr.H[1, 0])
    impacts = dict(tr.stop_impacts)
    return SeatBenchResult(source, used,
                           100 * metrics.rms(seat_w) / metrics.rms(floor_w),
                           100 * metrics.vdv(seat_w, FS_HZ) / metrics.vdv(floor_w, FS_HZ),
                           metrics.rms(floor_w), metrics.rms(seat_w), impacts, fw[band],
                           linear, np.abs(pfs[band] / pff[band]), tr.saturation)
