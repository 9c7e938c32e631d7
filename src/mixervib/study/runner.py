"""Run a study chunk by chunk, here or on a Dask cluster, into one Parquet file.

While it runs, each finished chunk is written atomically (temporary file, then rename)
to ``RESULTS.parquet.parts/chunk-NNNNNN.parquet`` with a manifest naming the study's
digest; at the end the parts are joined, in case order, into ``RESULTS.parquet``
(atomically) and removed. A run killed at any moment leaves only whole chunks, and
``resume=True`` evaluates the missing ones only: the final file is the same, case for
case, as that of an uninterrupted run. Timings and hosts go to ``RESULTS.parquet.log``
(JSON lines), never into the results, so the same study gives the same file wherever
it ran.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import time
from collections.abc import Callable
from pathlib import Path

from mixervib.files import atomic_path, write_text
from mixervib.study.chunking import sized
from mixervib.study.evaluate import evaluate_cases
from mixervib.study.spec import Study, StudyError


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise StudyError("sweeps write Parquet through pyarrow: pip install "
                         "'mixervib[study]'") from None
    return pa, pq


def schema(study: Study):
    """The results' columns and types (inputs, metrics, status, error)."""
    pa, _ = _pyarrow()
    fields = [pa.field("case", pa.int64()), pa.field("chunk", pa.int64())]
    fields += [pa.field(g.name, pa.float64()) for g in study.grids]
    fields.append(pa.field("load_case", pa.string()))
    fields += [pa.field(d.name, pa.float64()) for d in study.distributions]
    for c in study.metric_columns:
        kind = pa.bool_() if c in ("iff_stable", "feasible") else pa.float64()
        fields.append(pa.field(c, kind))
    fields += [pa.field("status", pa.string()), pa.field("error", pa.string())]
    return pa.schema(fields, metadata={"mixervib_study_digest": study.digest(),
                                       "mixervib_design": json.dumps(design(study))})


def design(study: Study) -> dict:
    """How the cases are crossed, for the sensitivity estimator: the grid inputs, the load
    cases, the sampled inputs and the number of samples (trucks) each design point has."""
    return {"grids": [g.name for g in study.grids], "load_cases": list(study.load_cases),
            "sampled": [d.name for d in study.distributions],
            "n_samples": study.n_samples if study.distributions else 1}


def chunk_cases(study: Study, chunk: int) -> range:
    return range(chunk * study.chunk_size, min(study.n_cases, (chunk + 1) * study.chunk_size))


def evaluate_chunk(study_dict: dict, chunk: int,
                   parts: str | None = None) -> tuple[int, dict | None, dict]:
    """One unit of work (what a Dask worker runs): ``(chunk, columns, log entry)``.

    ``parts``: write the chunk's Parquet part into this folder here (a worker on the same
    file system as the client) and return None for the columns, so that the results do not
    travel through the scheduler."""

    study = Study.from_dict(study_dict)
    t0 = time.perf_counter()
    cols = evaluate_cases(study, chunk_cases(study, chunk))
    cols["chunk"] = [chunk] * len(cols["case"])
    seconds = time.perf_counter() - t0
    if parts is not None:
        _write_part(Path(parts), study, chunk, cols)
    log = {"chunk": chunk, "cases": len(cols["case"]), "seconds": seconds,
           "written_s": time.perf_counter() - t0 - seconds,
           "host": socket.gethostname(), "pid": os.getpid()}
    return chunk, None if parts is not None else cols, log


