import os
from dataclasses import replace

import control
import numpy as np
import pytest

from mixervib import HalfCar, SignalNameError, frequency_response
from mixervib.errors import AnalysisInputError
from mixervib.linear.frequency import log_grid
from mixervib.linear.statespace import StateSpace
from mixervib.lumped.assembly import assemble
from mixervib.lumped.reference import quarter_car, quarter_car_transmissibility, seat_on_rigid_base
from mixervib.paper import paper_fig5

W = np.geomspace(1.0, 1.0e4, 400)
PROPER = ["seat_disp", "seat_acc", "body_pitch_vel", "seat_leg_force", "front_tyre_force",
          "front_susp_defl", "engine_rel_disp", "seat_rel_disp"]


def direct_solve(car, input_name, output_name, w):
    """Second-order route, no state space: (K - w^2 M + j w C) q = (F0 + j w F1) u."""
    m = car.model
    i, o = m.inputs.index(input_name), m.outputs.index(output_name)
    out = []
    for wk in w:
        s = 1j * wk
        q = np.linalg.solve(m.K + s * m.C + s * s * m.M, m.F0[:, i] + s * m.F1[:, i])
        y = (m.Yq[o] + s * m.Yv[o] + s * s * m.Ya[o]) @ q + m.Y0[o, i] + s * m.Y1[o, i]
        out.append(y)
    return np.array(out)


def test_against_python_control(car):
    ss = car.state_space()
    fr = frequency_response(ss, list(ss.inputs), PROPER, W)
    ref = control.frequency_response(ss.select(outputs=PROPER).to_control(), W).complex
    assert fr.H.shape == ref.shape
    scale = np.abs(ref).max(axis=2, keepdims=True)
    assert np.max(np.abs(fr.H - ref) / scale) < 1e-9


@pytest.mark.parametrize("inp", ["road_front", "road_rear", "engine_force", "drum_force",
                                 "seat_actuator"])
def test_against_direct_second_order_solve(car, inp):
    for out in ("seat_disp", "seat_acc", "front_tyre_force", "seat_leg_force"):
        got = frequency_response(car, inp, out, W)()
        ref = direct_solve(car, inp, out, W)
        assert np.allclose(got, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max()), (inp, out)


def test_tyre_damping_needs_and_gets_the_road_velocity(paper_params):
    car = HalfCar(replace(paper_params, c_WF=5.0e4, c_WR=8.0e4))
    for out in ("front_axle_acc", "front_tyre_force", "seat_disp", "front_axle_vel"):
        got = frequency_response(car, "road_front", out, W)()
        assert np.allclose(got, direct_solve(car, "road_front", out, W), rtol=1e-8), out
    with pytest.raises(SignalNameError, match="front_axle_acc"):
        car.state_space().to_control()


def test_reciprocity(car):
    """Maxwell-Betti: engine force -> seat relative motion = seat actuator -> engine motion."""
    a = frequency_response(car, "engine_force", "seat_rel_disp", W)()
    b = frequency_response(car, "seat_actuator", "engine_disp", W)()
    assert np.allclose(a, b, rtol=1e-9, atol=1e-15)
    c = frequency_response(car, "drum_force", "engine_disp", W)()
    d = frequency_response(car, "engine_force", "body_bounce_disp", W)()
    p = car.params
    e = frequency_response(car, "engine_force", "body_pitch_disp", W)()
    assert np.allclose(c, d + p.L_D * e, rtol=1e-9)


