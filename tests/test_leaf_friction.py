"""Leaf springs' interleaf friction (issue 15): the Iwan fit against Fancher's model, the
loop's area against the energy its sliders dissipate, and the switched integrator
against a hybrid Radau solution whose stick and slip are located by solve_ivp's own
events on the equations written out (mixervib.vehicles.hybrid_reference)."""

from __future__ import annotations

import numpy as np
import pytest

from mixervib.linear import signals
from mixervib.linear.time import assemble_inputs, time_grid
from mixervib.vehicles import load_vehicle
from mixervib.vehicles.hybrid_reference import hybrid_solution, leaves_of, seat_iff
from mixervib.vehicles.leaf import (
    fancher_force,
    iwan_force,
    iwan_from_fancher,
    iwan_loop_area,
)
from mixervib.vehicles.nonlinear import INTEGRATORS, simulate_nonlinear, tyre_load_name
from mixervib.vehicles.reference import dampers_of, reference_model

F_F, BETA = 4000.0, 0.005  # the shipped drive packs' friction


def test_iwan_fit_follows_fanchers_model():
    """Forces sum to F_f; large loops dissipate Fancher's 4 F_f (A - beta) (closed form of
    the exponential branches); the branches within 8 % of F_f of Fancher's on a large
    stroke and 17 % on a small one (the models differ there)."""
    sliders = iwan_from_fancher(F_F, BETA)
    assert all(k > 0 and s > 0 for k, s in sliders)
    assert sum(s for _, s in sliders) == pytest.approx(F_F, rel=1e-12)
    A = 20 * BETA
    fancher_area = 2 * F_F * (2 * A - 2 * BETA * (1 - np.exp(-2 * A / BETA)))
    assert iwan_loop_area(sliders, -A, A) == pytest.approx(fancher_area, rel=1e-9)
    for amp, tol in ((6 * BETA, 0.08), (0.4 * BETA, 0.17)):
        d = amp * np.sin(np.linspace(0, 4 * np.pi, 40001))
        diff = iwan_force(d, sliders) - fancher_force(d, F_F, BETA)
        assert np.abs(diff[20000:]).max() < tol * F_F
    # the initial (locked) stiffness: Fancher's 2 F_f / beta after a reversal
    assert sum(k for k, _ in sliders) == pytest.approx(2 * F_F / BETA, rel=0.2)


def test_loop_area_is_the_energy_the_sliders_dissipate():
    """A displacement cycle between two extremes: the loop's area by the shoelace rule on
    the force-deflection samples equals the closed form sum 2 slip (range - 2 slip/k)."""
    sliders = iwan_from_fancher(F_F, BETA)
    for low, high in ((-0.01, 0.012), (-0.002, 0.001)):
        mid, half = 0.5 * (low + high), 0.5 * (high - low)
        d = mid + half * np.sin(np.linspace(-np.pi / 2, 3.5 * np.pi, 200001))
        f = iwan_force(d, sliders)
        last = d.size // 2  # the second cycle: closed
        loop = np.trapezoid(f[last:], d[last:])
        assert abs(loop) == pytest.approx(iwan_loop_area(sliders, low, high), rel=1e-6)


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("elements", [("lift-off", "friction"),
                                      ("lift-off", "stops", "dampers", "friction")])
