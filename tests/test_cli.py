import json
import subprocess
import sys

import numpy as np
import pytest

from mixervib import HalfCar, frequency_response, load_params, modes, settling_time, simulate
from mixervib.cli import main
from mixervib.linear.signals import bump


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv):
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    return json.loads(out)


MODEL_KEYS = ("preset", "note", "params_file", "overrides", "concrete_kg")


def values_of(d):
    """A model command's JSON without the keys that name the model."""
    return {k: v for k, v in d.items() if k not in MODEL_KEYS}


def test_params_json_is_si_and_complete(capsys, paper_params):
    d = run_json(capsys, "params")
    assert values_of(d) == paper_params.to_dict(resolved=True)
    assert d["preset"] == "paper" and "GN/m" in d["note"]


def test_params_toml_roundtrip_through_the_cli(capsys, tmp_path):
    f = tmp_path / "t.toml"
    code, _, err = run(capsys, "params", "--preset", "typical", "--toml", "-o", str(f))
    assert code == 0 and "wrote" in err
    assert values_of(run_json(capsys, "params", "--params", str(f))) == values_of(
        run_json(capsys, "params", "--preset", "typical"))
    code, out, _ = run(capsys, "params", "--toml")
    assert out.startswith("# mixervib half-car parameters")


def test_params_overrides_with_preset(capsys, tmp_path):
    f = tmp_path / "o.toml"
    f.write_text("k_P = 2.0e5\n")
    d = run_json(capsys, "params", "--preset", "paper", "--params", str(f))
    assert d["k_P"] == 2.0e5


def test_matrices_json(capsys, paper):
    d = run_json(capsys, "matrices")
    assert d["dofs"] == list(paper.dofs)
    for k in ("M", "C", "K"):
        assert np.array_equal(np.array(d[k]), getattr(paper.model, k))


def test_modes_json_contract(capsys, paper):
    d = run_json(capsys, "modes")
    ref = modes(paper)
    assert [m["omega_rad_s"] for m in d["modes"]] == pytest.approx(list(ref.omega_rad_s))
    assert {"omega_rad_s", "f_hz", "zeta", "dominant_dof", "energy", "shape"} <= set(d["modes"][0])


def test_frf_json_contract(capsys, paper):
    d = run_json(capsys, "frf", "--input", "road_front", "--output", "seat_acc",
                 "--w-min", "10", "--w-max", "2000", "--n", "50")
    w = np.geomspace(10, 2000, 50)
    assert d["omega_rad_s"] == pytest.approx(list(w))
    ref = frequency_response(paper, "road_front", "seat_acc", w)
    assert d["mag"] == pytest.approx(list(ref.mag()), rel=1e-12)
    assert d["phase_deg"] == pytest.approx(list(ref.phase_deg()), rel=1e-12)


def test_simulate_json_contract(capsys):
    d = run_json(capsys, "simulate", "--input", "road", "--signal", "bump", "--amplitude",
                 "0.05", "--duration", "4", "--dt", "5e-4", "--output", "seat_disp",
                 "--speed", "36")  # km/h: 10 m/s
    assert {"t_s", "y", "settling_time_s"} <= set(d)
    assert len(d["t_s"]) == len(d["y"]) == 8001
    ref = simulate(HalfCar(load_params(preset="paper")), np.array(d["t_s"]),
                   {"road": bump(0.05, 0.5, 10.0)}, outputs="seat_disp", speed_m_s=10.0)
    assert np.allclose(d["y"], ref["seat_disp"], rtol=0, atol=1e-12)
    assert d["settling_time_s"] == settling_time(d["t_s"], d["y"], reference="peak")
    assert 2.0 < d["settling_time_s"] < 3.0  # the paper's 2 s, see docs/calibration.md


def test_simulate_sine_has_no_settling_time(capsys):
    d = run_json(capsys, "simulate", "--signal", "sine", "--duration", "0.2", "--dt", "1e-3")
    assert d["settling_time_s"] is None


def test_concrete_option_gives_the_load_case(capsys, paper_params):
    d = run_json(capsys, "params", "--concrete-kg", "0")
    assert d["m_V"] == pytest.approx(paper_params.m_V - paper_params.m_C)


