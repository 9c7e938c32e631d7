import numpy as np
import pytest
from scipy import signal as sps
from scipy.integrate import solve_ivp

from mixervib import AnalysisInputError, frequency_response, settling_time, simulate
from mixervib.linear import signals
from mixervib.linear.time import discretise, time_grid


def ode_reference(ss, t, u_of_t, rows):
    """A tight-tolerance ODE solution of x' = A x + B u(t), for comparison only."""
    sol = solve_ivp(lambda tt, x: ss.A @ x + ss.B @ u_of_t(tt), (t[0], t[-1]),
                    np.zeros(ss.A.shape[0]), t_eval=t, method="Radau", rtol=1e-10, atol=1e-14,
                    jac=ss.A)
    return ss.C[rows] @ sol.y + ss.D[rows] @ np.array([u_of_t(tt) for tt in t]).T


def test_step_response_matches_tight_ode(typical):
    ss = typical.state_space()
    t = time_grid(2.0, 1e-3)
    outs = ["seat_disp", "body_pitch_disp", "seat_acc", "front_tyre_force"]
    tr = simulate(ss, t, {"road_front": signals.step(0.02)}, outputs=outs, hold="zoh")
    i = ss.input_index("road_front")

    def u(tt):
        v = np.zeros(len(ss.inputs))
        v[i] = 0.02
        return v

    ref = ode_reference(ss, t, u, [ss.output_index(o) for o in outs])
    scale = np.abs(ref).max(axis=1, keepdims=True)
    assert np.max(np.abs(tr.y - ref) / scale) < 1e-6


def test_zoh_and_foh_match_scipy_cont2discrete(paper):
    ss = paper.state_space()
    for hold in ("zoh", "foh"):
        Phi, G0, G1 = discretise(ss.A, ss.B, 1e-4, hold)
        Ad, Bd, *_ = sps.cont2discrete((ss.A, ss.B, ss.C, ss.D), 1e-4, method=hold)
        assert np.allclose(Phi, Ad, rtol=1e-10, atol=1e-14)
        if hold == "zoh":
            assert np.allclose(G0, Bd, rtol=1e-10, atol=1e-18)
        else:
            # scipy's FOH state is shifted, x_s[k] = x[k] - G1 u[k], so Bd = G0 + Phi G1
            assert np.allclose(G0 + Phi @ G1, Bd, rtol=1e-9, atol=1e-18)


def test_steady_sine_agrees_with_frf(car):
    modes_w = 50.0
    dt = 2e-4
    t = time_grid(30.0, dt)
    out = "seat_disp"
    tr = simulate(car, t, {"engine_force": signals.sine(1000.0, modes_w)}, outputs=out)
    H = frequency_response(car, "engine_force", out, [modes_w])()[0]
    expected = 1000.0 * np.abs(H) * np.sin(modes_w * t + np.angle(H))
    # the slowest mode (typical: body bounce, zeta w = 0.67/s) has decayed by exp(-16)
    tail = t > 24.0
    err = np.max(np.abs(tr[out][tail] - expected[tail])) / (1000.0 * np.abs(H))
    # what is left is the first-order hold's error on a sine, (w dt)^2 / 12 (8.3e-6 here)
    assert err < 1.05 * (modes_w * dt) ** 2 / 12


def test_bump_reaches_the_rear_axle_after_the_wheelbase(paper):
    v = 10.0
    t = time_grid(1.0, 1e-4)
    tr = simulate(paper, t, {"road": signals.bump(0.05, 0.5, v)}, outputs="rear_axle_disp",
                  speed_m_s=v)
    delay = paper.params.wheelbase / v
    front, rear = tr.u[tr.inputs.index("road_front")], tr.u[tr.inputs.index("road_rear")]
    assert t[np.flatnonzero(front > 0)[0]] == pytest.approx(1e-4)
    assert t[np.flatnonzero(rear > 0)[0]] == pytest.approx(delay, abs=1.5e-4)
    assert np.allclose(np.interp(t - delay, t, front, left=0.0), rear, atol=1e-4 * 0.05)
    # the rear axle moves mostly once the bump reaches it
    y = np.abs(tr["rear_axle_disp"])
    assert y[t < delay].max() < 0.1 * y[t >= delay].max()


