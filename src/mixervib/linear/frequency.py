"""Frequency response between named inputs and outputs, on any grid of rad/s."""

from __future__ import annotations

import warnings
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mixervib import threads
from mixervib.display import Result, esc, fmt
from mixervib.errors import AnalysisInputError, lookup
from mixervib.linear import kernels
from mixervib.linear.inputs import input_terms
from mixervib.linear.modal_time import check_method, choose_modal
from mixervib.linear.residues import Residues
from mixervib.linear.statespace import StateSpace
from mixervib.plotting.frequency import bode

KERNEL_RANGE = 1e150  # largest |K|, w |C|, w^2 |M| whose squares stay finite
PEAK_PROMINENCE = 1e-6  # relative: far above rounding (1e-12), far below any resonance
OMEGA_RANGE = (1.0e-6, 1.0e8)  # rad/s: a log grid's accepted span (1e-7 Hz to 16 MHz)
FRF_BLOCKS_PER_THREAD = 8  # a thread's frequencies at least (32 each): 0.1 ms of work


def log_grid(w_min: float, w_max: float, n: int) -> np.ndarray:
    """``n`` log-spaced angular frequencies from ``w_min`` to ``w_max``, rad/s, within
    :data:`OMEGA_RANGE`."""
    lo, hi = OMEGA_RANGE
    for name, v in (("w-min", w_min), ("w-max", w_max)):
        if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) \
                or not lo <= v <= hi:
            raise AnalysisInputError(f"{name} = {v!r} rad/s; accepted: {lo:g} to {hi:g} rad/s")
    if w_min >= w_max:
        raise AnalysisInputError(
            f"w-min = {w_min:g} rad/s is not below w-max = {w_max:g} rad/s; "
            "accepted: 0 < w-min < w-max"
        )
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 1_000_000:
        raise AnalysisInputError(f"n = {n!r}; accepted: a whole number from 2 to 1000000")
    return np.geomspace(w_min, w_max, n)


def _as_state_space(system) -> StateSpace:
    if isinstance(system, StateSpace):
        return system
    if hasattr(system, "state_space"):
        return system.state_space()
    raise TypeError(f"expected a StateSpace or a model with .state_space(), not {system!r}")


def _second_order_solve(so, inputs: list[str], outputs: list[str], w: np.ndarray):
    """H[output, input, frequency] from (K + s C + s^2 M) X = F0 + s F1 at each s = j w
    (rad/s), outputs Yq X + s Yv X + s^2 Ya X + Y0 + s Y1 (the compiled kernel); None
    where the matrices' scale is outside the kernel's range (its squares would overflow).
    """
    scales, matrices, plan, (start, row, order, coef) = _plan(so, inputs, outputs)
    w_max = float(np.max(w)) if w.size else 0.0
    if not max(scales[0], scales[1] * w_max, scales[2] * w_max ** 2) < KERNEL_RANGE:
        return None
    H = kernels.frf_result((len(outputs), len(inputs), w.size))  # every entry written
    bad = np.zeros(w.size, dtype=np.bool_)
    w = np.ascontiguousarray(w, dtype=float)

    claimed = np.zeros(1, dtype=np.int64)  # the blocks of 32 frequencies taken so far

    def share():  # each thread takes the next block left until none is
        kernels.second_order_frf(*matrices, plan, start, row, order, coef, w, H, bad, claimed)

    threads.run_shared(share, len(threads.spans(w.size, kernels.FRF_LANES,
                                                FRF_BLOCKS_PER_THREAD)))
    if bad.any():
        raise AnalysisInputError(
            f"omega = {float(w[np.argmax(bad)]):g} rad/s is a pole of the undamped "
            "system: the response is infinite there; accepted: a grid off the undamped poles")
    return H


_KEPT: dict = {}  # id(model) -> (weak reference to it, {key: what was made for it})
KEPT_PER_MODEL = 16  # selections kept per model (a sweep of single pairs, say)


def _kept(model, key, make):
    """``make()``, made once per model and key and kept while the model lives (a model's
    matrices and names are not changed in place: its state space caches its own derived
    data likewise); ``key`` must be hashable."""
    key_model = id(model)  # the model's arrays are not hashable
    entry = _KEPT.get(key_model)
    if entry is None or entry[0]() is not model:
        entry = _KEPT[key_model] = (weakref.ref(model, lambda _: _KEPT.pop(key_model, None)),
                                    {})
    per = entry[1]
    if key not in per:
        if len(per) >= KEPT_PER_MODEL:
            per.clear()
        per[key] = make()
    return per[key]


