"""The report's finite element section, and the FE values for its reproduction table."""

from __future__ import annotations

import os
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from dataclasses import dataclass

from mixervib.display import esc, figure, fmt, table


@dataclass(frozen=True)
class FEFindings:
    """What the reproduction table needs from the FE model."""

    nodes: int
    elements: int
    max_von_mises_pa: float
    max_component: str
    leaf_max_pa: float
    leaf_safety_factor: float
    max_grows: bool
    leaf_away_pa: float
    modes: dict  # lumped DOF -> (FE omega, FE mode number, MAC)
    leaf_k_for_716: float
    leaf_t_for_716: float


def fem_available() -> bool:
    try:
        import gmsh  # noqa: F401
        import skfem  # noqa: F401
    except ImportError:
        return False
    return True


def too_large(car, base_size_m: float) -> str | None:
    """Why the FE section cannot be computed here, or None: its four meshes (the default
    and the convergence study's three), computed at once, foreseen above
    :data:`~mixervib.fem.mesh.MAX_ELEMENTS` tetrahedra together."""
    from dataclasses import replace

    from mixervib.fem.convergence import LEVELS
    from mixervib.fem.mesh import GB_PER_ELEMENT, MAX_ELEMENTS
    from mixervib.fem.truck import TruckFEParams, predicted_elements

    base = replace(TruckFEParams(), mesh_size_m=base_size_m)
    n = predicted_elements(car.params) + sum(predicted_elements(car.params, base, k)
                                             for k in range(LEVELS))
    if n <= MAX_ELEMENTS:
        return None
    return (f"its four meshes (the default one and the convergence study's three from "
            f"{base_size_m:g} m) would have about {n:,} tetrahedra together, computed at once, "
            f"and at most {MAX_ELEMENTS:,} (about {MAX_ELEMENTS * GB_PER_ELEMENT:.0f} GB) are "
            "allowed; "
            "the leaves are meshed at half their thickness. The default mesh alone: "
            "mixervib fem static, fem modes, fem compare")


def skipped_html(reason: str) -> str:
    return ('<h2 id="fem">8. The finite element model</h2>'
            f'<p class="note">Not computed for this truck: {esc(reason)}.</p>')


def start_convergence(car, base_size_m: float, say, background: Executor) -> Future:
    """Start the convergence study's three meshes on ``background`` (a thread that waits for
    the processes that compute them: the same numbers as here, tested), so that this
    process computes the rest of the report meanwhile. Always in processes, even on one
    core: gmsh keeps its model in global state, and this process meshes the default
    truck at the same time."""
    from mixervib.fem.convergence import convergence

    return background.submit(convergence, car.params, base_size_m=base_size_m,
                             progress=lambda m: say("      FE convergence: " + m),
                             workers=min(3, max(2, os.cpu_count() or 1)))


def fem_section(car, base_size_m: float = 0.14, n_modes: int = 16, say=None,
                pending: Future | None = None):
    """HTML of the FE section and the findings for the reproduction table; ``pending``, the
    convergence study started by :func:`start_convergence` (else started here)."""
    from mixervib.fem.analysis import modal, static
    from mixervib.fem.compare import compare, identify
    from mixervib.fem.elasticity import assemble
    from mixervib.fem.truck import leaf_stiffness_for_stress, truck_mesh

    say = say or (lambda _m: None)
    p = car.params
    with ThreadPoolExecutor(1) as background:
        if pending is None:
            pending = start_convergence(car, base_size_m, say, background)
        say("    FE: the default mesh: statics, modes")
        fe = truck_mesh(p)
        a = assemble(fe)
        st = static(fe, a=a)
        fm = modal(fe, n=n_modes, a=a)
        cmp = compare(car, a, fm)
        ident = identify(car, a, fm)
        if not pending.done():
            say("    FE: waiting for the convergence study")
        conv = pending.result()
    q = car.static_deflection()
    load = -p.k_F * (q["body_bounce"] + p.L_F * q["body_pitch"] - q["front_axle"])
    k716, t716 = leaf_stiffness_for_stress(load, 716e6)
    html = (_statics_html(fe, st) + _modes_html(fm, cmp) + _identified_html(ident, p)
            + _convergence_html(conv, load, k716, t716, p))
    modes_by_dof = {pr["dof"]: (pr["omega_fe_rad_s"], pr["fe_mode"], pr["mac"])
                    for pr in cmp.pairs}
    findings = FEFindings(fe.n_nodes, fe.n_elements, st.max_von_mises_pa, st.max_component,
                          st.leaf_spring_max_pa, st.leaf_spring_safety_factor,
                          conv.max_stress_grows, conv.leaf_away_pa[-1], modes_by_dof, k716,
                          t716)
    return html, findings


