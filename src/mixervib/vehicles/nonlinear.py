"""The nonlinear time response of any vehicle: tyres that lift off, stops, asymmetric
dampers, leaf springs' friction and the IFF actuator's limits (issue 15).

The elements come from the vehicle file (:mod:`mixervib.vehicles.elements`) and are
integrated by :mod:`mixervib.linear.switched`, exact between events. A tyre's total load is
its static load (from the vehicle's equilibrium under gravity) plus the linear tyre's
dynamic force, never negative; while it is off the ground the axle flies. The linear model
is the exact limit: with no element acting the response is the linear engine's.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from mixervib.checks import one_of
from mixervib.errors import AnalysisInputError, suggest
from mixervib.linear import signals
from mixervib.linear.corrected import corrected_model, simulate_corrected
from mixervib.linear.switched import Clamp, Slider, simulate_switched
from mixervib.linear.time import (
    TimeResponse,
    _checked_grid,
    _initial_state,
    _names,
    assemble_inputs,
    time_grid,
)
from mixervib.vehicles.catalogue import load_vehicle
from mixervib.vehicles.elements import ACTUATOR_OUTPUT, contacts_of

NONLINEAR_MAX_STEPS = 1_000_000
"""A limit that keeps a run's memory (the states, inputs, regimes and forces at every
sample: 1.25 GB peak measured at 600,000 steps of mixer-6x4 with every element, so about
2 GB at this many) and time within bounds (with every element on class D the hermite
integrator runs about 80 s of record a second, the exact one 6 to 10)."""
INTEGRATORS = ("hermite", "exact")
"""The nonlinear integrators: ``hermite`` (:mod:`mixervib.linear.corrected`: the linear
part exact, the elements' forces as inputs corrected within the step; the exact one where
it does not apply) and ``exact`` (:mod:`mixervib.linear.switched`: each regime's own
exact solution, one eigen-decomposition per combination of regimes met)."""
ELEMENTS = ("lift-off", "stops", "dampers", "friction", "saturation")
"""The nonlinear elements of issue 15, in the order of the command line's list."""


def parse_elements(text: str, *, controller: bool = False) -> tuple[str, ...]:
    """``none``, ``all`` or a comma list of :data:`ELEMENTS` as the elements to use, or one
    line naming what is not accepted. ``all`` is every element that applies: saturation
    only with a ``controller`` (it limits the controller's actuator)."""
    t = str(text).strip()
    if t == "none":
        return ()
    if t == "all":
        return tuple(e for e in ELEMENTS if controller or e != "saturation")
    names = [s.strip() for s in t.split(",") if s.strip()]
    for n in names:
        if n not in ELEMENTS:
            raise AnalysisInputError(f"--nonlinear {text!r}: {n!r} is unknown"
                                     f"{suggest(n, ELEMENTS)}; accepted: none, all, or a list "
                                     f"of {', '.join(ELEMENTS)}")
    if "saturation" in names and not controller:
        raise AnalysisInputError(f"--nonlinear {text}: saturation limits a controller's "
                                 "actuator; accepted with --control iff")
    return tuple(dict.fromkeys(names))


def has_actuator_limits(car, leg: str = "seat") -> bool:
    """True when the vehicle file gives the actuator leg ``leg`` its peak force."""
    spec = getattr(car, "spec", None)
    return spec is not None and any(
        k.actuator and k.label == leg and f"{k.name}.actuator_force_max" in spec.values
        for k in spec.links)


def applicable(text: str, elements: tuple, car, leg: str = "seat") -> tuple:
    """``--nonlinear all`` is every element that applies: saturation only where the leg
    gives the actuator's limits (an explicit ``saturation`` without them is refused by
    the simulation, with the reason)."""
    if str(text).strip() != "all" or has_actuator_limits(car, leg):
        return elements
    return tuple(e for e in elements if e != "saturation")


def check_nonlinear_steps(n_samples: int) -> None:
    if n_samples - 1 > NONLINEAR_MAX_STEPS:
        raise AnalysisInputError(f"duration / dt = {n_samples - 1} steps; accepted with "
                                 f"--nonlinear or a tyre load output: at most "
                                 f"{NONLINEAR_MAX_STEPS} steps")


def tyre_force_names(car) -> list[str]:
    """Each tyre's dynamic force output of the linear model, in the order of its tyres."""
    return [f"{ty.input.removeprefix('road_')}_tyre_force" for ty in car.tyres()]