def _plan(so, inputs, outputs):
    """The kernel's arguments for these inputs and outputs of ``so``: the matrices' largest
    |K|, |C|, |M|, the matrices, the Givens plan and the output table (170-200 us to make,
    an eighth of the half-car's 2,000-frequency FRF)."""
    return _kept(so, ("plan", tuple(inputs), tuple(outputs)), lambda: _make_plan(
        so, [so.inputs.index(i) for i in inputs], [so.outputs.index(o) for o in outputs]))


@dataclass(frozen=True)
class _Selection:
    """Named inputs and outputs as the solves read them: each input's terms (index, gain,
    delay), the outputs' rows, the base inputs the terms use, their and the outputs'
    names and units, and whether the inputs are the base ones in order (``plain``)."""

    terms: list
    rows: list
    base: list
    base_names: list
    out_names: list
    plain: bool
    units_in: tuple
    units_out: tuple


def _selection(ss, in_names, out_names, speed_m_s):
    """The :class:`_Selection` of these names, kept per state space (the names' lookups
    took 0.1-0.2 ms of the 8x4's 2 ms FRF); an unhashable name is looked up, and refused,
    each time."""
    def make():
        terms = [input_terms(ss, i, speed_m_s) for i in in_names]
        rows = [ss.output_index(o) for o in out_names]
        base = sorted({idx for t in terms for idx, _, _ in t})
        plain = all(len(t) == 1 and t[0][1] == 1.0 and t[0][2] == 0.0 for t in terms) \
            and [t[0][0] for t in terms] == base
        return _Selection(terms, rows, base, [ss.inputs[i] for i in base],
                          [ss.outputs[r] for r in rows], plain,
                          tuple(ss.input_units[t[0][0]] for t in terms),
                          tuple(ss.output_units[r] for r in rows))

    try:
        key = ("selection", tuple(in_names), tuple(out_names), speed_m_s)
        hash(key)
    except TypeError:
        return make()
    return _kept(ss, key, make)


def _make_plan(so, ii, oo):
    """The DOFs in the order of least fill-in (:func:`kernels.givens_order`): the
    matrices' rows and columns and the right-hand sides' rows permuted, the output table
    reading each DOF's new row."""
    scales = tuple(float(np.abs(a).max()) if a.size else 0.0 for a in (so.K, so.C, so.M))
    F0, F1 = so.F0[:, ii], so.F1[:, ii]
    pattern, rhs = (so.K != 0) | (so.C != 0) | (so.M != 0), (F0 != 0) | (F1 != 0)
    p = kernels.givens_order(pattern, rhs)
    matrices = tuple(np.ascontiguousarray(a, dtype=float) for a in (
        so.K[np.ix_(p, p)], so.C[np.ix_(p, p)], so.M[np.ix_(p, p)], F0[p], F1[p]))
    plan = kernels.givens_plan(pattern[np.ix_(p, p)], rhs[p])
    start, row, order, coef = _output_table(so, ii, oo)
    n = len(so.dofs)
    new_row = np.concatenate([np.argsort(p), np.arange(n, n + len(ii))])  # DOF d -> row
    return scales, matrices, plan, (start, new_row[row], order, coef)


def _output_table(so, ii, oo):
    """The selected output maps' nonzeros as the kernel reads them, grouped by output
    (output o's are ``start[o]`` to ``start[o + 1]``): start, row of [X; I] (the DOFs,
    then the inputs' identity), power of s, coefficient."""
    n = len(so.dofs)
    parts = [(Y[oo], 0, order) for order, Y in enumerate((so.Yq, so.Yv, so.Ya))]
    parts += [(Y[np.ix_(oo, ii)], n, order) for order, Y in enumerate((so.Y0, so.Y1))]
    cols = [[], [], [], []]
    for Ysel, shift, order in parts:
        o, d = np.nonzero(Ysel)
        for c, v in zip(cols, (o, d + shift, np.full(o.size, order), Ysel[o, d]),
                        strict=True):
            c.append(v)
    out, row, order, coef = (np.concatenate(c) for c in cols)
    by = np.argsort(out, kind="stable")
    start = np.searchsorted(out[by], np.arange(len(oo) + 1))
    return (start.astype(np.int64), row[by].astype(np.int64), order[by].astype(np.int64),
            coef[by].astype(float))


def _names(x) -> list[str]:
    return [x] if isinstance(x, str) else list(x)


