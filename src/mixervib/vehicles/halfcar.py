"""The half-car as a model object: parameters in, components, M, C, K and the state space
out (cached), with the half-car's geometry and statics."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from mixervib.lumped.components import Component
from mixervib.lumped.halfcar import (
    DOFS,
    G_STANDARD,
    INPUT_UNITS,
    SIGNAL_DESCRIPTIONS,
    halfcar_components,
)
from mixervib.params import HalfCarParams, load_params
from mixervib.params.loading import LOAD_CASES, load_case, with_concrete
from mixervib.vehicles.base import Tyre, VehicleModel

VARIED = ("m_F", "m_R", "m_M", "m_P", "m_V", "J", "k_F", "c_F", "k_R", "c_R", "k_WF", "k_WR",
          "k_M", "c_M", "k_P", "c_P")
"""Every mass, inertia, stiffness and damping of the half-car (lengths are kept)."""


class HalfCar(VehicleModel):
    """The truck-mixer half-car for one parameter set.

    Parameters
    ----------
    params : HalfCarParams or str
        The truck, SI units, or the name of a preset (``"paper"``, ``"typical"``).

    Examples
    --------
    >>> from mixervib import HalfCar, load_params
    >>> car = HalfCar(load_params(preset="typical"))
    >>> car.dofs[3]
    'seat'
    """

    dofs = DOFS
    signal_descriptions = SIGNAL_DESCRIPTIONS
    name = "half-car"
    legs = ("seat",)
    seat_damping = "c_P"

    def __init__(self, params: HalfCarParams | str):
        if isinstance(params, str):
            params = load_params(preset=params)
        if not isinstance(params, HalfCarParams):
            raise TypeError(f"params must be HalfCarParams or a preset name, not "
                            f"{type(params).__name__}")
        self.params = params

    def __repr__(self) -> str:
        p = self.params
        return (f"<HalfCar: 6 DOFs, {p.total_mass:.6g} kg ({p.m_C:.6g} kg of concrete), "
                f"wheelbase {p.wheelbase:.4g} m>")

    @cached_property
    def components(self) -> list[Component]:
        return halfcar_components(self.params)

    @property
    def wheelbase_m(self) -> float:
        return self.params.wheelbase

    def input_unit(self, name: str) -> str:
        return INPUT_UNITS[name]

    def tyres(self) -> list[Tyre]:
        """The front tyres at L_F ahead of G, the rear ones a wheelbase behind."""
        p = self.params
        return [Tyre("road_front", p.L_F, 0.0), Tyre("road_rear", -p.L_R, p.wheelbase)]

    def tyre_parts(self) -> dict[str, str]:
        return {"road_front": "front_axle", "road_rear": "rear_axle"}

    def tyre_behind_m(self, values: dict, n: int) -> np.ndarray:
        """(n, 2) distances of the tyres behind the foremost, m, for ``n`` variants with
        ``values`` changed (the wheelbase L_F + L_R)."""
        p = self.params
        lf, lr = (np.broadcast_to(np.asarray(values.get(k, getattr(p, k)), dtype=float),
                                  (n,)) for k in ("L_F", "L_R"))
        return np.stack([np.zeros(n), lf + lr], axis=1)

    def hangs(self, spring) -> bool:
        return spring.name.endswith("suspension")

    # --- its numbers (the protocol every vehicle keeps) -----------------------------
    def parameters(self) -> dict[str, float | None]:
        return self.params.to_dict()

    def with_values(self, changes: dict) -> HalfCar:
        return HalfCar(self.params.replace(**changes))

    def load_cases(self) -> dict[str, float]:
        return dict(LOAD_CASES)

    @property
    def load_case(self) -> str | None:
        return next((n for n, kg in LOAD_CASES.items() if kg == self.params.m_C), None)

    def at_load_case(self, name: str) -> HalfCar:
        return HalfCar(load_case(self.params, name))

    def with_payload(self, kg: float) -> HalfCar:
        return HalfCar(with_concrete(self.params, kg))

    def varied(self) -> tuple[str, ...]:
        return VARIED

    def leg_part(self, leg: str) -> str:
        return "seat"

    def seat_stiffness(self) -> float:
        return self.params.k_P

    def seat_mass(self) -> float:
        return self.params.m_P

    def coefficient_env(self, values: dict, n: int) -> dict:
        """The symbols of the symbolic model for ``n`` variants, ``values`` changed."""
        base = self.params.to_dict(resolved=True)
        env = {k: (np.asarray(values[k], dtype=float) if k in values else np.full(n, v))
               for k, v in base.items() if v is not None}
        if "L_PM" in values:
            env.setdefault("L_P", env["L_PM"])
        return env

    def static_deflection(self, g: float = G_STANDARD) -> dict[str, float]:
        """Static displacement of every DOF under gravity, m (rad for pitch).

        Solves K q = -M r g with r = 1 for each translation, 0 for the pitch: the
        weights act downward, G is the body's centre of gravity.
        """
        return super().static_deflection(g)

    def geometry(self) -> dict[str, float]:
        """Positions ahead of G (m) of the points drawn in mode-shape plots."""
        p = self.params
        return {"front_axle": p.L_F, "rear_axle": -p.L_R, "engine": p.engine_position,
                "seat": p.seat_position, "drum": p.L_D}
