"""Measured vibration: ``mixervib comfort FILE``."""

from __future__ import annotations

from mixervib.cli.common import emit, save_plot
from mixervib.cli.model import plot_option
from mixervib.cli.options import in_file, number
from mixervib.errors import AnalysisInputError

RATE_HZ = (1.0, 1.0e6)
CALIBRATION = (1.0e-12, 1.0e12)


def _channels(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [n.strip() for n in text.split(",")]
    if not all(names) or len(set(names)) != len(names):
        raise AnalysisInputError(f"--channels {text!r}; accepted: distinct channel names "
                                 "separated by commas, seat_z,floor_z")
    return names


def cmd_comfort(args):
    from mixervib.comfort.measured import measured_comfort
    from mixervib.comfort.records import read_record

    record = read_record(args.file, rate_hz=args.rate, calibration=args.calibration,
                         channels=_channels(args.channels))
    result = measured_comfort(record, exposure_h=args.exposure_h, start_s=args.start,
                              seat=args.seat, floor=args.floor)
    d = result.to_dict()
    d["plot"] = save_plot(result.plot(), args.plot) if args.plot else None
    emit(args, d, result.summary())


def register(add):
    from mixervib.comfort.records import SUFFIXES

    p = add("comfort", cmd_comfort, "ride comfort of a measured record (CSV, UFF dataset 58, "
            "WAV): a_w, VDV, MTVV, A(8), SEAT, ISO 2631-5", model=False)
    in_file(p, "file", what="FILE", suffixes=SUFFIXES, metavar="FILE",
            help="the record: CSV with a header row (t in s, then x, y, z or seat_z, "
                 "floor_z, ... in m/s^2; a unit in brackets, [g] or [mm/s^2], converts), "
                 "universal file dataset 58, or WAV")
    number(p, "--rate", unit="Hz", default=None, lo=RATE_HZ[0], hi=RATE_HZ[1],
           default_text="the file's t column", help="the sampling rate of a CSV without t")
    number(p, "--calibration", unit="m/s^2 per unit", default=None, lo=CALIBRATION[0],
           hi=CALIBRATION[1], default_text="none (needed for WAV)",
           help="a WAV file's m/s^2 per unit of its stored sample")
    p.add_argument("--channels", default=None, metavar="NAMES",
                   help="a WAV file's channel names in order, seat_z,floor_z [default: z for "
                        "one channel]")
    number(p, "--start", unit="s", default=None, lo=-1.0e9, hi=1.0e9,
           default_text="the first sample",
           help="analyse from this time on (the weighting filters run over the whole record)")
    number(p, "--exposure-h", unit="h", default=8.0, lo=0.0, hi=24.0, lo_open=True,
           help="hours a day for A(8), the daily VDV and the daily spinal dose")
    p.add_argument("--seat", default="seat", metavar="LOCATION",
                   help="the location judged for exposure and the spinal dose, and SEAT's "
                        "numerator [default: seat]")
    p.add_argument("--floor", default="floor", metavar="LOCATION",
                   help="SEAT's denominator: the floor under the seat [default: floor]")
    plot_option(p, "weighted records, running r.m.s. and one-third-octave spectrum")
