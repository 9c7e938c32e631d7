"""The hermite integrator (mixervib.linear.corrected): the linear part exact, the elements'
forces as inputs held by cubic Hermite polynomials within the step. Checked here against
the exact integrator (mixervib.linear.switched: each regime's own exact solution) for its
order in the step, its phi-functions against quadrature, its part-steps (modal form)
against its whole steps (the matrix exponential), its compiled run against the numpy
twin, and its invariants; against Radau in test_nonlinear, test_leaf_friction and
test_saturation, where every check runs with both integrators."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import quad

from mixervib.cli import main
from mixervib.cli.options import INTEGRATOR_CHOICES
from mixervib.control.iff import IFFController
from mixervib.errors import AnalysisInputError
from mixervib.excitation.road import iso8608_profile
from mixervib.linear import corrected, kernels, signals
from mixervib.linear.elements import Slider
from mixervib.linear.kernels import corrected as twin
from mixervib.linear.kernels import hermite_steps
from mixervib.linear.time import time_grid
from mixervib.vehicles import load_vehicle
from mixervib.vehicles.nonlinear import INTEGRATORS, simulate_nonlinear

EVERY = ("lift-off", "stops", "dampers", "friction", "saturation")
V = 60 / 3.6


def _class_d(duration_s, dt, integrator, elements=EVERY):
    """mixer-6x4 on class D at 60 km/h, the seat's IFF loop (g = 300, leak 2 rad/s) at its
    limit: the bench's record."""
    car = load_vehicle("mixer-6x4")
    prof = iso8608_profile("D", length_m=V * duration_s + 50, dx_m=0.05, seed=3)
    road = {"road": lambda tt: np.interp(V * np.asarray(tt), prof.x_m, prof.z_m)}
    return simulate_nonlinear(car, time_grid(duration_s, dt), road,
                              ["seat_disp", "actuator_force"], speed_m_s=V,
                              controller=IFFController(300.0, leak_rad_s=2.0),
                              elements=elements, integrator=integrator)


def _bump_run(integrator="hermite"):
    car = load_vehicle("mixer-6x4")
    return simulate_nonlinear(car, time_grid(1.2, 1e-3),
                              {"road": signals.bump(0.16, 0.5, 30 / 3.6)},
                              ["seat_acc", "actuator_force", "steer_tyre_load"],
                              speed_m_s=30 / 3.6, controller=IFFController(100.0, leak_rad_s=2),
                              elements=EVERY, integrator=integrator)


@pytest.mark.parametrize("elements", [("lift-off", "stops", "dampers"), EVERY])
def test_fourth_order_in_the_step(elements, monkeypatch):
    """Its error against the exact integrator on 2 s of class D, over three halvings of the
    step from 2 ms to 0.25 ms, falls as the step's fourth power (measured: order 4.4 and
    3.9 on the seat, 4.3 and 3.9 on the actuator's force; single halvings 10 to 24), and is
    below 1e-6 of the peaks at 1 ms (measured 1.1e-8 to 2.4e-7): the hold's error, not the
    events'. (2 ms is beyond the hold's default limit on the 6x4, |lambda| dt = 0.75:
    lifted here to measure the order.)"""
    monkeypatch.setattr(corrected, "HOLD_LIMIT", 1.0)
    errors = []
    for dt in (2e-3, 1e-3, 5e-4, 2.5e-4):
        a, b = (_class_d(2.0, dt, i, elements) for i in ("hermite", "exact"))
        assert a.integrator == "hermite" and b.integrator == "exact"
        assert len(a.events) == len(b.events) > 100
        errors.append(np.abs(a.y - b.y).max(axis=1) / np.abs(b.y).max(axis=1))
    assert np.all(errors[1] < 1e-6), errors[1]
    order = np.log2(errors[0] / errors[-1]) / 3
    assert np.all(order > 3.5), (order, errors)


