"""Mode shapes of the half-car drawn on its side view."""

from __future__ import annotations

import numpy as np

from mixervib.plotting import panels


def mode_shapes(result, modes=None, scale=0.6, ncols=3, ax=None):
    """One panel per mode: body line (bounce + pitch), axles, engine and seat. Returns the figure.

    Shapes are scaled so that the largest point displacement in each panel is
    ``scale`` m on the drawing; rest positions are drawn grey. ``ax``: None, one Axes
    (the first mode), or one per mode.
    """
    if result.geometry and "parts" in result.geometry:
        return vehicle_mode_shapes(result, modes, scale, ncols, ax)
    geo = dict(result.geometry or {"front_axle": 1.0, "rear_axle": -1.0, "engine": 0.8,
                                   "seat": 0.8})
    if abs(geo["engine"] - geo["seat"]) < 0.2:  # the paper's single L_PM: draw them apart
        geo["engine"] -= 0.3
    modes = list(range(len(result))) if modes is None else list(modes)
    nrows = int(np.ceil(len(modes) / ncols))
    fig, flat = panels(ax, nrows, ncols, (3.6 * ncols, 2.8 * nrows))
    dof = {d: k for k, d in enumerate(result.dofs)}
    rest_y = {"body": 1.0, "front_axle": 0.0, "rear_axle": 0.0, "engine": 1.35, "seat": 1.9}
    xs = np.array([geo["rear_axle"] - 0.8, geo["front_axle"] + 0.5])
    for ax, r in zip(flat, modes, strict=False):
        if ax is None:
            continue
        phi = result.shapes[:, r]

        def body(x, phi=phi):
            return phi[dof["body_bounce"]] + x * phi[dof["body_pitch"]]

        pts = {
            "front_axle": (geo["front_axle"], phi[dof["front_axle"]]),
            "rear_axle": (geo["rear_axle"], phi[dof["rear_axle"]]),
            "engine": (geo["engine"], phi[dof["engine"]]),
            "seat": (geo["seat"], phi[dof["seat"]]),
        }
        peak = max([abs(v) for _, v in pts.values()] + [abs(body(x)) for x in xs]) or 1.0
        s = scale / peak
        ax.plot(xs, [rest_y["body"]] * 2, color="0.8", lw=4)
        ax.plot(xs, rest_y["body"] + s * body(xs), color="C0", lw=4, label="body")
        for name, (x, v) in pts.items():
            ax.plot([x], [rest_y[name]], "o", color="0.8", ms=7)
            ax.plot([x], [rest_y[name] + s * v], "o", ms=8, label=name)
            anchor = rest_y["body"] + s * body(x) if name in ("engine", "seat") else -0.6
            ax.plot([x, x], [anchor, rest_y[name] + s * v], color="0.5", lw=0.8)
        ax.set_ylim(-1.4, 3.0)
        _label(ax, result, r, "position ahead of G (m)")
    return _finish(fig, flat, len(modes), 6)


def _label(ax, result, r: int, xlabel: str):
    ax.set_title(f"mode {r + 1}: {result.omega_rad_s[r]:.4g} rad/s "
                 f"({result.f_hz[r]:.3g} Hz)\n{result.dominant_dofs[r]}", fontsize=9)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_yticks([])
    ax.tick_params(labelsize=7)


def _finish(fig, flat, n: int, legend_size: float):
    """Hide the panels past the ``n`` modes drawn; the legend on the first."""
    for ax in flat[n:]:
        if ax is not None:
            ax.set_visible(False)
    flat[0].legend(fontsize=legend_size, loc="upper left", ncol=2)
    fig.tight_layout()
    return fig


_REST_Z = {"axle": 0.5, "rigid": 1.2, "mass": 1.8}


def _part_motion(part, phi, dof):
    """Displacement of a drawn part at x (m) in mode ``phi``."""
    b = phi[dof[part["bounce"]]]
    p = phi[dof[part["pitch"]]] if part.get("pitch") else 0.0
    return lambda x: b + (np.asarray(x) - part["x_m"]) * p


def vehicle_mode_shapes(result, modes=None, scale=0.6, ncols=3, ax=None):
    """Mode shapes on any vehicle's side view: rigid parts as lines (bounce and pitch),
    axles and point masses as dots, from ``result.geometry["parts"]`` (a vehicle file's
    :meth:`~mixervib.vehicles.vehicle.Vehicle.geometry`)."""
    parts = result.geometry["parts"]
    modes = list(range(min(len(result), 9))) if modes is None else list(modes)
    nrows = int(np.ceil(len(modes) / ncols))
    fig, flat = panels(ax, nrows, ncols, (3.6 * ncols, 2.8 * nrows))
    dof = {d: k for k, d in enumerate(result.dofs)}
    for ax, r in zip(flat, modes, strict=False):
        if ax is None:
            continue
        phi = result.shapes[:, r]
        motion = [(p, _part_motion(p, phi, dof)) for p in parts]
        peak = max(max(abs(f(p["span_m"][0])), abs(f(p["span_m"][1]))) for p, f in motion)
        s = scale / (peak or 1.0)
        for k, (p, f) in enumerate(motion):
            z = p["z_m"] if p["z_m"] is not None else _REST_Z[p["type"]]
            if p["type"] == "rigid":
                xs = np.array(p["span_m"])
                ax.plot(xs, [z] * 2, color="0.85", lw=3)
                ax.plot(xs, z + s * f(xs), color=f"C{k % 10}", lw=3, label=p["name"])
            else:
                ax.plot([p["x_m"]], [z], "o", color="0.8", ms=6)
                ax.plot([p["x_m"]], [z + s * f(p["x_m"])], "o", color=f"C{k % 10}", ms=7,
                        label=p["name"])
        _label(ax, result, r, "x (m, forward)")
    return _finish(fig, flat, len(modes), 5)
