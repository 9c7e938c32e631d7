"""The Dask pieces of a sweep: the worker plugin (each worker pays its start-up once,
before its first chunk) and the LocalCluster that ``workers=`` starts (imported only where
dask.distributed is installed and a cluster is used)."""

from __future__ import annotations

import contextlib
import os
import time

import dask
from distributed import Client, LocalCluster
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


LOCAL_CLUSTER_CONFIG = {
    # Dask's sampling profiler takes each worker's GIL every 10 ms: with two workers busy
    # it cost their chunks 10-35 % here, and a LocalCluster has no dashboard to show it
    "distributed.worker.profile.enabled": False,
    # the nanny puts MALLOC_TRIM_THRESHOLD_=65536 in a worker's environment, which also
    # fixes glibc's mmap threshold at 128 KB: every larger numpy temporary is mapped and
    # its pages faulted in again. It made each chunk 19 % slower (0.185-0.187 s against
    # 0.157-0.160 s, the same chunk in a plain process with and without the variable)
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}
"""The Dask settings of the LocalCluster that ``workers=`` starts."""

WORKER_ENV = {"MIXERVIB_THREADS": "1"}
"""A worker process's own variables (the nanny's argument, which takes precedence over
this process's environment): one kernel thread (:mod:`mixervib.threads`),
the workers being the study's parallelism; a MIXERVIB_THREADS inherited from this process
would otherwise win over the nanny's OMP_NUM_THREADS=1 and oversubscribe the cores."""


@contextlib.contextmanager
def local_cluster(n_workers: int, config: dict = LOCAL_CLUSTER_CONFIG):
    """(cluster, client) of a LocalCluster of ``n_workers`` one-thread worker processes
    with the Dask settings ``config``, as ``sweep(workers=N)`` starts it.

    Dask's nanny writes its workers' variables (one BLAS thread, the hash seed) into this
    process's own environment before it spawns them; they are taken back when the cluster
    closes, so that processes started here later (the FE convergence study's levels) do
    not inherit one BLAS thread where this process has two: their last digits would then
    differ from this process's (measured: the modes by up to 9e-10, the static stresses by
    1e-15)."""
    saved = dict(os.environ)
    try:
        with dask.config.set(config), LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True,
                dashboard_address=None, env=WORKER_ENV) as cluster, Client(cluster) as client:
            yield cluster, client
    finally:
        for key in set(os.environ) - set(saved):
            del os.environ[key]
        os.environ.update(saved)
