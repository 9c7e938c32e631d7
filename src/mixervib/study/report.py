"""Plots of a study's results: metric against each parameter, sensitivity, feasibility.

Sensitivity is the first-order Sobol' index of each input, S_i = Var(E[Y | X_i]) /
Var(Y), estimated from the results themselves: the conditional means are taken over
the cases that share a grid value (exact for a full factorial) or a decile of a sampled
input. It needs no extra runs and works for grids, random and LHS samples alike.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from mixervib.files import save_figure, write_text
from mixervib.study.spec import StudyError

SKIP = {"case", "chunk", "status", "error", "feasible"}
BINS = 10  # quantile bins of a sampled input


def _numeric(col) -> np.ndarray:
    return np.array([np.nan if v is None else float(v) for v in col])


def inputs_and_metrics(results: dict[str, list]) -> tuple[list[str], list[str]]:
    """Input columns (before the first metric) and metric columns of a results table."""
    names = [n for n in results if n not in SKIP]
    from mixervib.study.spec import METRIC_COLUMNS

    metric_names = {c for cols in METRIC_COLUMNS.values() for c in cols}
    metrics = [n for n in names if n in metric_names or n.startswith("margin_")]
    inputs = [n for n in names if n not in metrics]
    return inputs, metrics


def _groups(x, categorical: bool):
    if categorical:
        return [x == v for v in sorted(set(x.tolist()))]
    uniq = np.unique(x[np.isfinite(x)])
    if uniq.size <= 2 * BINS:
        return [x == v for v in uniq]
    edges = np.quantile(x, np.linspace(0, 1, BINS + 1))
    which = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, BINS - 1)
    return [which == b for b in range(BINS)]


def first_order_sobol(results: dict[str, list], metric: str) -> dict[str, float]:
    """S_i for every input of ``results`` on ``metric`` (cases with a value only)."""
    y = _numeric(results[metric])
    good = np.isfinite(y)
    inputs, _ = inputs_and_metrics(results)
    out = {}
    var = float(np.var(y[good])) if good.sum() > 1 else 0.0
    for name in inputs:
        categorical = name == "load_case"
        x = np.array(results[name], dtype=object if categorical else float)[good]
        if var == 0.0:
            out[name] = 0.0
            continue
        yy = y[good]
        means, weights = [], []
        for g in _groups(x, categorical):
            if g.any():
                means.append(yy[g].mean())
                weights.append(g.sum())
        means, weights = np.array(means), np.array(weights, dtype=float)
        mu = np.sum(weights * means) / weights.sum()
        out[name] = float(np.sum(weights * (means - mu) ** 2) / weights.sum() / var)
    return out


def sweep_report(path, out_dir, metric: str | None = None, x: str | None = None,
                 y: str | None = None) -> dict:
    """Write the plots (PNG and SVG), ``summary.json`` and a self-contained
    ``index.html`` for the results file ``path`` into ``out_dir``."""
    from mixervib.plotting import pyplot
    from mixervib.report.html import esc, figure, fmt, page, table
    from mixervib.study.runner import read_results

    results = read_results(path)
    inputs, metrics = inputs_and_metrics(results)
    if not metrics:
        raise StudyError(f"{path} has no metric columns")
    plain = [m for m in metrics if not m.startswith("margin_")]
    metric = metric or ("a_w_rms" if "a_w_rms" in plain else plain[0])
    if metric not in metrics:
        raise StudyError(f"--metric {metric!r} is not in {path}; accepted: "
                         f"{', '.join(metrics)}")
    numeric_inputs = [n for n in inputs if n != "load_case"]
    for opt, v in (("--x", x), ("--y", y)):
        if v is not None and v not in numeric_inputs:
            raise StudyError(f"{opt} {v!r} is not a numeric input of {path}; accepted: "
                             f"{', '.join(numeric_inputs)}")
    if x is not None and x == y:
        raise StudyError(f"--x and --y are both {x!r}; accepted: two different inputs")
    # the feasible region's axes: as given; a missing one is the first other input
    others = iter(n for n in numeric_inputs if n not in (x, y))
    pair = [v if v is not None else next(others, None) for v in (x, y)]
    pair = [v for v in pair if v is not None]
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise StudyError(f"-o {str(out)!r} is a file; accepted: a directory")
    plt = pyplot()
    status = results["status"]
    yv = _numeric(results[metric])
    ok = np.array([s == "ok" for s in status]) & np.isfinite(yv)
    figs = []

    # metric against each parameter, binned means over the scatter
    n = max(len(inputs), 1)
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.4), squeeze=False)
    for ax, name in zip(axes[0], inputs, strict=False):
        if name == "load_case":
            labels = sorted(set(results[name]))
            xs = np.array([labels.index(v) for v in results[name]], dtype=float)
            ax.set_xticks(range(len(labels)), labels)
        else:
            xs = _numeric(results[name])
        ax.plot(xs[ok], yv[ok], ".", ms=2, alpha=0.35, color="tab:blue")
        cat = name == "load_case"
        centres, means = [], []
        for g in _groups(xs[ok], False if not cat else True):
            if g.any():
                centres.append(xs[ok][g].mean())
                means.append(yv[ok][g].mean())
        order = np.argsort(centres)
        ax.plot(np.array(centres)[order], np.array(means)[order], "-o", color="tab:red",
                ms=3, lw=1.2, label="mean")
        ax.set_xlabel(name)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel(metric)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    figs.append(("metric_vs_parameters", fig, f"{metric} against each input (dots: cases, "
                 "line: mean over the others)"))

    sobol = first_order_sobol(results, metric)
    order = sorted(sobol, key=sobol.get)
    fig, ax = plt.subplots(figsize=(6, 0.5 * len(order) + 1.2))
    ax.barh(order, [sobol[k] for k in order], color="tab:green")
    ax.set_xlabel(f"first-order Sobol' index of {metric}")
    ax.set_xlim(0, max(1e-3, max(sobol.values(), default=0)) * 1.1)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    figs.append(("sensitivity", fig, "sensitivity (tornado): share of the metric's variance "
                 "explained by each input alone"))

    feas = np.array([bool(v) for v in results.get("feasible", [s == "ok" for s in status])])
    region = None
    if len(pair) >= 2:
        px, py = _numeric(results[pair[0]]), _numeric(results[pair[1]])
        ux, uy = np.unique(px), np.unique(py)
        fig, ax = plt.subplots(figsize=(5.4, 4.2))
        if ux.size * uy.size <= 4000 and ux.size > 1 and uy.size > 1:
            frac = np.full((uy.size, ux.size), np.nan)
            for i, a in enumerate(uy):
                for j, b in enumerate(ux):
                    m = (py == a) & (px == b)
                    if m.any():
                        frac[i, j] = feas[m].mean()
            mesh = ax.pcolormesh(ux, uy, frac, shading="nearest", cmap="RdYlGn", vmin=0,
                                 vmax=1)
            fig.colorbar(mesh, ax=ax, label="share of feasible cases")
            region = {"x": pair[0], "y": pair[1], "x_values": ux.tolist(),
                      "y_values": uy.tolist(), "feasible_share": [
                          [None if v != v else float(v) for v in r] for r in frac]}
        else:
            ax.scatter(px[~feas], py[~feas], s=4, c="tab:red", label="infeasible")
            ax.scatter(px[feas], py[feas], s=4, c="tab:green", label="feasible")
            ax.legend(fontsize=8)
        ax.set_xlabel(pair[0])
        ax.set_ylabel(pair[1])
        ax.set_title("feasible region (constraints met, case ok)", fontsize=9)
        fig.tight_layout()
        figs.append(("feasible_region", fig, f"feasible region in {pair[0]} and {pair[1]}"))

    files = []
    for name, fig, _ in figs:
        for suffix in (".png", ".svg"):
            files.append(str(save_figure(fig, out / f"{name}{suffix}")))
    counts = {s: status.count(s) for s in sorted(set(status))}
    summary = {"results": str(path), "cases": len(status), "status_counts": counts,
               "metric": metric, "metric_mean": float(np.mean(yv[ok])) if ok.any() else None,
               "metric_min": float(np.min(yv[ok])) if ok.any() else None,
               "metric_max": float(np.max(yv[ok])) if ok.any() else None,
               "feasible_cases": int(feas.sum()), "sobol_first_order": sobol,
               "feasible_region": region, "files": files}
    body = [f"<h1>Study results: {esc(Path(path).name)}</h1>",
            table(["status", "cases"], [[esc(k), str(v)] for k, v in counts.items()]),
            table(["input", f"first-order Sobol' index of {esc(metric)}"],
                  [[esc(k), fmt(sobol[k], 3)] for k in reversed(order)])]
    body += [figure(fig, cap, name) for name, fig, cap in figs]
    files.append(str(write_text(out / "index.html", page(f"mixervib study {Path(path).name}",
                                                         "\n".join(body)))))
    summary["files"] = files
    write_text(out / "summary.json", json.dumps(summary, indent=2, allow_nan=False))
    return summary
