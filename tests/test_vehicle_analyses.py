"""Every analysis on the vehicle files: roads on many axles and two tracks, the seat's
three axes, control on any leg and the LQR bound, each against a reference of its own."""

import json
import math

import numpy as np
import pytest
from scipy import integrate, linalg, signal

from mixervib.cli import main
from mixervib.comfort.lqr import (
    FORCE_WEIGHT,
    augmented,
    covariance,
    lqr_bound,
    lqr_leg,
    road_block,
    weighting_block,
)
from mixervib.comfort.ride import ride, track_width
from mixervib.comfort.weighting import WEIGHTINGS
from mixervib.control.iff import IFFController, closed_loop
from mixervib.control.performance import iff_performance, skyhook_closed_loop, stability
from mixervib.control.robustness import robustness
from mixervib.control.rootlocus import root_locus
from mixervib.errors import AnalysisInputError
from mixervib.excitation.road import class_level, road_psd
from mixervib.excitation.tracks import (
    Coherence,
    isotropic_coherence,
    parse_coherence,
    two_track_profile,
)
from mixervib.linear.inputs import input_terms
from mixervib.vehicles import load_vehicle


@pytest.fixture(scope="module")
def m6():
    return load_vehicle("mixer-6x4")


@pytest.fixture(scope="module")
def m3d():
    return load_vehicle("mixer-6x4-3d")


# --- roads ---------------------------------------------------------------------------

def test_every_tyre_meets_the_road_at_its_own_distance(m6):
    terms = input_terms(m6.state_space(), "road", speed_m_s=10.0)
    delays = {m6.state_space().inputs[i]: d for i, _, d in terms}
    assert delays == pytest.approx({"road_steer": 0.0, "road_drive1": 0.3825,
                                    "road_drive2": 0.5175}, rel=1e-12)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("w", [2.0, 2.5, 3.0])
@pytest.mark.parametrize("n", [0.01, 0.05, 0.2])
def test_isotropic_coherence_is_the_integral_of_the_2d_spectrum(w, n):
    """gamma(n) = int S(n, nu) cos(2 pi nu B) dnu / int S(n, nu) dnu, S ~ |k|^-(w+1)."""
    B = 1.9

    def s2(nu):
        return (n * n + nu * nu) ** (-(w + 1) / 2)

    num = integrate.quad(s2, 0, np.inf, weight="cos", wvar=2 * np.pi * B)[0]
    den = integrate.quad(s2, 0, np.inf)[0]
    assert isotropic_coherence(n, B, w) == pytest.approx(num / den, rel=1e-7)


def test_generated_tracks_have_the_coherence_they_were_asked_for():
    """Welch estimates from a long pair: each track's PSD is G_d, their normalised
    cross-spectrum the isotropic coherence."""
    level, dx, B = class_level("C"), 0.1, 1.9
    pair = two_track_profile(lambda n: road_psd(n, level), 2**19, dx, B, Coherence(),
                             seed=3, n_min=0.011)
    n, s_ll = signal.welch(pair.left_m, fs=1 / dx, nperseg=4096)
    _, s_rr = signal.welch(pair.right_m, fs=1 / dx, nperseg=4096)
    _, s_lr = signal.csd(pair.left_m, pair.right_m, fs=1 / dx, nperseg=4096)
    band = (n > 0.03) & (n < 0.5)
    g = road_psd(n[band], level)
    np.testing.assert_allclose(s_ll[band] / g, 1.0, atol=0.15)
    np.testing.assert_allclose(s_rr[band] / g, 1.0, atol=0.15)
    gamma = s_lr.real[band] / np.sqrt(s_ll[band] * s_rr[band])
    np.testing.assert_allclose(gamma, isotropic_coherence(n[band], B), atol=0.08)


