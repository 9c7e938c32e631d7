"""What the FE truck is built from: a list of axles, the engine, the seat, an optional
sprung cab and the body with its drum, from the half-car's parameters or from a planar
vehicle file (any number of axles).

x is forward from the body's centre of gravity (the sprung body with its payload, and
for the half-car its cab), as the half-car's G. Each lumped DOF the FE slice can show is
a *region*: the parts whose motion it is, a point (an axle, the engine, the seat: their
mass-weighted mean vertical displacement) or a rigid body (bounce and pitch about its
centre: the body, a sprung cab).

A tandem on a walking beam or trunnion (an axle hung from a rigid part that is not the
body) has no beam in the FE slice: each axle gets its own leaf, of the series stiffness
of its spring and its share (by spring rate) of the beam's mounting, and its share of the
beam's mass. The bogie's own DOFs have no region, and the mode comparison leaves them
out (:func:`mixervib.fem.compare.compare`).
"""

from __future__ import annotations

from dataclasses import dataclass

from mixervib.errors import AnalysisInputError


@dataclass(frozen=True)
class FEAxle:
    """One axle of the FE slice: its name (parts are named after it), x (m), tyre and
    leaf stiffness (N/m), unsprung mass (kg) and the lumped DOF it is."""

    name: str
    x_m: float
    k_tyre: float
    k_spring: float
    mass_kg: float
    dof: str


@dataclass(frozen=True)
class FECab:
    """A sprung cab: its mass (kg), its mounts (x m, k N/m) and its DOFs (bounce,
    pitch)."""

    mass_kg: float
    mounts: tuple[tuple[float, float], ...]
    dofs: tuple[str, str]
    x_m: float = 0.0  # its centre of gravity


@dataclass(frozen=True)
class TruckLayout:
    """Everything :func:`mixervib.fem.truck.truck_boxes` needs (SI)."""

    axles: tuple[FEAxle, ...]
    engine: tuple[float, float, float]  # mass kg, x m, mount stiffness N/m
    seat: tuple[float, float, float]  # mass kg, x m, suspension stiffness N/m
    body_mass_kg: float  # the sprung body with its payload (and, without a cab, the cab)
    payload_kg: float
    cab: FECab | None = None
    body_dofs: tuple[str, str] = ("body_bounce", "body_pitch")
    engine_dof: str = "engine"
    name: str = "half-car"
    blocks_for_thin_leaves: bool = False  # a vehicle's soft springs: blocks (truck.py)

    @property
    def front_x_m(self) -> float:
        return max(a.x_m for a in self.axles)

    @property
    def rear_x_m(self) -> float:
        return min(a.x_m for a in self.axles)


def halfcar_layout(p) -> TruckLayout:
    """The half-car's parameters as a layout (the FE truck of the paper)."""
    return TruckLayout(
        (FEAxle("front", p.L_F, p.k_WF, p.k_F, p.m_F, "front_axle"),
         FEAxle("rear", -p.L_R, p.k_WR, p.k_R, p.m_R, "rear_axle")),
        (p.m_M, p.engine_position, p.k_M), (p.m_P, p.seat_position, p.k_P), p.m_V, p.m_C)