class Progress:
    """Progress on stderr: cases done, rate, time left. On a terminal one line redrawn with
    a carriage return; elsewhere (a log, a pipe) a plain line at every tenth of the work."""

    def __init__(self, total: int, done: int = 0, stream=None, enabled: bool = True):
        self.total, self.done, self.start_done = total, done, done
        self.t0 = time.perf_counter()
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.next_line = done + max(1, total // 10)

    def update(self, n: int):
        self.done += n
        if not self.enabled:
            return
        dt = max(time.perf_counter() - self.t0, 1e-9)
        rate = (self.done - self.start_done) / dt
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        text = (f"{self.done}/{self.total} cases, {rate:,.0f} cases/s, {left:,.0f} s left")
        if self.tty:
            width = 30
            fill = int(width * self.done / max(self.total, 1))
            self.stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {text}   ")
            if self.done >= self.total:
                self.stream.write("\n")
        elif self.done >= self.next_line or self.done >= self.total:
            self.stream.write(f"sweep: {text}\n")
            self.next_line = self.done + max(1, self.total // 10)
        self.stream.flush()


def _parts_dir(out: Path) -> Path:
    return out.with_name(out.name + ".parts")


def _write_part(parts: Path, study: Study, chunk: int, cols: dict):
    pa, pq = _pyarrow()
    sch = schema(study)
    table = pa.table({f.name: pa.array(cols[f.name], type=f.type) for f in sch}, schema=sch)
    target = parts / f"chunk-{chunk:06d}.parquet"
    with atomic_path(target) as tmp:
        pq.write_table(table, tmp)


def _done_chunks(parts: Path) -> set[int]:
    return {int(p.stem.split("-")[1]) for p in parts.glob("chunk-*.parquet")}


def saved_chunks(out: str | Path) -> int:
    """How many chunks of an unfinished sweep into ``out`` are on disk (0 when none)."""
    parts = _parts_dir(Path(out))
    return len(_done_chunks(parts)) if parts.is_dir() else 0


def planned_chunks(out: str | Path) -> int | None:
    """How many chunks an unfinished sweep into ``out`` has in all (None when unknown)."""
    return _manifest(_parts_dir(Path(out))).get("chunks")


def sweep(study: Study, out: str | Path, scheduler: str = "local", workers: int | None = None,
          resume: bool = False, progress: bool = True,
          on_chunk: Callable[[int], None] | None = None,
          workers_write: bool | None = None) -> dict:
    """Evaluate every case of ``study`` into the Parquet file ``out``.

    Parameters
    ----------
    scheduler : str
        ``local`` (this process, the batched engine) or a Dask scheduler address
        (``tcp://host:8786``).
    workers : int, optional
        Start a Dask LocalCluster of this many worker processes (with ``local``).
    resume : bool
        Continue a run into the same ``out``: evaluate only the chunks not yet written.
    on_chunk : callable, optional
        Called with each chunk index once it is written (tests, progress hooks).
    workers_write : bool, optional
        The Dask workers write their chunks' parts themselves, so that the results do not
        travel through the scheduler and the client: right where they see the same file
        system as this process. Default: yes on a LocalCluster (``workers``), no on a
        scheduler given by address (its workers may be on other machines).

    Returns
    -------
    dict
        ``{"output", "cases", "chunks", "evaluated_chunks", "status_counts", "seconds"}``.
    """
    out = Path(out)
    parts = _parts_dir(out)
    _check_options(scheduler, workers)
    _pyarrow()
    if out.exists():
        if not resume:
            raise StudyError(f"{out} exists; accepted: another output, or --resume to finish "
                             "it")
        _, pq = _pyarrow()
        meta = pq.read_schema(out).metadata or {}
        if meta.get(b"mixervib_study_digest", b"").decode() != study.digest():
            raise StudyError(f"{out} holds the results of another study; accepted: a new "
                             "output file")
        return _summary(out, study, 0, 0.0)
    _check_parts(parts, study, resume)
    with contextlib.ExitStack() as stack:
        # connect before anything is written: an unreachable scheduler leaves no files
        client = (None if scheduler == "local" and workers is None
                  else stack.enter_context(_dask_client(scheduler, workers)))
        n_workers = 1 if client is None else len(client.scheduler_info()["workers"])
        study, _ = sized(study, n_workers, _manifest(parts).get("chunk_size") if resume
                         else None)
        where = scheduler if workers is None else f"LocalCluster({workers})"
        write_here = not (workers is not None if workers_write is None else workers_write)
        todo, seconds = _evaluate(study, out, parts, client, resume, progress, on_chunk,
                                  where, write_here)
    _join(parts, out, study)
    return {**_summary(out, study, len(todo), seconds), "chunk_size": study.chunk_size}


def _check_options(scheduler: str, workers) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= 512):
        raise StudyError(f"workers = {workers!r}; accepted: 1 to 512")
    if scheduler != "local" and not str(scheduler).startswith(("tcp://", "tls://", "inproc://",
                                                               "ucx://")):
        raise StudyError(f"scheduler = {scheduler!r}; accepted: local or an address such as "
                         "tcp://host:8786")


def _check_parts(parts: Path, study: Study, resume: bool) -> None:
    """An unfinished run's parts may be resumed, and only by the study that wrote them."""
    if not parts.exists():
        return
    if not resume:
        raise StudyError(f"{parts} holds an unfinished run; accepted: --resume to finish it, "
                         "or remove it")
    if _manifest(parts).get("digest") != study.digest():
        raise StudyError(f"{parts} belongs to another study (or to an edited one); accepted: "
                         "remove it, or another output file")


def _manifest(parts: Path) -> dict:
    """An unfinished run's manifest (its study's digest, chunks and chunk size), or {}."""
    try:
        return json.loads((parts / "manifest.json").read_text())
    except (OSError, ValueError):
        return {}


def _evaluate(study: Study, out: Path, parts: Path, client, resume: bool, progress: bool,
              on_chunk, where: str, write_here: bool = True) -> tuple[list[int], float]:
    """Evaluate the chunks not yet on disk, each written as a part when it is done (here,
    or by the Dask workers unless ``write_here``); returns the chunks evaluated and the
    seconds it took."""
    parts.mkdir(parents=True, exist_ok=True)
    write_text(parts / "manifest.json", json.dumps(
        {"digest": study.digest(), "chunks": study.n_chunks, "cases": study.n_cases,
         "chunk_size": study.chunk_size}))
    done = _done_chunks(parts) if resume else set()
    todo = [c for c in range(study.n_chunks) if c not in done]
    bar = Progress(study.n_cases, sum(len(chunk_cases(study, c)) for c in done),
                   enabled=progress)
    t0 = time.perf_counter()
    with open(out.with_name(out.name + ".log"), "a", encoding="utf-8") as log:
        def finished(chunk, cols, entry):
            if cols is not None:  # else the worker wrote it
                _write_part(parts, study, chunk, cols)
            entry["scheduler"] = where
            log.write(json.dumps(entry) + "\n")
            log.flush()
            bar.update(entry["cases"])
            if on_chunk is not None:
                on_chunk(chunk)

        if client is None:
            sd = study.to_dict()
            for c in todo:
                finished(*evaluate_chunk(sd, c))
        else:
            _run_dask(client, study, todo, finished, None if write_here else parts.resolve())
    return todo, time.perf_counter() - t0


CONNECT_TIMEOUT_S = 30  # to reach a Dask scheduler given by address


@contextlib.contextmanager
def _dask_client(scheduler: str, workers: int | None):
    """A Dask client: of a LocalCluster of ``workers`` processes (``scheduler`` local) or
    connected to the scheduler at that address; one clear error when it cannot be had."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise StudyError("the Dask executor needs dask.distributed: pip install "
                         "'mixervib[study]'") from None

    with contextlib.ExitStack() as stack:
        if scheduler == "local":
            from mixervib.study.dask_plugin import local_cluster

            _, client = stack.enter_context(local_cluster(workers))
        else:
            try:
                client = stack.enter_context(Client(scheduler,
                                                    timeout=f"{CONNECT_TIMEOUT_S}s"))
            except (OSError, TimeoutError) as exc:
                raise StudyError(f"scheduler = {scheduler!r} could not be reached in "
                                 f"{CONNECT_TIMEOUT_S} s ({exc.__class__.__name__}); "
                                 "accepted: the address of a running Dask scheduler") from None
        yield client


def _run_dask(client, study: Study, todo: list[int], finished, parts: Path | None):
    """Every chunk of ``todo`` on the cluster, each worker warmed up first by
    :class:`~mixervib.study.dask_plugin.StudyWarmUp`; ``parts``: the workers write the
    parts there (else the columns come back to be written here)."""
    from dask.distributed import as_completed

    from mixervib.study.dask_plugin import StudyWarmUp

    sd = study.to_dict()
    plugin = f"{StudyWarmUp.name}-{study.digest()}"
    client.register_plugin(StudyWarmUp(sd), name=plugin)
    where = None if parts is None else str(parts)
    try:
        futures = [client.submit(evaluate_chunk, sd, c, where, key=f"mixervib-chunk-{c}-"
                                 f"{study.digest()}", pure=False) for c in todo]
        for fut in as_completed(futures):
            finished(*fut.result())
            fut.release()
    finally:  # a long-lived cluster does not keep warming new workers for a finished study
        with contextlib.suppress(Exception):
            client.unregister_worker_plugin(plugin)


def _join(parts: Path, out: Path, study: Study):
    pa, pq = _pyarrow()
    files = sorted(parts.glob("chunk-*.parquet"))
    chunks = _done_chunks(parts)
    missing = set(range(study.n_chunks)) - chunks
    if missing:
        raise StudyError(f"chunks {sorted(missing)[:5]} are missing from {parts}; accepted: "
                         "run again with --resume")
    table = pa.concat_tables([pq.read_table(f) for f in files]).sort_by("case")
    table = table.replace_schema_metadata(schema(study).metadata)
    with atomic_path(out) as tmp:
        pq.write_table(table, tmp)
    for f in parts.iterdir():
        f.unlink()
    parts.rmdir()


def _summary(out: Path, study: Study, evaluated: int, seconds: float) -> dict:
    _, pq = _pyarrow()
    status = pq.read_table(out, columns=["status"]).column("status").to_pylist()
    counts = {s: status.count(s) for s in sorted(set(status))}
    return {"output": str(out), "cases": study.n_cases, "chunks": study.n_chunks,
            "evaluated_chunks": evaluated, "status_counts": counts, "seconds": seconds}


def read_design(path: str | Path) -> dict | None:
    """The design a results file was made from (None for a file written without it)."""
    _, pq = _pyarrow()
    try:
        meta = pq.read_schema(Path(path)).metadata or {}
    except Exception:  # read_results reports an unreadable file
        return None
    raw = meta.get(b"mixervib_design")
    return None if raw is None else json.loads(raw.decode())


def read_results(path: str | Path) -> dict[str, list]:
    """The columns of a results file as lists (no pandas needed)."""
    _, pq = _pyarrow()
    p = Path(path)
    if not p.exists():
        raise StudyError(f"results file {str(p)!r} does not exist")
    try:
        table = pq.read_table(p)
    except Exception as exc:  # pyarrow raises several types for a non-Parquet file
        raise StudyError(f"{str(p)!r} is not a Parquet results file: {exc}") from None
    return {name: table.column(name).to_pylist() for name in table.column_names}
