"""Does IFF stay stable and useful when the truck changes? Load cases and Monte Carlo."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from mixervib.control.iff import IFFController, closed_loop, iff_controller
from mixervib.control.performance import (
    WINDOW,
    iff_performance,
    leg_dof,
    peak_in_window,
    seat_window,
    stability,
)
from mixervib.control.stability import stable_stack
from mixervib.display import Result
from mixervib.errors import AnalysisInputError, ImplausibleParameterWarning
from mixervib.linear.batch import batched_mode_energy, stacked_matrices, state_matrices
from mixervib.linear.feedback import feedback_matrices
from mixervib.linear.inputs import input_terms
from mixervib.linear.peaks import GOLDEN_STEPS, window_peak
from mixervib.linear.residues import Residues, decomposed
from mixervib.params.schema import HalfCarParams
from mixervib.plotting import panels
from mixervib.vehicles.halfcar import VARIED as HALF_CAR_VARIED
from mixervib.vehicles.halfcar import HalfCar

VARIED = HALF_CAR_VARIED
"""Every mass, inertia, stiffness and damping of the half-car (lengths are kept); a
vehicle file's are :meth:`~mixervib.vehicles.vehicle.Vehicle.varied`."""


def seat_mode_damping(A: np.ndarray, car: HalfCar) -> float:
    """Damping ratio of the closed-loop pole whose shape is most in the seat.

    1.0 when that pole is real (the seat mode is critically damped or more).
    """
    ev, vec = np.linalg.eig(A)
    m = np.diag(car.model.M)
    return float(seat_mode_damping_stack(ev[None], vec[None], m[None],
                                         car.dofs.index("seat"))[0])


def seat_mode_damping_stack(ev: np.ndarray, V: np.ndarray, m_diag: np.ndarray,
                            seat: int) -> np.ndarray:
    """:func:`seat_mode_damping` for a stack of closed loops, from their poles ``ev``
    (nv, n) and eigenvectors ``V`` (nv, n, n), the first rows the DOFs' positions, whose
    masses are ``m_diag`` (nv, n_dofs); ``seat`` is the seat DOF's index."""
    n = m_diag.shape[-1]
    q = np.abs(V[:, :n]) ** 2 * m_diag[:, :, None]
    share = q[:, seat] / np.maximum(q.sum(axis=1), 1e-300)
    share[np.abs(ev) < 1e-6] = -1.0  # never the integrator's pole at the origin
    lam = ev[np.arange(ev.shape[0]), np.argmax(share, axis=1)]
    return np.where(np.abs(lam.imag) < 1e-9 * np.abs(lam), 1.0, -lam.real / np.abs(lam))


def _one(car: HalfCar, controller: IFFController) -> tuple[bool, float, float]:
    """One truck, one system at a time: the reference of :func:`_stack` (tested)."""
    ss = car.state_space()
    cl = closed_loop(ss, controller)
    stable = stability(cl.A, cl.B)["stable"]
    if not stable:
        return False, float("nan"), float("nan")
    _, _, lo, hi = seat_window(car, controller.leg)
    reduction = 20 * np.log10(peak_in_window(ss, lo, hi, PEAK_POINTS)[0]
                              / peak_in_window(cl, lo, hi, PEAK_POINTS)[0])
    return True, seat_mode_damping(cl.A, car), float(reduction)


PEAK_POINTS = 201
"""The peak search's grid over each truck's window (then golden section)."""


