"""The examples are importable scripts; their results are checked here."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_quickstart():
    m = load("quickstart")
    assert m.mode_result.omega_rad_s[0] == pytest.approx(73.5, rel=0.02)
    # the seat mode dominates the seat's response to ground heave
    assert m.seat_peak_rad_s == pytest.approx(73.5, rel=0.02)


def test_load_cases():
    m = load("load_cases")
    f = m.frequencies_hz
    assert f["empty"]["body_bounce"] > f["half"]["body_bounce"] > f["full"]["body_bounce"]
    # the seat sits on the body: its own frequency hardly depends on the load
    assert f["empty"]["seat"] == pytest.approx(f["full"]["seat"], rel=0.05)


def test_bump_settling():
    from mixervib.paper.calibrate import bump_settling_time

    m = load("bump_settling")
    assert m.settling_s == pytest.approx(bump_settling_time(m.car.params))
    assert 2.0 < m.settling_s < 3.0  # the paper's 2 s; docs/calibration.md says why not 2


def test_the_seat_study_example_runs_whole(tmp_path):
    """examples/study-seat.toml: a few thousand cases, every one evaluated."""
    import pytest

    pytest.importorskip("pyarrow")
    from mixervib.study.runner import read_results, sweep
    from mixervib.study.spec import read_study

    study = read_study(EXAMPLES / "study-seat.toml")
    assert 1000 <= study.n_cases <= 5000 and study.optimise
    summary = sweep(study, tmp_path / "seat.parquet", progress=False)
    assert summary["status_counts"] == {"ok": study.n_cases}
    r = read_results(tmp_path / "seat.parquet")
    assert 0 < sum(r["feasible"]) < study.n_cases  # the constraints bite somewhere


def test_the_worked_example_vehicle_file(recwarn):
    """examples/mixer-4x2.toml, the worked example of docs/vehicles.md: reads without a
    warning, its axle loads follow from a force and moment balance on the frame by hand,
    and every command its header shows runs."""
    import pytest

    from mixervib.cli import main
    from mixervib.lumped.halfcar import G_STANDARD
    from mixervib.vehicles import load_vehicle

    path = str(EXAMPLES / "mixer-4x2.toml")
    v = load_vehicle(path)
    assert not [w for w in recwarn if "implausible" in str(w.message).lower()]
    vals, g = v.spec.values, G_STANDARD
    sprung = [(vals[f"{p}.mass"], vals[f"{p}.x"]) for p in ("engine", "cab", "seat", "body")]
    sprung.append((vals["body.payload.load_cases.full"], vals["body.payload.x"]))
    W = sum(m for m, _ in sprung) * g
    x_g = sum(m * x for m, x in sprung) * g / W
    xs, xd = vals["steer.x"], vals["drive.x"]
    steer = W * (x_g - xd) / (xs - xd) + vals["steer.mass"] * g
    loads = {a["part"]: a["load_n"] for a in v.static().to_dict()["axles"]}
    assert loads["steer"] == pytest.approx(steer, rel=1e-9)
    assert loads["steer"] + loads["drive"] == pytest.approx(v.total_mass * g, rel=1e-12)
    for argv in (["static"], ["modes", "--load-case", "empty"],
                 ["ride", "--road-class", "C", "--speed", "50"],
                 ["iff", "--leg", "seat", "--gain", "25"]):
        assert main([*argv, "--vehicle", path, "--json"]) == 0, argv


def test_the_lift_off_example():
    """examples/lift_off.py (the picture of docs/nonlinear.md): the linear tyre load goes
    negative, the nonlinear one stops at zero, the figure draws."""
    m = load("lift_off")
    assert m.linear["steer_tyre_load"].min() < 0
    assert m.nonlinear["steer_tyre_load"].min() == 0
    assert m.nonlinear.lift_off_s["road_steer"] > 0
    fig = m.figure()
    assert len(fig.axes) == 2


def test_the_leaf_loop_example():
    """examples/leaf_loop.py (docs/nonlinear.md's leaf picture): Fancher's and the Iwan
    loops agree on energy at large strokes, the truck's pack slides, the figure draws."""
    m = load("leaf_loop")
    amp, d, fan, iw = m.strokes()[-1]
    assert np.trapezoid(iw, d) == pytest.approx(np.trapezoid(fan, d), rel=1e-3)
    d, f = m.truck_loop()
    assert np.ptp(f) > 0.5 * m.F_F  # the pack's friction force swings over most of +-F_f
    assert len(m.figure().axes) == 2


def test_the_shock_dose_example():
    """examples/shock_dose.py (docs/nonlinear.md's shock picture): the nonlinear truck's
    dose differs from the linear one's, both are finite and positive; the figure draws."""
    m = load("shock_dose")
    assert 0 < m.linear.dose.se_mpa != m.nonlinear.dose.se_mpa > 0
    assert m.nonlinear.sed_mpa == pytest.approx(m.nonlinear.dose.se_mpa * 50 ** (1 / 6))
    assert len(m.figure().axes) == 2


def test_the_fmu_co_simulation_example():
    """examples/fmu_cosim.py (docs/interop.md): the FMU driven step by step from Python;
    up the kerb at g = 20 its seat peak is mixervib simulate's (ZOH, the same steps)."""
    import shutil

    pytest.importorskip("fmpy")
    if not (shutil.which("cc") or shutil.which("gcc")):
        pytest.skip("no C compiler")
    import mixervib as mv
    from mixervib.control.iff import IFFController, closed_loop
    from mixervib.linear.time import time_grid
    from mixervib.vehicles import load_vehicle

    m = load("fmu_cosim")
    t = time_grid(3.0, 1e-3)
    ss = closed_loop(load_vehicle("mixer-6x4").state_space(), IFFController(20.0))
    ref = mv.simulate(ss, t, {"road_steer": np.where(t >= 0.5, 0.05, 0.0)},
                      outputs=["seat_acc"], hold="zoh").y[0]
    assert m.peak_up == pytest.approx(np.abs(ref[t > 0.5]).max(), rel=1e-6)
    assert m.peak_down < m.peak_up  # four times the gain: the seat better damped
