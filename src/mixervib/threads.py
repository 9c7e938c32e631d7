"""The machine's cores for the kernels that release the GIL: how many threads a call may
use, the spans of its work each thread takes, and running them.

The compiled kernels are ``nogil``, so a frequency grid cut into spans runs on every core
of one process with no copy (each thread writes its own slice of the result). The
number of threads is ``MIXERVIB_THREADS`` where set, else ``OMP_NUM_THREADS`` where set
(Dask's workers and most batch schedulers set it to 1, so a study in processes does not
oversubscribe the machine), else the cores this process may run on. A call too small to
amortise a thread's start (``min_units`` units a thread) stays on the calling thread.
"""

from __future__ import annotations

import os
import threading

from mixervib.errors import AnalysisInputError

MAX_THREADS = 1024
_POOL: dict = {}
_LOCK = threading.Lock()


def _after_fork_in_child() -> None:
    """A forked child inherits the pools' objects but not their threads: a pool that
    believes its threads exist would queue work that nothing runs (a hang), so the child
    starts with no pools."""
    global _LOCK
    _POOL.clear()
    _LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


def thread_count() -> int:
    """The threads a kernel may use (see the module docstring); at least 1. A
    MIXERVIB_THREADS that is not a whole number from 1 to :data:`MAX_THREADS` is one line
    (the command line checks it before any work); an OMP_NUM_THREADS that is not
    (OpenMP's nested list "4,2", say) gives its first level where that is a number and is
    passed over otherwise: it is another library's setting."""
    raw = os.environ.get("MIXERVIB_THREADS", "").strip()
    if raw:
        value = _whole(raw)
        if value is None or value > MAX_THREADS:
            raise AnalysisInputError(f"MIXERVIB_THREADS = {raw!r}; accepted: a whole number "
                                     f"from 1 to {MAX_THREADS} (the threads of mixervib's "
                                     "kernels)")
        return value
    omp = _whole(os.environ.get("OMP_NUM_THREADS", "").split(",")[0].strip())
    if omp is not None:
        return min(omp, MAX_THREADS)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _whole(raw: str) -> int | None:
    try:
        value = int(raw)
    except ValueError:
        return None
    return value if value >= 1 else None


def spans(n: int, unit: int, min_units: int) -> list[tuple[int, int]]:
    """range(n) cut into at most :func:`thread_count` contiguous spans, each a whole
    number of ``unit`` items (the last one shorter) and at least ``min_units`` units."""
    units = -(-n // unit)
    parts = max(1, min(thread_count(), units // max(1, min_units)))
    per = -(-units // parts)
    cuts = [min(n, k * per * unit) for k in range(parts + 1)]
    return [(a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True) if b > a]


def run(fn, parts: list[tuple[int, int]]) -> None:
    """fn(a, b) for every span, the first on this thread and the rest in a pool of
    threads; the first exception raised is raised here, after every span has ended."""
    if len(parts) <= 1:
        for a, b in parts:
            fn(a, b)
        return
    futures = [_pool(len(parts) - 1).submit(fn, a, b) for a, b in parts[1:]]
    try:
        fn(*parts[0])
    finally:
        errors = [f.exception() for f in futures]
    for err in errors:
        if err is not None:
            raise err


def run_shared(fn, n: int) -> None:
    """fn() on ``n`` threads at once (this one and n - 1 of the pool), for a kernel whose
    threads share its work out as they go (each claims the next block left), so that a
    thread the machine slows takes less of it; exceptions as in :func:`run`."""
    run(lambda a, b: fn(), [(k, k + 1) for k in range(n)])


def _pool(size: int):
    """One ThreadPoolExecutor per size, made on first use and kept (a thread's start costs
    ~50 us); concurrent.futures imported here, off the command line's start (15 ms)."""
    from concurrent.futures import ThreadPoolExecutor

    with _LOCK:
        if size not in _POOL:
            _POOL[size] = ThreadPoolExecutor(size, thread_name_prefix="mixervib-kernel")
        return _POOL[size]