def _stack(car, controller: IFFController, values: dict, n: int):
    """(stable, seat-mode damping, peak reduction in dB) of ``n`` variants of ``car`` at
    once (``values``: parameter name -> n values): the stacked assembly, one stacked
    eigen-decomposition of the closed loops, the stacked rounding-bound stability test
    (:func:`~mixervib.control.stability.stable_stack`) and the engine's one peak search
    over each truck's window; the same numbers as :func:`_one` truck by truck (tested)."""
    model, ss = car.model, car.state_space()
    terms = input_terms(ss, "road_heave")
    roads = [i for i, _, _ in terms]
    weights = [g for _, g, _ in terms]
    rows = [model.outputs.index("seat_disp"), model.outputs.index(controller.sensor_output)]
    mats = stacked_matrices(car, values, n)
    A, B, C, D = state_matrices(mats, list(range(len(model.inputs))), np.array(rows))
    loop = feedback_matrices(A, B, C, D, ss.input_index(controller.actuator_input), 1,
                             iff_controller(np.full(n, controller.gain), controller.leak_rad_s))
    ev, V, Vinv = decomposed(loop[0])  # one decomposition for the verdict and the responses
    stable = stable_stack(loop[0], loop[1], ev, V, Vinv)
    active = Residues.of(loop[0], loop[1][:, :, roads], loop[2][:, :1],
                         loop[3][:, :1][:, :, roads], ev=ev, V=V, Vinv=Vinv)
    zeta, red = np.full(n, np.nan), np.full(n, np.nan)
    if stable.any():
        omega, energy = batched_mode_energy(mats["M"][stable], mats["K"][stable])
        dof = car.dofs.index(leg_dof(car, controller.leg))
        w = omega[np.arange(omega.shape[0]), np.argmax(energy[:, dof, :], axis=1)]
        passive = Residues.of(A[stable], B[stable][:, :, roads], C[stable][:, :1],
                              D[stable][:, :1][:, :, roads])
        peaks = [window_peak(r, 0, weights, WINDOW[0] * w, WINDOW[1] * w, PEAK_POINTS,
                             GOLDEN_STEPS)[0] for r in (passive, active.subset(stable))]
        red[stable] = 20 * np.log10(peaks[0] / peaks[1])
        zeta[stable] = seat_mode_damping_stack(ev[stable], V[stable],
                                               np.einsum("vii->vi", mats["M"][stable]),
                                               car.dofs.index("seat"))
    return stable, zeta, red


def _spread(x: np.ndarray) -> dict:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"min": None, "p05": None, "median": None, "p95": None, "max": None}
    q = np.percentile(x, [0, 5, 50, 95, 100])
    return dict(zip(("min", "p05", "median", "p95", "max"), map(float, q), strict=True))


@dataclass(frozen=True, eq=False, repr=False)
class RobustnessResult(Result):
    """IFF over the load cases and over random variations of the truck.

    Attributes
    ----------
    load_cases : list of dict
        Per load case: concrete mass, stability, closed-loop seat-mode damping, peak
        reduction (dB), settling times passive and active (s).
    n, spread, seed : int, float, int
        Monte Carlo size, relative half-width of the uniform variation, seed.
    stable : ndarray of bool; zeta_mode1, reduction_db : ndarray
        Per random variant (NaN where unstable).
    """

    controller: IFFController
    load_cases: list
    n: int
    spread: float
    seed: int
    stable: np.ndarray
    zeta_mode1: np.ndarray
    reduction_db: np.ndarray
    varied: tuple = VARIED

    @property
    def fraction_stable(self) -> float:
        return float(np.mean(self.stable))

    def to_dict(self) -> dict:
        return {
            "gain": self.controller.gain, "sensor": self.controller.sensor,
            "leak_rad_s": self.controller.leak_rad_s, "load_cases": self.load_cases,
            "monte_carlo": {"n": self.n, "spread": self.spread, "seed": self.seed,
                            "varied": list(self.varied),
                            "fraction_stable": self.fraction_stable,
                            "zeta_mode1": _spread(self.zeta_mode1),
                            "peak_reduction_db": _spread(self.reduction_db)},
        }

    def headline(self) -> str:
        return (f"{self.controller.describe()} over {len(self.load_cases)} load cases and "
                f"{self.n} trucks: {100 * self.fraction_stable:.1f} % stable")

    def summary(self) -> str:
        d = self.to_dict()["monte_carlo"]
        lines = [self.headline()]
        for c in self.load_cases:
            red = c["peak_reduction_db"]
            lines.append(f"  {c['load_case']:<6} {c['concrete_kg']:8.0f} kg: "
                         f"{'stable' if c['stable'] else 'UNSTABLE'}, peak reduction "
                         f"{'—' if red is None else f'{red:.3g} dB'}")
        z, r = d["zeta_mode1"], d["peak_reduction_db"]
        if z["median"] is not None:
            lines.append(f"  trucks: seat-mode damping {z['p05']:.3g} to {z['p95']:.3g} "
                         f"(5-95 %), peak reduction {r['p05']:.3g} to {r['p95']:.3g} dB")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Histograms of the trucks' seat-mode damping and peak reduction."""

        fig, (a1, a2) = panels(ax, 1, 2, (11, 3.8))
        ok = self.stable
        a1.hist(self.zeta_mode1[ok], bins=40, color="C0")
        a1.set_xlabel("closed-loop damping ratio of the seat's mode")
        if a2 is not None:
            a2.hist(self.reduction_db[ok], bins=40, color="C1")
            a2.set_xlabel("peak reduction at the seat's mode (dB)")
        for ax in (a1, a2):
            if ax is None:
                continue
            ax.set_ylabel("variants")
            ax.grid(True, alpha=0.3)
        fig.suptitle(f"{self.n} trucks, every mass, stiffness and damping x U(1 -+ "
                     f"{self.spread:g}); {100 * self.fraction_stable:.1f} % stable", fontsize=10)
        fig.tight_layout()
        return fig


