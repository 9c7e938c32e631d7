"""Vehicle files: the shipped trucks against independent references, the reader's errors.

References that share no code with the builder: the parameter presets' hand-written
half-car (lumped/halfcar.py), an assembly written here from the TOML with tomllib
(mixervib.vehicles.reference), force and moment balances by hand, the planar truck for the
spatial one's symmetric modes, and the limit of stiff cab mounts.
"""

import warnings

import numpy as np
import pytest
from scipy import linalg

from mixervib import HalfCar
from mixervib.errors import ImplausibleParameterWarning, ParameterError
from mixervib.linear.frequency import frequency_response
from mixervib.linear.modal import modes
from mixervib.params import load_case, load_params
from mixervib.vehicles import load_vehicle, vehicle_names
from mixervib.vehicles.base import G_STANDARD
from mixervib.vehicles.catalogue import shipped_text
from mixervib.vehicles.reader import read_vehicle_text
from mixervib.vehicles.reference import reference_model

MAPS = ("M", "C", "K", "F0", "F1", "Yq", "Yv", "Ya", "Y0", "Y1")


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def test_shipped_names_are_the_contract():
    assert vehicle_names() == ("paper-halfcar", "typical-halfcar", "mixer-6x4", "mixer-8x4",
                               "mixer-6x4-3d")


@pytest.mark.parametrize("name", ["paper-halfcar", "typical-halfcar", "mixer-6x4",
                                  "mixer-8x4", "mixer-6x4-3d"])
def test_shipped_files_read_without_warnings(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImplausibleParameterWarning)
        read_vehicle_text(shipped_text(name), name)


@pytest.mark.parametrize("name,preset", [("paper-halfcar", "paper"),
                                         ("typical-halfcar", "typical")])
@pytest.mark.parametrize("case", ["empty", "half", "full"])
def test_halfcar_files_are_the_presets(name, preset, case):
    """Same DOFs, inputs, outputs (in order) and every matrix to 1e-12, each load case."""
    v = load_vehicle(name, load_case=case)
    h = HalfCar(load_case(load_params(preset=preset), case))
    assert v.dofs == h.dofs and v.model.inputs == h.model.inputs
    assert v.model.outputs == h.model.outputs
    for key in MAPS:
        assert _rel(getattr(v.model, key), getattr(h.model, key)) < 1e-12, key


@pytest.mark.parametrize("name,preset", [("paper-halfcar", "paper"),
                                         ("typical-halfcar", "typical")])
def test_halfcar_files_give_the_presets_results(name, preset):
    v, h = load_vehicle(name), HalfCar(preset)
    mv, mh = modes(v), modes(h)
    np.testing.assert_allclose(mv.omega_rad_s, mh.omega_rad_s, rtol=1e-9)
    np.testing.assert_allclose(mv.zeta, mh.zeta, rtol=1e-9)
    w = np.geomspace(1.0, 3e3, 400)
    for inp in ("road", "road_heave", "seat_actuator"):
        a = frequency_response(v, inp, "seat_acc", w, speed_m_s=15.0).H
        b = frequency_response(h, inp, "seat_acc", w, speed_m_s=15.0).H
        assert _rel(a, b) < 1e-9, inp
    sv, sh = v.static().to_dict(), h.static().to_dict()
    np.testing.assert_allclose([t["load_n"] for t in sv["tyres"]],
                               [t["load_n"] for t in sh["tyres"]], rtol=1e-9)


def test_payload_mass_matches_with_concrete():
    from mixervib.params import with_concrete

    v = load_vehicle("typical-halfcar", payload_kg=4321.0)
    h = HalfCar(with_concrete(load_params(preset="typical"), 4321.0))
    for key in ("M", "K", "C", "F0", "Yq"):
        assert _rel(getattr(v.model, key), getattr(h.model, key)) < 1e-12, key


