"""Golden outputs: the ``--json`` of every command of the README, on both presets.

Written before the architecture of issue 13 changed anything, so that every step of it
can show that the numbers did not move: each number must equal its golden value to 1e-12
relative, with a floor of 1e-12 of the largest number of its array or table (for entries
that are zero, or small, up to rounding). Timing fields and paths are left out.

The floor was 1e-14 until 2026-12-20, when a fresh install (numpy 2.4.6, scipy 1.17.1,
MKL 2026.2: which of them differ from the golden file's install is not recorded) moved the
same code's numbers by rounding only: the
4 s bump response by up to 2.6e-13 of its peak (its small samples by up to 2.6e-9 of
themselves), a mode shape's small seat component by 4e-16 absolute, IFF's frequency
shift in percent (a difference of nearly equal frequencies) by 8.6e-12 of itself. Those
are a build's rounding, not a change of the model, and 1e-12 of the array still catches
any change of a model, parameter or method (they move numbers by far more). Regenerate,
when a change of the numbers is intended and explained, with
``python tests/test_golden.py --write``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import sys
import tempfile
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden" / "readme_commands.json"
RTOL = 1e-12
FLOOR = 1e-12
OPTIMISER = {"optimise": (1e-8, {"evaluations"})}
"""An optimiser's path amplifies rounding: SLSQP's finite differences (step 1e-5) turn
1e-15 changes of the metrics into a different sequence of iterates, which stop anywhere
within its tolerance (ftol 1e-9). Its answers are compared to 1e-8 (the variables, the
objective and each constraint's value and margin, the margins to 1e-8 of their limits),
and its number of evaluations is not compared."""
FE_COMMANDS = {"fem", "verify"}
"""The golden FE numbers are PARDISO's (mixervib.fem.solver, x86-64). Another sparse solver
or another build of MKL rounds the same direct solves differently: with SuperLU the FE
answers moved by up to 4e-9 and verify's FE errors (differences of nearly equal numbers)
by up to 3e-7 of themselves; with this install's MKL (2026.2) against the golden file's,
the truck's first FE mode by 2.1e-9, its static stresses by 2e-11, the fitted
stiffnesses' differences in percent by up to 4e-3 of themselves (2026-12-20). So these
commands are compared to 1e-6 (docs/performance.md: the FE modes' own sensitivity to
rounding is larger still)."""
SKIP_KEYS = {"seconds", "output", "files", "report", "results", "plot", "csv", "mat_file",
             "file", "vtu", "params_file"}

PER_PRESET = [
    ["params"], ["modes"], ["matrices"], ["statespace"], ["signals"],
    ["frf", "--input", "road_front", "--output", "seat_acc", "--w-min", "1", "--w-max",
     "10000", "--n", "2000"],
    ["fig5"],
    ["simulate", "--input", "road", "--signal", "bump", "--amplitude", "0.05", "--speed", "36",
     "--duration", "4", "--dt", "5e-4", "--output", "seat_disp"],
    ["equations"], ["equations", "--latex"],
    ["iff", "--gain", "20"], ["iff", "--gain", "20", "--sensor", "passive"],
    ["rootlocus", "--gain-max", "2000"],
    ["ride", "--road-class", "C", "--speed", "60", "--control", "iff"],
    ["verify"],
]
PAPER_ONLY = [["fem", "static"], ["fem", "compare"]]
"""The FE model of the typical truck (thinner leaves, a finer mesh) takes minutes: the
paper preset's stands for the FE commands here."""
ONCE = [
    ["road", "--road-class", "C", "--length", "1000", "--dx", "0.05", "--seed", "1"],
    ["weighting", "Wk"],
    ["sweep", "examples/study-seat.toml", "-o", "{tmp}/seat.parquet"],
    ["sweep-report", "{tmp}/seat.parquet", "-o", "{tmp}/seat"],
    ["optimise", "examples/study-seat.toml"],
]


def commands() -> list[list[str]]:
    out = [[*c, "--preset", preset] for preset in ("paper", "typical") for c in PER_PRESET]
    return out + [[*c, "--preset", "paper"] for c in PAPER_ONLY] + ONCE


def run_json(argv: list[str], tmp: str) -> dict:
    from mixervib.cli import main

    args = [a.replace("{tmp}", tmp) for a in argv] + ["--json"]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    assert code == 0, (argv, err.getvalue())
    return _clean(json.loads(out.getvalue()))


def _clean(value):
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items() if k not in SKIP_KEYS}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def _scale(values) -> float:
    nums = [abs(v) for v in values if isinstance(v, float | int) and not isinstance(v, bool)]
    return max(nums, default=0.0)


