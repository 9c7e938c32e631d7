"""The report's sections, one function each: each computes what it shows and returns its
HTML (and what the later sections need)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mixervib.control.iff import IFFController, closed_loop
from mixervib.control.performance import (
    bump_response,
    iff_performance,
    passive_optimum,
    peak_in_window,
    skyhook_closed_loop,
    stability,
    stable_gains,
    transmissibility_at,
)
from mixervib.control.robustness import robustness
from mixervib.control.rootlocus import root_locus
from mixervib.display import esc, figure, fmt, table
from mixervib.linear.frequency import log_grid
from mixervib.linear.modal import modes
from mixervib.lumped.equations import equations_text
from mixervib.paper import paper_fig5
from mixervib.paper.targets import PAPER_GAIN, PAPER_MODES_RAD_S
from mixervib.params.schema import SPECS
from mixervib.plotting.sketch import halfcar_sketch
from mixervib.vehicles.halfcar import HalfCar

STABILITY_GRID = np.geomspace(1e-3, 1e5, 1500)
"""Gains (rad/s) on which the total-force loop's stability is checked for the report."""


def provenance(name: str, preset: str) -> str:
    """Where a parameter's value comes from, for the parameter table."""
    geometry = {"m_F", "m_R", "m_M", "m_P", "m_V", "J", "L_F", "L_R", "L_PM", "L_D", "m_C",
                "L_C", "r_C"}
    if name in ("L_P", "L_M"):
        return "defaults to L_PM (the paper's single position)"
    if name in ("c_WF", "c_WR"):
        return "not in the paper: 0"
    if preset not in ("paper", "typical"):
        return "parameter file"
    if name in geometry:
        return "one plausible truck with a full drum (docs/presets.md)"
    if preset == "typical":
        return "vehicle-dynamics literature ranges (docs/presets.md)"
    if name.startswith("k_"):
        return "least squares on the paper's three modes (paper/calibrate.py)"
    if name == "c_P":
        return "least-squares compromise on the paper's Fig. 7 figures (paper/calibrate.py)"
    return "5 % damping of the body and engine modes (paper/calibrate.py)"


def pct(model, paper) -> str:
    if model is None or paper in (None, 0):
        return "—"
    d = 100 * (model / paper - 1)
    d = 0.0 if abs(d) < 0.05 else d  # no "-0.0 %"
    cls = "ok" if abs(d) <= 2 else "dev"
    return f'<span class="{cls}">{d:+.1f} %</span>'


def nearest_peak(peaks, target):
    return min(peaks, key=lambda p: abs(np.log(p["omega_rad_s"] / target)))["omega_rad_s"]


def is_stable(system) -> bool:
    return stability(system.A, system.B)["stable"]


def _passive_sensor_limit(ss) -> float:
    """Largest |g| < 0 for which the paper's eq. 9 loop (negative gain) is still stable."""
    def stable(g):
        return is_stable(closed_loop(ss, IFFController(g, "passive")))

    lo, hi = 0.0, -1.0
    while stable(hi) and hi > -1e7:
        lo, hi = hi, hi * 2
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return -lo


def model_section(car, preset: str):
    """1. The model: its components, parameters and equations."""

    p = car.params
    values = p.to_dict(resolved=True)
    rows = [[f"<code>{s.name}</code>", f'<span class="num">{fmt(values[s.name], 6)}</span>',
             esc(s.unit), esc(s.description), esc(provenance(s.name, preset))] for s in SPECS]
    html = (
        '<h2 id="model">1. The model</h2>'
        "<p>Six DOFs (front axle, rear axle, engine, seat with driver, body bounce, body "
        "pitch) built from components and stamped into M, C, K by one function, so the "
        "matrices are symmetric by construction. The equations below are printed from the "
        "same components; docs/equations.md lists each correction against the paper's "
        "equations 1-6.</p>"
        + figure(halfcar_sketch(p), "The components of the half-car.", "half-car sketch")
        + "<h3>Parameters (SI)</h3>"
        + table(["name", "value", "unit", "meaning", "where the value comes from"], rows)
        + "<h3>Equations of motion (corrected)</h3><pre>"
        + esc(equations_text(car.symbolic_model())) + "</pre>")
    return html


