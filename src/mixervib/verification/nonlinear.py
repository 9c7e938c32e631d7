"""Verification rows of the nonlinear ride (issue 15): the spine models against the
standard's test signal, the leaf's loop against its closed form, both nonlinear
integrators against the linear engine and the hermite one against the exact one, the seat
bench against the base-excited seat."""

from __future__ import annotations

import numpy as np

from mixervib.comfort import spinal
from mixervib.comfort.seat_bench import seat_bench
from mixervib.control.iff import IFFController
from mixervib.linear import signals
from mixervib.linear.time import simulate, time_grid
from mixervib.vehicles.catalogue import load_vehicle
from mixervib.vehicles.leaf import iwan_force, iwan_from_fancher, iwan_loop_area
from mixervib.vehicles.nonlinear import ELEMENTS, INTEGRATORS, simulate_nonlinear
from mixervib.verification.check import Check, _rel


def _extremes(r):
    i1 = int(np.argmax(r))
    i2 = i1 + int(np.argmin(r[i1:]))
    return np.array([r[i1], r[i2], r[i2:].max()])


def _spine() -> list[Check]:
    t = np.arange(0.0, 2.0 + 1e-12, 1 / spinal.FS_HZ)
    s = np.interp(t, [0, 0.05, 0.2, 0.4, 0.5, 0.55, 2.0], [0, 2, 2, -2, -2, 0, 0])
    xy, z = _extremes(spinal.response_xy(s)), _extremes(spinal.response_z(s))
    return [
        Check("ISO 2631-5 horizontal spine model: test signal's extremes",
              "the standard's table: 3.025, -4.048, 2.065 m/s^2",
              _rel(xy, np.array([3.025, -4.048, 2.065])), 1e-3, float(xy[0])),
        Check("ISO 2631-5 vertical spine network: test signal's extremes",
              "the standard's table: 1.661, -1.512, 0.308 m/s^2 (ISO 8041 allows 11 %)",
              _rel(z, np.array([1.661, -1.512, 0.308])), 0.02, float(z[0])),
    ]


def _leaf() -> list[Check]:
    sliders = iwan_from_fancher(4000.0, 0.005)
    d = 0.001 + 0.011 * np.sin(np.linspace(-np.pi / 2, 3.5 * np.pi, 200001))
    f = iwan_force(d, sliders)
    half = d.size // 2
    loop = np.trapezoid(f[half:], d[half:])
    return [Check("leaf friction (Iwan): energy a cycle", "sum 2 slip (range - 2 slip / k)",
                  _rel(loop, iwan_loop_area(sliders, -0.01, 0.012)), 1e-6, float(loop))]


def _switched() -> list[Check]:
    car = load_vehicle("typical-halfcar")
    t = time_grid(1.5, 1e-3)
    road = {"road": signals.bump(0.005, 0.5, 10.0)}
    lin = simulate(car, t, road, outputs=["seat_acc"], speed_m_s=10.0, hold="foh")
    quiet = {i: simulate_nonlinear(car, t, road, ["seat_acc"], speed_m_s=10.0,
                                   elements=("lift-off",), integrator=i).y[0]
             for i in INTEGRATORS}
    bench = seat_bench(load_vehicle("mixer-6x4"), duration_s=10.0, elements=())
    v = load_vehicle("mixer-6x4").spec.values
    m, k, c = v["seat.mass"], v["seat.suspension.k"], v["seat.suspension.c"]
    w = 2 * np.pi * bench.f_hz
    closed = np.abs(k + 1j * c * w) / np.abs(k - m * w**2 + 1j * c * w)
    return [
        *[Check(f"{i} nonlinear integrator, no element acting (a 5 mm bump)",
                "the linear engine (first-order hold)", _rel(y, lin.y[0]), 1e-9,
                float(np.abs(y).max())) for i, y in quiet.items()],
        _hermite_against_exact(),
        Check("seat bench: linear transmissibility of mixer-6x4's seat",
              "base-excited seat |k + icw| / |k - mw^2 + icw|", _rel(bench.linear, closed),
              1e-9, float(bench.linear.max())),
    ]


def _hermite_against_exact() -> Check:
    """mixer-6x4 over a 16 cm bump at 30 km/h with every element (the seat's IFF loop at
    g = 100, leak 2 rad/s, saturating): the two integrators' seats at 1 kHz."""
    car, v = load_vehicle("mixer-6x4"), 30 / 3.6
    t = time_grid(1.2, 1e-3)
    seat = {i: simulate_nonlinear(car, t, {"road": signals.bump(0.16, 0.5, v)}, ["seat_acc"],
                                  speed_m_s=v, controller=IFFController(100.0, leak_rad_s=2),
                                  elements=ELEMENTS, integrator=i).y[0] for i in INTEGRATORS}
    peak = float(np.abs(seat["exact"]).max())
    return Check("hermite nonlinear integrator, every element (a 16 cm bump): the seat",
                 "the exact integrator (each regime's own solution), of the peak",
                 float(np.abs(seat["hermite"] - seat["exact"]).max() / peak), 1e-6, peak)


def nonlinear_checks() -> list[Check]:
    return _spine() + _leaf() + _switched()
