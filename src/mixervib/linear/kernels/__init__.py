"""The compiled loops and their numpy twins, chosen here and nowhere else.

Every kernel exists twice with the same arguments: compiled by numba (extra ``fast``,
cached on disk so compilation is paid once) and as a numpy twin that gives the same
numbers (1e-12, tested). The names below are the ones the engine calls; they are the
compiled kernels when numba is installed and not switched off (``MIXERVIB_KERNELS=numpy``),
else the twins.

- :func:`modal_recursion`: the modal recursion of the time response (one block);
- :func:`second_order_frf`: the second-order FRF solve, 32 frequencies in lockstep (its
  plan :mod:`~mixervib.linear.kernels.frf_plan`, its 4-lane steps
  :mod:`~mixervib.linear.kernels.lanes`, its result allocated by :func:`frf_result`);
- :func:`window_peak`: the peak of residue-form responses over a window, many cases;
- :func:`residue_spectra`: weighted spectra of residue-form responses, many cases;
- :func:`residue_sums`: residue-form responses and their rounding bounds, many cases;
- :func:`symmetric_eigvals`: eigenvalues of many small symmetric matrices (Jacobi);
- :func:`quiet_steps`: the switched integrator's steps between events;
- :func:`locate`: the first event inside a step of the switched integrator;
- :func:`grid_steps`, :func:`scaled_copy`: a record's time grid and inputs checked in one
  pass each;
- :func:`corrected_run`: the hermite integrator's whole record, its events included.

And one kernel generated per shape (:mod:`~mixervib.linear.kernels.generated`): the time
response's recursion with every modal state a scalar, returned by
:func:`generated_recursion` when its policy allows (else None: the blocked engine).
"""

from __future__ import annotations

import contextlib
import sys
import threading

from mixervib.linear.kernels import (
    corrected,
    events,
    givens,
    hermite,
    jacobi,
    recursion,
    residue,
    signals,
    switched,
)
from mixervib.linear.kernels._numba import njit
from mixervib.linear.kernels.frf_plan import givens_order, givens_pattern, givens_plan
from mixervib.linear.kernels.generated import kernel_for as generated_recursion
from mixervib.linear.kernels.givens import FRF_LANES, frf_result
from mixervib.linear.kernels.residue import SPECTRA_BLOCK

COMPILED = njit is not None
"""True when the compiled kernels are in use."""

TWINS = {
    "modal_recursion": (recursion.modal_recursion_compiled, recursion.modal_recursion_numpy),
    "second_order_frf": (givens.second_order_frf_compiled, givens.second_order_frf_numpy),
    "window_peak": (residue.window_peak_compiled, residue.window_peak_numpy),
    "residue_spectra": (residue.residue_spectra_compiled, residue.residue_spectra_numpy),
    "residue_sums": (residue.residue_sums_compiled, residue.residue_sums_numpy),
    "symmetric_eigvals": (jacobi.symmetric_eigvals_compiled, jacobi.symmetric_eigvals_numpy),
    "quiet_steps": (switched.quiet_steps_compiled, switched.quiet_steps_numpy),
    "locate": (events.locate_compiled, events.locate_numpy),
    "grid_steps": (signals.grid_steps_compiled, signals.grid_steps_numpy),
    "scaled_copy": (signals.scaled_copy_compiled, signals.scaled_copy_numpy),
    "corrected_run": (hermite.run_compiled, corrected.run_numpy),
}
"""Each kernel's (compiled, numpy twin); the compiled one is None without numba."""


def chosen(name: str):
    """The implementation of kernel ``name`` the engine uses."""
    compiled, twin = TWINS[name]
    return compiled if compiled is not None else twin


modal_recursion = chosen("modal_recursion")
second_order_frf = chosen("second_order_frf")
window_peak = chosen("window_peak")
residue_spectra = chosen("residue_spectra")
residue_sums = chosen("residue_sums")
symmetric_eigvals = chosen("symmetric_eigvals")
quiet_steps = chosen("quiet_steps")
locate = chosen("locate")
grid_steps = chosen("grid_steps")
scaled_copy = chosen("scaled_copy")
corrected_run = chosen("corrected_run")


@contextlib.contextmanager
def first_compile_notice(name: str, what: str, seconds: float = 3.0):
    """While kernel ``name`` runs for the first time in this process (numba compiles it,
    or loads it from its cache): a line on stderr if that takes longer than ``seconds``,
    so that a first run that compiles is not a silent wait (``mixervib warm`` compiles the
    kernels ahead)."""
    compiled = TWINS[name][0]
    if compiled is None or compiled.signatures:
        yield
        return
    timer = threading.Timer(seconds, lambda: print(
        f"mixervib: compiling {what} (once on this machine: about half a minute) ...",
        file=sys.stderr, flush=True))
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()


def available() -> bool:
    """True when the compiled loops can be used."""
    return COMPILED


__all__ = ["COMPILED", "FRF_LANES", "SPECTRA_BLOCK", "TWINS", "available", "chosen",
           "corrected_run", "first_compile_notice", "frf_result", "generated_recursion",
           "givens_order", "givens_pattern", "givens_plan", "grid_steps", "locate",
           "modal_recursion", "quiet_steps", "residue_spectra", "residue_sums", "scaled_copy",
           "second_order_frf", "symmetric_eigvals", "window_peak"]
