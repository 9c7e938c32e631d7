"""The report's ride-comfort section: a_w and A(8) against speed, passive and IFF."""

from __future__ import annotations

from mixervib import HalfCar, load_params
from mixervib.comfort.metrics import ACTION_A8, LIMIT_A8
from mixervib.comfort.ride import ride
from mixervib.display import esc, figure, fmt, table
from mixervib.plotting import pyplot

SPEEDS_KMH = (20, 30, 40, 50, 60, 70, 80, 90)
CLASSES = ("A", "B", "C", "D", "E")


def _curves(car, gain):
    out = {}
    for c in CLASSES:
        for control in ("none", "iff"):
            out[(c, control)] = [ride(car, c, v, duration_s=60.0, control=control,
                                      gain=gain).to_dict() for v in SPEEDS_KMH]
    return out


def _plot(curves, title, gain: float = 20.0):

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for i, c in enumerate(CLASSES):
        for control, ls in (("none", "-"), ("iff", "--")):
            ax.semilogy(SPEEDS_KMH, [d["a8"] for d in curves[(c, control)]], ls, color=f"C{i}",
                        label=f"class {c}" + (f", IFF g = {gain:g}" if control == "iff"
                                              else ""))
    for value, name in ((ACTION_A8, "action value"), (LIMIT_A8, "limit value")):
        ax.axhline(value, color="k", lw=0.8, ls=":")
        ax.annotate(f"{name} {value:g} m/s^2", (SPEEDS_KMH[0], value), fontsize=7,
                    xytext=(2, 3), textcoords="offset points")
    ax.set_xlabel("speed (km/h)")
    ax.set_ylabel("A(8), 8 h a day (m/s^2)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return fig


def ride_section(car, preset: str, gain: float = 20.0) -> str:
    """HTML: the report car's ride, and the realistic truck's when the car is another."""

    trucks = [(preset, car)]
    if preset != "typical":
        trucks.append(("typical", HalfCar(load_params(preset="typical"))))
    parts = ['<h2 id="ride">9. Ride comfort (ISO 2631-1, 2002/44/EC)</h2>'
             "<p>The driver's frequency-weighted (Wk) vertical seat acceleration on ISO 8608 "
             "roads, spectral route (front-rear cross-spectrum from the wheelbase delay), "
             "8 hours a day, so A(8) = a_w. Solid: passive seat; dashed: IFF at g = 20. "
             "Dotted: the directive's action (0.5 m/s^2) and limit (1.15 m/s^2) values.</p>"]
    for name, truck in trucks:
        curves = _curves(truck, gain)
        rows = []
        k60 = SPEEDS_KMH.index(60)
        for c in CLASSES:
            p, a = curves[(c, "none")][k60], curves[(c, "iff")][k60]
            rows.append([f"class {c}", fmt(p["a_w_rms"], 3), fmt(a["a_w_rms"], 3),
                         fmt(p["time_to_action_h"], 3), fmt(a["time_to_action_h"], 3),
                         fmt(p["seat_effective_amplitude_transmissibility_pct"], 3)])
        parts.append(f"<h3>Preset <code>{esc(name)}</code></h3>"
                     + figure(_plot(curves, f"preset {name}: daily exposure against speed"),
                              f"A(8) against speed, preset {name}.", f"ride comfort {name}")
                     + table(["road at 60 km/h", "a_w passive (m/s^2)", "a_w IFF (m/s^2)",
                              "hours to the action value, passive", "hours, IFF",
                              "SEAT passive (%)"], rows))
    parts.append('<p class="note">On the paper preset the tyres are the FE model\'s '
                 "GN/m blocks, so the road reaches the body unfiltered and the numbers are "
                 "not a real truck's; the typical preset is the realistic one. Exposure "
                 "times are for the road alone, without the engine and the drum "
                 "(mixervib ride adds them).</p>")
    return "".join(parts)


def vehicle_ride_section(car, gain: float = 20.0) -> str:
    """HTML: a vehicle file's ride against speed on the ISO 8608 classes, passive and IFF
    on the seat, every axis the vehicle gives at the seat (A(8) from the one that
    governs)."""
    curves = _curves(car, gain)
    k60 = SPEEDS_KMH.index(60)
    rows = []
    for c in CLASSES:
        for control in ("none", "iff"):
            d = curves[(c, control)][k60]
            axes = d.get("axes", {})
            rows.append([f"class {c}", "passive" if control == "none" else f"IFF g = {gain:g}"]
                        + [fmt(axes[a]["a_w_rms"], 3) if a in axes else "—"
                           for a in ("z", "x", "y")]
                        + [fmt(d.get("a_v_rms"), 3), esc(d.get("governing_axis", "z")),
                           fmt(d["a8"], 3), fmt(d["time_to_action_h"], 3)])
    two = " on two isotropic tracks" if car.spec.spatial else ""
    return ('<h2 id="ride">8. Ride comfort (ISO 2631-1, 2002/44/EC)</h2>'
            f"<p>ISO 8608 roads{two}, every tyre at its own distance behind the foremost, "
            "spectral route, 8 hours a day; vertical Wk, fore-aft and lateral Wd with "
            "k = 1.4 for health; A(8) from the axis that governs. Solid: passive seat; "
            f"dashed: IFF at g = {gain:g} on the seat.</p>"
            + figure(_plot(curves, f"{car.name}: daily exposure against speed", gain),
                     "A(8) against speed.", "ride comfort")
            + table(["road at 60 km/h", "seat", "a_w z (m/s^2)", "a_w x", "a_w y",
                     "a_v (m/s^2)", "governs", "A(8) (m/s^2)",
                     "hours to the action value"], rows)
            + '<p class="note">For the road alone, without the engine and the drum '
            "(mixervib ride --engine-rpm --drum-rpm adds them).</p>")


__all__ = ["ride_section", "vehicle_ride_section"]
