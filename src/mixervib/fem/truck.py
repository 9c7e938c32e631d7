"""The truck mixer as a finite element model, driven by the same parameters as the half-car
or by a planar vehicle file (any number of axles, a sprung cab; :mod:`mixervib.fem.layout`).

A slice of the truck, 3-D tetrahedra with the lateral displacement held at zero (the
paper's "vertical translation and rotation about the lateral axis" only), x forward
from the body's centre of gravity G, z up from the ground:

- tyres: elastic blocks whose stiffness in compression is k_WF, k_WR (Poisson's ratio
  0, so that k = E A / h exactly); fixed on the ground at the contact patches;
- axles: steel blocks carrying m_F, m_R;
- leaf springs: one steel leaf per axle, loaded at mid-span by the axle through a pad
  and hung from the chassis rail at its ends by bonded hangers, its thickness sized so
  that a beam clamped at both ends has the preset's k_F, k_R (192 E I / l^3); on a
  vehicle file, a spring whose leaf would be thinner than ``min_leaf_thickness_m`` (a
  real truck's soft multi-leaf pack as one leaf: millimetres thin, and a mesh of millions
  of elements) is an elastic block of its stiffness instead, and its stress is not a
  leaf's (the half-car presets keep their leaves);
- chassis rail, cab (walls and floor), drum: the body. The drum (shell and concrete)
  is stiff (ten times steel's modulus) and carries m_C plus its shell; the rail's
  density makes up m_V, and the drum sits where the body's centre of gravity falls at G;
- engine on two mount blocks (stiffness k_M), seat on a seat block (k_P), on the cab
  floor and the rail; a vehicle's sprung cab on blocks of its mounts' stiffness.

Where a lumped value cannot be reproduced exactly by a block (shear of a thick leaf,
the hangers in series, the flexibility of the rail), the FE model says so through
its own modes and through the comparison with the lumped model; nothing is tuned to
hit the paper's numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mixervib.errors import ParameterError, suggest
from mixervib.fem.layout import FECab, TruckLayout, halfcar_layout, regions, vehicle_layout
from mixervib.fem.mesh import Box, FEMesh, Material, check_elements, mesh_boxes
from mixervib.params.schema import HalfCarParams

SPRING_STEEL = Material("spring steel", 2.07e11, 0.3, 7850.0, 1.3e9)
"""Leaf spring steel; its strength is the paper's 1,300 MPa."""
STEEL = Material("structural steel", 2.07e11, 0.3, 7850.0, 3.55e8)


@dataclass(frozen=True)
class TruckFEParams:
    """Dimensions of the FE slice that the half-car's parameters do not give (m, kg)."""

    width_m: float = 0.5
    tyre_height_m: float = 0.45
    tyre_length_m: float = 0.5
    axle_height_m: float = 0.15
    axle_length_m: float = 0.6
    pad_length_m: float = 0.16
    pad_height_m: float = 0.05
    leaf_span_m: float = 1.4
    hanger_length_m: float = 0.08
    hanger_height_m: float = 0.1
    rail_height_m: float = 0.3
    mount_height_m: float = 0.1
    engine_length_m: float = 0.8
    engine_height_m: float = 0.5
    seat_block_height_m: float = 0.2
    seat_length_m: float = 0.5
    seat_height_m: float = 0.3
    cab_mass_kg: float = 1500.0
    drum_shell_kg: float = 2500.0
    drum_length_m: float = 4.0
    drum_height_m: float = 1.6
    mesh_size_m: float = 0.1
    min_leaf_thickness_m: float = 0.03  # a vehicle's softer spring is an elastic block


def fe_params_from_toml(text: str, source: str) -> TruckFEParams:
    """The ``[fem]`` table of a parameter file as TruckFEParams (defaults for the rest)."""
    import math
    import tomllib
    from dataclasses import fields


    try:
        table = tomllib.loads(text).get("fem", {})
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{source}: not valid TOML: {exc}") from None
    names = [f.name for f in fields(TruckFEParams)]
    values = {}
    for key, value in table.items():
        if key not in names:
            raise ParameterError(f"{source}: unknown FE parameter {key!r}{suggest(key, names)}; "
                                 f"valid names: {', '.join(names)}")
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not ok or not math.isfinite(value) or value <= 0:
            raise ParameterError(f"{source}: FE parameter {key} = {value!r}; accepted: a "
                                 "number > 0 (m or kg)")
        if key.endswith("_m") and value > 20:
            raise ParameterError(f"{source}: FE parameter {key} = {value!r} m is out of range"
                                 f" ({value:g} looks like millimetres: {value / 1000:g} m)")
        values[key] = float(value)
    return TruckFEParams(**values)


