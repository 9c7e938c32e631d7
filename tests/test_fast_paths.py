"""The fast (modal) paths agree with the straightforward ones."""

import numpy as np
import pytest

from mixervib import AnalysisInputError, simulate
from mixervib.control.iff import IFFController, closed_loop
from mixervib.linear.modal_time import hold_coefficients, modal_form
from mixervib.linear.statespace import StateSpace
from mixervib.linear.time import time_grid


def _inputs(ss, t, seed=0):
    rng = np.random.default_rng(seed)
    return {n: np.cumsum(rng.normal(size=t.size)) * (1e-5 if n.startswith("road") else 1.0)
            for n in ss.inputs}


def _rel(a, b):
    scale = np.abs(b).max(axis=1, keepdims=True)
    return float(np.max(np.abs(a - b) / np.where(scale > 0, scale, 1.0)))


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_modal_time_response_matches_the_dense_recursion(car, hold):
    t = time_grid(2.0, 2e-4)
    for system in (car.state_space(), closed_loop(car.state_space(), IFFController(20.0))):
        u = _inputs(system, t)
        a = simulate(system, t, u, hold=hold, method="modal")
        b = simulate(system, t, u, hold=hold, method="dense")
        assert _rel(a.y, b.y) < 1e-9


def test_modal_path_on_random_systems():
    rng = np.random.default_rng(4)
    for _ in range(5):
        n, m, p = 8, 3, 4
        A = rng.normal(size=(n, n))
        A -= (np.abs(np.linalg.eigvals(A).real).max() + 0.5) * np.eye(n)  # stable
        ss = StateSpace(A, rng.normal(size=(n, m)), rng.normal(size=(p, n)),
                        rng.normal(size=(p, m)), np.zeros((p, m)), tuple(f"x{i}" for i in range(n)),
                        tuple(f"u{i}" for i in range(m)), tuple(f"y{i}" for i in range(p)),
                        ("-",) * m, ("-",) * p)
        t = time_grid(5.0, 1e-3)
        u = {f"u{i}": np.sin((i + 1) * t) for i in range(m)}
        x0 = rng.normal(size=n)
        a = simulate(ss, t, u, method="modal", q0=x0[: n // 2], v0=x0[n // 2:])
        b = simulate(ss, t, u, method="dense", q0=x0[: n // 2], v0=x0[n // 2:])
        assert _rel(a.y, b.y) < 1e-9


def test_defective_system_takes_the_dense_path():
    # a Jordan block (repeated pole): no eigenvector basis
    A = np.array([[-1.0, 1.0], [0.0, -1.0]])
    assert modal_form(A) is None
    ss = StateSpace(A, np.array([[0.0], [1.0]]), np.eye(2), np.zeros((2, 1)), np.zeros((2, 1)),
                    ("q", "v"), ("u",), ("q", "v"), ("-",), ("-", "-"))
    t = time_grid(4.0, 1e-3)
    y = simulate(ss, t, {"u": np.ones_like(t)}, hold="zoh").y[0]
    # exact step response of 1/(s+1)^2: 1 - (1 + t) e^-t
    assert np.allclose(y, 1 - (1 + t) * np.exp(-t), atol=1e-12)
    with pytest.raises(AnalysisInputError, match="well-conditioned eigenvector basis"):
        simulate(ss, t, {"u": np.ones_like(t)}, method="modal")


def test_hold_coefficients_series_and_closed_form_agree():
    h = 1e-3
    for lam in (-1e-4, 1e-4j, -0.999 + 0.5j, -2.0, -1.0 / h * 0.999e-3):
        z = np.array([lam])
        phi, g0, g1 = hold_coefficients(z, h)
        # against a fine numerical quadrature of the definitions
        s = np.linspace(0, h, 20001)
        ref0 = np.trapezoid(np.exp(lam * (h - s)), s)
        ref1 = np.trapezoid(np.exp(lam * (h - s)) * s / h, s)
        assert g0[0] == pytest.approx(ref0, rel=1e-8)
        assert g1[0] == pytest.approx(ref1, rel=1e-8)
        assert phi[0] == pytest.approx(np.exp(lam * h))


def test_modal_frf_matches_the_solve(car):
    from mixervib.linear.frequency import frequency_response

    w = np.geomspace(0.5, 2e4, 700)
    for system in (car.state_space(), closed_loop(car.state_space(), IFFController(20.0))):
        outs = [o for o in system.outputs if not o.endswith("_acc")][:20] + ["seat_acc"]
        a = frequency_response(system, list(system.inputs), outs, w, method="modal").H
        b = frequency_response(system, list(system.inputs), outs, w, method="dense").H
        scale = np.abs(b).max(axis=2, keepdims=True)
        assert np.max(np.abs(a - b) / np.where(scale > 0, scale, 1)) < 1e-9


def _needs_numba():
    from mixervib.linear import kernels

    if kernels.TWINS["second_order_frf"][0] is None:
        pytest.skip("numba is not installed: the numpy paths are the only ones")


@pytest.mark.parametrize("preset", ["paper", "typical", "mixer-8x4", "mixer-6x4-3d"])
def test_compiled_second_order_frf_matches_the_dense_solve(preset, request):
    """Every entry within 1e-9 of its own value, or 1e-12 of its pair's peak on the grid
    (where an entry is that far below its peak neither solve resolves it better). The
    mixers' DOFs are solved in their order of least fill-in, not their own."""
    import control

    from mixervib.linear import kernels
    from mixervib.linear.frequency import frequency_response
    from mixervib.vehicles import load_vehicle

    _needs_numba()
    car = (load_vehicle(preset) if preset.startswith("mixer")
           else request.getfixturevalue(preset))
    ss = car.state_space()
    if preset.startswith("mixer"):
        so = ss.mechanical_model
        order = kernels.givens_order((so.K != 0) | (so.C != 0) | (so.M != 0),
                                     (so.F0 != 0) | (so.F1 != 0))
        assert sorted(order) == list(range(len(so.dofs))) and \
            list(order) != list(range(len(so.dofs)))
        ss = ss.select(outputs=[o for o, d in zip(ss.outputs, ss.D_dot, strict=True)
                                if not d.any()])  # python-control has no D_dot
    w = np.concatenate([[0.0], np.geomspace(0.5, 2e4, 900)])
    fr = frequency_response(ss, list(ss.inputs), list(ss.outputs), w)
    a = fr.H
    b = frequency_response(ss, list(ss.inputs), list(ss.outputs), w, method="dense").H
    peak = np.abs(b).max(axis=2, keepdims=True)
    # a pair that is zero in exact arithmetic (the mixers' bogie beams do not pitch under
    # the body's loads: they are symmetric) is rounding, of the size of the same input's
    # responses in the same unit: 3e-14 to 7e-14 of those measured, from both solves
    units = np.array(fr.output_units)
    peak = np.maximum(peak, 0.1 * np.stack([peak[units == u].max(axis=0) for u in units]))
    assert np.all(np.abs(a - b) <= 1e-9 * np.abs(b) + 1e-12 * peak)
    c = control.frequency_response(ss.to_control(), w[1:]).complex
    assert np.all(np.abs(a[:, :, 1:] - c) <= 1e-9 * np.abs(c) + 1e-12 * peak)


def test_givens_kernel_on_dense_random_systems_and_its_rotation_pattern():
    """The lockstep QR kernel on random dense (non-diagonal M) systems, grids that are
    not a multiple of the lane count, against numpy's solve; the rotation pattern skips
    exactly the identities."""
    from mixervib.linear import kernels

    _needs_numba()
    n = 5
    assert len(kernels.givens_pattern(np.ones((n, n), bool))) == n * (n - 1) // 2
    assert len(kernels.givens_pattern(np.eye(n, dtype=bool))) == 0
    arrow = np.eye(n, dtype=bool)
    arrow[-1, :] = arrow[:, -1] = True  # fill-in: each row meets the last one only
    assert kernels.givens_pattern(arrow).tolist() == [[c, n - 1] for c in range(n - 1)]
    rng = np.random.default_rng(8)
    for nw in (1, 31, 45, 96):
        a, b, c = (rng.standard_normal((n, n)) for _ in range(3))
        M, C, K = a @ a.T + n * np.eye(n), b @ b.T, c @ c.T + np.eye(n)
        F0, F1 = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
        w = np.sort(rng.uniform(0.1, 20.0, nw))
        H = np.empty((n, 3, nw), dtype=complex)
        bad = np.zeros(nw, dtype=np.bool_)
        start, row = np.arange(n + 1), np.arange(n)  # the outputs are X itself
        kernels.second_order_frf(K, C, M, F0, F1,
                                 kernels.givens_plan(np.ones((n, n)), np.ones((n, 3))),
                                 start, row, np.zeros(n, np.int64), np.ones(n), w, H, bad,
                                 np.zeros(1, np.int64))
        s = 1j * w[:, None, None]
        X = np.linalg.solve(K + s * C + s ** 2 * M, F0 + s * F1)  # (nw, n, 3)
        assert not bad.any()
        np.testing.assert_allclose(H, np.moveaxis(X, 0, -1), rtol=1e-10, atol=1e-13)


def _sparse_system(rng, n, b):
    """A random damped mechanical system with an arrow pattern (a body coupled to every
    DOF, the rest in a chain) and right-hand sides that each meet one or two DOFs."""
    pattern = np.eye(n, dtype=bool)
    pattern[-1, :] = pattern[:, -1] = True
    for i in range(n - 2):
        pattern[i, i + 1] = pattern[i + 1, i] = i % 3 != 2
    def spd(scale):
        a = np.where(pattern, rng.standard_normal((n, n)), 0.0)
        return np.where(pattern, a + a.T, 0.0) + scale * np.eye(n) * n
    rhs = np.zeros((n, b), dtype=bool)
    rhs[rng.integers(0, n, b), np.arange(b)] = True
    rhs[rng.integers(0, n, b), np.arange(b)] = True
    F0 = np.where(rhs, rng.standard_normal((n, b)), 0.0)
    F1 = np.where(rhs & (rng.random((n, b)) < 0.5), rng.standard_normal((n, b)), 0.0)
    return spd(2.0), spd(0.1), spd(3.0), F0, F1, pattern, rhs


def test_givens_plan_skips_only_zeros_and_the_outputs_take_every_power_of_s():
    """The plan's column lists change no number: the kernel with them equals, bit for
    bit, the kernel with the same rotations over every column. And the output table's
    three powers of s (several nonzeros per output, an output with none, direct input
    rows) against the same sums formed by numpy from numpy's solve, and the twin."""
    from mixervib.linear import kernels
    from mixervib.linear.kernels import frf_plan, givens

    _needs_numba()
    rng = np.random.default_rng(16)
    n, b = 9, 4
    K, C, M, F0, F1, pattern, rhs = _sparse_system(rng, n, b)
    plan = kernels.givens_plan(pattern, rhs)
    rot_c, rot_r = plan[0], plan[1]
    assert len(plan[3]) < sum(n - 1 - c for c in rot_c) and len(plan[5]) < len(rot_c) * b

    def every_column(e_c):
        lists = [np.arange(c + 1, n) for c in e_c]
        return frf_plan._csr(lists)

    full = (rot_c, rot_r, *every_column(rot_c), *frf_plan._csr([np.arange(b)] * len(rot_c)),
            *frf_plan._csr([np.arange(c + 1, n) for c in range(n)]))
    n_out = 6  # outputs: X[0] + 2 s X[3]; -s^2 X[5]; none; X[8]; s X[2] - X[4]; 0.5 u + s u
    start = np.array([0, 2, 3, 3, 4, 6, 8], np.int64)
    row = np.array([0, 3, 5, 8, 2, 4, n, n], np.int64)  # row n: the first input itself
    order = np.array([0, 1, 2, 0, 1, 0, 0, 1], np.int64)
    coef = np.array([1.0, 2.0, -1.0, 1.0, 1.0, -1.0, 0.5, 1.0])
    w = np.sort(rng.uniform(0.2, 15.0, 77))  # not a multiple of the lanes
    got = {}
    for name, p, fn in (("plan", plan, kernels.second_order_frf),
                        ("full", full, kernels.second_order_frf),
                        ("twin", plan, givens.second_order_frf_numpy)):
        H = np.empty((n_out, b, w.size), dtype=complex)
        bad = np.zeros(w.size, dtype=np.bool_)
        fn(K, C, M, F0, F1, p, start, row, order, coef, w, H, bad, np.zeros(1, np.int64))
        assert not bad.any()
        got[name] = H
    assert np.array_equal(got["plan"], got["full"])
    s = 1j * w[:, None, None]
    X = np.linalg.solve(K + s * C + s ** 2 * M, F0 + s * F1)  # (nw, n, b)
    X = np.moveaxis(np.concatenate([X, np.broadcast_to(np.eye(b), (w.size, b, b))], 1), 0, -1)
    sv = 1j * w
    ref = np.stack([X[0] + 2 * sv * X[3], sv ** 2 * X[5] * -1, np.zeros_like(X[0]), X[8],
                    sv * X[2] - X[4], 0.5 * X[n] + sv * X[n]])
    peak = np.abs(ref).max(axis=2, keepdims=True)
    for name in ("plan", "twin"):
        assert np.all(np.abs(got[name] - ref) <= 1e-10 * np.abs(ref) + 1e-13 * peak), name
    assert np.all(got["plan"][2] == 0.0)


def test_givens_plan_of_the_8x4_does_the_work_its_docstring_says():
    from mixervib.linear import kernels
    from mixervib.vehicles import load_vehicle

    so = load_vehicle("mixer-8x4").state_space().mechanical_model
    plan = kernels.givens_plan((so.K != 0) | (so.C != 0) | (so.M != 0),
                               (so.F0 != 0) | (so.F1 != 0))
    n, b = so.K.shape[0], so.F0.shape[1]
    assert (len(plan[3]), sum(n - 1 - c for c in plan[0])) == (142, 192)
    assert (len(plan[5]), len(plan[0]) * b) == (146, 240)
    assert (len(plan[7]), n * (n - 1) // 2) == (53, 66)
    pattern, rhs = (so.K != 0) | (so.C != 0) | (so.M != 0), (so.F0 != 0) | (so.F1 != 0)
    p = kernels.givens_order(pattern, rhs)
    ordered = kernels.givens_plan(pattern[np.ix_(p, p)], rhs[p])
    assert [len(ordered[i]) for i in (0, 3, 5, 7)] == [21, 83, 94, 44]  # givens_order's


def test_frf_outside_the_kernels_range_takes_the_numpy_path(typical, monkeypatch):
    from mixervib.linear import frequency

    _needs_numba()
    ss = typical.state_space()
    w = np.geomspace(1.0, 1e3, 50)
    fast = frequency.frequency_response(ss, list(ss.inputs), list(ss.outputs), w).H
    monkeypatch.setattr(frequency, "KERNEL_RANGE", 1.0)
    assert frequency._second_order_solve(ss.mechanical_model, ["road_front"], ["seat_acc"],
                                         w) is None
    other = frequency.frequency_response(ss, list(ss.inputs), list(ss.outputs), w).H
    peak = np.abs(other).max(axis=2, keepdims=True)
    assert np.all(np.abs(fast - other) <= 1e-9 * np.abs(other) + 1e-12 * peak)


def test_compiled_frf_with_tyre_damping_selection_and_composite_input(typical):
    from dataclasses import replace

    from mixervib import HalfCar
    from mixervib.linear.frequency import frequency_response

    _needs_numba()
    ss = HalfCar(replace(typical.params, c_WF=2.0e3, c_WR=3.0e3)).state_space()
    assert np.any(ss.D_dot)  # the road's velocity reaches some outputs
    sel = ss.select(inputs=["road_rear", "road_front"],
                    outputs=["front_axle_acc", "front_tyre_force", "seat_acc"])
    assert sel.mechanical_model is not None
    w = np.geomspace(0.5, 2e4, 600)
    a = frequency_response(sel, "road", list(sel.outputs), w, speed_m_s=12.0).H
    b = frequency_response(ss, "road", list(sel.outputs), w, speed_m_s=12.0,
                           method="dense").H
    peak = np.abs(b).max(axis=2, keepdims=True)
    assert np.all(np.abs(a - b) <= 1e-9 * np.abs(b) + 1e-12 * peak)


def test_closed_loops_are_not_taken_for_their_plant(car):
    """A closed loop carries its plant's second-order model; the compiled solve must not
    use it (it would return the open loop)."""
    from mixervib.control.performance import skyhook_closed_loop
    from mixervib.linear.frequency import frequency_response

    ss = car.state_space()
    w = np.geomspace(1.0, 3e3, 300)
    for cl in (closed_loop(ss, IFFController(20.0)), skyhook_closed_loop(ss, 800.0)):
        assert cl.mechanical_model is None
        a = frequency_response(cl, "road_front", "seat_acc", w).H
        b = frequency_response(cl, "road_front", "seat_acc", w, method="dense").H
        assert _rel(a, b) < 1e-9
        assert _rel(a, frequency_response(ss, "road_front", "seat_acc", w).H) > 1e-3


def test_undamped_pole_on_the_grid_is_one_clear_error():
    from mixervib.linear.frequency import frequency_response
    from mixervib.lumped.assembly import assemble
    from mixervib.lumped.reference import seat_on_rigid_base

    _needs_numba()
    ss = StateSpace.from_second_order(assemble(seat_on_rigid_base(4.0, 100.0, 0.0)),
                                      ("m", "N"))
    with pytest.raises(AnalysisInputError, match="omega = 5 rad/s is a pole"):
        frequency_response(ss, "force", "x_disp", [1.0, 5.0, 7.0])
    h = frequency_response(ss, "force", "x_disp", [1.0, 7.0]).H[0, 0]
    assert np.allclose(h, 1.0 / (100.0 - 4.0 * np.array([1.0, 49.0])), rtol=1e-14)


def test_compiled_and_lfilter_engines_agree(paper):
    from mixervib.linear import kernels
    from mixervib.linear.modal_time import simulate_modal

    if not kernels.available():
        pytest.skip("numba is not installed: the lfilter engine is the only one")
    ss = closed_loop(paper.state_space(), IFFController(20.0))
    mf = modal_form(ss.A)
    t = time_grid(1.0, 1e-4)
    u = np.vstack([np.sin((k + 1) * 7 * t) for k in range(ss.B.shape[1])])
    x0 = np.linspace(-1e-3, 1e-3, ss.A.shape[0])
    for hold in ("zoh", "foh"):
        a, _ = simulate_modal(mf, ss.B, ss.C, u, 1e-4, hold, x0, engine="compiled")
        b, _ = simulate_modal(mf, ss.B, ss.C, u, 1e-4, hold, x0, engine="lfilter")
        assert _rel(a, b) < 1e-10


def _variants(params, n, seed=0):
    rng = np.random.default_rng(seed)
    names = ["k_P", "c_P", "m_P", "k_F", "k_R", "m_V", "J", "c_F"]
    return {k: getattr(params, k) * rng.uniform(0.7, 1.3, n) for k in names}


def test_stacked_matrices_and_batched_modes(typical):
    from dataclasses import replace

    from mixervib import HalfCar, modes
    from mixervib.linear.batch import batched_modes, stacked_matrices

    values = _variants(typical.params, 25)
    mats = stacked_matrices(typical, values)
    w = batched_modes(mats["M"], mats["K"])
    for v in (0, 7, 24):
        car = HalfCar(replace(typical.params, **{k: float(a[v]) for k, a in values.items()}))
        assert np.allclose(mats["K"][v], car.model.K, rtol=1e-12)
        assert np.allclose(mats["C"][v], car.model.C, rtol=1e-12)
        assert np.allclose(w[v], modes(car).omega_rad_s, rtol=1e-10)


def _symmetric_cases(rng):
    """Symmetric test matrices that are hard for an eigenvalue routine: random
    (indefinite), graded over 12 decades, repeated and clustered eigenvalues, already
    diagonal, zero, and a 1 x 1; each as (K, d) with S = diag(d) K diag(d)."""
    cases = []
    for n in (1, 2, 6, 13):
        a = rng.standard_normal((70, n, n))
        cases.append((a + np.swapaxes(a, 1, 2), rng.uniform(0.5, 2.0, (70, n))))
    q, _ = np.linalg.qr(rng.standard_normal((40, 6, 6)))
    for spectrum in ([1.0, 1.0, 1.0, 2.0, 2.0, 3.0], [1.0, 1 + 1e-13, 5.0, 5.0, 7.0, 9.0]):
        a = q @ (np.array(spectrum)[None, :, None] * np.swapaxes(q, 1, 2))
        cases.append((0.5 * (a + np.swapaxes(a, 1, 2)), np.ones((40, 6))))
    g = 10.0 ** np.linspace(0, 12, 6)  # graded: D A D with A well conditioned
    a = rng.standard_normal((40, 6, 6))
    a = np.eye(6) * 6 + 0.5 * (a + np.swapaxes(a, 1, 2)) / 6
    cases.append((a, np.broadcast_to(np.sqrt(g), (40, 6)).copy()))
    cases.append((np.broadcast_to(np.diag([3.0, -1.0, 2.0, 0.0, 5.0, 4.0]), (3, 6, 6)).copy(),
                  np.ones((3, 6))))
    cases.append((np.zeros((2, 6, 6)), np.ones((2, 6))))
    return cases


def test_compiled_symmetric_eigenvalues_equal_lapack():
    """The lockstep Jacobi kernel against LAPACK (eigvalsh) to 1e-12 of the spectral
    radius, and the graded case against the exact spectrum's own scale to 1e-12 relative
    (where Jacobi's relative accuracy shows); a kernel allowed too few sweeps flags its
    lanes and batched_modes' path hands them to LAPACK."""
    from mixervib.linear import batch, kernels

    if kernels.TWINS["symmetric_eigvals"][0] is None:
        pytest.skip("numba is not installed")
    rng = np.random.default_rng(11)
    for K, d in _symmetric_cases(rng):
        S = K * d[:, :, None] * d[:, None, :]
        ref = np.linalg.eigvalsh(S)
        got = batch._symmetric_eigvals(K, d)
        radius = np.maximum(np.abs(ref).max(axis=1, keepdims=True), 1e-300)
        assert np.all(np.abs(got - ref) <= 1e-12 * radius + 1e-300), K.shape
        assert np.all(np.diff(got, axis=1) >= 0)
    # graded, 12 decades: LAPACK's tridiagonal route gives the smallest eigenvalue only
    # to eps times the largest; the reference for it is 1 / the largest eigenvalue of
    # S^-1 = D^-1 A^-1 D^-1 (a largest eigenvalue is always to full relative accuracy)
    K, d = _symmetric_cases(rng)[6]
    lam = np.empty(d.shape)
    ok = np.empty(d.shape[0], dtype=np.bool_)
    kernels.symmetric_eigvals(K, d, np.finfo(float).eps, 30, lam, ok)
    assert ok.all()
    S_inv = np.linalg.inv(K) / d[:, :, None] / d[:, None, :]
    smallest = 1.0 / np.linalg.eigvalsh(S_inv)[:, -1]
    np.testing.assert_allclose(lam[:, 0], smallest, rtol=1e-12)
    lapack_smallest = np.linalg.eigvalsh(K * d[:, :, None] * d[:, None, :])[:, 0]
    # LAPACK's is not: this asked for more than 1e-9 until a fresh install (numpy 2.4.6's
    # OpenBLAS, 2026-12-20) gave 9.2e-10; that is LAPACK's rounding, so the bound now says
    # only "well outside the 1e-12 that ours meets"
    assert np.max(np.abs(lapack_smallest / smallest - 1)) > 1e-11
    K, d = _symmetric_cases(rng)[2]
    lam6 = np.empty(d.shape)
    ok6 = np.empty(d.shape[0], dtype=np.bool_)
    kernels.symmetric_eigvals(K, d, np.finfo(float).eps, 1, lam6, ok6)
    assert not ok6.any()  # one sweep is never enough for a full random 6 x 6


def test_batched_modes_falls_back_to_lapack_where_jacobi_does_not_converge(monkeypatch):
    from mixervib.linear import batch, kernels

    rng = np.random.default_rng(5)
    a = rng.standard_normal((50, 6, 6))
    K = a @ np.swapaxes(a, 1, 2) + 6 * np.eye(6)
    M = np.broadcast_to(np.eye(6), K.shape) * rng.uniform(1.0, 3.0, (50, 1, 1))
    full = batch.batched_modes(M, K)
    monkeypatch.setattr(batch, "JACOBI_MAX_SWEEPS", 1)
    np.testing.assert_allclose(batch.batched_modes(M, K), full, rtol=1e-12)
    K[3, 0, 0] = np.nan  # a non-finite variant gets NaN, the others are exact
    for kernel in kernels.TWINS["symmetric_eigvals"]:  # compiled (if numba) and the twin
        if kernel is None:
            continue
        monkeypatch.setattr(kernels, "symmetric_eigvals", kernel)
        w = batch.batched_modes(M, K)
        assert np.isnan(w[3]).all()
        np.testing.assert_allclose(np.delete(w, 3, 0), np.delete(full, 3, 0), rtol=1e-12)


def test_batched_frf_matches_one_at_a_time(typical):
    from dataclasses import replace

    from mixervib import HalfCar, frequency_response
    from mixervib.linear.batch import batched_frf, stacked_matrices, state_matrices

    values = _variants(typical.params, 12, seed=1)
    mats = stacked_matrices(typical, values)
    so = typical.model
    inputs = [so.inputs.index("road_front"), so.inputs.index("engine_force")]
    row = np.array([so.outputs.index("seat_acc")])
    A, B, C, D = state_matrices(mats, inputs, row)
    w = np.geomspace(1.0, 2000.0, 300)
    H = batched_frf(A, B, C, D, w)
    for v in (0, 5, 11):
        car = HalfCar(replace(typical.params, **{k: float(a[v]) for k, a in values.items()}))
        ref = frequency_response(car, ["road_front", "engine_force"], "seat_acc", w,
                                 method="dense").H
        assert np.allclose(H[v], ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())


def test_streamed_metrics_equal_one_long_run(typical):
    from mixervib.comfort.metrics import rms, vdv
    from mixervib.comfort.stream import stream_metrics
    from mixervib.comfort.weighting import weight_signal

    dt, n = 1e-3, 60_000
    t = np.arange(n + 1) * dt
    rng = np.random.default_rng(5)
    road = np.cumsum(rng.normal(size=n + 1)) * 1e-4

    def source(k0, k1):
        return {"road_front": road[k0:k1 + 1], "road_rear": 0.5 * road[k0:k1 + 1]}

    streamed = stream_metrics(typical, source, n, dt, chunk=7_001)
    whole = simulate(typical, t, {"road_front": road, "road_rear": 0.5 * road},
                     outputs="seat_acc")["seat_acc"]
    aw = weight_signal(whole, 1 / dt, "Wk")
    assert streamed.a_w_rms == pytest.approx(rms(aw), rel=1e-9)
    assert streamed.vdv == pytest.approx(vdv(aw, 1 / dt), rel=1e-9)
    assert streamed.peak == pytest.approx(np.max(np.abs(aw)), rel=1e-9)


def test_every_compiled_kernel_has_a_numpy_twin_that_agrees(paper, monkeypatch):
    import mixervib as mv

    """The kernels are chosen in one place; each compiled one against its twin on the same
    arguments: the second-order FRF (every entry within 1e-10 of its pair's peak) and the
    time response's recursion (1e-11 of the output's range)."""
    from mixervib.linear import kernels
    from mixervib.linear.modal_time import simulate_modal

    assert set(kernels.TWINS) == {"modal_recursion", "second_order_frf", "window_peak",
                                  "residue_spectra", "residue_sums", "symmetric_eigvals",
                                  "quiet_steps", "locate", "grid_steps", "scaled_copy",
                                  "corrected_run"}
    # quiet_steps, locate: tests/test_switched_kernels; corrected_run: tests/test_hermite;
    # residue_sums, grid_steps and scaled_copy: the tests below
    for name, (compiled, twin) in kernels.TWINS.items():
        assert twin is not None, name
        assert kernels.chosen(name) is (compiled if compiled is not None else twin)
    if not kernels.COMPILED:
        pytest.skip("numba is not installed: the twins are the only kernels")
    w = np.geomspace(1.0, 1e4, 333)
    got = {}
    for which in (0, 1):
        monkeypatch.setattr(kernels, "second_order_frf",
                            kernels.TWINS["second_order_frf"][which])
        got[which] = mv.frequency_response(paper, ["road_front", "engine_force"],
                                        ["seat_acc", "front_tyre_force"], w).H
    peak = np.abs(got[1]).max(axis=2, keepdims=True)
    assert np.all(np.abs(got[0] - got[1]) <= 1e-10 * peak)
    ss = closed_loop(paper.state_space(), IFFController(20.0))
    mf = modal_form(ss.A)
    t = time_grid(0.5, 1e-4)
    u = np.vstack([np.sin((k + 1) * 7 * t) for k in range(ss.B.shape[1])])
    x0 = np.linspace(-1e-3, 1e-3, ss.A.shape[0])
    ys = []
    for fn in kernels.TWINS["modal_recursion"]:
        monkeypatch.setattr(kernels, "modal_recursion", fn)
        ys.append(simulate_modal(mf, ss.B, ss.C, u, 1e-4, "foh", x0, engine="auto")[0])
    assert _rel(ys[0], ys[1]) < 1e-11


def test_residue_sums_and_their_bound_against_the_direct_sums():
    """Both residue-sum kernels against sum_i t_i / (j w - lam_i) written out (1e-12 of
    the pair's largest term sum; a zero term skipped), and the bound between the exact
    sum_i |t_i| / |j w - lam_i| and sqrt(2) times it."""
    from mixervib.linear import kernels

    rng = np.random.default_rng(5)
    nv, nq, m, nw = 6, 4, 10, 97
    lam = -rng.uniform(0.1, 3.0, (nv, m)) + 1j * rng.uniform(-50.0, 50.0, (nv, m))
    terms = rng.normal(size=(nv, nq, m)) + 1j * rng.normal(size=(nv, nq, m))
    terms[2, 1, 3] = 0.0
    w = np.sort(rng.uniform(0.0, 60.0, (nv, nw)), axis=1)
    g = 1.0 / (1j * w[:, None, :] - lam[:, :, None])
    exact = np.einsum("vqi,vik->vqk", terms, g)
    exact_bound = np.einsum("vqi,vik->vqk", np.abs(terms), np.abs(g))
    for fn in kernels.TWINS["residue_sums"]:
        if fn is None:
            continue
        H = np.empty((nv, nq, nw), dtype=complex)
        bound = np.empty((nv, nq, nw))
        fn(lam, terms, w, H.view(float).reshape(H.shape + (2,)), bound)
        assert np.all(np.abs(H - exact) <= 1e-12 * exact_bound)
        assert np.all(bound >= exact_bound * (1 - 1e-14))
        assert np.all(bound <= np.sqrt(2) * exact_bound * (1 + 1e-14))


def test_grid_steps_and_scaled_copy_against_numpy():
    """The one-pass checks of a record: the grid's extreme steps equal numpy.diff's
    (exactly), a NaN or an infinity anywhere is found (first, middle, last sample), and
    the scaled copy equals numpy's product with the same finiteness verdict; compiled and
    twin alike."""
    from mixervib.linear import kernels

    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.9e-3, 1.1e-3, 10_001))
    steps = np.diff(t)
    for fn in kernels.TWINS["grid_steps"]:
        if fn is None:
            continue
        assert fn(t) == (steps.min(), steps.max(), True)
        assert fn(t[:2]) == (t[1] - t[0], t[1] - t[0], True)
        for k in (0, 5_000, t.size - 1):
            for bad in (np.nan, np.inf, -np.inf):
                tb = t.copy()
                tb[k] = bad
                assert not fn(tb)[2]
    u = rng.normal(size=5_000) * 1e3
    for fn in kernels.TWINS["scaled_copy"]:
        if fn is None:
            continue
        out = np.empty_like(u)
        assert fn(u, -0.5, out)
        np.testing.assert_array_equal(out, -0.5 * u)
        for bad in (np.nan, np.inf):
            ub = u.copy()
            ub[-1] = bad
            assert not fn(ub, 1.0, out)
        assert not fn(np.full(3, 1e308), 10.0, np.empty(3))  # finite, overflowing
        for n in range(0, 11):  # every remainder of the four-sample turns
            v = rng.normal(size=n)
            out = np.empty(n)
            assert fn(v, 3.0, out)
            np.testing.assert_array_equal(out, 3.0 * v)
            for k in range(n):
                vb = v.copy()
                vb[k] = np.nan
                assert not fn(vb, 1.0, np.empty(n)), (n, k)


def test_the_numpy_twins_run_the_whole_engine_without_numba():
    """MIXERVIB_KERNELS=numpy takes every twin: the same numbers as the compiled engine."""
    import json
    import os
    import subprocess
    import sys

    code = ("import json, numpy as np, mixervib as mv;"
            "from mixervib.linear import kernels;"
            "car = mv.HalfCar('typical');"
            "fr = mv.frequency_response(car, 'road_heave', 'seat_acc', np.geomspace(1, 1e3, 50));"
            "t = mv.time_grid(1.0, 1e-3);"
            "tr = mv.simulate(car, t, {'road_heave': np.sin(9 * t)}, outputs='seat_acc');"
            "print(json.dumps([kernels.COMPILED, fr.mag().tolist(), tr.y[0].tolist()]))")
    runs = []
    for mode in ("numpy", ""):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env={**os.environ, "MIXERVIB_KERNELS": mode}, check=True)
        runs.append(json.loads(out.stdout))
    assert runs[0][0] is False
    np.testing.assert_allclose(runs[0][1], runs[1][1], rtol=1e-10)
    np.testing.assert_allclose(runs[0][2], runs[1][2], rtol=0, atol=1e-12 * max(
        1.0, np.abs(runs[1][2]).max()))


def test_condition_from_a_known_inverse_equals_the_equilibrated_basis_own():
    """equilibrated_cond from V and its known inverse (scaled, not inverted again) against
    ||W||_F ||W^-1||_F written out, W = V with unit rows then unit columns, on badly
    scaled random complex bases (rows 1e-3 to 1e3): 1e-12."""
    from mixervib.linear.residues import equilibrated_cond

    rng = np.random.default_rng(11)
    V = (rng.normal(size=(4, 9, 9)) + 1j * rng.normal(size=(4, 9, 9))) * np.geomspace(
        1e-3, 1e3, 9)[None, :, None]
    W = V / np.linalg.norm(V, axis=-1, keepdims=True)
    W = W / np.linalg.norm(W, axis=-2, keepdims=True)
    want = np.linalg.norm(W, axis=(-2, -1)) * np.linalg.norm(np.linalg.inv(W), axis=(-2, -1))
    np.testing.assert_allclose(equilibrated_cond(V, np.linalg.inv(V)), want, rtol=1e-12)
    np.testing.assert_allclose(equilibrated_cond(V), want, rtol=1e-12)


def test_streamed_frf_writes_the_numbers_the_cached_stores_write():
    """An H from frf_result (64-byte aligned) large enough is written by non-temporal
    stores; any other H through the cache. The same numbers, bit for bit: on the 8x4 at
    1,000 frequencies (31 whole blocks and one of 8, 6.3 MB), on one thread, and through
    frequency_response on every thread at 2,000."""
    from mixervib.linear import frequency, kernels
    from mixervib.linear.kernels import givens
    from mixervib.vehicles import load_vehicle

    _needs_numba()
    full = load_vehicle("mixer-8x4").state_space()
    ss = full.select(outputs=[o for o, d in zip(full.outputs, full.D_dot, strict=True)
                              if not d.any()])
    ins, outs = list(ss.inputs), list(ss.outputs)
    _, matrices, plan, table = frequency._plan(ss.mechanical_model, ins, outs)

    def misaligned(shape):  # 16 bytes past a line: every block's first line in part
        nbytes = int(np.prod(shape)) * 16
        raw = np.empty(nbytes + 80, dtype=np.uint8)
        skip = -raw.ctypes.data % 64 + 16
        return raw[skip:skip + nbytes].view(np.complex128).reshape(shape)

    for nw in (1000, 2000):
        w = np.geomspace(0.5, 2e4, nw)
        shape = (len(outs), len(ins), nw)
        assert shape[0] * shape[1] * nw * 16 >= givens.STREAM_BYTES * (2 if nw == 2000 else 1)
        streamed, cached = kernels.frf_result(shape), misaligned(shape)
        assert streamed.ctypes.data % 64 == 0 and cached.ctypes.data % 64 == 16
        assert streamed.flags.c_contiguous and streamed.flags.writeable
        for H in (streamed, cached):
            H[...] = np.nan
            kernels.second_order_frf(*matrices, plan, *table, w, H, np.zeros(nw, bool),
                                     np.zeros(1, np.int64))
        assert np.array_equal(streamed, cached)
        if nw == 2000:  # the threads' spans: each its own aligned slice
            api = frequency.frequency_response(ss, ins, outs, w).H
            assert api.ctypes.data % 64 == 0 and np.array_equal(api, cached)
        dense = frequency.frequency_response(ss, ins, outs, w, method="dense").H
        assert np.allclose(streamed, dense, rtol=1e-9, atol=1e-12 * np.abs(dense).max())
    assert kernels.frf_result((0, 8, 2000)).shape == (0, 8, 2000)


def test_the_streamed_store_its_fence_and_the_address_compile_to_what_they_say():
    import platform

    from mixervib.linear.kernels._numba import address, store_fence, stream_complex

    _needs_numba()
    from numba import njit

    @njit  # not cached: its LLVM IR can be read
    def write(h, re, im):
        for k in range(h.shape[0]):
            stream_complex(h, k, re[k], im[k])
        store_fence()
        return address(h)

    h = np.zeros(7, complex)
    re, im = np.arange(7.0), -np.arange(7.0) / 3
    assert write(h, re, im) == h.ctypes.data and np.array_equal(h, re + 1j * im)
    every = np.zeros(14, complex)
    write(every[::2], re, im)  # a strided view: each element where its stride puts it
    assert np.array_equal(every[::2], re + 1j * im) and not every[1::2].any()
    ir = write.inspect_llvm(write.signatures[0])
    assert "!nontemporal" in ir and "fence seq_cst" in ir
    if platform.machine().lower() in {"x86_64", "amd64"}:
        assert "llvm.x86.sse.sfence" in ir  # a locked instruction does not order them


@pytest.mark.parametrize("which", [0, 1])
def test_threads_sharing_the_frf_kernel_claim_every_block_once(which):
    """Three threads on the same arrays and counter (the compiled kernel, then its twin):
    the answer of one thread alone, bit for bit, and every block claimed once (each
    thread's last claim finds none left). The twin takes the whole grid on the first
    thread to claim it."""
    from concurrent.futures import ThreadPoolExecutor

    from mixervib.linear import kernels

    if which == 0:
        _needs_numba()
    fn = kernels.TWINS["second_order_frf"][which]
    rng = np.random.default_rng(21)
    n, b, nw = 9, 4, 32 * 40 + 5  # 41 blocks, the last of 5
    K, C, M, F0, F1, pattern, rhs = _sparse_system(rng, n, b)
    plan = kernels.givens_plan(pattern, rhs)
    table = (np.arange(n + 1), np.arange(n), np.zeros(n, np.int64), np.ones(n))
    w = np.sort(rng.uniform(0.2, 15.0, nw))

    def solve(threads):
        H, bad, claimed = np.full((n, b, nw), np.nan, complex), np.zeros(nw, bool), \
            np.zeros(1, np.int64)
        with ThreadPoolExecutor(threads) as pool:
            for f in [pool.submit(fn, K, C, M, F0, F1, plan, *table, w, H, bad, claimed)
                      for _ in range(threads)]:
                f.result()
        return H, claimed[0]

    alone, claims = solve(1)
    assert claims == (41 + 1 if which == 0 else 41) and np.isfinite(alone).all()
    shared, claims = solve(3)
    assert np.array_equal(shared, alone) and claims == (41 + 3 if which == 0 else 41)


def test_the_four_lane_steps_equal_their_scalar_loops_bit_for_bit():
    """kernels.lanes' explicit 4-wide steps against the scalar loops they replaced,
    compiled alike (contraction to FMA allowed): equal bit for bit, many times over."""
    _needs_numba()
    from numba import njit

    from mixervib.linear.kernels.lanes import rotate4, scale4, submul4

    jit = njit(error_model="numpy", fastmath={"contract"})

    @jit
    def scalar(A, B, Z, W, g, s, t, c, r, j):
        for lane in range(A.shape[2]):  # rotate rows c, r of column j
            xr, xi, yr, yi = A[c, j, lane], B[c, j, lane], A[r, j, lane], B[r, j, lane]
            A[c, j, lane] = g[lane] * xr + s[lane] * yr - t[lane] * yi
            B[c, j, lane] = g[lane] * xi + s[lane] * yi + t[lane] * yr
            A[r, j, lane] = g[lane] * yr - s[lane] * xr - t[lane] * xi
            B[r, j, lane] = g[lane] * yi - s[lane] * xi + t[lane] * xr
        for lane in range(A.shape[2]):  # X[c, j] -= Z[c, r] X[r, j]
            zr, zi = Z[c, r, lane], W[c, r, lane]
            A[c, j, lane] -= zr * A[r, j, lane] - zi * B[r, j, lane]
            B[c, j, lane] -= zr * B[r, j, lane] + zi * A[r, j, lane]
        for lane in range(A.shape[2]):  # X[c, j] *= g + j s
            xr, xi = A[c, j, lane], B[c, j, lane]
            A[c, j, lane] = xr * g[lane] - xi * s[lane]
            B[c, j, lane] = xr * s[lane] + xi * g[lane]

    @jit
    def lanes(A, B, Z, W, g, s, t, c, r, j):
        for lane in range(0, A.shape[2], 4):
            rotate4(A, B, c, r, j, lane, g, s, t)
        for lane in range(0, A.shape[2], 4):
            submul4(A, B, c, r, j, Z, W, lane)
        for lane in range(0, A.shape[2], 4):
            scale4(A, B, c, j, g, s, lane)

    rng = np.random.default_rng(4)
    n, L = 6, 32
    one = [rng.standard_normal((n, n, L)) for _ in range(4)]
    g, s, t = (rng.uniform(-1.0, 1.0, L) for _ in range(3))
    two = [a.copy() for a in one]
    for c, r, j in rng.integers(0, n, (200, 3)):
        if c == r:
            continue
        scalar(*one, g, s, t, c, r, j)
        lanes(*two, g, s, t, c, r, j)
    assert all(np.array_equal(a, b) for a, b in zip(one, two, strict=True))
    assert all(np.isfinite(a).all() and np.abs(a).max() > 0.1 for a in two[:2])
