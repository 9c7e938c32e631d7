"""What a study's batched loop takes from a vehicle's model: its tyre inputs (and tracks),
the seat actuator, the outputs the metrics read, and the parameter ranges.

The same for the half-car and every vehicle file: nothing here knows the half-car's
sparsity or its two axles. A vehicle without a seat actuator is analysed passive (its
IFF gain must be 0, which the parser checks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mixervib.params.schema import SPEC_BY_NAME
from mixervib.study.catalogue import CONTROL_PARAMETERS
from mixervib.vehicles.quantities import QUANTITIES

SEAT_OUTPUTS = ("seat_disp", "seat_acc", "seat_rel_disp")
AXIS_OUTPUTS = {"x": "seat_acc_x", "y": "seat_acc_y"}  # fore-aft, lateral (Wd, k = 1.4)
LEG_FORCE = "seat_leg_force"
ACTUATOR = "seat_actuator"


@dataclass(frozen=True)
class Layout:
    """The inputs and outputs of the study's loop, in the order of its matrices.

    ``tyres``: the road inputs (the model's tyre order); ``signs``: +1 for a left (or
    planar) tyre, -1 for a right one (the roll pass of a spatial vehicle's two tracks);
    ``susp``: the suspension deflections, and ``front`` / ``rear`` those at the
    foremost and rearmost axle; ``axes``: the horizontal axes at the seat the model
    gives (``x`` where the seat's part pitches, ``y`` where it rolls).
    """

    tyres: tuple[str, ...]
    signs: tuple[float, ...]
    spatial: bool
    actuated: bool
    susp: tuple[str, ...]
    front: tuple[str, ...]
    rear: tuple[str, ...]
    axes: tuple[str, ...] = ()

    @property
    def inputs(self) -> tuple[str, ...]:
        return self.tyres + ((ACTUATOR,) if self.actuated else ())

    @property
    def outputs(self) -> tuple[str, ...]:
        return (SEAT_OUTPUTS + tuple(AXIS_OUTPUTS[a] for a in self.axes) + self.susp
                + ((LEG_FORCE,) if self.actuated else ()))

    @property
    def ride_rows(self) -> list[int]:
        """Rows of the closed loop the ride integrates: the seat's vertical acceleration,
        its displacements, its horizontal accelerations, the deflections and (actuated)
        the actuator force, appended last by the feedback loop."""
        rows = [self.outputs.index(o) for o in ("seat_acc", "seat_disp", "seat_rel_disp")]
        rows += [self.outputs.index(AXIS_OUTPUTS[a]) for a in self.axes]
        rows += [self.outputs.index(o) for o in self.susp]
        return rows + ([len(self.outputs)] if self.actuated else [])


def layout_of(car) -> Layout:
    """The :class:`Layout` of ``car`` (a HalfCar or a Vehicle)."""
    tyres = car.tyres()
    outs = car.model.outputs
    x_of = {t.input.removeprefix("road_"): t.x_m for t in tyres}
    susp = tuple(o for o in outs if o.endswith("_susp_defl"))
    xs = [x_of.get(o.removesuffix("_susp_defl"), math.nan) for o in susp]
    known = [x for x in xs if x == x]
    front = tuple(o for o, x in zip(susp, xs, strict=True) if known and x == max(known))
    rear = tuple(o for o, x in zip(susp, xs, strict=True) if known and x == min(known))
    return Layout(tuple(t.input for t in tyres),
                  tuple(-1.0 if t.side == "right" else 1.0 for t in tyres),
                  any(t.side for t in tyres), ACTUATOR in car.model.inputs and
                  LEG_FORCE in outs, susp, front or susp[:1], rear or susp[-1:],
                  tuple(a for a, o in AXIS_OUTPUTS.items() if o in outs))


def parameter_bounds(spec, name: str) -> tuple[float, bool, float, str]:
    """(lower, lower included, upper, accepted) of a study parameter: a controller's, a
    half-car's (``spec`` None) or a vehicle file's number by dotted name."""
    if name in CONTROL_PARAMETERS:
        return 0.0, True, math.inf, ">= 0 rad/s"
    if spec is None:
        s = SPEC_BY_NAME[name]
        return s.lower, s.lower_inclusive, s.upper, s.accepted()
    q = QUANTITIES[spec.info[name].quantity]
    return q.lo, not q.lo_open, q.hi, q.accepted()
