"""The HTML report of any vehicle file: the sections that apply to a truck that is not the
paper's (the paper's reproduction is :func:`mixervib.report.write_report`'s).

The vehicle and its numbers, the static loads, the modes, the road-to-seat responses, IFF
and its root locus on every actuator leg, the LQR bound on the seat leg, robustness over
the load cases and random trucks, and the ride against speed with every axis at the seat.
Every number is computed here from the library; one self-contained ``report.html``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from mixervib._version import __version__
from mixervib.comfort.lqr import lqr_bound
from mixervib.comfort.ride import DEFAULT_GAINS
from mixervib.control.iff import IFFController
from mixervib.control.performance import iff_performance
from mixervib.control.robustness import robustness
from mixervib.control.rootlocus import root_locus
from mixervib.display import esc, figure, fmt, page, table
from mixervib.files import write_text
from mixervib.linear.frequency import frequency_response, log_grid
from mixervib.linear.modal import modes
from mixervib.lumped.equations import equations_text
from mixervib.report.ride_section import vehicle_ride_section

NAV = (("vehicle", "vehicle"), ("static", "static"), ("modes", "modes"), ("frf", "responses"),
       ("iff", "IFF"), ("lqr", "LQR bound"), ("robust", "robustness"), ("ride", "ride"))


def write_vehicle_report(car, out_dir: str | Path, *, n_robust: int = 300,
                         gain: float = DEFAULT_GAINS["iff"],
                         progress: Callable[[str], None] | None = None) -> Path:
    """Compute every section for the vehicle ``car``, then write ``out_dir/report.html``
    atomically; returns its path. ``gain``: IFF's g (rad/s) on every leg."""
    say = progress or (lambda _m: None)
    steps = [("the vehicle and its numbers", lambda: vehicle_section(car)),
             ("static loads", lambda: static_section(car)),
             ("modes", lambda: modes_section(car)),
             ("road-to-seat responses", lambda: frf_section(car)),
             ("IFF and root locus on every leg", lambda: iff_legs_section(car, gain)),
             ("LQR bound", lambda: lqr_section(car, gain)),
             (f"robustness ({n_robust} trucks)", lambda: robustness_section(
                 car, gain, n_robust, say)),
             ("ride against speed", lambda: vehicle_ride_section(car, gain))]
    parts = []
    for k, (what, make) in enumerate(steps, start=1):
        say(f"[{k}/{len(steps) + 1}] {what}")
        parts.append(make())
    say(f"[{len(steps) + 1}/{len(steps) + 1}] writing")
    nav = "".join(f'<a href="#{a}">{esc(t)}</a>' for a, t in NAV)
    body = (f"<h1>{esc(car.name)}: ride, modes and active seat control</h1>"
            f'<p class="note">mixervib {esc(__version__)}; {esc(car.spec.description)}. '
            f"Load case <code>{esc(car.load_case)}</code>. Units SI, angular frequencies in "
            f"rad/s.</p><nav>{nav}</nav>" + "".join(parts))
    out = Path(out_dir) / "report.html"
    write_text(out, page(f"mixervib report: {car.name}", body))
    return out


def vehicle_section(car) -> str:
    """1. What the vehicle is: parts, DOFs, inputs, legs, every number, the equations."""
    spec = car.spec
    rows = [[f"<code>{esc(n)}</code>", f'<span class="num">{fmt(v, 6)}</span>',
             esc(spec.info[n].unit), esc(spec.info[n].description),
             esc(spec.sources.get(n, ""))] for n, v in spec.values.items()]
    return ('<h2 id="vehicle">1. The vehicle</h2>'
            f"<pre>{esc(car.summary())}</pre>"
            + "".join(f'<p class="note">{esc(n)}</p>' for n in spec.notes)
            + "<h3>Its numbers (SI; dotted names for --set and study files)</h3>"
            + table(["name", "value", "unit", "meaning", "source"], rows)
            + "<h3>Equations of motion</h3><pre>"
            + esc(equations_text(car.symbolic_model())) + "</pre>")


def static_section(car) -> str:
    """2. The static loads: each tyre and axle, each spring's deflection."""
    st = car.static()
    d = st.to_dict()
    tyres = [[esc(t["name"]), fmt(t["load_n"], 6), fmt(t["load_kg"], 5)] for t in d["tyres"]]
    axles = [[esc(a["part"]), fmt(a["load_n"], 6), fmt(a["load_kg"], 5)] for a in d["axles"]]
    springs = [[esc(s["name"]), fmt(1e3 * s["deflection_m"], 4), fmt(s["load_n"], 6)]
               for s in d["springs"]]
    return ('<h2 id="static">2. At rest</h2>'
            f"<p>{esc(st.headline())}; the tyre loads sum to "
            f"{d['tyre_load_sum_n']:.6g} N against a weight of {d['total_weight_n']:.6g} N "
            "(a force and moment balance of the springs' preloads, found from the "
            "equilibrium).</p>"
            + table(["axle", "load (N)", "load (kg)"], axles)
            + table(["tyre", "load (N)", "load (kg)"], tyres)
            + table(["spring", "static deflection (mm)", "preload (N)"], springs)
            + figure(st.plot(), "Static tyre loads.", "static tyre loads"))