def lift_off_warning(car, tr) -> str | None:
    """A sentence when the linear model's total load of a tyre (static plus dynamic, from
    the :func:`tyre_force_names` outputs of ``tr``) goes negative: the linear tyre pulls
    its axle down, a real one lifts off."""
    static = {r["input"]: r["load_n"] for r in car.static().to_dict()["tyres"]}
    worst = []
    for ty, name in zip(car.tyres(), tyre_force_names(car), strict=True):
        total = static[ty.input] + tr[name]
        k = int(np.argmin(total))
        if total[k] < 0:
            worst.append(f"{ty.input.removeprefix('road_')} ({total[k]:.4g} N at "
                         f"{tr.t_s[k]:.4g} s)")
    if not worst:
        return None
    return (f"the linear model's tyre load goes negative: {', '.join(worst)}; a real tyre "
            "would lift off (--nonlinear lift-off lets it)")


def tyre_load_name(tyre_input: str) -> str:
    """``road_front`` -> ``front_tyre_load``: each tyre's total load output, N."""
    return f"{tyre_input.removeprefix('road_')}_tyre_load"


@dataclass(frozen=True, eq=False, repr=False)
class NonlinearResponse(TimeResponse):
    """A :class:`~mixervib.linear.time.TimeResponse` with each tyre's time off the ground
    (s, by its input), each stop's impacts (count, peak force N, time closed s) and the
    events (time s, item, whether it acts after the event)."""

    lift_off_s: dict = field(default_factory=dict)
    stop_impacts: dict = field(default_factory=dict)
    leaf_friction: dict = field(default_factory=dict)
    saturation: dict = field(default_factory=dict)
    events: tuple = ()
    grazings: tuple = ()  # (time s, item): held in a regime to the step's end
    integrator: str = "exact"  # the one that ran (INTEGRATORS)

    def to_dict(self) -> dict:
        def kind(name, regime):
            if name.startswith("road_"):
                return "lift-off" if regime else "touchdown"
            return "impact" if regime else "release"

        return {**super().to_dict(), "lift_off_s": dict(self.lift_off_s),
                "stop_impacts": dict(self.stop_impacts),
                **({"leaf_friction": dict(self.leaf_friction)} if self.leaf_friction else {}),
                **({"saturation": dict(self.saturation)} if self.saturation else {}),
                "events": [{"t_s": t, "item": n, "event": kind(n, r)}
                           for t, n, r in self.events if not n.endswith(".damper")],
                "grazings": [{"t_s": t, "item": n} for t, n in self.grazings],
                "integrator": self.integrator}


def simulate_nonlinear(car, t_s, inputs: Mapping, outputs: str | Sequence[str] | None = None,
                       *, speed_m_s: float | None = None,
                       elements: Sequence[str] = ("lift-off",),
                       controller=None, integrator: str = "hermite") -> NonlinearResponse:
    """The response of ``car`` with the nonlinear ``elements`` (first-order hold of the
    inputs, from rest; ``elements=()``: the linear model) and, optionally, an IFF
    ``controller`` (:class:`~mixervib.control.iff.IFFController`) on its leg, whose
    force the ``saturation`` element limits (with anti-windup). The outputs may include
    each tyre's total load (:func:`tyre_load_name`, N, static load included) and, with a
    controller, ``actuator_force``; the result gives each tyre's time off the ground,
    each stop's impacts, each leaf's friction, the actuator's saturation and the events.
    ``integrator``: :data:`INTEGRATORS` (``hermite`` falls back to ``exact`` where it does
    not apply; the result's ``integrator`` says which ran)."""
    one_of("integrator", integrator, INTEGRATORS)
    unknown = [e for e in elements if e not in ELEMENTS]
    if unknown:
        raise AnalysisInputError(f"elements {unknown}: unknown; accepted: "
                                 f"{', '.join(ELEMENTS)}")
    if "saturation" in elements and controller is None:
        raise AnalysisInputError("--nonlinear saturation limits a controller's actuator; "
                                 "accepted with --control iff (a leg with "
                                 "actuator_force_max_n)")
    ss = car.state_space()
    t, dt = _checked_grid(t_s)
    loads = [tyre_load_name(ty.input) for ty in car.tyres()]
    model_outputs = tuple(ss.outputs) + ((ACTUATOR_OUTPUT,) if controller else ())
    names = list(model_outputs) + loads if outputs is None else _names(outputs)
    for o in names:
        if o not in model_outputs and o not in loads:
            raise AnalysisInputError(f"output {o!r} is unknown"
                                     f"{suggest(o, model_outputs + tuple(loads))}")
    u = assemble_inputs(ss, t, inputs, speed_m_s)
    picked = [model_outputs.index(o) for o in names if o not in loads]  # only these
    contacts, res = run_switched(car, u, dt, elements, picked, controller, integrator)
    rows = [res.forces[loads.index(o)] if o in loads else
            res.y[picked.index(model_outputs.index(o))] for o in names]
    units = tuple("N" if o in loads or o == ACTUATOR_OUTPUT else
                  ss.output_units[ss.output_index(o)] for o in names)
    return NonlinearResponse(t, np.array(rows), tuple(names), units, u, tuple(ss.inputs),
                             **_summaries(car, contacts, res, dt))


