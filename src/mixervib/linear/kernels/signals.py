"""The input checks of a long record in one pass each: a time grid's smallest and largest
step, and a signal copied into the inputs' array (scaled) with its finiteness found on
the way.

On a 1e6-step record these passes were a third of a time response: ``numpy.diff`` wrote
an 8 MB array of steps that two reductions then read, and each input was read twice (a
sum for finiteness, then the scaled copy). Here each array is read once and nothing is
allocated. The numpy twins give the same answers (exactly: a minimum, a maximum, a
product by the gain).
"""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import njit


def _grid_steps(t):  # pragma: no cover - compiled
    """(smallest, largest) of t[k + 1] - t[k] over the grid (at least two samples), and
    whether every sample is finite (a NaN step would slip through the comparisons)."""
    lo = t[1] - t[0]
    hi = lo
    acc = t[0] - t[0]
    for k in range(1, t.shape[0]):
        d = t[k] - t[k - 1]
        lo = min(lo, d)
        hi = max(hi, d)
        acc += t[k] - t[k]
    return lo, hi, acc == 0.0


def grid_steps_numpy(t):
    """The same extremes by ``numpy.diff``, and the same verdict."""
    with np.errstate(invalid="ignore"):  # inf - inf: the verdict says it
        steps = np.diff(t)
    return float(steps.min()), float(steps.max()), bool(np.all(np.isfinite(t)))


def _scaled_copy(src, gain, dst):  # pragma: no cover - compiled
    """dst = gain * src; True where every product is finite (v - v is 0 for a finite v and
    NaN otherwise, so a sum carries the verdict without a branch in the loop). Four sums,
    one a sample in turn: one sum waited on each addition's latency. Four inputs of 1e6
    samples, medians of 40 calls alternated, two runs: 4.5 and 4.8 ms with one sum, 3.7
    and 4.4 ms with four. A sum of exact zeros is zero however it is grouped, so the
    verdict is the same."""
    n = src.shape[0]
    a0 = a1 = a2 = a3 = 0.0
    k = 0
    while k + 3 < n:
        v0 = gain * src[k]
        v1 = gain * src[k + 1]
        v2 = gain * src[k + 2]
        v3 = gain * src[k + 3]
        dst[k], dst[k + 1], dst[k + 2], dst[k + 3] = v0, v1, v2, v3
        a0 += v0 - v0
        a1 += v1 - v1
        a2 += v2 - v2
        a3 += v3 - v3
        k += 4
    while k < n:
        v0 = gain * src[k]
        dst[k] = v0
        a0 += v0 - v0
        k += 1
    return (a0 + a1) + (a2 + a3) == 0.0


def scaled_copy_numpy(src, gain, dst):
    """The same copy by ``numpy.multiply`` and the same verdict."""
    with np.errstate(over="ignore", invalid="ignore"):  # the verdict says it
        np.multiply(src, gain, out=dst)
    return bool(np.all(np.isfinite(dst)))


# no fastmath: v - v must stay a subtraction (fastmath's no-NaN flag would fold it to 0)
grid_steps_compiled = njit(cache=True, nogil=True)(_grid_steps) if njit is not None else None
scaled_copy_compiled = (njit(cache=True, nogil=True)(_scaled_copy) if njit is not None
                        else None)
