"""``sweep``, ``optimise`` and ``sweep-report``: design studies from a TOML file."""

from __future__ import annotations

from pathlib import Path

from mixervib.cli.common import _emit


def _study(args):
    from mixervib.study.spec import read_study

    return read_study(args.study)


def cmd_sweep(args):
    from mixervib.study.runner import sweep

    study = _study(args)  # every check of the file before any work
    out = Path(args.output)
    try:
        result = sweep(study, out, scheduler=args.scheduler, workers=args.workers,
                       resume=args.resume, progress=not args.quiet)
    except KeyboardInterrupt:
        import sys

        from mixervib.study.runner import saved_chunks

        print(f"\nmixervib: interrupted: {saved_chunks(out)} of {study.n_chunks} chunks are "
              f"saved beside {out}; the same command with --resume finishes the rest",
              file=sys.stderr)
        return 130
    counts = ", ".join(f"{k} {v}" for k, v in result["status_counts"].items())
    _emit(args, result, f"{result['cases']} cases in {result['chunks']} chunks "
          f"({result['evaluated_chunks']} evaluated now, {result['seconds']:.1f} s): "
          f"{counts}\nwrote {result['output']}")


def cmd_optimise(args):
    from mixervib.study.optimise import optimise

    study = _study(args)
    if not study.optimise:
        from mixervib.study.spec import StudyError

        raise StudyError(f"{args.study} has no [optimise] table; accepted: objective, "
                         "statistic, variables = { name = [low, high] }")
    res = optimise(study, progress=not args.quiet and not args.json)
    d = res.to_dict()
    lines = [f"{'optimum' if res.success else 'best found'} ({res.message}, "
             f"{res.evaluations} evaluations):"]
    lines += [f"  {k} = {v:.6g}" for k, v in res.variables.items()]
    lines.append(f"  {res.statistic} {res.objective_metric} = {res.objective:.6g} "
                 f"(start {res.start_objective:.6g})")
    lines += [f"  {c['metric']} {c['kind']} {c['limit']:g}: {c['value']:.6g}, margin "
              f"{c['margin']:.3g}" for c in res.constraints]
    _emit(args, d, "\n".join(lines))


def cmd_sweep_report(args):
    from mixervib.study.report import sweep_report

    summary = sweep_report(args.results, args.output, metric=args.metric, x=args.x, y=args.y)
    _emit(args, summary, f"{summary['cases']} cases; {summary['metric']}: mean "
          f"{summary['metric_mean']:.4g}, {summary['feasible_cases']} feasible\nwrote "
          f"{args.output}/index.html and {len(summary['files']) - 1} plot files")


def add_study_commands(sub):
    """Register the three commands on the main parser's subparsers."""
    p = sub.add_parser("sweep", help="evaluate every case of a study into Parquet",
                       description="evaluate every case of a study (TOML) into a Parquet "
                                   "file, one row a case")
    p.set_defaults(func=cmd_sweep)
    p.add_argument("study", metavar="STUDY.toml")
    p.add_argument("-o", "--output", required=True, metavar="RESULTS.parquet")
    p.add_argument("--scheduler", default="local",
                   help="local (default) or a Dask scheduler address, tcp://host:8786")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="start a Dask LocalCluster of N worker processes")
    p.add_argument("--resume", action="store_true",
                   help="finish an interrupted run: evaluate the missing chunks only")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p = sub.add_parser("optimise", help="robust optimum of a study's [optimise] problem",
                       description="minimise one metric (mean, quantile or max over the "
                                   "scatter) subject to the study's constraints")
    p.set_defaults(func=cmd_optimise)
    p.add_argument("study", metavar="STUDY.toml")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p = sub.add_parser("sweep-report", help="plots and an HTML page of a sweep's results",
                       description="metric against each parameter, sensitivity (Sobol' "
                                   "first order) and the feasible region")
    p.set_defaults(func=cmd_sweep_report)
    p.add_argument("results", metavar="RESULTS.parquet")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.add_argument("--metric", default=None, help="metric to plot (default a_w_rms or the "
                   "first)")
    p.add_argument("--x", default=None, help="first parameter of the feasible-region plot")
    p.add_argument("--y", default=None, help="second parameter of the feasible-region plot")
    p.add_argument("--json", action="store_true", help="print one JSON object")
