"""Every form of the time response's generated loop (numba's three, the native one where a C
compiler is here, and the blocked engine) on the shapes of `make bench`'s time rows,
alternated in one process on random data: the best of ``--repeat`` runs each, ms.

    python benchmarks/forms.py [--steps 1000000] [--repeat 7]

Timings of the same code in two processes differ by 20-40 % on a shared VM; alternating
the forms in one process is what compares them (docs/performance.md)."""

from __future__ import annotations

import argparse
import time
from functools import partial

import numpy as np

from mixervib.linear.kernels import generated
from mixervib.linear.modal_time import _blocked_run

SHAPES = [(6, 4, 4, False), (7, 2, 2, True), (13, 6, 4, False), (15, 4, 2, True),
          (18, 8, 4, False), (20, 6, 2, True)]
"""(modes, inputs, outputs, FOH) of the half-car's, mixer-8x4's and mixer-6x4-3d's passive
(ZOH) and IFF (FOH) rows."""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1_000_000, help="steps a run (default 1e6)")
    ap.add_argument("--repeat", type=int, default=7, help="runs of each form (default 7)")
    args = ap.parse_args(argv)
    print("| modes, inputs, outputs, hold | " + " | ".join(
        [*generated.candidates(), "blocked"]) + " |")
    print("|---" * (len(generated.candidates()) + 2) + "|")
    for key in SHAPES:
        n, m, p, foh = key
        rng = np.random.default_rng(0)
        angle = rng.uniform(0.0, 0.3, n)
        gains = (0.99 * np.cos(angle), 0.99 * np.sin(angle), rng.normal(size=(m, 2 * n)),
                 rng.normal(size=(m, 2 * n)), rng.normal(size=(p, 2 * n)))
        u = rng.normal(size=(m, args.steps + 1))
        y = np.empty((p, args.steps + 1))
        module = generated._module(key)
        forms = {name: generated._form(module, key, name) for name in generated.candidates()}
        forms["blocked"] = partial(_blocked_run, foh=foh)
        best = dict.fromkeys(forms, np.inf)
        for _ in range(args.repeat):
            for name, run in forms.items():
                t0 = time.perf_counter()
                run(*gains, np.zeros(2 * n), u, y)
                best[name] = min(best[name], time.perf_counter() - t0)
        quickest = min(best, key=best.get)
        cells = [f"**{v * 1e3:.1f}**" if k == quickest else f"{v * 1e3:.1f}"
                 for k, v in best.items()]
        print(f"| {n}, {m}, {p}, {'FOH' if foh else 'ZOH'} | " + " | ".join(cells) + " |",
              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
