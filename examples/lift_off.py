"""A loaded 6x4 mixer over a 16 cm bump at 30 km/h, linear against nonlinear (tyres that
lift off, bump and end stops, dampers harder in rebound): the steer tyre's load and the
driver's acceleration. Writes the picture of docs/nonlinear.md (docs/img/lift-off.png)."""

import numpy as np

from mixervib.linear import signals
from mixervib.linear.time import time_grid
from mixervib.plotting import pyplot
from mixervib.vehicles import load_vehicle
from mixervib.vehicles.nonlinear import simulate_nonlinear

car = load_vehicle("mixer-6x4")
speed_m_s = 30 / 3.6
t = time_grid(2.0, 1e-3)
road = {"road": signals.bump(0.16, 0.5, speed_m_s)}
outputs = ["steer_tyre_load", "seat_acc"]
linear = simulate_nonlinear(car, t, road, outputs, speed_m_s=speed_m_s, elements=())
nonlinear = simulate_nonlinear(car, t, road, outputs, speed_m_s=speed_m_s,
                               elements=("lift-off", "stops", "dampers"))


def figure():
    plt = pyplot()
    fig, (a, b) = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True)
    a.plot(t, linear["steer_tyre_load"] / 1e3, "--", color="0.5", label="linear")
    a.plot(t, nonlinear["steer_tyre_load"] / 1e3, color="C3",
           label="lift-off, stops, dampers")
    a.axhline(0.0, color="k", lw=0.8)
    a.set_ylabel("steer tyre load (kN)")
    a.legend(fontsize=8)
    b.plot(t, linear["seat_acc"], "--", color="0.5")
    b.plot(t, nonlinear["seat_acc"], color="C0")
    b.set_ylabel("seat acceleration (m/s^2)")
    b.set_xlabel("time (s)")
    off = nonlinear.lift_off_s["road_steer"]
    a.set_title(f"mixer-6x4, 16 cm bump at 30 km/h: the steer tyre off the ground "
                f"{1e3 * off:.0f} ms", fontsize=10)
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    from pathlib import Path

    from mixervib.files import save_figure

    out = Path(__file__).resolve().parent.parent / "docs" / "img" / "lift-off.png"
    out.parent.mkdir(exist_ok=True)
    print("lowest tyre load: linear", f"{np.min(linear['steer_tyre_load']):.4g} N,",
          "nonlinear", f"{np.min(nonlinear['steer_tyre_load']):.4g} N")
    print("wrote", save_figure(figure(), out))
