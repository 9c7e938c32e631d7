"""The simulate command: a time response to a step, bump, sine or road event, linear or
with the nonlinear elements, passive or under IFF."""

from __future__ import annotations

from mixervib.cli.common import emit, load_model, save_plot
from mixervib.cli.model import (
    _checked_signals,
    _signals_epilog,
    _tyre_loads,
    _warn,
    plot_option,
    speed_option,
)
from mixervib.cli.options import choice, integrator_option, leg_option, number


def cmd_simulate(args):
    from mixervib.excitation.events import excitation
    from mixervib.linear.modal import modes
    from mixervib.linear.time import time_grid
    from mixervib.vehicles.nonlinear import applicable, check_nonlinear_steps, parse_elements

    elements = parse_elements(args.nonlinear, controller=args.control == "iff")
    t = time_grid(args.duration, args.dt)
    model = load_model(args)
    elements = applicable(args.nonlinear, elements, model.car, args.leg)
    loads = _tyre_loads(model.car)
    extra = loads + (["actuator_force"] if args.control == "iff" else [])
    _checked_signals(model.car, [args.input], [] if args.output in extra else [args.output])
    controller = controller_of(args, model.car)
    if elements or args.output in loads:
        check_nonlinear_steps(t.size)
    natural = float(modes(model.car).omega_rad_s[0]) if args.signal == "sine" else None
    ex = excitation(args.signal, args.input, amplitude=args.amplitude, speed_kmh=args.speed,
                    length_m=args.bump_length, omega_rad_s=args.omega,
                    natural_omega_rad_s=natural)
    tr = _run_simulation(model.car, t, {args.input: ex.signal}, args.output, ex, elements,
                         loads, controller, args.integrator)
    ts = tr.settling_time(args.output, reference=ex.reference) if ex.reference else None
    if ex.reference and ts is None:
        _warn(f"{args.output} has not settled within --duration {args.duration:g} s; "
              "give a longer duration")
    payload = tr.to_dict()
    payload.update(settling_time_s=ts, signal=args.signal, input=args.input,
                   excitation=ex.description, nonlinear=list(elements),
                   speed_kmh=None if ex.speed_m_s is None else ex.speed_m_s * 3.6)
    payload["plot"] = (save_plot(tr.plot(title=f"{args.signal} on {args.input}"), args.plot)
                       if args.plot else None)
    y = tr.y[0]
    text = (f"{ex.description} -> {args.output} ({tr.output_units[0]}): min {y.min():.4g}, "
            f"max {y.max():.4g}, final {y[-1]:.4g}; settling time "
            f"{'n/a' if ts is None else f'{ts:.4g} s'}")
    if elements:
        text += "\n" + _nonlinear_text(tr, elements)
    emit(args, payload, text, model)


def controller_of(args, car):
    """The IFF controller --control asks for (its leg checked), or None."""
    if args.control == "none":
        return None
    from mixervib.control.iff import IFFController, check_leg

    check_leg(car.state_space(), args.leg)
    if args.leak == 0 and args.nonlinear.strip() != "none":
        _warn("IFF with the pure integrator (--leak 0) and nonlinear elements: stops and "
              "saturation excite the integrator's drift (its pole at the origin), so the "
              f"{args.leg} can settle away from rest; --leak W (a few rad/s) removes it")
    return IFFController(args.gain, leak_rad_s=args.leak, leg=args.leg)


def _nonlinear_text(tr, elements) -> str:
    lines = []
    if "lift-off" in elements:
        lines.append("time off the ground: " + ", ".join(
            f"{k.removeprefix('road_')} {v:.4g} s" for k, v in tr.lift_off_s.items()))
    if "stops" in elements:
        hit = {k: v for k, v in tr.stop_impacts.items() if v["count"]}
        lines.append(f"stops: {len(tr.stop_impacts)}, closed: " + (", ".join(
            f"{k} x{v['count']} (peak {v['peak_force_n']:.4g} N)" for k, v in hit.items())
            or "none"))
    for name, v in getattr(tr, "leaf_friction", {}).items():
        lines.append(f"{name}: friction dissipated {v['dissipated_j']:.4g} J, locked "
                     f"{v['locked_s']:.4g} s")
    for name, v in getattr(tr, "saturation", {}).items():
        lines.append(f"{name}: at its {v['limit_n']:.4g} N limit {v['count']} times, "
                     f"{v['saturated_s']:.4g} s in all")
    return "\n".join(lines)


