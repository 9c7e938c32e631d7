import control
import numpy as np
import pytest

from mixervib.control.iff import IFFController, closed_loop, loop_matrices, loop_zeros
from mixervib.control.performance import iff_performance, skyhook_closed_loop, stability
from mixervib.control.rootlocus import preumont_max_damping, root_locus, undamped
from mixervib.errors import AnalysisInputError
from mixervib.linear.frequency import frequency_response
from mixervib.linear.statespace import StateSpace
from mixervib.lumped.assembly import assemble
from mixervib.lumped.reference import seat_with_actuator, two_dof_with_iff_leg

M, K, C = 100.0, 5.4e5, 300.0


def seat_ss(m=M, k=K, c=C):
    return StateSpace.from_second_order(assemble(seat_with_actuator(m, k, c)), ("N",))


def sorted_roots(coeffs):
    r = np.roots(coeffs)
    return r[np.lexsort((r.imag, r.real))]


def sorted_eig(A):
    r = np.linalg.eigvals(A)
    return r[np.lexsort((r.imag, r.real))]


@pytest.mark.parametrize("g", [0.5, 20.0, 300.0, 5000.0])
@pytest.mark.parametrize("leak", [0.0, 3.0])
def test_one_dof_total_sensor_poles_closed_form(g, leak):
    """(m s^2 + c s + k)(s + w_i) + g m s^2 = 0: F = m x'' for a seat on a rigid base."""
    cl = closed_loop(seat_ss(), IFFController(g, "total", leak))
    ref = np.polyadd(np.polymul([M, C, K], [1.0, leak]), [g * M, 0.0, 0.0])
    got, want = sorted_eig(cl.A), sorted_roots(ref)
    assert np.allclose(got, want, rtol=1e-8, atol=1e-8 * np.abs(want).max())


@pytest.mark.parametrize("g", [-40.0, -2.0, 3.0, 20.0])
def test_one_dof_passive_sensor_poles_closed_form(g):
    """The paper's eq. 9-10 on a rigid base: m s^3 + c s^2 + (k - g c) s - g k = 0."""
    cl = closed_loop(seat_ss(), IFFController(g, "passive"))
    want = sorted_roots([M, C, K - g * C, -g * K])
    assert np.allclose(sorted_eig(cl.A), want, rtol=1e-8, atol=1e-8 * np.abs(want).max())


def routh_stable_cubic(a3, a2, a1, a0):
    return a3 > 0 and a2 > 0 and a1 > 0 and a0 > 0 and a2 * a1 > a3 * a0


def test_passive_sensor_stability_matches_routh_hurwitz():
    limit = C * K / (M * K - C * C)  # |g| below which a negative gain is stable
    gains = np.concatenate([np.linspace(-3 * limit, 3 * limit, 301), [-1e3, 1e3, 0.05, 20.0]])
    gains = gains[np.abs(np.abs(gains) - limit) > 0.01 * limit]  # not on the boundary
    for g in gains:
        if g == 0:
            continue
        cl = closed_loop(seat_ss(), IFFController(float(g), "passive"))
        assert stability(cl.A, cl.B)["stable"] == routh_stable_cubic(M, C, K - g * C, -g * K), g
    # positive gains, the paper's sign: never stable
    for g in (1e-3, 1.0, 20.0, 1e4):
        cl = closed_loop(seat_ss(), IFFController(g, "passive"))
        assert not stability(cl.A, cl.B)["stable"]


def test_single_mode_leg_matches_preumont_exactly():
    """A mass on a spring with the IFF leg in parallel: G = (s^2 + z^2)/(s^2 + w^2) exactly."""
    m, k1, k_leg = 2.0, 800.0, 200.0
    ss = seat_ss(m=m, k=k1 + k_leg, c=0.0)  # the leg's spring is part of the leg
    # sensor = total leg force minus the spring k1 that is not in the leg: build it directly
    from mixervib.lumped.components import Force, Ground, Inertia, LinkForce, Point, Spring

    x = Point("x", (("x", 1.0),))
    leg = Spring("leg", x, Ground(), k_leg)
    so = assemble([Inertia("x", m), Spring("k1", x, Ground(), k1), leg, Force("seat_actuator", x),
                   LinkForce("seat_leg_force", x, (leg,), ("seat_actuator",))])
    ss = StateSpace.from_second_order(so, ("N",))
    rl = root_locus(ss, gain_max=200.0, n=8000)
    (row,) = rl.max_damping
    w, z = np.sqrt((k1 + k_leg) / m), np.sqrt(k1 / m)
    zf, gf = preumont_max_damping(w, z)
    assert row["zero_rad_s"] == pytest.approx(z, rel=1e-9)
    assert row["zeta_max"] == pytest.approx(zf, rel=1e-4)
    assert row["gain"] == pytest.approx(gf, rel=2e-3)  # the grid's step near the optimum