def fig5_section(car):
    """2. The paper's Fig. 5; returns the grid, the Fig. 5 result and the modes."""
    w = log_grid(1.0, 1.0e4, 2000)
    f5 = paper_fig5(car, w)
    mr = modes(car)
    html = (
        '<h2 id="fig5">2. Paper Fig. 5: frequency responses</h2>'
        + figure(f5.plot(), "Left: chassis (at the seat mount) to seat, and ground (both tyres "
                 "in phase) to seat. Right: ground to chassis. Dotted: the paper's peaks.",
                 "paper figure 5")
        + table(["FRF", "peaks in the model (rad/s)"], [
            [esc(k.replace("_", " ")), ", ".join(f"{q['omega_rad_s']:.1f}" for q in f5.peaks(k))]
            for k in ("chassis_to_seat", "ground_to_seat", "ground_to_chassis")])
        + '<p class="note">The chassis-to-seat transmissibility is that of a 1-DOF seat on a '
        "moving base whatever drives the chassis: one peak, at the seat mode. The paper's "
        "three-peaked FRF is therefore a response to the ground, not to the chassis. With "
        "both tyres in phase the body pitch (389 rad/s) is hardly excited; on a real road "
        "the rear tyre's delay (wheelbase / speed) excites it and adds a comb of peaks and "
        "notches whose spacing depends on the speed.</p>")
    return html, w, f5, mr


def modes_section(mr):
    """3. The modes, matched to the paper's."""
    mode_rows = []
    match = {mr.find(d) + 1: (d, wp) for d, wp in PAPER_MODES_RAD_S.items()}
    for k in range(len(mr)):
        top = ", ".join(f"{mr.dofs[i]} {mr.energy[i, k]:.0%}"
                        for i in np.argsort(mr.energy[:, k])[::-1][:3] if mr.energy[i, k] >= 0.01)
        paper_mode = (f"{match[k + 1][1]:g} rad/s (paper)" if k + 1 in match else "—")
        mode_rows.append([str(k + 1), fmt(mr.omega_rad_s[k], 5), fmt(mr.f_hz[k], 4),
                          fmt(mr.zeta[k], 3), esc(mr.dominant_dofs[k]), esc(top), paper_mode])
    html = (
        '<h2 id="modes">3. Modes</h2>'
        + table(["mode", "omega (rad/s)", "f (Hz)", "zeta", "dominant DOF",
                 "kinetic-energy fractions", "matches"], mode_rows)
        + figure(mr.plot(), "Undamped mode shapes; grey: rest positions.", "mode shapes"))
    return html


