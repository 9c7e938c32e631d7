"""Commands on the seat control and the report: iff, rootlocus, report, demo."""

from __future__ import annotations

from mixervib.cli.comfort import road_class_option
from mixervib.cli.common import emit, finite_or_none, load_model, save_plot, say, wrote
from mixervib.cli.model import plot_option, speed_option
from mixervib.cli.options import choice, flag, leg_option, number, out_dir
from mixervib.errors import AnalysisInputError


def _controller(args):
    from mixervib.control.iff import IFFController

    return IFFController(args.gain, args.sensor, args.leak, args.leg)


def cmd_iff(args):
    from mixervib.control.performance import ActuatorLimits, iff_performance

    controller = _controller(args)
    actuator = ActuatorLimits(peak_force_n=args.actuator_peak_force,
                              stroke_m=args.actuator_stroke)
    model = load_model(args)
    perf = iff_performance(model.car, controller, actuator=actuator)
    d = perf.to_dict()
    for key in ("peak_reduction_db", "settling_time_active_s", "max_actuator_force_n",
                "max_stroke_m", "peak_active", "force_limit_bump_m", "stroke_limit_bump_m"):
        d[key] = finite_or_none(d[key])
    d["plot"] = save_plot(perf.plot(), args.plot) if args.plot else None
    emit(args, d, perf.summary(), model)


def cmd_rootlocus(args):
    from mixervib.control.rootlocus import root_locus

    model = load_model(args)
    rl = root_locus(model.car.state_space(), sensor=args.sensor, leak_rad_s=args.leak,
                    gain_max=args.gain_max, n=args.n, leg=args.leg)
    d = rl.to_dict()
    d["plot"] = save_plot(rl.plot(), args.plot) if args.plot else None
    emit(args, d, rl.summary(), model)


def cmd_lqr(args):
    from mixervib.comfort.lqr import lqr_bound

    model = load_model(args)
    bound = lqr_bound(model.car, leg=args.leg, road_class=args.road_class,
                      speed_kmh=args.speed, gain=args.gain)
    d = bound.to_dict()
    d["plot"] = save_plot(bound.plot(), args.plot) if args.plot else None
    emit(args, d, bound.summary(), model)


def cmd_report(args):
    model = load_model(args)
    preset = _preset_of(model)
    if model.vehicle is not None and preset is None:
        from mixervib.report.vehicle_report import write_vehicle_report

        path = write_vehicle_report(model.car, args.out, n_robust=args.n_robust,
                                    progress=say(args))
    else:
        from mixervib.report import write_report

        car = model.car if model.vehicle is None else _preset_car(preset)
        path = write_report(car, args.out, preset=preset or model.preset or "custom",
                            n_robust=args.n_robust, progress=say(args),
                            fem_base_size_m=_fem_base_size(args, car))
    emit(args, {"report": wrote(path)}, f"report: {path}", model)


FEM_BASE_SIZE_M = 0.14


def _fem_base_size(args, car) -> float:
    """``--fem-base-size`` (m), or its default. One the user gave is refused, before any
    work, where the FE section's meshes would be too large (without it, such a truck's
    report leaves the section out and says why)."""
    if args.fem_base_size is None or not hasattr(car, "params"):
        return FEM_BASE_SIZE_M
    from mixervib.report.fem_section import fem_available, too_large

    reason = too_large(car, args.fem_base_size) if fem_available() else None
    if reason:
        raise AnalysisInputError(f"--fem-base-size = {args.fem_base_size:g} m: {reason}; "
                                 "accepted: a coarser base size")
    return args.fem_base_size


def _preset_of(model) -> str | None:
    """The preset a half-car vehicle file is, as given (no --set, load case or payload):
    its report is the preset's, with the paper's reproduction for paper-halfcar."""
    from mixervib.vehicles.catalogue import PRESET_OF

    if model.vehicle in PRESET_OF and not model.overrides and model.concrete_kg is None \
            and model.load_case == model.car.spec.load_case:
        return PRESET_OF[model.vehicle]
    return None


def _preset_car(preset: str):
    from mixervib.params import load_params
    from mixervib.vehicles.halfcar import HalfCar

    return HalfCar(load_params(preset=preset))


