"""A state-space model with named states, inputs and outputs.

From the second-order model M q'' + C q' + K q = F0 u + F1 u' the states are
x = [q, w] with w = q' - E u and E = M^-1 F1. That shift removes u' from the state
equation (a tyre damper is driven by the road's velocity); with no damper to a
moving ground E = 0 and w is the velocity. Outputs that need the road's velocity
(the acceleration of an axle with a tyre damper, the tyre damper's force) keep it
in ``D_dot``:

    x' = A x + B u,    y = C x + D u + D_dot u'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import KW_ONLY, dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from mixervib.display import Result, esc
from mixervib.errors import SignalNameError, suggest
from mixervib.files import atomic_write
from mixervib.linear.engine import first_order
from mixervib.linear.inputs import Composite
from mixervib.lumped.assembly import SecondOrderModel
from mixervib.plotting import panels


@dataclass(frozen=True, eq=False, repr=False)
class StateSpace(Result):
    """A continuous-time linear model with names and units.

    Attributes
    ----------
    A, B, C, D, D_dot : ndarray
        State, input, output, feedthrough and input-derivative feedthrough matrices.
    states, inputs, outputs : tuple of str
        Names of the rows and columns.
    input_units, output_units : tuple of str
        SI unit of each input and output.
    composites : tuple of Composite
        The composite inputs the model declares (a road under every tyre, delayed by
        each tyre's distance at a speed; :mod:`mixervib.linear.inputs`).
    second_order : SecondOrderModel or None
        The mechanical model it came from, kept for modal analysis and checks.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    D_dot: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]
    _: KW_ONLY
    composites: tuple[Composite, ...] = ()
    second_order: SecondOrderModel | None = field(default=None, repr=False)

    def __post_init__(self):
        n, m, p = self.A.shape[0], self.B.shape[1], self.C.shape[0]
        checks = [
            ("A", self.A.shape, (n, n)), ("B", self.B.shape, (n, m)),
            ("C", self.C.shape, (p, n)), ("D", self.D.shape, (p, m)),
            ("D_dot", self.D_dot.shape, (p, m)),
        ]
        for name, shape, want in checks:
            if shape != want:
                raise ValueError(f"state-space matrix {name} has shape {shape}, expected {want}")
        for names, size, what in ((self.states, n, "states"), (self.inputs, m, "inputs"),
                                  (self.outputs, p, "outputs")):
            if len(names) != size:
                raise ValueError(f"{len(names)} {what} names for {size} {what}")

    @classmethod
    def from_second_order(
        cls, model: SecondOrderModel, input_units: Sequence[str],
        composites: Sequence[Composite] = ()
    ) -> StateSpace:
        """The state-space form of a numeric :class:`SecondOrderModel`."""
        n = len(model.dofs)
        fo = first_order(model.M, model.C, model.K, model.F0, model.F1, model.Yq, model.Yv,
                         model.Ya, model.Y0, model.Y1)
        A, B, C, D, D_dot = fo
        E = B[:n]
        suffix = "_vel" if not np.any(E) else "_w"
        states = tuple(f"{d}_disp" for d in model.dofs) + tuple(f"{d}{suffix}" for d in model.dofs)
        return cls(A, B, C, D, D_dot, states, model.inputs, model.outputs, tuple(input_units),
                   model.output_units, composites=tuple(composites), second_order=model)

    @property
    def n_dof(self) -> int:
        """Number of mechanical DOFs: the first 2 n_dof states are [q, w]."""
        if self.second_order is not None:
            return len(self.second_order.dofs)
        return self.A.shape[0] // 2

    @cached_property
    def mechanical_model(self) -> SecondOrderModel | None:
        """The second-order model of which this system is exactly the state-space form
        (perhaps with fewer inputs and outputs), else None.

        A closed loop keeps its plant's model in ``second_order`` for modal checks, but its
        matrices are no longer that model's: fast paths that work on M, C, K ask this.
        """
        so = self.second_order
        if so is None or self.A.shape[0] != 2 * len(so.dofs):
            return None
        ref = StateSpace.from_second_order(so, ("",) * len(so.inputs))
        if not (set(self.inputs) <= set(ref.inputs) and set(self.outputs) <= set(ref.outputs)):
            return None
        ii = [ref.inputs.index(i) for i in self.inputs]
        oo = [ref.outputs.index(o) for o in self.outputs]
        same = all(np.array_equal(a, b) for a, b in (
            (self.A, ref.A), (self.B, ref.B[:, ii]), (self.C, ref.C[oo]),
            (self.D, ref.D[np.ix_(oo, ii)]), (self.D_dot, ref.D_dot[np.ix_(oo, ii)])))
        return so if same else None

    # --- display ------------------------------------------------------------------
    def headline(self) -> str:
        return (f"{len(self.states)} states, {len(self.inputs)} inputs, "
                f"{len(self.outputs)} outputs")

    def summary(self) -> str:
        comp = [c.name for c in self.composites]
        return (f"{self.headline()}\nstates: {', '.join(self.states)}\ninputs: "
                f"{', '.join(self.inputs)}" + (f" (and composite: {', '.join(comp)})"
                                                if comp else "")
                + f"\noutputs: {', '.join(self.outputs)}")

    def html_table(self):
        rows = [[esc(kind), esc(", ".join(names))] for kind, names in (
            ("states", self.states), ("inputs", self.inputs),
            ("composite inputs", [c.name for c in self.composites]),
            ("outputs", self.outputs))]
        return ["signals", "names"], rows

    def poles(self) -> np.ndarray:
        """Eigenvalues of A, 1/s."""
        return np.linalg.eigvals(self.A)

    def plot(self, ax=None):
        """The poles in the complex plane (upper half)."""

        fig, (ax,) = panels(ax, 1, 1, (5.5, 4.5))
        p = self.poles()
        ax.plot(p.real, p.imag, "x", color="k")
        ax.axvline(0, color="0.6", lw=0.6)
        ax.set_xlabel("Re (1/s)")
        ax.set_ylabel("Im (rad/s)")
        ax.set_title(f"poles: {self.headline()}", fontsize=9)
        ax.grid(True, alpha=0.3)
        return fig

    # --- names --------------------------------------------------------------------
    @cached_property
    def _positions(self) -> tuple[dict, dict]:
        """Each input's and output's index (the first, were a name repeated): a lookup
        of a 49-output selection took 22 us as two scans of the names, a tenth of a small
        model's frequency response."""
        found: tuple[dict, dict] = ({}, {})
        for table, names in zip(found, (self.inputs, self.outputs), strict=True):
            for i, name in enumerate(names):
                table.setdefault(name, i)
        return found

    def _index(self, kind: str, name: str) -> int:
        table, names = ((self._positions[0], self.inputs) if kind == "input"
                        else (self._positions[1], self.outputs))
        try:
            i = table.get(name)
        except TypeError:  # an unhashable name is unknown, as any other
            i = None
        if i is None:
            raise SignalNameError(
                f"{kind} {name!r} is unknown{suggest(name, names)}; accepted: "
                f"{', '.join(names)}"
            )
        return i

    def input_index(self, name: str) -> int:
        return self._index("input", name)

    def output_index(self, name: str) -> int:
        return self._index("output", name)

    def select(self, inputs: Sequence[str] | None = None,
               outputs: Sequence[str] | None = None) -> StateSpace:
        """The same system restricted to some inputs and outputs (named)."""
        ii = [self.input_index(i) for i in (inputs or self.inputs)]
        oo = [self.output_index(o) for o in (outputs or self.outputs)]
        return StateSpace(
            self.A, self.B[:, ii], self.C[oo], self.D[np.ix_(oo, ii)],
            self.D_dot[np.ix_(oo, ii)], self.states, tuple(self.inputs[i] for i in ii),
            tuple(self.outputs[o] for o in oo), tuple(self.input_units[i] for i in ii),
            tuple(self.output_units[o] for o in oo), composites=self.composites,
            second_order=self.second_order,
        )

    # --- export -------------------------------------------------------------------
    def _require_proper(self, what: str):
        bad = [self.outputs[r] for r in np.flatnonzero(np.any(self.D_dot != 0, axis=1))]
        if bad:
            raise SignalNameError(
                f"{what}: outputs {', '.join(bad)} need the road's velocity (tyre damping); "
                "select other outputs or set the tyres' damping to 0 (c_WF = c_WR = 0 on the "
                "half-car)"
            )

    def to_control(self):
        """The system as a python-control ``StateSpace`` with its signal names."""
        try:
            import control
        except ImportError:
            raise ImportError(
                "to_control() needs python-control: pip install 'mixervib[control]'"
            ) from None
        self._require_proper("to_control")
        return control.ss(self.A, self.B, self.C, self.D, inputs=list(self.inputs),
                          outputs=list(self.outputs), states=list(self.states))

    def to_scipy(self):
        """The system as ``scipy.signal.StateSpace`` (names are lost there)."""
        from scipy import signal

        self._require_proper("to_scipy")
        return signal.StateSpace(self.A, self.B, self.C, self.D)

    def to_dict(self) -> dict:
        """JSON-ready matrices and names."""
        return {
            "states": list(self.states), "inputs": list(self.inputs),
            "outputs": list(self.outputs), "input_units": list(self.input_units),
            "output_units": list(self.output_units),
            "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
            "D": self.D.tolist(), "D_dot": self.D_dot.tolist(),
        }

    def to_mat(self, path: str | Path) -> Path:
        """Write A, B, C, D, D_dot and the names to a MATLAB ``.mat`` file, atomically."""
        from scipy.io import savemat

        data = {k: np.asarray(v) for k, v in self.to_dict().items()
                if k in ("A", "B", "C", "D", "D_dot")}
        for k in ("states", "inputs", "outputs"):
            data[k] = np.array(getattr(self, k), dtype=object)
        return atomic_write(path, lambda f: savemat(f, data))

