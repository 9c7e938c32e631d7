import numpy as np
import pytest
from scipy import linalg

from mixervib import mac, modes
from mixervib.lumped.assembly import assemble
from mixervib.lumped.reference import quarter_car, quarter_car_frequencies, seat_on_rigid_base
from mixervib.paper.targets import PAPER_MODES_RAD_S


def test_paper_preset_has_the_papers_three_modes(paper):
    r = modes(paper)
    for dof, w in {"seat": 73.5, "body_pitch": 389.0, "engine": 1237.0}.items():
        assert r.omega_rad_s[r.find(dof)] == pytest.approx(w, rel=0.02), dof
    assert PAPER_MODES_RAD_S == {"seat": 73.5, "body_pitch": 389.0, "engine": 1237.0}
    # the paper's mode 1 is the model's mode 1: the lowest, and the seat's
    assert r.dominant_dofs[0] == "seat"


def test_typical_preset_in_literature_ranges(typical):
    r = modes(typical)
    f = {dof: r.f_hz[r.find(dof)] for dof in r.dofs}
    assert 1.5 <= f["body_bounce"] <= 2.5
    assert 1.5 <= f["body_pitch"] <= 2.5
    assert 10.0 <= f["front_axle"] <= 15.0 and 10.0 <= f["rear_axle"] <= 15.0
    assert 3.0 <= f["seat"] <= 5.0


def test_mass_normalised_and_orthogonal(car):
    r, m = modes(car), car.model
    assert np.allclose(r.shapes.T @ m.M @ r.shapes, np.eye(6), atol=1e-10)
    kk = r.shapes.T @ m.K @ r.shapes
    assert np.allclose(kk, np.diag(r.omega_rad_s**2), rtol=1e-9, atol=1e-6 * kk.max())
    assert np.allclose(r.energy.sum(axis=0), 1.0)
    assert np.all(np.diff(r.omega_rad_s) > 0)


def test_damped_poles_are_the_state_space_eigenvalues(car):
    r = modes(car)
    ev = linalg.eigvals(car.state_space().A)
    for p in r.poles:
        assert np.min(np.abs(ev - p)) < 1e-8 * abs(p)
    assert np.allclose(r.zeta, -r.poles.real / np.abs(r.poles))


def test_light_damping_zeta_matches_modal_estimate(paper):
    """For 5 % damping the complex modes are nearly the undamped ones: zeta ~ phi^T C phi / 2w."""
    r, C = modes(paper), paper.model.C
    estimate = np.einsum("ir,ij,jr->r", r.shapes, C, r.shapes) / (2 * r.omega_rad_s)
    k = r.find("seat")
    assert r.zeta[k] == pytest.approx(estimate[k], rel=0.01)


def test_one_dof_reference():
    m, k, c = 80.0, 5.0e4, 800.0
    r = modes(assemble(seat_on_rigid_base(m, k, c)))
    assert r.omega_rad_s[0] == pytest.approx(np.sqrt(k / m), rel=1e-12)
    assert r.zeta[0] == pytest.approx(c / (2 * np.sqrt(k * m)), rel=1e-12)
    assert r.omega_n_damped_rad_s[0] == pytest.approx(np.sqrt(k / m), rel=1e-12)


def test_overdamped_one_dof():
    m, k = 80.0, 5.0e4
    c = 3.0 * 2 * np.sqrt(k * m)
    r = modes(assemble(seat_on_rigid_base(m, k, c)))
    assert r.zeta[0] == pytest.approx(3.0, rel=1e-9)
    assert r.omega_n_damped_rad_s[0] == pytest.approx(np.sqrt(k / m), rel=1e-9)


def test_quarter_car_reference():
    args = (4000.0, 500.0, 3.0e5, 2.0e4, 2.0e6)
    r = modes(assemble(quarter_car(*args)))
    ms, mu, ks, cs, kt = args
    assert r.omega_rad_s == pytest.approx(quarter_car_frequencies(ms, mu, ks, kt), rel=1e-12)
    assert r.dominant_dofs == ["body", "wheel"]


def test_mac():
    a = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    m = mac(a, a)
    assert np.allclose(np.diag(m), 1.0)
    assert m[0, 1] == pytest.approx(1.0 / 4.0)  # (1)^2 / (2 * 2)
    assert mac(a[:, 0], -3 * a[:, 0])[0, 0] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="DOFs"):
        mac(a, np.ones(2))


