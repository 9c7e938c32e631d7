"""Root locus of the IFF loop, branches tracked continuously in the gain.

Between two gains the closed-loop poles are paired by an optimal assignment on their
distance; where a pole would move by more than a fraction of its distance to the
nearest other pole, the gain step is halved, so branches never jump.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mixervib.control.iff import (
    GAIN_MAX,
    IFFController,
    closed_loop_affine,
    loop_matrices,
    loop_zeros,
)
from mixervib.display import Result, fmt
from mixervib.errors import AnalysisInputError
from mixervib.linear.statespace import StateSpace
from mixervib.plotting.control import root_locus_plot

ORIGIN_TOL = 1e-6  # rad/s: a pole closer to 0 than this is "at the origin"
GAIN_MAX_MIN = 1e-6  # rad/s: the smallest gain-max (the locus starts 1e-6 of it above 0)


TIE_BREAK = 1e-10
"""Relative weight of the rule that decides between equally near poles: where a complex
pair meets the real axis (a break-in: both real poles are equally near the upper and the
lower pole; a breakaway: the pair is equally near both real poles), the upper branch is
the right-hand one. Without it rounding decided which branch was which, and it did
differently with another LAPACK build. Far below any real difference of distances."""


def _match(prev: np.ndarray, new: np.ndarray) -> np.ndarray:
    """``new`` reordered to follow ``prev``: the least total distance, ties broken by
    :data:`TIE_BREAK`'s rule."""
    from scipy.optimize import linear_sum_assignment  # off the command line's import path

    scale = max(1.0, float(np.abs(prev).max(initial=0.0)), float(np.abs(new).max(initial=0.0)))
    right_prev = (prev.real - prev.real.mean()) / scale
    right_new = (new.real - new.real.mean()) / scale
    bias = (np.sign(prev.imag)[:, None] * right_new[None, :]
            + right_prev[:, None] * np.sign(new.imag)[None, :])
    cost = np.abs(prev[:, None] - new[None, :]) - TIE_BREAK * scale * bias
    _, cols = linear_sum_assignment(cost)
    return new[cols]


def _ok(prev: np.ndarray, new: np.ndarray, floor: float) -> bool:
    """A step is safe when every pole moved less than a third of its gap to the others,
    or by no more than ``floor`` (the eigenvalues' rounding at this spectrum's scale)."""
    move = np.abs(new - prev)
    gaps = np.abs(prev[:, None] - prev[None, :])
    np.fill_diagonal(gaps, np.inf)
    nearest = gaps.min(axis=1)
    return bool(np.all(move <= 0.34 * nearest + floor))


TRACK_BUDGET = 40  # eigen-solves per requested gain, on average, before tracking gives up
MIN_STEP = 1e-9  # relative: a gain step below this fraction of the gain is not refined


@dataclass(frozen=True, eq=False)
class Tracked:
    """Branches of a root locus, and whether they were followed continuously throughout.

    Where two poles meet (a breakaway point on the real axis) no step is small enough,
    and the pairing by distance is the right one; ``unresolved_from`` is the gain (rad/s)
    from which the budget of :data:`TRACK_BUDGET` eigen-solves a gain ran out, after which
    poles are paired by distance at the requested gains only and branches may swap
    labels (None: tracked throughout).
    """

    branches: np.ndarray
    unresolved_from: float | None


def track(A_of_gain, gains: np.ndarray, max_halvings: int = 30) -> Tracked:
    """Poles along ``gains`` as continuous branches, shape (n_branches, n_gains).

    The step to the next gain is halved until every pole moves less than a third of its
    distance to the others (or by no more than the eigenvalues' rounding at the
    spectrum's scale); a total budget of eigen-solves and a smallest step keep the time
    bounded whatever the gains, and :class:`Tracked` says where they ran out.
    """
    first = np.linalg.eigvals(A_of_gain(gains[0]))
    out = np.empty((first.size, gains.size), dtype=complex)
    out[:, 0] = first
    budget = TRACK_BUDGET * gains.size
    unresolved = None
    for k in range(1, gains.size):
        g0, target, prev = gains[k - 1], gains[k], out[:, k - 1]
        while g0 < target:
            step, halvings = target - g0, 0
            while True:
                cand = _match(prev, np.linalg.eigvals(A_of_gain(g0 + step)))
                budget -= 1
                floor = 1e-12 * max(1.0, float(np.abs(cand).max()))
                if _ok(prev, cand, floor):
                    break
                if budget <= 0:
                    unresolved = float(g0 + step) if unresolved is None else unresolved
                    break
                if halvings >= max_halvings or step <= MIN_STEP * max(abs(g0), 1e-300):
                    break  # poles that meet: no step separates them
                step, halvings = step / 2, halvings + 1
            g0, prev = g0 + step, cand
            if budget <= 0 and g0 < target:  # out of budget: pair by distance from here
                cand = _match(prev, np.linalg.eigvals(A_of_gain(target)))
                g0, prev = target, cand
        out[:, k] = prev
    return Tracked(out, unresolved)


