"""Design studies: the batched engine against the single-case API, the study file's
checks, kill and resume (a process, a Dask worker), optimisation and the report."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyarrow")

from mixervib.study.evaluate import evaluate_cases  # noqa: E402
from mixervib.study.runner import read_results, sweep  # noqa: E402
from mixervib.study.spec import StudyError, parse_study, read_study  # noqa: E402

GRID = """
[study]
preset = "typical"
load_cases = ["empty", "full"]
chunk_size = {chunk}
[parameters]
k_P = {{ grid = [40e3, 120e3], num = 3 }}
iff_gain = {{ values = [0.0, 20.0] }}
{extra}
[analyses]
metrics = ["modes", "transmissibility", "iff", "ride"]
[ride]
road_class = "C"
speed_kmh = 60.0
[[constraints]]
metric = "seat_rel_disp_rms_m"
max = 0.0075
"""

SCATTER = """
[sampling]
method = "lhs"
n = {n}
[parameters.m_V]
distribution = "uniform"
relative = 0.2
[parameters.k_F]
distribution = "normal"
mean = 1.5e6
std = 2e5
low = 1e6
high = 2e6
"""


def _study(tmp_path, chunk=5, n=None, name="study.toml"):
    extra = "" if n is None else SCATTER.format(n=n)
    path = tmp_path / name
    path.write_text(GRID.format(chunk=chunk, extra=extra))
    return path


def test_grid_study_equals_the_single_case_api(tmp_path):
    import mixervib as mv
    from mixervib.comfort.ride import ride
    from mixervib.control.iff import IFFController, closed_loop
    from mixervib.control.performance import peak_in_window
    from mixervib.control.robustness import seat_mode_damping
    from mixervib.params.loading import load_case

    study = read_study(_study(tmp_path))
    r = evaluate_cases(study, range(study.n_cases))
    assert study.n_cases == 12 and r["case"] == list(range(12))
    for k in range(study.n_cases):
        p = replace(load_case(mv.load_params(preset="typical"), r["load_case"][k]),
                    k_P=r["k_P"][k])
        car = mv.HalfCar(p)
        g = r["iff_gain"][k]
        ss = car.state_space()
        cl = closed_loop(ss, IFFController(g)) if g > 0 else ss
        md = mv.modes(car)
        w1 = md.omega_rad_s[0]
        peak_p = peak_in_window(ss, 0.5 * w1, 2 * w1)[0]
        peak_a = peak_in_window(cl, 0.5 * w1, 2 * w1)[0]
        rd = ride(car, "C", 60.0, control="iff" if g > 0 else "none", gain=g)
        ref = {f"omega_{j + 1}_rad_s": md.omega_rad_s[j] for j in range(6)}
        ref.update(zeta_seat=seat_mode_damping(cl.A, car), peak_transmissibility=peak_a,
                   iff_peak_reduction_db=20 * np.log10(peak_p / peak_a),
                   a_w_rms=rd.exposure.a_w_rms, a8=rd.exposure.a8,
                   seat_disp_rms_m=rd.seat_rms_disp_m)
        for key, value in ref.items():
            assert r[key][k] == pytest.approx(value, rel=1e-9, abs=1e-12), (key, k)
        assert r["status"][k] == "ok" and r["iff_stable"][k] is True
        assert r["feasible"][k] == (r["seat_rel_disp_rms_m"][k] <= 0.0075)


def test_compiled_peak_search_equals_the_stacked_one(monkeypatch):
    """The numba window search against its numpy twin on the same closed loops (passive
    and IFF): the peak to 1e-12; where it lies to 1e-7, the flat top's own precision."""
    from mixervib.linear import kernels
    from mixervib.linear.batch import stacked_matrices
    from mixervib.study import evaluate as ev
    from mixervib.vehicles.halfcar import HalfCar

    compiled, twin = kernels.TWINS["window_peak"]
    if compiled is None:
        pytest.skip("numba is not installed")
    import mixervib as mv

    car = HalfCar(mv.load_params(preset="typical"))
    rng = np.random.default_rng(3)
    mats = stacked_matrices(car, {"k_P": rng.uniform(2e4, 2e5, 40),
                                  "c_P": rng.uniform(100.0, 4000.0, 40)})
    gain = np.where(np.arange(40) % 2 == 0, 0.0, rng.uniform(1.0, 80.0, 40))
    lay = ev.layout_of(car)
    modal = ev._closed_loop(lay, car.model, mats, gain)
    w1 = np.sqrt(np.linalg.eigvals(np.linalg.solve(mats["M"], mats["K"])).real.min(axis=1))
    row = lay.outputs.index("seat_disp")
    monkeypatch.setattr(kernels, "window_peak", compiled)
    fast = ev._peak(modal, row, 0.5 * w1, 2.0 * w1)
    monkeypatch.setattr(kernels, "window_peak", twin)
    slow = ev._peak(modal, row, 0.5 * w1, 2.0 * w1)
    np.testing.assert_allclose(fast[0], slow[0], rtol=1e-12)
    np.testing.assert_allclose(fast[1], slow[1], rtol=1e-7)
    assert np.all((fast[1] >= 0.5 * w1) & (fast[1] <= 2.0 * w1))