def test_static_gain(car):
    ss = car.state_space()
    static = [o for o in ss.outputs if not o.endswith(("_vel", "_acc"))]
    rows = [ss.outputs.index(o) for o in static]
    dc = -ss.C[rows] @ np.linalg.solve(ss.A, ss.B) + ss.D[rows]
    w0 = 1e-6
    fr = frequency_response(ss, list(ss.inputs), static, [w0])
    # per output, the size of its response at 1 rad/s (some static gains are exactly 0)
    scale = np.abs(frequency_response(ss, list(ss.inputs), static, [1.0]).H[:, :, 0]).max(
        axis=1, keepdims=True)
    assert np.all(np.abs(fr.H[:, :, 0] - dc) <= 1e-6 * scale)
    # a velocity is j w times its displacement, so it vanishes with w like that
    vel = frequency_response(ss, list(ss.inputs), ["seat_vel", "body_pitch_vel"], [w0])
    disp = frequency_response(ss, list(ss.inputs), ["seat_disp", "body_pitch_disp"], [w0])
    assert np.allclose(vel.H, 1j * w0 * disp.H, rtol=1e-9, atol=0)
    # physics: a slow heave of the ground lifts everything by the same amount
    heave = frequency_response(ss, "road_heave", ["seat_disp", "body_bounce_disp",
                                                  "seat_rel_disp", "front_tyre_force"], [1e-6])
    assert np.allclose(heave.H[:2, 0, 0], 1.0, rtol=1e-6)
    assert np.allclose(heave.H[2:, 0, 0], 0.0, atol=1e-6)


def test_seat_transmissibility_closed_form(paper_params, paper):
    """Chassis-to-seat is the 1-DOF base-excitation transmissibility, whatever drives it."""
    p = paper_params
    f5 = paper_fig5(paper, W)
    s = 1j * W
    closed = (p.k_P + p.c_P * s) / (p.k_P + p.c_P * s + p.m_P * s**2)
    assert np.allclose(f5.chassis_to_seat, closed, rtol=1e-8)
    (peak,) = f5.peaks("chassis_to_seat")
    assert peak["omega_rad_s"] == pytest.approx(73.5, rel=0.02)


def test_reference_seat_and_quarter_car_transmissibility():
    m, k, c = 90.0, 4.0e4, 600.0
    so = assemble(seat_on_rigid_base(m, k, c))
    ss = StateSpace.from_second_order(so, ("m", "N"))
    got = frequency_response(ss, "base", "x_disp", W)()
    s = 1j * W
    assert np.allclose(got, (k + c * s) / (k + c * s + m * s * s), rtol=1e-10)
    args = (4000.0, 500.0, 3.0e5, 2.0e4, 2.0e6)
    ss = StateSpace.from_second_order(assemble(quarter_car(*args)), ("m",))
    got = frequency_response(ss, "road", "body_disp", W)()
    assert np.allclose(got, quarter_car_transmissibility(W, *args), rtol=1e-10)


def test_road_input_delays_the_rear(paper):
    v = 12.0
    fr = frequency_response(paper, ["road", "road_front", "road_rear"], "seat_disp", W,
                            speed_m_s=v)
    tau = paper.params.wheelbase / v
    assert np.allclose(fr.H[0, 0], fr.H[0, 1] + np.exp(-1j * W * tau) * fr.H[0, 2])


def test_frf_result_accessors(paper):
    fr = frequency_response(paper, "road_heave", "seat_disp", W)
    d = fr.to_dict()
    assert set(d) >= {"omega_rad_s", "mag", "phase_deg"}
    assert np.allclose(fr.db(), 20 * np.log10(np.array(d["mag"])))
    assert fr.f_hz[0] == pytest.approx(1 / (2 * np.pi))


@pytest.mark.parametrize(("args", "message"), [
    ((10.0, 1.0, 10), "w-min = 10 rad/s is not below w-max = 1 rad/s"),
    ((0.0, 1.0, 10), "w-min = 0.0 rad/s"),
    ((1.0, float("inf"), 10), "w-max = inf"),
    ((1.0, 10.0, 1), "n = 1"),
])
def test_bad_grid(args, message):
    with pytest.raises(AnalysisInputError, match=message.replace("(", r"\(")):
        log_grid(*args)


