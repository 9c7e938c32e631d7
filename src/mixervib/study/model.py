"""The study as data: grids, distributions, constraints and the Study that crosses them
into cases (the file format is :mod:`mixervib.study.parser`'s)."""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from mixervib.errors import MixervibError
from mixervib.params.io import load_params
from mixervib.params.loading import load_case
from mixervib.study.catalogue import METRIC_COLUMNS
from mixervib.vehicles.catalogue import vehicle_spec
from mixervib.vehicles.halfcar import HalfCar
from mixervib.vehicles.vehicle import Vehicle


@functools.lru_cache(maxsize=8)
def _base_params(preset, params_path, stamp):
    """The study's parameter set, parsed once per process (and file version): every
    chunk of a sweep starts from it."""

    return load_params(preset=preset, path=params_path)


@functools.lru_cache(maxsize=8)
def _vehicle_spec(source, stamp):
    """The study's vehicle description, read once per process (and file version)."""
    return vehicle_spec(source)


@functools.lru_cache(maxsize=16)
def _model(preset, params_path, vehicle, stamp, case):
    """One model per truck and load case, so that every chunk of a study reuses its
    symbolic assembly."""
    if vehicle is not None:
        return Vehicle(_vehicle_spec(vehicle, stamp),
                       load_case=None if case == "as-given" else case)
    base = _base_params(preset, params_path, stamp)
    return HalfCar(base if case == "as-given" else load_case(base, case))


def _stamp(path):
    """A file's modification time (None for a shipped name): an edited file is read
    again."""
    if path is None:
        return None
    try:
        return Path(path).stat().st_mtime_ns
    except OSError:
        return None  # the reader reports the missing file


class StudyError(MixervibError, ValueError):
    """A study file that cannot be run as written."""


@dataclass(frozen=True)
class Grid:
    """Values a design parameter takes, crossed with the other grids."""

    name: str
    values: tuple[float, ...]


@dataclass(frozen=True)
class Distribution:
    """A scattered parameter: ``kind`` with its numbers, truncated to [low, high].

    ``relative``: uniform in (1 +- relative) x the truck's value (after the load case);
    relative >= 1 can reach values the parameter may not take: those cases are recorded
    as invalid.
    Otherwise ``uniform`` (low, high), ``normal`` (mean, std), ``lognormal`` (median,
    sigma of the logarithm), each cut to [low, high] by inverse-CDF sampling.
    """

    name: str
    kind: str
    a: float = 0.0
    b: float = 0.0
    low: float = -math.inf
    high: float = math.inf
    relative: float | None = None

    def sample(self, unit: np.ndarray, base: float | None = None) -> np.ndarray:
        """Values for uniform numbers ``unit`` in (0, 1) (a random or LHS column)."""
        from scipy import stats

        if self.relative is not None:
            return base * (1.0 + self.relative * (2.0 * unit - 1.0))
        if self.kind == "uniform":
            return self.low + (self.high - self.low) * unit
        dist = (stats.norm(self.a, self.b) if self.kind == "normal"
                else stats.lognorm(self.b, scale=self.a))
        lo, hi = dist.cdf(self.low), dist.cdf(self.high)
        return dist.ppf(lo + (hi - lo) * unit)


@dataclass(frozen=True)
class Constraint:
    metric: str
    max: float | None = None
    min: float | None = None

    def margin(self, value):
        """Distance to the limit, positive when met (units of the metric)."""
        return (self.max - value) if self.max is not None else (value - self.min)


