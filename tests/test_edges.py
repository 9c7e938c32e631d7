"""The edges a new user finds: hangs, tracebacks on files, values that pass a check and then
crash, silent surprises, one vocabulary, honest labels (issue 12's list, each a test)."""

from __future__ import annotations

import contextlib
import io
import json
import math
import signal
import time

import numpy as np
import pytest

from mixervib import HalfCar, load_params
from mixervib.cli import build_parser, main
from mixervib.cli.options import Number, _PathType


def run(*argv, limit_s: float = 120):
    """``main(argv)`` in-process: (status, stdout, stderr, seconds), within ``limit_s``."""
    out, err = io.StringIO(), io.StringIO()

    def fail(*_):
        raise TimeoutError(f"mixervib {' '.join(argv)} did not return in {limit_s} s")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(int(limit_s))
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(list(argv))
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - t0


def refused(*argv, message: str = ""):
    code, out, err, _ = run(*argv)
    assert code == 2, (argv, code, err)
    assert err.count("\n") == 1 and err.startswith("mixervib: error: "), err
    assert "Traceback" not in err and out == ""
    assert message in err, err
    return err


# --- hangs -------------------------------------------------------------------------------

@pytest.mark.parametrize("gain", ["1e8", "1e9"])
def test_iff_at_huge_gains_returns_and_says_stable(gain):
    code, out, err, _ = run("iff", "--gain", gain, "--json", limit_s=60)
    assert code == 0, err
    d = json.loads(out)
    assert d["stable"] is True  # Preumont: stable for every gain; rounding, not physics
    assert d["stability"]["max_real_part"] < 0 or d["stability"]["within_rounding"]
    code, out, _, _ = run("iff", "--gain", gain, limit_s=60)
    assert ": stable" in out and "UNSTABLE" not in out


@pytest.mark.parametrize("gain", ["1e12", "1e300", "inf", "nan"])
def test_iff_refuses_gains_past_the_stated_range(gain):
    refused("iff", "--gain", gain, message="--gain = ")


@pytest.mark.parametrize("gain_max", ["1e8", "1e9"])
def test_rootlocus_at_huge_gains_returns(gain_max):
    code, out, err, seconds = run("rootlocus", "--gain-max", gain_max, "--json", limit_s=60)
    assert code == 0, err
    d = json.loads(out)
    assert d["gains"][-1] == pytest.approx(float(gain_max)) and d["stable_at_every_gain"]


def test_the_branch_tracker_has_a_bounded_cost():
    from mixervib.control import rootlocus as rl

    calls = []

    def A(g):  # two poles that meet at every gain: no step can separate them
        calls.append(g)
        return np.array([[0.0, 1.0], [-1.0, -2.0 + 1e-300 * g]])

    out = rl.track(A, np.concatenate([[0.0], np.geomspace(1e-3, 1e12, 50)]))
    assert out.branches.shape == (2, 51)
    assert len(calls) <= rl.TRACK_BUDGET * 51 + 51


def test_rootlocus_gain_max_past_the_range_is_refused():
    refused("rootlocus", "--gain-max", "1e12", message="--gain-max = 1e12 rad/s is out of range")


# --- files: writers check first, readers refuse what they cannot read ---------------------

WRITERS = [
    ["params", "-o", "{}"], ["statespace", "--mat", "{}"], ["modes", "--plot", "{}"],
    ["frf", "--plot", "{}"], ["simulate", "--plot", "{}"], ["iff", "--plot", "{}"],
    ["rootlocus", "--plot", "{}"], ["fig5", "--plot", "{}"], ["ride", "--plot", "{}"],
    ["road", "--csv", "{}"], ["sweep", "examples/study-seat.toml", "-o", "{}"],
    ["fem", "mesh", "-o", "{}"], ["fem", "static", "--plot", "{}"],
    ["fem", "modes", "--plot", "{}"],
]
SUFFIX = {"params": ".toml", "statespace": ".mat", "road": ".csv", "sweep": ".parquet",
          "mesh": ".vtu"}


def _suffix(argv):
    return SUFFIX.get(argv[1] if argv[0] == "fem" and argv[1] == "mesh" else argv[0], ".png")