def compare(got, want, where="", scale=0.0, rtol=RTOL, skip=frozenset()) -> list[str]:
    """Every difference between two JSON values, numbers within the tolerance (relative,
    with a floor of FLOOR times the largest number of the enclosing list or table). A key
    the golden file has must still be there with its value; keys added since are allowed
    (the JSON contract grows, it never loses a key)."""
    if isinstance(want, dict):
        if not isinstance(got, dict) or not set(want) <= set(got):
            missing = sorted(set(want) - set(got)) if isinstance(got, dict) else got
            return [f"{where}: missing keys {missing}"]
        s = _scale(want.values())
        return [d for k in want if k not in skip
                for d in compare(got[k], want[k], f"{where}.{k}", s, rtol, skip)]
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{where}: length {len(got) if isinstance(got, list) else got} != "
                    f"{len(want)}"]
        s = _scale(want)
        return [d for i, (g, w) in enumerate(zip(got, want, strict=True))
                for d in compare(g, w, f"{where}[{i}]", s, rtol, skip)]
    if isinstance(want, float) and not isinstance(want, bool):
        if not isinstance(got, int | float) or isinstance(got, bool):
            return [f"{where}: {got!r} != {want!r}"]
        tol = rtol * max(abs(got), abs(want)) + max(FLOOR, rtol if rtol > RTOL else 0) * scale
        return [] if math.isclose(got, want, rel_tol=0, abs_tol=tol) else [
            f"{where}: {got!r} != {want!r} (rel {abs(got - want) / max(abs(want), 1e-300):.2e})"]
    return [] if got == want else [f"{where}: {got!r} != {want!r}"]


@pytest.fixture(scope="module")
def golden():
    return json.loads(GOLDEN.read_text())


@pytest.fixture(scope="module")
def tmp():
    with tempfile.TemporaryDirectory() as d:
        yield d


@pytest.fixture(autouse=True)
def blocked_engine(monkeypatch):
    """The golden numbers are the blocked engine's. The loop generated for a shape
    (mixervib.linear.kernels.generated) is used once that shape is compiled on the machine,
    which depends on what ran before; it agrees with the blocked engine to 1e-12, not bit
    for bit, and verify's agreement figures (differences of nearly equal numbers, ~1e-10)
    then move by a few per cent of themselves. That loop has its own tests."""
    monkeypatch.setenv("MIXERVIB_GENERATED", "off")


@pytest.mark.parametrize("argv", commands(), ids=" ".join)
def test_readme_command_gives_its_golden_numbers(argv, golden, tmp):
    key = " ".join(argv)
    assert key in golden, f"no golden output for {key}: python tests/test_golden.py --write"
    rtol, skip = OPTIMISER.get(argv[0], (RTOL, frozenset()))
    if argv[0] in FE_COMMANDS:
        rtol = 1e-6
    diffs = compare(run_json(argv, tmp), golden[key], rtol=rtol, skip=skip)
    assert not diffs, f"{key}: {len(diffs)} differences, first: {diffs[:5]}"


def write():
    with tempfile.TemporaryDirectory() as tmp:
        data = {" ".join(c): run_json(c, tmp) for c in commands()}
    GOLDEN.parent.mkdir(exist_ok=True)
    GOLDEN.write_text(json.dumps(data, indent=0, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN} ({len(data)} commands)")


if __name__ == "__main__":
    if "--write" in sys.argv:
        import os

        os.environ.setdefault("MPLBACKEND", "Agg")
        os.environ["MIXERVIB_GENERATED"] = "off"  # the blocked engine's numbers
        write()