@dataclass(frozen=True)
class Study:
    """A validated design study (see the module docstring)."""

    source: str
    preset: str | None
    params_path: str | None
    load_cases: tuple[str, ...]
    grids: tuple[Grid, ...]
    distributions: tuple[Distribution, ...]
    sampling: str
    n_samples: int
    seed: int
    chunk_size: int
    metrics: tuple[str, ...]
    road_class: str
    speed_kmh: float
    exposure_h: float
    constraints: tuple[Constraint, ...]
    optimise: dict = field(default_factory=dict)
    vehicle: str | None = None  # a shipped vehicle's name or a vehicle file's path
    chunk_auto: bool = False  # chunk_size = "auto": sized at run time from a case's cost

    @property
    def n_design(self) -> int:
        return int(np.prod([len(g.values) for g in self.grids])) if self.grids else 1

    @property
    def n_cases(self) -> int:
        return self.n_design * len(self.load_cases) * (self.n_samples if self.distributions
                                                       else 1)

    @property
    def n_chunks(self) -> int:
        return -(-self.n_cases // self.chunk_size)

    @property
    def input_columns(self) -> tuple[str, ...]:
        return (tuple(g.name for g in self.grids) + ("load_case",)
                + tuple(d.name for d in self.distributions))

    @property
    def metric_columns(self) -> tuple[str, ...]:
        cols = [c for m in self.metrics for c in METRIC_COLUMNS[m]]
        cols += [f"margin_{c.metric}" for c in self.constraints]
        return tuple(cols) + (("feasible",) if self.constraints else ())

    def base_params(self):
        """The half-car study's parameter set (as given, before any load case)."""
        return _base_params(self.preset, self.params_path, _stamp(self.params_path))

    def model(self, case: str = "as-given"):
        """The truck of the study at load case ``case``: a HalfCar, or the Vehicle of the
        study's vehicle file."""
        path = self.vehicle if self.vehicle and self.vehicle.endswith(".toml") \
            else self.params_path
        return _model(self.preset, self.params_path, self.vehicle, _stamp(path), case)

    @property
    def truck(self) -> str:
        """What the study runs on, as printed: the vehicle, the preset or the file."""
        return self.vehicle or self.preset or str(self.params_path)

    def digest(self) -> str:
        """A hash of everything that decides the results (not of the file's layout)."""
        return self._digest

    @functools.cached_property
    def _digest(self) -> str:  # a frozen study: computed once (every chunk asks)
        d = self.to_dict()
        d.pop("source")
        if self.chunk_auto:  # the measured size is the run's, not the study's
            d["chunk_size"] = "auto"
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    def to_dict(self) -> dict:
        d = asdict(self)
        if d["vehicle"] is None:  # the half-car studies keep their digests
            d.pop("vehicle")
        if not d["chunk_auto"]:  # and so do the studies of a fixed chunk size
            d.pop("chunk_auto")
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Study:
        return cls(**{**d, "load_cases": tuple(d["load_cases"]),
                      "grids": tuple(Grid(g["name"], tuple(g["values"])) for g in d["grids"]),
                      "distributions": tuple(Distribution(**x) for x in d["distributions"]),
                      "metrics": tuple(d["metrics"]),
                      "constraints": tuple(Constraint(**c) for c in d["constraints"])})

    # --- the cases ----------------------------------------------------------------------
    def unit_samples(self) -> np.ndarray:
        """(n_samples, n_distributions) uniform numbers, random or Latin hypercube."""
        k = len(self.distributions)
        if not k:
            return np.zeros((1, 0))
        if self.sampling == "lhs":
            from scipy.stats import qmc

            return qmc.LatinHypercube(d=k, seed=np.random.default_rng(self.seed)).random(
                self.n_samples)
        return np.random.default_rng(self.seed).random((self.n_samples, k))

    def case_table(self, cases: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Inputs of ``cases`` (all by default): design values, load case, the unit
        samples (``u_<name>``) of the distributions, in case order.

        Case index = ((design point) x load cases + load case) x samples + sample.
        """
        idx = np.arange(self.n_cases) if cases is None else np.asarray(cases)
        n_s = self.n_samples if self.distributions else 1
        n_l = len(self.load_cases)
        sample, rest = idx % n_s, idx // n_s
        load, design = rest % n_l, rest // n_l
        table: dict[str, np.ndarray] = {"case": idx.astype(np.int64)}
        sizes = [len(g.values) for g in self.grids]
        digits = np.unravel_index(design, sizes) if sizes else ()
        for g, d in zip(self.grids, digits, strict=True):
            table[g.name] = np.asarray(g.values, dtype=float)[d]
        table["load_case"] = np.asarray(self.load_cases, dtype=object)[load]
        units = self.unit_samples()
        for j, dist in enumerate(self.distributions):
            table[f"u_{dist.name}"] = units[sample, j]
        return table
