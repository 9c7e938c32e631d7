"""The switched integrator's compiled loops (quiet steps between events, the switching
function inside a step) against their numpy twins, on a run where every element acts."""

from __future__ import annotations

import numpy as np
import pytest

from mixervib.control.iff import IFFController
from mixervib.linear import kernels, signals
from mixervib.linear.kernels import events
from mixervib.linear.kernels import switched as twins
from mixervib.linear.time import time_grid
from mixervib.vehicles import load_vehicle
from mixervib.vehicles.nonlinear import simulate_nonlinear


def _run():
    car = load_vehicle("mixer-6x4")
    t = time_grid(1.2, 1e-3)
    return simulate_nonlinear(car, t, {"road": signals.bump(0.16, 0.5, 30 / 3.6)},
                              ["seat_acc", "actuator_force", "steer_tyre_load"],
                              speed_m_s=30 / 3.6, controller=IFFController(100.0, leak_rad_s=2),
                              elements=("lift-off", "stops", "dampers", "friction",
                                        "saturation"), integrator="exact")


def _same_run(a, b, t_tol: float, y_tol: float):
    """Two runs of :func:`_run`: the same events (more than 50) to ``t_tol`` s and outputs
    to ``y_tol`` of each one's range."""
    assert len(a.events) == len(b.events) > 50
    times = np.array([e[0] for e in a.events]) - np.array([e[0] for e in b.events])
    assert np.abs(times).max() < t_tol
    scale = np.abs(b.y).max(axis=1, keepdims=True)
    assert np.max(np.abs(a.y - b.y) / scale) < y_tol


@pytest.mark.skipif(not kernels.COMPILED, reason="numba not installed")
def test_compiled_switched_loops_equal_their_twins(monkeypatch):
    compiled = _run()
    monkeypatch.setattr(kernels, "quiet_steps", twins.quiet_steps_numpy)
    monkeypatch.setattr(kernels, "locate", events.locate_numpy)
    _same_run(compiled, _run(), 1e-12, 1e-10)


def _drifting_system():
    """A mode with every kind of slow part: an oscillator (10 rad/s, 5 % damping), a body
    with neither spring nor damper under a constant force (a double zero: a Jordan
    block), a conserved state (a stuck slider: a zero row) and a slow leak (0.5 rad/s);
    inputs w = [u, u', 1]."""
    A = np.zeros((6, 6))
    A[0, 1], A[1, 0], A[1, 1] = 1.0, -100.0, -1.0  # oscillator
    A[1, 4] = 30.0  # the stuck slider's offset pushes it
    A[2, 3] = 1.0  # the free body: position' = velocity, velocity' = force
    A[5, 5], A[5, 0] = -0.5, 2.0  # a leaky integrator of the oscillator
    Bw = np.zeros((6, 3))
    Bw[1, 0], Bw[3, 2], Bw[5, 1] = 100.0, -9.81, 1.0
    return A, Bw


def test_a_modes_form_solves_it_as_the_exponential_does():
    """The Schur split (slow block by its series, the rest in modal form) against the
    first-order hold's block exponential, on a mode whose plain modal form is refused."""
    from mixervib.linear.modal_time import modal_form
    from mixervib.linear.switched_modes import foh, switched_form

    A, Bw = _drifting_system()
    assert modal_form(A, 1e6) is None  # the double zero: no trustworthy eigenvectors
    form = switched_form(A, Bw)
    assert form is not None and form.T0.shape == (4, 4)  # free body, slider, leak
    rng = np.random.default_rng(3)
    x, wa, wb = rng.normal(size=6), rng.normal(size=3), rng.normal(size=3)
    wa[2] = wb[2] = 1.0
    h = 1e-3
    for tau in (1e-12, 3.7e-4, h):
        phi, g0, g1 = foh(A, Bw, tau)
        ref = phi @ x + g0 @ wa + g1 @ (wa + (wb - wa) * tau / h)
        assert np.allclose(form.state(x, wa, wb, h, tau), ref, rtol=0, atol=1e-13), tau


@pytest.mark.parametrize("h", [1e-3, 3.7e-4, 0.05])
def test_a_modes_step_from_its_form_equals_the_exponentials(h):
    """The whole step's matrices from the form (its modes' hold gains, the slow block's
    phi-functions) against the block exponential of the first-order hold, on the mode
    with every kind of slow part: equal to rounding (measured 7e-15)."""
    from mixervib.linear.switched_modes import foh, switched_form

    A, Bw = _drifting_system()
    ours, ref = switched_form(A, Bw).step(h), foh(A, Bw, h)
    for a, b in zip(ours, ref, strict=True):
        assert np.abs(a - b).max() <= 1e-13 * np.abs(b).max()


