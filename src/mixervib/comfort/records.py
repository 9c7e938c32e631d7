"""Measured accelerations from files: CSV, universal file dataset 58, WAV.

Every reader returns a :class:`Record`: evenly sampled channels in m/s^2, named
``<location>_<axis>`` (``seat_z``, ``floor_x``; bare ``x``, ``y``, ``z`` for a file of one
location, which is taken as the seat). A file that cannot be analysed gets one
:class:`~mixervib.errors.AnalysisInputError` line naming what is wrong and what is
accepted, before any analysis; what can be analysed but may mislead (a clipped channel)
gets a :class:`~mixervib.errors.MeasurementWarning`.

- **CSV**: a header row, then one row a sample, comma separated. A time column ``t`` in s
  (evenly spaced) or ``rate_hz``; the other columns are channels, each name optionally
  followed by its unit in brackets: ``seat_z [m/s^2]``, ``floor_z (g)``. Units: m/s^2
  (default), mm/s^2, g (9.80665 m/s^2).
- **UFF** (``.uff``, ``.unv``): dataset 58 records of a time response (function type 1),
  through ``pyuff``; a record's channel is its ID line 1 if that is a channel name, else
  its response entity and direction (``seat`` and +Z: ``seat_z``); its unit from the
  ordinate's axis label (m/s^2, mm/s^2 or g).
- **WAV**: a calibration factor (m/s^2 per unit of the stored sample) and channel names
  (``seat_z,floor_z``; one channel defaults to ``z``).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mixervib.errors import AnalysisInputError, MeasurementWarning, suggest
from mixervib.files import atomic_write, check_input_file
from mixervib.vehicles.base import G_STANDARD

G_M_S2 = G_STANDARD
UNITS = {"m/s^2": 1.0, "m/s2": 1.0, "m/s**2": 1.0, "m s^-2": 1.0, "mm/s^2": 1e-3,
         "mm/s2": 1e-3, "g": G_M_S2}
"""Accepted units of acceleration and their factor to m/s^2."""
SUFFIXES = (".csv", ".uff", ".unv", ".wav")
AXES = ("x", "y", "z")
STEP_TOLERANCE = 0.01
"""A time column is evenly sampled when every step is within 1 % of the mean step (the
rounding of printed times; a dropped sample is a 100 % step)."""
CLIP_RUN = 3
"""Consecutive samples at a channel's extreme value that suggest a clipped signal."""
_NAME = re.compile(r"^(?:(?P<loc>[a-z][a-z0-9]*(?:_[a-z0-9]+)*)_)?(?P<axis>[xyz])$")


@dataclass(frozen=True, eq=False)
class Record:
    """Evenly sampled accelerations: ``channels[name]`` in m/s^2 at ``fs_hz``, the first
    sample at ``t0_s``."""

    fs_hz: float
    channels: dict
    t0_s: float = 0.0
    source: str = ""

    @property
    def n_samples(self) -> int:
        return next(iter(self.channels.values())).size

    @property
    def duration_s(self) -> float:
        return self.n_samples / self.fs_hz

    def t(self) -> np.ndarray:
        return self.t0_s + np.arange(self.n_samples) / self.fs_hz

    def channel_names(self) -> dict[str, dict[str, str]]:
        """{location: {axis: channel name}}; bare axes are the seat's."""
        out: dict[str, dict[str, str]] = {}
        for name in self.channels:
            m = _NAME.match(name)
            loc = m.group("loc") or "seat"
            if m.group("axis") in out.get(loc, {}):
                raise AnalysisInputError(f"{self.source}: channels {out[loc][m.group('axis')]} "
                                         f"and {name} are the same axis of the {loc}; "
                                         "accepted: one channel an axis")
            out.setdefault(loc, {})[m.group("axis")] = name
        return out


def channel_name(name: str, what: str) -> str:
    """``name`` if it is ``x``, ``y``, ``z`` or ``<location>_<axis>``, else one line."""
    if not _NAME.match(name):
        raise AnalysisInputError(
            f"{what} {name!r} is not a channel name; accepted: x, y or z for one location, "
            "or LOCATION_AXIS such as seat_z, floor_x (lower case, axis x, y or z)")
    return name