def test_coherence_options_are_checked(tmp_path):
    assert parse_coherence("0.5")(np.array([0.1, 1.0]), 2.0).tolist() == [0.5, 0.5]
    f = tmp_path / "coh.csv"
    f.write_text("n,gamma\n0.01,1\n1,0\n")
    assert parse_coherence(str(f))(0.505, 2.0) == pytest.approx(0.5)
    from mixervib.errors import AnalysisInputError

    with pytest.raises(AnalysisInputError, match="accepted: isotropic"):
        parse_coherence("1.5")
    f.write_text("0.01,2\n1,0\n")
    with pytest.raises(AnalysisInputError, match="gamma must lie in"):
        parse_coherence(str(f))


def test_two_identical_tracks_give_the_planar_truck(m6, m3d):
    flat = ride(m6, "C", 60.0)
    same = ride(m3d, "C", 60.0, coherence=Coherence("constant", 1.0))
    assert same.axes["z"].a_w_rms == pytest.approx(flat.axes["z"].a_w_rms, rel=1e-9)
    assert same.axes["x"].a_w_rms == pytest.approx(flat.axes["x"].a_w_rms, rel=1e-9)
    assert same.axes["y"].a_w_rms < 1e-9 * flat.axes["z"].a_w_rms  # nothing rolls it


def test_spatial_spectral_route_agrees_with_the_time_route(m3d):
    """Two generated tracks (time) against the cross-spectral input (spectral), each
    axis within 10 %."""
    spec = ride(m3d, "D", 50.0, duration_s=120.0)
    time = ride(m3d, "D", 50.0, duration_s=120.0, method="time", seed=4)
    for axis in ("z", "x", "y"):
        assert time.axes[axis].a_w_rms == pytest.approx(spec.axes[axis].a_w_rms, rel=0.10), axis
    assert track_width(m3d) == pytest.approx((2.05 + 1.85 + 1.85) / 3)


def test_three_axes_follow_iso_2631(m6):
    r = ride(m6, "C", 60.0).to_dict()
    assert set(r["axes"]) == {"z", "x"}
    assert r["axes"]["x"]["weighting"] == "Wd" and r["axes"]["x"]["k"] == 1.4
    a_v = math.hypot(r["axes"]["z"]["a_w_rms"], 1.4 * r["axes"]["x"]["a_w_rms"])
    assert r["a_v_rms"] == pytest.approx(a_v, rel=1e-12)
    worst = max(r["axes"]["z"]["a_w_rms"], 1.4 * r["axes"]["x"]["a_w_rms"])
    assert r["a8"] == pytest.approx(worst, rel=1e-12)  # 8 h a day: A(8) = the worst k a_w
    assert r["a_w_rms"] == r["axes"]["z"]["a_w_rms"]


def test_fore_aft_at_the_seat_is_the_cab_pitch_at_its_height(m6):
    """seat_acc_x = -(z_seat - z_cab) theta_cab'': against the cab pitch output."""
    from mixervib.linear.frequency import frequency_response

    w = np.geomspace(1, 100, 50)
    x = frequency_response(m6, "road_heave", "seat_acc_x", w).H[0, 0]
    th = frequency_response(m6, "road_heave", "cab_pitch_acc", w).H[0, 0]
    h = m6.spec.values["seat.z"] - m6.spec.values["cab.z"]
    np.testing.assert_allclose(x, -h * th, rtol=1e-12)


# --- control on any leg --------------------------------------------------------------

def test_iff_on_the_cab_leg(m6):
    perf = iff_performance(m6, IFFController(30.0, leg="cab_rear_mount"))
    d = perf.to_dict()
    assert d["stable"] and d["leg"] == "cab_rear_mount" and d["window_dof"] == "cab_bounce"
    assert d["peak_reduction_db"] > 0
    rl = root_locus(m6.state_space(), leg="cab_rear_mount", n=60)
    assert rl.to_dict()["stable_at_every_gain"]
    sky = skyhook_closed_loop(m6.state_space(), 3000.0, "cab_rear_mount")
    assert stability(sky.A, sky.B)["stable"]


