"""A study's chunk size from the measured cost of its cases (``chunk_size = "auto"``).

A chunk of c cases costs about c / r seconds on a worker (r cases a second) plus an
overhead o (writing its part; on Dask also scheduling and transfer, 26-34 ms measured on
a LocalCluster here). Chunks of :data:`TARGET_CHUNK_S` keep o under 3 % and the progress
and ``--resume`` granular; on a cluster at least :data:`CHUNKS_PER_WORKER` chunks a worker
keep the workers busy to the end. r is measured on the study's own first cases, after a
warm-up (imports, compiled kernels, the study's models), for at least
:data:`PILOT_MIN_S` or :data:`PILOT_MAX_CASES` cases.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

from mixervib.study.evaluate import evaluate_cases

TARGET_CHUNK_S = 1.0
CHUNKS_PER_WORKER = 4
PILOT_MIN_S = 0.2
PILOT_MAX_CASES = 512
MAX_CHUNK = 100_000


def per_case_seconds(study) -> float:
    """Seconds a case of ``study`` takes in this process, measured on its first cases."""
    n = study.n_cases
    evaluate_cases(study, range(min(n, 4)))  # warm-up: not what a chunk pays
    k = min(n, 8)
    while True:
        t0 = time.perf_counter()
        evaluate_cases(study, range(k))
        seconds = time.perf_counter() - t0
        if seconds >= PILOT_MIN_S or k >= min(n, PILOT_MAX_CASES):
            return seconds / k
        k = min(n, PILOT_MAX_CASES, 4 * k)


def chunk_size_for(n_cases: int, per_case_s: float, workers: int) -> int:
    """Cases a chunk: :data:`TARGET_CHUNK_S` of work, and on ``workers`` > 1 at least
    :data:`CHUNKS_PER_WORKER` chunks each, their number a multiple of ``workers`` so that
    every worker gets as many (13 chunks on 2 workers leave one worker idle for the
    last; 14 do not)."""
    c = TARGET_CHUNK_S / max(per_case_s, 1e-9)
    if workers > 1:
        c = min(c, n_cases / (CHUNKS_PER_WORKER * workers))
        chunks = workers * math.ceil(n_cases / (workers * max(1.0, c)))
        c = math.ceil(n_cases / chunks)  # (a study of fewer cases than that: one a chunk)
    return int(min(MAX_CHUNK, max(1, math.floor(c))))


def sized(study, workers: int, known: int | None = None):
    """``study`` with its chunk size: ``known`` (an unfinished run's, to resume it), else
    measured. Returns (study, seconds a case or None)."""
    if not study.chunk_auto:
        return study, None
    if known is not None:
        return replace(study, chunk_size=int(known)), None
    cost = per_case_seconds(study)
    return replace(study, chunk_size=chunk_size_for(study.n_cases, cost, workers)), cost