def unit_factor(unit: str, what: str) -> float:
    """The factor from ``unit`` to m/s^2, or one line naming the unit."""
    key = unit.strip().replace("²", "^2").replace(" ", "").lower()
    key = {"m/s^2": "m/s^2", "ms^-2": "m s^-2"}.get(key, key)
    if key not in UNITS:
        raise AnalysisInputError(f"{what}: unit {unit!r} cannot be read{suggest(key, UNITS)}; "
                                 "accepted: m/s^2, mm/s^2, g")
    return UNITS[key]


def _split_header(cell: str, what: str) -> tuple[str, float]:
    m = re.match(r"^\s*([^\[\(]*?)\s*(?:[\[\(]\s*([^\]\)]*)\s*[\]\)])?\s*$", cell)
    name, unit = (m.group(1), m.group(2)) if m else (cell.strip(), None)
    return name, 1.0 if unit is None or name == "t" else unit_factor(unit, f"{what} {name!r}")


def _rows(path: Path, n_cols: int) -> np.ndarray:
    """The numbers after the header, or one line naming the first row that is not."""
    try:
        return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=float,
                          encoding="utf-8-sig")
    except ValueError:
        pass
    with open(path, encoding="utf-8", errors="replace") as fh:
        next(fh)
        for k, line in enumerate(fh, start=2):
            cells = line.strip().split(",")
            if not line.strip():
                continue
            try:
                if len(cells) != n_cols:
                    raise ValueError
                [float(c) for c in cells]
            except ValueError:
                raise AnalysisInputError(
                    f"{path.name}, line {k}: {line.strip()[:60]!r} is not {n_cols} numbers; "
                    "accepted: one number a column on every row") from None
    raise AnalysisInputError(f"{path.name}: cannot be read as numbers; accepted: CSV rows")


def _even_rate(t: np.ndarray, name: str) -> float:
    """The sampling rate of the time column, or one line where it is not even (file lines:
    the header is line 1, the first sample line 2)."""
    if t.size < 2:
        raise AnalysisInputError(f"{name}: {t.size} sample; accepted: at least two")
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise AnalysisInputError(f"{name}: t does not increase at line {k + 3} ({t[k + 1]!r} "
                                 f"after {t[k]!r}); accepted: increasing, evenly spaced times "
                                 "in s")
    nominal = float(np.median(steps))
    bad = np.abs(steps - nominal) > STEP_TOLERANCE * nominal
    if np.any(bad):
        k = int(np.argmax(bad))
        raise AnalysisInputError(
            f"{name}: uneven sampling, a step of {steps[k]:.6g} s at line {k + 3} against "
            f"{nominal:.6g} s elsewhere; accepted: a constant step (resample the record, or "
            "give the rate with --rate and no t column)")
    return (t.size - 1) / (t[-1] - t[0])


def read_csv(path, *, rate_hz: float | None = None) -> Record:
    """A CSV record (see the module's text)."""
    path = Path(path)
    with open(path, encoding="utf-8-sig", errors="replace") as fh:  # a spreadsheet's BOM
        header = fh.readline().strip()
    if not header:
        raise AnalysisInputError(f"{path.name} is empty; accepted: a header row, then rows")
    if ";" in header and "," not in header:
        raise AnalysisInputError(f"{path.name}: columns separated by ';'; accepted: commas "
                                 "(and a point as the decimal mark)")
    parsed = [_split_header(c, path.name) for c in header.split(",")]
    names = [n for n, _ in parsed]
    if any(n.replace(".", "", 1).replace("-", "", 1).isdigit() for n in names):
        raise AnalysisInputError(f"{path.name}: the first row {header[:60]!r} is not a header; "
                                 "accepted: a header row of column names (t, seat_z, ...)")
    data = _rows(path, len(names))
    if data.shape[1] != len(names):
        raise AnalysisInputError(f"{path.name}: {data.shape[1]} columns of numbers under "
                                 f"{len(names)} names; accepted: one name a column")
    columns = dict(zip(names, data.T, strict=True))
    if len(columns) != len(names):
        raise AnalysisInputError(f"{path.name}: a column name is repeated; accepted: unique")
    if "t" in columns and rate_hz is not None:
        raise AnalysisInputError(f"--rate {rate_hz:g} and a t column in {path.name}; accepted: "
                                 "one of them")
    if "t" not in columns and rate_hz is None:
        timeish = [n for n in names if n.lower() in ("time", "t_s", "time_s", "zeit", "temps")]
        hint = f" (rename {timeish[0]} to t)" if timeish else suggest("t", names)
        raise AnalysisInputError(f"{path.name} has no time column t{hint}; accepted: a column "
                                 "t in s, or the sampling rate with --rate HZ")
    t = columns.pop("t", None)
    fs = _even_rate(t, path.name) if t is not None else float(rate_hz)
    factors = dict(parsed)
    channels = {channel_name(n, f"{path.name}: column"): a * factors[n]
                for n, a in columns.items()}
    return _record(channels, fs, 0.0 if t is None else float(t[0]), path.name)


