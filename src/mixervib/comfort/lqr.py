"""The best any controller on an actuator leg can do: the LQR (H2-optimal) leg.

On the road of one ISO 8608 class at one speed, the driver's Wk-weighted seat
acceleration a_w and the leg's stroke are random; a controller that knows the whole
state (the truck's, the road's under the front tyres and what the rear tyres will meet)
and minimises E[a_w^2 + rho stroke^2 + r F_a^2] is the LQR of the plant augmented with
the road and the weighting (:func:`riccati`). With full state information no
controller, linear or not, static or dynamic, does better for that cost: so at the stroke
IFF needs, the LQR's a_w is the floor under every controller on that leg, IFF included.
:func:`lqr_bound` finds the rho whose optimal leg has IFF's stroke and reports both.

The augmented plant (every block a state-space system, in series):

- the road: z' = -w0 z + w, w white noise of intensity 2 pi^2 G_d(n0) n0^2 v, so that
  z has ISO 8608's PSD G_d(n0) n0^2 v / (f^2 + f0^2) with f0 = n_min v (the band edge of
  the spectral route);
- each further tyre a transport delay b / v, a chain of (4, 4) Pade sections (each two
  all-pass biquads), as many as keep omega T <= 2.5 at 20 Hz: the chain is within 1 % of
  the delay up to 20 Hz (tested), their number capped at :data:`MAX_PADE_SECTIONS` (below
  about 20 km/h the bound then loses accuracy, which ``model_error`` shows);
- the truck, its leg's actuator the control input;
- Wk in its rational form (ISO 2631-1 Annex A) on the seat's acceleration.

The delay chain and the first-order road differ from the exact spectral route's road:
``model_error`` compares the passive truck's a_w both ways, and a bound is only as good
as that figure (within 2.5 % on the shipped trucks at 30 to 90 km/h, tested: the first-
order road rolls off where the spectral route cuts off sharply).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize, signal

from mixervib.comfort.ride import N_MIN, output_psds
from mixervib.comfort.weighting import WEIGHTINGS, Weighting
from mixervib.control.iff import IFFController, check_leg, closed_loop
from mixervib.display import Result
from mixervib.errors import AnalysisInputError
from mixervib.excitation.road import N0, class_level
from mixervib.plotting import panels

PADE_F_MAX_HZ = 20.0
PADE_STEP = 2.5  # omega T of one (4, 4) section at PADE_F_MAX_HZ
MAX_PADE_SECTIONS = 40
_PADE44 = np.roots([1 / 1680, 1 / 84, 3 / 28, 1 / 2, 1.0])  # poles of one section, s T
_PADE44 = _PADE44[_PADE44.imag > 0]
FORCE_WEIGHT = 1e-10
"""r, (m/s^2)^2 per N^2: small enough to leave a_w and the stroke as they are, large
enough to keep the Riccati equation regular."""


def _series(blocks):
    """The cascade of SISO state-space blocks (A, B, C, D), input into the first."""
    A, B, C, D = blocks[0]
    for a2, b2, c2, d2 in blocks[1:]:
        n1, n2 = A.shape[0], a2.shape[0]
        A = np.block([[A, np.zeros((n1, n2))], [b2 @ C, a2]])
        B = np.vstack([B, b2 @ D])
        C = np.hstack([d2 @ C, c2])
        D = d2 @ D
    return A, B, C, D


def _tf(num, den):
    return tuple(np.atleast_2d(np.asarray(m, dtype=float)) for m in signal.tf2ss(num, den))


def weighting_block(w: Weighting):
    """The ISO 2631-1 weighting as a cascade of second-order sections (A, B, C, D)."""
    q = 1 / math.sqrt(2)
    w1, w2, w4 = 2 * np.pi * w.f1, 2 * np.pi * w.f2, 2 * np.pi * w.f4
    sections = [_tf([1, 0, 0], [1, w1 / q, w1 * w1]), _tf([w2 * w2], [1, w2 / q, w2 * w2])]
    num = [1.0] if math.isinf(w.f3) else [1 / (2 * np.pi * w.f3), 1.0]
    sections.append(_tf(num, [1 / w4**2, 1 / (w.q4 * w4), 1.0]))
    if w.f5 is not None:
        w5, w6 = 2 * np.pi * w.f5, 2 * np.pi * w.f6
        sections.append(_tf(np.array([1 / w5**2, 1 / (w.q5 * w5), 1.0]) * (w5 / w6) ** 2,
                            [1 / w6**2, 1 / (w.q6 * w6), 1.0]))
    return _series(sections)


def _pade_sections(delay_s: float) -> int:
    return 0 if delay_s <= 0 else min(MAX_PADE_SECTIONS, max(1, math.ceil(
        delay_s * 2 * np.pi * PADE_F_MAX_HZ / PADE_STEP)))


def _pade_biquads(T: float):
    """One (4, 4) Pade section of e^(-s T) as two all-pass biquads: a pole p, its
    conjugate, and the zeros -p, -p* mirrored into the right half-plane."""
    out = []
    for p in _PADE44 / T:
        a, b = -2 * p.real, abs(p) ** 2  # den s^2 + a s + b; num s^2 - a s + b
        out.append(_tf([1.0, -a, b], [1.0, a, b]))
    return out


def road_block(delays_s, speed_m_s: float, level: float):
    """White noise w to the road under every tyre: (A, B, C) with C one row per tyre (its
    delay), and the noise intensity S (E[w(t) w(t')] = S delta(t - t'))."""
    w0 = 2 * np.pi * N_MIN * speed_m_s
    blocks = [(np.array([[-w0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]))]
    order = np.argsort(delays_s)
    taps, done = {}, 0.0
    for i in order:
        extra = float(delays_s[i]) - done
        k = _pade_sections(extra)
        T = extra / max(k, 1)
        for _ in range(k):
            blocks += _pade_biquads(T)
        done = float(delays_s[i])
        taps[i] = len(blocks)
    A, B, _, _ = _series(blocks)
    C = np.zeros((len(delays_s), A.shape[0]))
    for i, nblocks in taps.items():
        c = _series(blocks[:nblocks])[2]
        C[i, : c.shape[1]] = c[0]
    intensity = 2 * np.pi**2 * level * N0**2 * speed_m_s
    return A, B, C, intensity


@dataclass(frozen=True, eq=False)
class Augmented:
    """The truck with its road and the Wk weighting: x' = A x + Bu F + Bw w; rows of
    ``Cz``: a_w, the stroke (m) and nothing (the force row is added by the cost)."""

    A: np.ndarray
    Bu: np.ndarray
    Bw: np.ndarray
    C_aw: np.ndarray
    C_stroke: np.ndarray
    D_stroke: float
    intensity: float
    pade_sections: int


def augmented(car, leg: str, speed_m_s: float, level: float) -> Augmented:
    """The augmented plant of the module docstring for ``car``'s leg ``leg``."""
    ss = car.state_space()
    check_leg(ss, leg)
    tyres = car.tyres()
    roads = [ss.input_index(t.input) for t in tyres]
    a = ss.input_index(f"{leg}_actuator")
    acc, stroke = ss.output_index("seat_acc"), ss.output_index(f"{leg}_rel_disp")
    for row in (acc, stroke):
        if np.any(ss.D_dot[row]):
            raise AnalysisInputError(f"{ss.outputs[row]} needs input derivatives: no LQR bound")
    Ar, Br, Cr, S = road_block(np.array([t.behind_m for t in tyres]) / speed_m_s, speed_m_s,
                               level)
    Aw, Bw, Cw, _ = weighting_block(WEIGHTINGS["Wk"])
    nr, nv, nw = Ar.shape[0], ss.A.shape[0], Aw.shape[0]
    Bvr = ss.B[:, roads]
    c_acc, d_acc_r, d_acc_u = ss.C[acc], ss.D[acc, roads], ss.D[acc, a]
    A = np.zeros((nr + nv + nw,) * 2)
    A[:nr, :nr] = Ar
    A[nr:nr + nv, :nr] = Bvr @ Cr
    A[nr:nr + nv, nr:nr + nv] = ss.A
    A[nr + nv:, :nr] = np.outer(Bw[:, 0], d_acc_r @ Cr)
    A[nr + nv:, nr:nr + nv] = np.outer(Bw[:, 0], c_acc)
    A[nr + nv:, nr + nv:] = Aw
    Bu = np.concatenate([np.zeros(nr), ss.B[:, a], Bw[:, 0] * d_acc_u])[:, None]
    Bwn = np.concatenate([Br[:, 0], np.zeros(nv + nw)])[:, None]
    C_aw = np.concatenate([np.zeros(nr + nv), Cw[0]])
    C_st = np.concatenate([ss.D[stroke, roads] @ Cr, ss.C[stroke], np.zeros(nw)])
    sections = sum(_pade_sections(t.behind_m / speed_m_s) for t in tyres)
    # the states scaled so that A is balanced (LAPACK's gebal): a stiff truck's axle and
    # road states differ by orders of magnitude, and the Riccati and Lyapunov solutions
    # are as accurate as the scaling lets them be
    _, T = linalg.matrix_balance(A, permute=False)
    t = np.diag(T)
    return Augmented(A * t[None, :] / t[:, None], Bu / t[:, None], Bwn / t[:, None],
                     C_aw * t, C_st * t, float(ss.D[stroke, a]), S, sections)


def covariance(A, Bw, intensity):
    """P of x' = A x + Bw w, w white of ``intensity``: A P + P A^T + S Bw Bw^T = 0."""
    return linalg.solve_continuous_lyapunov(A, -intensity * (Bw @ Bw.T))


def riccati(A, B, Q, R, S) -> np.ndarray:
    """The stabilising solution X of A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q = 0,
    R positive definite: Laub's method, the stable invariant subspace [U11; U21] of the
    Hamiltonian matrix from its ordered real Schur form, X = U21 U11^-1.

    On this module's plants it is 3-6 times faster than scipy's
    ``solve_continuous_are`` (a QZ of the extended pencil, which python-control's ``lqr``
    calls) and more accurate: residuals of 1e-12 to 2e-10 of the equation's terms against
    6e-9 to 2e-6 (``mixer-8x4``'s 117-state plant, rho over nine decades, measured; the
    tests check the residual and the gain against scipy's)."""
    n = A.shape[0]
    Ri_St, Ri_Bt = np.linalg.solve(R, S.T), np.linalg.solve(R, B.T)
    Ah = A - B @ Ri_St
    H = np.block([[Ah, -B @ Ri_Bt], [-(Q - S @ Ri_St), -Ah.T]])
    _, Z, stable = linalg.schur(H, sort="lhp")
    U11, U21 = Z[:n, :n], Z[n:, :n]
    if stable != n or np.linalg.cond(U11) > 1e12:
        raise AnalysisInputError(f"the LQR's Riccati equation has no stabilising solution "
                                 f"on this plant ({stable} stable of {2 * n} Hamiltonian "
                                 "eigenvalues, needed half); no bound")
    X = np.linalg.solve(U11.T, U21.T).T
    return 0.5 * (X + X.T)


def lqr_leg(aug: Augmented, rho: float):
    """The LQR gain for a_w^2 + rho stroke^2 + r F^2 and its closed loop's r.m.s. a_w
    (m/s^2), stroke (m) and force (N)."""
    cz = np.vstack([aug.C_aw, math.sqrt(rho) * aug.C_stroke, np.zeros_like(aug.C_aw)])
    dz = np.array([[0.0], [math.sqrt(rho) * aug.D_stroke], [math.sqrt(FORCE_WEIGHT)]])
    Q, R, S = cz.T @ cz, dz.T @ dz, cz.T @ dz
    K = np.linalg.solve(R, aug.Bu.T @ riccati(aug.A, aug.Bu, Q, R, S) + S.T)
    P = covariance(aug.A - aug.Bu @ K, aug.Bw, aug.intensity)
    c_st = aug.C_stroke - aug.D_stroke * K[0]
    ms = (aug.C_aw @ P @ aug.C_aw, c_st @ P @ c_st, K[0] @ P @ K[0])
    if not all(math.isfinite(x) and x >= 0 for x in ms):
        raise AnalysisInputError(f"the LQR leg at rho = {rho:.3g} is beyond what the "
                                 "Riccati and Lyapunov solvers resolve on this model (a "
                                 "mean square came out negative); no bound")
    return K, tuple(math.sqrt(x) for x in ms)


def _spectral(system, leg: str, v: float, level: float) -> tuple[float, float]:
    """a_w (m/s^2) and the leg's stroke r.m.s. (m) by the exact spectral route, one
    profile under every tyre."""
    f, psd = output_psds(system, v, level, ["seat_acc", f"{leg}_rel_disp"])
    w2 = WEIGHTINGS["Wk"].magnitude(f) ** 2
    return (math.sqrt(np.trapezoid(w2 * psd["seat_acc"], f)),
            math.sqrt(np.trapezoid(psd[f"{leg}_rel_disp"], f)))


@dataclass(frozen=True, eq=False, repr=False)
class LQRBound(Result):
    """IFF against the best possible leg at the same stroke (see the module docstring).

    ``passive``, ``iff``: a_w (m/s^2) and stroke r.m.s. (m) by the exact spectral route;
    ``lqr``: the optimal leg's a_w, stroke and force r.m.s. (N) at ``rho``;
    ``model_error``: the passive truck's a_w on the augmented plant over its exact value,
    minus 1; ``front``: (a_w, stroke) of the optimal legs over a range of rho.
    """

    leg: str
    road_class: str
    speed_kmh: float
    gain: float
    passive: tuple
    iff: tuple
    lqr: tuple
    rho: float
    model_error: float
    states: int
    pade_sections: int
    front: tuple = ()

    @property
    def iff_above_bound_pct(self) -> float:
        return 100 * (self.iff[0] / self.lqr[0] - 1)

    def to_dict(self) -> dict:
        return {"leg": self.leg, "road_class": self.road_class, "speed_kmh": self.speed_kmh,
                "iff_gain": self.gain,
                "passive": {"a_w_rms": self.passive[0], "stroke_rms_m": self.passive[1]},
                "iff": {"a_w_rms": self.iff[0], "stroke_rms_m": self.iff[1]},
                "lqr": {"a_w_rms": self.lqr[0], "stroke_rms_m": self.lqr[1],
                        "force_rms_n": self.lqr[2], "rho": self.rho},
                "iff_above_bound_pct": self.iff_above_bound_pct,
                "model_error": self.model_error, "states": self.states,
                "pade_sections": self.pade_sections}

    def headline(self) -> str:
        return (f"{self.leg} leg, class {self.road_class} at {self.speed_kmh:g} km/h: IFF "
                f"a_w {self.iff[0]:.3g} m/s^2, the bound {self.lqr[0]:.3g} at the same stroke")

    def summary(self) -> str:
        p, i, q = self.passive, self.iff, self.lqr
        return "\n".join([
            f"class {self.road_class}, {self.speed_kmh:g} km/h, the {self.leg} leg:",
            f"  passive:           a_w {p[0]:.4g} m/s^2, stroke {1e3 * p[1]:.3g} mm r.m.s.",
            f"  IFF g = {self.gain:g} rad/s:  a_w {i[0]:.4g} m/s^2, stroke {1e3 * i[1]:.3g} mm",
            f"  LQR bound:         a_w {q[0]:.4g} m/s^2 at stroke {1e3 * q[1]:.3g} mm, force "
            f"{q[2]:.3g} N r.m.s.",
            f"  IFF is {self.iff_above_bound_pct:.1f} % above the best any controller on this "
            "leg can do at its stroke",
            f"  (plant {self.states} states, {self.pade_sections} Pade sections for the "
            f"wheelbase delays; passive a_w on it {100 * self.model_error:+.2f} % from the "
            "exact route)"])

    def plot(self, ax=None):
        """The optimal legs' a_w against stroke, with IFF's and the passive truck's."""
        fig, (a,) = panels(ax, 1, 1, (6.5, 4.2))
        if self.front:
            aw, st = zip(*self.front, strict=True)
            a.plot(1e3 * np.array(st), aw, "-", color="C0", label="LQR (best possible)")
        a.plot([1e3 * self.passive[1]], [self.passive[0]], "s", color="0.4", label="passive")
        a.plot([1e3 * self.iff[1]], [self.iff[0]], "o", color="C1",
               label=f"IFF g = {self.gain:g}")
        a.plot([1e3 * self.lqr[1]], [self.lqr[0]], "x", color="C0", ms=9,
               label="bound at IFF's stroke")
        a.set_xlabel(f"{self.leg} stroke r.m.s. (mm)")
        a.set_ylabel("a_w (m/s^2)")
        a.set_title(self.headline(), fontsize=8)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
        fig.tight_layout()
        return fig


def lqr_bound(car, *, leg: str = "seat", road_class: str = "C", speed_kmh: float = 60.0,
              gain: float = 20.0) -> LQRBound:
    """IFF at ``gain`` on ``leg`` against the LQR leg with IFF's stroke (module docstring).

    A spatial vehicle is driven by one profile under both tracks here (the coherence of
    two tracks is not rational: the bound is for the symmetric road).
    """
    if not (isinstance(speed_kmh, int | float) and 1 <= speed_kmh <= 120):
        raise AnalysisInputError(f"speed = {speed_kmh!r} km/h; accepted: 1 to 120 km/h")
    level, v = class_level(road_class), speed_kmh / 3.6
    aug = augmented(car, leg, v, level)
    ss = car.state_space()
    passive = _spectral(ss, leg, v, level)
    iff = _spectral(closed_loop(ss, IFFController(gain, leg=leg)), leg, v, level)
    P = covariance(aug.A, aug.Bw, aug.intensity)
    error = math.sqrt(aug.C_aw @ P @ aug.C_aw) / passive[0] - 1
    scale = (passive[0] / max(passive[1], 1e-12)) ** 2  # rho that weighs both alike

    legs: dict[float, tuple] = {}

    def rms(log_rho):  # each weight's Riccati solve once
        if log_rho not in legs:
            legs[log_rho] = lqr_leg(aug, scale * 10.0**log_rho)[1]
        return legs[log_rho]

    front = tuple(rms(x)[:2] for x in FRONT_LOG_RHO)
    log_rho = _matching_stroke(lambda x: math.log(rms(x)[1] / iff[1]))
    rho = scale * 10.0**log_rho
    return LQRBound(leg, road_class, float(speed_kmh), float(gain), passive, iff,
                    rms(log_rho), rho, float(error), aug.A.shape[0], aug.pade_sections, front)


XTOL = 1e-7
"""Brent's tolerance on log10 rho: the bound's numbers to about 1e-7 (at 1e-4 they moved
by up to 6e-5 with the bracket)."""

FRONT_LOG_RHO = tuple(np.linspace(-3.0, 3.0, 9))
"""log10 of rho over its scale at the points of the bound's front."""


def _matching_stroke(miss) -> float:
    """log10 rho (over its scale) in [-6, 6] where ``miss``, the log of the optimal leg's
    stroke over IFF's, falls through zero (the stroke falls as rho grows): bracketed by
    the front's points, which are computed anyway, then Brent's method to :data:`XTOL`;
    an end of the range when the stroke stays on one side of IFF's."""
    xs = FRONT_LOG_RHO
    m = [miss(x) for x in xs]
    if m[0] < 0:  # below IFF's stroke already at the front's smallest rho
        return -6.0 if miss(-6.0) <= 0 else optimize.brentq(miss, -6.0, xs[0], xtol=XTOL)
    if m[-1] > 0:
        return 6.0 if miss(6.0) >= 0 else optimize.brentq(miss, xs[-1], 6.0, xtol=XTOL)
    i = next(k for k in range(len(xs) - 1) if m[k] >= 0 >= m[k + 1])
    if m[i] == 0 or m[i + 1] == 0:
        return xs[i] if m[i] == 0 else xs[i + 1]
    return optimize.brentq(miss, xs[i], xs[i + 1], xtol=XTOL)
