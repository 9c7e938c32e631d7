"""The elements of the switched integrator (:mod:`mixervib.linear.switched`): each is
piecewise linear in z = [x; u; u'; 1], with regimes, a switching function that is
positive while its regime holds, and the terms it adds to the model in each regime.

- :class:`Contact`: a tyre that may leave the ground, a stop that may close;
- :class:`Damper`: a damper piecewise linear in its velocity;
- :class:`Slider`: a Jenkins element (spring and Coulomb slider) of a leaf's friction;
- :class:`Clamp`: a controller's integrator that stops while its force is at its limit
  (an actuator's saturation with anti-windup).

Each also says, for the hermite integrator (:mod:`mixervib.linear.corrected`), how many
regimes it has (``regimes``), how it leaves one (``leaving``: 0 toggles, 1 to the next
interval, 2 stuck to slipping the way its force pushes and back) and which state of its
own its threshold holds while it is away from its first regime (``held``, -1 none).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mixervib.linear.kernels.events import guard_of


def guard_value(guard: tuple, z: np.ndarray) -> float:
    """An element's switching function at z from its guard (type, r0, r1, lo, hi), as
    :mod:`mixervib.linear.kernels.switched` defines them: positive while its regime holds."""
    kind, r0, r1, lo, hi = guard
    return guard_of(kind, r0 @ z, r1 @ z, lo, hi)


class _Switching:
    """What every element derives from its :meth:`guard`: its switching function."""

    def switch(self, regime: int, z: np.ndarray) -> float:
        """Positive while the element stays in ``regime``, crossing zero when it changes."""
        return guard_value(self.guard(regime), z)


@dataclass(frozen=True)
class Contact(_Switching):
    """One unilateral contact, in the coordinates z = [x; u; u'; 1] of the first-order
    model (x its states, u its inputs): ``spring`` and ``force`` are the affine functions
    P + S and P + S + R; ``state`` and ``out`` the columns through which a force on it enters
    the states and the outputs. ``added``: a stop (the linear model does not apply it);
    otherwise a tyre (it does). Regime 0: as the linear model; 1: flipped (a tyre off the
    ground, a stop closed)."""

    name: str
    spring: np.ndarray
    force: np.ndarray
    state: np.ndarray
    out: np.ndarray
    added: bool = False
    fixed: bool = False  # never changes (its force reported, the linear model's)

    regimes = 2
    leaving = 0  # how it leaves a regime (the hermite integrator's code): it toggles
    held = -1  # no state of its own held by its threshold

    @property
    def sign(self) -> float:
        """The correction's sign while the contact is flipped from the linear model."""
        return 1.0 if self.added else -1.0

    def acting(self, flipped) -> bool:
        return bool(flipped) if self.added else not flipped

    def correction(self, regime: int):
        """The correction force as an affine function of z in ``regime`` (None: none)."""
        return self.sign * self.force if regime else None

    def after(self, regime: int, z: np.ndarray) -> int:
        return 1 - regime

    def guard(self, regime: int) -> tuple:
        """(type, r0, r1, lo, hi) of :mod:`mixervib.linear.kernels.switched`: its
        switching function in ``regime``, the one definition every evaluation uses."""
        if self.acting(regime):
            return 0, self.force, self.force, 0.0, 0.0
        return 1, self.spring, self.force, 0.0, 0.0

    def reported(self, regimes: np.ndarray, zs: np.ndarray) -> np.ndarray:
        """Its force at the samples (0 where it does not act), N."""
        acting = regimes == 1 if self.added else regimes == 0
        return np.where(acting, self.force @ zs, 0.0)


@dataclass(frozen=True)
class Damper(_Switching):
    """A damper whose force is piecewise linear in its closing velocity v = ``velocity``
    . z: rate ``rates[r]`` between ``breaks[r - 1]`` and ``breaks[r]`` (ascending, 0 among
    them; F(0) = 0, continuous), where the linear model applies ``linear`` v. Its regime r
    is the interval v is in; the correction F(v) - linear v is affine in each."""

    name: str
    velocity: np.ndarray
    breaks: tuple[float, ...]
    rates: tuple[float, ...]
    linear: float
    state: np.ndarray
    out: np.ndarray
    fixed: bool = False

    leaving = 1  # to the interval next to the edge it reaches
    held = -1

    @property
    def regimes(self) -> int:
        return len(self.rates)

    @property
    def initial(self) -> int:
        return self.breaks.index(0.0) + 1  # at rest: the interval above v = 0

    def _intercept(self, r: int) -> float:
        """F = rates[r] v + e_r, continuous through F(0) = 0."""
        zero = self.breaks.index(0.0) + 1
        e = 0.0
        for j in range(zero, r):  # up from the interval above zero
            e += (self.rates[j] - self.rates[j + 1]) * self.breaks[j]
        for j in range(zero - 1, r - 1, -1):  # down from the interval below zero
            e += (self.rates[j + 1] - self.rates[j]) * self.breaks[j]
        return e

    def correction(self, regime: int):
        c = (self.rates[regime] - self.linear) * self.velocity
        c = c.copy()
        c[-1] += self._intercept(regime)
        return c

    def after(self, regime: int, z: np.ndarray) -> int:
        _, _, _, lo, hi = self.guard(regime)
        v = self.velocity @ z
        return regime - 1 if abs(v - lo) < abs(hi - v) else regime + 1

    def guard(self, regime: int) -> tuple:
        lo = -np.inf if regime == 0 else self.breaks[regime - 1]
        hi = np.inf if regime == len(self.breaks) else self.breaks[regime]
        return 2, self.velocity, self.velocity, lo, hi

    def reported(self, regimes: np.ndarray, zs: np.ndarray) -> np.ndarray:
        rates = np.asarray(self.rates)
        intercepts = np.array([self._intercept(r) for r in range(len(self.rates))])
        return rates[regimes] * (self.velocity @ zs) + intercepts[regimes]


@dataclass(frozen=True)
class Slider(_Switching):
    """A Jenkins element: a spring ``k`` in series with a Coulomb slider that slips at the
    force ``slip`` (one of the parallel elements of an Iwan model of a leaf spring's
    interleaf friction). Its force is k (d - s), d = ``travel`` . z its deflection (the
    slider's own state s excluded) and s the slider's position, the state ``index``: stuck
    (regime 0) s' = 0, slipping (1 outward, 2 inward) s' = d', which holds the force at
    +-slip. It sticks when d' falls through zero, slips when |force| reaches ``slip``; its
    force is linear in z in every regime, only its slider's equation changes."""

    name: str
    travel: np.ndarray  # d - s as a row of z
    velocity: np.ndarray  # d' as a row of z
    k: float
    slip: float
    index: int
    state: np.ndarray
    out: np.ndarray
    fixed: bool = False

    initial = 0  # stuck at rest
    regimes = 3
    leaving = 2  # stuck: slips the way its force pushes; slipping: sticks

    @property
    def held(self) -> int:
        """While it slips, its force is +-slip: its position, held so by the threshold."""
        return self.index

    def correction(self, regime: int):
        return self.k * self.travel

    def stamps(self, regime: int) -> list:
        """(column, row) of each term it adds to [A | Bw] besides its force: while it slips,
        the slider follows the deflection."""
        if regime == 0:
            return []
        col = np.zeros(self.state.shape[0])
        col[self.index] = 1.0
        return [(col, self.velocity)]

    def after(self, regime: int, z: np.ndarray) -> int:
        if regime:
            return 0
        return 1 if self.travel @ z > 0 else 2

    def guard(self, regime: int) -> tuple:
        if regime == 0:
            return 3, self.k * self.travel, self.travel, self.slip, 0.0
        row = self.velocity if regime == 1 else -self.velocity
        return 0, row, row, 0.0, 0.0

    def reported(self, regimes: np.ndarray, zs: np.ndarray) -> np.ndarray:
        return self.k * (self.travel @ zs)

    def dissipated(self, zs: np.ndarray) -> float:
        """The energy its slider dissipated over the samples, J: slip |ds| summed."""
        return float(self.slip * np.abs(np.diff(zs[self.index])).sum())


@dataclass(frozen=True)
class Clamp(_Switching):
    """An actuator's force limit with anti-windup by clamping: the force F = ``force`` . z
    (the controller's output, linear in its integrator state, the state ``index``) is held
    within +-``limit`` by stopping the integrator while F is at a limit and the integrator
    would push it further (regime 1: at +limit, 2: at -limit; 0: free). ``rate`` . z is the
    integrator's free derivative, ``gain`` dF/d(state). The model already applies F."""

    name: str
    force: np.ndarray
    rate: np.ndarray
    gain: float
    limit: float
    index: int
    n_x: int
    fixed: bool = False

    initial = 0
    regimes = 3
    leaving = 2  # free: clamps the way its force pushes; clamped: is released

    @property
    def held(self) -> int:
        """While clamped, its force is +-limit: its integrator, held so."""
        return self.index

    def correction(self, regime: int):
        return None

    def stamps(self, regime: int) -> list:
        if regime == 0:
            return []
        col = np.zeros(self.n_x)
        col[self.index] = 1.0
        return [(col, -self.rate)]  # the integrator stops

    def after(self, regime: int, z: np.ndarray) -> int:
        if regime:
            return 0
        return 1 if self.force @ z > 0 else 2

    def guard(self, regime: int) -> tuple:
        if regime == 0:
            return 3, self.force, self.force, self.limit, 0.0
        row = self.gain * self.rate if regime == 1 else -self.gain * self.rate
        return 0, row, row, 0.0, 0.0

    def reported(self, regimes: np.ndarray, zs: np.ndarray) -> np.ndarray:
        return self.force @ zs