@pytest.mark.parametrize("argv", WRITERS, ids=lambda a: " ".join(a[:2]))
@pytest.mark.parametrize("where", ["missing", "directory", "unwritable", "under-a-file"])
def test_every_writer_checks_its_destination_first(argv, where, tmp_path):
    (tmp_path / "afile").write_text("x")
    (tmp_path / f"adir{_suffix(argv)}").mkdir()
    target = {"missing": tmp_path / "no" / "such" / f"x{_suffix(argv)}",
              "directory": tmp_path / f"adir{_suffix(argv)}",
              "unwritable": f"/proc/mixervib/x{_suffix(argv)}",
              "under-a-file": tmp_path / "afile" / f"x{_suffix(argv)}"}[where]
    args = [a.replace("{}", str(target)) for a in argv]
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.perf_counter()
    refused(*args)
    assert time.perf_counter() - t0 < 5  # refused before any work (a mesh takes longer)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("argv", [["report", "-o", "{}"], ["demo", "-o", "{}"],
                                  ["sweep-report", "examples/study-seat.toml", "-o", "{}"]])
def test_folder_writers_check_their_destination_first(argv, tmp_path):
    (tmp_path / "afile").write_text("x")
    for target in (tmp_path / "afile", tmp_path / "no" / "such", "/proc/mixervib/out"):
        t0 = time.perf_counter()
        err = refused(*[a.replace("{}", str(target)) for a in argv])
        assert time.perf_counter() - t0 < 5 and "[1/" not in err  # no progress: no work


@pytest.fixture
def hostile(tmp_path):
    """A binary file, a file that is not UTF-8, a folder, and text that parses as nothing."""
    (tmp_path / "bin.toml").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "latin1.toml").write_bytes("k_P = 3.0e5 # caf\xe9\n".encode("latin-1"))
    (tmp_path / "junk.toml").write_text("[[[ nothing = \n")
    (tmp_path / "junk.csv").write_text("a;b\n1;2;3\nxyz\n")
    (tmp_path / "junk.vtu").write_text("<VTKFile>no</VTKFile>\n")
    (tmp_path / "folder").mkdir()
    return tmp_path


@pytest.mark.parametrize("argv", [
    ["sweep", "{}", "-o", "{out}/r.parquet"], ["optimise", "{}"], ["modes", "--params", "{}"],
    ["ride", "--method", "time", "--duration", "2", "--road-csv", "{}"],
    ["fem", "static", "--mesh", "{}"], ["sweep-report", "{}", "-o", "{out}/rep"],
], ids=lambda a: a[0])
@pytest.mark.parametrize("name", ["bin.toml", "latin1.toml", "junk.toml", "junk.csv",
                                  "junk.vtu", "folder", "missing.toml"])
def test_every_reader_refuses_what_it_cannot_read(argv, name, hostile):
    args = [a.replace("{out}", str(hostile)).replace("{}", str(hostile / name)) for a in argv]
    before = sorted(p.name for p in hostile.iterdir())
    refused(*args)
    assert sorted(p.name for p in hostile.iterdir()) == before


# --- values that pass a check and then crash ------------------------------------------------

@pytest.mark.parametrize(("argv", "message"), [
    (["ride", "--gd-n0", "-1"], "--gd-n0 = -1 m^3 is out of range"),
    (["ride", "--gd-n0", "nan"], "--gd-n0 = nan m^3 is not finite"),
    (["fem", "compare", "--n", "0"], "--n = 0 is out of range"),
    (["fem", "compare", "--n", "100000"], "--n = 100000 is out of range"),
    (["frf", "--w-min", "1e-300", "--w-max", "1e300"], "--w-min = 1e-300 rad/s is out of range"),
    (["iff", "--set", "m_P=1e-300"], "parameter m_P = 1e-300 kg is out of range"),
    (["modes", "--set", "k_P=1e-300"], "parameter k_P = 1e-300 N/m is out of range"),
    (["iff", "--set", "L_F=1e-300"], "parameter L_F = 1e-300 m is out of range"),
    (["modes", "--set", "J=1e-300"], "parameter J = 1e-300 kg m^2 is out of range"),
    (["modes", "--set", "k_P=nan"], "parameter k_P = nan"),
])
def test_values_that_used_to_crash_are_refused(argv, message):
    refused(*argv, message=message)


