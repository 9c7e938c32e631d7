"""The vehicle files' rows of the verification table: the half-car files against the
hand-written half-car, the mixers against an independent assembly, the spatial mixer's
symmetric modes against the planar one, the static loads against a force and moment
balance by hand, the decoupled limit of a stiff cab, the spatial ride's two routes."""

from __future__ import annotations

import numpy as np
from scipy import linalg

from mixervib.comfort.ride import ride
from mixervib.linear.modal import modes
from mixervib.lumped.halfcar import G_STANDARD
from mixervib.params import load_params
from mixervib.vehicles import Vehicle, load_vehicle
from mixervib.vehicles.catalogue import shipped_text
from mixervib.vehicles.halfcar import HalfCar
from mixervib.vehicles.reader import read_vehicle_text
from mixervib.vehicles.reference import reference_model
from mixervib.verification.check import Check, _rel


def _matrices(a, b, keys=("M", "C", "K", "F0")) -> float:
    return max(_rel(getattr(a, k), getattr(b, k)) for k in keys)


def _presets() -> list[Check]:
    out = []
    for name, preset in (("paper-halfcar", "paper"), ("typical-halfcar", "typical")):
        v, h = load_vehicle(name), HalfCar(load_params(preset=preset))
        out.append(Check(f"{name}: M, C, K, F0", f"the {preset} preset's half-car (written by "
                         "hand)", _matrices(v.model, h.model), 1e-12, float(v.model.M[0, 0])))
    return out


def _independent() -> list[Check]:
    out = []
    for name in ("mixer-6x4", "mixer-6x4-3d"):
        dofs, M, C, K, F0, inputs = reference_model(shipped_text(name), "full")
        v = load_vehicle(name, load_case="full")
        cols = [v.model.inputs.index(i) for i in inputs]
        err = max(_rel(v.model.M, M), _rel(v.model.C, C), _rel(v.model.K, K),
                  _rel(v.model.F0[:, cols], F0))
        out.append(Check(f"{name} (full): M, C, K, F0", "an independent assembly (tomllib, "
                         "energies written out)", err, 1e-12, float(v.total_mass)))
    return out


def _symmetric_modes() -> list[Check]:
    flat, space = load_vehicle("mixer-6x4"), load_vehicle("mixer-6x4-3d")
    w2 = linalg.eigh(flat.model.K, flat.model.M, eigvals_only=True)
    w3 = linalg.eigh(space.model.K, space.model.M, eigvals_only=True)
    err = max(float(np.min(np.abs(w3 - lam)) / lam) for lam in w2)
    return [Check("mixer-6x4-3d: bounce and pitch eigenvalues", "mixer-6x4's (left and right "
                  "items of half the rate)", err, 1e-9, float(np.sqrt(w2[0])))]


def _statics() -> list[Check]:
    """The frame on two supports (steer springs, trunnion): its loads from a force and a
    moment balance alone, the bogie's symmetric beam sharing its load equally."""
    v = load_vehicle("mixer-6x4", load_case="full")
    vals, g = v.spec.values, G_STANDARD
    above = [(vals[f"{p}.mass"], vals[f"{p}.x"]) for p in ("engine", "cab", "seat", "body")]
    above.append((vals["body.payload.load_cases.full"], vals["body.payload.x"]))
    W = sum(m for m, _ in above) * g
    Mo = sum(m * x for m, x in above) * g
    xs, xt = vals["steer.x"], vals["rear_bogie.beam.x"]
    f_steer = (Mo - W * xt) / (xs - xt)
    loads = {a["part"]: a["load_n"] for a in v.static().to_dict()["axles"]}
    hand = [f_steer + vals["steer.mass"] * g,
            0.5 * (W - f_steer + vals["rear_bogie.beam.mass"] * g)
            + vals["rear_bogie.axle1.mass"] * g]
    got = [loads["steer"], loads["rear_bogie_axle1"]]
    return [Check("mixer-6x4 (full): steer and drive axle loads", "force and moment balance "
                  "by hand", _rel(got, hand), 1e-9, float(got[0]))]


def _stiff_cab() -> list[Check]:
    """Cab mounts at 1e9 N/m against the cab merged into the frame by hand (empty: no
    payload, so heights play no part; the merged inertia m (x - x_G)^2 only, mounts
    being vertical)."""
    text = shipped_text("mixer-6x4")
    v = load_vehicle("mixer-6x4", load_case="empty")
    vals = v.spec.values
    m_b, x_b, j_b = (vals[f"body.{k}"] for k in ("mass", "x", "pitch_inertia"))
    m_c, x_c, j_c = (vals[f"cab.{k}"] for k in ("mass", "x", "pitch_inertia"))
    m = m_b + m_c
    x = (m_b * x_b + m_c * x_c) / m
    j = j_b + m_b * (x_b - x) ** 2 + j_c + m_c * (x_c - x) ** 2
    merged = (text[:text.index("[cab]")] + text[text.index("[seat]"):]).replace(
        'on = "cab"\n', "")
    body = merged.index("[body]")
    tail = merged[body:].replace("mass_kg = 7500.0", f"mass_kg = {m!r}").replace(
        "x_m = -2.6", f"x_m = {x!r}").replace("z_m = 1.4\n", "").replace(
        "pitch_inertia_kg_m2 = 37000.0", f"pitch_inertia_kg_m2 = {j!r}")
    target = modes(Vehicle(read_vehicle_text(merged[:body] + tail, "bolted"),
                           load_case="empty")).omega_rad_s[:4]
    stiff = v.with_values({"cab.front_mount.k": 1e9, "cab.rear_mount.k": 1e9})
    got = modes(stiff).omega_rad_s[:4]
    return [Check("mixer-6x4, cab mounts at 1e9 N/m: 4 lowest modes", "the cab bolted to the "
                  "frame (merged by hand)", _rel(got, target), 1e-5, float(got[0]))]


def _spatial_ride() -> list[Check]:
    m3d = load_vehicle("mixer-6x4-3d")
    spec = ride(m3d, "D", 50.0, duration_s=120.0)
    time = ride(m3d, "D", 50.0, duration_s=120.0, method="time", seed=4)
    err = max(abs(time.axes[a].a_w_rms / spec.axes[a].a_w_rms - 1) for a in "zxy")
    return [Check("mixer-6x4-3d, class D, 50 km/h: a_w z, x, y", "two generated tracks in "
                  "time, 120 s (against the cross-spectral route)", err, 0.10,
                  float(spec.axes["z"].a_w_rms))]


def vehicle_checks() -> list[Check]:
    return (_presets() + _independent() + _symmetric_modes() + _statics() + _stiff_cab()
            + _spatial_ride())