def _statics_html(fe, st) -> str:
    by_part = sorted(st.max_by_component_pa.items(), key=lambda kv: -kv[1])[:6]
    return (
        '<h2 id="fem">8. The finite element model</h2>'
        f"<p>A slice of the truck, {fe.n_nodes} nodes and {fe.n_elements} first-order "
        "tetrahedra (gmsh, scikit-fem), lateral displacement held at zero (vertical "
        "translation and in-plane rotation only, as in the paper), fixed at the tyre "
        "contact patches. Parts are sized from the same preset as the half-car: tyres, "
        "seat and engine mounts are blocks of the preset's stiffness; each leaf spring is a "
        "steel leaf clamped by bonded hangers, its thickness giving the preset's k_F, k_R; "
        "the drum carries the 13.5 t of concrete (docs/fem.md).</p>"
        + figure(st.plot(), "Von Mises stress under gravity with the concrete, on the "
                 "deformed side view.", "FE von Mises stress")
        + table(["component", "max von Mises (MPa)"],
                [[esc(k), fmt(v / 1e6, 4)] for k, v in by_part])
        + f"<p>Maximum {st.max_von_mises_pa / 1e6:.3g} MPa in the {esc(st.max_component)}; "
        f"in the leaf springs {st.leaf_spring_max_pa / 1e6:.3g} MPa, a safety factor of "
        f"{st.leaf_spring_safety_factor:.0f} against the paper's 1,300 MPa spring steel. The "
        f"support reactions carry {st.reaction_n / 1e3:.1f} kN, the weight "
        f"{st.weight_n / 1e3:.1f} kN.</p>")


def _modes_html(fm, cmp) -> str:
    pair_rows = [[str(pr["lumped_mode"]), esc(pr["dof"]), fmt(pr["omega_lumped_rad_s"], 5),
                  str(pr["fe_mode"]), fmt(pr["omega_fe_rad_s"], 5), fmt(pr["mac"], 3),
                  f"{pr['error_percent']:+.1f} %"] for pr in cmp.pairs]
    fe_rows = [[str(k + 1), fmt(w, 5), esc(n), fmt(e["bounce"], 3), fmt(e["pitch"], 3)]
               for k, (w, n, e) in enumerate(zip(fm.omega_rad_s, fm.names,
                                                 fm.effective_mass_fraction, strict=True))]
    return (
        "<h3>Modes, and the check against the half-car</h3>"
        + table(["FE mode", "omega (rad/s)", "name", "eff. mass bounce", "eff. mass pitch"],
                fe_rows)
        + figure(fm.plot(), "The first FE modes (side views, displacement magnitude).",
                 "FE mode shapes")
        + table(["half-car mode", "DOF", "omega (rad/s)", "FE mode", "omega FE (rad/s)",
                 "MAC (mass-weighted)", "FE vs half-car"], pair_rows)
        + "<p>Every half-car mode has an FE partner with a MAC above 0.8, but the FE "
        "slice has more modes than the half-car: the seat rocks and slides on its block "
        "(about 22 and 94 rad/s), the rail bends. The FE body modes differ from the "
        "half-car's because the FE chassis is not rigid and a thick leaf shears.</p>")


def _identified_html(ident, p) -> str:
    diff_rows = [[f"<code>{k}</code>", fmt(getattr(ident.identified, k), 4),
                  fmt(getattr(p, k), 4), f"{v:+.1f} %"] for k, v in ident.differences().items()]
    return (
        "<h3>The half-car identified from the FE model</h3>"
        + table(["parameter", "from FE", "preset", "difference"], diff_rows)
        + '<p class="note">Masses from the FE mass matrix (nodes of each part; leaves and '
        "links count with the body); stiffnesses fitted so that the half-car's modes fall "
        "on the FE modes they match, with the preset's tyre-to-leaf ratios where the modes "
        "cannot separate them.</p>")


def _convergence_html(conv, load, k716, t716, p) -> str:
    orders = conv.orders()
    conv_rows = [[fmt(conv.sizes_m[i], 3), str(conv.nodes[i]), str(conv.elements[i])]
                 + [fmt(w, 5) for w in conv.modes_rad_s[i][:6]]
                 + [fmt(conv.max_von_mises_pa[i] / 1e6, 4), fmt(conv.leaf_away_pa[i] / 1e6, 4)]
                 for i in range(3)]
    conv_rows.append(["observed order", "", ""] + [fmt(o, 2) for o in orders["modes"][:6]]
                     + [fmt(orders["max_von_mises"], 2), fmt(orders["leaf_away"], 2)])
    return (
        "<h3>Mesh convergence and the 716 MPa</h3>"
        + table(["size (m)", "nodes", "elements"] + [f"mode {k + 1} (rad/s)" for k in range(6)]
                + ["max von Mises (MPa)", "leaf, away from corners (MPa)"], conv_rows)
        + f"<p>The maximum stress {'grows' if conv.max_stress_grows else 'does not grow'} "
        "at every refinement: it sits at a bonded corner (hanger or pad edge), a "
        "singularity of the elastic solution, so its value is the mesh's, not the truck's. "
        "Away from the corners the leaf's stress converges towards the beam value "
        "(first-order tetrahedra converge slowly in bending; the observed orders show it). "
        f"For a front-leaf load of {load / 1e3:.0f} kN, a 716 MPa bending stress needs a "
        f"leaf of about {k716 / 1e6:.2g} MN/m ({1e3 * t716:.1f} mm thick in this slice): a "
        f"real truck's leaf (preset typical: {1.5:g} MN/m), {p.k_F / k716:.0f} times "
        "softer than the leaf that puts a body mode at 389 rad/s. The paper's two figures "
        "belong to two different trucks.</p>")