def test_skyhook_on_the_seat_is_iff_times_the_mass(m6):
    """F = m a on a point mass: -(g/s) F = -g m v, so IFF at g is skyhook at g m."""
    from mixervib.linear.frequency import frequency_response

    ss = m6.state_space()
    g = 15.0
    w = np.geomspace(2, 200, 60)
    a = frequency_response(closed_loop(ss, IFFController(g)), "road_heave", "seat_disp", w).H
    m = m6.spec.values["seat.mass"]
    b = frequency_response(skyhook_closed_loop(ss, g * m), "road_heave", "seat_disp", w).H
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_robustness_on_a_vehicle_file(m6):
    r = robustness(m6, IFFController(20.0), n=8, spread=0.2)
    d = r.to_dict()
    assert [c["load_case"] for c in d["load_cases"]] == ["empty", "half", "full"]
    assert d["monte_carlo"]["varied"][0] == "steer.mass"
    assert d["monte_carlo"]["fraction_stable"] == 1.0


@pytest.mark.parametrize("controller", [
    IFFController(20.0), IFFController(600.0, leak_rad_s=2.0), IFFController(1e6),
    IFFController(20.0, sensor="passive"), IFFController(-20.0, sensor="passive")],
    ids=["paper-gain", "leaky", "huge-gain", "passive-sensor", "passive-negative"])
def test_stacked_monte_carlo_equals_the_trucks_one_by_one(paper, controller):
    """The Monte Carlo's stacked evaluation (one assembly, one eigen-decomposition, the
    stacked stability verdict and the batched peak search) against each truck built and
    analysed alone (its own state space, closed loop, scipy's left eigenvectors for the
    rounding bounds, its modes for the window): the same verdicts, zeta to 1e-12, the peak
    reduction to 1e-9 dB (the peak search's own tolerance is 1e-10 of a grid step)."""
    from mixervib.control import robustness as rob

    values = rob.variant_values(paper, 30, 0.3, 3)
    stable, zeta, red = rob._stack(paper, controller, values, 30)
    ref = [rob._one(truck, controller) for truck in rob.variants(paper, 30, 0.3, 3)]
    ref_stable, ref_zeta, ref_red = (np.array(x) for x in zip(*ref, strict=True))
    assert np.array_equal(stable, ref_stable)
    np.testing.assert_allclose(zeta, ref_zeta, rtol=0, atol=1e-12)
    np.testing.assert_allclose(red, ref_red, rtol=0, atol=1e-9 if controller.gain < 1e5
                               else 1e-7)


@pytest.mark.parametrize("leg", ["seat", "cab_rear_mount"])
def test_stacked_monte_carlo_on_a_vehicle_file(leg):
    """The same check on a vehicle file's trucks, on the seat and on a cab mount's leg."""
    from mixervib.control import robustness as rob

    car = load_vehicle("mixer-8x4")
    controller = IFFController(20.0 if leg == "seat" else 1000.0, leg=leg)
    values = rob.variant_values(car, 8, 0.3, 5)
    stable, zeta, red = rob._stack(car, controller, values, 8)
    ref = [rob._one(truck, controller) for truck in rob.variants(car, 8, 0.3, 5)]
    ref_stable, ref_zeta, ref_red = (np.array(x) for x in zip(*ref, strict=True))
    assert stable.all() and np.array_equal(stable, ref_stable)
    np.testing.assert_allclose(zeta, ref_zeta, rtol=0, atol=1e-12)
    np.testing.assert_allclose(red, ref_red, rtol=0, atol=1e-9)