def test_every_parameter_has_a_physical_range():
    from mixervib.params.schema import SPECS

    for spec in SPECS:
        assert math.isfinite(spec.lower) and math.isfinite(spec.upper), spec.name
        if spec.unit in ("kg", "kg m^2", "N/m") and spec.required:
            assert spec.lower >= 1.0, spec.name  # no 1e-300 kg seat
        assert spec.upper <= 1e11, spec.name


def test_a_non_finite_result_is_an_error_not_a_verdict(monkeypatch):
    from mixervib.comfort import ride as ride_module

    real = ride_module.ride

    def nan_ride(*a, **k):
        r = real(*a, **k)
        from dataclasses import replace

        return replace(r, exposure=replace(r.exposure, a_w_rms=float("nan")))

    monkeypatch.setattr(ride_module, "ride", nan_ride)
    err = refused("ride", message="is not finite")
    assert "not exceeded" not in err


# --- silent surprises --------------------------------------------------------------------------

def test_empty_preset_is_refused():
    refused("params", "--preset", "", message="--preset '' is unknown")


def test_an_override_file_with_an_unknown_section_is_refused(tmp_path):
    f = tmp_path / "o.toml"
    f.write_text("[seta]\nk_P = 5.0e4\n")
    refused("modes", "--preset", "typical", "--params", str(f),
            message="unknown section [seta] (did you mean seat?)")


def test_params_out_writes_what_was_asked(tmp_path):
    code, out, err, _ = run("params", "--preset", "typical", "-o", str(tmp_path / "x.toml"))
    assert code == 0 and out == "" and f"wrote {tmp_path / 'x.toml'}" in err
    assert load_params(path=tmp_path / "x.toml") == load_params(preset="typical")
    code, _, _, _ = run("params", "--preset", "typical", "-o", str(tmp_path / "x.json"))
    d = json.loads((tmp_path / "x.json").read_text())
    assert code == 0 and d["k_P"] == load_params(preset="typical").k_P
    assert d["preset"] == "typical"
    refused("params", "--json", "--toml", message="--toml and --json")


def test_frf_on_a_wide_grid_reports_no_rounding_ripple_as_a_peak():
    code, out, err, _ = run("frf", "--w-min", "1e-6", "--w-max", "1e8", "--n", "4000", "--json")
    d = json.loads(out)
    assert code == 0 and d["peaks"]
    assert min(p["omega_rad_s"] for p in d["peaks"]) > 10.0  # the model's modes, not 0.00
    from mixervib.linear.frequency import FrequencyResponse

    w = np.geomspace(1e-3, 1e3, 500)
    flat = 1 + 1e-13 * np.random.default_rng(0).standard_normal(500)
    fr = FrequencyResponse(w, flat[None, None, :].astype(complex), ("u",), ("y",), ("m",),
                           ("m",))
    assert fr.peaks() == []


def test_rootlocus_of_the_passive_sensor_says_it_is_unstable():
    code, out, _, _ = run("rootlocus", "--sensor", "passive")
    assert code == 0 and "UNSTABLE at every gain g > 0" in out
    d = json.loads(run("rootlocus", "--sensor", "passive", "--json")[1])
    assert d["stable_at_every_gain"] is False and d["unstable_gain_ranges"]
    d = json.loads(run("rootlocus", "--json")[1])
    assert d["stable_at_every_gain"] is True and d["unstable_gain_ranges"] == []


# --- one vocabulary ------------------------------------------------------------------------------

def test_speed_is_kmh_in_every_command(paper):
    from mixervib import frequency_response

    w = np.geomspace(10, 1000, 40)
    d = json.loads(run("frf", "--input", "road", "--speed", "36", "--w-min", "10", "--w-max",
                       "1000", "--n", "40", "--json")[1])
    ref = frequency_response(paper, "road", "seat_disp", w, speed_m_s=10.0)
    assert d["mag"] == pytest.approx(ref.mag().tolist(), rel=1e-12)
    for command in ("frf", "simulate", "ride"):
        help_text = _help(command)
        assert "--speed KMH" in help_text and "[km/h;" in help_text


