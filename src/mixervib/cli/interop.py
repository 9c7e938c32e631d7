"""Other tools: ``mixervib fmu`` (an FMI 2.0 FMU of the linear model)."""

from __future__ import annotations

from mixervib.cli.common import emit, load_model, wrote
from mixervib.cli.options import choice, leg_option, number, out_file
from mixervib.errors import AnalysisInputError


def cmd_fmu(args):
    from mixervib.control.fmu import MODEL_IDENTIFIER, compiler, fmu_model, write_fmu

    if args.gain is not None and args.control == "none":
        raise AnalysisInputError("--gain needs --control iff; the passive model has no gain")
    cc = compiler()  # before any work: one line where there is none
    model = load_model(args)
    outputs = None if args.outputs is None else [o.strip() for o in args.outputs.split(",")]
    fm = fmu_model(model.car, control=args.control,
                   gain=20.0 if args.gain is None else args.gain, leg=args.leg,
                   outputs=outputs)
    path = wrote(write_fmu(fm, args.out))
    left_out = list(fm.left_out)
    d = {"fmu": path, "fmi_version": "2.0", "kinds": ["ModelExchange", "CoSimulation"],
         "model_identifier": MODEL_IDENTIFIER, "guid": fm.guid, "states": list(fm.states),
         "inputs": list(fm.inputs), "outputs": list(fm.outputs),
         "tunable_gain": fm.has_gain, "gain_rad_s": fm.gain if fm.has_gain else None,
         "constants": len(fm.constants), "cosimulation_substep_s": fm.h_max_s,
         "outputs_left_out": left_out, "compiler": cc}
    text = (f"{path}: FMI 2.0 (model exchange and co-simulation), {fm.description}; "
            f"{len(fm.states)} states, {len(fm.inputs)} inputs, {len(fm.outputs)} outputs"
            + (f", tunable iff_gain = {fm.gain:g} rad/s" if fm.has_gain else "")
            + f"; sources and a linux64 binary ({cc})"
            + (f"\n  left out (they need an input's rate): {', '.join(left_out)}"
               if left_out else ""))
    emit(args, d, text, model)


def register(add):
    from mixervib.control.iff import GAIN_MAX

    p = add("fmu", cmd_fmu, "an FMI 2.0 FMU of the linear model (and its IFF controller) for "
            "Simulink, OpenModelica and other tools")
    choice(p, "--control", choices=("none", "iff"), default="none",
           help="export the passive model, or the IFF closed loop with a tunable gain")
    number(p, "--gain", unit="rad/s", default=None, lo=0.0, hi=GAIN_MAX, default_text="20",
           help="IFF gain g, the start value of the FMU's tunable iff_gain")
    leg_option(p)
    p.add_argument("--outputs", default=None, metavar="NAMES",
                   help="the outputs to export, comma separated [default: every output that "
                        "does not need an input's rate]")
    out_file(p, "-o", "--out", suffixes=(".fmu",), required=True, help="the FMU to write")