def test_equations_plain_and_latex(capsys):
    code, out, _ = run(capsys, "equations")
    assert code == 0 and "m_P*x_P'' = " in out and out.startswith("# model: paper preset")
    code, out, _ = run(capsys, "equations", "--latex")
    body = "\n".join(line for line in out.splitlines() if not line.startswith("%"))
    assert code == 0 and "\\ddot{x}_{P}" in out and body.startswith("\\begin{aligned}")


def test_statespace_mat(capsys, tmp_path):
    from scipy.io import loadmat

    f = tmp_path / "ss.mat"
    d = run_json(capsys, "statespace", "--mat", str(f))
    m = loadmat(f)
    assert np.allclose(m["A"], np.array(d["A"]))
    assert m["B"].shape == (12, 5)


def test_plots_are_written(capsys, tmp_path):
    for cmd, name in (("modes", "m.png"), ("frf", "f.svg"), ("simulate", "s.png"),
                      ("fig5", "f5.png")):
        code, _, err = run(capsys, cmd, "--plot", str(tmp_path / name))
        assert code == 0, err
        assert (tmp_path / name).stat().st_size > 1000
    assert (tmp_path / "f.svg").read_text().lstrip().startswith("<?xml")


BAD = [
    (["frf", "--w-min", "100", "--w-max", "10"], "w-min = 100 rad/s is not below w-max"),
    (["frf", "--output", "seat_dsp"], "did you mean seat_disp"),
    (["frf", "--input", "rd_front"], "input 'rd_front' is unknown"),
    (["frf", "--input", "road"], "needs --speed"),
    (["frf", "--n", "ten"], "--n = 'ten' is not a number"),
    (["simulate", "--dt", "0"], "--dt = 0 s is out of range; accepted: 1e-7 to 1 s"),
    (["simulate", "--amplitude", "nan"], "--amplitude = nan m or N is not finite"),
    (["simulate", "--signal", "square"], "invalid choice"),
    (["modes", "--preset", "papr"], "did you mean paper"),
    (["modes", "--params", "/nonexistent/p.toml"], "'/nonexistent/p.toml': no such file"),
    (["params", "--concrete-kg", "-10"], "--concrete-kg = -10 kg is out of range"),
    (["nosuchcommand"], "invalid choice"),
]


@pytest.mark.parametrize(("argv", "message"), BAD)
def test_bad_input_one_line_exit_2_no_file(capsys, tmp_path, argv, message):
    plot = tmp_path / "never.png"
    argv = argv + (["--plot", str(plot)] if argv[0] in ("frf", "simulate", "modes") else [])
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert err.count("\n") == 1 and err.startswith("mixervib")
    assert "Traceback" not in err and out == ""
    assert not plot.exists() and list(tmp_path.iterdir()) == []


PARAM_FILE_ERRORS = [
    ("L_F = 3200.0\n", "looks like millimetres"),
    ("k_P = -4.0\n", "parameter k_P = -4 N/m"),
    ("k_P = 0.0\n", "parameter k_P = 0 N/m"),
    ("k_P = nan\n", "not finite"),
    ("k_P = \"stiff\"\n", "not a number"),
    ("k_PP = 3.0\n", "did you mean k_P"),
    ("k_P = = 3\n", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "message"), PARAM_FILE_ERRORS)
def test_bad_parameter_files(capsys, tmp_path, text, message):
    f = tmp_path / "p.toml"
    f.write_text(text)
    plot = tmp_path / "never.png"
    code, out, err = run(capsys, "modes", "--preset", "paper", "--params", str(f), "--plot",
                         str(plot))
    assert code == 2 and message in err and err.count("\n") == 1
    assert not plot.exists()