def test_writers_take_dash_o(tmp_path):
    for argv, name in ((["params"], "p.toml"), (["statespace"], "s.mat"),
                       (["road", "--length", "20"], "r.csv")):
        code, _, err, _ = run(*argv, "-o", str(tmp_path / name))
        assert code == 0 and (tmp_path / name).stat().st_size > 50, err
        assert f"wrote {tmp_path / name}" in err


def test_the_road_class_has_one_name_in_road_and_ride():
    for flag in ("--road-class", "--class", "--road"):
        a = json.loads(run("road", flag, "B", "--length", "20", "--json")[1])
        assert a["description"].startswith("ISO 8608 class B")
        d = json.loads(run("ride", flag, "B", "--json")[1])
        assert d["road_class"] == "B"


def _help(command: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*command.split(), "--help"]) == 0
    return out.getvalue()


def _subparsers():
    stack, out = [("", build_parser())], {}
    while stack:
        prefix, parser = stack.pop()
        subs = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
        if not subs:
            out[prefix] = parser
        for a in subs:
            stack += [(f"{prefix} {k}".strip(), v) for k, v in a.choices.items()]
    return out


def _every_parser():
    """Every command line's parser: the top level, the groups and the commands."""
    stack, out = [("", build_parser())], {}
    while stack:
        prefix, parser = stack.pop()
        out[prefix] = parser
        for a in parser._actions:
            if a.__class__.__name__ == "_SubParsersAction":
                stack += [(f"{prefix} {k}".strip(), v) for k, v in a.choices.items()]
    return out


def test_every_command_and_group_prints_its_help():
    # `mixervib --help` failed (argparse %-formats a command's line in its group's list,
    # and fit's says "95 % intervals"); only the commands' own --help were tried
    for name in _every_parser():
        text = _help(name)
        assert text.startswith("usage: mixervib"), name
    refused(message="accepted: one of the commands that `mixervib --help` lists")
    refused("fem", message="`mixervib fem --help` lists")
    listed = _help("")
    assert "values, 95 %" in listed  # the line of fit, its % printed once


def test_every_option_shows_its_unit_and_default_in_help():
    for name, parser in _subparsers().items():
        for a in parser._actions:
            if not a.option_strings or a.dest == "help":
                continue
            assert a.help and ("default:" in a.help or a.required), (name, a.option_strings)
            if isinstance(a.type, Number):
                unit = a.type.unit or "no unit"
                assert f"[{unit};" in a.help and "accepted:" in a.help, (name, a.dest)
            if isinstance(a.type, _PathType):
                assert "[" in a.help, (name, a.dest)


def test_options_that_do_nothing_are_not_offered():
    commands = _subparsers()
    for name in ("road", "weighting", "sweep", "optimise", "sweep-report"):
        flags = {f for a in commands[name]._actions for f in a.option_strings}
        assert not {"--preset", "--params", "--concrete-kg", "--set"} & flags, name
    assert "--concrete-kg" not in {f for a in commands["equations"]._actions
                                   for f in a.option_strings}
    refused("ride", "--drum-mass", "9000", message="--drum-mass needs --drum-rpm")
    refused("ride", "--gain", "30", message="--gain needs --control iff or skyhook")
    refused("ride", "--seed", "3", message="--seed needs --method time")


def test_signals_lists_every_input_and_output_with_its_unit(paper):
    d = json.loads(run("signals", "--json")[1])
    ss = paper.state_space()
    names = [r["name"] for r in d["inputs"]]
    assert names == list(ss.inputs) + ["road", "road_heave"]
    assert [r["name"] for r in d["outputs"]] == list(ss.outputs)
    assert {r["name"]: r["unit"] for r in d["outputs"]}["seat_acc"] == "m/s^2"
    assert all(r["description"] for r in d["inputs"] + d["outputs"])
    for command in ("frf", "simulate"):
        assert "seat_passive_force" in _help(command) and "road_heave" in _help(command)


def test_confirmations_go_to_stderr_and_progress_knows_a_terminal(tmp_path):
    code, out, err, _ = run("modes", "--plot", str(tmp_path / "m.png"))
    assert code == 0 and f"wrote {tmp_path / 'm.png'}" in err and "wrote" not in out
    from mixervib.study.runner import Progress

    pipe = io.StringIO()
    bar = Progress(100, stream=pipe)
    for _ in range(10):
        bar.update(10)
    assert "\r" not in pipe.getvalue() and pipe.getvalue().count("\n") == 10

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    tty = Terminal()
    bar = Progress(100, stream=tty)
    bar.update(50)
    assert tty.getvalue().startswith("\r[")