def test_compiled_ride_spectra_equal_the_stacked_sums(monkeypatch):
    """The numba spectra kernel against its numpy twin, passive and IFF, with the
    wheelbase varied so that cases have different rear-input delays."""
    from mixervib.linear import kernels

    compiled, twin = kernels.TWINS["residue_spectra"]
    if compiled is None:
        pytest.skip("numba is not installed")
    study = parse_study("""
[study]
preset = "typical"
load_cases = ["full"]
[parameters]
L_F = { values = [1.6, 2.1, 2.6] }
c_P = { values = [300.0, 2000.0] }
iff_gain = { values = [0.0, 35.0] }
[analyses]
metrics = ["ride"]
[ride]
road_class = "D"
speed_kmh = 45.0
""")
    monkeypatch.setattr(kernels, "residue_spectra", compiled)
    fast = evaluate_cases(study, range(study.n_cases))
    monkeypatch.setattr(kernels, "residue_spectra", twin)
    slow = evaluate_cases(study, range(study.n_cases))
    assert len(set(fast["L_F"])) == 3 and all(s == "ok" for s in fast["status"])
    for col in ("a_w_rms", "a8", "seat_disp_rms_m", "seat_rel_disp_rms_m",
                "front_susp_defl_rms_m", "rear_susp_defl_rms_m", "actuator_force_rms_n"):
        np.testing.assert_allclose(fast[col], slow[col], rtol=1e-12, atol=1e-300)


def test_scattered_study_is_reproducible_and_cases_are_independent_of_chunking(tmp_path):
    a = read_study(_study(tmp_path, chunk=7, n=6))
    b = read_study(_study(tmp_path, chunk=50, n=6, name="b.toml"))
    assert a.n_cases == 12 * 6 and a.digest() != b.digest()  # chunking is part of a study
    ra = evaluate_cases(a, range(a.n_cases))
    rb = evaluate_cases(b, range(30, 45))
    for key in ("m_V", "k_F", "a_w_rms", "omega_1_rad_s"):
        assert ra[key][30:45] == rb[key]
    m_v = np.array(ra["m_V"])
    assert np.all((m_v > 0) & np.isfinite(m_v))
    k_f = np.array(ra["k_F"])
    assert k_f.min() >= 1e6 and k_f.max() <= 2e6


def test_an_invalid_sample_is_recorded_with_its_reason_and_the_study_goes_on(tmp_path):
    text = GRID.format(chunk=10, extra="").replace(
        "[analyses]", "[sampling]\nn = 8\nmethod = \"random\"\n[parameters.k_P]\n"
        "distribution = \"normal\"\nmean = 2e4\nstd = 4e4\nlow = -1e5\nhigh = 1e5\n"
        "[analyses]").replace("k_P = { grid = [40e3, 120e3], num = 3 }\n", "")
    study = parse_study(text)
    r = evaluate_cases(study, range(study.n_cases))
    bad = [k for k, v in enumerate(r["k_P"]) if v <= 0]
    assert bad and all(r["status"][k] == "invalid" for k in bad)
    assert all("k_P" in r["error"][k] and "outside its range" in r["error"][k] for k in bad)
    assert all(r["a_w_rms"][k] is None for k in bad)
    good = [k for k in range(study.n_cases) if k not in bad]
    assert all(r["status"][k] == "ok" and r["a_w_rms"][k] > 0 for k in good)