def vehicle_layout(car) -> TruckLayout:
    """A planar vehicle file as a layout: its axles (tyre and spring), its engine, seat and
    (a rigid part carrying the seat) cab, the body with the payload, one line of error
    where the vehicle has a part the FE slice cannot build."""
    spec = car.spec
    if spec.spatial:
        raise AnalysisInputError(f"the FE slice is planar; {spec.name} is spatial; accepted: a "
                                 "planar vehicle (mixer-6x4 for mixer-6x4-3d)")
    coef = car.coefficients
    cg = _centres(car)
    body = _only(spec, "body", "rigid")
    x0 = cg[body.name]
    links = {(k.part, k.type): k for k in spec.links}
    axles = tuple(_axle(car, p, links, coef, x0) for p in spec.parts if p.type == "axle")
    engine = _only(spec, "engine", "mass")
    seat = spec.part("seat")
    cab = spec.part(seat.parent) if seat.parent and seat.parent != body.name else None
    return TruckLayout(
        axles, (coef[f"m_{engine.name}"], cg[engine.name] - x0,
                _stiffness(spec, engine.name)),
        (coef["m_seat"], cg["seat"] - x0, _stiffness(spec, "seat")),
        coef[f"m_{body.name}"], car.load_cases().get(car.load_case, 0.0) if car.payload_kg
        is None else car.payload_kg,
        None if cab is None else FECab(coef[f"m_{cab.name}"], tuple(
            (float(car.spec.values[k.x_param]) - x0, float(car.spec.values[f"{k.name}.k"]))
            for k in spec.links if k.part == cab.name and k.type == "link"),
            cab.dofs(False)[:2], cg[cab.name] - x0),
        body.dofs(False)[:2], engine.dofs(False)[0], spec.name, True)


def _centres(car) -> dict[str, float]:
    from mixervib.vehicles import resolve

    c = resolve.centres(car.spec, car.spec.values, car.load_case, car.payload_kg)
    return {name: float(v["x"]) for name, v in c.items()}


def _only(spec, name: str, kind: str):
    parts = [p for p in spec.parts if p.name == name]
    if not parts or parts[0].type != kind:
        raise AnalysisInputError(f"the FE slice needs a {kind} part named {name!r} in "
                                 f"{spec.name}; accepted: a vehicle with body (rigid), engine "
                                 "(mass) and seat (mass)")
    return parts[0]


def _stiffness(spec, part: str) -> float:
    """The total stiffness of the links that hang ``part`` from its parent, N/m."""
    return float(sum(spec.values[f"{k.name}.k"] for k in spec.links
                     if k.part == part and k.type == "link"))


def _axle(car, p, links, coef, x0) -> FEAxle:
    spec = car.spec
    tyre, spring = links.get((p.name, "tyre")), links.get((p.name, "link"))
    if tyre is None or spring is None:
        raise AnalysisInputError(f"axle {p.name} of {spec.name} needs a tyre and a spring for "
                                 "the FE slice")
    k_s, mass = float(spec.values[f"{spring.name}.k"]), coef[f"m_{p.name}"]
    parent = spec.part(p.parent) if p.parent else None
    if parent is not None and parent.name != "body":  # a bogie beam: its share, in series
        sisters = [links[(q.name, "link")] for q in spec.parts if q.parent == parent.name
                   and (q.name, "link") in links]
        total = sum(float(spec.values[f"{s.name}.k"]) for s in sisters)
        k_mount = _stiffness(spec, parent.name) * k_s / total
        k_s = 1.0 / (1.0 / k_s + 1.0 / k_mount)
        mass += coef[f"m_{parent.name}"] * float(spec.values[f"{spring.name}.k"]) / total
    x = float(spec.values[tyre.x_param]) - x0
    return FEAxle(tyre.label, x, float(spec.values[f"{tyre.name}.k"]), k_s, mass, p.dofs(False)[0])


@dataclass(frozen=True)
class Region:
    """Parts of the FE slice that move as one lumped DOF (``dofs`` of one name) or as a
    rigid body (bounce and pitch about ``x_m``)."""

    parts: tuple[str, ...]
    dofs: tuple[str, ...]
    x_m: float = 0.0


def regions(L: TruckLayout) -> dict[str, Region]:
    """The regions of the FE slice built from ``L``, by name."""
    out = {a.dof: Region((f"{a.name} axle", f"{a.name} axle pad"), (a.dof,)) for a in L.axles}
    out[L.engine_dof] = Region(("engine",), (L.engine_dof,))
    out["seat"] = Region(("seat",), ("seat",))
    body = ("chassis rail", "drum") + (("cab",) if L.cab is None else ())
    out["body"] = Region(body, L.body_dofs)
    if L.cab is not None:
        out["cab"] = Region(("cab",), L.cab.dofs, L.cab.x_m)
    return out
