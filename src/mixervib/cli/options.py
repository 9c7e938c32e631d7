"""Typed options: every number has a unit, a default and a range, every path is checked.

The checks run while the command line is parsed, so a bad value is refused before any
work is done and before any file is written; each refusal is one line naming the
option, the value and what is accepted. ``--help`` shows the unit, the default and the
accepted range of every number from the same declaration.
"""

from __future__ import annotations

import argparse
import math

from mixervib.errors import MixervibError
from mixervib.files import check_input_file, check_output_dir, check_output_file


def _g(x: float) -> str:
    """A number as a user would write it: 1e9, 0.015, 20, 4294967295."""
    if x == int(x):
        digits = str(abs(int(x)))
        if len(digits) <= 6 or len(digits.rstrip("0")) > 1:
            return str(int(x))
    return f"{x:g}".replace("e+", "e").replace("e0", "e").replace("e-0", "e-")


_METAVARS = {"km/h": "KMH", "rad/s": "RAD_S", "m": "M", "s": "S", "N": "N", "kg": "KG",
             "rpm": "RPM", "h": "H", "m^3": "M3", "m or N": "A", "rad/s or N s/m": "G"}


class Number:
    """An argparse ``type`` for a number with a unit and a closed or open range."""

    def __init__(self, flag: str, unit: str, lo: float | None = None, hi: float | None = None,
                 *, lo_open: bool = False, integer: bool = False, nonzero: bool = False):
        self.flag, self.unit, self.lo, self.hi = flag, unit, lo, hi
        self.lo_open, self.integer, self.nonzero = lo_open, integer, nonzero

    def accepted(self) -> str:
        kind = "a whole number" if self.integer else "a number"
        unit = f" {self.unit}" if self.unit else ""
        if self.lo is not None and self.hi is not None:
            text = (f"above {_g(self.lo)} up to {_g(self.hi)}{unit}" if self.lo_open
                    else f"{_g(self.lo)} to {_g(self.hi)}{unit}")
            text = f"{kind} from {text}" if self.integer else text
        elif self.lo is not None:
            text = f"{kind} {'>' if self.lo_open else '>='} {_g(self.lo)}{unit}"
        elif self.hi is not None:
            text = f"{kind} <= {_g(self.hi)}{unit}"
        else:
            text = f"a finite {'whole ' if self.integer else ''}number{unit}"
        return text + (", not 0" if self.nonzero else "")

    def _refuse(self, text: str, why: str = "") -> argparse.ArgumentTypeError:
        unit = f" {self.unit}" if self.unit else ""
        return argparse.ArgumentTypeError(
            f"{self.flag} = {text}{unit}{why}; accepted: {self.accepted()}")

    def __call__(self, text: str):
        try:
            value = int(text) if self.integer else float(text)
        except ValueError:
            try:
                float(text)
            except ValueError:
                raise self._refuse(repr(text), " is not a number") from None
            raise self._refuse(repr(text), " is not a whole number") from None
        if not math.isfinite(value):
            raise self._refuse(text, " is not finite")
        if ((self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)))
                or (self.hi is not None and value > self.hi)):
            raise self._refuse(text, " is out of range")
        if self.nonzero and value == 0:
            raise self._refuse(text, " is zero")
        return value


def _name(flags) -> str:
    """The name an option is called by in messages: its first long flag."""
    return next((f for f in flags if f.startswith("--")), flags[0])


def number(p, *flags: str, unit: str, default, help: str, lo=None, hi=None,
           lo_open: bool = False, integer: bool = False, nonzero: bool = False,
           default_text: str | None = None, metavar: str | None = None, **kw):
    """Add a number option whose ``--help`` gives its unit, default and range."""
    kind = Number(_name(flags), unit, lo, hi, lo_open=lo_open, integer=integer, nonzero=nonzero)
    shown = default_text if default_text is not None else (
        "none" if default is None else _g(default) if isinstance(default, int | float)
        else str(default))
    unit_text = unit or "no unit"
    text = f"{help} [{unit_text}; default: {shown}; accepted: {kind.accepted()}]"
    return p.add_argument(*flags, type=kind, default=default, help=text,
                          metavar=metavar or _METAVARS.get(unit, "N" if integer else "X"),
                          **kw)


class _PathType:
    def __init__(self, flag: str, check, **kw):
        self.flag, self.check, self.kw = flag, check, kw

    def __call__(self, text: str):
        try:
            return str(self.check(text, self.flag, **self.kw))
        except MixervibError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None


def out_file(p, *flags: str, help: str, suffixes=None, default=None, **kw):
    """A path to write a file to, checked when parsed (folder exists and is writable, not a
    folder, a known suffix)."""
    kind = _PathType(_name(flags), check_output_file, suffixes=suffixes)
    types = f"; {' or '.join(suffixes)}" if suffixes else ""
    return p.add_argument(*flags, type=kind, default=default, metavar="FILE",
                          help=f"{help} [a file in an existing folder{types}; default: "
                               f"{default or 'none'}]", **kw)


def out_dir(p, *flags: str, help: str, default=None, **kw):
    """A folder to write into, checked when parsed (it, or its parent, exists and is
    writable)."""
    kind = _PathType(_name(flags), check_output_dir)
    if default is not None:
        kw["default"] = default
    return p.add_argument(*flags, type=kind, metavar="DIR",
                          help=f"{help} [a folder, created inside an existing one; default: "
                               f"{default or 'none'}]", **kw)


def in_file(p, *flags: str, help: str, what: str | None = None, suffixes=None, **kw):
    """A path to read, checked when parsed (exists, a file, readable, a known suffix); the
    reader checks what is inside."""
    kind = _PathType(what or _name(flags), check_input_file, suffixes=suffixes)
    types = f"; {' or '.join(suffixes)}" if suffixes else ""
    default = "" if kw.get("required") or not flags[0].startswith("-") else \
        f"; default: {kw.get('default') or 'none'}"
    return p.add_argument(*flags, type=kind, help=f"{help} [an existing file{types}{default}]",
                          **kw)


def choice(p, *flags: str, choices, default, help: str, **kw):
    """An option with named values; ``--help`` lists them and the default."""
    return p.add_argument(*flags, choices=choices, default=default,
                          help=f"{help} [{', '.join(choices)}; default: {default}]", **kw)


def flag(p, *flags: str, help: str, **kw):
    """An on/off option (off by default)."""
    return p.add_argument(*flags, action="store_true", help=f"{help} [default: off]", **kw)


def leg_option(p):
    """--leg NAME: the actuator leg a controller acts through."""
    p.add_argument("--leg", default="seat", metavar="NAME",
                   help="the actuator leg: seat, or one a vehicle file names (mixer-6x4: "
                        "cab_rear_mount) [default: seat]")


INTEGRATOR_CHOICES = ("hermite", "exact")  # mixervib.vehicles.nonlinear.INTEGRATORS (tested)


def integrator_option(p):
    """--integrator: which integrator carries the nonlinear elements."""
    choice(p, "--integrator", choices=INTEGRATOR_CHOICES, default="hermite",
           help="with nonlinear elements: hermite (the linear part exact, the elements' "
                "forces as inputs held by cubic Hermite polynomials within the step; fourth "
                "order in --dt: 1e-8 to 1e-6 of the peaks from the exact one at 1 kHz on "
                "class D), or exact (each combination of the elements' regimes solved "
                "exactly, one eigen-decomposition per combination met: 2 to 10 times "
                "slower)")
