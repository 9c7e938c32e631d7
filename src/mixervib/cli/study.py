"""``sweep``, ``optimise`` and ``sweep-report``: design studies from a TOML file."""

from __future__ import annotations

import sys

from mixervib.cli.common import emit, vehicle_source, wrote
from mixervib.cli.options import flag, in_file, number, out_dir, out_file


def _study(args):
    from mixervib.study.spec import read_study

    return read_study(args.study, vehicle=getattr(args, "vehicle", None))


def _truck(study) -> dict:
    """What the study ran on, for the JSON: its preset (as before), and its vehicle."""
    return {"preset": study.preset} | ({"vehicle": study.vehicle} if study.vehicle else {})


def cmd_sweep(args):
    from mixervib.study.runner import sweep

    study = _study(args)  # every check of the file before any work
    try:
        result = sweep(study, args.out, scheduler=args.scheduler, workers=args.workers,
                       resume=args.resume, progress=not args.quiet)
    except KeyboardInterrupt:
        from mixervib.study.runner import planned_chunks, saved_chunks

        total = planned_chunks(args.out) or study.n_chunks  # an "auto" size: the run's own
        print(f"\nmixervib: interrupted: {saved_chunks(args.out)} of {total} chunks "
              f"are saved beside {args.out}; the same command with --resume finishes the rest",
              file=sys.stderr)
        return 130
    wrote(result["output"])
    counts = ", ".join(f"{k} {v}" for k, v in result["status_counts"].items())
    emit(args, {**_truck(study), **result},
         f"{result['cases']} cases in {result['chunks']} chunks"
         + (f" of {result['chunk_size']}" if "chunk_size" in result else "")
         + f" ({result['evaluated_chunks']} "
         f"evaluated now, {result['seconds']:.1f} s): {counts}")


def cmd_optimise(args):
    from mixervib.study.optimise import optimise

    study = _study(args)
    if not study.optimise:
        from mixervib.study.spec import StudyError

        raise StudyError(f"{args.study} has no [optimise] table; accepted: objective, "
                         "statistic, variables = { name = [low, high] }")
    res = optimise(study, progress=not args.quiet and not args.json)
    emit(args, {**_truck(study), **res.to_dict()}, res.summary())


def cmd_sweep_report(args):
    from mixervib.study.report import sweep_report

    summary = sweep_report(args.results, args.out, metric=args.metric, x=args.x, y=args.y)
    for f in summary["files"]:
        wrote(f)
    mean = summary["metric_mean"]
    emit(args, summary, f"{summary['cases']} cases; {summary['metric']}: "
         f"{'no case has a value' if mean is None else f'mean {mean:.4g}'}, "
         f"{summary['feasible_cases']} feasible")


def _vehicle_option(p):
    p.add_argument("--vehicle", type=vehicle_source, default=None, metavar="NAME|FILE",
                   help="run the study on this vehicle instead of the truck its [study] names "
                        "(a shipped name or a vehicle file; its parameters by dotted name) "
                        "[default: the study's]")


def register(add):
    """Register the three commands through ``add(name, func, help, model=False)``."""
    p = add("sweep", cmd_sweep, "evaluate every case of a study (TOML) into a Parquet file, "
            "one row a case", model=False)
    in_file(p, "study", metavar="STUDY.toml", help="the study file")
    out_file(p, "-o", "--out", suffixes=(".parquet",), required=True,
             help="the results (written at the end; parts beside it while it runs)")
    p.add_argument("--scheduler", default="local",
                   help="local, or a Dask scheduler address such as tcp://host:8786 "
                        "[default: local]")
    number(p, "--workers", unit="", default=None, lo=1, hi=512, integer=True,
           default_text="none: this process", help="start a Dask LocalCluster of N worker "
           "processes", metavar="N")
    flag(p, "--resume", help="finish an interrupted run: evaluate the missing chunks only")
    flag(p, "--quiet", help="no progress bar")
    _vehicle_option(p)
    p = add("optimise", cmd_optimise, "minimise one metric (mean, quantile or max over the "
            "scatter) subject to the study's constraints", model=False)
    in_file(p, "study", metavar="STUDY.toml", help="the study file, with an [optimise] table")
    flag(p, "--quiet", help="no progress line")
    _vehicle_option(p)
    p = add("sweep-report", cmd_sweep_report, "plots and an HTML page of a sweep's results: "
            "metric against each parameter, sensitivity, feasible region", model=False)
    in_file(p, "results", metavar="RESULTS.parquet", help="a sweep's results")
    out_dir(p, "-o", "--out", required=True, help="folder for the plots and index.html")
    p.add_argument("--metric", default=None,
                   help="metric to plot [default: a_w_rms, or the first metric]")
    p.add_argument("--x", default=None, help="first input of the feasible-region plot "
                   "[default: the first numeric input]")
    p.add_argument("--y", default=None, help="second input of the feasible-region plot "
                   "[default: the next numeric input]")