def random_variants(params: HalfCarParams, n: int, spread: float, seed: int):
    """``n`` trucks with every mass, stiffness and damping scaled by U(1 - spread, 1 + spread)
    (the draws of :func:`variant_values`), one parameter set at a time."""
    values = _halfcar_values(params, n, spread, seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        for k in range(n):
            yield replace(params, **{name: float(v[k]) for name, v in values.items()})


def robustness(car: HalfCar, controller: IFFController, *, n: int = 1000, spread: float = 0.3,
               seed: int = 0, progress: Callable[[int, int], None] | None = None
               ) -> RobustnessResult:
    """IFF over the load cases (empty, half, full) and ``n`` random trucks."""
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 1_000_000:
        raise AnalysisInputError(f"n = {n!r}; accepted: a whole number from 1 to 1000000")
    if not (isinstance(spread, int | float) and 0 <= spread < 1):
        raise AnalysisInputError(f"spread = {spread!r}; accepted: 0 <= spread < 1")
    cases = []
    for name, mass in car.load_cases().items():
        truck = car.at_load_case(name)
        perf = iff_performance(truck, controller)
        cl = closed_loop(truck.state_space(), controller)
        cases.append({
            "load_case": name, "concrete_kg": mass, "stable": perf.stable,
            "mode1_rad_s": perf.mode1_rad_s,
            "zeta_mode1": seat_mode_damping(cl.A, truck) if perf.stable else None,
            "peak_reduction_db": perf.peak_reduction_db if perf.stable else None,
            "settling_time_passive_s": perf.settling_time_passive_s,
            "settling_time_active_s": perf.settling_time_active_s,
        })
    stable = np.zeros(n, dtype=bool)
    zeta = np.full(n, np.nan)
    red = np.full(n, np.nan)
    values = variant_values(car, n, spread, seed)
    chunk = max(1, min(CHUNK, -(-n // 10)))
    tenth = 1
    for start in range(0, n, chunk):
        part = slice(start, min(n, start + chunk))
        stable[part], zeta[part], red[part] = _stack(
            car, controller, {k: v[part] for k, v in values.items()}, part.stop - start)
        if progress and part.stop * 10 >= tenth * n:  # at every tenth, as before
            progress(part.stop, n)
            tenth = part.stop * 10 // n + 1
    return RobustnessResult(controller, cases, n, float(spread), seed, stable, zeta, red,
                            tuple(car.varied()))


CHUNK = 2000
"""Trucks a stacked evaluation takes at once (a few MB of matrices)."""


def variant_values(car, n: int, spread: float, seed: int) -> dict[str, np.ndarray]:
    """The values (name -> ``n`` values) of ``n`` trucks like ``car`` with every mass,
    stiffness and damping scaled by U(1 - spread, 1 + spread): the half-car's
    :data:`VARIED` (its concrete scaled with the vehicle's mass, its body's inertia kept
    above the concrete's about G), a vehicle file's varied numbers. :func:`variants`
    builds the same trucks one at a time."""
    if isinstance(car, HalfCar):
        return _halfcar_values(car.params, n, spread, seed)
    names, base = car.varied(), car.parameters()
    f = np.random.default_rng(seed).uniform(1 - spread, 1 + spread, size=(n, len(names)))
    return {name: base[name] * f[:, k] for k, name in enumerate(names)}


def _halfcar_values(p: HalfCarParams, n: int, spread: float, seed: int) -> dict:
    f = np.random.default_rng(seed).uniform(1 - spread, 1 + spread, size=(n, len(VARIED)))
    values = {name: getattr(p, name) * f[:, k] for k, name in enumerate(VARIED)}
    values["m_C"] = p.m_C * f[:, VARIED.index("m_V")]
    values["J"] = np.maximum(values["J"], 1.0001 * values["m_C"] * (p.r_C**2 + p.L_C**2))
    return values


def variants(car, n: int, spread: float, seed: int):
    """The trucks of :func:`variant_values`, one at a time: a HalfCar of each parameter set
    (:func:`random_variants`), or the vehicle file with each truck's values."""
    if isinstance(car, HalfCar):
        for p in random_variants(car.params, n, spread, seed):
            yield HalfCar(p)
        return
    values = variant_values(car, n, spread, seed)
    for k in range(n):
        yield car.with_values({name: v[k] for name, v in values.items()})