@pytest.mark.parametrize("name", ["mixer-6x4", "mixer-6x4-3d", "mixer-8x4"])
@pytest.mark.parametrize("case", ["empty", "full"])
def test_mixers_equal_an_independent_assembly(name, case):
    dofs, M, C, K, F0, inputs = reference_model(shipped_text(name), case)
    v = load_vehicle(name, load_case=case)
    assert list(v.dofs) == dofs
    assert [i for i in v.model.inputs if i.startswith("road")] == inputs
    assert _rel(v.model.M, M) < 1e-12
    assert _rel(v.model.K, K) < 1e-12
    assert _rel(v.model.C, C) < 1e-12
    cols = [v.model.inputs.index(i) for i in inputs]
    assert _rel(v.model.F0[:, cols], F0) < 1e-12


def test_spatial_mixer_keeps_the_planar_modes():
    """Left and right items of half the rate: bounce and pitch modes exactly the planar
    truck's, roll modes added."""
    flat, space = load_vehicle("mixer-6x4"), load_vehicle("mixer-6x4-3d")
    w2 = linalg.eigh(flat.model.K, flat.model.M, eigvals_only=True)
    w3 = linalg.eigh(space.model.K, space.model.M, eigvals_only=True)
    for lam in w2:
        assert np.min(np.abs(w3 - lam)) < 1e-9 * lam
    assert len(w3) - len(w2) == 6  # roll of frame, cab, bogie beam and three axles
    ev2 = np.linalg.eigvals(flat.state_space().A)
    ev3 = np.linalg.eigvals(space.state_space().A)
    for lam in ev2:
        assert np.min(np.abs(ev3 - lam)) < 1e-8 * abs(lam)


@pytest.mark.parametrize("name", ["mixer-6x4", "mixer-6x4-3d"])
@pytest.mark.parametrize("case", ["empty", "full"])
def test_static_loads_balance_by_hand(name, case):
    """The frame rests on two supports (the steer springs and the bogie's trunnion), so
    its loads follow from a force and a moment balance alone; the bogie's symmetric beam
    shares its load equally between its axles."""
    v = load_vehicle(name, load_case=case)
    s = v.static().to_dict()
    g = G_STANDARD
    assert s["tyre_load_sum_n"] == pytest.approx(v.total_mass * g, rel=1e-12)
    parts = v.spec
    vals = parts.values
    # everything above the steer springs and the trunnion, with its x
    above = [(vals["engine.mass"], vals["engine.x"]), (vals["cab.mass"], vals["cab.x"]),
             (vals["seat.mass"], vals["seat.x"]), (vals["body.mass"], vals["body.x"]),
             (vals[f"body.payload.load_cases.{case}"], vals["body.payload.x"])]
    W = sum(m for m, _ in above) * g
    Mo = sum(m * x for m, x in above) * g  # moment about the origin, N m
    xs, xt = vals["steer.x"], vals["rear_bogie.beam.x"]
    f_steer = (Mo - W * xt) / (xs - xt)  # moments about the trunnion
    f_trunnion = W - f_steer
    loads = {a["part"]: a["load_n"] for a in s["axles"]}
    assert loads["steer"] == pytest.approx(f_steer + vals["steer.mass"] * g, rel=1e-9)
    per_axle = 0.5 * (f_trunnion + vals["rear_bogie.beam.mass"] * g)
    for ax in ("rear_bogie_axle1", "rear_bogie_axle2"):
        assert loads[ax] == pytest.approx(per_axle + vals[f"{ax.replace('_axle', '.axle')}"
                                                         ".mass"] * g, rel=1e-9)


