"""Model updating: named parameters of a vehicle (or the half-car) fitted to measurements.

The data (a CSV, :func:`read_fit_data`) are either

- an **FRF** or a **transmissibility**: ``f_hz`` and the measured ``mag`` (with
  ``phase_deg`` for magnitude and phase) or ``re`` and ``im``, optionally ``coherence``
  (0 to 1, the weight of each line); the model's is the response of ``output`` to
  ``input`` (divided by that of ``reference``, for a transmissibility between two outputs);
- **modes**: one row a mode, ``f_hz`` and optionally ``zeta``, and optionally one column a
  DOF (``seat``, ``body_bounce``, ...) holding the measured shape.

The free parameters are fitted in log coordinates (so each stays positive and is scaled
by itself) within a factor of 100 either side of its start, by scipy's bounded
trust-region least squares. The residuals: for an FRF the complex logarithm of the ratio
model / measured (its real part the log-magnitude error, its imaginary part the phase
error, rad), times sqrt(coherence); for modes ln(f_model / f_measured) / 0.005 per paired
mode and (zeta_model - zeta_measured) / (0.1 max(zeta_measured, 0.01)): each over the
uncertainty a modal test typically has (0.5 % on a frequency, 10 % on a damping ratio),
the pairs found by the mass-weighted MAC where shapes are given, else by frequency.

From the Jacobian J (residuals over log parameters) at the solution: the covariance of
the log parameters s^2 (J^T J)^-1 with s^2 the residual variance (sum r^2 / (m - n)), each
parameter's 95 % interval exp(ln p +- 1.96 sigma), and the rank of J: a singular value
below 1e-6 of the largest is a direction the data cannot see, reported with the
parameters that make it up.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mixervib.display import Result
from mixervib.errors import AnalysisInputError, ImplausibleParameterWarning, suggest
from mixervib.files import check_input_file
from mixervib.linear.frequency import frequency_response
from mixervib.linear.modal import best_pairs, mac, modes, weighted_mac
from mixervib.plotting import panels

BOUND_FACTOR = 100.0
SIGMA_F = 0.005
"""The relative uncertainty a measured natural frequency is weighted by (modal tests give
frequencies to about 0.5 %)."""
SIGMA_ZETA = 0.1
"""The relative uncertainty of a measured damping ratio (about 10 %, on at least 0.01)."""
RANK_TOL = 1e-6
NON_FINITE = 1e6
"""The residual a trial truck gets where its response is zero or not finite."""
Z95 = 1.959963984540054


@dataclass(frozen=True, eq=False)
class FitData:
    """Measured data: an FRF (``H`` complex or ``mag``) or modes (``zeta``, ``shapes``)."""

    kind: str  # "frf" or "modes"
    f_hz: np.ndarray
    H: np.ndarray | None = None
    has_phase: bool = False
    weight: np.ndarray | None = None
    zeta: np.ndarray | None = None
    shapes: np.ndarray | None = None  # (dofs, modes)
    shape_dofs: tuple = ()
    source: str = ""


def read_fit_data(path) -> FitData:
    """The measured data in a CSV (see the module's text); one line for a bad file."""
    p = check_input_file(path, "--data", suffixes=(".csv",))
    with open(p, encoding="utf-8-sig", errors="replace") as fh:
        header = fh.readline()
    names = [h.strip() for h in header.split(",")] if header.strip() else []
    if "f_hz" not in names:
        raise AnalysisInputError(f"--data {p.name}: no column f_hz{suggest('f_hz', names)}; "
                                 "accepted: f_hz with mag (phase_deg), re and im, or zeta "
                                 "and mode shapes")
    try:
        data = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2, encoding="utf-8-sig")
    except ValueError as exc:
        raise AnalysisInputError(f"--data {p.name}: not a table of numbers ({exc})") from None
    if data.shape[1] != len(names) or data.shape[0] < 1 or not np.all(np.isfinite(data)):
        raise AnalysisInputError(f"--data {p.name}: {data.shape[0]} rows of {data.shape[1]} "
                                 f"numbers under {len(names)} names; accepted: finite "
                                 "numbers, one a column")
    col = dict(zip(names, data.T, strict=True))
    f = col.pop("f_hz")
    if np.any(f <= 0):
        raise AnalysisInputError(f"--data {p.name}: f_hz must be above 0")
    if "mag" in col or "re" in col:
        return _frf_data(col, f, p.name)
    zeta = col.pop("zeta", None)
    dofs = tuple(col)
    shapes = np.array([col[d] for d in dofs]) if dofs else None
    return FitData("modes", f, zeta=zeta, shapes=shapes, shape_dofs=dofs, source=p.name)


