"""Model updating: known parameters recovered from noisy synthetic data within their
intervals, what the data cannot see named, and the FE model's modes fitted as `identify`
fits them."""

import importlib.util
import json
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import mixervib as mv
from mixervib.cli import main
from mixervib.errors import ImplausibleParameterWarning
from mixervib.linear.frequency import frequency_response
from mixervib.study.fit import FitData, fit
from mixervib.vehicles import load_vehicle

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _make():
    spec = importlib.util.spec_from_file_location("make_fit_data",
                                                  EXAMPLES / "make_fit_data.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _truth():
    make = _make()
    _, v = make.truth()
    return {k: v[k] * f for k, f in make.TRUTH.items()}


def _fit_cli(capsys, *argv):
    code = main(["fit", "--vehicle", "mixer-6x4", *map(str, argv), "--json"])
    out = capsys.readouterr()
    return code, json.loads(out.out) if code == 0 else None, out.err


TRANSMISSIBILITY = ["--data", EXAMPLES / "fit-seat-transmissibility.csv", "--input",
                    "road_steer", "--output", "seat_acc", "--reference", "seat_mount_acc"]


def test_the_seat_is_recovered_from_its_measured_transmissibility(tmp_path, capsys):
    truth = _truth()
    out = tmp_path / "fitted.toml"
    code, d, _ = _fit_cli(capsys, *TRANSMISSIBILITY, "--set-free",
                          "seat.suspension.k,seat.suspension.c", "-o", out)
    assert code == 0 and d["jacobian_rank"] == 2 and not d["not_identifiable"]
    for name in ("seat.suspension.k", "seat.suspension.c"):
        p = d["parameters"][name]
        assert p["ci95_low"] <= truth[name] <= p["ci95_high"], (name, p, truth[name])
        assert p["fitted"] == pytest.approx(truth[name], rel=0.02)
        assert p["ci95_high"] / p["ci95_low"] < 1.05  # 2 % noise, 80 lines: narrow
    assert d["residual_rms"] < 0.2 * d["start_residual_rms"]
    fitted = load_vehicle(str(out)).parameters()  # written back as a vehicle file
    assert fitted["seat.suspension.k"] == pytest.approx(
        d["parameters"]["seat.suspension.k"]["fitted"], rel=1e-12)


def test_what_a_transmissibility_cannot_see_is_named(capsys):
    # the seat's transmissibility depends on k/m and c/m only: scaling all three is invisible
    code, d, _ = _fit_cli(capsys, *TRANSMISSIBILITY, "--set-free",
                          "seat.suspension.k,seat.suspension.c,seat.mass")
    assert code == 0 and d["jacobian_rank"] == 2
    assert sorted(d["not_identifiable"][0]) == ["seat.mass", "seat.suspension.c",
                                                "seat.suspension.k"]
    assert all(p["ci95_high"] is None and not p["identifiable"]
               for p in d["parameters"].values())


def test_the_cab_and_seat_are_recovered_from_measured_modes(capsys):
    truth = _truth()
    code, d, _ = _fit_cli(capsys, "--data", EXAMPLES / "fit-modes.csv", "--set-free",
                          ",".join(truth))
    assert code == 0 and d["jacobian_rank"] == 4
    for name, value in truth.items():
        p = d["parameters"][name]
        assert p["ci95_low"] <= value <= p["ci95_high"], (name, p, value)
    assert all(pr["mac"] > 0.9 for pr in d["pairs"])


def test_a_half_car_frf_with_re_and_im(tmp_path, capsys):
    car = mv.HalfCar(mv.load_params(preset="typical"))
    true = {"k_P": car.params.k_P * 1.2, "c_P": car.params.c_P * 0.7}
    truth = mv.HalfCar(replace(car.params, **true))
    f = np.geomspace(0.5, 30.0, 60)
    H = frequency_response(truth.state_space(), ["road_front"], ["seat_acc"],
                           2 * np.pi * f).H[0, 0]
    H = H * (1 + 0.01 * np.random.default_rng(3).normal(size=f.size))
    (tmp_path / "frf.csv").write_text("f_hz,re,im\n" + "".join(
        f"{float(a)!r},{float(h.real)!r},{float(h.imag)!r}\n" for a, h in zip(f, H, strict=True)))
    out = tmp_path / "fitted.toml"
    assert main(["fit", "--preset", "typical", "--data", str(tmp_path / "frf.csv"),
                 "--set-free", "k_P,c_P", "--input", "road_front", "--output", "seat_acc",
                 "-o", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for name, value in true.items():
        p = d["parameters"][name]
        assert p["ci95_low"] <= value <= p["ci95_high"], (name, p, value)
    assert mv.load_params(path=out).k_P == pytest.approx(d["parameters"]["k_P"]["fitted"],
                                                          rel=1e-9)


def test_the_fe_models_modes_give_identifys_stiffnesses(paper_params):
    """The FE-identified half-car of issue 4, now by the general fitter: the FE modes and
    their projected shapes as the measurement, the masses from the FE mass matrix and the
    tyres at identify's values (modes alone cannot split a tyre from its leaf spring, which
    identify settles with a prior): the same seat, engine and leaf stiffnesses."""
    pytest.importorskip("skfem")
    from mixervib.fem.analysis import modal
    from mixervib.fem.compare import compare, fe_masses, identify, projection
    from mixervib.fem.elasticity import assemble
    from mixervib.fem.truck import TruckFEParams, truck_mesh
    from mixervib.vehicles.halfcar import HalfCar

    fe = truck_mesh(paper_params, replace(TruckFEParams(), mesh_size_m=0.2))
    a = assemble(fe)
    fm = modal(fe, n=14, a=a)
    ident = identify(HalfCar(paper_params), a, fm).identified
    masses = {k: v for k, v in fe_masses(a).items() if k != "x_G"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        base = HalfCar(replace(paper_params, **masses, k_WF=ident.k_WF, k_WR=ident.k_WR))
    pairs = [p for p in compare(base, a, fm).pairs if p["mac"] >= 0.8]
    P = projection(a, tuple(base.dofs))
    data = FitData("modes", np.array([p["omega_fe_rad_s"] / (2 * np.pi) for p in pairs]),
                   shapes=np.array([P @ fm.shapes[:, p["fe_mode"] - 1] for p in pairs]).T,
                   shape_dofs=tuple(base.dofs), source="FE modes")
    names = ["k_P", "k_F", "k_R", "k_M"]
    r = fit(base, data, names)
    for k, n in enumerate(names):
        assert r.fitted[k] == pytest.approx(getattr(ident, n), rel=5e-3), n


@pytest.mark.parametrize(("argv", "message"), [
    (["--set-free", "seat.suspension.kk"], "is not a parameter (did you mean "
                                            "seat.suspension.k?)"),
    (["--set-free", ""], "--set-free ''"),
    (["--set-free", "seat.suspension.k", "--input", "road_steer"],
     "--input, --output and --reference are for FRF data"),
])
def test_bad_requests_on_modes_are_one_line(capsys, argv, message):
    code, _, err = _fit_cli(capsys, "--data", EXAMPLES / "fit-modes.csv", *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


@pytest.mark.parametrize(("text", "argv", "message"), [
    ("freq,mag\n1,2\n", [], "no column f_hz"),
    ("f_hz,mag\n1,2\n2,3\n", [], "holds an FRF: give --input and --output"),
    ("f_hz,mag\n1,0\n", ["--input", "road_steer", "--output", "seat_acc"], "magnitude of zero"),
    ("f_hz,mag,foo\n1,2,3\n", ["--input", "road_steer", "--output", "seat_acc"],
     "unknown columns"),
    ("f_hz,mag\n1,2\n", ["--input", "road_stear", "--output", "seat_acc"], "did you mean"),
    ("f_hz,seatt\n1.3,1\n", [], "'seatt' is not a DOF (did you mean seat?)"),
    ("f_hz\n1.3\n", ["--set-free", "seat.suspension.k,seat.suspension.c"],
     "1 residuals for 2 free parameters"),
    ("f_hz,mag\n1,x\n", [], "not a table of numbers"),
    ("f_hz,mag\n1,2\n2,3\n", ["--input", "engine_force", "--output", "seat_acc",
                              "--reference", "seat_actuator_force"], "is unknown"),
])
def test_bad_data_is_one_line(tmp_path, capsys, text, argv, message):
    f = tmp_path / "d.csv"
    f.write_text(text)
    free = [] if "--set-free" in argv else ["--set-free", "seat.suspension.k"]
    code, _, err = _fit_cli(capsys, "--data", f, *free, *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_a_model_response_of_zero_is_one_line_not_a_solver_traceback(monkeypatch):
    from types import SimpleNamespace

    from mixervib.errors import AnalysisInputError
    from mixervib.study import fit as fit_module

    car = load_vehicle("mixer-6x4")
    f = np.array([1.0, 2.0, 3.0])
    data = FitData("frf", f, H=np.ones(3, dtype=complex), has_phase=True,
                   weight=np.ones(3), source="d.csv")
    monkeypatch.setattr(fit_module, "frequency_response", lambda *a, **k: SimpleNamespace(
        H=np.zeros((2, 1, 3), dtype=complex)))  # a reference that does not move
    with pytest.raises(AnalysisInputError, match="response is zero or not finite"):
        fit(car, data, ["seat.suspension.k"], signals=("road_steer", "seat_acc",
                                                       "seat_mount_acc"))
