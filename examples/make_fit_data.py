"""Writes examples/fit-seat-transmissibility.csv and examples/fit-modes.csv, the "measured"
data of docs/updating.md: made from the mixer-6x4 with known changes, with noise, so that
the fit can be judged against the truth (printed here).

    python examples/make_fit_data.py
"""

from pathlib import Path

import numpy as np

from mixervib.linear.frequency import frequency_response
from mixervib.linear.modal import modes
from mixervib.vehicles import load_vehicle

HERE = Path(__file__).resolve().parent
TRUTH = {"seat.suspension.k": 1.3, "seat.suspension.c": 0.8,  # the seat on a rig
         "cab.front_mount.k": 0.7, "cab.rear_mount.k": 1.2}  # the cab, hammer-tested


def truth():
    car = load_vehicle("mixer-6x4")
    v = car.parameters()
    return car.with_values({k: v[k] * f for k, f in TRUTH.items()}), v


def write_transmissibility(rng):
    car, _ = truth()
    f = np.geomspace(0.5, 20.0, 80)
    H = frequency_response(car.state_space(), ["road_steer"], ["seat_acc", "seat_mount_acc"],
                           2 * np.pi * f).H[:, 0]
    T = H[0] / H[1] * (1 + 0.02 * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)))
    coherence = np.clip(0.99 - 0.3 * np.exp(-f), 0.0, 1.0)  # the rig's low-frequency end
    rows = [f"{a:.6g},{abs(t):.6g},{np.degrees(np.angle(t)):.6g},{c:.4g}"
            for a, t, c in zip(f, T, coherence, strict=True)]
    (HERE / "fit-seat-transmissibility.csv").write_text(
        "f_hz,mag,phase_deg,coherence\n" + "\n".join(rows) + "\n")


def write_modes(rng):
    car, _ = truth()
    r = modes(car)
    keep = [k for k in range(len(r)) if r.dominant_dofs[k] in ("cab_bounce", "cab_pitch",
                                                                 "seat", "body_bounce")]
    dofs = ("cab_bounce", "cab_pitch", "seat", "body_bounce", "body_pitch")
    idx = [r.dofs.index(d) for d in dofs]
    lines = ["f_hz,zeta," + ",".join(dofs)]
    for k in keep:
        f = r.omega_rad_s[k] / (2 * np.pi) * (1 + 0.002 * rng.normal())
        zeta = r.zeta[k] * (1 + 0.05 * rng.normal())
        shape = r.shapes[idx, k] + 0.01 * np.abs(r.shapes[idx, k]).max() * rng.normal(size=5)
        lines.append(f"{f:.6g},{zeta:.4g}," + ",".join(f"{s:.5g}" for s in shape))
    (HERE / "fit-modes.csv").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    rng = np.random.default_rng(17)
    write_transmissibility(rng)
    write_modes(rng)
    _, v = truth()
    for k, f in TRUTH.items():
        print(f"{k}: true {v[k] * f:.6g} (file's {v[k]:.6g} x {f})")
