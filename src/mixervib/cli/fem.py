"""The finite element commands: fem mesh, static, modes, compare."""

from __future__ import annotations

import numpy as np

from mixervib.cli.common import emit, load_model, save_plot, say, wrote
from mixervib.cli.model import plot_option
from mixervib.cli.options import in_file, number, out_file
from mixervib.errors import AnalysisInputError


def _fem_available():
    try:
        import gmsh  # noqa: F401
        import skfem  # noqa: F401
    except ImportError as exc:
        raise AnalysisInputError(
            f"the finite element commands need the fem extra ({exc.name} is missing): "
            "pip install 'mixervib[fem]'") from None


def _fe_params(args):
    from mixervib.fem.truck import TruckFEParams, fe_params_from_toml
    from mixervib.files import read_text_file

    if not args.params:
        return TruckFEParams()
    return fe_params_from_toml(read_text_file(args.params, "parameter file"), args.params)


def _fem_mesh(args, model):
    from mixervib.fem.layout import regions
    from mixervib.fem.truck import check_mesh_size, truck_boxes, truck_layout, truck_mesh

    if getattr(args, "mesh", None) and args.refine:
        raise AnalysisInputError("--refine does nothing with --mesh (the mesh is read as it "
                                 "is); accepted: one of them")
    fe_params = _fe_params(args)
    layout = truck_layout(model.params if model.vehicle is None else model.car)
    boxes = truck_boxes(layout, fe_params)  # a geometry that cannot be built fails now
    progress = say(args) or (lambda _m: None)
    if getattr(args, "mesh", None):
        from dataclasses import replace

        from mixervib.fem.mesh import read_mesh

        parts = tuple(dict.fromkeys(b.part for b in boxes))
        fe = read_mesh(args.mesh, parts, {b.part: b.material for b in boxes},
                       fe_params.width_m)
        return replace(fe, regions=regions(layout))
    check_mesh_size(layout, fe_params, args.refine, order=getattr(args, "order", 1))
    progress(f"meshing the truck (refine {args.refine}) ...")
    return truck_mesh(layout, fe_params, refine=args.refine)


def _assembled(args, fe):
    """The assembly of ``fe`` at ``--order``, with a progress line (a thin-leaved truck's
    mesh takes minutes)."""
    from mixervib.fem.elasticity import assemble

    progress = say(args) or (lambda _m: None)
    progress(f"{fe.n_elements:,} tetrahedra, {fe.n_nodes:,} points: assembling (order "
             f"{args.order}) and solving ...")
    return assemble(fe, args.order)


def cmd_fem_mesh(args):
    _fem_available()
    model = load_model(args)
    fe = _fem_mesh(args, model)
    from mixervib.files import atomic_path

    with atomic_path(args.out) as tmp:
        fe.to_meshio().write(tmp, file_format="gmsh22" if args.out.endswith(".msh") else "vtu")
    wrote(args.out)
    emit(args, {"nodes": fe.n_nodes, "elements": fe.n_elements, "parts": list(fe.parts),
                "file": str(args.out)},
         f"{fe.n_nodes} nodes, {fe.n_elements} tetrahedra -> {args.out}", model)


def cmd_fem_static(args):
    from mixervib.fem.analysis import static

    _fem_available()
    model = load_model(args)
    fe = _fem_mesh(args, model)
    a = _assembled(args, fe)
    r = static(fe, a=a)
    d = r.to_dict()
    if args.out:
        from mixervib.files import atomic_path

        disp = np.column_stack([r.displacement[a.basis.nodal_dofs[i]] for i in range(3)])
        with atomic_path(args.out) as tmp:
            fe.to_meshio(point_data={"displacement_m": disp},
                         cell_data={"von_mises_pa": r.von_mises_pa}).write(tmp, "vtu")
        d["vtu"] = wrote(args.out)
    if args.plot:
        d["plot"] = save_plot(r.plot(), args.plot)
    emit(args, d, f"order {args.order} elements\n{r.summary()}", model)


def cmd_fem_modes(args):
    from mixervib.fem.analysis import modal

    _fem_available()
    model = load_model(args)
    fe = _fem_mesh(args, model)
    a = _assembled(args, fe)
    r = modal(fe, n=args.n, a=a)
    d = r.to_dict()
    if args.plot:
        d["plot"] = save_plot(r.plot(), args.plot)
    emit(args, d, r.summary(), model)


def cmd_fem_compare(args):
    from mixervib.fem.analysis import modal
    from mixervib.fem.compare import compare, identify

    _fem_available()
    model = load_model(args)
    fe = _fem_mesh(args, model)
    a = _assembled(args, fe)
    fm = modal(fe, n=args.n, order=args.order, a=a)
    cmp = compare(model.car, a, fm)
    d = cmp.to_dict()
    lines = [cmp.summary()]
    if model.vehicle is None:
        ident = identify(model.car, a, fm)
        d["identification"] = ident.to_dict()
        lines.append(ident.summary())
    else:  # the identification fits the half-car's parameters
        d["identification"] = None
        lines.append("(the half-car's identification from the FE model is for the half-car "
                     "presets; a vehicle's modes are compared only)")
    emit(args, d, "\n".join(lines), model)


# --- the parser ---------------------------------------------------------------------

def register(sub, add_sub):
    """The ``fem`` group: ``add_sub(group, name, func, help) -> parser`` adds one command."""
    group = add_sub(sub, "fem", "finite element model of the mixer (needs the fem extra)")

    def fem_add(name, func, help_text, mesh=True):
        q = add_sub(group, name, help_text, func)
        number(q, "--refine", unit="", default=0, lo=0, hi=3, integer=True, metavar="K",
               help="divide the mesh size by sqrt(2) K times (0: about 10,000 nodes, "
                    "38,000 tetrahedra)")
        if mesh:
            number(q, "--order", unit="", default=1, lo=1, hi=2, integer=True,
                   help="element order")
            in_file(q, "--mesh", default=None, metavar="FILE", suffixes=(".vtu", ".msh"),
                    help="use a mesh written by 'fem mesh' (.vtu or .msh) [default: mesh "
                         "the truck]")
        return q

    q = fem_add("mesh", cmd_fem_mesh, "mesh the truck and write it (.msh or .vtu)", mesh=False)
    out_file(q, "-o", "--out", suffixes=(".msh", ".vtu"), required=True, help="the mesh file")
    q = fem_add("static", cmd_fem_static, "gravity and concrete: von Mises stress, safety "
                "factor")
    plot_option(q, "the stress on the deformed shape", dash_o=False)
    out_file(q, "-o", "--out", "--vtu", suffixes=(".vtu",),
             help="write displacement and von Mises fields for ParaView")
    q = fem_add("modes", cmd_fem_modes, "the lowest modes of the FE truck")
    plot_option(q, "side views of the modes")
    number(q, "--n", unit="", default=10, lo=1, hi=100, integer=True,
           help="number of modes")
    q = fem_add("compare", cmd_fem_compare,
                "FE modes against the half-car's (MAC), and the half-car identified from FE")
    number(q, "--n", unit="", default=16, lo=6, hi=100, integer=True,
           help="FE modes to compute (at least the half-car's 6)")