def test_array_and_callable_inputs_agree(typical):
    t = time_grid(1.0, 1e-3)
    f = signals.bump(0.03, 0.4, 8.0)
    a = simulate(typical, t, {"road": f}, outputs="seat_disp", speed_m_s=8.0)
    b = simulate(typical, t, {"road": f(t)}, outputs="seat_disp", speed_m_s=8.0)
    # the array is interpolated at t - delay, exact where the bump is linear between samples
    assert np.max(np.abs(a["seat_disp"] - b["seat_disp"])) < 1e-3 * np.abs(a["seat_disp"]).max()


def test_initial_conditions_free_decay_of_a_mode(paper):
    """Start on the seat mode's shape: the seat decays as exp(-zeta w t) at the mode's pace."""
    from mixervib import modes

    mr = modes(paper)
    k = mr.find("seat")
    t = time_grid(1.0, 1e-4)
    q0 = mr.shapes[:, k] / np.abs(mr.shapes[:, k]).max() * 0.01
    tr = simulate(paper, t, {"engine_force": np.zeros_like(t)}, outputs="seat_disp", q0=q0)
    y = tr["seat_disp"]
    zeta_w = -mr.poles[k].real
    # successive positive peaks shrink by exp(-zeta w T_d)
    peaks = [i for i in range(1, len(y) - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1] and y[i] > 0]
    ratio = y[peaks[4]] / y[peaks[3]]
    period = t[peaks[4]] - t[peaks[3]]
    assert ratio == pytest.approx(np.exp(-zeta_w * period), rel=2e-3)
    assert period == pytest.approx(2 * np.pi / mr.poles[k].imag, rel=2e-3)


def test_settling_time_of_known_signals():
    t = np.linspace(0, 10, 100001)
    # exp(-t) leaves the 2 % band of its peak at ln(50)
    assert settling_time(t, np.exp(-t), reference="peak", y_final=0.0) == pytest.approx(
        np.log(50), abs=2e-4)
    # first-order step 1 - exp(-t/tau): 2 % band of the step at tau ln(50)
    tau = 0.5
    y = 1 - np.exp(-t / tau)
    assert settling_time(t, y, y_final=1.0) == pytest.approx(tau * np.log(50), abs=2e-4)
    # a signal that is still moving at the end has not settled
    assert settling_time(t, np.sin(t)) is None
    assert settling_time(t, np.zeros_like(t)) == 0.0


@pytest.mark.parametrize(("args", "message"), [
    ((1.0, 0.0), "dt = 0.0 s"),
    ((1.0, 2.0), "dt = 2 s is not below duration = 1 s"),
    ((float("nan"), 0.1), "duration = nan"),
    ((1e4, 1e-6), "steps; accepted: at most"),
])
def test_bad_time_grid(args, message):
    with pytest.raises(AnalysisInputError, match=message):
        time_grid(*args)


def test_bad_inputs_to_simulate(paper):
    t = time_grid(0.1, 1e-3)
    with pytest.raises(AnalysisInputError,
                       match="3 samples; accepted: a 1-D signal, one sample per time sample"):
        simulate(paper, t, {"road_front": np.zeros(3)})
    with pytest.raises(AnalysisInputError, match="non-finite"):
        simulate(paper, t, {"road_front": np.full(t.size, np.nan)})
    with pytest.raises(AnalysisInputError, match="equally spaced"):
        simulate(paper, np.array([0.0, 0.1, 0.3]), {"road_front": np.zeros(3)})
    with pytest.raises(AnalysisInputError, match=r"shape \(1, 101\); accepted: a 1-D"):
        simulate(paper, t, {"road_front": np.zeros((1, t.size))})
    with pytest.raises(AnalysisInputError, match="complex samples"):  # not Im dropped
        simulate(paper, t, {"road_front": np.zeros(t.size, dtype=complex)})
    with pytest.raises(AnalysisInputError, match="not numbers"):
        simulate(paper, t, {"road_front": ["0.0"] * t.size})
    with pytest.raises(AnalysisInputError, match="steps go from 0.000999"):
        simulate(paper, t.astype(np.float32), {"road_front": np.zeros(t.size)})
    for bad in (np.nan, np.inf):  # a NaN step passed every comparison of the old check
        tb = t.copy()
        tb[t.size // 2] = bad
        with pytest.raises(AnalysisInputError, match="t_s has non-finite samples"):
            simulate(paper, tb, {"road_front": np.zeros(t.size)})
    with pytest.raises(AnalysisInputError, match="bump length = -1"):
        signals.bump(0.1, -1.0, 10.0)