def fe_params_toml(f: TruckFEParams | None = None) -> str:
    """The ``[fem]`` table with every FE dimension, for a parameter file."""
    from dataclasses import fields

    f = f or TruckFEParams()
    lines = ["[fem]  # the FE slice's own dimensions (m) and masses (kg); see docs/fem.md"]
    lines += [f"{fl.name} = {getattr(f, fl.name)!r}" for fl in fields(f)]
    return "\n".join(lines) + "\n"


def _block(name, x0, x1, z0, z1, mass_kg, E, nu, width, size=None, strength=None):
    """A box of the given mass (kg; None: a massless link, 1 kg/m^3); steel-stiff blocks get
    structural steel's strength."""
    vol = (x1 - x0) * (z1 - z0) * width
    if strength is None and E >= STEEL.E:
        strength = STEEL.strength
    rho = 1.0 if mass_kg is None else mass_kg / vol
    return Box(name, x0, x1, z0, z1, Material(name, E, nu, rho, strength), size)


def truck_layout(truck) -> TruckLayout:
    """A layout from the half-car's parameters, a vehicle (planar, any number of axles)
    or a layout."""
    if isinstance(truck, TruckLayout):
        return truck
    if isinstance(truck, HalfCarParams):
        return halfcar_layout(truck)
    if hasattr(truck, "params"):  # a HalfCar
        return halfcar_layout(truck.params)
    return vehicle_layout(truck)


def truck_boxes(truck, f: TruckFEParams | None = None) -> list[Box]:
    """The boxes of the FE truck for ``truck``: the half-car's parameters, a HalfCar, a
    planar vehicle or a :class:`~mixervib.fem.layout.TruckLayout`."""
    f = f or TruckFEParams()
    L = truck_layout(truck)
    boxes, leaf_t, leaf_mass_total = _running_gear(L, f)
    z_leaf = f.tyre_height_m + f.axle_height_m + f.pad_height_m
    z_rail = z_leaf + max(leaf_t.values(), default=0.0) + f.hanger_height_m
    # the shorter leaf's hangers reach the rail: lengthen them
    for i, bx in enumerate(boxes):
        if bx.part.endswith("hanger") and bx.z1 < z_rail:
            boxes[i] = Box(bx.part, bx.x0, bx.x1, bx.z0, z_rail, bx.material, bx.size)
    boxes += _spring_blocks(L, f, leaf_t, z_leaf, z_rail)
    z_top = z_rail + f.rail_height_m
    cab_boxes, (c_lo, c_hi) = _cab(L, f, z_top)
    return boxes + cab_boxes + _body(L, f, z_rail, z_top, c_lo, c_hi, leaf_mass_total)


