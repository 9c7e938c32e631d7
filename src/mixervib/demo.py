"""The main job of ``make demo``: the paper preset's model as numbers, JSON and plots (or
any vehicle file's: its description, modes, responses and its report)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from mixervib.control.performance import REFERENCE_BUMP
from mixervib.files import save_figure, write_text
from mixervib.linear import signals
from mixervib.linear.frequency import frequency_response, log_grid
from mixervib.linear.modal import modes
from mixervib.linear.time import simulate, time_grid
from mixervib.lumped.equations import equations_text
from mixervib.paper import paper_fig5
from mixervib.paper.targets import PAPER_MODES_RAD_S
from mixervib.params.io import to_toml
from mixervib.plotting import pyplot
from mixervib.report import write_report
from mixervib.report.vehicle_report import write_vehicle_report
from mixervib.vehicles.writer import to_toml as vehicle_toml


def run_demo(car, out: Path, preset: str = "paper",
             progress: Callable[[str], None] | None = None, n_robust: int = 1000,
             report: bool = True, fem_base_size_m: float = 0.14) -> list[Path]:
    """Write the modes table, FRF, Fig. 5, step and bump responses of ``car`` into ``out``,
    then the HTML report (``report.html``) unless ``report`` is False.

    Returns the paths written, in order.
    """
    say = progress or (lambda _msg: None)
    files = _Files(Path(out))
    steps = 6
    halfcar = hasattr(car, "params")  # a vehicle file has no half-car parameter set
    say(f"[1/{steps}] parameters and equations")
    if halfcar:
        files.text("params.toml", to_toml(car.params, preset, "parameters used by the demo"))
    else:
        files.text("vehicle.toml", vehicle_toml(car.spec, "the vehicle used by the demo"))
    files.text("equations.txt", equations_text(car.symbolic_model()))
    say(f"[2/{steps}] modes")
    mr = modes(car)
    files.text("modes.txt", mr.table() + "\n")
    files.text("modes.json", json.dumps(mr.to_dict(), indent=2))
    files.figure("mode_shapes", mr.plot())
    say(f"[3/{steps}] seat frequency response")
    w = log_grid(1.0, 1.0e4, 2000)
    fr = frequency_response(car, "road_heave", "seat_disp", w)
    files.figure("seat_frf", fr.plot(mark_peaks=True, title="ground (both tyres) to seat"),
                 svg=True)
    say(f"[4/{steps}] the paper's Fig. 5" + ("" if halfcar else ": not for this vehicle"))
    f5 = paper_fig5(car, w) if halfcar else None
    if f5 is not None:
        files.figure("fig5", f5.plot())
    say(f"[5/{steps}] step and bump responses")
    step_resp, bump_resp = _responses(car, files)
    say(f"[6/{steps}] summary")
    files.text("summary.json", json.dumps(_summary(car, preset, mr, fr, f5, step_resp,
                                                   bump_resp), indent=2))
    if report:
        say("the HTML report:")
        files.written.append(
            write_report(car, out, preset=preset, n_robust=n_robust,
                         progress=lambda m: say("  " + m), fem_base_size_m=fem_base_size_m)
            if halfcar else write_vehicle_report(car, out, n_robust=n_robust,
                                                 progress=lambda m: say("  " + m)))
    return files.written


class _Files:
    """The demo's files, written atomically into one folder, in order."""

    def __init__(self, out: Path):
        self.out, self.written = out, []

    def text(self, name: str, content: str):
        self.written.append(write_text(self.out / name, content))

    def figure(self, name: str, fig, svg: bool = False):

        self.written.append(save_figure(fig, self.out / f"{name}.png"))
        if svg:
            self.written.append(save_figure(fig, self.out / f"{name}.svg"))
        pyplot().close(fig)


def _responses(car, files: _Files):
    """The seat after a 10 mm road step and after the reference bump (figures written)."""
    t = time_grid(3.0, 1.0e-4)
    step_resp = simulate(car, t, {"road_heave": signals.step(0.01)}, outputs="seat_disp",
                         hold="zoh")
    files.figure("step_response", step_resp.plot(title="seat after a 10 mm road step"),
                 svg=True)
    b = REFERENCE_BUMP
    tb = time_grid(b["duration_s"], b["dt_s"])
    bump_resp = simulate(car, tb, {"road": signals.bump(b["height_m"], b["length_m"],
                                                        b["speed_m_s"])},
                         outputs="seat_disp", speed_m_s=b["speed_m_s"])
    files.figure("bump_response", bump_resp.plot(title="seat after the reference bump"))
    return step_resp, bump_resp


def _summary(car, preset, mr, fr, f5, step_resp, bump_resp) -> dict:
    common = {
        "seat_frf_peaks": fr.peaks(),
        "step_settling_time_s": step_resp.settling_time("seat_disp", reference="step"),
        "bump_settling_time_s": bump_resp.settling_time("seat_disp", reference="peak"),
        "static_deflection": car.static_deflection(),
        "seat_peak_step_m": float(np.max(step_resp["seat_disp"])),
    }
    if f5 is None:
        return {"vehicle": car.name, "modes_rad_s": [float(w) for w in mr.omega_rad_s],
                **common}
    return {
        "preset": preset,
        "paper_modes": [
            {"paper_rad_s": wp, "dof": dof, "model_mode": mr.find(dof) + 1,
             "model_rad_s": float(mr.omega_rad_s[mr.find(dof)]),
             "error_percent": float(100 * (mr.omega_rad_s[mr.find(dof)] / wp - 1))}
            for dof, wp in PAPER_MODES_RAD_S.items()
        ],
        "seat_frf_peaks": fr.peaks(),
        "fig5_peaks": {k: f5.peaks(k) for k in ("chassis_to_seat", "ground_to_seat",
                                                "ground_to_chassis")},
        "step_settling_time_s": step_resp.settling_time("seat_disp", reference="step"),
        "bump_settling_time_s": bump_resp.settling_time("seat_disp", reference="peak"),
        "static_deflection": car.static_deflection(),
        "seat_peak_step_m": float(np.max(step_resp["seat_disp"])),
    }