def damping_ratio(p: np.ndarray) -> np.ndarray:
    """-Re(p)/|p|; 1 for a real negative pole, 0 at the origin."""
    p = np.asarray(p)
    mag = np.abs(p)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(mag > ORIGIN_TOL, -p.real / np.where(mag > 0, mag, 1.0), 0.0)
    return z


@dataclass(frozen=True, eq=False, repr=False)
class RootLocus(Result):
    """Closed-loop poles of the IFF loop against the gain.

    Attributes
    ----------
    gains : ndarray
        Gains g (rad/s), starting at 0.
    branches : ndarray of complex, shape (n_branches, n_gains)
        One row per closed-loop pole, continuous in g (1/s).
    open_poles : ndarray of complex
        Poles at g = 0: the plant's and the controller's (0 or -leak).
    zeros : ndarray of complex
        Finite zeros of F / F_a, where the branches end as g grows.
    max_damping : list of dict
        Per plant mode (upper half-plane branch): ``mode`` (1-based, ascending
        frequency), ``omega_rad_s`` of the open-loop pole, ``zeta_open``,
        ``zeta_max`` along the branch (1 when the branch reaches the real axis),
        ``gain`` where it is reached, ``zero_rad_s`` the zero the branch heads for,
        and Preumont's ``zeta_formula`` / ``gain_formula`` where the formula applies
        (None where it does not, with ``formula_note``).
    """

    gains: np.ndarray
    branches: np.ndarray
    open_poles: np.ndarray
    zeros: np.ndarray
    max_damping: list
    sensor: str
    leak_rad_s: float
    stable: np.ndarray | None = None
    unresolved_from: float | None = None

    def unstable_ranges(self) -> list[list[float]]:
        """``[[g_from, g_to], ...]``: the runs of gains (rad/s) at which the loop is
        unstable (a pole's real part above the eigenvalues' rounding at that gain)."""
        if self.stable is None:
            return []
        runs, start = [], None
        for k, ok in enumerate(self.stable):
            if not ok and start is None:
                start = k
            if ok and start is not None:
                runs.append([float(self.gains[start]), float(self.gains[k - 1])])
                start = None
        if start is not None:
            runs.append([float(self.gains[start]), float(self.gains[-1])])
        return runs

    def summary(self) -> str:
        """The root locus in words, as the command line prints it."""
        lines = [f"root locus, {self.sensor} force sensor, g from 0 to {self.gains[-1]:.4g} "
                 "rad/s"]
        runs = self.unstable_ranges()
        if runs and runs[0][0] <= self.gains[1] and runs[-1][1] >= self.gains[-1] \
                and len(runs) == 1:
            lines.append("  UNSTABLE at every gain g > 0 on the locus: a pole crosses into "
                         "the right half-plane at once")
        elif runs:
            lines.append("  UNSTABLE for g in " + ", ".join(
                f"[{a:.4g}, {b:.4g}]" for a, b in runs) + " rad/s")
        else:
            lines.append("  stable at every gain on the locus")
        for r in self.max_damping:
            formula = ("" if r["zeta_formula"] is None else
                       f"; Preumont: {r['zeta_formula']:.3g} at g = {r['gain_formula']:.4g}")
            lines.append(f"  mode {r['mode']} ({r['omega_rad_s']:.1f} rad/s): zeta "
                         f"{r['zeta_open']:.4f} -> max {r['zeta_max']:.4g} at g = "
                         f"{r['gain']:.4g}{formula}")
        if self.unresolved_from is not None:
            lines.append(f"  from g = {self.unresolved_from:.4g} rad/s poles came closer "
                         "than the gain steps resolve: branches are paired by distance there "
                         "and may swap")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            "sensor": self.sensor, "leak_rad_s": self.leak_rad_s,
            "stable_at_every_gain": not self.unstable_ranges(),
            "unstable_gain_ranges": self.unstable_ranges(),
            "tracking_unresolved_from_gain": self.unresolved_from,
            "gains": self.gains.tolist(),
            "branches": [[{"re": float(p.real), "im": float(p.imag)} for p in row]
                         for row in self.branches],
            "open_poles": [{"re": float(p.real), "im": float(p.imag)} for p in self.open_poles],
            "zeros": [{"re": float(z.real), "im": float(z.imag)} for z in self.zeros],
            "max_damping": self.max_damping,
        }

    def headline(self) -> str:
        verdict = "stable at every gain" if not self.unstable_ranges() else "UNSTABLE"
        return (f"{self.sensor} force sensor, g from 0 to {self.gains[-1]:.4g} rad/s, "
                f"{self.branches.shape[0]} branches: {verdict}")

    def html_table(self):
        rows = [[str(r["mode"]), fmt(r["omega_rad_s"], 5), fmt(r["zeta_open"], 4),
                 fmt(r["zeta_max"], 4), fmt(r["gain"], 4), fmt(r["zeta_formula"], 4)]
                for r in self.max_damping]
        return ["mode", "omega (rad/s)", "zeta open", "zeta max", "at g (rad/s)",
                "Preumont"], rows

    def plot(self, ax=None, **kwargs):
        """The branches (Fig. 6), the whole locus and a zoom on mode 1."""

        return root_locus_plot(self, ax=ax, **kwargs)