def test_mixer_axle_loads_match_their_sources():
    """docs/vehicles.md: 6x4 loaded about 8.5 t steer and 2 x 11.7 t tandem (ratings 9 t
    and 2 x 13 t, 33 t gross); empty about 6 t and 2 x 3.4 t (12.8 t tare). 8x4 loaded 8.7
    and 7.4 t steers, 2 x 10.1 t tandem (36.2 t); 14.6 t tare."""
    def tonnes(name, case):
        s = load_vehicle(name, load_case=case).static().to_dict()
        return [a["load_kg"] / 1e3 for a in s["axles"]]

    np.testing.assert_allclose(tonnes("mixer-6x4", "full"), [8.55, 11.72, 11.72], atol=0.02)
    np.testing.assert_allclose(tonnes("mixer-6x4", "empty"), [5.99, 3.40, 3.40], atol=0.02)
    np.testing.assert_allclose(tonnes("mixer-8x4", "full"), [8.69, 7.38, 10.07, 10.07],
                               atol=0.02)
    for name, ratings in (("mixer-6x4", [9.0, 13.0, 13.0]),
                          ("mixer-8x4", [9.0, 9.0, 13.0, 13.0])):
        assert all(t <= r for t, r in zip(tonnes(name, "full"), ratings, strict=True))


def test_stiff_cab_mounts_tend_to_the_cab_bolted_to_the_frame():
    """The decoupled limit: as the cab mounts stiffen, the truck's low modes tend to those
    of the truck whose cab is part of the frame (mass, centre and inertia merged by hand,
    the seat on the frame). Mounts carry vertical forces only, so the merged inertia is
    the cab's own plus m_cab (x_cab - x_G)^2: the horizontal share m_cab (z_cab - z_G)^2,
    which a bolted cab would add, is not in a model without fore-aft DOFs."""
    text = shipped_text("mixer-6x4")
    v = load_vehicle("mixer-6x4", load_case="empty")  # no payload: heights play no part
    vals = v.spec.values
    m_b, x_b, z_b, j_b = (vals[f"body.{k}"] for k in ("mass", "x", "z", "pitch_inertia"))
    m_c, x_c, z_c, j_c = (vals[f"cab.{k}"] for k in ("mass", "x", "z", "pitch_inertia"))
    m = m_b + m_c
    x = (m_b * x_b + m_c * x_c) / m
    j = j_b + m_b * (x_b - x) ** 2 + j_c + m_c * (x_c - x) ** 2
    start, end = text.index("[cab]"), text.index("[seat]")
    merged = (text[:start] + text[end:]).replace('on = "cab"\n', "")
    body = merged.index("[body]")
    tail = merged[body:]
    tail = tail.replace("mass_kg = 7500.0", f"mass_kg = {m!r}").replace(
        "x_m = -2.6", f"x_m = {x!r}").replace("z_m = 1.4\n", "").replace(
        "pitch_inertia_kg_m2 = 37000.0", f"pitch_inertia_kg_m2 = {j!r}")
    bolted = read_vehicle_text(merged[:body] + tail, "bolted")
    from mixervib.vehicles import Vehicle

    target = modes(Vehicle(bolted, load_case="empty")).omega_rad_s[:4]
    errors = []
    for k in (1e7, 1e8, 1e9):
        stiff = v.with_values({"cab.front_mount.k": k, "cab.rear_mount.k": k})
        errors.append(np.max(np.abs(modes(stiff).omega_rad_s[:4] / target - 1)))
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-5


def test_batched_matrices_of_a_vehicle_equal_one_by_one():
    from mixervib.linear.batch import stacked_matrices

    v = load_vehicle("mixer-6x4-3d")
    k = np.array([5e5, 1e6, 2e6])
    xs = np.array([-4.4, -4.5, -4.6])
    a = stacked_matrices(v, {"steer.tyre.k": k, "rear_bogie.beam.x": xs})
    for i in range(3):
        vi = v.with_values({"steer.tyre.k": k[i], "rear_bogie.beam.x": xs[i]})
        for key in ("M", "C", "K", "F0", "Yq", "Ya"):
            assert _rel(a[key][i], getattr(vi.model, key)) < 1e-13, key