def test_incomplete_file_alone_names_the_missing_key(capsys, tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("k_P = 3.0e5\n")
    code, _, err = run(capsys, "modes", "--params", str(f))
    assert code == 2 and "missing parameter m_F (kg" in err


def test_bad_plot_suffix(capsys, tmp_path):
    code, _, err = run(capsys, "modes", "--plot", str(tmp_path / "x.jpg"))
    assert code == 2 and "accepted: a file name ending in .png or .svg" in err


def test_implausible_set_warns_on_one_line(capsys, tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("m_P = 500.0\n")
    code, out, err = run(capsys, "modes", "--preset", "paper", "--params", str(f), "--json")
    assert code == 0 and json.loads(out)
    assert "mixervib: warning: parameter m_P = 500 kg is outside the plausible" in err


def test_console_script_runs_without_traceback():
    res = subprocess.run([sys.executable, "-m", "mixervib.cli", "frf", "--w-min", "5",
                          "--w-max", "1"], capture_output=True, text=True, check=False)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.strip().startswith("mixervib: error: w-min = 5 rad/s")
    for module in ("mixervib", "mixervib.cli"):  # python -m mixervib, as a user tries first
        res = subprocess.run([sys.executable, "-m", module, "modes", "--json"],
                             capture_output=True, text=True, check=False)
        assert res.returncode == 0 and json.loads(res.stdout)["modes"], (module, res.stderr)


def test_typical_preset_through_cli(capsys):
    d = run_json(capsys, "modes", "--preset", "typical")
    car = HalfCar(load_params(preset="typical"))
    assert d["modes"][0]["omega_rad_s"] == pytest.approx(modes(car).omega_rad_s[0])


def test_iff_json_contract(capsys):
    d = run_json(capsys, "iff", "--gain", "20")
    for key in ("gain", "sensor", "stable", "peak_reduction_db", "settling_time_passive_s",
                "settling_time_active_s", "poles", "max_actuator_force_n", "max_stroke_m"):
        assert key in d, key
    assert d["stable"] is True and d["sensor"] == "total" and d["gain"] == 20.0
    assert {"omega_rad_s", "zeta"} <= set(d["poles"][0])
    assert 15.0 < d["peak_reduction_db"] < 20.0


def test_iff_passive_sensor_is_reported_unstable(capsys):
    d = run_json(capsys, "iff", "--gain", "20", "--sensor", "passive")
    assert d["stable"] is False and d["peak_reduction_db"] is None
    assert d["settling_time_active_s"] is None


def test_iff_with_leak_and_plot(capsys, tmp_path):
    d = run_json(capsys, "iff", "--gain", "50", "--leak", "2", "--plot", str(tmp_path / "f7.png"))
    assert d["stable"] and (tmp_path / "f7.png").stat().st_size > 10_000


def test_rootlocus_json_contract(capsys):
    d = run_json(capsys, "rootlocus", "--gain-max", "1000", "--n", "60")
    assert len(d["gains"]) == 60 and d["gains"][0] == 0.0
    assert len(d["branches"]) == 13 and len(d["branches"][0]) == 60
    assert {"re", "im"} == set(d["branches"][0][0])
    assert d["zeros"] and {"mode", "zeta_max", "gain"} <= set(d["max_damping"][0])


@pytest.mark.parametrize(("argv", "message"), [
    (["iff", "--gain", "-1"], "gain = -1.0 rad/s; accepted: 0 to 1e+09 rad/s"),
    (["iff", "--sensor", "strain"], "invalid choice"),
    (["iff", "--leak", "-3"], "--leak = -3 rad/s is out of range"),
    (["iff", "--actuator-stroke", "0"], "--actuator-stroke = 0 m is out of range"),
    (["rootlocus", "--gain-max", "0"], "--gain-max = 0 rad/s is out of range"),
    (["rootlocus", "--n", "3"], "--n = 3 is out of range"),
    (["report", "--n-robust", "0"], "--n-robust = 0 is out of range"),
])
def test_control_bad_input(capsys, tmp_path, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and message in err and err.count("\n") == 1 and out == ""


def test_a_bad_mixervib_threads_is_refused_before_any_work(capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("MIXERVIB_THREADS", "zero")
    out = tmp_path / "fr.json"
    code, _, err = run(capsys, "frf", "--json", "-o", str(out))
    assert code == 2 and err.count("\n") == 1
    assert "MIXERVIB_THREADS = 'zero'; accepted: a whole number from 1 to 1024" in err
    assert not out.exists()
    monkeypatch.setenv("MIXERVIB_THREADS", "1")
    assert run(capsys, "modes")[0] == 0
