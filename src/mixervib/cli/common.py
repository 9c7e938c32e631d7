"""What the commands share: the parser's one-line errors, the model options, and output.

Output goes one way in every command: results on stdout (text, or one JSON object with
``--json``), confirmations ("wrote FILE"), progress and warnings on stderr. Every result
names the model it was computed on; a result that is not finite is an error, not a
verdict.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from mixervib.cli.options import in_file, number
from mixervib.errors import MixervibError


class UsageError(MixervibError):
    """A command-line option is missing or malformed."""


class ResultError(MixervibError):
    """A result came out NaN or infinite: the inputs are past what the model resolves."""


_OPTION_MESSAGE = re.compile(r"^argument (?P<opts>[^:]+): (?P<msg>-.*)$")


class _Parser(argparse.ArgumentParser):
    lazy_epilog = None  # a callable giving the epilog, run only when --help is printed

    def format_help(self):
        if self.lazy_epilog is not None and self.epilog is None:
            self.epilog = self.lazy_epilog()
        return super().format_help()

    def error(self, message):  # one line, exit 2, no usage dump
        m = _OPTION_MESSAGE.match(message)
        if m:  # our typed options name themselves: no "argument --x: --x = ..."
            message = m.group("msg")
        if message == "the following arguments are required: COMMAND":
            message += f"; accepted: one of the commands that `{self.prog} --help` lists"
        prog = self.prog.removeprefix("mixervib").strip()
        raise UsageError(f"{prog}: {message}" if prog else message)


# --- the model -----------------------------------------------------------------------

def _preset_name(text: str) -> str:
    from mixervib.errors import suggest
    from mixervib.params import preset_names

    names = preset_names()
    if text not in names:
        raise argparse.ArgumentTypeError(f"--preset {text!r} is unknown{suggest(text, names)}"
                                         f"; accepted: {', '.join(names)}")
    return text


def _override(text: str) -> tuple[str, float]:
    """``NAME=VALUE``: a half-car parameter is checked now; a vehicle's dotted name once the
    vehicle is read (load_model), before any work."""
    from mixervib.params.io import parse_override

    name, sep, raw = str(text).partition("=")
    if "." in name and sep:
        try:
            return name.strip(), float(raw)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--set {text!r}: {raw.strip()!r} is not a "
                                             "number; accepted: NAME=VALUE, SI units") from None
    try:
        return parse_override(text)
    except MixervibError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def vehicle_source(text: str) -> str:
    from mixervib.errors import suggest
    from mixervib.files import check_input_file
    from mixervib.vehicles.catalogue import SHIPPED

    if text in SHIPPED:
        return text
    if text.lower().endswith(".toml"):
        try:
            check_input_file(text, "vehicle file", (".toml",))
        except MixervibError as exc:
            raise argparse.ArgumentTypeError(f"--vehicle: {exc}") from None
        return text
    raise argparse.ArgumentTypeError(f"--vehicle {text[:80]!r} is unknown"
                                     f"{suggest(text, SHIPPED)}; accepted: "
                                     f"{', '.join(SHIPPED)}, or a vehicle file (.toml)")


def model_options(p, concrete: bool = True):
    """--vehicle or --preset/--params, --set (and --load-case, --concrete-kg): which truck
    a command analyses."""
    p.add_argument("--vehicle", type=vehicle_source, default=None, metavar="NAME|FILE",
                   help="a shipped vehicle (mixervib vehicles lists them: mixer-6x4, "
                        "mixer-8x4, mixer-6x4-3d, paper-halfcar, typical-halfcar) or a vehicle "
                        "file (.toml) [default: none, the half-car of --preset]")
    p.add_argument("--preset", type=_preset_name, default=None, metavar="NAME",
                   help="built-in half-car parameter set: paper (the paper's calibrated "
                        "model) or typical (a real truck mixer) [default: paper]")
    in_file(p, "--params", help="TOML half-car parameters: a complete file alone, overrides "
            "of the preset with --preset", metavar="FILE", default=None)
    p.add_argument("--set", dest="overrides", action="append", type=_override, default=[],
                   metavar="NAME=VALUE",
                   help="override one parameter, SI units (repeatable): a half-car's name "
                        "(--set k_P=60e3) or a vehicle's dotted name (--set "
                        "rear_bogie.axle1.spring.k=2.2e6) [default: none]")
    if concrete:
        p.add_argument("--load-case", default=None, metavar="NAME",
                       help="the load case: empty, half or full drum (a vehicle file may "
                            "name others) [default: the file's or preset's]")
        number(p, "--concrete-kg", unit="kg", default=None, lo=0.0, hi=1.0e5,
               default_text="the file's or preset's",
               help="concrete in the drum (a vehicle's payload): masses, inertias and the "
                    "centre of gravity follow (0 = empty drum)")


def json_option(p):
    p.add_argument("--json", action="store_true", help="print one JSON object [default: off]")


@dataclass
class Model:
    """The truck a command analyses, and how to name it in its output."""

    params: object  # the half-car's parameters (None for a vehicle file)
    car: object
    preset: str | None
    params_file: str | None = None
    overrides: dict = field(default_factory=dict)
    concrete_kg: float | None = None
    vehicle: str | None = None
    load_case: str | None = None

    @property
    def note(self) -> str | None:
        from mixervib.params.io import PRESET_NOTES

        if self.vehicle is not None:
            return "; ".join(self.car.spec.notes) or None
        return PRESET_NOTES.get(self.preset)

    @property
    def is_paper(self) -> bool:
        """The paper's truck, as the preset or as its vehicle file (the paper's own
        figures apply)."""
        return self.preset == "paper" or self.vehicle == "paper-halfcar"

    def describe(self) -> str:
        if self.vehicle is not None:
            parts = [f"vehicle {self.vehicle}"]
        else:
            parts = [f"{self.preset} preset"] if self.preset else []
            if self.params_file:
                parts.append(f"{'overrides from ' if self.preset else ''}{self.params_file}")
        parts += [f"{k} = {v:g}" for k, v in self.overrides.items()]
        if self.load_case is not None:
            parts.append(f"load case {self.load_case}")
        if self.concrete_kg is not None:
            parts.append(f"{self.concrete_kg:g} kg of concrete")
        return ", ".join(parts)

    def to_dict(self) -> dict:
        d = {"preset": self.preset}
        if self.vehicle is not None:
            d["vehicle"] = self.vehicle
        if self.params_file:
            d["params_file"] = self.params_file
        if self.overrides:
            d["overrides"] = dict(self.overrides)
        if self.load_case is not None:
            d["load_case"] = self.load_case
        if self.concrete_kg is not None:
            d["concrete_kg"] = self.concrete_kg
        if self.note:
            d["note"] = self.note
        return d


def load_model(args) -> Model:
    """The truck named by the model options of ``args``: a vehicle file, or the half-car
    of a preset and a parameter file."""
    overrides = dict(getattr(args, "overrides", None) or [])
    concrete = getattr(args, "concrete_kg", None)
    case = getattr(args, "load_case", None)
    if case is not None and concrete is not None:
        raise UsageError(f"--load-case {case} and --concrete-kg {concrete:g} both set the "
                         "load; accepted: one of them")
    vehicle = getattr(args, "vehicle", None)
    if vehicle is not None:
        return _vehicle_model(args, vehicle, overrides, case, concrete)
    from mixervib.params import load_params, with_concrete
    from mixervib.params.loading import load_case
    from mixervib.vehicles.halfcar import HalfCar

    dotted = [k for k in overrides if "." in k]
    if dotted:
        raise UsageError(f"--set {dotted[0]}: a dotted name is a vehicle file's; accepted: "
                         "--vehicle NAME|FILE with it, or a half-car name (mixervib params "
                         "lists them)")
    params = load_params(preset=args.preset, path=args.params, overrides=overrides or None)
    if concrete is not None:
        params = with_concrete(params, concrete)
    if case is not None:
        params = load_case(params, case)
    preset = args.preset if args.preset is not None else (None if args.params else "paper")
    return Model(params, HalfCar(params), preset, args.params, overrides, concrete,
                 load_case=case)


def _vehicle_model(args, vehicle, overrides, case, concrete) -> Model:
    from mixervib.vehicles import load_vehicle

    for flag, value in (("--preset", args.preset), ("--params", args.params)):
        if value is not None:
            raise UsageError(f"--vehicle {vehicle} and {flag} {value} name two trucks; "
                             "accepted: one of them")
    car = load_vehicle(vehicle, overrides=overrides, load_case=case, payload_kg=concrete)
    return Model(None, car, None, None, overrides, concrete, vehicle=vehicle,
                 load_case=None if concrete is not None else car.load_case)


# --- output -------------------------------------------------------------------------

def _non_finite(value, where: str = ""):
    """The path of the first NaN or infinite number in a JSON-ready value, or None."""
    if isinstance(value, float) and not math.isfinite(value):
        return where or "the result"
    if isinstance(value, dict):
        for k, v in value.items():
            found = _non_finite(v, f"{where}.{k}" if where else str(k))
            if found:
                return found
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            found = _non_finite(v, f"{where}[{i}]")
            if found:
                return found
    return None


def emit(args, payload: dict, text: str, model: Model | None = None, raw: bool = False):
    """Print the result: ``payload`` as JSON with ``--json``, else ``text``; both name the
    model. ``raw``: ``text`` is a file's content (TOML, LaTeX) printed as it is."""
    bad = _non_finite(payload)
    if bad:
        raise ResultError(f"the result {bad} is not finite: the model or the options are "
                          "outside what this analysis can resolve; accepted: values nearer "
                          "a real truck")
    if model is not None:
        payload = {**model.to_dict(), **payload}
    if getattr(args, "json", False):
        print(json.dumps(payload, allow_nan=False))
        return
    if model is not None and not raw:
        text = f"model: {model.describe()}\n{text}"
        if model.note:
            text += f"\nnote: {model.note}"
    print(text)


def wrote(path) -> str:
    """Confirm a written file on stderr (every command the same way); returns its name."""
    print(f"wrote {path}", file=sys.stderr)
    return str(path)


def say(args):
    """A progress printer on stderr, silent with ``--json``."""
    if getattr(args, "json", False):
        return None
    return lambda message: print(message, file=sys.stderr, flush=True)


def save_plot(fig, path) -> str | None:
    """Save ``fig`` (already checked path) and confirm it; None when no path was asked."""
    if path is None:
        return None
    from mixervib.files import save_figure

    save_figure(fig, Path(path))
    import matplotlib.pyplot as plt

    plt.close(fig)
    return wrote(path)


def secs(x) -> str:
    return "not settled" if x is None else f"{x:.3g} s"


def finite_or_none(x):
    return x if x is not None and math.isfinite(x) else None