def modes_section(car) -> str:
    """3. The undamped modes and their shapes."""
    mr = modes(car)
    rows = []
    for k in range(len(mr)):
        top = ", ".join(f"{mr.dofs[i]} {mr.energy[i, k]:.0%}"
                        for i in np.argsort(mr.energy[:, k])[::-1][:3]
                        if mr.energy[i, k] >= 0.01)
        rows.append([str(k + 1), fmt(mr.omega_rad_s[k], 5), fmt(mr.f_hz[k], 4),
                     fmt(mr.zeta[k], 3), esc(mr.dominant_dofs[k]), esc(top)])
    return ('<h2 id="modes">3. Modes</h2>'
            + table(["mode", "omega (rad/s)", "f (Hz)", "zeta", "dominant DOF",
                     "kinetic-energy fractions"], rows)
            + figure(mr.plot(), "Undamped mode shapes (side view; grey: rest).",
                     "mode shapes"))


def frf_section(car) -> str:
    """4. Road (every tyre in phase) to the seat and the floor under it."""
    outs = [o for o in ("seat_acc", "seat_mount_acc", "seat_acc_x")
            if o in car.model.outputs]
    fr = frequency_response(car.state_space(), "road_heave", outs, log_grid(1.0, 1e3, 1500))
    return ('<h2 id="frf">4. Road to seat</h2>'
            + figure(fr.plot(), "Every tyre in phase (road_heave) to the driver's "
                     "acceleration and the floor's under the seat.", "frequency responses"))


def iff_legs_section(car, gain: float) -> str:
    """5. IFF at ``gain`` on each actuator leg, with its root locus."""
    ss = car.state_space()
    parts = ['<h2 id="iff">5. IFF on every actuator leg</h2>'
             f"<p>Integral force feedback F_a = -(g/s) F on each leg the file names, "
             f"g = {gain:g} rad/s, total leg force; the peak reduction is over the window "
             "of the mode the leg moves most.</p>"]
    rows = []
    for leg in car.legs:
        perf = iff_performance(car, IFFController(gain, leg=leg))
        rows.append([f"<code>{esc(leg)}</code>",
                     esc(f"mode {perf.window_mode or perf.seat_mode} ({perf.window_dof})"),
                     fmt(perf.peak_reduction_db, 3), fmt(perf.settling_time_passive_s, 3),
                     fmt(perf.settling_time_active_s, 3), fmt(perf.max_actuator_force_n, 4),
                     fmt(1e3 * perf.max_stroke_m, 3)])
        rl = root_locus(ss, leg=leg, n=200)
        parts.append(figure(perf.plot(), f"IFF on the {leg} leg: transmissibility and the "
                            "bump response.", f"IFF {leg}")
                     + figure(rl.plot(), f"Root locus, {leg} leg.", f"root locus {leg}"))
    parts.insert(1, table(["leg", "window mode", "peak reduction (dB)", "settling passive (s)",
                           "settling IFF (s)", "peak actuator force (N)",
                           "stroke (mm)"], rows))
    return "".join(parts)


def lqr_section(car, gain: float) -> str:
    """6. How far IFF is from the best any controller on the seat leg can do."""
    b = lqr_bound(car, leg="seat", road_class="C", speed_kmh=60.0, gain=gain)
    return ('<h2 id="lqr">6. The LQR bound (seat leg, class C, 60 km/h)</h2>'
            f"<pre>{esc(b.summary())}</pre>"
            + figure(b.plot(), "IFF against the LQR (H2) leg with IFF's stroke.", "LQR bound"))


def robustness_section(car, gain: float, n: int, say) -> str:
    """7. IFF on the seat over the load cases and random trucks."""
    rob = robustness(car, IFFController(gain), n=n, spread=0.3, seed=0,
                     progress=lambda k, m: say(f"      {k}/{m} trucks"))
    mc = rob.to_dict()["monte_carlo"]
    return ('<h2 id="robust">7. Robustness</h2>'
            f"<pre>{esc(rob.summary())}</pre>"
            f"<p>{mc['n']} trucks, every mass, inertia, stiffness and damping multiplied by "
            f"an independent U(0.7, 1.3) factor: <b>{100 * mc['fraction_stable']:.1f} % "
            "stable</b>.</p>"
            + figure(rob.plot(), "Spread over the random trucks.", "robustness"))