def test_two_dof_max_damping_against_preumont():
    so = assemble(two_dof_with_iff_leg(1.0, 1.0, 1.0, 1.0, 0.1))
    rl = root_locus(StateSpace.from_second_order(so, ("N",)), gain_max=100.0, n=4000)
    assert len(rl.max_damping) == 2
    for row in rl.max_damping:
        # two well-separated modes: the single-mode formula holds to well under 1 %
        assert row["zeta_max"] == pytest.approx(row["zeta_formula"], rel=5e-3)
        # the optimum is flat in g: the formula's gain is a few percent off
        assert row["gain"] == pytest.approx(row["gain_formula"], rel=0.05)


def test_closed_loop_against_python_control_feedback(paper, typical):
    for car in (paper, typical):
        ss = car.state_space()
        for ctrl in (IFFController(20.0), IFFController(150.0, "total", 5.0)):
            plant = ss.select(inputs=["seat_actuator", "road_front", "road_rear"],
                              outputs=["seat_leg_force", "seat_disp"]).to_control()
            # the controller from the plant's outputs (F, x_P) to its inputs (F_a, z_F, z_R)
            k_full = control.ss([[-ctrl.leak_rad_s]], [[1.0, 0.0]], [[ctrl.gain], [0.0], [0.0]],
                                np.zeros((3, 2)))
            ref = control.feedback(plant, k_full, sign=-1)
            w = np.geomspace(5.0, 5000.0, 300)
            ref_h = control.frequency_response(ref, w).complex[1, 1]  # road_front -> seat_disp
            ours = frequency_response(closed_loop(ss, ctrl), "road_front", "seat_disp", w)()
            assert np.allclose(ours, ref_h, rtol=1e-7, atol=1e-12)
            ref_p = np.sort_complex(control.poles(ref))
            ours_p = np.linalg.eigvals(closed_loop(ss, ctrl).A)
            for p in ref_p:
                assert np.min(np.abs(ours_p - p)) < 1e-6 * max(1.0, abs(p))


def test_total_sensor_stable_for_every_gain(paper, typical):
    for car in (paper, typical):
        ss = car.state_space()
        for g in np.concatenate([np.geomspace(1e-3, 1e6, 400)]):
            cl = closed_loop(ss, IFFController(float(g)))
            st = stability(cl.A, cl.B)
            assert st["stable"], (g, st)
            assert st["uncontrollable_origin_poles"] == 1  # the pure integrator's drift


def test_total_sensor_poles_and_zeros_interlace(paper):
    """Undamped: 0 <= z_1 < w_1 < z_2 < w_2 < ... on the imaginary axis (Preumont)."""
    lm = loop_matrices(undamped(paper.state_space()), "total")
    poles = np.sort(np.abs(np.linalg.eigvals(lm.A).imag))[::2]
    zeros = np.sort(np.abs(loop_zeros(lm).imag))[::2]
    assert np.allclose(np.linalg.eigvals(lm.A).real, 0, atol=1e-6)
    seq = np.empty(poles.size + zeros.size)
    seq[0::2], seq[1::2] = zeros, poles
    assert zeros[0] == pytest.approx(0.0, abs=1e-6)
    assert np.all(np.diff(seq) > 0)


def test_iff_is_skyhook_on_the_half_car(paper):
    """F = m_P x_P'' for the total leg force, so -g/s F = -g m_P x_P': skyhook, exactly."""
    ss = paper.state_space()
    g = 20.0
    w = np.geomspace(10.0, 3000.0, 200)
    a = frequency_response(closed_loop(ss, IFFController(g)), "road_heave", "seat_disp", w)()
    b = frequency_response(skyhook_closed_loop(ss, g * paper.params.m_P), "road_heave",
                           "seat_disp", w)()
    assert np.allclose(a, b, rtol=1e-9)


