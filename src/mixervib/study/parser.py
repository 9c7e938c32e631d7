"""Reading a study file (TOML) into a checked :class:`~mixervib.study.model.Study`: every
problem is one :class:`~mixervib.study.model.StudyError` line naming the entry."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

from mixervib.errors import MixervibError, suggest
from mixervib.files import read_text_file
from mixervib.params.io import load_params, preset_names
from mixervib.params.loading import LOAD_CASES
from mixervib.params.schema import SPEC_BY_NAME
from mixervib.study.catalogue import (
    CONTROL_PARAMETERS,
    DISTRIBUTIONS,
    METRIC_COLUMNS,
    METRIC_GROUPS,
    ROAD_CLASSES,
    SAMPLING,
)
from mixervib.study.layout import layout_of, parameter_bounds
from mixervib.study.model import Constraint, Distribution, Grid, Study, StudyError
from mixervib.vehicles.catalogue import SHIPPED, vehicle_spec
from mixervib.vehicles.halfcar import HalfCar
from mixervib.vehicles.vehicle import Vehicle


def _number(where: str, v, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise StudyError(f"{where} = {v!r}; accepted: a finite number")
    if positive and v <= 0:
        raise StudyError(f"{where} = {v!r}; accepted: a number > 0")
    return float(v)


def _check_range(spec, name: str, values, where: str):
    lo, inclusive, hi, accepted = parameter_bounds(spec, name)
    for v in values:
        if v < lo or (v == lo and not inclusive) or v > hi:
            raise StudyError(f"{where}: value {v:g} of {name} is outside its range; "
                             f"accepted: {accepted}")


def _grid(spec, name: str, entry: dict) -> Grid:
    where = f"parameters.{name}"
    if "values" in entry:
        vals = entry["values"]
        if not isinstance(vals, list) or not vals:
            raise StudyError(f"{where}.values = {vals!r}: an empty list; accepted: a "
                             "non-empty list of numbers")
        values = tuple(_number(f"{where}.values", v) for v in vals)
    else:
        g = entry["grid"]
        if not (isinstance(g, list) and len(g) == 2):
            raise StudyError(f"{where}.grid = {g!r}; accepted: [start, stop]")
        a, b = (_number(f"{where}.grid", v) for v in g)
        num = entry.get("num", 5)
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise StudyError(f"{where}.num = {num!r}; accepted: a whole number >= 1")
        if num > 1 and a == b:
            raise StudyError(f"{where}.grid = {g!r} is an empty range (start = stop); "
                             "accepted: start != stop, or num = 1")
        spacing = entry.get("spacing", "linear")
        if spacing not in ("linear", "log"):
            raise StudyError(f"{where}.spacing = {spacing!r}; accepted: linear, log")
        if spacing == "log" and (a <= 0 or b <= 0):
            raise StudyError(f"{where}.grid = {g!r}; accepted for log spacing: both > 0")
        values = tuple(float(v) for v in (np.geomspace(a, b, num) if spacing == "log"
                                           else np.linspace(a, b, num)))
    _check_range(spec, name, values, where)
    return Grid(name, values)


def _distribution(spec, name: str, entry: dict) -> Distribution:
    where = f"parameters.{name}"
    kind = entry["distribution"]
    if kind not in DISTRIBUTIONS:
        raise StudyError(f"{where}.distribution = {kind!r}; accepted: "
                         f"{', '.join(DISTRIBUTIONS)}")
    if "relative" in entry:
        r = _number(f"{where}.relative", entry["relative"], positive=True)
        if kind != "uniform":
            raise StudyError(f"{where}.relative with {kind}; accepted: relative scatter is "
                             "uniform")
        if name in CONTROL_PARAMETERS:
            raise StudyError(f"{where}: relative scatter needs a truck parameter")
        return Distribution(name, kind, relative=r)
    lo_bound = parameter_bounds(spec, name)[0]
    low = entry.get("low")
    high = entry.get("high")
    low = -math.inf if low is None else _number(f"{where}.low", low)
    high = math.inf if high is None else _number(f"{where}.high", high)
    if kind == "uniform":
        if not (math.isfinite(low) and math.isfinite(high)):
            raise StudyError(f"{where}: a uniform distribution needs low and high")
        a = b = 0.0
    elif kind == "normal":
        a = _number(f"{where}.mean", entry.get("mean"))
        b = _number(f"{where}.std", entry.get("std"), positive=True)
        if lo_bound >= 0 and not math.isfinite(low):
            raise StudyError(
                f"{where}: a normal distribution without bounds for {name}, which must be "
                f">= {lo_bound:g}; accepted: give low (and high)")
    else:
        a = _number(f"{where}.median", entry.get("median"), positive=True)
        b = _number(f"{where}.sigma", entry.get("sigma"), positive=True)
        low = max(low, 0.0)
    if not low < high:
        raise StudyError(f"{where}: low = {low:g} is not below high = {high:g} (an empty "
                         "range); accepted: low < high")
    # the bounds are the user's: a sample outside the parameter's range is recorded as an
    # invalid case with its reason, not refused here
    return Distribution(name, kind, a, b, low, high)


def _table(doc: dict, key: str) -> dict:
    v = doc.get(key, {})
    if not isinstance(v, dict):
        raise StudyError(f"[{key}] must be a table")
    return v


def _unknown(table: dict, allowed, where: str):
    for k in table:
        if k not in allowed:
            raise StudyError(f"{where}: unknown entry {k!r}{suggest(k, allowed)}; accepted: "
                             f"{', '.join(allowed)}")


def parse_study(text: str, source: str = "<study>", base_dir: Path | None = None, *,
                vehicle: str | None = None) -> Study:
    """A :class:`Study` from TOML text, or one :class:`StudyError` line. ``vehicle`` (a
    shipped name, or a path from the working directory) replaces the truck the file
    names."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{source} is not valid TOML: {exc}") from None
    _unknown(doc, ("study", "sampling", "parameters", "analyses", "ride", "constraints",
                   "optimise"), source)
    st = _table(doc, "study")
    if vehicle is not None:
        st = {k: v for k, v in st.items() if k not in ("preset", "params")}
        st["vehicle"] = vehicle if vehicle in SHIPPED else str(Path(vehicle).resolve())
    truck, load_cases, chunk, seed = _study_table(st, base_dir)
    spec = truck["spec"]
    method, n = _sampling_table(_table(doc, "sampling"))
    known = tuple(SPEC_BY_NAME if spec is None else spec.values) + tuple(CONTROL_PARAMETERS)
    grids, dists = _parameters_table(spec, _flat(_table(doc, "parameters"), _is_entry),
                                     known)
    metrics = _analyses_table(_table(doc, "analyses"))
    road, speed, exposure = _ride_table(_table(doc, "ride"))
    columns = {c for m in metrics for c in METRIC_COLUMNS[m]}
    cons = _constraints(doc.get("constraints", []), columns)
    opt = _table(doc, "optimise")
    if opt:
        opt = _check_optimise(spec, opt, columns, known)
    varied = {g.name for g in grids} | {d.name for d in dists} | set(opt.get("variables", {}))
    _check_truck(truck, metrics, varied)
    return Study(source, truck["preset"], truck["params"], load_cases, tuple(grids),
                 tuple(dists), method, n, seed, chunk, tuple(metrics), road, speed, exposure,
                 tuple(cons), opt, truck["vehicle"], chunk_auto=st.get("chunk_size") == "auto")