@pytest.mark.parametrize("z", [0.0, 1e-9, 0.3 + 0.2j, -0.9, 1.5j, -40 + 30j, 2.5])
def test_phi_functions_against_quadrature(z):
    """psi_k = int_0^tau e^(lambda (tau - s)) (s / tau)^k ds, k = 0..3, on both sides of
    the series' radius (|lambda tau| = 1), to 1e-12 of quad's; the hold shapes (sums of
    the psi_k with coefficients up to 3, cancelling where lambda tau is large) from the
    twin and the compiled gains to 1e-12 of the largest psi_k, against the same sums of
    quad's psi_k."""
    tau = 1e-3
    lam = np.array([z / tau])
    e, *psi = twin.phis(lam, tau)
    assert e[0] == pytest.approx(np.exp(z), rel=1e-15)
    ref = []
    for k, p in enumerate(psi):
        def part(s, f, k=k):
            return f(np.exp(lam[0] * (tau - s)) * (s / tau) ** k)

        ref.append(quad(part, 0, tau, args=(np.real,), epsabs=0, epsrel=1e-13)[0] + 1j * quad(
            part, 0, tau, args=(np.imag,), epsabs=0, epsrel=1e-13)[0])
        assert abs(p[0] - ref[k]) < 1e-12 * abs(ref[k]), (k, p[0], ref[k])
    q0, q1, q2, q3 = ref
    shapes = [q0 - 3 * q2 + 2 * q3, tau * (q1 - 2 * q2 + q3), 3 * q2 - 2 * q3, tau * (q3 - q2)]
    floor = 1e-12 * max(abs(q) for q in ref)
    gains = np.zeros((9, 1), complex)
    hermite_steps.phi_gains(lam[0], tau, gains, 0)
    _, t0, t1, H = twin.hermite_shapes(lam, tau)
    for k, want in enumerate(shapes):
        scale = floor * (tau if k in (1, 3) else 1.0)
        assert abs(H[k][0] - want) < scale, (k, H[k][0], want)
        assert abs(gains[3 + k, 0] - want) < scale, (k, gains[3 + k, 0], want)
    for got, want in zip(gains[:3, 0], [e[0], t0[0], t1[0]], strict=True):
        assert got == pytest.approx(want, rel=1e-13, abs=1e-30)


def _model_and_state():
    """The 6x4's hermite model with every element, a state and inputs of a bump's size."""
    from mixervib.vehicles.elements import contacts_of

    car = load_vehicle("mixer-6x4")
    fo, els = contacts_of(car, EVERY, IFFController(100.0, leak_rad_s=2.0))
    m = len(car.state_space().inputs)
    Bw = np.hstack([fo.B[:, :m], np.zeros((fo.B.shape[0], m + 1))])
    model = corrected.corrected_model(fo.A, Bw, els, 1e-3)
    rng = np.random.default_rng(4)
    x = 1e-2 * rng.standard_normal(fo.A.shape[0])
    u0, slope = 0.02 * rng.standard_normal(m), 0.3 * rng.standard_normal(m)
    w0 = np.concatenate([u0, slope, [1.0]])
    w1 = np.concatenate([u0 + 1e-3 * slope, slope, [1.0]])
    wd = np.concatenate([slope, np.zeros(m + 1)])
    return model, twin._Model(model.arrays()), x, w0, w1, wd


@pytest.mark.parametrize("active", [0, 5, 17])
def test_a_part_step_of_a_whole_step_is_the_whole_step(active):
    """The part-step (modal form, phi-functions) over the whole step equals the whole step
    (the matrix exponential of the hold's input chain) to 1e-11 of the state, with none,
    5 and 17 terms active (measured 8e-16 to 2e-14): two constructions of the same
    solution."""
    model, m, x, w0, w1, wd = _model_and_state()
    assert model is not None and model.U.shape[1] >= active
    S = np.arange(active, dtype=np.int64)
    whole, rate = twin.step_numpy(m, S, x, w0, w1, wd, model.h, True)
    part, rate_p = twin.step_numpy(m, S, x, w0, w1, wd, model.h, False)
    assert np.abs(part - whole).max() < 1e-11 * np.abs(whole).max()
    assert np.abs(rate_p - rate).max() < 1e-10 * np.abs(rate).max()


@pytest.mark.skipif(not kernels.COMPILED, reason="numba not installed")
def test_the_compiled_run_equals_its_twin(monkeypatch):
    """The same events (more than 50, to 1e-9 s) and outputs (1e-8 of their range) from
    the compiled run and the numpy twin over 1.2 s with every element (measured 7.5e-11 s
    and 3.6e-13: an event where a guard's rate is small locates to rounding over that rate)."""
    fast = _bump_run()
    monkeypatch.setattr(kernels, "corrected_run", twin.run_numpy)
    slow = _bump_run()
    assert len(fast.events) == len(slow.events) > 50
    times = np.array([e[0] for e in fast.events]) - np.array([e[0] for e in slow.events])
    assert np.abs(times).max() < 1e-9
    assert [e[1:] for e in fast.events] == [e[1:] for e in slow.events]
    scale = np.abs(slow.y).max(axis=1, keepdims=True)
    assert np.max(np.abs(fast.y - slow.y) / scale) < 1e-8


