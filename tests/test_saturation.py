"""Actuator saturation with anti-windup (issue 15): IFF's integrator clamped while the
actuator is at its peak force. Against the linear closed loop where nothing saturates,
and against a hybrid Radau solution of the loop written out here (the seat leg's spring,
damper and direction from the independent assembly, the clamp's changes located by
solve_ivp's own events)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mixervib as mv
from mixervib.control.iff import IFFController, closed_loop
from mixervib.errors import AnalysisInputError
from mixervib.linear import signals
from mixervib.linear.time import assemble_inputs, time_grid
from mixervib.vehicles import load_vehicle
from mixervib.vehicles.catalogue import shipped_text
from mixervib.vehicles.nonlinear import INTEGRATORS, simulate_nonlinear
from mixervib.vehicles.reference import reference_model

SPEED = 30 / 3.6


def _road(h):
    return {"road": signals.bump(h, 0.5, SPEED)}


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("leak", [0.0, 2.0])
def test_an_unsaturated_loop_is_the_linear_closed_loop(leak, integrator):
    car = load_vehicle("mixer-6x4")
    t = time_grid(2.0, 1e-3)
    ctrl = IFFController(100.0, leak_rad_s=leak)
    outs = ["seat_acc", "seat_disp", "actuator_force"]
    nl = simulate_nonlinear(car, t, _road(0.01), outs, speed_m_s=SPEED,
                            elements=("saturation",), controller=ctrl, integrator=integrator)
    lin = mv.simulate(closed_loop(car.state_space(), ctrl), t, _road(0.01), outputs=outs,
                      speed_m_s=SPEED, hold="foh")
    assert nl.saturation["seat.actuator"]["count"] == 0
    scale = np.abs(lin.y).max(axis=1, keepdims=True)
    assert np.max(np.abs(nl.y - lin.y) / scale) < 1e-9


def _clamped_radau(car, t, u, g, leak, limit):
    """The seat's IFF loop with a clamped integrator, on the model's M, C, K, F0, F1 and
    the seat leg's k, c, d from the file: M q'' + C q' + K q = F0 u + F1 u' + d F_a,
    F_a = -g xi,
    xi' = F - leak xi (F = -k d.q - c d.q' + F_a, the leg's force on the seat) unless
    |F_a| = limit and the integrator pushes it further, then xi' = 0; the actuator's
    stroke ends, stops 50 k stiff beyond +-stroke, outside the leg (its sensor)."""
    m = car.model
    d, tab = reference_model(shipped_text("mixer-6x4"), "full", links=True)["seat.suspension"]
    k, c = tab["k_n_m"], tab["c_n_s_m"]
    n, dt = m.M.shape[0], t[1] - t[0]
    Minv = np.linalg.inv(m.M)

    def road(tt):
        i = min(int(tt / dt), t.size - 2)
        slope = (u[:, i + 1] - u[:, i]) / dt
        return u[:, i] + slope * (tt - t[i]), slope

    def free(s):  # xi' were it free
        q, v, xi = s[:n], s[n:2 * n], s[-1]
        return -k * (d @ q) - c * (d @ v) - g * xi - leak * xi

    stroke, k_end = tab["actuator_stroke_mm"] * 1e-3, 50.0 * k  # the stroke's hard ends

    def rhs(tt, s, mode):
        q, v, xi = s[:n], s[n:2 * n], s[-1]
        ui, ud = road(tt)
        rise = d @ q
        end = k_end * (max(0.0, rise - stroke) + min(0.0, rise + stroke))
        f = m.F0 @ ui + m.F1 @ ud - m.K @ q - m.C @ v + d * (-g * xi - end)
        return np.concatenate([v, Minv @ f, [0.0 if mode else free(s)]])

    def events(mode):
        if mode == 0:
            out = [lambda tt, s, _, a=a: limit - a * (-g * s[-1]) for a in (1.0, -1.0)]
        else:  # (solve_ivp hands the events rhs's args too)
            out = [lambda tt, s, _: mode * (-g) * free(s)]
        for e in out:
            e.terminal, e.direction = True, -1
        return out

    mode, state, t0, cols, first = 0, np.zeros(2 * n + 1), 0.0, [], True
    while True:
        grid = t[t >= t0] if first else t[t > t0]
        first = False
        sol = solve_ivp(rhs, (t0, t[-1]), state, method="Radau", rtol=1e-10, atol=1e-13,
                        t_eval=grid, events=events(mode), args=(mode,), max_step=dt)
        cols.append(np.asarray(sol.y).reshape(state.size, -1))
        hit = [j for j, te in enumerate(sol.t_events) if te.size]
        if not hit:
            break
        j = min(hit, key=lambda j: sol.t_events[j][0])
        t0, state = sol.t_events[j][0], sol.y_events[j][0]
        mode = 0 if mode else int(np.sign(-g * state[-1]))
    y = np.hstack(cols)
    return y[m.dofs.index("seat")], -g * y[-1]


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("leak, height", [(0.0, 0.12), (2.0, 0.16)])
def test_saturated_loop_against_radau(leak, height, integrator, reference):
    """Bumps that drive the seat actuator (g = 100 rad/s) into its 400 N limit (the 16 cm
    one also onto its stroke's ends): the seat and the actuator force against the clamped
    loop integrated by Radau, to 1e-6 of their peaks (measured 3e-10 to 3e-8); the force
    never beyond its limit."""
    car = load_vehicle("mixer-6x4")
    t = time_grid(2.5, 1e-3)
    u = assemble_inputs(car.state_space(), t, _road(height), SPEED)
    ctrl = IFFController(100.0, leak_rad_s=leak)
    nl = simulate_nonlinear(car, t, _road(height), ["seat_disp", "actuator_force"],
                            speed_m_s=SPEED, elements=("saturation",), controller=ctrl,
                            integrator=integrator)
    sat = nl.saturation["seat.actuator"]
    assert sat["count"] >= 1 and sat["limit_n"] == 400.0
    ends = sum(v["count"] for k, v in nl.stop_impacts.items() if "actuator" in k)
    assert (ends > 0) == (height > 0.15)
    seat, force = reference((leak, height), lambda: _clamped_radau(car, t, u, 100.0, leak, 400.0))
    assert np.max(np.abs(nl.y[0] - seat)) < 1e-6 * np.abs(seat).max()
    assert np.max(np.abs(nl.y[1] - force)) < 1e-6 * 400.0
    assert np.abs(nl.y[1]).max() <= 400.0 * (1 + 1e-12)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_the_saturated_loop_stays_stable(integrator):
    """A 16 cm bump saturates the seat actuator (g = 100 rad/s, leak 2 rad/s) eight times
    and drives it onto its stroke's ends: the clamped integrator never winds up (|F_a| at
    most its limit), the saturation ends within 3 s, and the seat then returns to rest at
    the closed loop's slowest decay (its eigenvalue -0.41 +- 1.13j rad/s): within 1e-3 of
    its peak after 18 s."""
    car = load_vehicle("mixer-6x4")
    t = time_grid(20.0, 5e-3)
    ctrl = IFFController(100.0, leak_rad_s=2.0)
    nl = simulate_nonlinear(car, t, _road(0.16), ["seat_disp", "actuator_force"],
                            speed_m_s=SPEED, elements=("saturation",), controller=ctrl,
                            integrator=integrator)
    sat = nl.saturation["seat.actuator"]
    assert sat["saturated_s"] > 0.2 and sat["count"] >= 4
    assert max(tt for tt, n, _ in nl.events if n == "seat.actuator") < 3.0
    assert np.abs(nl.y[1]).max() <= 400.0 * (1 + 1e-12)
    slowest = max(np.linalg.eigvals(closed_loop(car.state_space(), ctrl).A).real)
    assert -0.5 < slowest < -0.3
    peak, late = np.abs(nl.y[0]).max(), np.abs(nl.y[0][t > 18.0]).max()
    assert late < 1e-3 * peak


def test_saturation_needs_a_controller_and_a_limit(tmp_path):
    car = load_vehicle("mixer-6x4")
    t = time_grid(0.5, 1e-3)
    with pytest.raises(AnalysisInputError, match="--control iff"):
        simulate_nonlinear(car, t, _road(0.01), ["seat_acc"], speed_m_s=SPEED,
                           elements=("saturation",))
    path = tmp_path / "no-limit.toml"
    text = shipped_text("typical-halfcar")
    assert "actuator_force_max_n = 400.0" in text
    path.write_text(text.replace("actuator_force_max_n = 400.0", ""))
    with pytest.raises(AnalysisInputError, match="no actuator_force_max_n") as err:
        simulate_nonlinear(load_vehicle(str(path)), t, _road(0.01), ["seat_acc"],
                           speed_m_s=SPEED, elements=("saturation",),
                           controller=IFFController(50.0))
    assert "\n" not in str(err.value)