def root_locus_section(car, ss):
    """4. The paper's Fig. 6: the root locus, and stability over the gains."""
    p = car.params
    rl = root_locus(ss, sensor="total", n=400)
    md_rows = [[str(r["mode"]), fmt(r["omega_rad_s"], 5), fmt(r["zeta_open"], 3),
                fmt(r["zeta_max"], 4), fmt(r["gain"], 4), fmt(r["zero_rad_s"], 6),
                fmt(r["zeta_formula"], 4), fmt(r["gain_formula"], 4), esc(r["formula_note"])]
               for r in rl.max_damping]
    stable_all = bool(stable_gains(ss, STABILITY_GRID).all())
    passive_limit = _passive_sensor_limit(ss)
    passive_pos = [is_stable(closed_loop(ss, IFFController(g, "passive")))
                   for g in (0.1, 1.0, PAPER_GAIN, 1e3)]
    html = (
        '<h2 id="fig6">4. Paper Fig. 6: root locus</h2>'
        + figure(rl.plot(), "Closed-loop poles of F_a = -(g/s) F, total leg force, g from 0 "
                 f"to {rl.gains[-1]:.3g} rad/s; x open-loop poles, o zeros, square the "
                 "integrator's pole at the origin, star g = 20.", "root locus")
        + table(["mode", "omega (rad/s)", "zeta at g = 0", "zeta max", "at g (rad/s)",
                 "zero (rad/s)", "Preumont zeta max", "Preumont g", "note"], md_rows)
        + "<p class=\"note\">Preumont's formula uses the undamped structure's poles w_i "
        "and zeros z_i (the truck with the seat leg removed). For modes 2 to 6 they lie within "
        "0.03 % (body bounce) to a few parts per million of each other: IFF can add at most "
        "about 1e-4 to their damping ratio, and for the engine and axle modes less than what "
        "double-precision eigenvalues of this stiff model resolve (about 1e-6). The damped "
        "model's own damping of those modes (5 % and more) is what the table's 'zeta max' "
        "shows: IFF leaves them as they are.</p>"
        + f"<p>Total-force sensor: every closed-loop pole is in the left half-plane for "
        f"all {STABILITY_GRID.size} gains from {STABILITY_GRID[0]:g} to {STABILITY_GRID[-1]:g} "
        f"rad/s: <b>{'stable' if stable_all else 'NOT stable'}</b> (the integrator's pole "
        "at the origin is uncontrollable from every input: it is the integrator's drift, "
        "not a vibration; a pseudo-integrator g/(s + w_i) moves it to -w_i).</p>"
        "<p>Passive sensor (the paper's eq. 9 taken literally, spring and damper force only): "
        f"unstable for every positive gain tried (0.1, 1, 20, 1000 rad/s: stable "
        f"{sum(passive_pos)} of 4); with a negative gain stable only while |g| &lt; "
        f"{passive_limit:.4g} rad/s (a seat on a rigid base: c k / (m k - c^2) = "
        f"{p.c_P * p.k_P / (p.m_P * p.k_P - p.c_P**2):.4g} rad/s, about 2 zeta w of the "
        "seat mode). On a rigid base the loop is m s^3 + c s^2 + (k - g c) s - g k: the "
        "constant term -g k is negative for g &gt; 0, so Routh-Hurwitz fails.</p>")
    return html, rl, stable_all


def iff_section(car):
    """5. The paper's Fig. 7: IFF at the paper's gain."""
    perf = iff_performance(car, IFFController(PAPER_GAIN))
    shifts = perf.mode_shifts
    other = shifts[1:]
    max_dw = max(abs(s["omega_change_percent"]) for s in other) if other else 0.0
    max_dz = max(abs(s["zeta_closed"] - s["zeta_open"]) for s in other) if other else 0.0
    html = (
        '<h2 id="fig7">5. Paper Fig. 7: IFF at g = 20</h2>'
        + figure(perf.plot(), "Ground-to-seat transmissibility, passive and with IFF at g = 20, "
                 "and the seat after the reference bump (0.05 m half-sine, 0.5 m long, "
                 "10 m/s, rear tyre 0.45 s later).", "paper figure 7")
        + table(["mode", "omega open (rad/s)", "omega closed", "zeta open", "zeta closed"],
                [[str(s["mode"]), fmt(s["omega_open_rad_s"], 6), fmt(s["omega_closed_rad_s"], 6),
                  fmt(s["zeta_open"], 4), fmt(s["zeta_closed"], 4)] for s in shifts])
        + f"<p>Actuator demand for the reference bump: {perf.max_actuator_force_n:.4g} N peak "
        f"force, {1e3 * perf.max_stroke_m:.3g} mm seat stroke, against "
        f"{esc(perf.actuator.name)}: {perf.actuator.peak_force_n:g} N peak, "
        f"{perf.actuator.continuous_force_n:g} N continuous, +-{1e3 * perf.actuator.stroke_m:g} "
        f"mm. The force limit is reached for bumps above {1e3 * perf.force_limit_bump_m:.3g} mm "
        f"and the stroke limit above {1e3 * perf.stroke_limit_bump_m:.3g} mm: on the paper's "
        "stiff truck a road bump reaches the seat almost undiminished.</p>")
    return html, perf, max_dw, max_dz


