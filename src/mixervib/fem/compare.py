"""The check the paper claims, done: FE modes against the half-car's, and the half-car
identified from the FE model.

FE mode shapes are projected on the six lumped DOFs as rigid motions of regions: the
mass-weighted mean vertical displacement of each axle, the engine and the seat, and a
mass-weighted least-squares fit u_z = x_V + x theta over the body (rail, cab, drum).
Shapes are compared by the mass-weighted MAC (the lumped mass matrix as the weight).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from mixervib.display import Result
from mixervib.errors import ImplausibleParameterWarning
from mixervib.fem.analysis import FEModes
from mixervib.fem.elasticity import Assembled
from mixervib.fem.layout import Region
from mixervib.linear.modal import modes, weighted_mac
from mixervib.params.schema import HalfCarParams
from mixervib.vehicles.halfcar import HalfCar

REGION_PARTS = {
    "front_axle": ("front axle", "front axle pad"),
    "rear_axle": ("rear axle", "rear axle pad"),
    "engine": ("engine",),
    "seat": ("seat",),
    "body": ("chassis rail", "cab", "drum"),
}


def _node_mass(a: Assembled) -> np.ndarray:
    """Lumped (row-sum) mass of each mesh node, kg, from the vertical DOFs."""
    r = np.zeros(a.K.shape[0])
    r[a.basis.nodal_dofs[2]] = 1.0
    if a.order == 2:
        r[a.basis.edge_dofs[2]] = 1.0
    rows = a.M @ r
    return rows[a.basis.nodal_dofs[2]]


def _region_nodes(fe, parts) -> np.ndarray:
    idx = [fe.parts.index(p) for p in parts if p in fe.parts]
    return np.unique(fe.mesh.t[:, np.isin(fe.part_index, idx)])


HALF_CAR_DOFS = ("front_axle", "rear_axle", "engine", "seat", "body_bounce", "body_pitch")


def _regions(fe) -> dict:
    if fe.regions is not None:
        return fe.regions
    return {name: Region(parts, ("body_bounce", "body_pitch") if name == "body" else (name,))
            for name, parts in REGION_PARTS.items()}


def projection(a: Assembled, dofs=HALF_CAR_DOFS) -> np.ndarray:
    """Matrix P (len(dofs) x n_dofs): the lumped DOFs ``dofs`` (default the half-car's
    [x_F, x_R, x_M, x_P, x_V, theta]) from FE DOFs. A DOF no region of the mesh moves
    (a bogie beam) is a row of zeros."""
    fe = a.fe
    w = _node_mass(a)
    P = np.zeros((len(dofs), a.K.shape[0]))
    uz = a.basis.nodal_dofs[2]
    for r in _regions(fe).values():
        nodes = _region_nodes(fe, r.parts)
        if len(r.dofs) == 1:
            P[dofs.index(r.dofs[0]), uz[nodes]] = w[nodes] / w[nodes].sum()
            continue
        x = fe.mesh.p[0, nodes] - r.x_m
        X = np.column_stack([np.ones_like(x), x])
        Wx = X * w[nodes, None]
        fit = np.linalg.solve(X.T @ Wx, Wx.T)  # (2, n): [bounce, pitch] from u_z
        P[dofs.index(r.dofs[0]), uz[nodes]] = fit[0]
        P[dofs.index(r.dofs[1]), uz[nodes]] = fit[1]
    return P


@dataclass(frozen=True, eq=False, repr=False)
class FECompare(Result):
    """FE modes against the lumped modes of the same preset."""

    lumped_omega: np.ndarray
    lumped_dofs: list
    fe_omega: np.ndarray
    fe_names: list
    mac: np.ndarray  # (n_lumped, n_fe)
    pairs: list

    def to_dict(self) -> dict:
        return {
            "lumped": [{"mode": k + 1, "omega_rad_s": float(w), "dominant_dof": d}
                       for k, (w, d) in enumerate(zip(self.lumped_omega, self.lumped_dofs,
                                                      strict=True))],
            "fe": [{"mode": k + 1, "omega_rad_s": float(w), "name": n}
                   for k, (w, n) in enumerate(zip(self.fe_omega, self.fe_names, strict=True))],
            "mac": self.mac.tolist(), "pairs": self.pairs,
        }

    def headline(self) -> str:
        worst = max(abs(p["error_percent"]) for p in self.pairs)
        return (f"{len(self.pairs)} lumped modes paired with {len(self.fe_names)} FE modes, "
                f"largest frequency difference {worst:.3g} %")

    def summary(self) -> str:
        lines = [f"{'lumped mode':<24} {'rad/s':>9}   {'FE mode':>7} {'rad/s':>9} {'MAC':>6} "
                 f"{'diff':>8}"]
        for pr in self.pairs:
            lines.append(f"{pr['lumped_mode']:>2} {pr['dof']:<21} "
                         f"{pr['omega_lumped_rad_s']:>9.2f}   {pr['fe_mode']:>7} "
                         f"{pr['omega_fe_rad_s']:>9.2f} {pr['mac']:>6.3f} "
                         f"{pr['error_percent']:>+7.1f}%")
        return "\n".join(lines)


def compare(car, a: Assembled, fe_modes: FEModes) -> FECompare:
    """Pair every lumped mode with the FE mode whose projected shape matches it best: the
    half-car's or a planar vehicle's (its DOFs without a region in the FE slice, such as
    a bogie beam's, left out of the MAC, and a mode with half its kinetic energy or more
    in them is not paired)."""
    lm = modes(car)
    dofs = tuple(car.dofs)
    P = projection(a, dofs)
    seen = np.flatnonzero(np.any(P != 0, axis=1))
    projected = (P @ fe_modes.shapes)[seen]
    M = car.model.M[np.ix_(seen, seen)]
    mac = weighted_mac(lm.shapes[seen], projected, M)
    pairs = []
    for k in range(len(lm)):
        if lm.energy[seen, k].sum() < 0.5:  # mostly in DOFs the slice does not have
            continue
        j = int(np.argmax(mac[k]))
        pairs.append({"lumped_mode": k + 1, "dof": lm.dominant_dofs[k], "fe_mode": j + 1,
                      "omega_lumped_rad_s": float(lm.omega_rad_s[k]),
                      "omega_fe_rad_s": float(fe_modes.omega_rad_s[j]),
                      "mac": float(mac[k, j]),
                      "error_percent": float(100 * (fe_modes.omega_rad_s[j]
                                                    / lm.omega_rad_s[k] - 1))})
    return FECompare(lm.omega_rad_s, lm.dominant_dofs, fe_modes.omega_rad_s, fe_modes.names,
                     mac, pairs)


def fe_masses(a: Assembled) -> dict:
    """Masses (kg), body inertia about its centre (kg m^2) and body centre (m) of the FE model
    of the half-car."""
    fe = a.fe
    w = _node_mass(a)
    out = {}
    for dof, key in (("front_axle", "m_F"), ("rear_axle", "m_R"), ("engine", "m_M"),
                     ("seat", "m_P")):
        out[key] = float(w[_region_nodes(fe, REGION_PARTS[dof])].sum())
    assigned = np.zeros(fe.n_nodes, dtype=bool)
    for dof in ("front_axle", "rear_axle", "engine", "seat"):
        assigned[_region_nodes(fe, REGION_PARTS[dof])] = True
    body = ~assigned  # everything else moves with the body (leaves and links shared)
    mb = w[body]
    xb, zb = fe.mesh.p[0, body], fe.mesh.p[2, body]
    x_g = float((mb * xb).sum() / mb.sum())
    z_g = float((mb * zb).sum() / mb.sum())
    out["m_V"] = float(mb.sum())
    out["J"] = float((mb * ((xb - x_g) ** 2 + (zb - z_g) ** 2)).sum())
    out["x_G"] = x_g
    return out


@dataclass(frozen=True, eq=False, repr=False)
class Identification(Result):
    """Half-car parameters identified from the FE model, against the preset."""

    identified: HalfCarParams
    preset: HalfCarParams
    fitted_modes: list
    masses: dict

    def differences(self) -> dict:
        names = ("m_F", "m_R", "m_M", "m_P", "m_V", "J", "k_F", "k_R", "k_WF", "k_WR", "k_M",
                 "k_P")
        return {n: float(100 * (getattr(self.identified, n) / getattr(self.preset, n) - 1))
                for n in names}

    def headline(self) -> str:
        return (f"half-car identified from {len(self.fitted_modes)} FE modes; largest change "
                f"{max(abs(v) for v in self.differences().values()):.3g} %")

    def summary(self) -> str:
        return "half-car identified from the FE model, against the preset:\n" + "\n".join(
            f"  {k:<5} {v:+8.1f} %" for k, v in self.differences().items())

    def to_dict(self) -> dict:
        return {"identified": self.identified.to_dict(resolved=True),
                "difference_percent": self.differences(), "fitted_modes": self.fitted_modes,
                "fe_body_centre_x_m": self.masses["x_G"]}


def identify(car: HalfCar, a: Assembled, fe_modes: FEModes,
             min_mac: float = 0.8) -> Identification:
    """Masses from the FE mass matrix; stiffnesses fitted so that the lumped modes fall on
    the FE modes they match (mass-weighted MAC above ``min_mac``), by bounded least squares.
    """
    p = car.params
    masses = fe_masses(a)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        base = replace(p, **{k: v for k, v in masses.items() if k != "x_G"})
    cmp = compare(HalfCar(base), a, fe_modes)
    targets = [(pr["dof"], pr["omega_fe_rad_s"]) for pr in cmp.pairs if pr["mac"] >= min_mac]
    names = ["k_P", "k_F", "k_R", "k_WF", "k_WR", "k_M"]

    def model(x):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ImplausibleParameterWarning)
            return replace(base, **dict(zip(names, 10.0**x, strict=True)))

    def residuals(x):
        r = modes(HalfCar(model(x)))
        out = [np.log(r.omega_rad_s[r.find(d)] / w) / 0.01 for d, w in targets]
        # tyre/leaf split: keep the preset's ratios where the modes cannot tell them apart
        out.append((x[3] - x[1] - np.log10(p.k_WF / p.k_F)) / 0.3)
        out.append((x[4] - x[2] - np.log10(p.k_WR / p.k_R)) / 0.3)
        return np.array(out)

    x0 = np.log10([getattr(base, n) for n in names])
    sol = least_squares(residuals, x0, bounds=(3.0, 11.0))
    ident = model(sol.x)
    r = modes(HalfCar(ident))
    fitted = [{"dof": d, "omega_fe_rad_s": w,
               "omega_identified_rad_s": float(r.omega_rad_s[r.find(d)])} for d, w in targets]
    return Identification(ident, p, fitted, masses)


__all__ = ["FECompare", "Identification", "compare", "fe_masses", "identify",
           "projection", "weighted_mac"]
