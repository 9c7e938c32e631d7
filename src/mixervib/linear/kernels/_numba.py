"""numba's ``njit`` when numba is installed (extra ``fast``), else None: the one place that
asks, so that every kernel module has the same answer."""

from __future__ import annotations

import os

try:  # numba is optional: every kernel has a numpy twin that gives the same numbers
    from numba import njit
except ImportError:  # pragma: no cover - exercised where numba is absent
    njit = None

if os.environ.get("MIXERVIB_KERNELS", "").lower() == "numpy":
    njit = None  # the numpy twins everywhere (the tests run both)


def inlined(*functions, reassociate: bool = False):
    """A kernel's steps compiled to be inlined into it (one compiled loop nest), or the
    Python functions themselves where numba is absent. ``reassociate``: sums may be
    reordered (vectorised); their rounding then differs from the written order's."""
    if njit is None:
        return functions
    jit = njit(cache=True, nogil=True, error_model="numpy", inline="always",
               fastmath={"contract", "reassoc"} if reassociate else {"contract"})
    return tuple(jit(f) for f in functions)


def helpers(*functions, reassociate: bool = False):
    """A kernel's steps compiled as functions of their own (each cached, called from the
    kernel and left to LLVM to inline): quicker to compile than :func:`inlined` where the
    steps are many and call each other; the Python functions where numba is absent."""
    if njit is None:
        return functions
    jit = njit(cache=True, nogil=True, error_model="numpy",
               **({"fastmath": {"contract", "reassoc"}} if reassociate else {}))
    return tuple(jit(f) for f in functions)