def _frf_data(col: dict, f: np.ndarray, name: str) -> FitData:
    if "mag" in col:
        mag = col.pop("mag")
        phase = col.pop("phase_deg", None)
        H = mag * np.exp(1j * np.radians(phase)) if phase is not None else mag.astype(complex)
        has_phase = phase is not None
    else:
        if "im" not in col:
            raise AnalysisInputError(f"--data {name}: re without im; accepted: both")
        H, has_phase = col.pop("re") + 1j * col.pop("im"), True
    coh = col.pop("coherence", np.ones_like(f))
    if np.any(np.abs(H) <= 0) or np.any((coh < 0) | (coh > 1)):
        raise AnalysisInputError(f"--data {name}: a magnitude of zero or a coherence outside "
                                 "0 to 1; accepted: magnitudes above 0, coherence 0 to 1")
    if col:
        raise AnalysisInputError(f"--data {name}: unknown columns {sorted(col)}; accepted: "
                                 "f_hz, mag, phase_deg, re, im, coherence")
    return FitData("frf", f, H=H, has_phase=has_phase, weight=np.sqrt(coh), source=name)


def values_of(car) -> dict[str, float]:
    """The numbers that can be set free, by name (a vehicle's dotted, the half-car's):
    the vehicle protocol's ``parameters()``, less those derived from others (None)."""
    return {k: float(v) for k, v in car.parameters().items()
            if isinstance(v, int | float) and not isinstance(v, bool)}


