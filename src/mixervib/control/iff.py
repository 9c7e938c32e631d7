"""Integral Force Feedback (IFF) of an actuator leg, the way Preumont means it.

A force sensor and an actuator sit in a leg, collocated: the seat's (the default, the
paper's), or any leg a vehicle file names, a cab mount for instance. The actuator force
F_a acts upward on the leg's part and downward on what it rests on (the model input
``<leg>_actuator``: ``seat_actuator``). The sensor reads F, the force the leg applies to
its part, upward positive:

- ``total``: spring, damper and actuator (output ``<leg>_leg_force``), Preumont's IFF;
- ``passive``: spring and damper only (output ``<leg>_passive_force``), the paper's eq. 9.

The controller is F_a = -g/(s + omega_i) F with g > 0 (the paper's eq. 10 for
omega_i = 0; a pseudo-integrator, as built in practice, for omega_i > 0). Its state
xi (named ``iff_integrator``, N s) obeys xi' = -omega_i xi + F and F_a = -g xi.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mixervib.checks import within
from mixervib.errors import AnalysisInputError, suggest
from mixervib.linear.feedback import Controller, feedback, feedback_matrices
from mixervib.linear.statespace import StateSpace

SENSOR_OUTPUTS = {"total": "seat_leg_force", "passive": "seat_passive_force"}
"""The seat leg's sensor outputs; another leg's are ``<leg>_leg_force`` and so on."""
SENSOR_SUFFIXES = {"total": "leg_force", "passive": "passive_force"}
ACTUATOR_INPUT = "seat_actuator"
INTEGRATOR_STATE = "iff_integrator"
ACTUATOR_OUTPUT = "actuator_force"
GAIN_MAX = 1.0e9
"""Largest |g| accepted, rad/s: a million times a seat mode; beyond it the integrator's
pole outruns any controller that can be built, and the eigenvalues their precision."""
LEAK_MAX = 1.0e6
"""Largest leak omega_i accepted, rad/s."""


@dataclass(frozen=True)
class IFFController:
    """An IFF controller: F_a = -gain / (s + leak_rad_s) * F.

    Parameters
    ----------
    gain : float
        g in rad/s (1/s), >= 0. The sign convention makes g > 0 the damping direction
        for the ``total`` sensor; ``passive`` may be given a negative gain to study it.
    sensor : {"total", "passive"}
        Which leg force is fed back (see the module docstring).
    leak_rad_s : float
        omega_i of the pseudo-integrator, rad/s; 0 for the pure integrator.
    leg : str
        The actuator leg (``seat``, or a vehicle file's, e.g. ``cab_rear_mount``).
    """

    gain: float
    sensor: str = "total"
    leak_rad_s: float = 0.0
    leg: str = "seat"

    def __post_init__(self):
        if self.sensor not in SENSOR_OUTPUTS:
            raise AnalysisInputError(
                f"sensor = {self.sensor!r}; accepted: {', '.join(SENSOR_OUTPUTS)}"
            )
        lower = 0.0 if self.sensor == "total" else -GAIN_MAX
        object.__setattr__(self, "gain", within("gain", self.gain, lower, GAIN_MAX, "rad/s"))
        object.__setattr__(self, "leak_rad_s", within("leak", self.leak_rad_s, 0.0, LEAK_MAX,
                                                      "rad/s"))

    @property
    def sensor_output(self) -> str:
        return f"{self.leg}_{SENSOR_SUFFIXES[self.sensor]}"

    @property
    def actuator_input(self) -> str:
        return f"{self.leg}_actuator"

    def controller(self) -> Controller:
        """The loop's controller for :func:`~mixervib.linear.feedback.feedback`: the
        integrator state xi' = -omega_i xi + F, F_a = -g xi."""
        return iff_controller(self.gain, self.leak_rad_s)

    def describe(self) -> str:
        ctrl = "g/s" if self.leak_rad_s == 0 else f"g/(s + {self.leak_rad_s:g})"
        where = "" if self.leg == "seat" else f" on the {self.leg} leg"
        return f"IFF ({self.sensor} force){where}, F_a = -{ctrl} F, g = {self.gain:g} rad/s"


@dataclass(frozen=True, eq=False)
class LoopMatrices:
    """The plant seen by the controller: x' = A x + b F_a + B u, F = c x + d F_a + D u."""

    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float
    B: np.ndarray
    D: np.ndarray


def check_leg(ss: StateSpace, leg: str) -> None:
    """A one-line error unless ``ss`` has the actuator leg ``leg``."""
    legs = [i.removesuffix("_actuator") for i in ss.inputs if i.endswith("_actuator")]
    if leg not in legs:
        raise AnalysisInputError(f"leg {leg!r} is not an actuator leg of this vehicle"
                                 f"{suggest(leg, legs)}; accepted: {', '.join(legs) or 'none'}"
                                 " (a link with actuator = true in the vehicle file)")


def loop_matrices(ss: StateSpace, sensor: str = "total", leg: str = "seat") -> LoopMatrices:
    """Actuator column and sensor row of ``ss`` for the chosen sensor of ``leg``."""
    check_leg(ss, leg)
    a = ss.input_index(f"{leg}_actuator")
    s = ss.output_index(f"{leg}_{SENSOR_SUFFIXES[sensor]}")
    if np.any(ss.D_dot[s]):
        raise AnalysisInputError(f"sensor {ss.outputs[s]!r} needs input derivatives")
    return LoopMatrices(ss.A, ss.B[:, a], ss.C[s], float(ss.D[s, a]), ss.B, ss.D[s])


def iff_controller(gain, leak_rad_s=0.0) -> Controller:
    """F_a = -g / (s + omega_i) F as a :class:`Controller` (``gain`` and ``leak_rad_s``
    numbers, or arrays of one per variant)."""
    g = np.asarray(gain, dtype=float)
    leak = np.broadcast_to(np.asarray(leak_rad_s, dtype=float), g.shape)
    one = np.ones(g.shape + (1, 1))
    return Controller(-leak[..., None, None] * one, one.copy(), -g[..., None, None] * one,
                      np.zeros(g.shape + (1, 1)), (INTEGRATOR_STATE,), ACTUATOR_OUTPUT)


def closed_loop(ss: StateSpace, controller: IFFController) -> StateSpace:
    """The closed loop as a StateSpace with the integrator state ``iff_integrator``.

    The inputs are those of ``ss``; the leg's actuator input stays as a disturbance force
    added to the controller's. The outputs are those of ``ss`` plus
    ``actuator_force`` (F_a, N). One :func:`~mixervib.linear.feedback.feedback` makes it.
    """
    loop_matrices(ss, controller.sensor, controller.leg)  # the sensor's checks
    return feedback(ss, controller.sensor_output, controller.actuator_input,
                    controller.controller())


def closed_loop_matrix(lm: LoopMatrices, gain: float, leak_rad_s: float = 0.0) -> np.ndarray:
    """The closed-loop state matrix for one gain (the root locus's workhorse): the same
    :func:`~mixervib.linear.feedback.feedback_matrices`, on the loop's own column and row."""
    return feedback_matrices(lm.A, lm.b[:, None], lm.c[None, :], np.array([[lm.d]]), 0, 0,
                             iff_controller(gain, leak_rad_s))[0]


def closed_loop_affine(lm: LoopMatrices, leak_rad_s: float = 0.0
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(A0, E) with ``closed_loop_matrix(lm, g, leak_rad_s) == A0 + g * E`` for every gain g,
    bit for bit, for the root locus's thousands of gains (an add instead of the whole
    loop). The IFF controller has no direct term, so the gain enters only the actuator's
    column (-g b) and the integrator's corner (-omega_i - g d); both matrices come from
    :func:`closed_loop_matrix` itself: A0 at g = 0, E the leak-free loop at g = 1 minus g
    = 0 (exact: they differ only where the g = 0 entries are zero). Tested."""
    A0 = closed_loop_matrix(lm, 0.0, leak_rad_s)
    return A0, closed_loop_matrix(lm, 1.0) - closed_loop_matrix(lm, 0.0)


def loop_zeros(lm: LoopMatrices, tol: float = 1e-9) -> np.ndarray:
    """Finite zeros of the sensor-over-actuator transfer function F / F_a, 1/s."""
    if abs(lm.d) > tol * max(1.0, np.abs(lm.c).max()):
        return np.linalg.eigvals(lm.A - np.outer(lm.b, lm.c) / lm.d)
    from scipy import linalg

    n = lm.A.shape[0]
    pencil_a = np.block([[lm.A, lm.b[:, None]], [lm.c[None, :], np.zeros((1, 1))]])
    pencil_e = np.zeros((n + 1, n + 1))
    pencil_e[:n, :n] = np.eye(n)
    ev = linalg.eigvals(pencil_a, pencil_e)
    return ev[np.isfinite(ev) & (np.abs(ev) < 1e12)]
