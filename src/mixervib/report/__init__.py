"""The HTML report: the paper reproduced, side by side with the paper's values.

``write_report(car, out_dir)`` writes one self-contained ``report.html`` (figures as
PNG data URIs, no network needed to view it). Every number in it is computed here
from the library, one section per function (:mod:`~mixervib.report.sections`, the
reproduction table in :mod:`~mixervib.report.reproduction`, the FE and ride sections in
their own modules); claims the lumped model cannot check show "not yet computed".
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from mixervib._version import __version__
from mixervib.display import esc, page
from mixervib.files import write_text
from mixervib.params.io import PRESET_NOTES
from mixervib.report import sections as sec
from mixervib.report.reproduction import reproduction_section
from mixervib.report.sections import STABILITY_GRID, provenance  # noqa: F401 (public)
from mixervib.vehicles.halfcar import HalfCar

NAV = (("repro", "reproduction"), ("model", "model"), ("fig5", "Fig. 5"), ("modes", "modes"),
       ("fig6", "Fig. 6"), ("fig7", "Fig. 7"), ("compare", "passive and skyhook"),
       ("robust", "robustness"))


def write_report(car: HalfCar, out_dir: str | Path, preset: str = "paper",
                 n_robust: int = 1000,
                 progress: Callable[[str], None] | None = None, fem: bool = True,
                 fem_base_size_m: float = 0.14) -> Path:
    """Compute everything, then write ``out_dir/report.html`` atomically; returns its path.

    ``fem`` adds the finite element section (when the fem extra is installed);
    ``fem_base_size_m`` is the coarsest mesh of its convergence study.
    """
    say = progress or (lambda _m: None)
    with ThreadPoolExecutor(1) as background:
        # the FE convergence study's meshes take longest; their processes start first and
        # run beside the lumped sections (a thread of this process only waits for them)
        pending = _start_fem(car, fem, fem_base_size_m, say, background)
        try:
            parts, found = _lumped_sections(car, preset, n_robust, say)
            fem_html, fem_found = _fem(car, pending, fem_base_size_m, say)
        except BaseException:
            if hasattr(pending, "cancel"):
                pending.cancel()
            raise
    parts.insert(0, reproduction_section(found, fem_found))
    from mixervib.report.ride_section import ride_section

    say(f"[9/{STEPS}] ride comfort")
    ride_html = ride_section(car, preset)
    say(f"[10/{STEPS}] writing")
    out = Path(out_dir) / "report.html"
    write_text(out, page("mixervib report", _body(preset, parts, fem_html, ride_html)))
    return out


STEPS = 10


def _lumped_sections(car, preset: str, n_robust: int, say) -> tuple[list, dict]:
    ss = car.state_space()
    say(f"[1/{STEPS}] model and parameters")
    parts = [sec.model_section(car, preset)]
    say(f"[2/{STEPS}] Fig. 5 and the modes")
    html, w, f5, mr = sec.fig5_section(car)
    parts += [html, sec.modes_section(mr)]
    say(f"[3/{STEPS}] root locus (Fig. 6)")
    html, rl, stable_all = sec.root_locus_section(car, ss)
    parts.append(html)
    say(f"[4/{STEPS}] IFF at the paper's gain (Fig. 7)")
    html, perf, max_dw, max_dz = sec.iff_section(car)
    parts.append(html)
    say(f"[5/{STEPS}] passive optimum and skyhook")
    parts.append(sec.comparison_section(car, ss, perf))
    say(f"[6/{STEPS}] robustness ({n_robust} trucks)")
    html, mc = sec.robustness_section(car, n_robust, say)
    parts.append(html)
    found = {"f5": f5, "w": w, "mr": mr, "rl": rl, "perf": perf, "mc": mc,
             "stable_all": stable_all, "max_dw": max_dw, "max_dz": max_dz}
    return parts, found


def _start_fem(car, fem: bool, base_size_m: float, say, background):
    """The FE convergence study's future; None without the FE section; the reason (str)
    where its meshes are too large to compute."""
    from mixervib.report.fem_section import fem_available, start_convergence, too_large

    if not (fem and fem_available()):
        return None
    reason = too_large(car, base_size_m)
    if reason:
        say(f"[0/{STEPS}] the FE section is left out: {reason}")
        return reason
    say(f"[0/{STEPS}] FE convergence study started (three meshes, in the background)")
    return start_convergence(car, base_size_m, say, background)


def _fem(car, pending, base_size_m: float, say):
    from mixervib.report.fem_section import fem_section, skipped_html

    say(f"[7/{STEPS}] reproduction table")
    if pending is None:
        return "", None
    if isinstance(pending, str):
        return skipped_html(pending), None
    say(f"[8/{STEPS}] finite elements (for the table and section 8)")
    return fem_section(car, base_size_m, say=say, pending=pending)


def _body(preset: str, parts: list[str], fem_html: str, ride_html: str) -> str:
    nav = "".join(f'<a href="#{a}">{esc(t)}</a>' for a, t in (
        NAV + ((("fem", "finite elements"),) if fem_html else ()) + (("ride", "ride comfort"),)))
    if preset == "paper":
        which = f"Note: {esc(PRESET_NOTES['paper'])}."
    else:
        which = ("This report is computed on another truck than the paper's: the "
                 "<i>paper</i> column holds the paper's values for its own truck, so a "
                 "deviation measures how the two trucks differ, not how well the paper is "
                 "reproduced (use <code>--preset paper</code> for the reproduction).")
    return (f"<h1>Truck concrete mixer: half-car, modes and IFF seat control</h1>"
            f'<p class="note">mixervib {esc(__version__)}, model: <code>{esc(preset)}</code>. '
            "A reproduction of Abu Hanieh, <i>Half-car model, finite element analysis and "
            "active control for vibrations of a truck concrete mixer</i>. Units SI, angular "
            f"frequencies in rad/s.</p><p class=\"note\">{which}</p><nav>{nav}</nav>"
            + "".join(parts) + fem_html + ride_html)