def _record(channels: dict, fs_hz: float, t0_s: float, source: str) -> Record:
    """The record after the checks every format shares: channels, finite samples,
    clipping (a warning)."""
    if not channels:
        raise AnalysisInputError(f"{source} has no acceleration channel; accepted: at least "
                                 "one column such as z or seat_z")
    if not (math.isfinite(fs_hz) and fs_hz > 0):
        raise AnalysisInputError(f"{source}: sampling rate {fs_hz!r} Hz; accepted: above 0")
    sizes = {a.size for a in channels.values()}
    if len(sizes) != 1 or min(sizes) < 2:
        raise AnalysisInputError(f"{source}: channels of {sorted(sizes)} samples; accepted: "
                                 "channels of the same length, at least two samples")
    for name, a in channels.items():
        if not np.all(np.isfinite(a)):
            k = int(np.argmax(~np.isfinite(a)))
            raise AnalysisInputError(f"{source}: channel {name} has a non-finite sample (NaN "
                                     f"or infinite) at sample {k}; accepted: finite numbers "
                                     "(cut or repair the record)")
    record = Record(float(fs_hz), {k: np.ascontiguousarray(v, dtype=float)
                                   for k, v in channels.items()}, t0_s, source)
    record.channel_names()  # two channels of one axis: refused here
    for name, a in channels.items():
        _warn_if_clipped(name, a, source)
    return record


def _warn_if_clipped(name: str, a: np.ndarray, source: str) -> None:
    peak = float(np.max(np.abs(a)))
    if peak == 0.0:
        return
    at = np.abs(a) >= peak
    # runs of consecutive samples at the extreme value
    edges = np.diff(np.concatenate([[0], at.astype(np.int8), [0]]))
    runs = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    if runs.size and runs.max() >= CLIP_RUN:
        warnings.warn(f"{source}: channel {name} stays at its extreme {peak:.4g} m/s^2 for "
                      f"{int(runs.max())} samples in a row: the logger may have clipped it, "
                      "and the peaks, VDV and doses would then be too low",
                      MeasurementWarning, stacklevel=3)


_DIRECTIONS = {1: "x", 2: "y", 3: "z", -1: "x", -2: "y", -3: "z"}


def _uff_channel(ds: dict, source: str) -> tuple[str, np.ndarray, float, float]:
    """One dataset 58 record: (channel, samples in m/s^2, rate, start time)."""
    label = str(ds.get("id1", "")).strip()
    if not _NAME.match(label):
        entity = str(ds.get("rsp_ent_name", "")).strip().lower()
        axis = _DIRECTIONS.get(int(ds.get("rsp_dir", 0)))
        if axis is None or not entity or entity == "none":
            raise AnalysisInputError(
                f"{source}: a dataset 58 record ({label!r}) names no channel; accepted: ID "
                "line 1 a channel name (seat_z), or a response entity and direction 1-3")
        label = channel_name(f"{entity}_{axis}", f"{source}: channel")
    if int(ds.get("func_type", 1)) != 1:
        raise AnalysisInputError(f"{source}: record {label} is function type "
                                 f"{ds.get('func_type')}; accepted: 1 (a time response)")
    if int(ds.get("abscissa_spacing", 1)) != 1:
        raise AnalysisInputError(f"{source}: record {label} is unevenly sampled; accepted: "
                                 "even abscissa spacing")
    unit = str(ds.get("ordinate_axis_units_lab", "")).strip()
    if unit.upper() in ("", "NONE"):
        warnings.warn(f"{source}: record {label} names no unit; taken as m/s^2",
                      MeasurementWarning, stacklevel=3)
        unit = "m/s^2"
    factor = unit_factor(unit, f"{source}: record {label}")
    dt = float(ds["abscissa_inc"])
    if not dt > 0:
        raise AnalysisInputError(f"{source}: record {label} has a step of {dt!r} s; accepted: "
                                 "above 0")
    data = np.real(np.asarray(ds["data"], dtype=complex if np.iscomplexobj(ds["data"])
                              else float))
    return label, data * factor, 1.0 / dt, float(ds.get("abscissa_min", 0.0))