def comparison_section(car, ss, perf):
    """6. IFF against the passive optimum and skyhook."""
    p = car.params
    opt = passive_optimum(car)
    car_opt = HalfCar(replace(p, c_P=opt["c_P_opt"]))
    w1 = perf.seat_mode_rad_s
    freqs = [3 * w1, 10 * w1]
    cl = closed_loop(ss, IFFController(PAPER_GAIN))
    sky_eq = skyhook_closed_loop(ss, PAPER_GAIN * p.m_P)
    sky_crit = skyhook_closed_loop(ss, 2 * p.m_P * w1)
    lo, hi = perf.window_rad_s
    base_peak = perf.peak_passive

    def row(label, system, note):
        pk = peak_in_window(system, lo, hi)[0]
        outs = ["seat_disp"] + (["actuator_force"] if "actuator_force" in system.outputs else [])
        t = bump_response(system, outs)
        act = float(np.max(np.abs(t["actuator_force"]))) if len(outs) > 1 else 0.0
        return ([esc(label), fmt(20 * np.log10(base_peak / pk), 3)]
                + [fmt(x, 3) for x in transmissibility_at(system, freqs)]
                + [fmt(t.settling_time("seat_disp", reference="peak"), 3), fmt(act, 4),
                   esc(note)])

    comp_rows = [
        row("passive seat (preset)", ss, f"c_P = {p.c_P:.4g} N s/m"),
        row(f"IFF, g = {PAPER_GAIN:g} rad/s", cl, "total leg force, pure integrator"),
        row("passive optimum", car_opt.state_space(),
            f"c_P = {opt['c_P_opt']:.4g} N s/m (zeta {opt['zeta_seat']:.2f})"),
        row(f"skyhook, c = g m_P = {PAPER_GAIN * p.m_P:g} N s/m", sky_eq,
            "identical to IFF: F = m_P x_P'', so -(g/s) F = -g m_P x_P'"),
        row(f"skyhook, c = 2 m_P w_1 = {2 * p.m_P * w1:.4g} N s/m", sky_crit,
            "critical damping of the seat on a rigid base"),
    ]
    html = (
        '<h2 id="compare">6. IFF against the passive optimum and skyhook</h2>'
        + table(["seat", "peak reduction (dB)", f"|T| at 3 w_1 = {freqs[0]:.0f} rad/s",
                 f"|T| at 10 w_1 = {freqs[1]:.0f} rad/s", "bump settling (s)",
                 "peak actuator force (N)", "note"], comp_rows)
        + '<p class="note">A passive damper strong enough to match the peak cuts the seat\'s '
        "isolation above resonance (larger |T| at 3 and 10 w_1); skyhook and IFF damp the "
        "resonance without stiffening the seat's high-frequency path.</p>")
    return html


def robustness_section(car, n_robust: int, say):
    """7. IFF over the load cases and random trucks."""
    rob = robustness(car, IFFController(PAPER_GAIN), n=n_robust, spread=0.3, seed=0,
                     progress=lambda k, n: say(f"      {k}/{n} trucks"))
    rd = rob.to_dict()
    mc = rd["monte_carlo"]
    html = (
        '<h2 id="robust">7. Robustness</h2>'
        + table(["load case", "concrete (kg)", "stable", "mode 1 (rad/s)",
                 "zeta mode 1 (IFF)", "peak reduction (dB)", "settling passive (s)",
                 "settling IFF (s)"],
                [[esc(c["load_case"]), fmt(c["concrete_kg"], 6), fmt(c["stable"]),
                  fmt(c["mode1_rad_s"], 5), fmt(c["zeta_mode1"], 3),
                  fmt(c["peak_reduction_db"], 3), fmt(c["settling_time_passive_s"], 3),
                  fmt(c["settling_time_active_s"], 3)] for c in rd["load_cases"]])
        + f"<p>Monte Carlo: {mc['n']} trucks, every mass, inertia, stiffness and damping "
        f"multiplied by an independent U(0.7, 1.3) factor (seed {mc['seed']}): "
        f"<b>{100 * mc['fraction_stable']:.1f} % stable</b>.</p>"
        + table(["quantity", "min", "5 %", "median", "95 %", "max"],
                [[esc(name)] + [fmt(mc[key][q], 3) for q in ("min", "p05", "median", "p95",
                                                             "max")]
                 for name, key in (("closed-loop zeta of mode 1", "zeta_mode1"),
                                   ("peak reduction (dB)", "peak_reduction_db"))])
        + figure(rob.plot(), "Spread over the random trucks.", "robustness histograms"))
    return html, mc