def test_stacked_stability_verdicts_equal_the_single_test():
    """stable_stack (left eigenvectors from V^-1) against stability (scipy's left
    eigenvectors) on random stable, unstable and marginal systems, and on systems with an
    uncontrollable and a controllable pole at the origin."""
    from mixervib.control.stability import stability, stable_stack

    rng = np.random.default_rng(4)
    A, B = [], []
    for k in range(60):
        a = rng.normal(size=(6, 6)) - (k % 3) * 1.5 * np.eye(6)
        b = rng.normal(size=(6, 2))
        if k % 5 == 0:  # a pole at the origin that no input moves
            a[:, 0] = 0.0
            a[0, :] = 0.0
            b[0, :] = 0.0
        elif k % 5 == 1:  # one that an input moves
            a[:, 0] = 0.0
        A.append(a)
        B.append(b)
    A, B = np.array(A), np.array(B)
    ev, V = np.linalg.eig(A)
    got = stable_stack(A, B, ev, V, np.linalg.inv(V))
    ref = np.array([stability(a, b)["stable"] for a, b in zip(A, B, strict=True)])
    assert np.array_equal(got, ref)
    assert 5 < ref.sum() < 55  # both verdicts occur
    assert not stable_stack(A[:1] * np.nan, B[:1], ev[:1] * np.nan, V[:1], V[:1]).any()


@pytest.mark.parametrize("sensor, gains, leak, leg", [
    ("total", np.geomspace(1e-3, 1e5, 200), 0.0, "seat"),
    ("passive", -np.geomspace(1e-2, 1e5, 200), 0.0, "seat"),  # the boundary is inside
    ("total", np.geomspace(1e-1, 1e4, 50), 3.0, "seat"),
    ("total", np.geomspace(1.0, 1e5, 40), 0.0, "cab_rear_mount")])
def test_stable_gains_equal_the_loops_one_by_one(paper, sensor, gains, leak, leg):
    from mixervib.control.performance import stable_gains

    ss = (paper if leg == "seat" else load_vehicle("mixer-8x4")).state_space()
    got = stable_gains(ss, gains, sensor=sensor, leak_rad_s=leak, leg=leg)
    ref = [stability(c.A, c.B)["stable"] for c in (
        closed_loop(ss, IFFController(float(g), sensor, leak, leg)) for g in gains)]
    assert np.array_equal(got, ref)
    if sensor == "passive":
        assert 0 < got.sum() < got.size  # both sides of the stability limit
    with pytest.raises(AnalysisInputError, match="gain"):
        stable_gains(ss, [1.0, 2e9], sensor=sensor, leg=leg)


# --- the LQR bound --------------------------------------------------------------------

@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_weighting_block_is_the_standard_filter(name):
    A, B, C, D = weighting_block(WEIGHTINGS[name])
    f = np.geomspace(0.05, 300, 200)
    h = np.array([(C @ np.linalg.solve(2j * np.pi * x * np.eye(A.shape[0]) - A, B) + D)[0, 0]
                  for x in f])
    np.testing.assert_allclose(h, WEIGHTINGS[name].response(f), rtol=1e-10)


def test_pade_chain_delays_every_tyre():
    """Each tap is 1 / (s + w0) e^(-s tau) within 1 % (magnitude and phase) to 20 Hz."""
    v, delays = 15.0, np.array([0.0, 3.825, 5.175]) / 15.0
    A, B, C, S = road_block(delays, v, class_level("C"))
    w0 = 2 * np.pi * 0.011 * v
    for f in (0.5, 3.0, 12.0, 20.0):
        s = 2j * np.pi * f
        h = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B)[:, 0]
        np.testing.assert_allclose(h, np.exp(-s * delays) / (s + w0), rtol=0.01)


@pytest.mark.parametrize("name", ["mixer-6x4", "mixer-8x4"])
@pytest.mark.parametrize("kmh", [30.0, 60.0, 90.0])
def test_augmented_plant_gives_the_spectral_routes_a_w(name, kmh):
    car = load_vehicle(name)
    aug = augmented(car, "seat", kmh / 3.6, class_level("C"))
    P = covariance(aug.A, aug.Bw, aug.intensity)
    exact = ride(car, "C", kmh).axes["z"].a_w_rms
    assert math.sqrt(aug.C_aw @ P @ aug.C_aw) == pytest.approx(exact, rel=0.025)


def _lqr_weights(aug, rho):
    cz = np.vstack([aug.C_aw, math.sqrt(rho) * aug.C_stroke, np.zeros_like(aug.C_aw)])
    dz = np.array([[0.0], [math.sqrt(rho) * aug.D_stroke], [math.sqrt(FORCE_WEIGHT)]])
    return cz.T @ cz, dz.T @ dz, cz.T @ dz


