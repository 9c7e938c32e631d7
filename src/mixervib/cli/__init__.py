"""The ``mixervib`` command line: a thin layer over the library.

Every model command takes ``--preset``, ``--params``, ``--set NAME=VALUE``,
``--concrete-kg`` and ``--json``; paths to write are ``-o``/``--out`` (and ``--plot`` for a
figure). A user's mistake prints one line on stderr and exits with status 2, before any
work is done and before any file is written. An unexpected failure prints one line too
(exit status 70) and, with ``MIXERVIB_DEBUG=1``, the traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from mixervib.cli import (
    comfort,
    control,
    fem,
    interop,
    measured,
    model,
    paper,
    shock,
    simulate,
    study,
    updating,
    vehicles,
)
from mixervib.cli.common import UsageError, _Parser, json_option, model_options
from mixervib.errors import ImplausibleParameterWarning, MixervibError
from mixervib.threads import thread_count

__all__ = ["UsageError", "build_parser", "main"]

RENAMED = {"--output": "-o/--out (--output names a signal, in frf and simulate)"}
"""Flags that changed name (CHANGELOG.md), for the message when the old one is used."""


class _Help(argparse.RawDescriptionHelpFormatter):
    def __init__(self, prog):
        super().__init__(prog, max_help_position=30, width=100)


def _listed(help_text: str) -> str:
    """A command's line in its group's --help: argparse %-formats it (a description is
    printed as written), so "95 % intervals" needs its % doubled."""
    return help_text.replace("%", "%%")


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="mixervib", description="Ride vibration of the truck concrete mixer.",
                 allow_abbrev=False, formatter_class=_Help)
    from mixervib._version import __version__

    ap.add_argument("--version", action="version", version=f"mixervib {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser,
                            metavar="COMMAND")

    def add(name, func, help_text, model=True, concrete=True, lazy_epilog=None):
        p = sub.add_parser(name, help=_listed(help_text), description=help_text,
                           allow_abbrev=False, formatter_class=_Help)
        p.set_defaults(func=func)
        p.lazy_epilog = lazy_epilog
        if model:
            model_options(p, concrete=concrete)
        json_option(p)
        return p

    def add_sub(parent, name, help_text, func=None):
        if func is None:  # a group of commands
            p = parent.add_parser(name, help=_listed(help_text), description=help_text,
                                  allow_abbrev=False, formatter_class=_Help)
            return p.add_subparsers(dest=f"{name}_command", required=True,
                                    parser_class=_Parser, metavar="COMMAND")
        p = parent.add_parser(name, help=_listed(help_text), description=help_text,
                              allow_abbrev=False, formatter_class=_Help)
        p.set_defaults(func=func)
        model_options(p)
        json_option(p)
        return p

    model.register(add)
    simulate.register(add)
    vehicles.register(add, sub)
    control.register(add)
    fem.register(sub, add_sub)
    comfort.register(add)
    measured.register(add)
    interop.register(add)
    updating.register(add)
    shock.register(add)
    shock.register_bench(add)
    study.register(add)
    paper.register(add)
    return ap


def _warnings_once():
    """Print each warning once, as one line on stderr."""
    seen = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        if text not in seen:
            seen.add(text)
            print(f"mixervib: warning: {text}", file=sys.stderr)

    return show


def _run(argv) -> int:
    thread_count()  # a bad MIXERVIB_THREADS is refused before any work
    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        text = str(exc)
        for old, new in RENAMED.items():
            if f"unrecognized arguments: {old}" in text:
                text += f"; {old} is now {new}"
        raise UsageError(text) from None
    return args.func(args) or 0  # a command returns an exit status only when not 0


def main(argv=None) -> int:
    with warnings.catch_warnings():
        warnings.simplefilter("always", ImplausibleParameterWarning)
        warnings.showwarning = _warnings_once()
        try:
            return _run(argv)
        except MixervibError as exc:
            print(f"mixervib: error: {exc}", file=sys.stderr)
            return 2
        except BrokenPipeError:
            return 0
        except KeyboardInterrupt:  # Ctrl-C: files are written atomically, nothing to clean
            print("\nmixervib: interrupted", file=sys.stderr)
            return 130
        except SystemExit as exc:  # argparse's --help and --version, verify's status
            return exc.code if isinstance(exc.code, int) else 0
        except Exception as exc:  # a bug: one line for the user, the traceback on request
            if os.environ.get("MIXERVIB_DEBUG"):
                raise
            where = exc.__traceback__
            while where is not None and where.tb_next is not None:
                where = where.tb_next
            at = (f" at {os.path.basename(where.tb_frame.f_code.co_filename)}:"
                  f"{where.tb_lineno}" if where is not None else "")
            first = str(exc).splitlines()[0] if str(exc) else ""
            print(f"mixervib: internal error: {exc.__class__.__name__}{at}: {first} (a bug: "
                  "please report it with the command; MIXERVIB_DEBUG=1 shows the traceback)",
                  file=sys.stderr)
            return 70


if __name__ == "__main__":
    raise SystemExit(main())