@dataclass(frozen=True, eq=False, repr=False)
class FrequencyResponse(Result):
    """Complex frequency response ``H[output, input, frequency]`` with names and units.

    Attributes
    ----------
    omega_rad_s : ndarray
        Angular frequencies, rad/s.
    H : ndarray of complex, shape (n_outputs, n_inputs, n_frequencies)
        Output amplitude per unit input amplitude (units ``output_unit / input_unit``).
    """

    omega_rad_s: np.ndarray
    H: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]

    @property
    def f_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2 * np.pi)

    def __call__(self, output: str | None = None, input: str | None = None) -> np.ndarray:
        """The complex response of one output to one input (the only pair by default)."""
        o = lookup("output", output, self.outputs) if output else 0
        i = lookup("input", input, self.inputs) if input else 0
        return self.H[o, i]

    def headline(self) -> str:
        w = self.omega_rad_s
        pairs = (f"{self.inputs[0]} -> {self.outputs[0]}" if self.H.shape[:2] == (1, 1)
                 else f"{len(self.inputs)} inputs -> {len(self.outputs)} outputs")
        return f"{pairs}, {w.size} frequencies from {w[0]:.4g} to {w[-1]:.4g} rad/s"

    def summary(self) -> str:
        lines = [self.headline()]
        for o in self.outputs:
            for i in self.inputs:
                pk = self.peaks(o, i)
                lines.append(f"  {i} -> {o}: peaks at " + (", ".join(
                    f"{p['omega_rad_s']:.5g} rad/s (|H| {p['mag']:.4g})" for p in pk)
                    or "none on this grid"))
        return "\n".join(lines)

    def html_table(self):
        rows = [[esc(i), esc(o), fmt(p["omega_rad_s"], 6), fmt(p["f_hz"], 5), fmt(p["mag"], 5)]
                for o in self.outputs for i in self.inputs for p in self.peaks(o, i)]
        return ["input", "output", "peak (rad/s)", "f (Hz)", "|H|"], rows

    def mag(self, output=None, input=None) -> np.ndarray:
        return np.abs(self(output, input))

    def db(self, output=None, input=None) -> np.ndarray:
        """Magnitude in dB, 20 log10 |H|."""
        with np.errstate(divide="ignore"):
            return 20 * np.log10(self.mag(output, input))

    def phase_deg(self, output=None, input=None) -> np.ndarray:
        """Phase in degrees, unwrapped along the frequency axis."""
        return np.degrees(np.unwrap(np.angle(self(output, input))))

    def peaks(self, output=None, input=None, prominence: float = PEAK_PROMINENCE
              ) -> list[dict]:
        """Local maxima of |H| on the grid that stand out: ``[{"omega_rad_s", "f_hz",
        "mag"}]``.

        A maximum counts when it rises above the higher of the lowest points on either
        side before a higher value by more than ``prominence`` times its height: the
        rounding ripples of a flat response (1e-12 relative) are not resonances.
        """
        from scipy.signal import peak_prominences

        m = self.mag(output, input)
        idx = np.array([k for k in range(1, len(m) - 1)
                        if m[k] > m[k - 1] and m[k] >= m[k + 1]], dtype=int)
        if idx.size:
            with warnings.catch_warnings():  # a flat top has prominence 0: dropped below
                warnings.simplefilter("ignore")
                prom = peak_prominences(m, idx)[0]
            idx = idx[prom > prominence * m[idx]]
        return [{"omega_rad_s": float(self.omega_rad_s[k]), "f_hz": float(self.f_hz[k]),
                 "mag": float(m[k])} for k in idx]

    def to_dict(self) -> dict:
        """JSON-ready: for one pair the flat contract keys, else one entry per pair."""
        if len(self.inputs) == 1 and len(self.outputs) == 1:
            return {
                "input": self.inputs[0], "output": self.outputs[0],
                "unit": f"{self.output_units[0]}/{self.input_units[0]}",
                "omega_rad_s": self.omega_rad_s.tolist(),
                "mag": self.mag().tolist(), "phase_deg": self.phase_deg().tolist(),
            }
        return {
            "omega_rad_s": self.omega_rad_s.tolist(),
            "pairs": [{"input": i, "output": o, "mag": self.mag(o, i).tolist(),
                       "phase_deg": self.phase_deg(o, i).tolist()}
                      for o in self.outputs for i in self.inputs],
        }

    def plot(self, ax=None, **kwargs):
        """Bode plot (magnitude in dB and phase); see :func:`mixervib.plotting.bode`."""

        return bode(self, axes=ax, **kwargs)