@pytest.mark.parametrize("edit, message", [
    (("k_P = {", "kP = {"), "parameters.kP: unknown parameter (did you mean k_P?)"),
    (("grid = [40e3, 120e3], num = 3", "grid = [40e3, 40e3], num = 3"), "empty range"),
    (("iff_gain = { values = [0.0, 20.0] }", "iff_gain = { values = [] }"), "empty list"),
    (("iff_gain = { values = [0.0, 20.0] }",
      "k_F = { distribution = \"normal\", mean = 1e6, std = 1e5 }"),
     "a normal distribution without bounds for k_F"),
    (("metrics = [", "metrics = [\"modez\", "), "metric 'modez'"),
    (("max = 0.0075", "maxx = 0.0075"), "unknown entry 'maxx'"),
])
def test_bad_study_files_are_one_clear_line_before_any_work(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text(GRID.format(chunk=5, extra="").replace(*edit))
    out = tmp_path / "r.parquet"
    proc = subprocess.run([sys.executable, "-m", "mixervib.cli", "sweep", str(path), "-o",
                           str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr
    assert not out.exists() and not (tmp_path / "r.parquet.parts").exists()


def test_sweep_writes_one_row_a_case_without_timing_columns(tmp_path):
    study = read_study(_study(tmp_path, chunk=5))
    out = tmp_path / "r.parquet"
    summary = sweep(study, out, progress=False)
    assert summary["cases"] == 12 and summary["chunks"] == 3
    r = read_results(out)
    assert r["case"] == list(range(12))
    assert not any(("time" in c or "host" in c or "second" in c) for c in r)
    ref = evaluate_cases(study, range(12))
    assert r["a_w_rms"] == ref["a_w_rms"]
    log = [json.loads(x) for x in (tmp_path / "r.parquet.log").read_text().splitlines()]
    assert sorted(e["chunk"] for e in log) == [0, 1, 2] and all(e["seconds"] > 0 for e in log)
    with pytest.raises(StudyError, match="exists"):
        sweep(study, out, progress=False)
    assert sweep(study, out, resume=True, progress=False)["evaluated_chunks"] == 0


def _tables_equal(a, b):
    import pyarrow.parquet as pq

    ta, tb = pq.read_table(a), pq.read_table(b)
    assert ta.schema.equals(tb.schema)
    assert ta.equals(tb)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT], ids=["kill-9", "ctrl-c"])
def test_killed_sweep_resumes_to_the_same_file(tmp_path, sig):
    path = _study(tmp_path, chunk=3, n=40)  # 160 chunks: the run outlasts the signal
    study = read_study(path)
    ref = tmp_path / "ref.parquet"
    sweep(study, ref, progress=False)
    for attempt in range(3):  # a run the poll missed (it ended first) is tried again
        out = tmp_path / f"r{attempt}.parquet"
        parts = tmp_path / f"r{attempt}.parquet.parts"
        proc = subprocess.Popen([sys.executable, "-m", "mixervib.cli", "sweep", str(path),
                                 "-o", str(out), "--quiet"], stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 120
        while time.time() < deadline and len(list(parts.glob("chunk-*.parquet"))) < 3 \
                and proc.poll() is None:
            time.sleep(0.01)
        if proc.poll() is None:
            break
        proc.communicate()  # on a busy machine the whole run can end between two polls
    proc.send_signal(sig)
    _, err = proc.communicate()
    written = len(list(parts.glob("chunk-*.parquet")))
    assert not out.exists() and 3 <= written < study.n_chunks, written
    others = sorted(p.name for p in parts.iterdir() if not p.name.startswith("chunk-"))
    if sig == signal.SIGKILL:  # no clean-up runs: a temporary may stay, hidden and ignored
        assert [n for n in others if not n.startswith(".chunk-")] == ["manifest.json"]
    else:  # interrupted cleanly: no temporary left at all
        assert others == ["manifest.json"]
    if sig == signal.SIGINT:  # one line saying what is saved and how to go on
        assert proc.returncode == 130 and "Traceback" not in err, (proc.returncode, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and f"{written} of {study.n_chunks} chunks" in lines[0]
        assert "--resume" in lines[0]
    with pytest.raises(StudyError, match="unfinished run"):
        sweep(study, out, progress=False)
    summary = sweep(study, out, resume=True, progress=False)
    assert summary["evaluated_chunks"] == study.n_chunks - written
    _tables_equal(out, ref)
    assert not parts.exists()


def _local_cluster(n_workers: int = 2, **kwargs):
    from mixervib.study.dask_plugin import local_cluster

    return local_cluster(n_workers, **kwargs)


def test_dask_local_cluster_survives_a_killed_worker(tmp_path):
    pytest.importorskip("distributed")
    study = read_study(_study(tmp_path, chunk=2, n=4))
    ref = tmp_path / "ref.parquet"
    sweep(study, ref, progress=False)
    out = tmp_path / "dask.parquet"
    with _local_cluster() as (cluster, client):
        pids = list(client.run(os.getpid).values())
        assert len(pids) == 2
        killed = []

        def kill_one(chunk):
            if not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(chunk)

        done = {}
        runner = threading.Thread(target=lambda: done.update(sweep(
            study, out, scheduler=cluster.scheduler_address, progress=False,
            on_chunk=kill_one)))
        runner.start()
        runner.join(timeout=240)
        assert not runner.is_alive() and killed
    assert done["evaluated_chunks"] == study.n_chunks
    _tables_equal(out, ref)


def test_dask_workers_warm_up_once_and_write_their_own_parts(tmp_path):
    pytest.importorskip("distributed")
    study = read_study(_study(tmp_path, chunk=3, n=4))
    ref = tmp_path / "ref.parquet"
    sweep(study, ref, progress=False)
    out = tmp_path / "dask.parquet"
    with _local_cluster() as (cluster, client):
        sweep(study, out, scheduler=cluster.scheduler_address, progress=False,
              workers_write=True)
        warm = client.run(lambda dask_worker: dask_worker.mixervib_warm_up_s)
    assert len(warm) == 2 and all(s > 0 for s in warm.values())  # the plugin, per worker
    _tables_equal(out, ref)
    entries = [json.loads(line) for line in (tmp_path / "dask.parquet.log").read_text()
               .splitlines()]
    assert len(entries) == study.n_chunks
    assert all(e["written_s"] > 0 and e["pid"] != os.getpid() for e in entries)


def test_the_local_cluster_s_workers_run_without_malloc_trim_or_profiler(monkeypatch):
    """sweep(workers=N)'s settings: the nanny's MALLOC_TRIM_THRESHOLD_ (which pins glibc's
    mmap threshold: 19 % a chunk, docs/studies.md) is not in a worker's environment,
    and Dask's sampling profiler is off there; Dask's own default sets both. Each worker
    runs the kernels on one thread whatever MIXERVIB_THREADS this process has (the
    nanny's argument, not a setting). Either way this
    process's environment is as it was once the cluster closes (the nanny writes its
    workers' variables into it)."""
    pytest.importorskip("distributed")
    import dask

    from mixervib.study.dask_plugin import LOCAL_CLUSTER_CONFIG

    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    monkeypatch.setenv("MIXERVIB_THREADS", "2")  # this process's: the workers take 1
    before = dict(os.environ)

    def worker_settings():
        from mixervib.threads import thread_count

        return (os.environ.get("MALLOC_TRIM_THRESHOLD_"),
                dask.config.get("distributed.worker.profile.enabled"), thread_count())

    for config, want in ((LOCAL_CLUSTER_CONFIG, (None, False, 1)),
                         ({}, ("65536", True, 1))):
        with _local_cluster(1, config=config) as (_, client):
            got = list(client.run(worker_settings).values())
        assert got == [want]
        assert dict(os.environ) == before


def test_unreachable_scheduler_is_one_clear_error_and_writes_nothing(tmp_path, monkeypatch):
    from mixervib.study import runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1)
    study = read_study(_study(tmp_path))
    out = tmp_path / "r.parquet"
    with pytest.raises(StudyError, match="could not be reached in 1 s") as info:
        sweep(study, out, scheduler="tcp://127.0.0.1:1", progress=False)
    assert "\n" not in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.toml"]


def test_sweep_with_workers_starts_a_local_cluster(tmp_path):
    pytest.importorskip("distributed")
    path = _study(tmp_path, chunk=6)
    out = tmp_path / "w.parquet"
    proc = subprocess.run([sys.executable, "-m", "mixervib.cli", "sweep", str(path), "-o",
                           str(out), "--workers", "2", "--json", "--quiet"],
                          capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert {"output", "cases", "chunks", "evaluated_chunks", "status_counts"} <= set(d)
    ref = tmp_path / "ref.parquet"
    sweep(read_study(path), ref, progress=False)
    _tables_equal(out, ref)


def test_optimise_finds_the_grid_minimum(tmp_path):
    from mixervib.study.optimise import optimise

    text = """
[study]
preset = "typical"
load_cases = ["empty", "full"]
[parameters]
c_P = { grid = [300.0, 8000.0], num = 2 }
[analyses]
metrics = ["transmissibility"]
[optimise]
objective = "peak_transmissibility"
statistic = "max"
variables = { c_P = [300.0, 8000.0] }
"""
    study = parse_study(text)
    res = optimise(study)
    scan = parse_study(text.replace("num = 2", "num = 400"))
    r = evaluate_cases(scan, range(scan.n_cases))
    worst = np.max(np.array(r["peak_transmissibility"]).reshape(400, 2), axis=1)
    assert res.success
    assert res.objective <= worst.min() * (1 + 1e-6)
    grid_best = np.linspace(300.0, 8000.0, 400)[np.argmin(worst)]
    assert res.variables["c_P"] == pytest.approx(grid_best, rel=0.05)


def test_first_order_sobol_of_a_known_function():
    from mixervib.study.report import first_order_sobol

    x1, x2 = np.meshgrid(np.linspace(0, 1, 20), np.linspace(0, 1, 20), indexing="ij")
    y = 3 * x1 + 0.0 * x2
    res = {"case": list(range(400)), "k_P": x1.ravel().tolist(), "c_P": x2.ravel().tolist(),
           "load_case": ["as-given"] * 400, "a_w_rms": y.ravel().tolist(),
           "status": ["ok"] * 400, "error": [None] * 400}
    s = first_order_sobol(res, "a_w_rms")
    assert s["k_P"] == pytest.approx(1.0) and s["c_P"] == pytest.approx(0.0, abs=1e-12)


def test_sweep_report_writes_plots_and_a_self_contained_page(tmp_path):
    study = read_study(_study(tmp_path, chunk=12, n=3))
    out = tmp_path / "r.parquet"
    sweep(study, out, progress=False)
    proc = subprocess.run([sys.executable, "-m", "mixervib.cli", "sweep-report", str(out),
                           "-o", str(tmp_path / "rep"), "--json"],
                          capture_output=True, text=True, timeout=240,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    for name in ("metric_vs_parameters", "sensitivity", "feasible_region"):
        for suffix in (".png", ".svg"):
            assert (tmp_path / "rep" / f"{name}{suffix}").stat().st_size > 1000
    html = (tmp_path / "rep" / "index.html").read_text()
    assert html.count("data:image/png;base64,") == 3 and "src=\"http" not in html
    assert d["cases"] == study.n_cases and set(d["sobol_first_order"]) >= {"k_P", "iff_gain"}
    assert d["feasible_region"]["x"] == "k_P" and d["feasible_region"]["y"] == "iff_gain"


def test_sweep_report_feasible_pair_is_completed_or_refused(tmp_path):
    from mixervib.study.report import sweep_report

    study = read_study(_study(tmp_path, chunk=12))
    out = tmp_path / "r.parquet"
    sweep(study, out, progress=False)
    d = sweep_report(out, tmp_path / "one", y="k_P")  # the missing axis: the other input
    assert (d["feasible_region"]["x"], d["feasible_region"]["y"]) == ("iff_gain", "k_P")
    with pytest.raises(StudyError, match="both 'k_P'"):
        sweep_report(out, tmp_path / "same", x="k_P", y="k_P")
    assert not (tmp_path / "same").exists()


# --- sensitivity: an estimator that is right for crossed designs ---------------------------

def test_sobol_indices_of_the_ishigami_function():
    # Ishigami (a = 7, b = 0.1): S1 = 0.3139, S2 = 0.4424, S3 = 0 (Saltelli et al. 2008)
    from mixervib.study.sensitivity import first_order_indices

    rng = np.random.default_rng(1)
    x = rng.uniform(-np.pi, np.pi, (20000, 3))
    y = np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
    r = first_order_indices({f"x{i + 1}": x[:, i] for i in range(3)}, y,
                            sampled={"x1", "x2", "x3"}, n_boot=100)
    for name, truth in (("x1", 0.3139), ("x2", 0.4424), ("x3", 0.0)):
        assert r[name].index == pytest.approx(truth, abs=0.015), name
        assert r[name].low <= truth <= r[name].high + 1e-12, name
        assert r[name].units == 20000


def _crossed(n_trucks, seed=5):
    """4 design levels x 2 load cases x n trucks (the same trucks at every level), with
    y = A + 2 X1 + X2 + 0.5 [full]: Var = 1.25 + 1/3 + 1/12 + 1/16."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(0, 1, (n_trucks, 2))
    A = np.repeat(np.arange(4.0), 2 * n_trucks)
    L = np.tile(np.repeat(["empty", "full"], n_trucks), 4)
    S = np.tile(np.arange(n_trucks), 8)
    y = A + 2 * X[S, 0] + X[S, 1] + 0.5 * (L == "full")
    total = 1.25 + 1 / 3 + 1 / 12 + 1 / 16
    truth = {"A": 1.25 / total, "load_case": (1 / 16) / total, "x1": (1 / 3) / total,
             "x2": (1 / 12) / total}
    return {"A": A, "load_case": L, "x1": X[S, 0], "x2": X[S, 1]}, y, S, truth


@pytest.mark.parametrize("n_trucks", [16, 400])
def test_sobol_indices_of_a_crossed_design_with_a_known_answer(n_trucks):
    from mixervib.study.sensitivity import first_order_indices

    inputs, y, unit, truth = _crossed(n_trucks)
    r = first_order_indices(inputs, y, unit=unit, sampled={"x1", "x2"}, n_boot=300)
    tol = 0.1 if n_trucks == 16 else 0.02
    for name, value in truth.items():
        assert r[name].low - 1e-12 <= value <= r[name].high + 1e-12, (name, r[name])
        assert r[name].index == pytest.approx(value, abs=tol), name
    assert r["x1"].units == n_trucks and r["x1"].groups == int(np.sqrt(n_trucks))
    # the given-data estimator on distinct values gave x1 and x2 one and the same index,
    # the whole truck-to-truck variance: each distinct value is one truck
    old = {k: np.var([y[inputs[k] == v].mean() for v in np.unique(inputs[k])]) / np.var(y)
           for k in ("x1", "x2")}
    assert old["x1"] == pytest.approx(old["x2"], rel=1e-12)
    assert abs(r["x1"].index - r["x2"].index) > 0.05


def test_sweep_report_sensitivity_of_the_example_study_is_not_the_truck_variance(tmp_path):
    from mixervib.study.report import sobol_indices
    from mixervib.study.runner import design, read_results

    study = read_study(Path(__file__).parent.parent / "examples" / "study-seat.toml")
    out = tmp_path / "seat.parquet"
    sweep(study, out, progress=False)
    d = sobol_indices(read_results(out), "a_w_rms", design(study), n_boot=100)
    scatter = [d[k].index for k in ("m_P", "k_F", "k_R", "k_WF", "k_WR")]
    assert len({round(v, 6) for v in scatter}) > 1  # once all 0.0371586...
    assert sum(v.index for v in d.values()) <= 1.0 + 1e-9
    assert all(v.units == 16 for k, v in d.items() if k in ("m_P", "m_V", "k_F"))



def test_ride_sums_redo_flagged_cases_by_the_guarded_solve(monkeypatch):
    """A case the spectra kernel flags (its rounding bound too large for the guard) is
    recomputed by the guarded residue form, which solves (j w I - A) X = B where the sum
    is doubtful. With an absurd condition number every case and frequency takes that
    route; on these well-conditioned trucks it must give the kernel's sums (an
    independent algorithm: LU solves instead of eigenvector sums)."""
    from mixervib.linear import residues

    study = parse_study("""
[study]
preset = "typical"
load_cases = ["full"]
[parameters]
L_F = { values = [1.6, 2.6] }
iff_gain = { values = [0.0, 35.0] }
[analyses]
metrics = ["ride"]
[ride]
road_class = "C"
speed_kmh = 60.0
""")
    fast = evaluate_cases(study, range(study.n_cases))
    monkeypatch.setattr(residues, "equilibrated_cond",
                        lambda V, Vinv=None: np.full(V.shape[0], 1e30))
    solved = evaluate_cases(study, range(study.n_cases))
    assert all(s == "ok" for s in solved["status"])
    for col in ("a_w_rms", "seat_disp_rms_m", "front_susp_defl_rms_m",
                "actuator_force_rms_n"):
        np.testing.assert_allclose(solved[col], fast[col], rtol=1e-9, atol=1e-300)
