"""Ride-comfort commands: road, weighting, ride."""

from __future__ import annotations

import math

import numpy as np

from mixervib.cli.common import emit, load_model, save_plot, wrote
from mixervib.cli.model import SPEED_KMH, plot_option, speed_option
from mixervib.cli.options import choice, in_file, integrator_option, leg_option, number, out_file
from mixervib.errors import AnalysisInputError

ROAD_CLASSES = tuple("ABCDEFGH")
SEED_MAX = 2**32 - 1


def cmd_road(args):
    from mixervib.excitation.road import iso8608_profile

    road = iso8608_profile(args.road_class, args.length, args.dx, seed=args.seed,
                           waviness=args.waviness)
    d = road.to_dict()
    d["csv"] = wrote(road.write_csv(args.out)) if args.out else None
    text = (f"{road.description}: {road.x_m.size} points, dx {road.dx_m:g} m, "
            f"r.m.s. height {1e3 * float(np.std(road.z_m)):.3g} mm")
    emit(args, d, text)


def cmd_weighting(args):
    from mixervib.comfort.weighting import get_weighting, third_octave_centres

    w = get_weighting(args.name)
    f = third_octave_centres(0.1, 400.0)
    mag = w.magnitude(f)
    payload = {"name": w.name, "use": w.use, "f_hz": f.tolist(), "magnitude": mag.tolist()}
    text = "\n".join([f"{w.name}: {w.use}", f"{'f Hz':>8}  {'factor':>10}  {'dB':>7}"]
                     + [f"{fk:>8g}  {m:>10.4g}  {20 * math.log10(m):>7.2f}"
                        for fk, m in zip(f, mag, strict=True)])
    emit(args, payload, text)


_SOURCE_OPTIONS = {"engine_orders": "--engine-rpm", "drum_mass": "--drum-rpm",
                   "drum_eccentricity": "--drum-rpm", "drum_blades": "--drum-rpm",
                   "drum_blade_fraction": "--drum-rpm"}


def _ride_sources(args):
    """Engine and drum from the options; an option for a source that is not asked for is
    refused, not ignored."""
    from mixervib.excitation.sources import Drum, Engine, parse_orders

    for name, needs in _SOURCE_OPTIONS.items():
        wanted = args.engine_rpm if needs == "--engine-rpm" else args.drum_rpm
        if getattr(args, name) is not None and wanted is None:
            raise AnalysisInputError(f"--{name.replace('_', '-')} needs {needs}; it does "
                                     "nothing without that source")
    engine = (Engine(args.engine_rpm, orders=parse_orders(args.engine_orders))
              if args.engine_rpm is not None else None)
    drum = None
    if args.drum_rpm is not None:
        given = {k: getattr(args, f"drum_{k}") for k in ("mass", "eccentricity", "blades",
                                                            "blade_fraction")}
        drum = Drum(args.drum_rpm, **{("mass_kg" if k == "mass" else "eccentricity_m"
                                       if k == "eccentricity" else k): v
                                      for k, v in given.items() if v is not None})
    return engine, drum


def _ride_checks(args):
    if args.gain is not None and args.control == "none":
        raise AnalysisInputError("--gain needs --control iff or skyhook; the passive seat has "
                                 "no gain")
    if args.method == "spectral":
        for opt, value in (("--seed", args.seed), ("--road-csv", args.road_csv),
                           ("--speed-end", args.speed_end)):
            if value is not None:
                raise AnalysisInputError(f"{opt} needs --method time; the spectral route has "
                                         "no road record")
    if args.record_csv and args.method != "time":
        raise AnalysisInputError("--record-csv needs --method time; the spectral route has no "
                                 "record")
    if args.gd_n0 is not None and args.road_csv:
        raise AnalysisInputError("--gd-n0 and --road-csv are two roads; accepted: one")


def cmd_ride(args):
    from mixervib.comfort.ride import ride
    from mixervib.vehicles.nonlinear import applicable, parse_elements

    _ride_checks(args)
    elements = parse_elements(args.nonlinear, controller=args.control == "iff")
    engine, drum = _ride_sources(args)
    coherence = None
    if args.coherence is not None:
        from mixervib.excitation.tracks import parse_coherence

        coherence = parse_coherence(args.coherence)
    model = load_model(args)
    elements = applicable(args.nonlinear, elements, model.car, args.leg)
    profile = _profile(args, model.car)
    r = ride(model.car, args.road_class, args.speed, duration_s=args.duration,
             seed=0 if args.seed is None else args.seed, control=args.control, gain=args.gain,
             method=args.method, exposure_h=args.exposure_h, gd_n0=args.gd_n0,
             engine=engine, drum=drum, speed_end_kmh=args.speed_end, profile=profile,
             leg=args.leg, coherence=coherence, nonlinear=elements,
             integrator=args.integrator)
    d = r.to_dict()
    d["plot"] = save_plot(r.plot(), args.plot) if args.plot else None
    d["record_csv"] = wrote(r.write_record(args.record_csv)) if args.record_csv else None
    emit(args, d, r.summary(), model)


def _profile(args, car):
    """The measured road: one profile, or the two tracks of a spatial vehicle (a file of
    distance, left, right; two columns give both tracks the same profile)."""
    if not args.road_csv:
        return None
    from mixervib.excitation.road import read_profile_csv
    from mixervib.excitation.tracks import read_two_track_csv
    from mixervib.linear.inputs import input_names

    if "road_roll" in input_names(car.state_space()):
        return read_two_track_csv(args.road_csv)
    return read_profile_csv(args.road_csv)


