"""chunk_size = "auto": sized from the measured cost of a case, stable digest, resumable."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from mixervib.study import chunking
from mixervib.study.spec import StudyError, parse_study, read_study

pytest.importorskip("pyarrow")
from mixervib.study.runner import read_results, sweep  # noqa: E402

STUDY = """
[study]
preset = "typical"
load_cases = ["empty", "full"]
chunk_size = {chunk}
[sampling]
method = "lhs"
n = 100
[parameters]
k_P = {{ grid = [40e3, 120e3], num = 3 }}
m_V = {{ distribution = "uniform", relative = 0.2 }}
[analyses]
metrics = ["modes", "transmissibility"]
"""


def test_auto_is_parsed_and_its_digest_does_not_depend_on_the_measured_size():
    auto = parse_study(STUDY.format(chunk='"auto"'))
    assert auto.chunk_auto and auto.digest() == replace(auto, chunk_size=77).digest()
    fixed = parse_study(STUDY.format(chunk=256))
    assert not fixed.chunk_auto and fixed.digest() != auto.digest()
    assert "chunk_auto" not in fixed.to_dict()  # the fixed-size studies keep their digests
    assert type(auto).from_dict(auto.to_dict()).chunk_auto
    with pytest.raises(StudyError, match='or "auto"'):
        parse_study(STUDY.format(chunk='"big"'))


def test_the_size_rule():
    # a second of work a chunk; on a cluster at least four chunks a worker
    assert chunking.chunk_size_for(10**6, 1e-4, 1) == 10_000
    assert chunking.chunk_size_for(10**6, 1e-4, 2) == 10_000
    assert chunking.chunk_size_for(40_000, 1e-4, 2) == 5_000
    assert chunking.chunk_size_for(10, 5.0, 1) == 1  # a case of seconds: one a chunk
    # on a cluster, as many chunks for every worker: 100,000 cases of 125 us would be 12.5
    # chunks of a second; 14 of 7,143 cases, 7 a worker
    assert chunking.chunk_size_for(100_000, 125e-6, 2) == 7_143
    for n, workers in ((99_999, 2), (123_457, 3), (10**6, 4), (5_000, 2)):
        c = chunking.chunk_size_for(n, 125e-6, workers)
        assert -(-n // c) % workers == 0 and -(-n // c) >= chunking.CHUNKS_PER_WORKER * workers
    assert chunking.chunk_size_for(10**9, 1e-9, 1) == chunking.MAX_CHUNK


def test_a_sweep_sizes_its_chunks_and_gives_the_fixed_size_numbers(tmp_path, monkeypatch):
    monkeypatch.setattr(chunking, "TARGET_CHUNK_S", 0.02)  # several chunks of a small study
    auto = parse_study(STUDY.format(chunk='"auto"'))
    a = sweep(auto, tmp_path / "a.parquet", progress=False)
    assert sweep(parse_study(STUDY.format(chunk=64)), tmp_path / "f.parquet",
                 progress=False)["chunk_size"] == 64
    assert 1 <= a["chunk_size"] <= auto.n_cases and a["chunks"] == math.ceil(
        auto.n_cases / a["chunk_size"])
    ra, rf = read_results(tmp_path / "a.parquet"), read_results(tmp_path / "f.parquet")
    assert ra["status"] == rf["status"] and ra["case"] == rf["case"]
    for col in ("omega_1_rad_s", "peak_transmissibility"):
        # the same numbers to rounding (stacked products of another size round differently)
        np.testing.assert_allclose(ra[col], rf[col], rtol=1e-12)


def test_an_interrupted_auto_run_resumes_with_its_own_chunk_size(tmp_path, monkeypatch):
    monkeypatch.setattr(chunking, "TARGET_CHUNK_S", 0.01)
    study = parse_study(STUDY.format(chunk='"auto"'))
    out = tmp_path / "r.parquet"

    def stop(chunk):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(study, out, progress=False, on_chunk=stop)
    manifest = json.loads((tmp_path / "r.parquet.parts" / "manifest.json").read_text())
    monkeypatch.setattr(chunking, "TARGET_CHUNK_S", 10.0)  # a new measurement would differ
    done = sweep(study, out, resume=True, progress=False)
    assert done["chunk_size"] == manifest["chunk_size"]
    assert done["evaluated_chunks"] == done["chunks"] - 1
    assert read_results(out)["case"] == list(range(study.n_cases))


def test_the_seat_study_example_still_reads(tmp_path):
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "examples" / "study-seat.toml"
    assert not read_study(path).chunk_auto