def _is_entry(v) -> bool:
    return isinstance(v, dict) and any(k in v for k in ("grid", "values", "distribution"))


def _flat(table: dict, leaf, prefix: str = "") -> dict:
    """A table whose keys may be dotted TOML paths (``rear_bogie.axle1.spring.k = {...}``
    nests tables) as one level of dotted names; ``leaf`` tells an entry from a group."""
    out = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and not leaf(v) and v:
            out.update(_flat(v, leaf, f"{name}."))
        else:
            out[name] = v
    return out


AUTO_CHUNK = 256
"""The chunk size an "auto" study has until a sweep measures its cases' cost."""


def _study_table(st: dict, base_dir):
    _unknown(st, ("name", "preset", "params", "vehicle", "load_cases", "chunk_size", "seed"),
             "[study]")
    truck = _truck(st, base_dir)
    loads = st.get("load_cases", [])
    if not isinstance(loads, list) or not all(isinstance(x, str) for x in loads):
        raise StudyError(f"[study] load_cases = {loads!r}; accepted: a list of names")
    cases = LOAD_CASES if truck["spec"] is None else Vehicle.load_case_names(truck["spec"])
    for x in loads:
        if x not in cases:
            raise StudyError(f"[study] load case {x!r}{suggest(x, cases)} is unknown; "
                             f"accepted: {', '.join(cases) or 'none (no payload)'}")
    chunk = st.get("chunk_size", 256)
    if chunk == "auto":
        chunk = AUTO_CHUNK
    elif isinstance(chunk, bool) or not isinstance(chunk, int) or not 1 <= chunk <= 100_000:
        raise StudyError(f"[study] chunk_size = {chunk!r}; accepted: 1 to 100000 cases, or "
                         "\"auto\" (sized from a case's measured cost when the sweep starts)")
    seed = st.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise StudyError(f"[study] seed = {seed!r}; accepted: a whole number >= 0")
    return truck, tuple(loads) or ("as-given",), chunk, seed