def test_iff_adds_g_over_two_omega_to_the_seat_damping(paper):
    """On a body 200 times heavier than the seat, IFF adds g / (2 w_1) to zeta_1."""
    perf = iff_performance(paper, IFFController(20.0))
    first = perf.mode_shifts[0]
    added = first["zeta_closed"] - first["zeta_open"]
    assert added == pytest.approx(20.0 / (2 * first["omega_open_rad_s"]), rel=0.02)
    for other in perf.mode_shifts[1:]:  # "IFF affects only the first mode"
        assert abs(other["omega_change_percent"]) < 0.01
        assert abs(other["zeta_closed"] - other["zeta_open"]) < 1e-3


def test_leak_moves_the_integrator_pole(paper):
    cl = closed_loop(paper.state_space(), IFFController(20.0, "total", 2.0))
    st = stability(cl.A, cl.B)
    assert st["stable"] and st["origin_poles"] == 0


def test_controller_validation():
    with pytest.raises(AnalysisInputError, match="sensor = 'force'"):
        IFFController(1.0, "force")
    with pytest.raises(AnalysisInputError, match="gain = -1"):
        IFFController(-1.0, "total")
    with pytest.raises(AnalysisInputError, match="leak = -2"):
        IFFController(1.0, "total", -2.0)


def test_equally_near_poles_are_paired_by_one_rule_not_by_rounding():
    """Where a complex pair meets the real axis both real poles are equally near both
    members of the pair, and rounding (another LAPACK build) used to decide which branch
    was which (the golden root loci swapped two branches on 2026-12-20). Now the upper
    branch is the right-hand one, in both directions and whatever the order of the new
    poles; a pairing that is not a tie is not touched."""
    from mixervib.control.rootlocus import _match

    pair = np.array([-70.0 + 1e-7j, -70.0 - 1e-7j, -5.0 + 0j])
    reals = np.array([-69.4, -77.9, -5.1])
    for new in (reals, reals[[1, 0, 2]]):  # break-in
        np.testing.assert_array_equal(_match(pair, new), [-69.4, -77.9, -5.1])
    for prev in (np.array([-69.4, -70.6, -5.0]), np.array([-70.6, -69.4, -5.0])):  # away
        got = _match(prev.astype(complex), pair)
        right = int(np.argmax(prev[:2]))
        assert got[right].imag > 0 and got[1 - right].imag < 0 and got[2] == -5.0
    prev = np.array([-1.0 + 2j, -1.0 - 2j, -30.0 + 0j])  # no tie: nearest wins
    np.testing.assert_array_equal(_match(prev, prev[[2, 1, 0]] * 1.01), prev * 1.01)


@pytest.mark.parametrize("sensor, leak", [("total", 0.0), ("total", 3.5), ("passive", 0.0),
                                          ("passive", 1e3)])
def test_affine_closed_loop_is_the_loop_bit_for_bit(sensor, leak):
    """The root locus's A0 + g E equals the loop built by feedback_matrices at each gain to
    the last bit, on the half-car's seat and a vehicle's cab leg, gains of both signs over
    twenty decades."""
    from mixervib.control.iff import closed_loop_affine, closed_loop_matrix, loop_matrices
    from mixervib.vehicles import load_vehicle

    gains = np.concatenate([[0.0], np.geomspace(1e-9, 1e11, 97), -np.geomspace(1e-3, 1e3, 7),
                            np.random.default_rng(3).uniform(0, 500, 20)])
    import mixervib as mv

    for ss, leg in ((mv.HalfCar("typical").state_space(), "seat"),
                    (load_vehicle("mixer-6x4").state_space(), "cab_rear_mount")):
        lm = loop_matrices(ss, sensor, leg)
        A0, E = closed_loop_affine(lm, leak)
        assert np.count_nonzero(E) == np.count_nonzero(lm.b) + (lm.d != 0)
        for g in gains:
            assert np.array_equal(A0 + g * E, closed_loop_matrix(lm, float(g), leak)), g
