"""The FMU export, checked by another FMI implementation (fmpy) against mixervib simulate."""

import json
import shutil
import subprocess
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest

import mixervib as mv
from mixervib.cli import main
from mixervib.control.fmu import fmu_model, write_fmu
from mixervib.control.iff import IFFController, closed_loop
from mixervib.linear.time import time_grid
from mixervib.vehicles import load_vehicle

fmpy = pytest.importorskip("fmpy")
from fmpy import simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

pytestmark = pytest.mark.skipif(not (shutil.which("cc") or shutil.which("gcc")),
                                reason="no C compiler: make installs gcc where it can")
ME = {"fmi_type": "ModelExchange", "solver": "CVode", "relative_tolerance": 1e-10}
"""fmpy's model exchange: SUNDIALS CVode (BDF) at rtol 1e-10, outputs every 1 ms."""


def _car(name):
    return mv.HalfCar(mv.load_params(preset=name)) if name == "typical" else load_vehicle(name)


def _reference(car, control, gain, t, inputs, outputs, hold):
    ss = car.state_space()
    if control == "iff":
        ss = closed_loop(ss, IFFController(gain))
    return mv.simulate(ss, t, inputs, outputs=outputs, hold=hold).y


def _signals(t, inputs):
    sig = np.zeros(t.size, dtype=[("time", float)] + [(k, float) for k in inputs])
    sig["time"] = t
    for k, v in inputs.items():
        sig[k] = v
    return sig


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.abs(b).max())


@pytest.mark.parametrize(("vehicle", "control"), [("typical", "none"), ("mixer-6x4", "iff")])
def test_model_exchange_of_a_step_equals_simulate(tmp_path, vehicle, control):
    car = _car(vehicle)
    fm = fmu_model(car, control=control, gain=30.0)
    path = write_fmu(fm, tmp_path / "truck.fmu")
    assert validate_fmu(str(path)) == []  # fmpy's check of the model description
    t = time_grid(2.0, 1e-3)
    roads = {i: np.full(t.size, 0.01) for i in fm.inputs if "road" in i}
    outs = ["seat_disp", "seat_acc"] + (["actuator_force"] if control == "iff" else [])
    got = simulate_fmu(str(path), start_time=0.0, stop_time=2.0, output_interval=1e-3,
                       input=_signals(t, roads), output=outs, **ME)
    ref = _reference(car, control, 30.0, t, roads, outs, "foh")
    for k, o in enumerate(outs):
        assert _rel(got[o], ref[k]) < 1e-6, o


def test_co_simulation_of_a_bump_equals_simulate(tmp_path):
    car = _car("typical")
    fm = fmu_model(car, control="iff", gain=30.0)
    path = write_fmu(fm, tmp_path / "truck.fmu")
    t = time_grid(3.0, 1e-3)
    bump = np.where((t > 0.5) & (t < 0.7), 0.025 * (1 - np.cos(2 * np.pi * (t - 0.5) / 0.2)),
                    0.0)
    roads = {"road_front": bump, "road_rear": np.interp(t - 0.3, t, bump, left=0.0)}
    outs = ["seat_disp", "seat_acc", "actuator_force", "front_tyre_force"]
    got = simulate_fmu(str(path), start_time=0.0, stop_time=3.0, output_interval=1e-3,
                       step_size=1e-3, input=_signals(t, roads), output=outs,
                       fmi_type="CoSimulation")
    ref = _reference(car, "iff", 30.0, t, roads, outs, "zoh")
    u = np.array([roads.get(i, np.zeros(t.size)) for i in fm.inputs])
    D = fm.D0 + 30.0 * fm.D1
    for k, o in enumerate(outs):
        r = fm.outputs.index(o)
        # fmpy reads a step's outputs at its end with the inputs of its start: the
        # feedthrough D u lags one step (the tyre force's k_t road)
        lagged = ref[k] - D[r] @ u + D[r] @ np.concatenate([u[:, :1], u[:, :-1]], axis=1)
        assert _rel(got[o], lagged) < 1e-6, o
    assert np.any(D[fm.outputs.index("front_tyre_force")])  # that case is exercised


def test_the_gain_is_tunable_and_the_names_are_the_models(tmp_path):
    car = _car("typical")
    fm = fmu_model(car, control="iff", gain=20.0)
    path = write_fmu(fm, tmp_path / "truck.fmu")
    t = time_grid(2.0, 1e-3)
    roads = {"road_front": np.full(t.size, 0.01)}
    got = simulate_fmu(str(path), start_time=0.0, stop_time=2.0, output_interval=1e-3,
                       input=_signals(t, roads), output=["seat_acc"],
                       start_values={"iff_gain": 60.0}, **ME)
    assert _rel(got["seat_acc"], _reference(car, "iff", 60.0, t, roads, ["seat_acc"],
                                            "foh")[0]) < 1e-6
    root = ElementTree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    variables = {v.get("name"): v for v in root.iter("ScalarVariable")}
    for name, causality in (("road_front", "input"), ("seat_disp", "output"),
                            ("iff_gain", "parameter"), ("k_P", "local")):
        assert variables[name].get("causality") == causality
    k_p = float(variables["k_P"].find("Real").get("start"))
    assert k_p == car.params.k_P and variables["k_P"].get("variability") == "constant"
    assert variables["seat_acc"].find("Real").get("unit") == "m/s^2"


def test_the_sources_inside_build_on_their_own(tmp_path):
    path = write_fmu(fmu_model(_car("typical")), tmp_path / "truck.fmu")
    with zipfile.ZipFile(path) as z:
        assert {"sources/model.c", "sources/fmi2.h", "binaries/linux64/mixervib_truck.so",
                "modelDescription.xml"} <= set(z.namelist())
        z.extractall(tmp_path / "x")
    cc = shutil.which("cc") or shutil.which("gcc")
    proc = subprocess.run([cc, "-std=c99", "-Wall", "-Wno-unused-parameter", "-Werror", "-c",
                           str(tmp_path / "x/sources/model.c"), "-o", str(tmp_path / "m.o")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_fmu_command(tmp_path, capsys, monkeypatch):
    out = tmp_path / "t.fmu"
    assert main(["fmu", "--vehicle", "mixer-6x4", "--control", "iff", "--gain", "30", "-o",
                 str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["tunable_gain"] and d["gain_rad_s"] == 30.0 and out.exists()
    assert "steer_tyre_force" in d["outputs_left_out"]  # a damped tyre's: needs u'
    for argv, message in (
            (["--gain", "3"], "--gain needs --control iff"),
            (["--outputs", "seat_dsp"], "did you mean seat_disp"),
            (["--vehicle", "mixer-6x4", "--outputs", "steer_tyre_force"],
             "depends on the rate of an input")):
        bad = tmp_path / "bad.fmu"
        assert main(["fmu", *argv, "-o", str(bad)]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1 and not bad.exists(), err
    monkeypatch.setenv("CC", "no-such-compiler")
    assert main(["fmu", "-o", str(tmp_path / "n.fmu")]) == 2
    assert "CC = 'no-such-compiler'" in capsys.readouterr().err