# --- the parser ---------------------------------------------------------------------

def road_class_option(p):
    choice(p, "--road-class", "--class", "--road", dest="road_class", choices=ROAD_CLASSES,
           default="C", help="ISO 8608 road class (--class and --road are the same option)")


def register(add):
    p = add("road", cmd_road, "an ISO 8608 random road profile (sum of sinusoids)",
            model=False)
    road_class_option(p)
    number(p, "--length", unit="m", default=1000.0, lo=1.0, hi=1.0e6, help="road length")
    number(p, "--dx", unit="m", default=0.05, lo=1.0e-4, hi=10.0, help="spatial step")
    number(p, "--seed", unit="", default=0, lo=0, hi=SEED_MAX, integer=True,
           help="random seed")
    number(p, "--waviness", unit="", default=2.0, lo=0.0, hi=5.0, lo_open=True,
           help="w of ISO 8608")
    out_file(p, "-o", "--out", "--csv", suffixes=(".csv",),
             help="also write the profile as x_m,z_m rows")
    p = add("weighting", cmd_weighting, "an ISO 2631-1 frequency weighting at the one-third-"
            "octave centres, 0.1 to 400 Hz", model=False)
    p.add_argument("name", help="Wk, Wd, Wc, We, Wj or Wf")
    _ride_parser(add)


def _ride_parser(add):
    from mixervib.comfort.options import CONTROLS, GD_N0_RANGE, METHODS
    from mixervib.control.iff import GAIN_MAX
    from mixervib.excitation.sources import MAX_DRUM_RPM, MAX_ENGINE_RPM

    p = add("ride", cmd_ride, "ride comfort on an ISO 8608 road (ISO 2631-1, 2002/44/EC)")
    road_class_option(p)
    speed_option(p, default=60.0, help="truck speed")
    number(p, "--duration", unit="s", default=60.0, lo=1.0, hi=36000.0,
           help="record length (time route) or exposure sample for the eVDV (spectral)")
    number(p, "--seed", unit="", default=None, lo=0, hi=SEED_MAX, integer=True,
           default_text="0", help="random seed of the road (time route)")
    number(p, "--engine-rpm", unit="rpm", default=None, lo=0.0, hi=MAX_ENGINE_RPM,
           help="add the engine's forces at this speed")
    number(p, "--drum-rpm", unit="rpm", default=None, lo=0.0, hi=MAX_DRUM_RPM,
           help="add the drum's unbalance at this speed")
    choice(p, "--control", choices=CONTROLS, default="none",
           help="the controller of the actuator leg --leg (the seat's)")
    number(p, "--gain", unit="rad/s or N s/m", default=None, lo=0.0, hi=GAIN_MAX,
           default_text="20 rad/s (iff), 2000 N s/m (skyhook)",
           help="IFF gain g in rad/s, or skyhook damping c in N s/m")
    choice(p, "--method", choices=METHODS, default="spectral",
           help="spectral (PSD) or time (simulated record) route")
    p.add_argument("--nonlinear", default="none", metavar="none|all|LIST",
                   help="nonlinear elements, none, all or a comma list of lift-off, stops, "
                        "dampers, friction, saturation (the last with --control iff) on the "
                        "time route; dampers and friction on the spectral route (equivalent "
                        "linearisation) [default: none]")
    integrator_option(p)
    number(p, "--exposure-h", unit="h", default=8.0, lo=0.0, hi=24.0, lo_open=True,
           help="hours a day for A(8) and the daily VDV")
    number(p, "--gd-n0", unit="m^3", default=None, lo=GD_N0_RANGE[0], hi=GD_N0_RANGE[1],
           default_text="the class's", help="road level G_d(n0) instead of the class's",
           metavar="M3")
    in_file(p, "--road-csv", default=None, metavar="FILE",
            help="a measured profile (distance m, height m; a spatial vehicle: distance, left, "
                 "right m); time route")
    p.add_argument("--coherence", default=None, metavar="isotropic|VALUE|FILE",
                   help="the two tracks of a spatial vehicle: the isotropic road's coherence "
                        "(Dodds and Robson), a constant from -1 to 1, or a CSV of (n "
                        "cycles/m, gamma) [default: isotropic]")
    leg_option(p)
    number(p, "--speed-end", unit="km/h", default=None, lo=SPEED_KMH[0], hi=SPEED_KMH[1],
           help="the speed changes linearly to this over the run; time route")
    p.add_argument("--engine-orders", default=None, metavar="K:N,...",
                   help="engine orders and their force at 1,000 rpm in N, e.g. 2:900,4:120 "
                        "[default: the 2nd order of an inline four]")
    number(p, "--drum-mass", unit="kg", default=None, lo=0.0, hi=1.0e5,
           default_text="13500", help="unbalanced mass in the drum")
    number(p, "--drum-eccentricity", unit="m", default=None, lo=0.0, hi=2.0,
           default_text="0.03", help="its distance from the drum's axis")
    number(p, "--drum-blades", unit="", default=None, lo=1, hi=100, integer=True,
           default_text="2", help="blade passes per turn")
    number(p, "--drum-blade-fraction", unit="", default=None, lo=0.0, hi=10.0,
           default_text="0", help="blade harmonic as a fraction of the unbalance force")
    plot_option(p, "the weighted spectrum (and the record, time route)")
    out_file(p, "--record-csv", suffixes=(".csv",),
             help="also write the time route's seat and floor accelerations (m/s^2, "
                  "unweighted, settling before t = 0) as a CSV for mixervib comfort")