def cmd_demo(args):
    from mixervib.demo import run_demo

    model = load_model(args)
    preset = _preset_of(model)
    car = model.car if model.vehicle is None or preset is None else _preset_car(preset)
    base = _fem_base_size(args, car) if not args.no_report else FEM_BASE_SIZE_M
    written = run_demo(car, args.out, preset=preset or model.preset or "custom",
                       progress=say(args), n_robust=args.n_robust,
                       report=not args.no_report, fem_base_size_m=base)
    for p in written:
        wrote(p)
    emit(args, {"outputs": [str(p) for p in written]},
         f"{len(written)} files written to {args.out}", model)


# --- the parser ---------------------------------------------------------------------

def control_options(p):
    from mixervib.control.iff import LEAK_MAX

    choice(p, "--sensor", choices=("total", "passive"), default="total",
           help="force fed back: the whole leg (Preumont's IFF) or spring and damper only "
                "(the paper's eq. 9)")
    number(p, "--leak", unit="rad/s", default=0.0, lo=0.0, hi=LEAK_MAX,
           help="pseudo-integrator g/(s + W); 0 is the pure integrator g/s", metavar="W")
    leg_option(p)


def _report_options(p):
    number(p, "--n-robust", unit="", default=1000, lo=1, hi=100_000, integer=True,
           help="Monte Carlo trucks in the robustness section", metavar="N")
    number(p, "--fem-base-size", unit="m", default=None, default_text="0.14", lo=0.03,
           hi=1.0, metavar="M",
           help="coarsest mesh size of the FE convergence study; one whose four meshes "
                "would exceed 2,000,000 tetrahedra together is refused (at the default, "
                "such a truck's report leaves its FE section out and says why)")


def register(add):
    from mixervib.control.iff import GAIN_MAX
    from mixervib.control.rootlocus import GAIN_MAX_MIN
    from mixervib.paper.targets import PAPER_GAIN

    p = add("iff", cmd_iff, "Integral Force Feedback of the seat (or another actuator leg) at "
            "one gain")
    number(p, "--gain", unit="rad/s", default=PAPER_GAIN, lo=-GAIN_MAX, hi=GAIN_MAX,
           help="IFF gain g (the paper's is 20; the total-force sensor takes g >= 0)")
    control_options(p)
    number(p, "--actuator-peak-force", unit="N", default=1000.0, lo=0.0, hi=1.0e6,
           lo_open=True, help="actuator peak force rating (an assumption: give your unit's)")
    number(p, "--actuator-stroke", unit="m", default=0.015, lo=0.0, hi=1.0, lo_open=True,
           help="actuator stroke, +- (an assumption: give your unit's)")
    plot_option(p, "the paper's Fig. 7")
    p = add("rootlocus", cmd_rootlocus, "root locus of the IFF loop (the paper's Fig. 6)")
    number(p, "--gain-max", unit="rad/s", default=None, lo=GAIN_MAX_MIN, hi=GAIN_MAX,
           default_text="20 x the highest natural frequency", help="largest gain")
    number(p, "--n", unit="", default=300, lo=10, hi=20_000, integer=True,
           help="number of gains (log-spaced after g = 0)")
    control_options(p)
    plot_option(p, "the root locus")
    p = add("lqr", cmd_lqr, "the best any controller on an actuator leg can do (LQR, H2): "
            "IFF against it at the same stroke on an ISO 8608 road")
    road_class_option(p)
    speed_option(p, default=60.0, help="truck speed")
    number(p, "--gain", unit="rad/s", default=PAPER_GAIN, lo=0.0, hi=GAIN_MAX,
           help="the IFF gain compared with the bound")
    leg_option(p)
    plot_option(p, "the optimal legs' a_w against stroke, with IFF's")
    p = add("report", cmd_report, "the self-contained HTML report reproducing the paper")
    out_dir(p, "-o", "--out", default="out", help="folder for report.html")
    _report_options(p)
    p = add("demo", cmd_demo, "the main job: modes, FRFs, responses and the report, into a "
            "folder")
    out_dir(p, "-o", "--out", default="out", help="folder for everything the demo writes")
    _report_options(p)
    flag(p, "--no-report", help="skip the HTML report")