def preumont_max_damping(omega_rad_s: float, zero_rad_s: float) -> tuple[float, float]:
    """Preumont's IFF closed form: zeta_max = (w - z) / (2 z) at g = w sqrt(w / z)."""
    return (omega_rad_s - zero_rad_s) / (2 * zero_rad_s), omega_rad_s * np.sqrt(
        omega_rad_s / zero_rad_s)


def pair_poles_with_zeros(poles_up: np.ndarray, zeros: np.ndarray) -> list[complex]:
    """For each upper-half-plane pole, the zero its branch heads for (0 for the origin).

    Optimal assignment on distance between the poles and the upper-half-plane zeros
    plus one zero at the origin (the free seat's, for the total-force sensor).
    """
    cands = list(zeros[zeros.imag > 1e-9 * np.maximum(1.0, np.abs(zeros))])
    if np.any(np.abs(zeros) <= ORIGIN_TOL * 1e3):
        cands.append(0j)
    if not cands:
        return [0j] * len(poles_up)
    cands = np.array(cands)
    cost = np.abs(poles_up[:, None] - cands[None, :])
    from scipy.optimize import linear_sum_assignment

    rows, cols = linear_sum_assignment(cost)
    out = [0j] * len(poles_up)
    for r, c in zip(rows, cols, strict=True):
        out[r] = complex(cands[c])
    return out


def undamped(ss: StateSpace) -> StateSpace:
    """The same plant without any damping (C = 0), for Preumont's formulas."""
    from dataclasses import replace

    so = ss.second_order
    if so is None:
        raise AnalysisInputError("undamped() needs a StateSpace built from a second-order model")
    zero = np.zeros_like(so.C)
    so0 = replace(so, C=zero, F1=np.zeros_like(so.F1), Y1=np.zeros_like(so.Y1))
    return StateSpace.from_second_order(so0, ss.input_units, ss.composites)


def _upper(p: np.ndarray) -> np.ndarray:
    up = p[p.imag > 1e-9 * np.maximum(1.0, np.abs(p))]
    return up[np.argsort(np.abs(up))]