def _run_simulation(car, t, inputs, output, ex, elements, loads, controller=None,
                    integrator="hermite"):
    """The linear engine, or (a tyre's load asked, or nonlinear elements) the switched one;
    on the linear route a warning where a tyre's total load would go negative (its tyre
    forces from the same run)."""
    from mixervib.control.iff import closed_loop
    from mixervib.linear.time import simulate
    from mixervib.vehicles.nonlinear import (
        lift_off_warning,
        simulate_nonlinear,
        tyre_force_names,
    )

    outputs = [output] + [f for f in tyre_force_names(car) if f != output]
    if elements or output in loads:
        tr = simulate_nonlinear(car, t, inputs, outputs, speed_m_s=ex.speed_m_s,
                                elements=elements, controller=controller,
                                integrator=integrator)
    else:
        ss = car.state_space()
        tr = simulate(ss if controller is None else closed_loop(ss, controller), t, inputs,
                      outputs=outputs, speed_m_s=ex.speed_m_s, hold=ex.hold)
    warning = None if elements else lift_off_warning(car, tr)
    if warning:
        _warn(warning)
    return tr.select([output])


def cmd_warm(args):
    from mixervib.vehicles.nonlinear import warm_up

    took = warm_up()
    emit(args, {"compiled": list(took), "seconds": took},
         "nonlinear integrators ready (compiled, or loaded from numba's cache): " + ", ".join(
             f"{name} {s:.1f} s" for name, s in took.items()))


def register(add):
    from mixervib.excitation.events import DEFAULT_SPEED_KMH, SIGNALS

    add("warm", cmd_warm, "compile the nonlinear integrators' kernels now (once on this "
        "machine, about half a minute; the first --nonlinear run waits for it otherwise)",
        model=False)

    p = add("simulate", cmd_simulate, "time response to a step, bump, sine or road event",
            lazy_epilog=_signals_epilog)
    p.add_argument("--input", default="road_heave",
                   help="input name (mixervib signals lists them) [default: road_heave]")
    choice(p, "--signal", choices=SIGNALS, default="step",
           help="step, bump (half-sine), sine; road events: hump (round-top), pothole, "
                "road-step (ramped over 0.2 m)")
    number(p, "--amplitude", unit="m or N", default=0.01, lo=-1.0e6, hi=1.0e6, nonzero=True,
           help="signal amplitude in the input's unit: up to 1 m on a road, 1e6 N on a force")
    number(p, "--duration", unit="s", default=3.0, lo=0.0, hi=3600.0, lo_open=True,
           help="length of the record")
    number(p, "--dt", unit="s", default=1.0e-4, lo=1.0e-7, hi=1.0, help="time step")
    p.add_argument("--output", default="seat_disp",
                   help="output name (mixervib signals lists them) [default: seat_disp]")
    speed_option(p, help="speed a road event is met at, and the rear delay of 'road'",
                 default_text=f"{DEFAULT_SPEED_KMH:g} for road events and 'road'")
    number(p, "--bump-length", unit="m", default=None, lo=0.01, hi=100.0,
           default_text="0.5 (bump, pothole), 3.7 (hump)", help="length of the road event")
    number(p, "--omega", unit="rad/s", default=None, lo=0.0, hi=1.0e6, lo_open=True,
           default_text="the first natural frequency", help="sine frequency")
    nonlinear_options(p)
    plot_option(p, "the time history")


def nonlinear_options(p, default: str = "none"):
    """--nonlinear, and the IFF loop (--control iff, --gain, --leak, --leg) it may limit."""
    p.add_argument("--nonlinear", default=default, metavar="none|all|LIST",
                   help="nonlinear elements: none (the linear model), all, or a comma list "
                        "of lift-off, stops, dampers, friction (leaf springs), saturation "
                        "(the IFF actuator's peak force and stroke, with --control iff); "
                        f"first-order hold [default: {default}]")
    integrator_option(p)
    choice(p, "--control", choices=("none", "iff"), default="none",
           help="IFF on the actuator leg --leg (outputs actuator_force)")
    number(p, "--gain", unit="rad/s", default=20.0, lo=0.0, hi=1.0e9,
           help="IFF gain g, with --control iff")
    number(p, "--leak", unit="rad/s", default=0.0, lo=0.0, hi=1.0e6, metavar="W",
           help="IFF pseudo-integrator g/(s + W), with --control iff; 0: g/s")
    leg_option(p)