def test_friction_against_hybrid_radau(elements, integrator, reference):
    """mixer-6x4 over a bump at 30 km/h: the drive packs lock and slide (and the drive tyres
    leave the ground: the reference always lets them); the seat, the leaves' peak forces
    and their sliders' work against Radau with the stick and slip located by solve_ivp."""
    from mixervib.vehicles.catalogue import shipped_text

    text = shipped_text("mixer-6x4")
    car = load_vehicle("mixer-6x4")
    t = time_grid(1.0, 1e-3)
    h = 0.16 if "stops" in elements else 0.05
    road = {"road": signals.bump(h, 0.5, 30 / 3.6)}
    u = assemble_inputs(car.state_space(), t, road, 30 / 3.6)
    leaves = leaves_of(text)
    assert len(leaves) == 2
    stops = reference_model(text, "full", stops=True) if "stops" in elements else ()
    dampers = dampers_of(text) if "dampers" in elements else ()
    outs = ["seat_disp"] + [tyre_load_name(ty.input) for ty in car.tyres()]
    nl = simulate_nonlinear(car, t, road, outs, speed_m_s=30 / 3.6, elements=elements,
                            integrator=integrator)
    y = reference(elements, lambda: hybrid_solution(car, t, u, stops=stops, dampers=dampers,
                                                    leaves=leaves))
    n = car.model.M.shape[0]
    seat = y[car.model.dofs.index("seat")]
    assert np.max(np.abs(nl.y[0] - seat)) < 1e-6 * np.abs(seat).max()
    fric = nl.leaf_friction
    for (d, sliders), name in zip(leaves, sorted(fric), strict=True):
        pos = y[2 * n:][:len(sliders)] if name.endswith("axle1.spring.leaf") else \
            y[2 * n + len(leaves[0][1]):]
        force = sum(k * (d @ y[:n] - p) for (k, _), p in zip(sliders, pos, strict=True))
        assert fric[name]["peak_force_n"] == pytest.approx(np.abs(force).max(), rel=1e-6)
        slid = sum(s * np.abs(np.diff(p)).sum() for (_, s), p in zip(sliders, pos,
                                                                      strict=True))
        assert fric[name]["dissipated_j"] == pytest.approx(slid, rel=1e-5)
        assert 0 < fric[name]["locked_s"] < t[-1]


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_every_element_against_the_hybrid_solution(integrator, reference):
    """mixer-6x4 over a 16 cm bump at 30 km/h with every element: tyres that leave the
    ground, stops (the seat onto its end stops and the actuator onto its stroke's ends),
    asymmetric dampers, both drive packs sliding and the seat's IFF loop (g = 100, leak
    2 rad/s) saturating at 400 N: the seat and the actuator's force against Radau with the
    stick, slip, clamp and release located by solve_ivp, to 1e-6 of their peaks."""
    from mixervib.control.iff import IFFController
    from mixervib.vehicles.catalogue import shipped_text

    text = shipped_text("mixer-6x4")
    car = load_vehicle("mixer-6x4")
    t = time_grid(1.5, 1e-3)
    road = {"road": signals.bump(0.16, 0.5, 30 / 3.6)}
    u = assemble_inputs(car.state_space(), t, road, 30 / 3.6)
    dampers = dampers_of(text)
    iff = seat_iff(text, 100.0, 2.0)
    nl = simulate_nonlinear(car, t, road, ["seat_disp", "actuator_force"], speed_m_s=30 / 3.6,
                            controller=IFFController(100.0, leak_rad_s=2.0),
                            elements=("lift-off", "stops", "dampers", "friction", "saturation"),
                            integrator=integrator)
    assert nl.saturation["seat.actuator"]["count"] >= 1
    assert sum(v["count"] for k, v in nl.stop_impacts.items() if "actuator" in k) >= 1
    assert all(0 < f["locked_s"] < t[-1] for f in nl.leaf_friction.values())
    y = reference("every element", lambda: hybrid_solution(
        car, t, u, stops=reference_model(text, "full", stops=True), dampers=dampers,
        leaves=leaves_of(text), iff=iff))
    seat = y[car.model.dofs.index("seat")]
    force = -iff.gain * y[-1]
    assert np.max(np.abs(nl.y[0] - seat)) < 1e-6 * np.abs(seat).max()
    assert np.max(np.abs(nl.y[1] - force)) < 1e-6 * iff.limit


def test_a_leafs_loop_in_the_truck_is_the_energy_its_friction_dissipates():
    """mixer-6x4 on a 2.5 Hz road sine, steady after 11.6 s: over one cycle of a drive pack,
    the force-deflection loop's area (trapezoid) = the sliders' slip |ds| = the closed
    form for a cycle between the pack's two extreme deflections; the force equals the
    play operator of the deflection (the Iwan law written independently)."""
    from mixervib.vehicles.nonlinear import leaf_pack, run_switched

    car = load_vehicle("mixer-6x4")
    ss = car.state_space()
    dt, f_hz = 5e-4, 2.5
    t = time_grid(12.0, dt)
    u = assemble_inputs(ss, t, {"road": signals.sine(0.008, 2 * np.pi * f_hz)}, 30 / 3.6)
    elements, res = run_switched(car, u, dt, ("friction",), [ss.output_index("seat_acc")])
    js, defl, force = leaf_pack(elements, res, "rear_bogie.axle1.spring.leaf")
    sliders = [(elements[j].k, elements[j].slip) for j in js]
    zs = res.states
    assert np.abs(force - iwan_force(defl, sliders)).max() < 1e-3 * F_F
    cycle = t > t[-1] - 1.0 / f_hz - 1e-12
    loop = np.trapezoid(force[cycle], defl[cycle])  # the work into the pack, J
    slid = sum(elements[j].dissipated(res.states[:, cycle]) for j in js)
    closed = iwan_loop_area(sliders, defl[cycle].min(), defl[cycle].max())
    stored = [0.5 * sum(k * (defl[i] - zs[elements[j].index, i]) ** 2 for j, (k, _) in
                        zip(js, sliders, strict=True)) for i in np.flatnonzero(cycle)[[0, -1]]]
    assert slid > 0.1 * closed > 0  # the pack slid (a locked pack would dissipate nothing)
    # the work into the pack = its springs' energy change + its sliders' (an identity) ...
    assert loop == pytest.approx(stored[1] - stored[0] + slid, rel=1e-5)
    # ... and in the steady state (measured 5e-6) the loop's area is what it dissipates
    assert loop == pytest.approx(slid, rel=1e-4) and slid == pytest.approx(closed, rel=1e-4)
