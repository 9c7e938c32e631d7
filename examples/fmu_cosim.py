"""docs/interop.md's worked example: the mixer with its IFF seat exported as an FMU, then
driven step by step from Python through fmpy, as a co-simulation master (a Simulink or
OpenModelica model would do the same through its FMU block): the seat's response to a
kerb under the steer axle, with the gain changed half way through.

    python examples/fmu_cosim.py            # writes out/mixer.fmu and prints the peaks
"""

from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from mixervib.control.fmu import fmu_model, write_fmu
from mixervib.vehicles import load_vehicle

OUT = Path(__file__).resolve().parent.parent / "out"
OUT.mkdir(exist_ok=True)
path = write_fmu(fmu_model(load_vehicle("mixer-6x4"), control="iff", gain=20.0),
                 OUT / "mixer.fmu")

md = read_model_description(str(path))
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="mixer")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()

dt, t_end = 1e-3, 6.0
kerb_m = 0.05  # a 5 cm kerb under the steer axle at t = 0.5 s (a step of the road)
times = np.arange(0.0, t_end, dt)
seat_acc, gains = [], []
for t in times:
    gain = 20.0 if t < 3.0 else 80.0  # the tunable parameter, changed during the run
    fmu.setReal([vr["iff_gain"]], [gain])
    fmu.setReal([vr["road_steer"]], [kerb_m if 0.5 <= t < 3.5 else 0.0])
    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
    seat_acc.append(fmu.getReal([vr["seat_acc"]])[0])
    gains.append(gain)
fmu.terminate()
fmu.freeInstance()

seat_acc = np.array(seat_acc)
peak_up = float(np.abs(seat_acc[(times > 0.5) & (times < 3.0)]).max())  # g = 20 rad/s
peak_down = float(np.abs(seat_acc[times >= 3.5]).max())  # the kerb down, g = 80 rad/s

if __name__ == "__main__":
    print(f"wrote {path}")
    print(f"seat peak acceleration: up the kerb (g = 20) {peak_up:.3g} m/s^2, "
          f"down it (g = 80) {peak_down:.3g} m/s^2")
