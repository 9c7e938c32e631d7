"""Commands on the driver's seat under shocks: ``shock`` (a pothole, hump or kerb met by a
vehicle: the seat's peaks, VDV and the ISO 2631-5 spinal dose for N events a day) and
``seat-bench`` (the vehicle's seat on a virtual ISO 10326-1 bench)."""

from __future__ import annotations

from mixervib.cli.common import emit, load_model, save_plot
from mixervib.cli.model import plot_option, speed_option
from mixervib.cli.options import choice, number
from mixervib.cli.simulate import controller_of, nonlinear_options
from mixervib.errors import AnalysisInputError


def cmd_shock(args):
    from mixervib.comfort.shock import shock
    from mixervib.vehicles.nonlinear import applicable, parse_elements

    elements = parse_elements(args.nonlinear, controller=args.control == "iff")
    model = load_model(args)
    elements = applicable(args.nonlinear, elements, model.car, args.leg)
    result = shock(model.car, args.event, args.height, args.speed, elements=elements,
                   events_per_day=args.events_per_day, length_m=args.bump_length,
                   days_per_year=args.days_per_year, years=args.years,
                   start_age=args.start_age, controller=controller_of(args, model.car),
                   integrator=args.integrator)
    payload = result.to_dict()
    payload["plot"] = save_plot(result.plot(), args.plot) if args.plot else None
    emit(args, payload, result.summary(), model)


def register(add):
    from mixervib.comfort.options import EVENTS, HEIGHT_MAX_M

    p = add("shock", cmd_shock, "a pothole, hump or kerb: the seat's peaks, VDV and the "
            "ISO 2631-5 spinal dose (Se, Sed, R)")
    choice(p, "--event", choices=tuple(EVENTS), default="pothole",
           help="pothole (half-sine dip), hump (round-top), kerb (a step up, ramped over "
                "0.2 m)")
    number(p, "--height", unit="m", default=0.05, lo=1e-3, hi=max(HEIGHT_MAX_M.values()),
           help="the pothole's depth, the hump's or the kerb's height (up to 0.3 m; a "
                "hump to 0.25 m)")
    speed_option(p, default=30.0, help="speed the event is met at")
    number(p, "--bump-length", unit="m", default=None, lo=0.05, hi=20.0,
           default_text="0.5 (pothole), 3.7 (hump)", help="length of the pothole or hump")
    number(p, "--events-per-day", unit="", default=1.0, lo=1.0, hi=1.0e6,
           help="such events a day, for the daily dose Sed = Se N^(1/6)")
    number(p, "--days-per-year", unit="days", default=240.0, lo=1.0, hi=366.0,
           help="working days a year, for the R factor")
    number(p, "--years", unit="years", default=40, lo=1, hi=60, integer=True,
           help="years of exposure, for the R factor")
    number(p, "--start-age", unit="years", default=20.0, lo=14.0, hi=70.0,
           help="age at the first year of exposure, for the R factor")
    nonlinear_options(p)
    plot_option(p, "the seat's acceleration and the spine's response")


def cmd_seat_bench(args):
    from mixervib.comfort.seat_bench import read_floor_psd, seat_bench
    from mixervib.vehicles.nonlinear import applicable, parse_elements

    if args.leg != "seat":
        raise AnalysisInputError(f"--leg {args.leg}: the bench holds the seat only; "
                                 "accepted: seat")
    elements = parse_elements(args.nonlinear, controller=args.control == "iff")
    psd = read_floor_psd(args.floor_psd) if args.floor_psd else None
    model = load_model(args)
    elements = applicable(args.nonlinear, elements, model.car, args.leg)
    result = seat_bench(model.car, road_class=args.road_class, speed_kmh=args.speed,
                        psd=psd, duration_s=args.duration, seed=args.seed,
                        elements=elements, controller=controller_of(args, model.car),
                        integrator=args.integrator)
    payload = result.to_dict()
    payload["plot"] = save_plot(result.plot(), args.plot) if args.plot else None
    emit(args, payload, result.summary(), model)


def register_bench(add):
    from mixervib.cli.options import in_file

    p = add("seat-bench", cmd_seat_bench, "the vehicle's seat on a virtual bench (ISO "
            "10326-1): SEAT, end-stop impacts, transmissibility")
    choice(p, "--road-class", choices=tuple("ABCDEFGH"), default="C",
           help="ISO 8608 road class of the cab floor's spectrum")
    speed_option(p, default=60.0, help="speed of the truck whose cab floor drives the bench")
    in_file(p, "--floor-psd", default=None, metavar="FILE", suffixes=(".csv",),
            help="a measured floor PSD instead (CSV: f_hz, psd_m2_s4_hz)")
    number(p, "--duration", unit="s", default=60.0, lo=5.0, hi=3600.0,
           help="length of the bench record")
    number(p, "--seed", unit="", default=0, lo=0, hi=2**32 - 1, integer=True,
           help="random seed of the floor record")
    nonlinear_options(p, default="all")
    plot_option(p, "the seat's transmissibility")
