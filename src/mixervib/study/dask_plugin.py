"""The Dask worker plugin of a sweep: each worker pays its start-up once, before its first
chunk (imported only where dask.distributed is installed and a cluster is used)."""

from __future__ import annotations

import time

from distributed.diagnostics.plugin import WorkerPlugin

from mixervib.study.evaluate import evaluate_cases
from mixervib.study.spec import Study


class StudyWarmUp(WorkerPlugin):
    """On every worker, now and on any that joins later: import the engine, load the
    compiled kernels from their cache and build the study's models (its symbolic assembly
    per load case) by evaluating the study's first case, so that no chunk pays for them.
    The seconds it took are kept on the worker as ``mixervib_warm_up_s``."""

    name = "mixervib-study-warm-up"

    def __init__(self, study_dict: dict):
        self.study_dict = study_dict

    def setup(self, worker) -> None:
        t0 = time.perf_counter()
        study = Study.from_dict(self.study_dict)
        try:
            evaluate_cases(study, range(min(1, study.n_cases)))
        except Exception:  # noqa: BLE001 - a chunk reports the same error where it belongs
            pass
        worker.mixervib_warm_up_s = time.perf_counter() - t0
