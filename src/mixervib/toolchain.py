"""The machine's C compiler, for the code mixervib builds itself (the FMU's binary, the
time response's native loops)."""

from __future__ import annotations

import os
import shutil


def c_compiler() -> tuple[str | None, str | None]:
    """(path, None) of the C compiler to use: ``CC`` if set, else cc or gcc on the path;
    (None, what is missing) where there is none."""
    named = os.environ.get("CC")
    if named:
        found = shutil.which(named)
        return (found, None) if found else (None, f"CC = {named!r} is not a program on "
                                                  "this machine")
    found = shutil.which("cc") or shutil.which("gcc")
    return (found, None) if found else (None, "no cc or gcc on the path")
