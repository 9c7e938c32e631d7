"""Tyre lift-off (issue 15, first element): the switched integrator against the linear
engine where no tyre leaves the ground, and against an independent Radau solution of the
equations of motion with the unilateral tyre force written out here (its stiffness and
damping from the vehicle file, not from the model's output maps)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mixervib as mv
from mixervib.errors import AnalysisInputError
from mixervib.linear import signals
from mixervib.linear.time import assemble_inputs, time_grid
from mixervib.vehicles import load_vehicle
from mixervib.vehicles.nonlinear import (
    INTEGRATORS,
    parse_elements,
    simulate_nonlinear,
    tyre_load_name,
)
from mixervib.vehicles.reference import dampers_of, nonlinear_rhs

TOL = {"exact": 1e-7, "hermite": 1e-6}
"""Of the peaks, against Radau at rtol 1e-10: the exact integrator's own (it measured 1e-9
to 2e-9 here), and the issue's 1e-6 for the hermite one (fourth order in the step: measured
below, each test's docstring)."""


def _bump(h):
    return {"road": signals.bump(h, 0.5, 10.0)}


@pytest.mark.parametrize("name", ["typical-halfcar", "mixer-6x4", "mixer-6x4-3d"])
def test_no_tyre_off_the_ground_is_the_linear_engine(name):
    car = load_vehicle(name)
    t = time_grid(1.5, 1e-3)
    outs = ["seat_acc", "seat_disp"] + [f"{ty.input[5:]}_tyre_force" for ty in car.tyres()]
    lin = mv.simulate(car, t, _bump(0.005), outputs=outs, speed_m_s=10.0, hold="foh")
    for elements, integrator in [(e, i) for e in (("lift-off",), ()) for i in INTEGRATORS]:
        nl = simulate_nonlinear(car, t, _bump(0.005), outs, speed_m_s=10.0,
                                elements=elements, integrator=integrator)
        assert nl.integrator == integrator
        assert not nl.events and all(v == 0.0 for v in nl.lift_off_s.values())
        scale = np.abs(lin.y).max(axis=1, keepdims=True)
        assert np.max(np.abs(nl.y - lin.y) / scale) < 1e-9


def _radau(car, t, u, stops=(), dampers=()):
    """Radau (rtol 1e-10) on :func:`mixervib.vehicles.reference.nonlinear_rhs`: the seat,
    every tyre's load and the displacements at the samples."""
    rhs, tyres = nonlinear_rhs(car, t, u, stops, dampers)
    m = car.model
    n = m.M.shape[0]
    dt = t[1] - t[0]
    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(2 * n), method="Radau", rtol=1e-10,
                    atol=1e-13, t_eval=t, max_step=dt)
    q, v = sol.y[:n], sol.y[n:]
    ud = np.gradient(u, dt, axis=1)  # a damper's force at a sample: the mean slope there
    loads = []
    for j, dof, k, c, p in tyres:
        spring = p + k * (u[j] - q[dof])
        loads.append(np.where(spring > 0, np.maximum(spring + c * (ud[j] - v[dof]), 0), 0))
    return q[m.dofs.index("seat")], np.array(loads), q


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("name, height", [("typical-halfcar", 0.15), ("mixer-6x4", 0.2)])
def test_lift_off_against_radau(name, height, integrator, reference):
    """A bump that throws the tyres off the ground: the seat and every tyre's load against
    Radau at rtol 1e-10, to :data:`TOL` of their peaks (measured 1e-9 to 2e-9 exact)."""
    car = load_vehicle(name)
    t = time_grid(1.2, 1e-3)
    u = assemble_inputs(car.state_space(), t, _bump(height), 10.0)
    outs = ["seat_disp"] + [tyre_load_name(ty.input) for ty in car.tyres()]
    nl = simulate_nonlinear(car, t, _bump(height), outs, speed_m_s=10.0, integrator=integrator)
    seat, loads, _ = reference(("lift-off", name, height), lambda: _radau(car, t, u))
    assert np.max(np.abs(nl.y[0] - seat)) < TOL[integrator] * np.abs(seat).max()
    err = np.max(np.abs(nl.y[1:] - loads), axis=1) / np.abs(loads).max(axis=1)
    assert np.all(err < TOL[integrator]), err
    assert all(v > 0 for v in nl.lift_off_s.values())  # every tyre left the ground
    assert nl.y[1:].min() == 0.0  # and a load is never negative
    for ty in car.tyres():  # each tyre's events alternate, beginning with a lift-off
        regimes = [r for _, n, r in nl.events if n == ty.input]
        assert regimes[0] == 1 and all(a != b for a, b in zip(regimes, regimes[1:],
                                                              strict=False))