def with_values(car, changes: dict):
    """``car`` with ``changes`` (implausible intermediate trucks allowed while fitting)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        return car.with_values(changes)


def _frf_residuals(car, data: FitData, signals) -> np.ndarray:
    inp, out, ref = signals
    outs = [out] if ref is None else [out, ref]
    H = frequency_response(car.state_space(), [inp], outs, 2 * np.pi * data.f_hz).H[:, 0]
    model = H[0] if ref is None else H[0] / H[1]
    ratio = np.log(model / data.H) if data.has_phase else np.log(np.abs(model / data.H))
    r = data.weight * ratio
    return np.concatenate([r.real, r.imag]) if data.has_phase else r


def pair_modes(result, data: FitData, M: np.ndarray | None = None):
    """(measured index, model index, MAC or None) for each measured mode: by the
    mass-weighted MAC where shapes are measured (unweighted without ``M``), else by
    frequency."""
    f_model = result.omega_rad_s / (2 * np.pi)
    if data.shapes is not None:
        unknown = [d for d in data.shape_dofs if d not in result.dofs]
        if unknown:
            raise AnalysisInputError(f"--data {data.source}: column {unknown[0]!r} is not a "
                                     f"DOF{suggest(unknown[0], result.dofs)}; accepted: f_hz, "
                                     f"zeta and DOFs ({', '.join(result.dofs)})")
        rows = [result.dofs.index(d) for d in data.shape_dofs]
        score = (mac(data.shapes, result.shapes[rows]) if M is None
                 else weighted_mac(data.shapes, result.shapes[rows], M[np.ix_(rows, rows)]))
    else:
        score = -np.abs(np.log(data.f_hz[:, None] / np.maximum(f_model[None, :], 1e-12)))
    meas, model = best_pairs(score)
    return [(int(i), int(j), float(score[i, j]) if data.shapes is not None else None)
            for i, j in sorted(zip(meas, model, strict=True))]


def _modal_residuals(car, data: FitData) -> np.ndarray:
    r = modes(car)
    out = []
    for i, j, _ in pair_modes(r, data, car.model.M):
        out.append(math.log(r.omega_rad_s[j] / (2 * np.pi) / data.f_hz[i]) / SIGMA_F)
        if data.zeta is not None:
            out.append((r.zeta[j] - data.zeta[i]) / (SIGMA_ZETA * max(data.zeta[i], 0.01)))
    return np.array(out)


def residuals(car, data: FitData, signals=None) -> np.ndarray:
    """The weighted residuals of ``car`` against ``data`` (see the module's text)."""
    if data.kind == "frf":
        return _frf_residuals(car, data, signals)
    return _modal_residuals(car, data)


@dataclass(frozen=True, eq=False, repr=False)
class FitResult(Result):
    """The fitted parameters, their 95 % intervals, the residual and what is identifiable."""

    names: tuple
    start: np.ndarray
    fitted: np.ndarray
    low: np.ndarray
    high: np.ndarray
    sigma_log: np.ndarray
    residual_rms: float
    start_residual_rms: float
    n_data: int
    rank: int
    unidentified: list  # [[names in a direction the data cannot see], ...]
    singular_values: np.ndarray
    pairs: list  # modes: [{measured_f_hz, model_f_hz, mac, ...}]
    car: object
    data: FitData
    signals: tuple | None
    message: str

    def headline(self) -> str:
        return (f"{len(self.names)} parameters fitted to {self.data.source} ({self.n_data} "
                f"residuals): r.m.s. residual {self.start_residual_rms:.3g} -> "
                f"{self.residual_rms:.3g}, rank {self.rank} of {len(self.names)}")

    def summary(self) -> str:
        lines = [self.headline()]
        for k, n in enumerate(self.names):
            lines.append(f"  {n:<36} {self.start[k]:>12.5g} -> {self.fitted[k]:>12.5g}  "
                         f"95 % [{self.low[k]:.5g}, {self.high[k]:.5g}]")
        for group in self.unidentified:
            lines.append(f"  not identifiable from these data: {' with '.join(group)} "
                         "(only a combination of them is seen)")
        for pr in self.pairs:
            mac_text = "" if pr["mac"] is None else f", MAC {pr['mac']:.3f}"
            lines.append(f"  mode {pr['measured']}: measured {pr['measured_f_hz']:.4g} Hz, "
                         f"fitted {pr['model_f_hz']:.4g} Hz{mac_text}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"source": self.data.source, "kind": self.data.kind,
                "parameters": {n: {"start": float(self.start[k]), "fitted": float(self.fitted[k]),
                                   "ci95_low": _finite(self.low[k], 0.0),
                                   "ci95_high": _finite(self.high[k]),
                                   "sigma_log": _finite(self.sigma_log[k]),
                                   "identifiable": bool(np.isfinite(self.sigma_log[k]))}
                               for k, n in enumerate(self.names)},
                "residual_rms": self.residual_rms, "start_residual_rms": self.start_residual_rms,
                "n_residuals": self.n_data, "jacobian_rank": self.rank,
                "singular_values": self.singular_values.tolist(),
                "not_identifiable": self.unidentified, "pairs": self.pairs,
                "message": self.message}

    def plot(self, ax=None):
        """Measured against start and fitted: the FRF's magnitude, or the modes' frequencies."""
        fig, axes = panels(ax, 1, 1, (7, 4))
        ax = axes[0]
        if self.data.kind == "frf":
            ax.loglog(self.data.f_hz, np.abs(self.data.H), "k.", ms=3, label="measured")
            for car, label in ((with_values(self.car, dict(zip(self.names, self.start,
                                                                strict=True))), "start"),
                               (self.car, "fitted")):
                inp, out, ref = self.signals
                outs = [out] if ref is None else [out, ref]
                H = frequency_response(car.state_space(), [inp], outs,
                                       2 * np.pi * self.data.f_hz).H[:, 0]
                ax.loglog(self.data.f_hz, np.abs(H[0] if ref is None else H[0] / H[1]),
                          label=label)
            ax.set(xlabel="frequency (Hz)", ylabel="|H|")
        else:
            k = np.arange(len(self.pairs))
            ax.bar(k - 0.2, [p["measured_f_hz"] for p in self.pairs], 0.4, label="measured")
            ax.bar(k + 0.2, [p["model_f_hz"] for p in self.pairs], 0.4, label="fitted")
            ax.set(xlabel="measured mode", ylabel="frequency (Hz)")
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(self.headline(), fontsize=8)
        fig.tight_layout()
        return fig


def _finite(x: float, unseen: float | None = None) -> float | None:
    """``x``, or ``unseen`` for an interval the data do not bound (JSON has no infinity)."""
    return float(x) if np.isfinite(x) and (unseen is None or x != unseen) else None


def _identifiability(J: np.ndarray, names) -> tuple[int, list, np.ndarray]:
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    tol = RANK_TOL * (s[0] if s.size else 0.0)
    rank = int(np.sum(s > tol))
    groups = [[names[k] for k in np.flatnonzero(np.abs(vt[i]) > 0.3)]
              for i in range(rank, len(names))]
    return rank, groups, s


def fit(car, data: FitData, free, *, signals=None) -> FitResult:
    """Fit the parameters ``free`` (names) of ``car`` to ``data``; ``signals`` = (input,
    output, reference or None) for an FRF."""
    from scipy.optimize import least_squares

    values = values_of(car)
    names = tuple(free)
    for n in names:
        if n not in values:
            raise AnalysisInputError(f"--set-free {n!r} is not a parameter{suggest(n, values)}")
        if not values[n] > 0:
            raise AnalysisInputError(f"--set-free {n} = {values[n]:g}; accepted: a parameter "
                                     "above 0 (it is fitted in log coordinates)")
    if data.kind == "frf" and signals is None:
        raise AnalysisInputError("an FRF needs --input and --output (and --reference for a "
                                 "transmissibility between two outputs)")
    x0 = np.log([values[n] for n in names])

    def fun(x):
        r = residuals(with_values(car, dict(zip(names, np.exp(x), strict=True))), data,
                      signals)
        return np.where(np.isfinite(r), r, NON_FINITE)  # a trial truck beyond the model

    with np.errstate(divide="ignore", invalid="ignore"):
        r0 = residuals(car, data, signals)
    if not np.all(np.isfinite(r0)):
        raise AnalysisInputError("the model's response is zero or not finite at some of the "
                                 "data's frequencies (a reference output that does not move, "
                                 "or an input that does not reach the output); accepted: an "
                                 "input, output and reference the model connects")
    if r0.size < len(names):
        raise AnalysisInputError(f"{r0.size} residuals for {len(names)} free parameters; "
                                 "accepted: at least as many data as parameters")
    lim = math.log(BOUND_FACTOR)
    sol = least_squares(fun, x0, bounds=(x0 - lim, x0 + lim), method="trf",
                        x_scale="jac", jac="3-point", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    rank, groups, s = _identifiability(sol.jac, names)
    dof = max(1, r0.size - len(names))
    s2 = float(sol.fun @ sol.fun) / dof
    cov = s2 * np.linalg.pinv(sol.jac.T @ sol.jac)
    sigma = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    sigma[[names.index(n) for g in groups for n in g]] = np.inf
    fitted_car = with_values(car, dict(zip(names, np.exp(sol.x), strict=True)))
    pairs = []
    if data.kind == "modes":
        r = modes(fitted_car)
        pairs = [{"measured": i + 1, "measured_f_hz": float(data.f_hz[i]),
                  "model_f_hz": float(r.omega_rad_s[j] / (2 * np.pi)),
                  "model_zeta": float(r.zeta[j]), "mac": m}
                 for i, j, m in pair_modes(r, data, fitted_car.model.M)]
    with np.errstate(over="ignore"):
        low, high = np.exp(sol.x - Z95 * sigma), np.exp(sol.x + Z95 * sigma)
    return FitResult(names, np.exp(x0), np.exp(sol.x), low, high, sigma,
                     float(np.sqrt(np.mean(sol.fun**2))), float(np.sqrt(np.mean(r0**2))),
                     int(r0.size), rank, groups, s, pairs, fitted_car, data, signals,
                     str(sol.message))


def write_fitted(result: FitResult, path) -> Path:
    """The fitted truck as a file: a vehicle TOML, or the half-car's parameter TOML."""
    from mixervib.files import write_text

    car = result.car
    note = f"fitted by mixervib fit to {result.data.source}: {', '.join(result.names)}"
    if hasattr(car, "spec"):
        from mixervib.vehicles.writer import to_toml

        return write_text(path, to_toml(car.spec, note))
    from mixervib.params.io import to_toml

    return write_text(path, to_toml(car.params, "fitted", note))
