"""The ``mixervib`` command line: a thin layer over the library.

Every command takes ``--preset``, ``--params``, ``--json`` and, where a plot fits,
``--plot FILE.png|.svg``. A user's mistake prints one line on stderr and exits with
status 2, before any work is done and before any file is written.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from mixervib.cli.comfort import cmd_ride, cmd_road, cmd_weighting
from mixervib.cli.common import UsageError, _Parser  # noqa: F401
from mixervib.cli.control import cmd_demo, cmd_iff, cmd_report, cmd_rootlocus
from mixervib.cli.fem import cmd_fem_compare, cmd_fem_mesh, cmd_fem_modes, cmd_fem_static
from mixervib.cli.model import (
    cmd_equations,
    cmd_fig5,
    cmd_frf,
    cmd_matrices,
    cmd_modes,
    cmd_params,
    cmd_simulate,
    cmd_statespace,
    cmd_verify,
)
from mixervib.cli.study import add_study_commands
from mixervib.errors import MixervibError


def build_parser() -> argparse.ArgumentParser:
    common = _Parser(add_help=False)
    common.add_argument("--preset", default=None,
                        help="built-in parameter set (paper, typical); default paper")
    common.add_argument("--params", default=None, metavar="FILE",
                        help="TOML parameters: complete alone, overrides with --preset")
    common.add_argument("--concrete-kg", type=float, default=None, metavar="KG",
                        help="concrete in the drum, kg: m_V, J and G follow (0 = empty)")
    common.add_argument("--json", action="store_true", help="print one JSON object")

    ap = _Parser(prog="mixervib", description="Ride vibration of the truck concrete mixer.")
    ap.add_argument("--version", action="version", version="mixervib 0.1.0")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def add(name, func, help_text, plot=False):
        p = sub.add_parser(name, parents=[common], help=help_text, description=help_text)
        p.set_defaults(func=func)
        if plot:
            p.add_argument("--plot", default=None, metavar="FILE",
                           help="write a plot (.png or .svg)")
        return p

    p = add("params", cmd_params, "show the parameters (SI), or write them as TOML")
    p.add_argument("--toml", action="store_true", help="a complete, commented TOML file")
    p.add_argument("-o", "--output", default=None, metavar="FILE",
                   help="with --toml: write to FILE instead of stdout")
    add("matrices", cmd_matrices, "mass, damping and stiffness matrices in DOF order")
    p = add("statespace", cmd_statespace, "state-space matrices with named signals")
    p.add_argument("--mat", default=None, metavar="FILE", help="also write a MATLAB .mat file")
    add("modes", cmd_modes, "undamped and damped modes", plot=True)

    def grid(p, w_min=1.0, w_max=1.0e4, n=1000):
        p.add_argument("--w-min", type=float, default=w_min, help="lowest rad/s")
        p.add_argument("--w-max", type=float, default=w_max, help="highest rad/s")
        p.add_argument("--n", type=int, default=n, help="number of log-spaced frequencies")

    p = add("frf", cmd_frf, "frequency response between a named input and output", plot=True)
    p.add_argument("--input", default="road_heave", help="input name (default road_heave)")
    p.add_argument("--output", default="seat_disp", help="output name (default seat_disp)")
    p.add_argument("--speed", type=float, default=None, help="m/s, for the input 'road'")
    grid(p)
    p = add("fig5", cmd_fig5, "the paper's Fig. 5: chassis-to-seat and ground-to-chassis FRFs",
            plot=True)
    grid(p, 10.0, 1.0e4, 2000)

    p = add("simulate", cmd_simulate, "time response to a step, bump or sine", plot=True)
    p.add_argument("--input", default="road_heave", help="input name (default road_heave)")
    p.add_argument("--signal", choices=("step", "bump", "sine", "hump", "pothole", "road-step"),
                   default="step",
                   help="step, bump (half-sine), sine; road events: hump (round-top, 3.7 m), "
                        "pothole, road-step (ramped over 0.2 m)")
    p.add_argument("--amplitude", type=float, default=0.01,
                   help="signal amplitude in the input's unit (m or N); default 0.01")
    p.add_argument("--duration", type=float, default=3.0, help="s (default 3)")
    p.add_argument("--dt", type=float, default=1.0e-4, help="time step, s (default 1e-4)")
    p.add_argument("--output", default="seat_disp", help="output name (default seat_disp)")
    p.add_argument("--speed", type=float, default=None,
                   help="m/s: bump passing speed and rear delay of 'road' (default 10)")
    p.add_argument("--bump-length", type=float, default=0.5, help="m (default 0.5)")
    p.add_argument("--omega", type=float, default=None,
                   help="sine frequency, rad/s (default: the first natural frequency)")

    p = add("equations", cmd_equations, "the equations of motion the model uses")
    p.add_argument("--latex", action="store_true", help="LaTeX instead of plain text")
    def control_options(p):
        p.add_argument("--sensor", choices=("total", "passive"), default="total",
                       help="force fed back: the whole leg (default) or spring and damper")
        p.add_argument("--leak", type=float, default=0.0, metavar="W",
                       help="pseudo-integrator g/(s + W), rad/s (default 0: g/s)")

    p = add("iff", cmd_iff, "Integral Force Feedback of the seat at one gain", plot=True)
    p.add_argument("--gain", type=float, default=20.0, help="g in rad/s (default 20, the paper's)")
    control_options(p)
    p.add_argument("--actuator-peak-force", type=float, default=1000.0, metavar="N",
                   help="actuator peak force rating, N (default 1000, an assumption)")
    p.add_argument("--actuator-stroke", type=float, default=0.015, metavar="M",
                   help="actuator stroke (+-), m (default 0.015, an assumption)")
    p = add("rootlocus", cmd_rootlocus, "root locus of the IFF loop (paper Fig. 6)", plot=True)
    p.add_argument("--gain-max", type=float, default=None, help="largest gain, rad/s")
    p.add_argument("--n", type=int, default=300, help="number of gains (default 300)")
    control_options(p)
    p = add("report", cmd_report, "the self-contained HTML report reproducing the paper")
    p.add_argument("-o", "--output", default="out", metavar="DIR", help="output folder")
    p.add_argument("--n-robust", type=int, default=1000, metavar="N",
                   help="Monte Carlo trucks for robustness (default 1000)")
    p.add_argument("--fem-base-size", type=float, default=0.14, metavar="M",
                   help="coarsest mesh size of the FE convergence study, m (default 0.14)")
    p = sub.add_parser("fem", help="finite element model of the mixer (needs the fem extra)",
                       description="finite element model of the mixer")
    fem_sub = p.add_subparsers(dest="fem_command", required=True, parser_class=_Parser)

    def fem_add(name, func, help_text):
        q = fem_sub.add_parser(name, parents=[common], help=help_text, description=help_text)
        q.set_defaults(func=func)
        q.add_argument("--refine", type=int, default=0, metavar="K",
                       help="divide the mesh size by sqrt(2) K times (default 0: about "
                       "10,000 nodes, 38,000 tetrahedra)")
        q.add_argument("--order", type=int, default=1, help="element order, 1 or 2")
        if name != "mesh":
            q.add_argument("--mesh", default=None, metavar="FILE",
                           help="use a mesh written by 'fem mesh' (.vtu or .msh)")
        return q

    q = fem_add("mesh", cmd_fem_mesh, "mesh the truck and write it (.msh or .vtu)")
    q.add_argument("-o", "--output", required=True, metavar="FILE")
    q = fem_add("static", cmd_fem_static, "gravity and concrete: von Mises stress, safety factor")
    q.add_argument("--plot", default=None, metavar="FILE", help="stress on the deformed shape")
    q.add_argument("--vtu", default=None, metavar="FILE",
                   help="write displacement and von Mises fields for ParaView (.vtu)")
    q = fem_add("modes", cmd_fem_modes, "the lowest modes of the FE truck")
    q.add_argument("--plot", default=None, metavar="FILE", help="side views of the modes")
    q.add_argument("--n", type=int, default=10, help="number of modes (default 10)")
    q = fem_add("compare", cmd_fem_compare,
                "FE modes against the half-car's (MAC), and the half-car identified from FE")
    q.add_argument("--n", type=int, default=16, help="FE modes to compute (default 16)")
    p = sub.add_parser("road", parents=[common], help="an ISO 8608 random road profile",
                       description="an ISO 8608 random road profile (sum of sinusoids)")
    p.set_defaults(func=cmd_road)
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class A to H")
    p.add_argument("--length", type=float, default=1000.0, help="m (default 1000)")
    p.add_argument("--dx", type=float, default=0.05, help="spatial step, m (default 0.05)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--waviness", type=float, default=2.0, help="w of ISO 8608 (default 2)")
    p.add_argument("--csv", default=None, metavar="FILE", help="also write x_m,z_m to FILE")
    p = sub.add_parser("weighting", parents=[common], help="an ISO 2631-1 frequency weighting",
                       description="an ISO 2631-1 frequency weighting at the one-third-octave "
                                   "centres, 0.1 to 400 Hz")
    p.set_defaults(func=cmd_weighting)
    p.add_argument("name", help="Wk, Wd, Wc, We, Wj or Wf")
    p = add("ride", cmd_ride, "ride comfort on an ISO 8608 road (ISO 2631-1, 2002/44/EC)",
            plot=True)
    p.add_argument("--road", default="C", help="ISO 8608 class A to H (default C)")
    p.add_argument("--speed", type=float, default=60.0, help="km/h (default 60)")
    p.add_argument("--duration", type=float, default=60.0, help="s (default 60)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--engine-rpm", type=float, default=None, help="add the engine at this speed")
    p.add_argument("--drum-rpm", type=float, default=None, help="add the drum at this speed")
    p.add_argument("--control", choices=("none", "iff", "skyhook"), default="none")
    p.add_argument("--gain", type=float, default=None,
                   help="IFF g in rad/s (default 20) or skyhook c in N s/m (default 2000)")
    p.add_argument("--method", choices=("spectral", "time"), default="spectral")
    p.add_argument("--exposure-h", type=float, default=8.0, help="hours a day (default 8)")
    p.add_argument("--gd-n0", type=float, default=None, metavar="M3",
                   help="road level G_d(n0), m^3, instead of the class's")
    p.add_argument("--road-csv", default=None, metavar="FILE",
                   help="a measured profile (distance m, height m); time route")
    p.add_argument("--speed-end", type=float, default=None, metavar="KMH",
                   help="the speed changes linearly to this over the run; time route")
    p.add_argument("--engine-orders", default=None, metavar="K:N,...",
                   help="engine orders and their force at 1,000 rpm, N (default: the 2nd "
                        "order of an inline four)")
    p.add_argument("--drum-mass", type=float, default=13500.0, help="unbalanced mass, kg")
    p.add_argument("--drum-eccentricity", type=float, default=0.03, help="m (default 0.03)")
    p.add_argument("--drum-blades", type=int, default=2, help="blade passes per turn")
    p.add_argument("--drum-blade-fraction", type=float, default=0.0,
                   help="blade harmonic as a fraction of the unbalance force (default 0)")
    add("verify", cmd_verify, "the verification table: results against independent references")
    p = add("demo", cmd_demo, "the main job: modes, FRFs, step response, into a folder")
    p.add_argument("--out", default="out", help="output folder (default out)")
    p.add_argument("--n-robust", type=int, default=1000, metavar="N",
                   help="Monte Carlo trucks in the report's robustness section")
    p.add_argument("--no-report", action="store_true", help="skip the HTML report")
    p.add_argument("--fem-base-size", type=float, default=0.14, metavar="M",
                   help="coarsest mesh size of the report's FE convergence study, m")
    add_study_commands(sub)
    return ap

def _showwarning(message, category, filename, lineno, file=None, line=None):
    print(f"mixervib: warning: {message}", file=sys.stderr)

def main(argv=None) -> int:
    warnings.showwarning = _showwarning
    try:
        args = build_parser().parse_args(argv)
        code = args.func(args)  # a command returns an exit status only when not 0
    except MixervibError as exc:
        print(f"mixervib: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except KeyboardInterrupt:  # Ctrl-C: files are written atomically, nothing to clean
        print("\nmixervib: interrupted", file=sys.stderr)
        return 130
    return code or 0


if __name__ == "__main__":
    raise SystemExit(main())