def test_slipping_sliders_and_a_clamp_hold_their_forces_exactly():
    """While a slider slips its force is its slip force, and while the actuator is clamped
    its force is the limit, to rounding (the hold's error in their own states is removed
    after every step), as in the exact integrator."""
    from mixervib.linear.time import assemble_inputs
    from mixervib.vehicles.nonlinear import run_switched

    car = load_vehicle("mixer-6x4")
    t = time_grid(1.2, 1e-3)
    u = assemble_inputs(car.state_space(), t, {"road": signals.bump(0.16, 0.5, 30 / 3.6)},
                        30 / 3.6)
    ss = car.state_space()
    els, res = run_switched(car, u, 1e-3, EVERY, [ss.output_index("seat_acc")],
                            IFFController(100.0, leak_rad_s=2.0))
    assert res.integrator == "hermite"
    slipping = 0
    for j, e in enumerate(els):
        if isinstance(e, Slider):
            at = res.regimes[j] != 0
            slipping += np.count_nonzero(at)
            assert np.allclose(np.abs(res.forces[j][at]), e.slip, rtol=1e-12, atol=0)
    assert slipping > 100
    clamp = [j for j, e in enumerate(els) if e.name == "seat.actuator"][0]
    held = res.regimes[clamp] != 0
    assert np.count_nonzero(held) > 10
    assert np.allclose(np.abs(res.forces[clamp][held]), 400.0, rtol=1e-12, atol=0)


def test_a_pure_integrator_beside_the_sliders():
    """A pure IFF integrator (leak 0) has a line of equilibria (a zero eigenvalue) beside
    the stuck sliders' conserved positions; their offsets move the equilibrium without
    driving the integrator, so the first regime keeps a modal form and the hermite
    integrator runs: within 1e-6 of the exact one over a 16 cm bump (measured 5.9e-8 on
    the seat, 5.9e-7 on the actuator's force)."""
    car = load_vehicle("mixer-6x4")
    t = time_grid(2.0, 1e-3)
    runs = {i: simulate_nonlinear(car, t, {"road": signals.bump(0.16, 0.5, 30 / 3.6)},
                                  ["seat_disp", "actuator_force"], speed_m_s=30 / 3.6,
                                  controller=IFFController(100.0, leak_rad_s=0.0),
                                  elements=EVERY, integrator=i) for i in INTEGRATORS}
    assert runs["hermite"].integrator == "hermite"
    assert runs["hermite"].saturation["seat.actuator"]["count"] >= 1
    a, b = runs["hermite"].y, runs["exact"].y
    assert np.all(np.abs(a - b).max(axis=1) < 1e-6 * np.abs(b).max(axis=1))


def test_where_it_does_not_apply_the_exact_one_runs(monkeypatch):
    """A conserved state that drives a zero mode (a Jordan block: here a slider's offset
    integrated) has no modal form; where the first regime has none the exact integrator
    runs, and the result says so."""
    A0 = np.array([[0.0, 1.0], [0.0, 0.0]])  # x0' = s, s' = 0
    assert corrected._base_form(A0, np.zeros((2, 1))) is None
    monkeypatch.setattr(corrected, "_base_form", lambda A0, B0: None)
    r = _bump_run()
    assert r.integrator == "exact" and r.to_dict()["integrator"] == "exact"
    assert len(r.events) > 50


@pytest.mark.parametrize("dt, integrator", [(1e-3, "exact"), (1e-4, "hermite")])
def test_a_step_too_long_for_the_hold_runs_the_exact_one(dt, integrator):
    """paper-halfcar's fastest mode (|lambda| = 2,503 rad/s) is beyond the hold's limit at
    1 ms (|lambda| dt = 2.5: the hold's error there 5.8e-4 of the seat's peak): the exact
    integrator runs; at 0.1 ms (0.25) the hermite one, within 1e-6 of it (measured
    6.9e-8)."""
    car = load_vehicle("paper-halfcar")
    t = time_grid(1.2, dt)
    runs = {i: simulate_nonlinear(car, t, {"road": signals.bump(0.15, 0.5, 10.0)},
                                  ["seat_acc"], speed_m_s=10.0, integrator=i,
                                  elements=("lift-off", "stops", "dampers"))
            for i in INTEGRATORS}
    assert runs["hermite"].integrator == integrator
    a, b = runs["hermite"].y, runs["exact"].y
    assert np.abs(a - b).max() < 1e-6 * np.abs(b).max()


