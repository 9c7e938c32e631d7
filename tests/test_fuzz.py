"""A fuzzer of the command line: every command, every option, generated values.

The option table is read from the parser itself, so a new command or option is fuzzed
the day it is added. Values come from the extremes (NaN, inf, negative, 1e-300, 1e300),
from near and far misses of valid names, and from paths to binary files, folders,
missing folders and places nobody can write; valid ones are mixed in so that the paths
past the checks run too. Every case must end with status 0 or 2, never a traceback or an
internal error, within a time bound, and a refusal must leave no file behind.

The heavy work behind report, demo, verify, fem, sweep and optimise is replaced by a
marker once the command has checked its input (the checks are what is fuzzed here; each
of those commands has its own tests of the work), and the time-step limits are lowered
so that a valid extreme record stays small.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import io
import math
import pkgutil
import signal
import tempfile
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mixervib.cli import build_parser, main
from mixervib.cli.options import Number, _PathType
from mixervib.files import check_input_file, check_output_dir, check_output_file

EXAMPLES_PER_COMMAND = 85  # x 25 commands: more than 2,000 cases
TIME_LIMIT_S = 60


class Reached(BaseException):
    """The command passed its checks and started its heavy work (not an error)."""


def _reached(*_a, **_k):
    raise Reached


HEAVY = ["mixervib.report.write_report", "mixervib.demo.run_demo",
         "mixervib.report.vehicle_report.write_vehicle_report",
         "mixervib.verification.run_verification", "mixervib.fem.truck.truck_mesh",
         "mixervib.fem.elasticity.assemble", "mixervib.study.runner.sweep",
         "mixervib.study.optimise.optimise", "mixervib.study.report._figures",
         "mixervib.paper.calibrate.calibrate_paper",
         # after lqr_bound has checked the speed, the road class and the leg: its spectra
         # and Riccati solves took 95 s of the suite's fuzz (1-5 s a valid case)
         "mixervib.comfort.lqr._spectral"]
LIMITS = {"mixervib.linear.time.MAX_STEPS": 50_000,
          "mixervib.vehicles.nonlinear.NONLINEAR_MAX_STEPS": 20_000,
          "mixervib.excitation.road.MAX_SAMPLES": 50_000}


def _commands():
    """``{"fem static": parser, ...}``: every command of the command line."""
    out = {}

    def walk(parser, prefix):
        for action in parser._actions:
            if action.__class__.__name__ == "_SubParsersAction":
                for name, sub in action.choices.items():
                    walk(sub, f"{prefix} {name}".strip())
                return
        out[prefix] = parser

    walk(build_parser(), "")
    return out


COMMANDS = _commands()

FIXTURES = Path(tempfile.mkdtemp(prefix="mixervib-fuzz-"))
(FIXTURES / "binary.bin").write_bytes(bytes(range(256)) * 8)
(FIXTURES / "latin1.toml").write_bytes("k_P = 3.0e5 # caf\xe9\n".encode("latin-1"))
(FIXTURES / "empty.toml").write_text("")
(FIXTURES / "garbage.toml").write_text("[[[ this is = not toml\n")
(FIXTURES / "override.toml").write_text("k_P = 6.0e4\nc_P = 1.0e3\n")
(FIXTURES / "section.toml").write_text("[tyre]\nk_WF = 3.0e6\n")
(FIXTURES / "road.csv").write_text("x_m,z_m\n" + "".join(f"{0.1 * i},{0.001 * (i % 7)}\n"
                                                         for i in range(20000)))
(FIXTURES / "bad.csv").write_text("x_m,z_m\n0,0\n1,nan\n")
(FIXTURES / "mesh.vtu").write_text("<VTKFile>not really</VTKFile>\n")
(FIXTURES / "study.toml").write_text(
    '[study]\npreset = "typical"\n[parameters]\nk_P = { grid = [3e4, 9e4], num = 2 }\n'
    '[optimise]\nobjective = "omega_1_rad_s"\nvariables = { k_P = [3e4, 9e4] }\n')
(FIXTURES / "junk.parquet").write_bytes(b"PAR1 not a parquet file")


@functools.lru_cache(maxsize=1)
def _results_file():
    """A real, small results file for sweep-report (written before anything is patched)."""
    from mixervib.study.runner import sweep
    from mixervib.study.spec import read_study

    sweep(read_study(FIXTURES / "study.toml"), FIXTURES / "results.parquet", progress=False)

(FIXTURES / "a_dir").mkdir()
(FIXTURES / "a_file.txt").write_text("x\n")

FLOATS = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e-300, 5e-324, 1e300, 1.7e308,
          -1e300, 1e-7, 1e-3, 0.5, 1.0, 2.0, 3.0, 20.0, 60.0, 100.0, 1e3, 1e5, 1e6, 1e9,
          1e12]
NAMES = ["road_heave", "road", "road_front", "seat_disp", "seat_acc", "seat_dsp", "rd_front",
         "", " ", "x" * 300, "paper", "typical", "papr", "Wk", "Wq", "ÿ\u202e", "k_P",
         "a_w_rms", "iff_gain", "2:900,4:120", "2:x", "0:1", "tcp://127.0.0.1:1", "local"]
VALID_NAMES = {"input": ["road_heave", "road", "road_front", "road_rear", "engine_force",
                         "drum_force", "seat_actuator"],
               "output": ["seat_disp", "seat_acc", "seat_rel_disp", "front_tyre_force",
                          "body_pitch_acc", "seat_leg_force"],
               "name": ["Wk", "Wd", "Wc", "We", "Wj", "Wf"], "preset": ["paper", "typical"],
               "metric": ["omega_1_rad_s", "zeta_seat"], "x": ["k_P"], "y": ["k_P"],
               "engine_orders": ["2:900,4:120", "2:900"], "scheduler": ["local"]}
VALID_FILES = {"params": "override.toml", "road_csv": "road.csv", "mesh": "mesh.vtu",
               "study": "study.toml", "results": "results.parquet"}
OVERRIDES = ["k_P=6e4", "k_P=nan", "k_P=inf", "k_PP=1", "=", "k_P", "m_P=1e-300",
             "m_P=1e300", "L_F=3200", "c_WF=0", "J=1e9", "k_WF=1e11", "L_PM=-20"]


def _path_values(check, valid: bool):
    """Symbolic paths for an option whose type runs ``check`` (resolved per example)."""
    bad = ["/proc/nope/x", "/sys/x.png", "<OUT>/missing/x.png", "<FIX>/a_file.txt/x.png",
           "<FIX>/a_dir", "", "<OUT>/", "/"]
    if check is check_output_file:
        good = [f"<OUT>/out{sfx}" for sfx in (".png", ".svg", ".toml", ".json", ".mat",
                                                ".csv", ".vtu", ".msh", ".parquet", ".txt")]
    elif check is check_output_dir:
        good = ["<OUT>/dir", "<OUT>", "<FIX>/a_file.txt"]
    else:
        good = [f"<FIX>/{n}" for n in ("binary.bin", "latin1.toml", "empty.toml",
                                        "garbage.toml", "override.toml", "section.toml",
                                        "road.csv", "bad.csv", "mesh.vtu", "study.toml",
                                        "results.parquet", "junk.parquet", "nope.toml")]
    return good if valid else good + bad


def _in_range(kind: Number, dest: str):
    """Values a check accepts, the slow top of a size's range left out."""
    lo = -1e6 if kind.lo is None else kind.lo
    hi = 1e6 if kind.hi is None else kind.hi
    if dest in ("n", "n_robust", "length", "duration", "gain_max"):
        hi = lo + 0.2 * (hi - lo)
    if kind.integer:
        return st.integers(int(math.ceil(lo)), int(min(hi, lo + 1000)))
    if lo > 0 and hi / lo > 1e3:  # log-uniform over a wide positive range
        return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e).filter(
            lambda v: lo <= v <= hi)
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _values(action, valid: bool):
    """A strategy for one option's value (a string as typed on the command line); ``valid``
    keeps to values that pass the parser's own check, so the work behind it runs too."""
    kind = action.type
    if isinstance(kind, Number):
        inside = _in_range(kind, action.dest)
        if valid:
            return inside.map(str)
        extras = [v for v in (kind.lo, kind.hi) if v is not None]
        numbers = inside | st.sampled_from(FLOATS + extras) | st.floats(
            allow_nan=True, allow_infinity=True)
        return numbers.map(lambda v: repr(v) if isinstance(v, float) else str(v)) | \
            st.sampled_from(["ten", "", "1e", "0x10", "1_000"])
    if isinstance(kind, _PathType):
        if valid and action.dest in VALID_FILES:
            return st.just(f"<FIX>/{VALID_FILES[action.dest]}")
        if valid and kind.kw.get("suffixes"):
            return st.sampled_from([f"<OUT>/out{sfx}" for sfx in kind.kw["suffixes"]])
        return st.sampled_from(_path_values(kind.check, valid))
    if action.choices:
        return st.sampled_from(list(action.choices) + ([] if valid else ["", "nope", "TOTAL"]))
    if action.dest == "overrides":
        return st.sampled_from(OVERRIDES[:1] + OVERRIDES[5:] if valid else OVERRIDES)
    if valid and action.dest in VALID_NAMES:
        return st.sampled_from(VALID_NAMES[action.dest])
    return st.sampled_from(NAMES) | st.text(max_size=12)


