"""An independent assembly of a vehicle file, for the tests: read with tomllib (not the
reader), kinematics and energies written out here (not the builder or the components).

Each DOF is a part's bounce (at its loaded centre of gravity), pitch (nose up) and roll
(left up). A point (x, y) of a part moves up by z + (x - x_G) theta + (y - y_G) phi.
M is the kinetic energy's Hessian (diagonal); K and C are sums of k d d^T over the springs
and dampers, d the vector of the item's relative displacement; the tyres' road inputs
enter F0 = sum k d e_road^T. Only what the test vehicles use is handled (no groups of
groups, SI keys).
"""

from __future__ import annotations

import tomllib

import numpy as np

RESERVED = ("vehicle", "forces", "sources")


def _parts(doc):
    out = {}
    for key, t in doc.items():
        if key in RESERVED:
            continue
        if "type" in t:
            out[key] = (key, t)
        else:
            for sub, tt in t.items():
                if isinstance(tt, dict) and "type" in tt:
                    out[f"{key}_{sub}"] = (f"{key}.{sub}", tt)
    return out


def _loaded(name, t, case):
    """Loaded mass, centre x, y, z, pitch and roll inertia of one part."""
    m, x, y, z = t["mass_kg"], t["x_m"], t.get("y_m", 0.0), t.get("z_m", 0.0)
    jp, jr = t.get("pitch_inertia_kg_m2", 0.0), t.get("roll_inertia_kg_m2", 0.0)
    pl = t.get("payload")
    if pl is None:
        return m, x, y, z, jp, jr
    mp = pl["load_cases_kg"][case]
    xp, yp, zp = pl["x_m"], pl.get("y_m", 0.0), pl.get("z_m", z)
    M = m + mp
    xg, yg, zg = (m * x + mp * xp) / M, (m * y + mp * yp) / M, (m * z + mp * zp) / M
    rp, rr = pl.get("pitch_radius_of_gyration_m", 0.0), pl.get("roll_radius_of_gyration_m",
                                                                0.0)
    J = jp + m * ((x - xg) ** 2 + (z - zg) ** 2) + mp * (rp**2 + (xp - xg) ** 2
                                                          + (zp - zg) ** 2)
    I_ = jr + m * ((y - yg) ** 2 + (z - zg) ** 2) + mp * (rr**2 + (yp - yg) ** 2
                                                           + (zp - zg) ** 2)
    return M, xg, yg, zg, J, I_


def reference_model(text: str, case: str = "full"):
    """``(dofs, M, C, K, F0, inputs)`` of the vehicle file ``text``."""
    doc = tomllib.loads(text)
    spatial = doc["vehicle"]["kind"] == "spatial"
    parts = _parts(doc)
    dofs, geo = [], {}
    masses = []
    for name, (_, t) in parts.items():
        m, xg, yg, zg, J, I_ = _loaded(name, t, case)
        geo[name] = (t["type"], xg, yg, t)
        if t["type"] == "rigid":
            dofs += [f"{name}_bounce", f"{name}_pitch"] + ([f"{name}_roll"] if spatial else [])
            masses += [m, J] + ([I_] if spatial else [])
        elif t["type"] == "axle":
            dofs += [name] + ([f"{name}_roll"] if spatial else [])
            masses += [m] + ([I_] if spatial else [])
        else:
            dofs.append(name)
            masses.append(m)
    idx = {d: i for i, d in enumerate(dofs)}
    n = len(dofs)

    def vec(part, x, y):
        kind, xg, yg, _ = geo[part]
        v = np.zeros(n)
        if kind == "rigid":
            v[idx[f"{part}_bounce"]] = 1.0
            v[idx[f"{part}_pitch"]] = x - xg
            if spatial:
                v[idx[f"{part}_roll"]] = y - yg
        else:
            v[idx[part]] = 1.0
            if spatial and kind == "axle":
                v[idx[f"{part}_roll"]] = y - yg
        return v

    K, C = np.zeros((n, n)), np.zeros((n, n))
    inputs, cols = [], []
    frame = "body"
    for name, (_, t) in parts.items():
        parent = t.get("on", frame).replace(".", "_") if name != frame else None
        for key, link in t.items():
            if not isinstance(link, dict) or key == "payload":
                continue
            if key.startswith("anti_roll_bar"):
                d = np.zeros(n)
                d[idx[f"{name}_roll"]] += 1.0
                d[idx[f"{parent}_roll"]] -= 1.0
                K += link["k_roll_nm_rad"] * np.outer(d, d)
                continue
            x = link.get("x_m", t["x_m"])
            y0 = link.get("y_m", t.get("y_m", 0.0))
            ys = [y0] if "track_m" not in link else [y0 + link["track_m"] / 2,
                                                     y0 - link["track_m"] / 2]
            for side, y in zip(("left", "right") if len(ys) == 2 else (None,), ys,
                               strict=True):
                a = vec(name, x, y)
                if key.startswith("tyre"):
                    label = link.get("label", name)
                    road = f"road_{label}" + ("" if side is None else f"_{side}")
                    inputs.append(road)
                    cols.append(link["k_n_m"] * a)
                    d = a
                else:
                    d = a - vec(parent, x, y)
                K += link["k_n_m"] * np.outer(d, d)
                C += link.get("c_n_s_m", 0.0) * np.outer(d, d)
    return dofs, np.diag(masses), C, K, np.array(cols).T, inputs