def _are_residual(aug, Q, R, N, X):
    r = (aug.A.T @ X + X @ aug.A - (X @ aug.Bu + N) @ np.linalg.solve(R, aug.Bu.T @ X + N.T)
         + Q)
    return np.abs(r).max() / max(np.abs(Q).max(), np.abs(X @ aug.A).max())


@pytest.mark.parametrize("rho", [1e-2, 1e2, 1e5, 1e8])
def test_riccati_solution_against_scipys(rho):
    """Laub's Hamiltonian Schur method (comfort.lqr.riccati) on mixer-8x4's 117-state
    plant against scipy's QZ of the extended pencil: a residual of the Riccati equation
    below 1e-9 of its terms and never above scipy's (measured 1e-12 to 2e-10 against 6e-9
    to 2e-6), X symmetric positive semi-definite, and the gains equal to scipy's to that
    solver's own accuracy."""
    from mixervib.comfort.lqr import riccati

    aug = augmented(load_vehicle("mixer-8x4"), "seat", 60 / 3.6, class_level("C"))
    Q, R, N = _lqr_weights(aug, rho)
    X = riccati(aug.A, aug.Bu, Q, R, N)
    ref = linalg.solve_continuous_are(aug.A, aug.Bu, Q, R, s=N)
    ours, theirs = _are_residual(aug, Q, R, N, X), _are_residual(aug, Q, R, N, ref)
    assert ours < 1e-9 and ours <= theirs
    assert np.array_equal(X, X.T) and np.linalg.eigvalsh(X).min() > -1e-9 * np.abs(X).max()
    K, K_ref = (np.linalg.solve(R, aug.Bu.T @ x + N.T) for x in (X, ref))
    np.testing.assert_allclose(K, K_ref, rtol=0, atol=max(1e-8, 10 * theirs)
                               * np.abs(K_ref).max())
    assert np.linalg.eigvals(aug.A - aug.Bu @ K).real.max() < 0  # stabilising


def test_lqr_gain_and_rms_by_independent_routes(m6):
    """Our Riccati solution's gain against scipy's Riccati solver; the closed loop's
    Lyapunov r.m.s. against an integral over frequency."""
    aug = augmented(m6, "seat", 60 / 3.6, class_level("C"))
    rho = 3000.0
    K, (aw, stroke, force) = lqr_leg(aug, rho)
    Q, R, N = _lqr_weights(aug, rho)
    X = linalg.solve_continuous_are(aug.A, aug.Bu, Q, R, s=N)
    K2 = np.linalg.solve(R, aug.Bu.T @ X + N.T)
    np.testing.assert_allclose(K, K2, rtol=0, atol=max(1e-8, 10 * _are_residual(
        aug, Q, R, N, X)) * np.abs(K2).max())
    Acl = aug.A - aug.Bu @ K
    w = np.geomspace(1e-2, 5e3, 6000)
    n = Acl.shape[0]
    g = np.array([aug.C_aw @ np.linalg.solve(1j * x * np.eye(n) - Acl, aug.Bw[:, 0])
                  for x in w])
    ms = integrate.trapezoid(np.abs(g) ** 2, w) * aug.intensity / np.pi
    assert math.sqrt(ms) == pytest.approx(aw, rel=5e-3)


@pytest.mark.parametrize("name,leg,kmh", [
    ("mixer-6x4", "seat", 60.0), ("mixer-6x4", "cab_rear_mount", 60.0),
    ("typical-halfcar", "seat", 60.0),
    ("mixer-6x4", "cab_rear_mount", 30.0)])  # python-control's lqr gave no bound here
