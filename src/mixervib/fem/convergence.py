"""Mesh convergence of the FE truck: its first modes and its stresses over refinements.

The observed order of a quantity q on meshes of size h, h r, h r^2 (r < 1) is
p = log(|q_0 - q_1| / |q_1 - q_2|) / log(1 / r). A maximum stress that grows at every
refinement is a singularity (a re-entrant corner, a bonded edge), not a result; the
stress away from such points is reported beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mixervib.display import Result
from mixervib.fem.analysis import modal, static
from mixervib.fem.elasticity import assemble
from mixervib.fem.truck import (
    REFINE_RATIO,
    TruckFEParams,
    check_mesh_size,
    truck_boxes,
    truck_mesh,
)
from mixervib.params.schema import HalfCarParams


def leaf_stress_away_from_corners(fe, vm, p: HalfCarParams, f: TruckFEParams,
                                  margin_m: float = 0.1) -> float:
    """Largest leaf von Mises stress (Pa) farther than ``margin_m`` from the pad's and the
    hangers' edges, where the leaf's bending stress is a beam's, not a corner's."""
    centroids = fe.mesh.p[:, fe.mesh.t].mean(axis=1)
    best = 0.0
    for side, x_a in (("front", p.L_F), ("rear", -p.L_R)):
        i = fe.parts.index(f"{side} leaf spring")
        sel = fe.part_index == i
        x = centroids[0, sel]
        half = f.leaf_span_m / 2
        edges = np.array([x_a - f.pad_length_m / 2, x_a + f.pad_length_m / 2,
                          x_a - half + f.hanger_length_m, x_a + half - f.hanger_length_m])
        far = np.min(np.abs(x[:, None] - edges[None, :]), axis=1) > margin_m
        inside = np.abs(x - x_a) < half - f.hanger_length_m
        if np.any(far & inside):
            best = max(best, float(vm[sel][far & inside].max()))
    return best


def observed_order(q: list[float], ratio: float) -> float | None:
    """Observed convergence order from three values on meshes h, h r, h r^2."""
    d1, d2 = abs(q[0] - q[1]), abs(q[1] - q[2])
    if d1 == 0 or d2 == 0 or (q[0] - q[1]) * (q[1] - q[2]) < 0:
        return None
    return float(np.log(d1 / d2) / np.log(1.0 / ratio))


@dataclass(frozen=True, repr=False)
class Convergence(Result):
    """The FE truck's modes and stresses on three successively refined meshes."""

    sizes_m: list
    nodes: list
    elements: list
    modes_rad_s: list  # per mesh, the first n frequencies
    max_von_mises_pa: list
    max_component: list
    leaf_max_pa: list
    leaf_away_pa: list

    def orders(self) -> dict:
        r = REFINE_RATIO
        m = np.array(self.modes_rad_s)
        return {
            "modes": [observed_order(list(m[:, k]), r) for k in range(m.shape[1])],
            "max_von_mises": observed_order(self.max_von_mises_pa, r),
            "leaf_away": observed_order(self.leaf_away_pa, r),
        }

    @property
    def max_stress_grows(self) -> bool:
        v = self.max_von_mises_pa
        return bool(v[0] < v[1] < v[2])

    def headline(self) -> str:
        return (f"{len(self.sizes_m)} meshes, {self.nodes[0]} to {self.nodes[-1]} nodes: "
                f"mode 1 {self.modes_rad_s[-1][0]:.4g} rad/s")

    def summary(self) -> str:
        lines = [self.headline()]
        for s, n, m, v in zip(self.sizes_m, self.nodes, self.modes_rad_s,
                              self.max_von_mises_pa, strict=True):
            lines.append(f"  size {s:.3g} m, {n} nodes: modes "
                         f"{', '.join(f'{w:.4g}' for w in m)} rad/s, max {v / 1e6:.4g} MPa")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"sizes_m": self.sizes_m, "nodes": self.nodes, "elements": self.elements,
                "modes_rad_s": self.modes_rad_s, "max_von_mises_pa": self.max_von_mises_pa,
                "max_component": self.max_component, "leaf_max_pa": self.leaf_max_pa,
                "leaf_away_from_corners_pa": self.leaf_away_pa, "orders": self.orders(),
                "max_stress_grows": self.max_stress_grows}


def _level(p: HalfCarParams, f: TruckFEParams, k: int, n_modes: int) -> dict:
    """One mesh of the study (refinement ``k``): its size, counts, modes and stresses."""
    fe = truck_mesh(p, f, refine=k)
    a = assemble(fe)
    st = static(fe, a=a)
    fm = modal(fe, n=n_modes, a=a)
    return {"sizes": f.mesh_size_m * REFINE_RATIO**k, "nodes": fe.n_nodes,
            "elements": fe.n_elements, "modes": [float(w) for w in fm.omega_rad_s],
            "vm": st.max_von_mises_pa, "comp": st.max_component,
            "leaf": st.leaf_spring_max_pa,
            "away": leaf_stress_away_from_corners(fe, st.von_mises_pa, p, f)}


LEVELS = 3


def _levels_in_processes(p, f, n_modes: int, workers: int, progress) -> list[dict]:
    """The levels in ``workers`` fresh processes, the finest first (it takes longest: 12 of
    the 20 s here). Each level is the same computation as in this process (PARDISO on one
    thread), so the numbers are the same to the last digit (tested)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from multiprocessing import get_context

    results: dict[int, dict] = {}
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(_level, p, f, k, n_modes): k for k in reversed(range(LEVELS))}
        for fut in as_completed(futures):
            k = futures[fut]
            results[k] = fut.result()
            if progress:
                progress(f"mesh {k + 1}/{LEVELS} done ({results[k]['nodes']} nodes)")
    return [results[k] for k in range(LEVELS)]


def convergence(p: HalfCarParams, base_size_m: float | None = None, n_modes: int = 6,
                progress=None, *, workers: int = 1) -> Convergence:
    """Modes and stresses on meshes of size h, h / sqrt(2), h / 2 (h the default or given).

    ``workers``: run the meshes in this many processes at once (at most three are used);
    1 runs them here, one after the other."""
    f = TruckFEParams() if base_size_m is None else replace(TruckFEParams(),
                                                             mesh_size_m=base_size_m)
    truck_boxes(p, f)  # validates the geometry before any meshing
    for k in range(LEVELS):  # and the sizes: no mesh this machine cannot hold
        check_mesh_size(p, f, k, what=f"the convergence study's mesh {k + 1}/{LEVELS}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers = {workers!r}; accepted: a whole number of processes, >= 1")
    if workers > 1:
        levels = _levels_in_processes(p, f, n_modes, min(workers, LEVELS), progress)
    else:
        levels = []
        for k in range(LEVELS):
            if progress:
                progress(f"mesh {k + 1}/{LEVELS} (size {f.mesh_size_m * REFINE_RATIO**k:.3g} m)")
            levels.append(_level(p, f, k, n_modes))
    out = {key: [lv[key] for lv in levels] for key in levels[0]}
    return Convergence(out["sizes"], out["nodes"], out["elements"], out["modes"], out["vm"],
                       out["comp"], out["leaf"], out["away"])