def test_modal_result_dict_contract(paper):
    d = modes(paper).to_dict()
    assert len(d["modes"]) == 6
    for m in d["modes"]:
        assert {"omega_rad_s", "f_hz", "zeta", "dominant_dof", "energy", "shape"} <= set(m)
        assert set(m["energy"]) == set(paper.dofs) == set(m["shape"])
    w = [m["omega_rad_s"] for m in d["modes"]]
    assert w == sorted(w)


def test_best_pairs_is_scipys_linear_sum_assignment():
    """The modes' pairing (our Hungarian method) against
    scipy.optimize.linear_sum_assignment on random square and rectangular scores: the same
    pairs; on tied scores (a symmetric vehicle's repeated modes) the same total."""
    from scipy.optimize import linear_sum_assignment

    from mixervib.linear.modal import best_pairs

    rng = np.random.default_rng(4)
    for shape in [(1, 1), (1, 3), (3, 1), (5, 5), (8, 6), (6, 8), (12, 12), (40, 40)]:
        for _ in range(50):
            score = rng.random(shape)
            ref, got = linear_sum_assignment(-score), best_pairs(score)
            assert np.array_equal(ref[0], got[0]) and np.array_equal(ref[1], got[1])
    for bad in (np.zeros((0, 3)), np.array([[0.5, np.nan]])):  # never a loop on garbage
        with pytest.raises(ValueError, match="finite, non-empty"):
            best_pairs(bad)
    tied = np.kron(np.eye(3), np.ones((2, 2))) * 0.9 + 0.05
    ref, got = linear_sum_assignment(-tied), best_pairs(tied)
    assert tied[got].sum() == pytest.approx(tied[ref].sum(), rel=1e-15)


def test_modes_keeps_the_heavy_modules_off_its_path():
    """`mixervib modes` (the command line's cold start, issue 16) loads none of numba,
    matplotlib, scipy (whose array-API layer alone loads numpy.f2py and numpy.testing:
    0.2-0.3 s), control, dask or pyarrow: the parser's choices come from import-free
    modules and each analysis imports what it needs. (Its time is a `make bench` row, not
    asserted here.)"""
    import subprocess
    import sys

    heavy = ("numba", "matplotlib", "scipy", "control", "dask", "pyarrow")
    script = ("import sys\nfrom mixervib.cli import main\nmain(['modes'])\n"
              f"print(sorted(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    assert run.stderr.strip().splitlines()[-1] == "[]"


def test_the_generalised_eigenproblem_without_scipy_is_scipys():
    """The modes' K phi = lambda M phi by M's Cholesky factor and numpy's eigh against
    scipy.linalg.eigh(K, M) (LAPACK's sygvd) on random SPD pairs and on every shipped
    vehicle: the same eigenvalues to 1e-13 and M-orthonormal shapes spanning the same
    lines."""
    from scipy.linalg import eigh

    import mixervib as mv
    from mixervib.linear.modal import generalized_eigh
    from mixervib.vehicles import load_vehicle

    rng = np.random.default_rng(7)
    pairs = []
    for n in (1, 2, 6, 17, 40):
        a, b = rng.normal(size=(n, n)), rng.normal(size=(n, n))
        pairs.append((a @ a.T, b @ b.T + n * np.eye(n)))
    for name in ("mixer-6x4", "mixer-8x4", "mixer-6x4-3d"):
        so = load_vehicle(name).model
        pairs.append((so.K, so.M))
    so = mv.HalfCar("paper").model
    pairs.append((so.K, so.M))
    for K, M in pairs:
        lam, phi = generalized_eigh(K, M)
        ref, ref_phi = eigh(K, M)
        assert np.max(np.abs(lam - ref)) <= 1e-13 * np.abs(ref).max()
        assert np.allclose(phi.T @ M @ phi, np.eye(K.shape[0]), atol=1e-12)
        assert np.allclose(K @ phi, M @ phi * lam, atol=1e-10 * np.abs(K).max())
        dots = np.abs(np.sum(phi * (M @ ref_phi), axis=0))  # |cos| in M's inner product
        distinct = np.diff(ref, prepend=-np.inf, append=np.inf)
        isolated = np.minimum(distinct[:-1], distinct[1:]) > 1e-6 * np.abs(ref).max()
        assert np.allclose(dots[isolated], 1.0, atol=1e-9)