def _running_gear(L: TruckLayout, f: TruckFEParams):
    """Tyres, axles, pads, leaves and hangers; the leaves' thicknesses (m) and mass (kg)."""
    b = f.width_m
    boxes: list[Box] = []
    z_axle = f.tyre_height_m
    z_pad = z_axle + f.axle_height_m
    z_leaf = z_pad + f.pad_height_m
    leaf_t = {}
    leaf_mass_total = 0.0
    for ax in L.axles:
        side, x_a, k_t, k_s, m_u = ax.name, ax.x_m, ax.k_tyre, ax.k_spring, ax.mass_kg
        t = leaf_thickness(k_s, f)
        area_t = f.tyre_length_m * b
        boxes.append(_block(f"{side} tyre", x_a - f.tyre_length_m / 2, x_a + f.tyre_length_m / 2,
                            0.0, z_axle, None, k_t * f.tyre_height_m / area_t, 0.0, b))
        if L.blocks_for_thin_leaves and t < f.min_leaf_thickness_m:  # a block, added below
            boxes.append(_block(f"{side} axle", x_a - f.axle_length_m / 2,
                                x_a + f.axle_length_m / 2, z_axle, z_pad, m_u, STEEL.E,
                                STEEL.nu, b))
            boxes.append(_block(f"{side} axle pad", x_a - f.pad_length_m / 2,
                                x_a + f.pad_length_m / 2, z_pad, z_leaf, None, STEEL.E,
                                STEEL.nu, b))
            continue
        leaf_t[side] = t
        leaf_mass = SPRING_STEEL.rho * f.leaf_span_m * t * b
        leaf_mass_total += leaf_mass
        axle_mass = max(m_u - 0.5 * leaf_mass, 0.1 * m_u)
        boxes.append(_block(f"{side} axle", x_a - f.axle_length_m / 2, x_a + f.axle_length_m / 2,
                            z_axle, z_pad, axle_mass, STEEL.E, STEEL.nu, b))
        boxes.append(_block(f"{side} axle pad", x_a - f.pad_length_m / 2,
                            x_a + f.pad_length_m / 2,
                            z_pad, z_leaf, None, STEEL.E, STEEL.nu, b))
        size = min(f.mesh_size_m, t / 2)
        half = f.leaf_span_m / 2
        boxes.append(Box(f"{side} leaf spring", x_a - half, x_a + half, z_leaf, z_leaf + t,
                         SPRING_STEEL, size))
        for x0 in (x_a - half, x_a + half - f.hanger_length_m):
            boxes.append(_block(f"{side} hanger", x0, x0 + f.hanger_length_m, z_leaf + t,
                                z_leaf + t + f.hanger_height_m, None, STEEL.E, STEEL.nu, b,
                                size))
    return boxes, leaf_t, leaf_mass_total


def leaf_thickness(k_n_m: float, f: TruckFEParams) -> float:
    """The leaf of stiffness ``k_n_m``: the hangers are bonded to its ends, which makes it
    a clamped-clamped beam under a central load, k = 192 E I / l^3, I = b t^3 / 12 (m)."""
    span = f.leaf_span_m - f.hanger_length_m  # between the hangers' centres
    return (k_n_m * span**3 / (16 * SPRING_STEEL.E * f.width_m)) ** (1 / 3)


def _spring_blocks(L: TruckLayout, f: TruckFEParams, leaf_t, z0: float, z1: float):
    """The springs too soft for a leaf the mesh resolves: elastic blocks (Poisson's ratio
    0, k = E A / h) from the axle's pad to the rail, the pad's length long."""
    b, length = f.width_m, f.pad_length_m
    return [_block(f"{ax.name} spring block", ax.x_m - length / 2, ax.x_m + length / 2, z0, z1,
                   None, ax.k_spring * (z1 - z0) / (length * b), 0.0, b)
            for ax in L.axles if ax.name not in leaf_t]


