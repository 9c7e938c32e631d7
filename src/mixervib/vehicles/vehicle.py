"""Any truck from a vehicle file, as the model object every analysis takes."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from mixervib.display import esc, fmt, table
from mixervib.errors import ParameterError, suggest
from mixervib.vehicles import resolve
from mixervib.vehicles.base import Tyre, VehicleModel
from mixervib.vehicles.builder import vehicle_components
from mixervib.vehicles.quantities import QUANTITIES, STEMS, split_key
from mixervib.vehicles.spec import VehicleSpec

VARIED_STEMS = ("mass", "pitch_inertia", "roll_inertia", "k", "c", "k_roll")
"""The numbers a robustness study varies: masses, inertias, stiffnesses, dampings."""


def check_changes(spec: VehicleSpec, changes: dict) -> dict:
    """``changes`` (dotted name, or the file's key with its unit, -> number) as checked SI
    values, or one :class:`ParameterError` line."""
    out = {}
    for key, raw in changes.items():
        name, factor = key, 1.0
        if key not in spec.values:
            head, _, last = key.rpartition(".")
            split = split_key(last)
            if split is None or f"{head}.{split[0]}" not in spec.values:
                raise ParameterError(f"{key!r} is not a number of {spec.name}"
                                     f"{suggest(key, spec.values)}; accepted: "
                                     f"{', '.join(sorted(spec.values)[:8])}, ... (mixervib "
                                     f"params --vehicle {spec.name} lists them)")
            name = f"{head}.{split[0]}"
            factor = QUANTITIES[STEMS[split[0]][0]].si_value(1.0, split[1])
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise ParameterError(f"{key} = {raw!r}; accepted: a number")
        info = spec.info[name]
        q = QUANTITIES[info.quantity]
        value = float(raw) * factor
        if not q.ok(value):
            raise ParameterError(f"{name} = {raw!r} {info.unit}; accepted: {q.accepted()}")
        out[name] = value
    return out


class Vehicle(VehicleModel):
    """A vehicle described by a file (:mod:`mixervib.vehicles.reader`).

    Parameters
    ----------
    spec : VehicleSpec
    load_case : str, optional
        One of the payload's load cases (default: the file's).
    payload_kg : float, optional
        The payload's mass instead of a named load case, kg.
    """

    def __init__(self, spec: VehicleSpec, *, load_case: str | None = None,
                 payload_kg: float | None = None):
        cases = self.load_case_names(spec)
        if load_case is not None and load_case not in cases:
            accepted = ", ".join(cases) if cases else "none (this vehicle carries no payload)"
            raise ParameterError(f"load case {load_case!r} is unknown"
                                 f"{suggest(load_case, cases)}; accepted: {accepted}")
        if payload_kg is not None:
            q = QUANTITIES["payload"]
            if not spec.payloads:
                raise ParameterError(f"{spec.name} carries no payload; --concrete-kg needs a "
                                     "[PART.payload] table")
            if isinstance(payload_kg, bool) or not isinstance(payload_kg, int | float) \
                    or not q.ok(float(payload_kg)):
                raise ParameterError(f"payload = {payload_kg!r} kg; accepted: "
                                     f"{q.accepted()}")
        self.spec = spec
        self.load_case = load_case or spec.load_case
        self.payload_kg = None if payload_kg is None else float(payload_kg)

    @staticmethod
    def load_case_names(spec: VehicleSpec) -> tuple[str, ...]:
        return spec.payloads[0].load_cases if spec.payloads else ()

    # --- what it is ------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def kind(self) -> str:
        return self.spec.kind

    def __repr__(self) -> str:
        return (f"<Vehicle {self.name}: {self.kind}, {len(self.dofs)} DOFs, "
                f"{self.axle_count} axles, {self.total_mass:.6g} kg"
                + (f", load case {self.load_case}" if self.load_case else "") + ">")

    @cached_property
    def coefficients(self) -> dict:
        """Every coefficient of the model, SI (see :mod:`mixervib.vehicles.resolve`)."""
        return resolve.coefficients(self.spec, None, self.load_case, self.payload_kg)

    @cached_property
    def components(self):
        return vehicle_components(self.spec, self.coefficients)

    def tyres(self) -> list[Tyre]:
        pos = [(k, resolve.item_position(self.spec, k, self.spec.values))
               for k in self.spec.links if k.type == "tyre"]
        front = max(float(x) for _, (x, _) in pos)
        return [Tyre(k.input, float(x), front - float(x), k.side, float(y))
                for k, (x, y) in pos]

    def tyre_behind_m(self, values: dict, n: int) -> np.ndarray:
        """(n, tyres) distances of the tyres behind the foremost, m (in the order of
        :meth:`tyres`), for ``n`` variants with ``values`` (dotted names) changed."""
        vals = {**self.spec.values, **{k: np.asarray(v, dtype=float)
                                       for k, v in values.items()}}
        x = np.stack([np.broadcast_to(np.asarray(resolve.item_position(self.spec, k, vals)[0],
                                                 dtype=float), (n,))
                      for k in self.spec.links if k.type == "tyre"], axis=1)
        return x.max(axis=1, keepdims=True) - x

    def tyre_parts(self) -> dict[str, str]:
        return {k.input: k.part for k in self.spec.links if k.type == "tyre"}

    def hangs(self, spring) -> bool:
        axles = {p.name for p in self.spec.parts if p.type == "axle"}
        link = next((k for k in self.spec.links if k.key == spring.name), None)
        return link is not None and link.type == "link" and link.part in axles

    @property
    def legs(self) -> tuple[str, ...]:
        """The actuator legs (their labels): IFF and skyhook act on any of them."""
        return tuple(k.label for k in self.spec.links if k.actuator)

    # --- its numbers -----------------------------------------------------------------
    def parameters(self) -> dict[str, float]:
        """Every number of the file by dotted name, SI."""
        return dict(self.spec.values)

    def replace(self, **changes) -> Vehicle:
        """The same vehicle with numbers changed (dotted names as keyword arguments are
        awkward: pass a dict, ``v.replace(**{"steer.tyre.k": 1.2e6})``)."""
        return self.with_values(changes)

    def with_values(self, changes: dict) -> Vehicle:
        spec = self.spec.with_values(check_changes(self.spec, changes))
        return Vehicle(spec, load_case=self.load_case, payload_kg=self.payload_kg)

    def load_cases(self) -> dict[str, float]:
        """Payload mass (kg) of each named load case."""
        return {c: float(sum(self.spec.values[f"{p.path}.load_cases.{c}"]
                             for p in self.spec.payloads))
                for c in self.load_case_names(self.spec)}

    def at_load_case(self, name: str) -> Vehicle:
        return Vehicle(self.spec, load_case=name)

    def with_payload(self, kg: float) -> Vehicle:
        return Vehicle(self.spec, load_case=self.load_case, payload_kg=kg)

    def varied(self) -> tuple[str, ...]:
        return tuple(n for n, i in self.spec.info.items() if i.stem in VARIED_STEMS
                     and i.role != "payload" and self.spec.values[n] > 0)

    def coefficient_env(self, values: dict, n: int) -> dict:
        """The coefficients of ``n`` variants, ``values`` (dotted name -> array) changed."""
        arrays = resolve.as_arrays({k: np.asarray(v, dtype=float) for k, v in values.items()},
                                   n)
        coef = resolve.coefficients(self.spec, arrays, self.load_case, self.payload_kg)
        return resolve.as_arrays(coef, n)

    @property
    def seat_damping(self) -> str | None:
        """The dotted name of the seat's damping (the passive optimum varies it)."""
        return next((f"{k.name}.c" for k in self.spec.links if k.part == "seat"
                     and f"{k.name}.c" in self.spec.values), None)

    def leg_part(self, leg: str) -> str:
        """The part an actuator leg moves (its upper end)."""
        return next((k.part for k in self.spec.links if k.actuator and k.label == leg),
                    "seat")

    def seat_stiffness(self) -> float:
        """The seat suspension's stiffness, N/m (all its links)."""
        return float(sum(self.spec.values[f"{k.name}.k"] for k in self.spec.links
                         if k.part == "seat" and k.type == "link"))

    def seat_mass(self) -> float:
        return float(self.spec.values["seat.mass"])

    def geometry(self) -> dict:
        """What a side view draws: each part's centre (x, z; z None where the file has
        none), the span of its items along x, and its bounce and pitch DOFs."""
        cg = resolve.centres(self.spec, self.spec.values, self.load_case, self.payload_kg)
        out = []
        for p in self.spec.parts:
            xs = [float(cg[p.name]["x"])]
            for k in self.spec.links:
                if p.name in (k.part, k.parent) and k.type != "anti_roll_bar":
                    xs.append(float(resolve.item_position(self.spec, k, self.spec.values)[0]))
            dofs = p.dofs(self.spatial)
            z = cg[p.name]["z"]
            out.append({"name": p.name, "type": p.type, "x_m": float(cg[p.name]["x"]),
                        "span_m": (min(xs), max(xs)), "z_m": None if z is None else float(z),
                        "bounce": dofs[0], "pitch": dofs[1] if p.type == "rigid" else None})
        return {"parts": out}

    @property
    def spatial(self) -> bool:
        return self.spec.spatial

    def description(self) -> dict[str, str]:
        return {n: i.description for n, i in self.spec.info.items()}

    # --- display ---------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "dofs": len(self.dofs),
                "axles": self.axle_count, "total_mass_kg": self.total_mass,
                "load_case": self.load_case, "payload_kg": self.payload_kg,
                "description": self.spec.description}

    def summary(self) -> str:
        s = self.spec
        lines = [repr(self), f"  {s.description}" if s.description else "",
                 f"  origin: {s.origin}" if s.origin else "",
                 f"  parts: {', '.join(f'{p.name} ({p.type})' for p in s.parts)}",
                 f"  inputs: {', '.join(self.model.inputs)}",
                 f"  actuator legs: {', '.join(self.legs) or 'none'}"]
        return "\n".join(x for x in lines if x)

    def _repr_html_(self) -> str:
        rows = [(esc(n), fmt(v, 6), esc(self.spec.info[n].unit),
                 esc(self.spec.info[n].description)) for n, v in self.spec.values.items()]
        return (f"<div><p><b>Vehicle</b>: {esc(repr(self))}</p>"
                f"{table(('parameter', 'value', 'unit', 'what'), rows)}</div>")
