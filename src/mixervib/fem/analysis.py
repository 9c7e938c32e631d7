"""Static and modal analysis of the FE truck, with results a user can read."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mixervib.display import Result, esc, fmt
from mixervib.fem.elasticity import (
    G_STANDARD,
    Assembled,
    assemble,
    dofs_at,
    gravity_load,
    rotation_about_y,
    solve_modes,
    solve_static,
    translation,
    von_mises,
)
from mixervib.fem.mesh import FEMesh
from mixervib.plotting.fem import fe_mode_plot, stress_plot


def supports(a: Assembled) -> np.ndarray:
    """Fixed DOFs: every lateral DOF (the 2-D behaviour) and the tyre contact patches: the
    DOFs of every node (and edge midpoint) at z = 0, found from their coordinates (6 ms on a
    33,000-node mesh; scikit-fem's search of the facets at z = 0 took 2 s and gives the same
    DOFs on the truck's meshes, tested)."""
    fixed = [dofs_at(a, lambda x: np.isclose(x[2], 0.0))]
    lateral = [a.basis.nodal_dofs[1]]
    if a.order == 2:
        lateral.append(a.basis.edge_dofs[1])
    return np.unique(np.concatenate(fixed + [np.concatenate(lateral)]))


@dataclass(frozen=True, eq=False, repr=False)
class FEStatic(Result):
    """Gravity (with the concrete) on the FE truck."""

    nodes: int
    elements: int
    max_von_mises_pa: float
    max_component: str
    max_location_m: tuple[float, float, float]
    yield_strength_pa: float | None
    safety_factor: float | None
    max_by_component_pa: dict
    leaf_spring_max_pa: float | None  # None: the springs are blocks, not leaves
    leaf_spring_safety_factor: float | None
    reaction_n: float
    weight_n: float
    displacement: np.ndarray
    von_mises_pa: np.ndarray
    mesh: object = field(default=None, compare=False)
    assembled: object = field(default=None, compare=False)

    def headline(self) -> str:
        return (f"{self.nodes} nodes: max von Mises {self.max_von_mises_pa / 1e6:.4g} MPa in "
                f"the {self.max_component}")

    def summary(self) -> str:
        sf = "—" if self.safety_factor is None else f"{self.safety_factor:.3g}"
        loc = ", ".join(f"{c:.3f}" for c in self.max_location_m)
        return (f"{self.nodes} nodes, {self.elements} tetrahedra\n"
                f"max von Mises {self.max_von_mises_pa / 1e6:.4g} MPa in the "
                f"{self.max_component} at x, y, z = {loc} m; safety factor {sf}\n"
                + self._leaf_line() + "\n".join(f"  {k:<18} {v / 1e6:10.4g} MPa"
                                          for k, v in self.max_by_component_pa.items()))

    def _leaf_line(self) -> str:
        if self.leaf_spring_max_pa is None:
            return "springs: elastic blocks (too soft for a leaf the mesh can resolve)\n"
        return (f"leaf springs: max {self.leaf_spring_max_pa / 1e6:.4g} MPa, safety factor "
                f"{self.leaf_spring_safety_factor:.4g} against 1,300 MPa (paper: 716 MPa, "
                "about 2)\n")

    def plot(self, ax=None):
        """Von Mises stress on the deformed side view."""

        return stress_plot(self.mesh, self.assembled, self.displacement, self.von_mises_pa,
                           ax=ax)

    def to_dict(self) -> dict:
        return {
            "nodes": self.nodes, "elements": self.elements,
            "max_von_mises_pa": self.max_von_mises_pa, "max_component": self.max_component,
            "max_location_m": list(self.max_location_m),
            "yield_strength_pa": self.yield_strength_pa, "safety_factor": self.safety_factor,
            "max_by_component_pa": self.max_by_component_pa,
            "leaf_spring_max_pa": self.leaf_spring_max_pa,
            "leaf_spring_safety_factor": self.leaf_spring_safety_factor,
            "reaction_n": self.reaction_n, "weight_n": self.weight_n,
        }


def static(fe: FEMesh, order: int = 1, a: Assembled | None = None) -> FEStatic:
    """Displacements and von Mises stresses under gravity; the maximum and where it is."""
    a = a or assemble(fe, order)
    f = gravity_load(a)
    fixed = supports(a)
    u = solve_static(a, f, fixed)
    vm = von_mises(a, u)
    k = int(np.argmax(vm))
    part = fe.parts[fe.part_index[k]]
    centroid = fe.mesh.p[:, fe.mesh.t[:, k]].mean(axis=1)
    strength = fe.materials[part].strength
    # what the supports push up with: the residual K u - f at the fixed vertical DOFs
    reaction = float((a.K @ u - f)[fixed][np.isin(fixed, a.basis.nodal_dofs[2])].sum())
    by_part = {name: float(vm[fe.part_index == i].max()) for i, name in enumerate(fe.parts)}
    leaves = [n for n in fe.parts if n.endswith("leaf spring")]
    leaf_max = max(by_part[n] for n in leaves) if leaves else None
    leaf_safety = fe.materials[leaves[0]].strength / leaf_max if leaves else None
    return FEStatic(fe.n_nodes, fe.n_elements, float(vm[k]), part,
                    tuple(float(c) for c in centroid), strength,
                    strength / float(vm[k]) if strength else None, by_part,
                    leaf_max, leaf_safety, reaction, float(-f.sum()), u, vm, fe, a)


REGIONS = {
    "seat": ("seat",), "engine": ("engine",), "front_axle": ("front axle",),
    "rear_axle": ("rear axle",),
    "body": ("chassis rail", "cab", "drum"),
}


def _naming_regions(fe) -> dict[str, tuple[str, ...]]:
    """The parts whose kinetic energy names a mode: the mesh's regions without the
    massless pads, or the half-car's."""
    if fe.regions is None:
        return REGIONS
    return {name: tuple(p for p in r.parts if not p.endswith(" pad"))
            for name, r in fe.regions.items()}


@dataclass(frozen=True, eq=False, repr=False)
class FEModes(Result):
    """Lowest modes of the FE truck."""

    omega_rad_s: np.ndarray
    shapes: np.ndarray
    names: list
    energy: list
    effective_mass_fraction: list
    mesh: object = field(default=None, compare=False)
    assembled: object = field(default=None, compare=False)

    def headline(self) -> str:
        return (f"{len(self.names)} FE modes, {self.omega_rad_s[0]:.4g} to "
                f"{self.omega_rad_s[-1]:.4g} rad/s")

    def summary(self) -> str:
        lines = [f"{'mode':>4} {'omega rad/s':>12} {'f Hz':>9}  {'name':<12} eff. mass "
                 "bounce, pitch"]
        for k, (w, name, eff) in enumerate(zip(self.omega_rad_s, self.names,
                                               self.effective_mass_fraction, strict=True), 1):
            lines.append(f"{k:>4} {w:>12.2f} {w / (2 * np.pi):>9.3f}  {name:<12} "
                         f"{eff['bounce']:.3f}, {eff['pitch']:.3f}")
        return "\n".join(lines)

    def html_table(self):
        return (["mode", "omega (rad/s)", "f (Hz)", "where", "eff. mass bounce", "pitch"],
                [[str(k), fmt(w, 6), fmt(w / (2 * np.pi), 5), esc(n), fmt(e["bounce"], 3),
                  fmt(e["pitch"], 3)] for k, (w, n, e) in enumerate(
                      zip(self.omega_rad_s, self.names, self.effective_mass_fraction,
                          strict=True), 1)])

    def plot(self, ax=None):
        """Side views of the lowest mode shapes."""

        return fe_mode_plot(self.mesh, self.assembled, self, ax=ax)

    @property
    def f_hz(self):
        return self.omega_rad_s / (2 * np.pi)

    def to_dict(self) -> dict:
        return {"modes": [
            {"omega_rad_s": float(w), "f_hz": float(w / (2 * np.pi)), "name": n,
             "energy": e, "effective_mass_fraction": m}
            for w, n, e, m in zip(self.omega_rad_s, self.names, self.energy,
                                  self.effective_mass_fraction, strict=True)]}


def modal(fe: FEMesh, n: int = 10, order: int = 1, a: Assembled | None = None) -> FEModes:
    """The ``n`` lowest modes, each named after where its kinetic energy is."""
    a = a or assemble(fe, order)
    fixed = supports(a)
    omega, shapes = solve_modes(a, fixed, n)
    # kinetic energy per element region: phi^T M_region phi, with M split by DOF owner
    node_part = np.full(fe.n_nodes, -1)
    for i in range(len(fe.parts)):
        node_part[np.unique(fe.mesh.t[:, fe.part_index == i])] = i
    dof_node = np.full(a.K.shape[0], -1)
    for axis in range(3):
        dof_node[a.basis.nodal_dofs[axis]] = np.arange(fe.n_nodes)
    r_z = translation(a, 2)
    r_th = rotation_about_y(a)
    total_z = r_z @ (a.M @ r_z)
    total_th = r_th @ (a.M @ r_th)
    names, energies, eff = [], [], []
    for k in range(shapes.shape[1]):
        phi = shapes[:, k]
        mphi = a.M @ phi
        contrib = phi * mphi
        by_region = {}
        for region, parts in _naming_regions(fe).items():
            idx = [fe.parts.index(pt) for pt in parts if pt in fe.parts]
            mask = np.isin(node_part[dof_node.clip(0)], idx) & (dof_node >= 0)
            by_region[region] = float(contrib[mask].sum())
        tot = sum(by_region.values()) or 1.0
        by_region = {r: v / tot for r, v in by_region.items()}
        main = max(by_region, key=by_region.get)
        gz = (r_z @ mphi) ** 2 / (phi @ mphi) / total_z
        gt = (r_th @ mphi) ** 2 / (phi @ mphi) / total_th
        if main == "body":  # the truck's body: bounce or pitch by its effective masses
            main = "body_bounce" if gz >= gt else "body_pitch"
        names.append(main)
        energies.append(by_region)
        eff.append({"bounce": float(gz), "pitch": float(gt)})
    return FEModes(omega, shapes, names, energies, eff, fe, a)


__all__ = ["FEModes", "FEStatic", "G_STANDARD", "modal", "static", "supports"]
