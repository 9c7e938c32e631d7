"""An independent assembly of a vehicle file, for the tests and verify: read with tomllib (not the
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


def reference_model(text: str, case: str = "full", *, stops: bool = False,
                    links: bool = False):
    """``(dofs, M, C, K, F0, inputs)`` of the vehicle file ``text``; ``stops``: instead,
    every stop stage as ``(name, direction, d, gap, k, c)``; ``links``: every spring and
    damper link as ``{name: (d, table)}`` (d over the same DOFs)."""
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
    for kind, name, _key, link, side, a, d in _links(parts, idx, vec, n):
        if kind == "anti_roll_bar":
            K += link["k_roll_nm_rad"] * np.outer(d, d)
            continue
        if kind == "tyre":
            label = link.get("label", name)
            inputs.append(f"road_{label}" + ("" if side is None else f"_{side}"))
            cols.append(link["k_n_m"] * a)
        K += link["k_n_m"] * np.outer(d, d)
        C += link.get("c_n_s_m", 0.0) * np.outer(d, d)
    if stops:
        return _stops(parts, idx, vec, n)
    if links:
        return {f"{parts[name][0]}.{key}" + ("" if side is None else f".{side}"): (d, link)
                for kind, name, key, link, side, _, d in _links(parts, idx, vec, n)
                if kind == "link"}
    return dofs, np.diag(masses), C, K, np.array(cols).T, inputs


def _links(parts, idx, vec, n):
    """(kind, part, key, table, side, a, d) of every link: ``a`` the motion of its point
    on its part, ``d`` its deflection (the part's point rising relative to its parent's)."""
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
                yield "anti_roll_bar", name, key, link, None, None, d
                continue
            x = link.get("x_m", t["x_m"])
            y0 = link.get("y_m", t.get("y_m", 0.0))
            ys = [y0] if "track_m" not in link else [y0 + link["track_m"] / 2,
                                                     y0 - link["track_m"] / 2]
            for side, y in zip(("left", "right") if len(ys) == 2 else (None,), ys,
                               strict=True):
                a = vec(name, x, y)
                tyre = key.startswith("tyre")
                yield ("tyre" if tyre else "link", name, key, link, side, a,
                       a if tyre else a - vec(parent, x, y))


def _stops(parts, idx, vec, n):
    """(name, direction, d, gap m, k N/m, c N s/m) of every stop stage (gaps in m or mm)."""
    def metres(table, key):
        return table[f"{key}_m"] if f"{key}_m" in table else table[f"{key}_mm"] * 1e-3

    out = []
    for kind, name, key, link, side, _, d in _links(parts, idx, vec, n):
        path = f"{parts[name][0]}.{key}" + ("" if side is None else f".{side}")
        for way, sign in (("up", 1.0), ("down", -1.0)):
            if kind != "link" or not any(k.startswith(f"{way}_stop_gap_") for k in link):
                continue
            out.append((f"{path}.{way}_stop", sign, d, metres(link, f"{way}_stop_gap"),
                        link[f"{way}_stop_k_n_m"], link.get(f"{way}_stop_c_n_s_m", 0.0)))
            if any(k.startswith(f"{way}_stop_gap2_") for k in link):
                out.append((f"{path}.{way}_stop2", sign, d, metres(link, f"{way}_stop_gap2"),
                            link[f"{way}_stop_k2_n_m"], 0.0))
    return out


def damper_law(table):
    """F(v) of an asymmetric damper, written out from its file table (v: its part rising)."""
    up, down = table["up_c_n_s_m"], table["down_c_n_s_m"]
    vb, cb = table.get("blow_off_v_m_s", np.inf), table.get("blow_off_c_n_s_m", 0.0)

    def force(v):
        if v > vb:
            return up * vb + cb * (v - vb)
        if v < -vb:
            return -down * vb + cb * (v + vb)
        return (up if v > 0 else down) * v
    return force


def dampers_of(text: str) -> list[tuple]:
    """(d, linear c N s/m, law) of each asymmetric damper in the file's text, as
    :func:`nonlinear_rhs` takes them: its deflection vector, the linear model's rate and
    its force law written out from its table (:func:`damper_law`)."""
    links = reference_model(text, "full", links=True)
    return [(d, tab["c_n_s_m"], damper_law(tab)) for d, tab in links.values()
            if "up_c_n_s_m" in tab]


def nonlinear_rhs(car, t, u, stops=(), dampers=(), leaves=()):
    """The equations of motion of ``car`` with its tyres able to lift off, ``stops``
    (from :func:`reference_model` with ``stops=True``) and ``dampers`` ((d, linear c,
    law) each), written out for an ODE solver: ``(rhs(t, [q, q']), tyres)``, the road
    ``u`` (m, N) on the samples ``t`` held linearly between them.

    M q'' + C q' + K q = F0 u + F1 u' + sum d (F_actual - F_linear) for each tyre, with
    F_actual = max(0, P + k (u - z) + c (u' - z')) while P + k (u - z) > 0, else 0; for
    each stop stage (direction s, deflection vector d, gap g) the force
    F = max(0, k (s d.q - g) + c s d.q') while s d.q > g, pushing s d.q back; each damper's
    law in place of its linear c v. Tyres' k and c are read from the vehicle file's
    numbers, not from the model's output maps; M, C, K, F0, F1 are the model's (checked
    against :func:`reference_model` on their own). ``leaves``: (d, [(k, slip), ...]) of
    each leaf's Jenkins elements, whose slider positions follow q' in the state; ``rhs``
    then takes ``modes`` (one per slider: 0 stuck, +1 or -1 slipping that way), each
    element's force k (d.q - s) pushing d.q back and its slider moving with d.q' while it
    slips (the mode changes are the caller's: :func:`slider_events`).
    """
    m = car.model
    Minv = np.linalg.inv(m.M)
    n = m.M.shape[0]
    P = {r["input"]: r["load_n"] for r in car.static().to_dict()["tyres"]}
    tyres = [(m.inputs.index(k.input), m.dofs.index(k.part), car.spec.values[f"{k.name}.k"],
              car.spec.values.get(f"{k.name}.c", 0.0), P[k.input])
             for k in car.spec.links if k.type == "tyre"]
    dt = t[1] - t[0]

    def road(tt):
        i = min(int(tt / dt), t.size - 2)
        s = (u[:, i + 1] - u[:, i]) / dt
        return u[:, i] + s * (tt - t[i]), s

    sliders = [(d, k) for d, elements in leaves for k, _ in elements]

    def rhs(tt, s, modes=()):
        q, v, pos = s[:n], s[n:2 * n], s[2 * n:]
        ui, ud = road(tt)
        f = m.F0 @ ui + m.F1 @ ud - m.K @ q - m.C @ v
        for j, dof, k, c, p in tyres:
            spring = p + k * (ui[j] - q[dof])
            linear = spring + c * (ud[j] - v[dof])
            f[dof] += (max(0.0, linear) if spring > 0 else 0.0) - linear
        for _, sgn, d, gap, k, c in stops:
            travel = sgn * (d @ q) - gap
            if travel > 0:
                f -= max(0.0, k * travel + c * sgn * (d @ v)) * sgn * d
        for d, c, law in dampers:  # the asymmetric force in place of the linear c v
            rate = d @ v
            f -= (law(rate) - c * rate) * d
        moves = np.zeros(len(sliders))
        for i, (d, k) in enumerate(sliders):
            f -= k * (d @ q - pos[i]) * d
            moves[i] = d @ v if modes[i] else 0.0
        return np.concatenate([v, Minv @ f, moves])

    return rhs, tyres


def slider_events(leaves, n, modes):
    """solve_ivp's terminal event functions for the sliders of ``leaves`` in ``modes``: a
    stuck element slips when its force k (d.q - s) reaches +-slip; a slipping one sticks
    when d.q' falls through zero. Each function carries ``slider`` (its index)."""
    out = []
    flat = [(d, k, slip) for d, elements in leaves for k, slip in elements]
    for i, (d, k, slip) in enumerate(flat):
        if modes[i] == 0:
            for sign in (1.0, -1.0):
                def g(tt, s, d=d, k=k, i=i, sign=sign, slip=slip):
                    return slip - sign * k * (d @ s[:n] - s[2 * n + i])
                g.terminal, g.direction, g.slider = True, -1, i
                out.append(g)
        else:
            def g(tt, s, d=d, i=i):
                return modes[i] * (d @ s[n:2 * n])
            g.terminal, g.direction, g.slider = True, -1, i
            out.append(g)
    return out