def _argv_strategy(command: str):
    parser = COMMANDS[command]
    options = [a for a in parser._actions if a.option_strings and a.dest != "help"]
    required = [a for a in options if a.required]
    positionals = [a for a in parser._actions if not a.option_strings]

    @st.composite
    def argv(draw):
        valid = draw(st.booleans())  # half the cases keep to accepted values
        out = command.split()
        for a in positionals:
            out.append(draw(_values(a, valid)))
        chosen = draw(st.lists(st.sampled_from(options), max_size=4, unique_by=id))
        if valid:
            chosen = list(dict.fromkeys(required + chosen))
        for a in chosen:
            flag = draw(st.sampled_from(a.option_strings))
            if a.nargs == 0:
                out.append(flag)
            else:
                out += [flag, draw(_values(a, valid))]
        return out

    return argv()


def _resolve(argv, out: Path):
    return [a.replace("<OUT>", str(out)).replace("<FIX>", str(FIXTURES)) for a in argv]


@contextlib.contextmanager
def _time_limit(seconds):
    def fail(*_):
        raise TimeoutError(f"a command took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@functools.cache
def _import_everything():
    """Every mixervib module imported before the heavy functions are patched. A module
    first imported under the patch keeps the patched function for the rest of the process
    (``from mixervib.fem.truck import truck_mesh`` binds it), and a later test in the same
    worker would stop on it (it happened: the report's size check imports the convergence
    study's module)."""
    import mixervib

    for m in pkgutil.walk_packages(mixervib.__path__, "mixervib."):
        importlib.import_module(m.name)


@pytest.fixture
def patched():
    _import_everything()
    _results_file()
    with contextlib.ExitStack() as stack:
        for target in HEAVY:
            stack.enter_context(mock.patch(target, _reached))
        for target, value in LIMITS.items():
            stack.enter_context(mock.patch(target, value))
        yield


@pytest.fixture
def heavy_patched():
    _import_everything()
    with contextlib.ExitStack() as stack:
        for target in HEAVY:
            stack.enter_context(mock.patch(target, _reached))
        yield


def _files(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_fuzz_command(command, patched):
    before_fixtures = _files(FIXTURES)

    @settings(max_examples=EXAMPLES_PER_COMMAND, deadline=None, derandomize=True,
              suppress_health_check=list(HealthCheck), database=None)
    @given(_argv_strategy(command))
    def run(argv):
        with tempfile.TemporaryDirectory(prefix="fuzz-out-") as tmp:
            out = Path(tmp)
            args = _resolve(argv, out)
            stdout, stderr = io.StringIO(), io.StringIO()
            reached = False
            with _time_limit(TIME_LIMIT_S), contextlib.redirect_stdout(stdout), \
                    contextlib.redirect_stderr(stderr):
                try:
                    code = main(args)
                except Reached:
                    reached, code = True, 0
            err = stderr.getvalue()
            assert "Traceback (most recent call last)" not in err, (args, err)
            assert code in (0, 2), (args, code, err)
            if code == 2:
                last = err.strip().splitlines()[-1]
                assert last.startswith("mixervib: error: "), (args, err)
                assert _files(out) == set(), (args, "a refusal left files", _files(out))
            elif not reached:
                assert stdout.getvalue() or err, args

    run()
    assert _files(FIXTURES) == before_fixtures  # nothing written beside the inputs


def test_the_fuzzer_sees_every_command_and_enough_cases():
    names = set(COMMANDS)
    assert {"params", "frf", "simulate", "iff", "rootlocus", "ride", "road", "report", "demo",
            "fem mesh", "fem static", "fem modes", "fem compare", "sweep", "optimise",
            "sweep-report", "signals", "weighting", "verify"} <= names
    assert EXAMPLES_PER_COMMAND * len(names) >= 2000


def test_path_checks_are_the_parsers():
    # the fuzzer's path values are built for these three checks: they must be the ones
    kinds = {a.type.check for p in COMMANDS.values() for a in p._actions
             if isinstance(a.type, _PathType)}
    assert kinds <= {check_input_file, check_output_file, check_output_dir}


def _single_option_cases():
    """Every choice of every named-value option, and every on/off flag, alone (the rest at
    their defaults): the combinations a random draw may miss."""
    cases = []
    for command, parser in sorted(COMMANDS.items()):
        if any(not a.option_strings for a in parser._actions) or any(
                a.required for a in parser._actions if a.option_strings):
            continue  # commands that need more than one option to run are fuzzed above
        for a in parser._actions:
            if a.choices and a.option_strings:
                cases += [[*command.split(), a.option_strings[0], str(c)] for c in a.choices]
            elif a.nargs == 0 and a.option_strings and a.dest not in ("help", "json"):
                cases.append([*command.split(), a.option_strings[0]])
    return cases


@pytest.mark.parametrize("argv", _single_option_cases(), ids=" ".join)
def test_every_choice_alone(argv, heavy_patched):
    stdout, stderr = io.StringIO(), io.StringIO()
    with _time_limit(TIME_LIMIT_S), contextlib.redirect_stdout(stdout), \
            contextlib.redirect_stderr(stderr):
        try:
            code = main(argv)
        except Reached:
            code = 0
    assert code == 0, (argv, stderr.getvalue())