def test_no_controller_beats_the_bound(name, leg, kmh):
    b = lqr_bound(load_vehicle(name), leg=leg, road_class="C", speed_kmh=kmh, gain=20.0)
    d = b.to_dict()
    assert d["lqr"]["stroke_rms_m"] == pytest.approx(d["iff"]["stroke_rms_m"], rel=1e-3)
    assert d["lqr"]["a_w_rms"] < d["iff"]["a_w_rms"]
    assert abs(d["model_error"]) < 0.025
    aw = [a for a, _ in b.front]
    assert all(x <= y * (1 + 1e-9) for x, y in zip(aw, aw[1:], strict=False))


# --- the command line -----------------------------------------------------------------

@pytest.fixture
def run(capsys):
    def go(*argv):
        code = main(list(argv))
        out, err = capsys.readouterr()
        return code, out, err

    return go


def test_vehicles_lists_the_shipped_ones(run):
    code, out, _ = run("vehicles", "--json")
    rows = json.loads(out)["vehicles"]
    assert code == 0 and [r["name"] for r in rows] == ["paper-halfcar", "typical-halfcar",
                                                       "mixer-6x4", "mixer-8x4", "mixer-6x4-3d"]
    r = rows[4]
    assert (r["kind"], r["dofs"], r["axles"]) == ("spatial", 17, 3)
    assert r["total_mass_kg"] == pytest.approx(32000.0)


def test_vehicle_show_toml_reads_back(tmp_path, run):
    out = tmp_path / "m.toml"
    code, _, err = run("vehicle", "show", "mixer-6x4", "--set", "steer.tyre.k=1.5e6", "-o",
                       str(out))
    assert code == 0 and "wrote" in err
    code, text, _ = run("static", "--vehicle", str(out), "--json")
    d = json.loads(text)
    assert code == 0 and d["tyre_load_sum_n"] == pytest.approx(d["total_weight_n"], rel=1e-12)
    shipped = run("vehicle", "show", "mixer-6x4", "--toml")[1]
    assert shipped.startswith("# mixervib vehicle: mixer-6x4")


def test_model_commands_take_a_vehicle(run):
    for argv in (["modes"], ["frf", "--input", "road", "--speed", "40"],
                 ["simulate", "--input", "road", "--signal", "bump", "--speed", "30"],
                 ["iff", "--leg", "cab_rear_mount"], ["rootlocus", "--n", "40"],
                 ["ride", "--road-class", "B"], ["matrices"], ["statespace"], ["params"],
                 ["static"], ["lqr", "--speed", "50"]):
        code, out, err = run(*argv, "--vehicle", "mixer-6x4", "--load-case", "empty", "--json")
        assert code == 0, (argv, err)
        d = json.loads(out)
        assert d["vehicle"] == "mixer-6x4" and d["load_case"] == "empty", argv
    for argv in (["equations"], ["signals"]):  # the same for every load case
        code, out, err = run(*argv, "--vehicle", "mixer-6x4-3d", "--json")
        assert code == 0 and json.loads(out)["vehicle"] == "mixer-6x4-3d", (argv, err)


def test_vehicle_option_errors_are_one_line(run):
    cases = [(["modes", "--vehicle", "mixer-6x5"], "did you mean mixer-6x4"),
             (["modes", "--vehicle", "mixer-6x4", "--preset", "paper"], "name two trucks"),
             (["modes", "--vehicle", "mixer-6x4", "--set", "steer.tyre.kk=1"],
              "did you mean steer.tyre.k"),
             (["modes", "--set", "steer.tyre.k=1e6"], "a dotted name is a vehicle file's"),
             (["modes", "--vehicle", "mixer-6x4", "--load-case", "ful"], "did you mean full"),
             (["modes", "--vehicle", "mixer-6x4", "--load-case", "full", "--concrete-kg",
               "100"], "both set the load"),
             (["iff", "--vehicle", "mixer-6x4", "--leg", "cab"], "not an actuator leg"),
             (["ride", "--vehicle", "mixer-6x4", "--coherence", "0.5"], "needs a spatial"),
             (["ride", "--vehicle", "mixer-6x4-3d", "--coherence", "2"], "accepted: isotropic")]
    for argv, message in cases:
        code, out, err = run(*argv)
        assert code == 2 and message in err and err.count("\n") == 1, (argv, err)