def _summaries(car, contacts, res, dt) -> dict:
    n_t = len(car.tyres())
    entered = Counter(n for _, n, r in res.events if r)  # events into a regime other than 0
    impacts = {c.name: {"count": entered[c.name],
                        "peak_force_n": float(res.forces[j].max()),
                        "closed_s": float(res.open_s[j])}
               for j, c in enumerate(contacts) if getattr(c, "added", False)}
    saturation = {c.name: {"count": entered[c.name],
                           "saturated_s": float(res.open_s[j]), "limit_n": c.limit,
                           "peak_force_n": float(np.abs(res.forces[j]).max())}
                  for j, c in enumerate(contacts) if isinstance(c, Clamp)}
    return {"lift_off_s": {ty.input: float(s) for ty, s in
                           zip(car.tyres(), res.open_s[:n_t], strict=True)},
            "stop_impacts": impacts, "leaf_friction": _leaf_summary(contacts, res, dt),
            "saturation": saturation,
            "events": tuple(ev for ev in res.events if ".leaf" not in ev[1]),
            "grazings": tuple(res.grazings), "integrator": res.integrator}


def run_switched(car, u, dt, elements, picked, controller=None, integrator="hermite"):
    """The switched integrator on ``car``'s elements (tyres always, fixed unless lift-off
    is asked for), the outputs ``picked`` only (the model's, then ``actuator_force``
    with a controller): (elements, result). ``integrator``: :data:`INTEGRATORS`."""
    ss = car.state_space()
    fo, contacts = contacts_of(car, ("lift-off", *elements), controller)
    n_t = len(car.tyres())
    contacts = [replace(c, fixed=j < n_t and "lift-off" not in elements,
                        **({"out": c.out[picked]} if hasattr(c, "out") else {}))
                for j, c in enumerate(contacts)]
    m = u.shape[0]
    Bw = np.hstack([fo.B[:, :m], np.zeros((fo.B.shape[0], m + 1))])
    Dw = np.hstack([fo.D[:, :m], fo.D_dot[:, :m], np.zeros((fo.D.shape[0], 1))])[picked]
    x0 = _initial_state(ss, None, None, u)
    x0 = np.concatenate([x0, np.zeros(fo.A.shape[0] - x0.size)])  # sliders, integrator
    args = (fo.A, Bw, fo.C[picked], Dw, contacts, u, dt, x0, np.gradient(u, dt, axis=1))
    model = corrected_model(fo.A, Bw, contacts, dt) if integrator == "hermite" else None
    res = None if model is None else simulate_corrected(*args, model=model)
    if res is None or not np.all(np.isfinite(res.states)):  # never a NaN: the exact one
        res = simulate_switched(*args)
    return contacts, res


def leaf_pack(contacts, res, name: str) -> tuple[list[int], np.ndarray, np.ndarray]:
    """One leaf spring's Iwan elements in a :func:`run_switched` result: their indices, the
    pack's deflection (m) and its friction force (N) at the samples."""
    js = [j for j, c in enumerate(contacts) if isinstance(c, Slider)
          and c.name.rstrip("0123456789") == name]
    if not js:
        raise AnalysisInputError(f"leaf {name!r} is not among the elements")
    row = contacts[js[0]].travel[:res.states.shape[0]].copy()
    row[contacts[js[0]].index] = 0.0  # the deflection itself, its slider left out
    return js, row @ res.states, res.forces[js].sum(axis=0)


def _leaf_summary(contacts, res, dt) -> dict:
    """Per leaf spring: the energy its friction dissipated (J), its peak friction force
    (N) and the time it was locked (every slider stuck, s)."""
    out = {}
    for name in dict.fromkeys(c.name.rstrip("0123456789") for c in contacts
                              if isinstance(c, Slider)):
        js, _, force = leaf_pack(contacts, res, name)
        stuck = np.all(res.regimes[js] == 0, axis=0)
        out[name] = {"dissipated_j": sum(contacts[j].dissipated(res.states) for j in js),
                     "peak_force_n": float(np.abs(force).max()),
                     "locked_s": float(np.count_nonzero(stuck) * dt)}
    return out


def warm_up() -> dict:
    """Compile (or load from numba's cache) the kernels of both integrators on a short
    record of ``mixer-6x4`` with lift-off, stops, dampers and friction (the actuator's
    limits change no kernel's types), so that the first real run does not wait for them:
    {integrator: seconds}."""
    car, v = load_vehicle("mixer-6x4"), 30 / 3.6
    t = time_grid(0.05, 1e-3)
    took = {}
    for integrator in INTEGRATORS:
        t0 = time.perf_counter()
        simulate_nonlinear(car, t, {"road": signals.bump(0.16, 0.05, v)}, ["seat_acc"],
                           speed_m_s=v, elements=ELEMENTS[:4], integrator=integrator)
        took[integrator] = time.perf_counter() - t0
    return took