def root_locus(ss: StateSpace, *, sensor: str = "total", leak_rad_s: float = 0.0,
               gain_max: float | None = None, n: int = 200, leg: str = "seat") -> RootLocus:
    """Root locus of F_a = -g/(s + leak) F from g = 0 to ``gain_max``.

    Parameters
    ----------
    ss : StateSpace
        The plant with the leg's actuator input and sensor output.
    sensor, leak_rad_s, leg
        As :class:`IFFController`.
    gain_max : float, optional
        Largest gain, rad/s (up to :data:`~mixervib.control.iff.GAIN_MAX`); default 20
        times the highest open-loop natural frequency of a mode (far past every optimum).
    n : int
        Number of gains (log-spaced after g = 0).
    """
    IFFController(1.0, sensor, leak_rad_s, leg)  # validates sensor and leak
    if isinstance(n, bool) or not isinstance(n, int) or not 10 <= n <= 20000:
        raise AnalysisInputError(f"n = {n!r}; accepted: a whole number from 10 to 20000")
    lm = loop_matrices(ss, sensor, leg)
    plant_poles = np.linalg.eigvals(lm.A)
    if gain_max is None:
        gain_max = 20.0 * float(np.abs(plant_poles).max())
    ok = isinstance(gain_max, int | float) and not isinstance(gain_max, bool)
    if not ok or not np.isfinite(gain_max) or not GAIN_MAX_MIN <= gain_max <= GAIN_MAX:
        raise AnalysisInputError(f"gain-max = {gain_max!r} rad/s; accepted: {GAIN_MAX_MIN:g} "
                                 f"to {GAIN_MAX:g} rad/s")
    g_lo = min(1e-3, gain_max * 1e-6)
    gains = np.concatenate([[0.0], np.geomspace(g_lo, gain_max, n - 1)])
    A0, E = closed_loop_affine(lm, leak_rad_s)  # closed_loop_matrix(lm, g), bit for bit
    tracked = track(lambda g: A0 + g * E, gains)
    branches = tracked.branches
    zeros = loop_zeros(lm)

    start = branches[:, 0]
    up = np.flatnonzero(start.imag > 1e-9 * np.maximum(1.0, np.abs(start)))
    up = up[np.argsort(np.abs(start[up]))]
    zero_of = [abs(z) for z in pair_poles_with_zeros(start[up], zeros)]
    # Preumont's formula is for the undamped structure: its w_i and z_i
    formula_pairs = [(None, None)] * len(up)
    if sensor == "total" and ss.second_order is not None:
        lm0 = loop_matrices(undamped(ss), sensor, leg)
        p0 = _upper(np.linalg.eigvals(lm0.A))
        if p0.size == up.size:
            z0 = pair_poles_with_zeros(p0, loop_zeros(lm0))
            formula_pairs = [(abs(a), abs(b)) for a, b in zip(p0, z0, strict=True)]
    rows = []
    for mode, (b, z) in enumerate(zip(up, zero_of, strict=True), 1):
        zeta = damping_ratio(branches[b])
        on_axis = np.abs(branches[b].imag) <= 1e-7 * np.maximum(1.0, np.abs(branches[b]))
        if np.any(on_axis[1:]):
            k = int(np.flatnonzero(on_axis)[0])
            zeta_max, k_max = 1.0, k
        else:
            k_max = int(np.argmax(zeta))
            zeta_max = float(zeta[k_max])
        w_open = float(abs(start[b]))
        row = {"mode": mode, "omega_rad_s": w_open, "zeta_open": float(zeta[0]),
               "zeta_max": zeta_max, "gain": float(gains[k_max]),
               "zero_rad_s": z, "zeta_formula": None, "gain_formula": None}
        w0, z0 = formula_pairs[mode - 1]
        if sensor == "total" and z0 is not None and z0 > ORIGIN_TOL:
            zf, gf = preumont_max_damping(w0, z0)
            row.update(zeta_formula=float(zf), gain_formula=float(gf), formula_note=(
                f"Preumont's formula on the undamped structure (w = {w0:.6g}, "
                f"z = {z0:.6g} rad/s)"))
        elif sensor == "total":
            row["formula_note"] = ("the branch heads for a zero at the origin: the formula "
                                   "does not apply; the mode can be made critically damped")
        else:
            row["formula_note"] = "the formula is for the total-force sensor only"
        if k_max == gains.size - 1 and zeta_max < 1.0:
            row["formula_note"] += "; the maximum lies beyond gain-max"
        rows.append(row)
    controller_pole = np.array([-leak_rad_s + 0j])
    return RootLocus(gains, branches, np.concatenate([plant_poles, controller_pole]), zeros,
                     rows, sensor, leak_rad_s, _stable_along(branches, gains),
                     tracked.unresolved_from)


def _stable_along(branches: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """Per gain: no pole's real part above the rounding of eigenvalues at that spectrum's
    scale (1e-9 of the largest pole), the controller's pole at g = 0 left aside."""
    scale = np.maximum(1.0, np.abs(branches).max(axis=0))
    re = branches.real.copy()
    re[np.abs(branches) <= np.maximum(ORIGIN_TOL, 1e-12 * scale)] = -np.inf
    ok = re.max(axis=0) <= 1e-9 * scale
    ok[gains == 0] = True  # the open loop: the plant is passive and damped
    return ok
