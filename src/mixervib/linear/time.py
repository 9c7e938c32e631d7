"""Time response by exact discretisation of the linear model (no ODE integrator).

Over each step of length h the input is held constant (zero-order hold, exact for
steps) or varies linearly (first-order hold, exact for piecewise-linear inputs).
The discrete matrices come from one matrix exponential of an augmented matrix
(Van Loan), so the response is exact at the samples for such inputs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy import linalg

from mixervib.display import Result, esc, fmt
from mixervib.errors import AnalysisInputError, lookup
from mixervib.linear import kernels
from mixervib.linear.frequency import _as_state_space, _names
from mixervib.linear.inputs import input_terms
from mixervib.linear.modal_time import check_method, choose_modal, modal_form, simulate_modal
from mixervib.plotting.time import time_plot

MAX_STEPS = 20_000_000


def time_grid(duration_s: float, dt_s: float) -> np.ndarray:
    """Samples 0, dt, ..., duration (s), with the arguments checked."""
    for name, v in (("duration", duration_s), ("dt", dt_s)):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
            raise AnalysisInputError(f"{name} = {v!r} s; accepted: a number > 0 s")
    if dt_s >= duration_s:
        raise AnalysisInputError(f"dt = {dt_s:g} s is not below duration = {duration_s:g} s")
    n = int(round(duration_s / dt_s)) + 1
    if n > MAX_STEPS:
        raise AnalysisInputError(
            f"duration / dt = {n - 1} steps; accepted: at most {MAX_STEPS} steps"
        )
    return np.arange(n) * dt_s


def discretise(A: np.ndarray, B: np.ndarray, dt_s: float, hold: str = "zoh"):
    """Exact discrete matrices of x' = A x + B u for one step ``dt_s``.

    Returns ``(Phi, G0, G1)`` with ``x[k+1] = Phi x[k] + G0 u[k] + G1 u[k+1]``;
    ``G1`` is zero for the zero-order hold.
    """
    n, m = B.shape
    if hold == "zoh":
        aug = np.zeros((n + m, n + m))
        aug[:n, :n], aug[:n, n:] = A, B
        e = linalg.expm(aug * dt_s)
        return e[:n, :n], e[:n, n:], np.zeros((n, m))
    if hold == "foh":
        aug = np.zeros((n + 2 * m, n + 2 * m))
        aug[:n, :n], aug[:n, n:n + m] = A, B
        aug[n:n + m, n + m:] = np.eye(m) / dt_s
        e = linalg.expm(aug * dt_s)
        gamma_int, gamma_ramp = e[:n, n:n + m], e[:n, n + m:]
        return e[:n, :n], gamma_int - gamma_ramp, gamma_ramp
    raise AnalysisInputError(f"hold = {hold!r}; accepted: zoh, foh")


def settling_time(t_s, y, band: float = 0.02, reference: str = "auto",
                  y_final: float | None = None, t_start_s: float | None = None) -> float | None:
    """Time from ``t_start_s`` after which ``y`` stays within ``band`` of its final value.

    The band is ``band * ref`` around ``y_final`` (default: the last sample), with
    ``ref`` the step size ``|y_final - y[0]|`` (``reference="step"``) or the largest
    excursion ``max |y - y_final|`` (``"peak"``, for a transient such as a bump that
    returns to rest). ``"auto"`` takes the step size when it is at least 10 % of the
    largest excursion from ``y[0]``, else the peak. Returns None when ``y`` leaves the
    band in the last 5 % of the record (it has not settled, or the record is too short
    to tell), and 0 when it never leaves the band.
    """
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(y, dtype=float)
    if not 0 < band < 1:
        raise AnalysisInputError(f"band = {band!r}; accepted: 0 < band < 1")
    yf = float(y[-1]) if y_final is None else float(y_final)
    t0 = float(t[0]) if t_start_s is None else float(t_start_s)
    step_size = abs(yf - y[0])
    peak = float(np.max(np.abs(y - yf)))
    if reference == "auto":
        reference = "step" if step_size >= 0.1 * float(np.max(np.abs(y - y[0]))) else "peak"
    if reference not in ("step", "peak"):
        raise AnalysisInputError(f"reference = {reference!r}; accepted: auto, step, peak")
    ref = step_size if reference == "step" else peak
    if ref == 0:
        return 0.0
    outside = np.flatnonzero(np.abs(y - yf) > band * ref)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if t[last] > t[-1] - 0.05 * (t[-1] - t[0]):
        return None
    return float(t[last + 1] - t0)


@dataclass(frozen=True, eq=False, repr=False)
class TimeResponse(Result):
    """Outputs against time, with the inputs that produced them.

    Attributes
    ----------
    t_s : ndarray
        Time samples, s.
    y : ndarray, shape (n_outputs, n_samples)
        Outputs in their units (``output_units``).
    u : ndarray, shape (n_base_inputs, n_samples)
        The model inputs as applied (composite inputs expanded).
    """

    t_s: np.ndarray
    y: np.ndarray
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    u: np.ndarray
    inputs: tuple[str, ...]
    x: np.ndarray | None = None

    def __getitem__(self, output: str) -> np.ndarray:
        return self.y[lookup("output", output, self.outputs)]

    def select(self, outputs: Sequence[str]) -> TimeResponse:
        """The same response with only ``outputs`` (names), in that order."""
        rows = [lookup("output", o, self.outputs) for o in outputs]
        return replace(self, y=self.y[rows], outputs=tuple(self.outputs[r] for r in rows),
                       output_units=tuple(self.output_units[r] for r in rows))

    def settling_time(self, output: str | None = None, band: float = 0.02,
                      reference: str = "auto") -> float | None:
        """Settling time (s) of one output; see :func:`settling_time`."""
        k = lookup("output", output, self.outputs) if output else 0
        return settling_time(self.t_s, self.y[k], band=band, reference=reference)

    def headline(self) -> str:
        outs = ", ".join(self.outputs[:3]) + (" ..." if len(self.outputs) > 3 else "")
        return (f"{outs} over {self.t_s[0]:g} to {self.t_s[-1]:g} s "
                f"({self.t_s.size} samples)")

    def summary(self) -> str:
        lines = [self.headline()]
        for k, o in enumerate(self.outputs):
            y = self.y[k]
            lines.append(f"  {o} ({self.output_units[k]}): min {y.min():.4g}, max "
                         f"{y.max():.4g}, final {y[-1]:.4g}")
        return "\n".join(lines)

    def html_table(self):
        rows = [[esc(o), esc(u), fmt(float(y.min()), 5), fmt(float(y.max()), 5),
                 fmt(float(y[-1]), 5)]
                for o, u, y in zip(self.outputs, self.output_units, self.y, strict=True)]
        return ["output", "unit", "min", "max", "final"], rows

    def to_dict(self) -> dict:
        d = {"t_s": self.t_s.tolist()}
        if len(self.outputs) == 1:
            d.update(output=self.outputs[0], unit=self.output_units[0],
                     y=self.y[0].tolist())
        else:
            d["outputs"] = {o: self.y[k].tolist() for k, o in enumerate(self.outputs)}
        return d

    def plot(self, ax=None, **kwargs):
        """The outputs against time, settling marked; see
        :func:`mixervib.plotting.time.time_plot`."""

        return time_plot(self, ax=ax, **kwargs)


def _sample(signal, t: np.ndarray, name: str, gain: float = 1.0,
            out: np.ndarray | None = None) -> np.ndarray:
    """The signal at the samples ``t`` times ``gain``, written into ``out`` where given;
    one line where it has the wrong length or a non-finite sample (one compiled pass:
    :func:`mixervib.linear.kernels.scaled_copy`)."""
    u = _real_samples(signal(t) if callable(signal) else signal, name)
    if u.shape != t.shape:
        what = f"{u.size} samples" if u.ndim == 1 else f"shape {u.shape}"
        raise AnalysisInputError(
            f"input {name!r} has {what}; accepted: a 1-D signal, one sample per time sample "
            f"({t.size})")
    out = np.empty(t.shape) if out is None else out
    if not kernels.scaled_copy(np.ascontiguousarray(u), float(gain), out):
        what = "non-finite samples" if not np.all(np.isfinite(u)) else \
            f"samples that overflow when scaled by {gain:g}"
        raise AnalysisInputError(f"input {name!r} has {what}")
    return out


def _real_samples(values, name: str) -> np.ndarray:
    """The samples as a float array, or one line where they are not real numbers (complex
    samples would lose their imaginary part in silence, text would be a ValueError)."""
    a = np.asarray(values)
    if a.dtype.kind == "c":
        raise AnalysisInputError(f"input {name!r} has complex samples; accepted: real "
                                 "numbers")
    if a.dtype.kind not in "biuf":
        raise AnalysisInputError(f"input {name!r} has samples of type {a.dtype} (not "
                                 "numbers); accepted: real numbers")
    return a.astype(float, copy=False)


def assemble_inputs(ss, t: np.ndarray, inputs: Mapping, speed_m_s: float | None = None,
                    stream: bool = False) -> np.ndarray:
    """The model inputs (m, N) at the samples ``t`` from named signals, composite ones
    expanded (a delayed copy: a callable evaluated at t - delay, an array interpolated).

    ``stream``: ``t`` is one chunk of a longer record, where an array cannot be delayed
    (its earlier samples are in the previous chunk): a delayed input must be a callable.
    """
    u = np.empty((len(ss.inputs), t.size))
    written = set()
    for name, signal in inputs.items():
        for idx, gain, delay in input_terms(ss, name, speed_m_s):
            if delay != 0.0 and not callable(signal) and stream:
                raise AnalysisInputError(
                    f"input {name!r} delays a tyre by {delay:g} s: in a stream give it as a "
                    "callable of time (s), or give the base inputs")
            # the first signal into a row is written there, scaled (no zero pass)
            out = None if idx in written or delay != 0.0 else u[idx]
            if delay == 0.0:
                sampled = _sample(signal, t, name, gain, out)
            elif callable(signal):
                sampled = _sample(signal, t - delay, name, gain)
            else:
                sampled = gain * np.interp(t - delay, t, _sample(signal, t, name), left=0.0)
            if idx in written:
                u[idx] += sampled
            elif out is None:
                u[idx] = sampled
            written.add(idx)
    for idx in set(range(len(ss.inputs))) - written:
        u[idx] = 0.0
    return u


def simulate(
    system,
    t_s,
    inputs: Mapping[str, Callable | Sequence[float] | np.ndarray],
    *,
    outputs: str | Sequence[str] | None = None,
    q0=None,
    v0=None,
    speed_m_s: float | None = None,
    hold: str = "foh",
    keep_states: bool = False,
    method: str = "auto",
) -> TimeResponse:
    """Response of named outputs to named inputs, exact at the samples.

    Parameters
    ----------
    system : StateSpace or HalfCar
        The linear model.
    t_s : array_like
        Equally spaced time samples, s, starting anywhere.
    inputs : mapping
        Input name to a signal: a callable of time (s) or an array of samples.
        Composite ``road`` delays the rear tyre by wheelbase / ``speed_m_s``
        (a callable is evaluated at ``t - delay``, an array interpolated).
    outputs : str or sequence of str, optional
        Output names; all outputs by default.
    q0, v0 : array_like, optional
        Initial DOF displacements (m, rad) and velocities (m/s, rad/s); rest by default.
    hold : {"foh", "zoh"}
        Input between samples: linear (default) or constant.
    keep_states : bool
        Keep the state history in the result.
    method : {"auto", "modal", "dense"}
        ``modal`` runs one compiled first-order recursion per mode
        (:mod:`mixervib.linear.modal_time`); ``dense`` the full state recursion; ``auto``
        takes the modal path when the eigenvector basis is well conditioned.

    Returns
    -------
    TimeResponse
    """

    check_method(method)
    if hold not in ("zoh", "foh"):
        raise AnalysisInputError(f"hold = {hold!r}; accepted: zoh, foh")
    ss = _as_state_space(system)
    t, dt = _checked_grid(t_s)
    if not inputs:
        raise AnalysisInputError("inputs is empty; give at least one input signal")
    out_names = list(ss.outputs) if outputs is None else _names(outputs)
    rows = [ss.output_index(o) for o in out_names]
    u = assemble_inputs(ss, t, inputs, speed_m_s)
    x0 = _initial_state(ss, q0, v0, u)
    mf = choose_modal(ss.A, method)
    if mf is not None:

        y, xs = simulate_modal(mf, ss.B, ss.C[rows], u, dt, hold, x0, keep_states)
        x = None if xs is None else xs.T
        if np.any(ss.D[rows]):
            y += ss.D[rows] @ u
    else:
        x = _dense_states(ss, u, dt, hold, x0)
        y = ss.C[rows] @ x.T + ss.D[rows] @ u
    D_dot = ss.D_dot[rows]
    if np.any(D_dot):
        y += D_dot @ np.gradient(u, dt, axis=1)
    return TimeResponse(t, y, tuple(out_names), tuple(ss.output_units[r] for r in rows), u,
                        tuple(ss.inputs), x if keep_states else None)


def _checked_grid(t_s) -> tuple[np.ndarray, float]:
    """The samples as an array and their step, or one line: at least two, equally spaced,
    increasing."""
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise AnalysisInputError("t_s must be a 1-D array of at least two samples, s")
    t = np.ascontiguousarray(t)
    dt = float(t[1] - t[0])
    lo, hi, finite = kernels.grid_steps(t)  # one pass, nothing allocated
    if not finite:
        raise AnalysisInputError("t_s has non-finite samples; accepted: finite times, s")
    tol = 1e-9 * dt + 1e-12 * max(1.0, abs(t[-1]))
    if dt <= 0 or hi - dt > tol or dt - lo > tol:
        raise AnalysisInputError(
            f"t_s must be equally spaced and increasing; its steps go from {lo:.9g} to "
            f"{hi:.9g} s; accepted: every step within 1e-9 (relative) of the first, "
            f"{dt:.9g} s, and above 0")
    return t, dt


def _initial_state(ss, q0, v0, u) -> np.ndarray:
    """x0 = [q0, v0 - E u0, controller states at rest] (rest when q0, v0 are None)."""
    n_dof = ss.n_dof
    q0 = np.zeros(n_dof) if q0 is None else np.asarray(q0, dtype=float)
    v0 = np.zeros(n_dof) if v0 is None else np.asarray(v0, dtype=float)
    if q0.shape != (n_dof,) or v0.shape != (n_dof,):
        raise AnalysisInputError(f"q0 and v0 need {n_dof} values, one per DOF")
    x0 = np.zeros(ss.A.shape[0])
    x0[:n_dof] = q0
    x0[n_dof:2 * n_dof] = v0 - ss.B[:n_dof] @ u[:, 0]
    return x0


def _dense_states(ss, u, dt: float, hold: str, x0) -> np.ndarray:
    """The state history by the full discrete recursion (the path for a system without a
    trustworthy eigenvector basis)."""
    Phi, G0, G1 = discretise(ss.A, ss.B, dt, hold)
    forcing = u[:, :-1].T @ G0.T + u[:, 1:].T @ G1.T
    x = np.empty((u.shape[1], ss.A.shape[0]))
    x[0] = x0
    for k in range(u.shape[1] - 1):
        x[k + 1] = Phi @ x[k] + forcing[k]
    return x


def simulate_chunks(system, source: Callable[[int, int], Mapping], n_steps: int, dt_s: float,
                    output: str, *, chunk: int = 1_000_000, hold: str = "foh",
                    speed_m_s: float | None = None):
    """The output ``output`` over samples 0 .. ``n_steps``, ``chunk`` steps at a time, in
    the memory of one chunk: yields 1-D arrays whose concatenation equals one long run
    (feedthrough included; the system starts at rest).

    ``source(k0, k1)`` gives the inputs for samples k0 to k1 inclusive: name -> array, or
    a callable of time (s), which a delayed composite input (``road``) must be. The
    modal state is carried from chunk to chunk; the chunks overlap by the one sample the
    first-order hold needs.
    """

    ss = _as_state_space(system)
    if isinstance(n_steps, bool) or not isinstance(n_steps, int) or n_steps < 1:
        raise AnalysisInputError(f"n_steps = {n_steps!r}; accepted: a whole number >= 1")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 2:
        raise AnalysisInputError(f"chunk = {chunk!r}; accepted: a whole number >= 2")
    mf = modal_form(ss.A)
    if mf is None:
        raise AnalysisInputError("streaming needs a well-conditioned eigenvector basis")
    row = ss.output_index(output)
    eta = None
    k0 = 0
    while k0 < n_steps:
        k1 = min(k0 + chunk, n_steps)
        t = np.arange(k0, k1 + 1) * dt_s
        u = assemble_inputs(ss, t, source(k0, k1), speed_m_s, stream=True)
        y, eta = simulate_modal(mf, ss.B, ss.C[[row]], u, dt_s, hold, np.zeros(ss.A.shape[0]),
                                eta_start=eta, return_modal_state=True)
        y = y[0] + ss.D[row] @ u
        yield y if k0 == 0 else y[1:]  # the overlapping sample was the previous chunk's
        k0 = k1