def _truck(st: dict, base_dir) -> dict:
    """The study's truck: a preset, a parameter file or a vehicle (name or file), one of
    them; ``spec``: the vehicle's description (None for the half-car)."""
    preset, params_path, vehicle = st.get("preset"), st.get("params"), st.get("vehicle")
    given = [k for k, v in (("preset", preset), ("params", params_path),
                            ("vehicle", vehicle)) if v is not None]
    if len(given) > 1:
        raise StudyError(f"[study] gives {' and '.join(given)}; accepted: one truck (preset, "
                         "params or vehicle)")
    for key, v in (("preset", preset), ("params", params_path), ("vehicle", vehicle)):
        if v is not None and (not isinstance(v, str) or not v):
            raise StudyError(f"[study] {key} = {v!r}; accepted: a non-empty name or path")
    spec = None
    if vehicle is not None:
        if vehicle not in SHIPPED and vehicle.lower().endswith(".toml"):
            vehicle = str((base_dir or Path(".")) / vehicle)
        try:
            spec = vehicle_spec(vehicle)
        except MixervibError as exc:
            raise StudyError(f"[study] vehicle: {exc}") from None
    if params_path is not None:
        params_path = str((base_dir or Path(".")) / params_path)
    if not given:
        preset = "typical"
    if preset is not None and preset not in preset_names():
        raise StudyError(f"[study] preset = {preset!r}{suggest(preset, preset_names())}; "
                         f"accepted: {', '.join(preset_names())}")
    return {"preset": preset, "params": params_path, "vehicle": vehicle, "spec": spec}


def _sampling_table(samp: dict):
    _unknown(samp, ("method", "n"), "[sampling]")
    method = samp.get("method", "lhs")
    if method not in SAMPLING:
        raise StudyError(f"[sampling] method = {method!r}; accepted: {', '.join(SAMPLING)}")
    n = samp.get("n", 1)
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 10_000_000:
        raise StudyError(f"[sampling] n = {n!r}; accepted: 1 to 10000000 samples")
    return method, n


def _parameters_table(spec, params: dict, known):
    if not params:
        raise StudyError("[parameters] is empty; accepted: at least one parameter to vary")
    grids, dists = [], []
    which = ("the truck's parameters (mixervib params)" if spec is None else
             f"the dotted names of {spec.name} (mixervib params --vehicle)")
    for name, entry in params.items():
        if name not in known:
            raise StudyError(f"parameters.{name}: unknown parameter{suggest(name, known)}; "
                             f"accepted: {which} or {', '.join(CONTROL_PARAMETERS)}")
        if not isinstance(entry, dict):
            raise StudyError(f"parameters.{name} must be a table such as "
                             "{ grid = [a, b], num = 5 }")
        kinds = [k for k in ("grid", "values", "distribution") if k in entry]
        if len(kinds) != 1:
            raise StudyError(f"parameters.{name}: give exactly one of grid, values, "
                             "distribution")
        allowed = {"grid": ("grid", "num", "spacing"), "values": ("values",),
                   "distribution": ("distribution", "relative", "mean", "std", "median",
                                    "sigma", "low", "high")}[kinds[0]]
        _unknown(entry, allowed, f"parameters.{name}")
        if kinds[0] == "distribution":
            dists.append(_distribution(spec, name, entry))
        else:
            grids.append(_grid(spec, name, entry))
    return grids, dists


def _analyses_table(an: dict) -> list:
    _unknown(an, ("metrics",), "[analyses]")
    metrics = an.get("metrics", ["modes", "transmissibility"])
    if not isinstance(metrics, list) or not metrics:
        raise StudyError(f"[analyses] metrics = {metrics!r}; accepted: a non-empty list of "
                         f"{', '.join(METRIC_GROUPS)}")
    for m in metrics:
        if m not in METRIC_GROUPS:
            raise StudyError(f"[analyses] metric {m!r}{suggest(m, METRIC_GROUPS)} is unknown"
                             f"; accepted: {', '.join(METRIC_GROUPS)}")
    return metrics


def _ride_table(ride: dict):
    _unknown(ride, ("road_class", "speed_kmh", "exposure_h"), "[ride]")
    road = ride.get("road_class", "C")
    if road not in ROAD_CLASSES:
        raise StudyError(f"[ride] road_class = {road!r}; accepted: A to H")
    speed = _number("[ride] speed_kmh", ride.get("speed_kmh", 60.0), positive=True)
    if not 1 <= speed <= 120:
        raise StudyError(f"[ride] speed_kmh = {speed:g}; accepted: 1 to 120 km/h")
    exposure = _number("[ride] exposure_h", ride.get("exposure_h", 8.0), positive=True)
    if exposure > 24:
        raise StudyError(f"[ride] exposure_h = {exposure:g}; accepted: 0 < h <= 24")
    return road, speed, exposure


