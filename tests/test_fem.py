"""The finite element pipeline: a cantilever against beam theory, the truck's statics."""

import json

import numpy as np
import pytest

pytest.importorskip("gmsh", reason="the fem extra is not installed")

from mixervib.cli import main  # noqa: E402
from mixervib.fem.analysis import modal, static  # noqa: E402
from mixervib.fem.beams import cantilever  # noqa: E402
from mixervib.fem.elasticity import G_STANDARD, assemble  # noqa: E402
from mixervib.fem.truck import truck_boxes, truck_mesh  # noqa: E402


@pytest.fixture(scope="module")
def beam():
    return cantilever(size_m=0.025, order=2)


def test_cantilever_tip_deflection(beam):
    assert beam.tip_deflection_m == pytest.approx(beam.tip_deflection_ref_m, rel=0.01)


def test_cantilever_bending_stress(beam):
    assert beam.stress_pa == pytest.approx(beam.stress_ref_pa, rel=0.01)


def test_cantilever_bending_frequencies(beam):
    assert len(beam.omega_rad_s) == 2
    for got, ref in zip(beam.omega_rad_s, beam.omega_ref_rad_s, strict=True):
        assert got == pytest.approx(ref, rel=0.01)


def test_nafems_fv52():
    from mixervib.fem.beams import FV52_IN_PLANE, nafems_fv52

    got, ref = nafems_fv52()
    assert got.shape == ref.shape == (7,)
    assert got[FV52_IN_PLANE] == pytest.approx(ref[FV52_IN_PLANE], rel=1e-3)
    # bending modes on line supports: within the 4 % that 3-D solids give on this test
    assert np.all(np.abs(got / ref - 1) < 0.04)
    # the repeated pairs come out as pairs
    assert got[1] == pytest.approx(got[2], rel=0.01) and got[5] == pytest.approx(got[6], rel=0.01)


def test_first_order_tetrahedra_lock_in_bending():
    """Why the verification uses quadratic elements: linear ones are too stiff."""
    coarse = cantilever(size_m=0.025, order=1)
    assert abs(coarse.tip_deflection_m) < 0.9 * abs(coarse.tip_deflection_ref_m)


@pytest.fixture(scope="module")
def truck(paper_params):
    return truck_mesh(paper_params)


@pytest.fixture(scope="module")
def truck_static(truck):
    return static(truck)


def test_truck_mesh_size_like_the_papers(truck):
    assert 5_000 < truck.n_nodes < 20_000 and 20_000 < truck.n_elements < 80_000
    assert {"front leaf spring", "rear leaf spring", "drum", "seat", "engine"} <= set(truck.parts)
    assert np.all(np.bincount(truck.part_index) > 0)


def test_predicted_elements_foresee_the_mesh(truck, paper_params):
    """The element count foreseen before meshing is the mesh's within a factor 1.5 (the
    default mesh: 45,000 foreseen, 38,000 made), and it grows by 2.8 a refinement."""
    from mixervib.fem.truck import predicted_elements

    n = predicted_elements(paper_params)
    assert truck.n_elements / 1.5 < n < 1.5 * truck.n_elements
    assert predicted_elements(paper_params, refine=1) == pytest.approx(2**1.5 * n, rel=1e-3)