# --- honest labels ----------------------------------------------------------------------------

MODEL_COMMANDS = [["params"], ["matrices"], ["statespace"], ["modes"], ["frf", "--n", "20"],
                  ["fig5", "--n", "20"], ["simulate", "--duration", "0.1", "--dt", "1e-3"],
                  ["equations"], ["iff"], ["rootlocus", "--n", "20"], ["ride"], ["signals"]]


@pytest.mark.parametrize("argv", MODEL_COMMANDS, ids=lambda a: a[0])
def test_every_result_names_its_model(argv):
    paper = json.loads(run(*argv, "--json")[1])
    assert paper["preset"] == "paper" and "GN/m" in paper["note"]
    typical = json.loads(run(*argv, "--preset", "typical", "--json")[1])
    assert typical["preset"] == "typical" and "note" not in typical
    code, text, _, _ = run(*argv, "--preset", "typical")
    assert "typical preset" in text.splitlines()[0]
    code, text, _, _ = run(*argv)
    assert "GN/m" in text


def test_iff_on_a_real_truck_reports_at_the_seats_mode():
    d = json.loads(run("iff", "--preset", "typical", "--json")[1])
    car = HalfCar(load_params(preset="typical"))
    from mixervib import modes

    m = modes(car)
    assert d["seat_mode"] == m.find("seat") + 1 == 3  # the body's bounce and pitch lie below
    assert d["seat_mode_rad_s"] == pytest.approx(m.omega_rad_s[2])
    w = d["window_rad_s"]
    assert w[0] == pytest.approx(0.5 * m.omega_rad_s[2]) and w[1] == pytest.approx(
        2 * m.omega_rad_s[2])
    text = run("iff", "--preset", "typical")[1]
    assert "seat's mode, mode 3" in text and "mode 1, at" in text


def test_fig5_on_another_truck_does_not_show_the_papers_peaks():
    text = run("fig5", "--preset", "typical", "--n", "200")[1]
    assert "paper's seat FRF peaks" not in text
    d = json.loads(run("fig5", "--preset", "typical", "--n", "200", "--json")[1])
    assert d["paper_peaks_rad_s"] is None
    assert "paper's seat FRF peaks" in run("fig5", "--n", "200")[1]


def test_optimise_says_when_no_design_is_feasible(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[study]\npreset = "typical"\n[parameters]\nk_P = { grid = [3e4, 9e4], num = 2 }'
                 '\n[analyses]\nmetrics = ["modes"]\n[[constraints]]\nmetric = "omega_1_rad_s"'
                 '\nmax = 1.0\n[optimise]\nobjective = "zeta_seat"\n'
                 'variables = { k_P = [3e4, 9e4] }\nmaxiter = 5\n')
    code, out, err, _ = run("optimise", str(f), "--json")
    d = json.loads(out)
    assert code == 0 and d["feasible"] is False and d["success"] is False
    assert d["constraints"][0]["margin"] < 0
    text = run("optimise", str(f), "--quiet")[1]
    assert text.startswith("NO FEASIBLE DESIGN") and "NOT MET" in text


@pytest.mark.parametrize("signal_name", ["step", "bump", "sine", "hump", "pothole",
                                         "road-step"])
@pytest.mark.parametrize("input_name", ["road", "road_front", "road_heave", "engine_force"])
def test_every_signal_on_every_kind_of_input(signal_name, input_name):
    # road-step once failed on its description (found by the fuzzer, unseeded)
    from mixervib.excitation.events import ROAD_EVENTS, ROAD_INPUTS

    code, out, err, _ = run("simulate", "--signal", signal_name, "--input", input_name,
                            "--duration", "0.5", "--dt", "1e-3", "--json")
    road_only = signal_name in ROAD_EVENTS and signal_name != "bump"
    if road_only and input_name not in ROAD_INPUTS:
        assert code == 2 and "is a road event" in err
    else:
        assert code == 0, err
        d = json.loads(out)
        assert len(d["y"]) == 501 and d["signal"] == signal_name and d["excitation"]