def test_modes_met_in_passing_step_by_their_form(monkeypatch):
    """On the run where every element acts, the quiet steps of the modes met in passing
    come from their forms (the exponential only for the first mode and the settled ones:
    a handful), and the run equals the one where every step is the exponential's: the
    same events to 1e-10 s and the outputs to 1e-9 of their range (measured 1.1e-11 s and
    2.3e-10)."""
    from mixervib.linear import switched_modes

    calls = []
    real_foh = switched_modes.foh
    monkeypatch.setattr(switched_modes, "foh", lambda *a: calls.append(1) or real_foh(*a))
    formed = _run()
    assert 0 < len(calls) < 10
    monkeypatch.setattr(switched_modes.Modes, "_step",
                        lambda self, mode, h: real_foh(*self.matrices(mode), h))
    _same_run(formed, _run(), 1e-10, 1e-9)


def test_a_mode_that_settles_is_stepped_by_the_exponential():
    """A mode's step is its form's until it has taken EXACT_AFTER quiet steps, then the
    exponential's (made again at that count); the first mode's always is."""
    from mixervib.linear import switched_modes

    A, Bw = _drifting_system()
    modes = switched_modes.Modes(A, Bw, [], A.shape[0])
    assert modes.initial == ()
    exact = switched_modes.foh(A, Bw, 1e-3)
    assert all(np.array_equal(a, b) for a, b in zip(modes.step((), 1e-3), exact, strict=True))
    other = (1,)  # a mode that is not the first: its form's matrices, then the exponential's
    modes.matrices = lambda mode: (A, Bw)
    before = modes.step(other, 1e-3)
    assert not all(np.array_equal(a, b) for a, b in zip(before, exact, strict=True))
    modes.settle(other, 1e-3, switched_modes.EXACT_AFTER - 1)
    assert modes.step(other, 1e-3) is before
    modes.settle(other, 1e-3, 1)
    assert all(np.array_equal(a, b) for a, b in zip(modes.step(other, 1e-3), exact,
                                                    strict=True))


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_the_event_search_finds_a_drifting_bodys_crossing(kernel):
    """A guard on the free body's position (it rises at 1 m/s against -9.81 m/s^2): the
    crossing of 30 mm within a 50 ms step, against the closed form
    x(t) = v0 t - 9.81 t^2 / 2, from the compiled search and its twin alike."""
    from mixervib.linear.switched_modes import switched_form

    locate = events.locate_compiled if kernel == "compiled" else events.locate_numpy
    if locate is None:
        pytest.skip("numba not installed")
    A, Bw = _drifting_system()
    form = switched_form(A, Bw)
    x = np.zeros(6)
    x[3] = 1.0  # m/s upward
    h, level = 0.05, 0.03
    types = np.array([0], dtype=np.int64)  # guard: level - position >= 0
    r0 = np.zeros((1, 9))
    r0[0, 2], r0[0, 8] = -1.0, level
    wa = wb = np.array([0.0, 0.0, 1.0])
    x_end, x_tau, changed = np.empty(6), np.empty(6), np.zeros(1, dtype=np.int8)
    tau = locate(types, r0, r0.copy(), np.zeros(1), np.zeros(1), form.ev, form.V, form.Vinv,
                 form.VB, form.T0, form.W, form.Winv, form.WB, x, x_end, False, wa, wb, h,
                 np.zeros(1, dtype=np.int8), x_tau, changed)
    g = 9.81
    exact = (1.0 - np.sqrt(1.0 - 2 * g * level)) / g  # the first time up to the level
    assert tau == pytest.approx(exact, rel=1e-10, abs=1e-12 * h)
    assert changed[0] == 1 and x_tau[2] == pytest.approx(level, rel=1e-9)
    assert x_end[2] == pytest.approx(h - g * h * h / 2, rel=1e-12)


def test_a_mode_without_a_modal_form_is_searched_by_the_exponential(monkeypatch):
    """The fallback for a mode whose fast part has no trustworthy eigenvectors (none is
    known on the shipped vehicles): every mode forced onto it, the run where every element
    acts gives the same events (1e-10 s; measured 1.6e-12) and outputs (1e-8 of their
    range; measured 1.4e-11)."""
    from mixervib.linear import switched_modes

    modal = _run()
    monkeypatch.setattr(switched_modes, "switched_form", lambda A, Bw: None)
    _same_run(modal, _run(), 1e-10, 1e-8)


def test_a_schur_form_that_fails_leaves_the_mode_to_the_exponential(monkeypatch):
    """LAPACK's Schur iteration failing for a mode gives it no form (the exponential's
    search above takes it), not an error."""
    from mixervib.linear import switched_modes

    def fails(A):
        raise np.linalg.LinAlgError("dgees did not converge")

    monkeypatch.setattr(switched_modes, "_slow_first", fails)
    assert switched_modes.switched_form(*_drifting_system()) is None