def test_unknown_names(paper):
    with pytest.raises(SignalNameError, match=r"did you mean seat_disp\?"):
        frequency_response(paper, "road_front", "seat_dsp", W)
    with pytest.raises(SignalNameError, match=r"input 'road_frnt' is unknown \(did you mean"):
        frequency_response(paper, "road_frnt", "seat_disp", W)
    with pytest.raises(AnalysisInputError, match="needs a speed"):
        frequency_response(paper, "road", "seat_disp", W)
    with pytest.raises(SignalNameError, match="output \\['seat_disp'\\] is unknown"):
        frequency_response(paper, "road_front", [["seat_disp"]], W)  # unhashable: unknown
    ss = paper.state_space()
    assert [ss.output_index(o) for o in ss.outputs] == list(range(len(ss.outputs)))
    assert [ss.input_index(i) for i in ss.inputs] == list(range(len(ss.inputs)))


@pytest.mark.parametrize("w", [[], [[1.0, 2.0]], [1.0, np.nan], [np.inf, 1.0], [-1e-9, 1.0],
                               [1.0, -np.inf], [np.nan]])
def test_bad_frequencies_are_one_line(paper, w):
    with pytest.raises(AnalysisInputError, match="finite values >= 0 rad/s"):
        frequency_response(paper, "road_front", "seat_disp", np.array(w, dtype=float))


