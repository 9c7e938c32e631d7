"""Model updating: ``mixervib fit``."""

from __future__ import annotations

from mixervib.cli.common import emit, load_model, save_plot, wrote
from mixervib.cli.model import plot_option
from mixervib.cli.options import in_file, out_file
from mixervib.errors import AnalysisInputError


def cmd_fit(args):
    from mixervib.study.fit import fit, read_fit_data, write_fitted

    names = [n.strip() for n in (args.set_free or "").split(",") if n.strip()]
    if not names or len(set(names)) != len(names):
        raise AnalysisInputError(f"--set-free {args.set_free!r}; accepted: distinct parameter "
                                 "names separated by commas (mixervib vehicle show NAME lists "
                                 "them)")
    data = read_fit_data(args.data)
    if data.kind == "modes" and (args.input or args.output or args.reference):
        raise AnalysisInputError("--input, --output and --reference are for FRF data; "
                                 f"{data.source} holds modes")
    signals = None
    if data.kind == "frf":
        if not (args.input and args.output):
            raise AnalysisInputError(f"{data.source} holds an FRF: give --input and --output "
                                     "(and --reference for a transmissibility)")
        signals = (args.input, args.output, args.reference)
    model = load_model(args)
    if signals is not None:
        ss = model.car.state_space()
        ss.input_index(args.input)  # unknown names: one line with a did-you-mean
        for o in signals[1:]:
            if o is not None:
                ss.output_index(o)
    result = fit(model.car, data, names, signals=signals)
    d = result.to_dict()
    d["fitted_file"] = wrote(write_fitted(result, args.out)) if args.out else None
    d["plot"] = save_plot(result.plot(), args.plot) if args.plot else None
    emit(args, d, result.summary(), model)


def register(add):
    p = add("fit", cmd_fit, "fit named parameters to a measured FRF, transmissibility or "
            "modes: values, 95 % intervals, what the data cannot identify")
    in_file(p, "--data", suffixes=(".csv",), required=True, metavar="FILE",
            help="the measurements: f_hz with mag (phase_deg) or re, im (coherence), or one "
                 "row a mode: f_hz (zeta) (a column a DOF: the shape)")
    p.add_argument("--set-free", required=True, metavar="NAMES",
                   help="the parameters to fit, comma separated (dotted names of a vehicle, "
                        "k_P of the half-car)")
    p.add_argument("--input", default=None, metavar="NAME",
                   help="the FRF's input (road_front, road_steer, ...) [default: none]")
    p.add_argument("--output", default=None, metavar="NAME",
                   help="the FRF's output (seat_acc, ...) [default: none]")
    p.add_argument("--reference", default=None, metavar="NAME",
                   help="for a transmissibility: the output it is relative to "
                        "(seat_mount_acc) [default: none, an FRF from the input]")
    out_file(p, "-o", "--out", suffixes=(".toml",),
             help="write the fitted truck (a vehicle file, or the half-car's parameters)")
    plot_option(p, "measured against the start and the fit", dash_o=False)