def test_a_run_that_is_not_finite_is_made_again_by_the_exact_one(monkeypatch):
    """Should the hold's equations ever be singular (a NaN in a state), the result is not
    returned: the exact integrator runs instead."""
    real = kernels.corrected_run

    def poisoned(arrays, u, dt, k, x, reg, X, R, *rest):
        out = real(arrays, u, dt, k, x, reg, X, R, *rest)
        X[0, -1] = np.nan
        return out

    monkeypatch.setattr(kernels, "corrected_run", poisoned)
    r = _bump_run()
    assert r.integrator == "exact" and np.all(np.isfinite(r.y))


def test_buffers_of_one_step_s_room_give_the_same_run(monkeypatch):
    """A run stops for more room before a step that might not have it: a step may add its
    changes' limit plus one event per element (its last cut can change them all) and one
    grazing per element. With buffers of just that room the run resumes after nearly every
    event, never writes past a buffer, and gives the same events and outputs."""
    full = _bump_run()
    calls = []
    real = kernels.corrected_run

    def counted(arrays, u, dt, k, x, reg, X, R, events, graz, max_events):
        out = real(arrays, u, dt, k, x, reg, X, R, events, graz, max_events)
        calls.append((out[2] <= events.shape[0] and out[3] <= graz.shape[0],
                      events.shape[0], graz.shape[0], reg.size))
        return out

    monkeypatch.setattr(corrected, "EVENT_ROWS", 1)
    monkeypatch.setattr(corrected, "GRAZING_ROWS", 1)
    monkeypatch.setattr(kernels, "corrected_run", counted)
    small = _bump_run()
    n_el = calls[0][3]
    assert all(c[0] for c in calls) and len(calls) > 10
    assert calls[0][1:3] == (corrected.MAX_EVENTS_PER_STEP + n_el, n_el)
    assert small.integrator == full.integrator == "hermite"
    assert small.events == full.events and small.grazings == full.grazings
    np.testing.assert_array_equal(small.y, full.y)


def test_a_step_with_too_many_changes_is_refused_in_one_line(monkeypatch):
    monkeypatch.setattr(corrected, "MAX_EVENTS_PER_STEP", 1)
    with pytest.raises(AnalysisInputError) as err:
        _bump_run()
    assert "more than 1 changes" in str(err.value) and "\n" not in str(err.value)
    assert "accepted: a smaller time step" in str(err.value)


def test_the_integrator_is_named_or_refused(capsys):
    assert INTEGRATOR_CHOICES == INTEGRATORS
    with pytest.raises(AnalysisInputError, match="integrator 'rk4' is unknown"):
        simulate_nonlinear(load_vehicle("typical-halfcar"), time_grid(0.1, 1e-3),
                           {"road_front": np.zeros(101)}, integrator="rk4")
    args = ["simulate", "--vehicle", "mixer-6x4", "--signal", "bump", "--amplitude", "0.1",
            "--input", "road", "--dt", "1e-3", "--duration", "1", "--nonlinear", "lift-off"]
    assert main(args + ["--json"]) == 0
    assert json.loads(capsys.readouterr().out)["integrator"] == "hermite"
    assert main(args + ["--integrator", "exact", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["integrator"] == "exact"
    assert main(args + ["--integrator", "hermit"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--integrator" in err and "hermit" in err and "\n" not in err


def test_a_first_compile_says_so_and_warm_compiles_ahead(monkeypatch, capsys):
    """A kernel's first run in a process that takes longer than the notice's delay prints
    one line on stderr; a kernel already loaded prints nothing; ``mixervib warm`` runs
    both integrators and names them."""
    import time

    class Fresh:
        signatures: list = []

    monkeypatch.setitem(kernels.TWINS, "corrected_run", (Fresh(), twin.run_numpy))
    with kernels.first_compile_notice("corrected_run", "the kernel", seconds=0.01):
        time.sleep(0.2)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "compiling the kernel" in err
    Fresh.signatures = ["loaded"]
    with kernels.first_compile_notice("corrected_run", "the kernel", seconds=0.01):
        time.sleep(0.2)
    assert capsys.readouterr().err == ""
    monkeypatch.undo()
    assert main(["warm", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["compiled"] == list(INTEGRATORS)