def test_threads_split_the_grid_and_give_the_same_digits(monkeypatch):
    """The second-order FRF on 1, 2 and 3 threads (spans of whole 32-frequency blocks,
    at least 8 of them a thread) is the same bit for bit, and equals python-control;
    the thread count follows MIXERVIB_THREADS, then OMP_NUM_THREADS, and a bad value is
    one line naming the variable."""
    from mixervib import threads
    from mixervib.vehicles import load_vehicle

    ss = load_vehicle("mixer-8x4").state_space()
    w = np.geomspace(1.0, 1.0e4, 1000)
    got = {}
    for n in (1, 2, 3):
        monkeypatch.setenv("MIXERVIB_THREADS", str(n))
        assert threads.thread_count() == n
        parts = threads.spans(w.size, 32, 8)
        assert len(parts) == min(n, 32 // 8) and parts[0][0] == 0 and parts[-1][1] == w.size
        assert all(b == c for (_, b), (c, _) in zip(parts[:-1], parts[1:], strict=True))
        assert all(a % 32 == 0 for a, _ in parts)
        got[n] = frequency_response(ss, list(ss.inputs), list(ss.outputs), w).H
    assert np.array_equal(got[1], got[2]) and np.array_equal(got[1], got[3])
    full = ss.select(outputs=[o for o, d in zip(ss.outputs, ss.D_dot, strict=True)
                              if not d.any()])
    ref = control.frequency_response(full.to_control(), w).complex
    rows = [ss.outputs.index(o) for o in full.outputs]
    assert np.abs(got[2][rows] - ref).max() <= 1e-12 * np.abs(ref).max()
    assert threads.spans(100, 32, 8) == [(0, 100)]  # too small to split
    monkeypatch.delenv("MIXERVIB_THREADS")
    for omp, want in (("1", 1), ("3,2", 3), ("many", len(os.sched_getaffinity(0)))):
        monkeypatch.setenv("OMP_NUM_THREADS", omp)  # another library's: read, never refused
        assert threads.thread_count() == want
    for bad in ("0", "two", "-1", "5000"):
        monkeypatch.setenv("MIXERVIB_THREADS", bad)
        with pytest.raises(AnalysisInputError, match=f"MIXERVIB_THREADS = '{bad}'; accepted: a "
                           "whole number from 1 to 1024"):
            threads.thread_count()


def test_a_failing_span_raises_after_every_span_ended():
    from mixervib import threads

    done = []

    def fn(a, b):
        if a == 0:
            raise ValueError("first span")
        done.append((a, b))

    with pytest.raises(ValueError, match="first span"):
        threads.run(fn, [(0, 1), (1, 2), (2, 3)])
    assert sorted(done) == [(1, 2), (2, 3)]


def test_a_stack_decomposed_and_summed_on_threads_equals_one_thread(monkeypatch):
    """The stacked residue form (the variants' FRF, the study's closed loops) split over
    two threads, against the same on one: the eigen-decomposition per variant and the
    residue sums with their guard agree to rounding, and against the direct solve."""
    from mixervib.linear.batch import batched_frf

    rng = np.random.default_rng(7)
    nv, n = 300, 8
    A = rng.normal(size=(nv, n, n)) - 4.0 * np.eye(n)
    B, C = rng.normal(size=(nv, n, 2)), rng.normal(size=(nv, 3, n))
    D = np.zeros((nv, 3, 2))
    w = np.geomspace(0.1, 100.0, 50)
    got = {}
    for k in ("1", "2"):
        monkeypatch.setenv("MIXERVIB_THREADS", k)
        got[k] = batched_frf(A, B, C, D, w)
    scale = np.abs(got["1"]).max(axis=-1, keepdims=True)
    assert np.abs(got["1"] - got["2"]).max() / scale.min() < 1e-12
    direct = np.einsum("von,vwnm->vomw", C, np.linalg.solve(
        1j * w[None, :, None, None] * np.eye(n) - A[:, None], B[:, None].astype(complex)))
    assert np.abs(got["2"] - direct).max() / scale.min() < 1e-9


def test_the_kernel_s_plan_is_made_once_per_model_and_selection_and_freed_with_it():
    """The second-order FRF's arguments (matrices, Givens pattern, output table) are kept
    per model and selection while the model lives, and the names' lookups per state
    space, selection and speed; the answer is the same as the first call's, bit for
    bit."""
    import gc

    from mixervib.linear import frequency as fq

    car = HalfCar("paper")
    ss = car.state_space()
    so = ss.mechanical_model
    w = np.geomspace(1.0, 1e3, 300)
    first = frequency_response(ss, "road_front", ["seat_acc", "seat_disp"], w).H
    plans, selections = fq._KEPT[id(so)][1], fq._KEPT[id(ss)][1]
    assert len(plans) == 1 and len(selections) == 1
    again = frequency_response(ss, "road_front", ["seat_acc", "seat_disp"], w).H
    assert len(plans) == 1 and len(selections) == 1 and np.array_equal(first, again)
    frequency_response(ss, "road_rear", "seat_acc", w)
    assert len(plans) == 2 and len(selections) == 2
    # the road's rear delay is wheelbase / speed: each speed its own selection
    slow, fast = (frequency_response(ss, "road", "seat_acc", w, speed_m_s=v).H
                  for v in (5.0, 20.0))
    assert len(selections) == 4 and not np.allclose(slow, fast)
    assert np.array_equal(slow, frequency_response(ss, "road", "seat_acc", w,
                                                   speed_m_s=5.0).H)
    for _ in range(2):  # a bad name is refused every time, never kept
        with pytest.raises(SignalNameError, match="seat_ac"):
            frequency_response(ss, "road_front", "seat_ac", w)
        with pytest.raises(SignalNameError):
            frequency_response(ss, "road_front", [["seat_acc"]], w)
    assert len(selections) == 4
    keys = id(so), id(ss)
    del car, ss, so, plans, selections
    gc.collect()
    assert not set(keys) & set(fq._KEPT)


def _threaded_sum_in_a_forked_child(_):
    from mixervib import threads

    out = [0, 0]

    def fn(a, b):
        out[a] = b

    threads.run(fn, [(0, 1), (1, 2)])
    return out


def test_a_forked_child_makes_its_own_threads(monkeypatch):
    """A child forked after the parent used its pool (a user's multiprocessing.Pool with
    the fork start method) runs its spans instead of queueing them for threads it does
    not have (it hung before the fork handler)."""
    import multiprocessing

    from mixervib import threads

    threads.run(lambda a, b: None, [(0, 1), (1, 2)])  # the parent's pool exists
    with multiprocessing.get_context("fork").Pool(1) as pool:
        result = pool.map_async(_threaded_sum_in_a_forked_child, [0])
        assert result.get(timeout=30) == [[1, 2]]