def read_uff(path) -> Record:
    """The dataset 58 time records of a universal file (through pyuff)."""
    try:
        import pyuff
    except ImportError:
        raise AnalysisInputError("universal files are read through pyuff: pip install "
                                 "'mixervib[measure]'") from None
    path = Path(path)
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # noqa: BLE001 - pyuff raises many types for a bad file
        raise AnalysisInputError(f"{path.name} is not a readable universal file "
                                 f"({exc.__class__.__name__}); accepted: UFF with dataset 58 "
                                 "records") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    records = [s for s in sets if int(s.get("type", 0)) == 58]
    if not records:
        raise AnalysisInputError(f"{path.name} has no dataset 58 record; accepted: time "
                                 "records as dataset 58")
    channels, rates, starts = {}, set(), set()
    for ds in records:
        name, data, fs, t0 = _uff_channel(ds, path.name)
        if name in channels:
            raise AnalysisInputError(f"{path.name}: channel {name} twice; accepted: one "
                                     "record a channel")
        channels[name] = data
        rates.add(round(fs, 9))
        starts.add(t0)
    if len(rates) != 1:
        raise AnalysisInputError(f"{path.name}: records sampled at {sorted(rates)} Hz; "
                                 "accepted: one rate for all")
    return _record(channels, rates.pop(), min(starts), path.name)


def read_wav(path, *, calibration: float | None, channels: list[str] | None = None) -> Record:
    """A WAV file's channels times ``calibration`` (m/s^2 per unit of the stored sample)."""
    from scipy.io import wavfile

    path = Path(path)
    if calibration is None:
        raise AnalysisInputError(f"{path.name}: a WAV file needs --calibration (m/s^2 per "
                                 "unit of the stored sample)")
    try:
        fs, data = wavfile.read(path)
    except (ValueError, OSError) as exc:
        raise AnalysisInputError(f"{path.name} is not a readable WAV file ({exc}); accepted: "
                                 "PCM or float WAV") from None
    data = data.reshape(data.shape[0], -1).astype(float)
    names = channels or (["z"] if data.shape[1] == 1 else None)
    if names is None or len(names) != data.shape[1]:
        raise AnalysisInputError(
            f"{path.name} has {data.shape[1]} channels; accepted: --channels naming each "
            "(seat_z,floor_z)" + ("" if names is None else f", not {len(names)} names"))
    chans = {channel_name(n, "--channels"): data[:, k] * calibration
             for k, n in enumerate(names)}
    return _record(chans, float(fs), 0.0, path.name)


def read_record(path, *, rate_hz: float | None = None, calibration: float | None = None,
                channels: list[str] | None = None) -> Record:
    """The record in ``path`` by its suffix: .csv, .uff or .unv, .wav."""
    p = check_input_file(path, "FILE", suffixes=SUFFIXES)
    suffix = p.suffix.lower()
    if suffix != ".wav" and (calibration is not None or channels):
        raise AnalysisInputError("--calibration and --channels are for WAV files; a "
                                 f"{suffix} file carries its units and names")
    if suffix != ".csv" and rate_hz is not None:
        raise AnalysisInputError(f"--rate is for CSV files without a t column; a {suffix} "
                                 "file carries its rate")
    if suffix == ".csv":
        return read_csv(p, rate_hz=rate_hz)
    if suffix == ".wav":
        return read_wav(p, calibration=calibration, channels=channels)
    return read_uff(p)


def write_csv(path, t_s: np.ndarray, channels: dict) -> Path:
    """A record as :func:`read_csv` reads it: ``t`` then each channel in m/s^2, every
    number to its last digit (atomically)."""
    names = list(channels)
    table = np.column_stack([t_s] + [channels[n] for n in names])
    header = ",".join(["t"] + [f"{channel_name(n, 'channel')} [m/s^2]" for n in names])

    def write(fh):
        np.savetxt(fh, table, delimiter=",", header=header, comments="", fmt="%.17g")

    return atomic_write(path, write)