def test_a_mesh_too_large_for_the_machine_is_refused_before_meshing(paper_params, capsys):
    """A mesh foreseen above the limit is refused in one line naming its size, before gmsh
    runs (the typical preset's 13-16 mm leaves at refine 1: 2.4 million tetrahedra, where
    1.16 million at refine 0 took 7.6 GB), by the library and the command line alike."""
    from mixervib.errors import AnalysisInputError
    from mixervib.fem.convergence import convergence
    from mixervib.params import load_params

    with pytest.raises(AnalysisInputError, match=r"about 45,\d{3} linear tetrahedra.*at "
                                                 r"most 1,000 "):
        truck_mesh(paper_params, max_elements=1000)
    with pytest.raises(AnalysisInputError, match=r"convergence study's mesh [23]/3"):
        convergence(paper_params, base_size_m=0.03)  # 0.015 m at its finest
    assert main(["fem", "static", "--preset", "typical", "--refine", "1"]) == 2
    out, err = capsys.readouterr()
    assert "meshing" not in err and len(err.strip().splitlines()) == 1
    assert "2,4" in err and "refine 1" in err and "at most 2,000,000" in err
    typical = load_params(preset="typical")
    assert main(["fem", "static", "--preset", "typical", "--refine", "2"]) == 2
    from mixervib.fem.truck import predicted_elements

    assert 700_000 < predicted_elements(typical) < 2_000_000  # refine 0 is allowed
    # quadratic tetrahedra take ten times the memory: the typical truck's are refused
    assert main(["fem", "static", "--preset", "typical", "--order", "2"]) == 2
    assert "quadratic tetrahedra" in capsys.readouterr().err


def test_a_model_too_large_is_refused_before_its_assembly(truck, monkeypatch):
    """A mesh given whole (a file, an FEMesh) is counted as it is assembled: above the
    limit, one line before any element matrix (here with the limit lowered to 30,000)."""
    from mixervib.errors import AnalysisInputError
    from mixervib.fem import mesh

    monkeypatch.setattr(mesh, "MAX_ELEMENTS", 30_000)
    with pytest.raises(AnalysisInputError, match=r"the FE model would have about 38,\d{3} "
                                                 r"linear tetrahedra; accepted: at most 30,000"):
        assemble(truck)
    with pytest.raises(AnalysisInputError, match="at most 3,000 .*--order 1"):
        assemble(truck, 2)


def test_truck_mass_is_the_half_cars(truck, truck_static, paper_params):
    assert truck_static.weight_n / G_STANDARD == pytest.approx(paper_params.total_mass, rel=1e-4)
    a = assemble(truck)
    assert abs(a.K - a.K.T).max() < 1e-9 * abs(a.K).max()


def test_truck_supports_carry_the_weight(truck_static):
    assert truck_static.reaction_n == pytest.approx(truck_static.weight_n, rel=1e-9)


def test_leaf_stress_matches_beam_theory_order(truck_static, paper_params):
    """Hand check: a leaf clamped at both ends (bonded hangers) and loaded at mid-span has
    M = F l / 8 at its ends and centre, sigma = 3 F l / (4 b t^2).

    F is the static load on the front leaf from the half-car's statics. The default mesh
    has two first-order elements through the leaf, whose centroid stress reads the
    bending stress at roughly half the fibre distance; corners concentrate it. This is an
    order-of-magnitude check (the paper's 716 MPa is fifty times more), not convergence."""
    from mixervib import HalfCar

    car = HalfCar(paper_params)
    q = car.static_deflection()
    p = paper_params
    F = -p.k_F * (q["body_bounce"] + p.L_F * q["body_pitch"] - q["front_axle"])
    leaf = next(b for b in truck_boxes(p) if b.part == "front leaf spring")
    t, span, b = leaf.z1 - leaf.z0, 1.4 - 0.08, 0.5
    sigma = 3 * F * span / (4 * b * t**2)
    fe = truck_static.max_by_component_pa["front leaf spring"]
    assert 0.5 * sigma < fe < 3 * sigma


def test_truck_seat_mode_is_the_lumped_one(truck, paper_params):
    r = modal(truck, n=6)
    seat = [w for w, n in zip(r.omega_rad_s, r.names, strict=True) if n == "seat"]
    w_lumped = np.sqrt(paper_params.k_P / paper_params.m_P)
    assert min(abs(w / w_lumped - 1) for w in seat) < 0.01