def frequency_response(
    system,
    inputs: str | Sequence[str],
    outputs: str | Sequence[str],
    omega_rad_s,
    *,
    speed_m_s: float | None = None,
    method: str = "auto",
) -> FrequencyResponse:
    """Frequency response of named outputs to named inputs.

    Parameters
    ----------
    system : StateSpace or HalfCar
        The linear model.
    inputs, outputs : str or sequence of str
        Signal names. Inputs may be composite: ``road`` (rear delayed by
        wheelbase / ``speed_m_s``) or ``road_heave`` (both tyres in phase).
    omega_rad_s : array_like
        Angular frequencies, rad/s, > 0.
    speed_m_s : float, optional
        Vehicle speed, m/s; needed by the input ``road``.
    method : {"auto", "modal", "dense"}
        ``auto``: for a mechanical model (``HalfCar.state_space()`` or a selection of it)
        with numba installed, the compiled second-order solve (K + jw C - w^2 M) X = F,
        Givens QR at each frequency (32 frequencies in lockstep), outputs formed from
        X, s X and s^2 X, backward stable like the dense solve and 60-120x faster than
        python-control on 2,000 frequencies (docs/performance.md); otherwise modal when
        the eigenvector basis is well conditioned.
        ``modal``: residue form C V diag(1 / (jw - lambda)) V^-1 B, one eigen-decomposition
        for the whole grid, redone by the solve at frequencies where its rounding bound
        exceeds 1e-9 of the response; ``dense``: one first-order linear solve per
        frequency.

    Returns
    -------
    FrequencyResponse
        ``H(jw) = C (jw I - A)^-1 B + D + jw D_dot`` per pair.

    Examples
    --------
    At low frequency the seat follows the ground (transmissibility 1):

    >>> import mixervib as mv
    >>> fr = mv.frequency_response(mv.HalfCar("typical"), "road_heave", "seat_disp", [0.01])
    >>> round(float(fr.mag()[0]), 4)
    1.0
    """
    ss = _as_state_space(system)
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    # min and max are NaN where any value is: one pass each, a fifth of the time of
    # isfinite and a comparison (which each make an array)
    if w.ndim != 1 or w.size == 0 or not (w.min() >= 0.0 and w.max() < np.inf):
        raise AnalysisInputError("omega_rad_s must be a non-empty 1-D array of finite "
                                 "values >= 0 rad/s")
    in_names, out_names = _names(inputs), _names(outputs)
    sel = _selection(ss, in_names, out_names, speed_m_s)
    rows, base = sel.rows, sel.base

    s = 1j * w
    so = ss.mechanical_model if check_method(method) == "auto" else None
    Hb = None if so is None else _second_order_solve(so, sel.base_names, sel.out_names, w)
    if Hb is not None:
        return _frequency_response(w, s, Hb, sel, in_names, out_names)
    n = ss.A.shape[0]
    mf = choose_modal(ss.A, method)
    if mf is not None:  # the residue form, guarded (Residues redoes the lost frequencies)
        res = Residues.of(ss.A, ss.B[:, base], ss.C[rows], np.zeros((len(rows), len(base))),
                          ev=mf.ev, V=mf.V, Vinv=mf.Vinv)
        Hb = res.response(w)
    else:
        lhs = s[:, None, None] * np.eye(n) - ss.A
        X = np.linalg.solve(lhs, np.broadcast_to(ss.B[:, base], (w.size, n, len(base))))
        Hb = np.einsum("on,wnb->obw", ss.C[rows], X)
    Hb += (ss.D[np.ix_(rows, base)][:, :, None]
           + ss.D_dot[np.ix_(rows, base)][:, :, None] * s)
    return _frequency_response(w, s, Hb, sel, in_names, out_names)


def _frequency_response(w, s, Hb, sel, in_names, out_names):
    """Combine the base inputs' responses ``Hb`` into the named (composite) inputs."""
    if sel.plain:
        H = Hb  # plain inputs, in order: nothing to combine
    else:
        H = np.zeros((len(sel.rows), len(in_names), w.size), dtype=complex)
        for k, t in enumerate(sel.terms):
            for idx, gain, delay in t:
                H[:, k] += gain * Hb[:, sel.base.index(idx)] * np.exp(-s * delay)
    return FrequencyResponse(w, H, tuple(in_names), tuple(out_names), sel.units_in,
                             sel.units_out)