def _cab(L: TruckLayout, f: TruckFEParams, z_top: float):
    """The engine on its mounts, the cab above it (on its own mounts when sprung) and the
    seat on its block; the cab's extent along the truck (m)."""
    b = f.width_m
    (m_eng, xm, k_mount), (m_seat, xs, k_seat) = L.engine, L.seat
    half = _engine_half_length(L, f)
    boxes: list[Box] = []
    m_lo, m_hi = xm - half, xm + half
    area_m = 2 * 0.1 * b
    E_mount = k_mount * f.mount_height_m / area_m
    for x0 in (m_lo + 0.05, m_hi - 0.15):
        boxes.append(_block("engine mount", x0, x0 + 0.1, z_top, z_top + f.mount_height_m, None,
                            E_mount, 0.0, b))
    z_eng = z_top + f.mount_height_m
    boxes.append(_block("engine", m_lo, m_hi, z_eng, z_eng + f.engine_height_m, m_eng, STEEL.E,
                        STEEL.nu, b))
    # cab: walls on the rail (a sprung cab's on its mounts) and a floor above the engine
    z_floor = z_eng + f.engine_height_m + 0.05
    wall = 0.1
    if L.cab is None:
        c_lo = min(m_lo, xs - f.seat_length_m) - 0.2
        c_hi = min(max(m_hi, xs + f.seat_length_m) + 0.2, L.front_x_m + 0.9)
        walls, z_wall, cab_mass = (c_lo, c_hi - wall), z_top, f.cab_mass_kg
    else:
        xs_m = [x for x, _ in L.cab.mounts]
        c_lo, c_hi = min(xs_m) - wall / 2, max(xs_m) + wall / 2
        walls, z_wall = tuple(x - wall / 2 for x in xs_m), z_top + f.mount_height_m
        cab_mass = L.cab.mass_kg
        boxes += _cab_mounts(L.cab, f, z_top, z_wall)
    cab_vol = (len(walls) * wall * (z_floor - z_wall) + (c_hi - c_lo) * 0.1) * b
    cab = Material("cab", STEEL.E, STEEL.nu, cab_mass / cab_vol, STEEL.strength)
    for x0 in walls:
        boxes.append(Box("cab", x0, x0 + wall, z_wall, z_floor, cab))
    boxes.append(Box("cab", c_lo, c_hi, z_floor, z_floor + 0.1, cab))
    z_seat = z_floor + 0.1
    area_s = 0.3 * b
    boxes.append(_block("seat spring", xs - 0.15, xs + 0.15, z_seat, z_seat + f.seat_block_height_m,
                        None, k_seat * f.seat_block_height_m / area_s, 0.0, b))
    z_s2 = z_seat + f.seat_block_height_m
    boxes.append(_block("seat", xs - f.seat_length_m / 2, xs + f.seat_length_m / 2, z_s2,
                        z_s2 + f.seat_height_m, m_seat, STEEL.E, STEEL.nu, b))
    return boxes, (c_lo, c_hi)


def _engine_half_length(L: TruckLayout, f: TruckFEParams) -> float:
    """Half the engine block's length: ``engine_length_m`` / 2, shortened about its centre
    where a sprung cab's mount stands in its way on the rail (a slice has one y)."""
    half = f.engine_length_m / 2
    xm = L.engine[1]
    for x, _ in (L.cab.mounts if L.cab is not None else ()):
        gap = abs(x - xm) - 0.1  # the mount's half length and a clearance
        if gap < 0.15:
            raise ParameterError(f"{L.name}: a cab mount at x = {x:.3g} m stands on the "
                                 f"engine (x = {xm:.3g} m) in the FE slice; accepted: mounts "
                                 "at least 0.25 m ahead of or behind the engine's centre")
        half = min(half, gap)
    return half


def _cab_mounts(cab: FECab, f: TruckFEParams, z0: float, z1: float) -> list[Box]:
    """A sprung cab's mounts: blocks on the rail at each mount's x, under a cab wall, each
    of its mount's stiffness (k = E A / h, Poisson's ratio 0)."""
    b, length = f.width_m, 0.1
    return [_block(f"cab mount {j}", x - length / 2, x + length / 2, z0, z1, None,
                   k * (z1 - z0) / (length * b), 0.0, b)
            for j, (x, k) in enumerate(cab.mounts, start=1)]


def _body(L: TruckLayout, f: TruckFEParams, z_rail, z_top, c_lo, c_hi,
          leaf_mass_total) -> list[Box]:
    """The rail and the drum: the rest of the body, its centre of gravity at x = 0 (with
    the cab when the cab is not sprung)."""
    b = f.width_m
    x_lo, x_hi = L.rear_x_m - 1.2, L.front_x_m + 0.9
    m_drum = L.payload_kg + f.drum_shell_kg
    cab_kg = f.cab_mass_kg if L.cab is None else 0.0
    # half of each leaf is unsprung (taken from the axle), half sprung (from the rail)
    m_rail = L.body_mass_kg - m_drum - cab_kg - 0.5 * leaf_mass_total
    if m_rail <= 0:
        name = ("parameter m_V" if L.cab is None and L.name == "half-car"
                else f"{L.name}'s body with its payload")
        raise ParameterError(
            f"{name} = {L.body_mass_kg:g} kg cannot hold the drum ({m_drum:g} kg with its "
            f"shell), the cab ({cab_kg:g} kg) and half the leaves "
            f"({0.5 * leaf_mass_total:.0f} kg) of the FE model; accepted: a larger body mass "
            "or smaller [fem] drum_shell_kg / cab_mass_kg")
    x_cab = 0.5 * (c_lo + c_hi)
    x_rail = 0.5 * (x_lo + x_hi)
    x_drum = -(m_rail * x_rail + cab_kg * x_cab) / m_drum
    d_lo = max(x_drum - f.drum_length_m / 2, x_lo)
    d_hi = min(x_drum + f.drum_length_m / 2, c_lo - 0.05)
    return [_block("chassis rail", x_lo, x_hi, z_rail, z_top, m_rail, STEEL.E, STEEL.nu, b),
            _block("drum", d_lo, d_hi, z_top, z_top + f.drum_height_m, m_drum,
                   10 * STEEL.E, STEEL.nu, b)]