def test_fem_cli(capsys, tmp_path):
    assert main(["fem", "static", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("nodes", "elements", "max_von_mises_pa", "max_component", "max_location_m",
                "yield_strength_pa", "safety_factor"):
        assert key in d
    assert len(d["max_location_m"]) == 3
    assert main(["fem", "modes", "--n", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["modes"]) == 4
    assert {"omega_rad_s", "f_hz", "name", "effective_mass_fraction"} <= set(d["modes"][0])
    assert main(["fem", "mesh", "-o", str(tmp_path / "t.vtu"), "--json"]) == 0
    assert (tmp_path / "t.vtu").stat().st_size > 100_000
    assert main(["fem", "mesh", "-o", str(tmp_path / "t.stl")]) == 2
    assert main(["fem", "static", "--refine", "9"]) == 2
    assert not (tmp_path / "t.stl").exists()


def test_fe_against_lumped(truck, paper):
    from mixervib.fem.compare import compare, fe_masses, projection

    a = assemble(truck)
    fm = modal(truck, n=16, a=a)
    c = compare(paper, a, fm)
    assert c.mac.shape == (6, 16) and np.all((c.mac >= 0) & (c.mac <= 1 + 1e-9))
    seat = c.pairs[0]
    assert seat["dof"] == "seat" and seat["mac"] > 0.99
    assert abs(seat["error_percent"]) < 1.0
    # every lumped mode finds a distinct FE mode that looks like it
    assert len({p["fe_mode"] for p in c.pairs}) == 6
    assert all(p["mac"] > 0.8 for p in c.pairs)
    # the projection reads a rigid body motion exactly: bounce 1 mm and pitch 1 mrad
    from mixervib.fem.elasticity import rotation_about_y, translation

    u = 1e-3 * translation(a, 2) + 1e-3 * rotation_about_y(a)
    q = projection(a) @ u
    assert q[4] == pytest.approx(1e-3, rel=1e-9) and q[5] == pytest.approx(1e-3, rel=1e-9)
    m = fe_masses(a)
    assert m["m_M"] == pytest.approx(800.0, rel=1e-3) and m["m_P"] == pytest.approx(100.0,
                                                                                    rel=1e-3)
    assert abs(m["x_G"]) < 0.05  # the body's centre of gravity sits at G


def test_fem_compare_cli(capsys):
    assert main(["fem", "compare", "--n", "14", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["pairs"]) == 6 and len(d["mac"]) == 6
    assert "difference_percent" in d["identification"]


def test_mesh_convergence_over_three_refinements(paper_params):
    from mixervib.fem.convergence import convergence

    c = convergence(paper_params, base_size_m=0.3, n_modes=4)
    assert c.nodes[0] < c.nodes[1] < c.nodes[2]
    assert 2.0 < c.elements[1] / c.elements[0] < 4.0  # one step: size / sqrt(2)
    modes = np.array(c.modes_rad_s)
    # conforming elements: frequencies come down as the mesh is refined
    assert np.all(np.diff(modes[:, :3], axis=0) < 0)
    seat = modes[:, 1]
    assert np.ptp(seat) / seat[-1] < 1e-3
    assert seat[-1] == pytest.approx(np.sqrt(paper_params.k_P / paper_params.m_P), rel=1e-3)
    # the maximum sits at a bonded corner and grows: a singularity, not a converged value
    assert c.max_stress_grows
    assert c.orders()["modes"][1] is not None
    d = c.to_dict()
    assert {"orders", "max_stress_grows", "leaf_away_from_corners_pa"} <= set(d)


def test_mesh_convergence_in_processes_gives_the_same_digits(paper_params):
    from mixervib.fem.convergence import convergence

    here = convergence(paper_params, base_size_m=0.3, n_modes=4)
    done = []
    there = convergence(paper_params, base_size_m=0.3, n_modes=4, progress=done.append,
                        workers=2)
    assert there.to_dict() == here.to_dict()  # the same computation, to the last digit
    assert sorted(done) == [f"mesh {k}/3 done ({n} nodes)"
                            for k, n in zip((1, 2, 3), here.nodes, strict=True)]
    with pytest.raises(ValueError, match="workers = 0"):
        convergence(paper_params, base_size_m=0.3, workers=0)


def test_fem_parameters_from_the_parameter_file(capsys, tmp_path):
    f = tmp_path / "p.toml"
    assert main(["params", "--toml", "-o", str(f)]) == 0
    capsys.readouterr()
    text = f.read_text().replace("width_m = 0.5", "width_m = 0.6")
    f.write_text(text)
    from mixervib.fem.truck import fe_params_from_toml

    assert fe_params_from_toml(text, "p.toml").width_m == 0.6
    bad = tmp_path / "bad.toml"
    bad.write_text("[fem]\nwidht_m = 0.4\n")
    assert main(["fem", "static", "--preset", "paper", "--params", str(bad)]) == 2
    assert "did you mean width_m" in capsys.readouterr().err
    heavy = tmp_path / "heavy.toml"
    heavy.write_text("[fem]\ndrum_shell_kg = 20000.0\n")
    assert main(["fem", "static", "--preset", "paper", "--params", str(heavy)]) == 2
    assert "cannot hold the drum" in capsys.readouterr().err


def test_mesh_written_and_read_back_gives_the_same_answer(capsys, tmp_path, truck_static):
    for suffix in (".vtu", ".msh"):
        f = tmp_path / f"truck{suffix}"
        assert main(["fem", "mesh", "-o", str(f)]) == 0
        capsys.readouterr()
        assert main(["fem", "static", "--mesh", str(f), "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        assert d["nodes"] == truck_static.nodes
        assert d["max_von_mises_pa"] == pytest.approx(truck_static.max_von_mises_pa, rel=1e-9)


@pytest.fixture(scope="module")
def mixer_fe():
    from mixervib.fem.elasticity import assemble
    from mixervib.vehicles import load_vehicle

    car = load_vehicle("mixer-6x4")
    fe = truck_mesh(car)
    return car, fe, assemble(fe, 1)


def test_the_fe_truck_takes_a_vehicle_s_axle_list(mixer_fe):
    """mixer-6x4 as an FE slice: its three axles (the soft springs as blocks), the sprung
    cab on its mounts; its weight on the ground is the vehicle's, to the mesh's mass."""
    from mixervib.fem.analysis import static
    from mixervib.fem.layout import vehicle_layout

    car, fe, a = mixer_fe
    assert {"steer tyre", "drive1 tyre", "drive2 tyre", "steer spring block",
            "cab mount 1", "cab mount 2", "cab", "seat", "drum"} <= set(fe.parts)
    assert set(fe.regions) == {"steer", "rear_bogie_axle1", "rear_bogie_axle2", "engine",
                               "seat", "body", "cab"}
    st = static(fe, a=a)
    # the slice's mass: the vehicle's (the drum's shell taken from the rail), the links
    # massless but for 1 kg/m^3
    assert st.weight_n / 9.80665 == pytest.approx(car.total_mass, rel=1e-4)
    assert st.reaction_n == pytest.approx(st.weight_n, rel=1e-6)
    assert st.leaf_spring_max_pa is None and "elastic blocks" in st.summary()
    lay = vehicle_layout(car)
    # the bogie's axles: their spring in series with their half of the trunnion
    k_series = 1 / (1 / 2.0e6 + 1 / 2.5e7)
    assert [a.k_spring for a in lay.axles[1:]] == pytest.approx([k_series] * 2)


def test_fe_modes_of_a_vehicle_pair_with_its_lumped_modes(mixer_fe):
    """The modes the slice and the lumped vehicle share agree: the steer axle's hop
    (tyre and spring blocks, exact stiffness) to 1 %, the seat to 10 %; the bogie
    beam's modes, which the slice has no beam for, are not paired."""
    from mixervib.fem.analysis import modal
    from mixervib.fem.compare import compare

    car, fe, a = mixer_fe
    cmp = compare(car, a, modal(fe, n=16, a=a))
    pairs = {p["dof"]: p for p in cmp.pairs}
    assert "rear_bogie_beam_pitch" not in pairs and "rear_bogie_beam_bounce" not in pairs
    assert abs(pairs["steer"]["error_percent"]) < 1.0 and pairs["steer"]["mac"] > 0.99
    seat = next(p for p in cmp.pairs if p["lumped_mode"] == 1)
    assert seat["dof"] == "seat" and abs(seat["error_percent"]) < 10 and seat["mac"] > 0.85


def test_fe_on_a_spatial_vehicle_is_one_line(capsys):
    from mixervib.cli import main

    assert main(["fem", "static", "--vehicle", "mixer-6x4-3d"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "planar" in err and "mixer-6x4" in err


@pytest.mark.parametrize("order", [1, 2])
def test_element_matrices_are_scikit_fems_assembly(order):
    """The batched element matrices summed into K and M against scikit-fem's ``asm`` of
    the same bilinear forms (2 mu eps:eps + lambda tr tr; rho u.v) on a mesh of random
    materials, P1 and P2 (whose quadrature has a negative weight): 1e-13 of the largest
    entry (measured 5e-16)."""
    from skfem import Basis, ElementTetP0, ElementTetP1, ElementTetP2, ElementVector, MeshTet

    from mixervib.fem.element_matrices import (
        assemble_global,
        element_matrices,
        scikit_fem_assembly,
    )

    mesh = MeshTet().refined(2)
    basis = Basis(mesh, ElementVector({1: ElementTetP1(), 2: ElementTetP2()}[order]))
    b0 = basis.with_element(ElementTetP0())
    rng = np.random.default_rng(5)
    E, nu, rho = (b0.interpolate(rng.uniform(lo, hi, mesh.nelements))
                  for lo, hi in ((1e9, 2e11), (0.0, 0.45), (1e3, 8e3)))
    ours = assemble_global(basis, *element_matrices(basis, *(np.asarray(f) for f in
                                                             (E, nu, rho))))
    for got, ref in zip(ours, scikit_fem_assembly(basis, E, nu, rho), strict=True):
        assert abs(got - ref).max() <= 1e-13 * abs(ref).max()


def test_linear_tetrahedra_in_closed_form_equal_scikit_fems_asm(monkeypatch):
    """The closed-form element matrices of linear tetrahedra (constant gradients, the
    consistent mass rho V (1 + delta_ab) / 20) summed into K and M, against scikit-fem's
    ``asm`` of the same forms with its default quadrature, on a mesh stretched and
    distorted so that no two elements are alike, with random materials per element: 1e-13
    of the largest entry (measured 3.5e-16); and the element matrices against the batched
    quadrature's one by one (measured 6e-16). What ``assemble`` uses for order 1; in
    blocks of 100 elements here, so that the blocks' seams are crossed."""
    from skfem import Basis, ElementTetP0, ElementTetP1, ElementVector, MeshTet

    from mixervib.fem import element_matrices as module
    from mixervib.fem.element_matrices import (
        assemble_global,
        element_matrices,
        p1_element_matrices,
        scikit_fem_assembly,
    )

    mesh = MeshTet().refined(2)
    mesh = MeshTet(mesh.p * np.array([[2.0], [0.7], [1.3]]) + 0.1 * np.sin(7 * mesh.p), mesh.t)
    basis = Basis(mesh, ElementVector(ElementTetP1()))
    rng = np.random.default_rng(2)
    fields = [rng.uniform(lo, hi, mesh.nelements) for lo, hi in ((1e9, 2e11), (0.0, 0.45),
                                                                 (1e3, 8e3))]
    monkeypatch.setattr(module, "BLOCK", 100)
    assert mesh.nelements > 3 * 100
    ours = p1_element_matrices(mesh.p, mesh.t, *fields)
    q = basis.dx.shape[1]
    for got, ref in zip(ours, element_matrices(basis, *(np.repeat(f[:, None], q, axis=1)
                                                        for f in fields)), strict=True):
        assert np.abs(got - ref).max() <= 1e-13 * np.abs(ref).max()
    b0 = basis.with_element(ElementTetP0())
    refs = scikit_fem_assembly(basis, *(b0.interpolate(f) for f in fields))
    for got, ref in zip(assemble_global(basis, *ours), refs, strict=True):
        assert abs(got - ref).max() <= 1e-13 * abs(ref).max()


@pytest.mark.parametrize("order", [1, 2])
def test_supports_from_coordinates_equal_the_ground_facets(paper_params, order):
    """The supports found from the nodes' coordinates (the nodes at z = 0) are the DOFs of
    scikit-fem's facets at z = 0, plus every lateral DOF, as they were found before."""
    from mixervib.fem.analysis import supports

    a = assemble(truck_mesh(paper_params, refine=-2), order)
    ground = a.basis.get_dofs(lambda x: np.isclose(x[2], 0.0)).all()
    lateral = [a.basis.nodal_dofs[1]] + ([a.basis.edge_dofs[1]] if order == 2 else [])
    got = supports(a)
    assert np.setdiff1d(got, np.concatenate(lateral)).size > 0  # the ground's DOFs are in
    assert np.array_equal(got, np.unique(np.concatenate([ground] + lateral)))


def test_mkl_library_is_found_from_the_wheel_file_list():
    """PARDISO's handle is made with MKL's library taken from the mkl wheel's file list
    (pypardiso's own search walks every folder of the environment): a file that loads and
    exports pardiso."""
    import ctypes

    from mixervib.fem import solver

    if solver.pypardiso is None:
        pytest.skip("pypardiso is not installed (MKL has no wheel here): SuperLU only")
    path = solver._mkl_rt_from_wheel()
    assert path is not None and "mkl_rt" in path
    assert hasattr(ctypes.CDLL(path), "pardiso")


@pytest.mark.parametrize("order", [1, 2])
def test_block_assembly_equals_the_coo_sum_entry_for_entry(order):
    """The global matrices summed as 3 x 3 blocks (a vector element's DOFs in threes)
    against scipy's COO sum of the same element matrices: the same sparsity pattern,
    sorted, and every entry within 4 eps of the largest (only the order of the sums
    differs; measured 5e-16)."""
    from skfem import Basis, ElementTetP0, ElementTetP1, ElementTetP2, ElementVector, MeshTet

    from mixervib.fem.element_matrices import _coo_global, assemble_global, element_matrices

    mesh = MeshTet().refined(2)
    basis = Basis(mesh, ElementVector({1: ElementTetP1(), 2: ElementTetP2()}[order]))
    rng = np.random.default_rng(9)
    shape = basis.with_element(ElementTetP0()).dx.shape
    sets = element_matrices(basis, rng.uniform(1e9, 2e11, shape), rng.uniform(0, 0.45, shape),
                            rng.uniform(1e3, 8e3, shape))
    for got, e in zip(assemble_global(basis, *sets), sets, strict=True):
        ref = _coo_global(basis, basis.element_dofs.T, e)
        ref.sort_indices()
        assert got.has_sorted_indices
        assert np.array_equal(got.indptr, ref.indptr) and np.array_equal(got.indices,
                                                                         ref.indices)
        assert np.abs(got.data - ref.data).max() <= 4 * np.finfo(float).eps * np.abs(
            ref.data).max()


@pytest.mark.parametrize("order", [0, 3, 1.5, True])
def test_an_element_order_other_than_1_or_2_is_refused(order):
    """``assemble`` takes linear (1) or quadratic (2) tetrahedra; any other order is one
    clear error before any work, not quadratic elements in its place."""
    from mixervib.errors import AnalysisInputError
    from mixervib.fem.elasticity import assemble

    with pytest.raises(AnalysisInputError, match=r"order = .*accepted: 1 .* or 2"):
        assemble(None, order)


def test_a_mesh_with_a_flat_tetrahedron_is_refused_in_one_line(tmp_path):
    """A mesh file with a tetrahedron whose four points lie in one plane (no element matrix
    exists for it) is refused as it is read, naming the element, before any assembly."""
    import meshio

    from mixervib.errors import AnalysisInputError
    from mixervib.fem.mesh import flat_tetrahedra, read_mesh

    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0]], float)
    tets = np.array([[0, 1, 2, 3], [0, 1, 2, 4]])
    path = tmp_path / "flat.vtu"
    meshio.write(path, meshio.Mesh(pts, [("tetra", tets)], cell_data={"part": [np.zeros(2)]}))
    with pytest.raises(AnalysisInputError, match=r"tetrahedron 1 has no volume \(its four"):
        read_mesh(path, ("part",), {"part": None}, 1.0)
    sliver = pts.copy()
    sliver[4, 2] = 1e-6  # thin, but a tetrahedron: kept
    assert flat_tetrahedra(sliver.T, tets.T).size == 0
    assert flat_tetrahedra(pts.T, tets.T).tolist() == [1]


def test_block_assembly_of_a_mesh_past_int32s_keys():
    """A mesh of more than 46,341 points (the typical truck's, 265,579: its leaves meshed
    at their thickness) makes block keys past int32 (scikit-fem's DOF indices): two
    tetrahedra whose points lie far apart in a 60,000-point numbering sum as the COO route
    sums them (before, the keys wrapped and scipy refused the pattern)."""
    from types import SimpleNamespace

    from mixervib.fem.element_matrices import _coo_global, assemble_global

    n_pts = 60_000
    tets = np.array([[0, 1, 59_998, 59_999], [1, 2, 30_000, 59_999]])
    dofs = (3 * tets[:, :, None] + np.arange(3)).reshape(2, 12).T.astype(np.int32)
    basis = SimpleNamespace(element_dofs=dofs, N=3 * n_pts)
    e = np.random.default_rng(4).standard_normal((2, 12, 12))
    got, = assemble_global(basis, e)
    ref = _coo_global(basis, dofs.T, e)
    assert (got - ref).count_nonzero() == 0 and got.nnz == ref.nnz


def _steel_cube(refinements: int):
    """The unit cube of steel (one part) on scikit-fem's tetrahedral mesh, refined."""
    from skfem import MeshTet

    from mixervib.fem.mesh import FEMesh, Material

    mesh = MeshTet().refined(refinements)
    return FEMesh(mesh, np.zeros(mesh.nelements, dtype=int), ("steel",),
                  {"steel": Material("steel", 2.1e11, 0.3, 7850.0, 2.5e8)}, 1.0)


def test_static_and_modes_share_one_factor_and_static_is_the_direct_solve(monkeypatch):
    """A static solve and the modes of the same supports factor K_ff + M_ff once; the
    static solve (conjugate gradients preconditioned with it) equals a direct solve of
    K_ff to 1e-9 of the largest displacement (both at the rounding floor of this matrix:
    measured 5e-15 here, 2.6e-9 on the default truck, where one step of iterative
    refinement moves the direct solution by 1.7e-9 itself) with a residual no larger than
    the direct solve's; the modes are those of their own factor, bit for bit."""
    from mixervib.fem import elasticity, solver

    fe = _steel_cube(3)
    made = []
    real = solver.Factor

    def counted(A, *args, **kwargs):
        made.append(A.shape)
        return real(A, *args, **kwargs)

    monkeypatch.setattr(solver, "Factor", counted)
    a = elasticity.assemble(fe)
    fixed = a.basis.get_dofs(lambda x: x[0] == 0.0).all()
    f = elasticity.gravity_load(a)
    u = elasticity.solve_static(a, f, fixed)
    omega, _ = elasticity.solve_modes(a, fixed, 4)
    assert len(made) == 1
    free = np.setdiff1d(np.arange(a.K.shape[0]), fixed)
    Kf = a.K[free][:, free].tocsr()
    direct = real(Kf).solve(f[free])
    assert np.abs(u[free] - direct).max() <= 1e-9 * np.abs(direct).max()
    assert np.linalg.norm(Kf @ u[free] - f[free]) <= 2 * np.linalg.norm(
        Kf @ direct - f[free]) + 1e-14 * np.linalg.norm(f[free])
    fresh = elasticity.assemble(fe)
    assert np.array_equal(elasticity.solve_modes(fresh, fixed, 4)[0], omega)


def test_a_freed_factor_says_so_and_frees_once():
    from scipy import sparse

    from mixervib.fem import solver

    A = sparse.diags([-np.ones(9), 4 * np.ones(10), -np.ones(9)], [-1, 0, 1]).tocsr()
    F = solver.Factor(A)
    x = F.solve(np.ones(10))
    np.testing.assert_allclose(A @ x, np.ones(10), rtol=1e-13)
    F.free()
    F.free()
    if F.solver == "pardiso":
        with pytest.raises(ValueError, match="freed"):
            F.solve(np.ones(10))


def test_static_solve_falls_back_to_its_own_factor_when_the_iteration_stalls(monkeypatch):
    """Where conjugate gradients do not reach rounding within their limit (forced here:
    no iterations allowed), K_ff is factored itself: the direct answer, not a partial one."""
    from mixervib.fem import elasticity, solver

    fe = _steel_cube(2)
    a = elasticity.assemble(fe)
    fixed = a.basis.get_dofs(lambda x: x[0] == 0.0).all()
    f = elasticity.gravity_load(a)
    monkeypatch.setattr(elasticity, "STATIC_MAX_ITERATIONS", 0)
    u = elasticity.solve_static(a, f, fixed)
    free = np.setdiff1d(np.arange(a.K.shape[0]), fixed)
    direct = solver.Factor(a.K[free][:, free].tocsr()).solve(f[free])
    assert np.array_equal(u[free], direct)


def test_the_preconditioned_iteration_gives_up_on_an_indefinite_matrix():
    """A K_ff that is not positive definite (a support that leaves it singular, or worse)
    makes the iteration return None, so that the caller factors K_ff itself, never an
    infinite or half-converged answer."""
    from scipy import sparse

    from mixervib.fem.elasticity import _preconditioned_cg

    A = sparse.diags([1.0, -1.0, 2.0]).tocsr()
    assert _preconditioned_cg(A, np.array([1.0, 1.0, 1.0]), lambda v: v.copy()) is None
    Z = sparse.csr_matrix((3, 3))
    assert _preconditioned_cg(Z, np.array([1.0, 0.0, 0.0]), lambda v: v.copy()) is None
    spd = sparse.diags([1.0, 2.0, 4.0]).tocsr()
    x = _preconditioned_cg(spd, np.array([1.0, 2.0, 4.0]), lambda v: v / spd.diagonal())
    np.testing.assert_array_equal(x, [1.0, 1.0, 1.0])


def test_modes_with_rigid_body_modes_are_solved_again_until_their_residuals_are_small(
        monkeypatch):
    """A free body (six rigid-body modes): the factor of K + M at the shift of -1 (rad/s)^2
    has a condition number of lambda_max, its elastic modes come out of Lanczos with
    residuals far above rounding (FV52's were 1e-4 and 2.9e-6 off), and solve_modes solves
    again at half the lowest elastic eigenvalue: residuals below 1e-9, the same modes as a
    large shift gives, and the first pass's factor kept, the second one's freed."""
    from mixervib.fem import elasticity, solver

    a = elasticity.assemble(_steel_cube(2), 2)
    none = np.zeros(0, dtype=int)
    made = []
    real = solver.Factor
    monkeypatch.setattr(solver, "Factor", lambda A: made.append(real(A)) or made[-1])
    omega, shapes = elasticity.solve_modes(a, none, n=10)
    assert len(made) == 2  # the first pass's factor (kept on the assembly) and the second's
    if made[1].solver == "pardiso":
        assert made[1]._pardiso is None  # freed at once
    lam = omega**2
    elastic = lam > 1e-6 * lam.max()
    assert np.count_nonzero(~elastic) == 6
    res = elasticity._residuals(a.K, a.M, lam, shapes)[elastic]
    assert res.max() < 1e-9
    free, Kf, Mf, factor = elasticity.constrained(a, none, -0.5 * lam[elastic].min())
    ref, _ = elasticity._lanczos(Kf, Mf, factor, -0.5 * lam[elastic].min(), 10)
    assert np.max(np.abs(lam[elastic] / ref[elastic] - 1)) < 1e-9
    first = elasticity._lanczos(*elasticity.constrained(a, none)[1:], elasticity.MODAL_SHIFT, 10)
    assert elasticity._residuals(a.K, a.M, *first)[elastic].max() > 1e-6  # why it is needed