def test_batched_modes_of_a_large_vehicle_take_lapack_and_agree():
    """17 DOFs, above the Jacobi kernel's size: the stacked LAPACK path against a loop of
    scipy's generalised eigh."""
    from mixervib.linear.batch import JACOBI_MAX_N, batched_modes, stacked_matrices

    v = load_vehicle("mixer-6x4-3d")
    assert len(v.dofs) > JACOBI_MAX_N
    rng = np.random.default_rng(5)
    a = stacked_matrices(v, {"cab.mass": rng.uniform(700, 1100, 20),
                             "steer.spring.k": rng.uniform(3e5, 5e5, 20)})
    got = batched_modes(a["M"], a["K"])
    for i in range(20):
        ref = np.sqrt(linalg.eigh(a["K"][i], a["M"][i], eigvals_only=True))
        assert _rel(got[i], ref) < 1e-12


# --- the reader's one-line errors ----------------------------------------------------

BASE = shipped_text("typical-halfcar")


@pytest.mark.parametrize("edit,message", [
    (("k_n_m = 6.3e4", "k = 6.3e4"), "k needs a unit: k_n_m"),
    (("k_n_m = 6.3e4", "k_nm = 6.3e4"), "accepted: k_n_m"),
    (("x_m = -0.2\n\n[seat.suspension]", "x_m = -200.0\n\n[seat.suspension]"),
     "looks like millimetres"),
    (('type = "axle"', 'type = "axel"'), "did you mean axle?"),
    (("mass_kg = 100.0", "mass_kg = -100.0"), "seat.mass = -100.0 kg; accepted: above 0"),
    (("mass_kg = 100.0", 'mass_kg = "heavy"'), "accepted: a number in kg"),
    (("[seat]", "[driver]"), "no part named 'seat'"),
    (("[front_axle.tyre]\nlabel", "[front_axle.tyre]\ntrack_m = 2.0\nlabel"),
     "needs kind = 'spatial'"),
    (('kind = "planar"', 'kind = "flat"'), "vehicle.kind = 'flat'"),
    (('on = "engine"', 'on = "engin"'), "did you mean engine?"),
    (("[seat.suspension]", "[seat.suspension]\nwobble = 3"), "seat.suspension.wobble"),
    (('load_case = "full"', 'load_case = "ful"'), "did you mean full?"),
])
def test_reader_errors_are_one_line(edit, message):
    old, new = edit
    assert old in BASE
    text = BASE.replace(old, new, 1)
    if old == "[seat]":
        text = text.replace("[seat.suspension]", "[driver.suspension]")
    with pytest.raises(ParameterError) as exc:
        read_vehicle_text(text, "my.toml")
    text = str(exc.value)
    assert message in text and "\n" not in text and text.startswith("my.toml: ")


def test_units_are_converted():
    text = BASE.replace("k_n_m = 6.3e4", "k_n_mm = 63.0").replace(
        "mass_kg = 9000.0", "mass_t = 9.0").replace("x_m = -4.5", "x_mm = -4500.0")
    v, ref = read_vehicle_text(text), read_vehicle_text(BASE)
    assert v.values == pytest.approx(ref.values, rel=1e-15)


def test_set_takes_dotted_names_and_keys_with_units():
    v = load_vehicle("mixer-6x4", overrides={"rear_bogie.axle1.spring.k": 2.2e6,
                                             "steer.tyre.k_n_mm": 1800.0})
    assert v.spec.values["rear_bogie.axle1.spring.k"] == 2.2e6
    assert v.spec.values["steer.tyre.k"] == 1.8e6
    with pytest.raises(ParameterError, match="did you mean steer.tyre.k"):
        load_vehicle("mixer-6x4", overrides={"steer.tyre.kk": 1.0})
    with pytest.raises(ParameterError, match="accepted: above 0"):
        load_vehicle("mixer-6x4", overrides={"steer.tyre.k": -1.0})
    with pytest.raises(ParameterError, match="load case 'ful' is unknown"):
        load_vehicle("mixer-6x4", load_case="ful")


def test_implausible_values_warn_once_with_the_reason():
    with pytest.warns(ImplausibleParameterWarning, match="seat.suspension.k = 5e\\+08"):
        read_vehicle_text(BASE.replace("k_n_m = 6.3e4", "k_n_m = 5e8"))