def _constraints(raw, columns) -> list:
    if not isinstance(raw, list):
        raise StudyError("constraints must be an array of tables: [[constraints]]")
    cons = []
    for c in raw:
        _unknown(c, ("metric", "max", "min"), "[[constraints]]")
        m = c.get("metric")
        if m not in columns:
            raise StudyError(f"[[constraints]] metric = {m!r}{suggest(str(m), columns)} is "
                             "not recorded by the chosen analyses; accepted: "
                             f"{', '.join(sorted(columns))}")
        if ("max" in c) == ("min" in c):
            raise StudyError(f"[[constraints]] {m}: give exactly one of max, min")
        lim = "max" if "max" in c else "min"
        cons.append(Constraint(m, **{lim: _number(f"[[constraints]] {m}.{lim}", c[lim])}))
    return cons


def _check_truck(truck: dict, metrics, varied) -> None:
    """The truck loads, and the batched loop can analyse what the study asks of it."""

    try:
        model = (Vehicle(truck["spec"]) if truck["spec"] is not None else
                 HalfCar(load_params(preset=truck["preset"], path=truck["params"])))
    except MixervibError as exc:
        raise StudyError(f"[study]: {exc}") from None
    lay = layout_of(model)
    if not lay.actuated and ("iff" in metrics or "iff_gain" in varied):
        raise StudyError(f"[study]: {truck['vehicle']} has no seat actuator (seat_actuator "
                         "and seat_leg_force); accepted: a seat suspension with actuator = "
                         "true for iff and iff_gain")
    if "nonlinear" in metrics and truck["spec"] is None:
        raise StudyError("[analyses] nonlinear needs a vehicle file's elements (stops, "
                         "dampers, leaf friction); accepted: [study] vehicle = ... "
                         "(typical-halfcar is the typical preset's)")
    if "ride" in metrics and lay.spatial:
        info = truck["spec"].info if truck["spec"] is not None else {}
        tracks = sorted(n for n in varied if n in info
                        and info[n].quantity in ("track", "lateral"))
        if tracks:
            raise StudyError(f"[study]: a ride study of a spatial vehicle varies {tracks[0]};"
                             " accepted: track widths and lateral positions fixed (the two "
                             "tracks' coherence is the vehicle's)")


def _check_optimise(spec, opt: dict, columns, known) -> dict:
    _unknown(opt, ("objective", "statistic", "quantile", "variables", "maxiter"),
             "[optimise]")
    obj = opt.get("objective")
    if obj not in columns:
        raise StudyError(f"[optimise] objective = {obj!r}; accepted: one of the recorded "
                         f"metrics ({', '.join(sorted(columns))})")
    stat = opt.get("statistic", "mean")
    if stat not in ("mean", "quantile", "max"):
        raise StudyError(f"[optimise] statistic = {stat!r}; accepted: mean, quantile, max")
    q = _number("[optimise] quantile", opt.get("quantile", 0.9))
    if not 0 < q < 1:
        raise StudyError(f"[optimise] quantile = {q:g}; accepted: 0 < q < 1")
    variables = opt.get("variables", {})
    if isinstance(variables, dict):
        variables = _flat(variables, lambda v: not isinstance(v, dict))
    if not isinstance(variables, dict) or not variables:
        raise StudyError("[optimise] variables is empty; accepted: { name = [low, high] }")
    out = {}
    for name, b in variables.items():
        if name not in known:
            raise StudyError(f"[optimise] variables.{name}: unknown parameter"
                             f"{suggest(name, known)}")
        if not (isinstance(b, list) and len(b) == 2):
            raise StudyError(f"[optimise] variables.{name} = {b!r}; accepted: [low, high]")
        lo, hi = (_number(f"[optimise] variables.{name}", v) for v in b)
        if not lo < hi:
            raise StudyError(f"[optimise] variables.{name} = {b!r} is an empty range; "
                             "accepted: low < high")
        _check_range(spec, name, (lo, hi), f"[optimise] variables.{name}")
        out[name] = [lo, hi]
    maxiter = opt.get("maxiter", 60)
    if isinstance(maxiter, bool) or not isinstance(maxiter, int) or maxiter < 1:
        raise StudyError(f"[optimise] maxiter = {maxiter!r}; accepted: a whole number >= 1")
    return {"objective": obj, "statistic": stat, "quantile": q, "variables": out,
            "maxiter": maxiter}


def read_study(path: str | Path, *, vehicle: str | None = None) -> Study:
    """Read and check a study file (one :class:`StudyError` line on any problem);
    ``vehicle`` replaces the truck it names (see :func:`parse_study`)."""

    p = Path(path)
    return parse_study(read_text_file(p, "study file", StudyError), str(p), p.parent,
                       vehicle=vehicle)