REFINE_RATIO = 2.0**-0.5
"""Mesh size ratio of one refinement step (about 2.8 times the elements)."""


ELEMENTS_PER_CELL = 8.0
"""Tetrahedra per cube of the local mesh size, measured: 6.7-7.1 on the finer of the
paper truck's meshes, 8-25 on coarse ones (where the refinement around the leaves
dominates), 10.8 on the typical preset's default mesh."""


def predicted_elements(truck, f: TruckFEParams | None = None, refine: int = 0) -> int:
    """About how many tetrahedra :func:`truck_mesh` will make, before meshing: every box's
    volume over the cube of its mesh size, times :data:`ELEMENTS_PER_CELL`."""
    f = f or TruckFEParams()
    scale = REFINE_RATIO**refine
    cells = sum((b.x1 - b.x0) * (b.z1 - b.z0) * f.width_m
                / ((min(b.size, f.mesh_size_m) if b.size else f.mesh_size_m) * scale) ** 3
                for b in truck_boxes(truck, f))
    return int(round(ELEMENTS_PER_CELL * cells))


def check_mesh_size(truck, f: TruckFEParams | None = None, refine: int = 0,
                    max_elements: int | None = None, what: str = "the mesh",
                    order: int = 1) -> int:
    """The predicted element count, or a one-line error when, with elements of ``order``,
    it exceeds the memory limit (:func:`~mixervib.fem.mesh.check_elements`)."""
    f = f or TruckFEParams()
    n = predicted_elements(truck, f, refine)
    check_elements(n, order, what, f" (mesh size {f.mesh_size_m * REFINE_RATIO**refine:.3g} m, "
                   f"and half a leaf's thickness in the leaves, refine {refine})", max_elements)
    return n


def truck_mesh(truck, f: TruckFEParams | None = None, refine: int = 0, *,
               max_elements: int | None = None) -> FEMesh:
    """Mesh the FE truck (``truck`` as :func:`truck_boxes` takes it); each ``refine`` step
    divides every mesh size by sqrt(2). The mesh carries the layout's regions. A mesh
    foreseen above ``max_elements`` tetrahedra (:data:`~mixervib.fem.mesh.MAX_ELEMENTS`
    unless given) is refused before meshing (:func:`check_mesh_size`)."""
    f = f or TruckFEParams()
    L = truck_layout(truck)
    check_mesh_size(L, f, refine, max_elements)
    boxes = truck_boxes(L, f)
    scale = REFINE_RATIO**refine
    boxes = [Box(b.part, b.x0, b.x1, b.z0, b.z1, b.material, b.size * scale if b.size else None)
             for b in boxes]
    fe = mesh_boxes(boxes, f.width_m, f.mesh_size_m * scale)
    return replace(fe, regions=regions(L))


def leaf_stiffness_for_stress(load_n: float, stress_pa: float, f: TruckFEParams | None = None,
                              material: Material = SPRING_STEEL) -> tuple[float, float]:
    """The leaf stiffness (N/m) and thickness (m) whose bending stress under ``load_n`` at
    mid-span is ``stress_pa``, for this model's clamped-clamped leaf.

    sigma = 3 F l / (4 b t^2) and k = 16 E b t^3 / l^3: a stiffer leaf is thicker and
    carries the same load with less stress.
    """
    f = f or TruckFEParams()
    span = f.leaf_span_m - f.hanger_length_m
    t = np.sqrt(3 * load_n * span / (4 * f.width_m * stress_pa))
    k = 16 * material.E * f.width_m * t**3 / span**3
    return float(k), float(t)