def test_elements_are_named_or_refused_by_name():
    assert parse_elements("none") == () and parse_elements("lift-off") == ("lift-off",)
    with pytest.raises(AnalysisInputError, match="did you mean stops"):
        parse_elements("lift-off,stopz")
    assert parse_elements("all") == ("lift-off", "stops", "dampers", "friction")
    assert parse_elements("all", controller=True)[-1] == "saturation"
    with pytest.raises(AnalysisInputError, match="accepted with --control iff"):
        parse_elements("stops,saturation")


def test_simulate_command_with_lift_off(capsys):
    from mixervib.cli import main

    base = ["simulate", "--preset", "typical", "--input", "road", "--signal", "bump",
            "--amplitude", "0.15", "--speed", "36", "--duration", "1.5", "--dt", "1e-3"]
    assert main([*base, "--output", "seat_acc"]) == 0
    err = capsys.readouterr().err
    assert "tyre load goes negative" in err and "--nonlinear lift-off" in err
    assert main([*base, "--output", "front_tyre_load", "--nonlinear", "lift-off",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["nonlinear"] == ["lift-off"] and d["stop_impacts"] == {}
    assert d["lift_off_s"]["road_front"] > 0 and min(d["y"]) == 0 and d["unit"] == "N"
    assert main([*base, "--output", "seat_acc", "--nonlinear", "saturation"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--control iff" in err


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_stops_and_lift_off_against_radau(integrator, reference):
    """mixer-6x4 over a 16 cm bump at 30 km/h: the steer axle's progressive bump stop, the
    cab's and the seat's end stops close, the tyres leave the ground. Against Radau with
    the stops' deflections from the independent assembly (mixervib.vehicles.reference), to
    :data:`TOL` (hermite measured 1.1e-7 on the seat, 3e-7 on the loads)."""
    from mixervib.vehicles.catalogue import shipped_text
    from mixervib.vehicles.reference import reference_model

    car = load_vehicle("mixer-6x4")
    t = time_grid(1.5, 1e-3)
    road = {"road": signals.bump(0.16, 0.5, 30 / 3.6)}
    u = assemble_inputs(car.state_space(), t, road, 30 / 3.6)
    stops = reference_model(shipped_text("mixer-6x4"), "full", stops=True)
    outs = ["seat_disp"] + [tyre_load_name(ty.input) for ty in car.tyres()]
    nl = simulate_nonlinear(car, t, road, outs, speed_m_s=30 / 3.6,
                            elements=("lift-off", "stops"), integrator=integrator)
    seat, loads, q = reference("stops", lambda: _radau(car, t, u, stops))
    assert np.max(np.abs(nl.y[0] - seat)) < TOL[integrator] * np.abs(seat).max()
    err = np.max(np.abs(nl.y[1:] - loads), axis=1) / np.abs(loads).max(axis=1)
    assert np.all(err < TOL[integrator]), err
    closed = {k for k, v in nl.stop_impacts.items() if v["count"]}
    assert {"steer.spring.up_stop", "steer.spring.up_stop2", "seat.suspension.up_stop",
            "cab.front_mount.up_stop"} <= closed
    for name, sgn, d, gap, k, c in stops:  # each stop's peak force, from Radau's motion
        travel = sgn * (d @ q) - gap
        rate = sgn * (d @ np.gradient(q, t, axis=1))
        ref = np.where(travel > 0, np.maximum(k * travel + c * rate, 0), 0).max()
        got = nl.stop_impacts[name]["peak_force_n"]
        assert got == pytest.approx(ref, rel=1e-3, abs=1e-6 * k * gap), name


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_asymmetric_dampers_with_stops_and_lift_off_against_radau(integrator, reference):
    """Every element at once on mixer-6x4 (a 16 cm bump at 30 km/h): dampers three times
    harder in rebound with a blow-off, the stops, lift-off; against Radau with the dampers'
    law written out from the file's tables, to :data:`TOL`."""
    from mixervib.vehicles.catalogue import shipped_text
    from mixervib.vehicles.reference import reference_model

    text = shipped_text("mixer-6x4")
    car = load_vehicle("mixer-6x4")
    t = time_grid(1.5, 1e-3)
    road = {"road": signals.bump(0.16, 0.5, 30 / 3.6)}
    u = assemble_inputs(car.state_space(), t, road, 30 / 3.6)
    stops = reference_model(text, "full", stops=True)
    dampers = dampers_of(text)
    assert len(dampers) == 3
    outs = ["seat_disp"] + [tyre_load_name(ty.input) for ty in car.tyres()]
    nl = simulate_nonlinear(car, t, road, outs, speed_m_s=30 / 3.6,
                            elements=("lift-off", "stops", "dampers"), integrator=integrator)
    seat, loads, _ = reference("dampers", lambda: _radau(car, t, u, stops, dampers))
    assert np.max(np.abs(nl.y[0] - seat)) < TOL[integrator] * np.abs(seat).max()
    err = np.max(np.abs(nl.y[1:] - loads), axis=1) / np.abs(loads).max(axis=1)
    assert np.all(err < TOL[integrator]), err
    linear_dampers = simulate_nonlinear(car, t, road, outs, speed_m_s=30 / 3.6,
                                        elements=("lift-off", "stops"))
    assert np.max(np.abs(linear_dampers.y[0] - nl.y[0])) > 1e-3 * np.abs(seat).max()


@pytest.mark.parametrize("edit, message", [
    (("up_stop_gap_mm = 60.0", "up_stop_gapp_mm = 60.0"), "did you mean up_stop_gap_m"),
    (("up_stop_gap2_mm = 80.0", "up_stop_gap2_mm = 50.0"), "is not beyond up_stop_gap"),
    (("down_stop_gap_mm = 90.0", "# no gap"), "down_stop_k without down_stop_gap"),
    (("down_c_n_s_m = 45000.0", "# no rebound rate"), "up_c without down_c"),
    (("up_stop_k_n_m = 4000000.0", "up_stop_k_n_m = -4.0e6"), "accepted: above 0"),
    (("friction_beta_mm = 5.0        # and its decay", "# its decay"),
     "friction without friction_beta"),
    (("down_stop_gap_mm = 90.0", "down_stop_gap_mm = 90.0\nactuator_stroke_mm = 20.0"),
     "actuator_stroke on a link without an actuator"),
])
def test_bad_nonlinear_items_are_one_line(edit, message):
    from mixervib.errors import ParameterError
    from mixervib.vehicles.catalogue import shipped_text
    from mixervib.vehicles.reader import read_vehicle_text

    text = shipped_text("mixer-6x4")
    assert edit[0] in text
    with pytest.raises(ParameterError, match=message) as err:
        read_vehicle_text(text.replace(edit[0], edit[1], 1), "t.toml")
    assert "\n" not in str(err.value)


def _energy_imbalance(name, elements, h, dt=5e-5, T=0.8, integrator="exact"):
    """max |T + V + dissipated - input work - the elements' work| over the record, over the
    total work: M q'' + C q' + K q = F0 u + F1 u' + G f times q', integrated (trapezoid;
    the input's slope term exactly, q' F1 s over a step being s F1 dq)."""
    from mixervib.linear.corrected import simulate_corrected
    from mixervib.linear.switched import simulate_switched
    from mixervib.linear.time import _initial_state
    from mixervib.vehicles.nonlinear import contacts_of

    car = load_vehicle(name)
    ss, model = car.state_space(), car.model
    t = time_grid(T, dt)
    v0, length = 30 / 3.6, 0.8  # a smooth hump (no slope jump where it starts and ends)
    hump = lambda tt: np.where((tt > 0) & (tt < length / v0), h * 0.5 * (  # noqa: E731
        1 - np.cos(2 * np.pi * np.clip(tt, 0, length / v0) * v0 / length)), 0.0)
    u = assemble_inputs(ss, t, {"road": hump}, v0)
    fo, els = contacts_of(car, elements)
    m, n = u.shape[0], len(model.dofs)
    Bw = np.hstack([fo.B[:, :m], np.zeros((fo.B.shape[0], m + 1))])
    Dw = np.hstack([fo.D[:, :m], fo.D_dot[:, :m], np.zeros((fo.D.shape[0], 1))])
    x0 = _initial_state(ss, None, None, u)
    x0 = np.concatenate([x0, np.zeros(fo.A.shape[0] - x0.size)])  # leaf sliders centred
    run = simulate_switched if integrator == "exact" else simulate_corrected
    res = run(fo.A, Bw, fo.C, Dw, els, u, dt, x0, np.gradient(u, dt, axis=1))
    assert res.events  # the elements did act
    q = res.states[:n]
    v = res.states[n:2 * n] + fo.B[:n, :m] @ u
    G = np.array([model.M @ e.state[n:2 * n] for e in els]).T

    def integral(p):
        return np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * dt)])

    slope = np.diff(u, axis=1) / dt
    f1 = np.concatenate([[0.0], np.cumsum(np.einsum("it,it->t", slope,
                                                    model.F1.T @ np.diff(q, axis=1)))])
    p_u = np.einsum("it,it->t", v, model.F0 @ u)
    p_f = np.einsum("it,it->t", v, G @ res.corrections)
    stored = (0.5 * np.einsum("it,ij,jt->t", v, model.M, v)
              + 0.5 * np.einsum("it,ij,jt->t", q, model.K, q))
    dissipated = integral(np.einsum("it,ij,jt->t", v, model.C, v))
    balance = stored + dissipated - integral(p_u) - f1 - integral(p_f)
    work = integral(np.abs(p_u))[-1] + np.abs(f1).max() + integral(np.abs(p_f))[-1]
    return np.abs(balance).max() / work


@pytest.mark.parametrize("name, elements, height", [
    ("typical-halfcar", ("lift-off",), 0.15),
    ("mixer-6x4", ("stops", "dampers"), 0.16),
    ("mixer-6x4", ("stops", "dampers", "friction"), 0.16),
])
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_energy_balance(name, elements, height, integrator):
    """Kinetic + potential + dissipated = the road's work + the elements' work, to 1e-6 of
    the work (at 20 kHz: the check's trapezoid is the limit, the integrator is exact). Not
    with the mixers' damped tyres lifting off: a damped tyre touching down takes a force
    step c v, which a sampled quadrature resolves to O(dt) only (measured 1e-5 at 10 kHz);
    that case is checked against Radau above."""
    assert _energy_imbalance(name, elements, height, integrator=integrator) < 1e-6


def test_ride_time_route_with_the_nonlinear_elements():
    """ride --nonlinear: on a smooth road at low speed no element acts and the result is the
    linear time route's (1e-9); on a class E road the stops close and the tyres leave the
    ground, and the JSON says so. Refused on the spectral route and with a controller."""
    from mixervib.comfort.ride import ride

    car = load_vehicle("mixer-6x4")
    elements = ("lift-off", "stops", "dampers")
    smooth = ride(car, "A", 20.0, method="time", duration_s=4.0, nonlinear=("lift-off",
                                                                             "stops"))
    linear = ride(car, "A", 20.0, method="time", duration_s=4.0)
    assert smooth.to_dict()["stop_impacts"] and not any(
        v["count"] for v in smooth.to_dict()["stop_impacts"].values())
    assert smooth.axes["z"].a_w_rms == pytest.approx(linear.axes["z"].a_w_rms, rel=1e-9)
    rough = ride(car, "E", 60.0, method="time", duration_s=2.0, nonlinear=elements).to_dict()
    assert rough["nonlinear"] == list(elements) and max(rough["lift_off_s"].values()) > 0
    assert any(v["count"] for v in rough["stop_impacts"].values())
    with pytest.raises(AnalysisInputError, match="method 'time'"):
        ride(car, "C", 60.0, nonlinear=("stops",))
    with pytest.raises(AnalysisInputError, match="control none or iff"):
        ride(car, "C", 60.0, method="time", control="skyhook", nonlinear=("stops",))
    with pytest.raises(AnalysisInputError, match="with control iff"):
        ride(car, "C", 60.0, method="time", nonlinear=("saturation",))
    iff = ride(car, "A", 20.0, method="time", duration_s=4.0, control="iff", gain=20.0,
               nonlinear=("stops", "saturation"))
    iff_linear = ride(car, "A", 20.0, method="time", duration_s=4.0, control="iff",
                      gain=20.0)
    assert not iff.to_dict()["saturation"]["seat.actuator"]["count"]
    assert iff.axes["z"].a_w_rms == pytest.approx(iff_linear.axes["z"].a_w_rms, rel=1e-9)
