"""mixervib benchmarks: each case timed against the library a user would otherwise call.

Prints one table and writes ``{"rows": [{"case", "ours_s", "baseline", "baseline_s",
"ratio", "max_rel_error", ...}], "fem_timings": [...], "roofs", "thread_pools"}`` to
``--out``. BLAS is pinned to one thread (environment before numpy loads, then
threadpoolctl, whose report is printed and saved); mixervib's own threads (the FRF's
frequency blocks and a stack's variants, :mod:`mixervib.threads`) use the machine's
cores, as they do for a user (``MIXERVIB_THREADS``, set here since ``OMP_NUM_THREADS=1``
would otherwise pin them too; the FRF rows also time one thread, and the Dask rows'
baseline is the one-process sweep on one). Every timing is the median of repeated runs
after a warm-up, in this one process, with the spread (min to max); the fast paths' rows
time ours and the baseline in alternation (:func:`timed_together`).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
os.environ.setdefault("MIXERVIB_THREADS", str(len(os.sched_getaffinity(0))))

import argparse  # noqa: E402
import contextlib  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from threadpoolctl import threadpool_info, threadpool_limits  # noqa: E402

# the environment above covers subprocesses and libraries read at load time; threadpoolctl
# pins every BLAS/OpenMP pool already loaded in this process, and reports what it pinned
threadpool_limits(limits=1)


def machine_roofs() -> dict:
    """This machine's measured roofs for the hardware-limit estimate: one core's
    floating-point rate (a 1,500 x 1,500 BLAS matrix product, the best it does) and its
    memory bandwidth (a 256 MB copy: bytes read plus bytes written)."""
    a = np.random.default_rng(0).normal(size=(1500, 1500))
    a @ a
    t_mm = min(_wall(lambda: a @ a) for _ in range(3))
    big = np.ones(32_000_000)
    dst = np.empty_like(big)
    np.copyto(dst, big)
    t_cp = min(_wall(lambda: np.copyto(dst, big)) for _ in range(3))
    return {"flops_per_s": 2 * 1500**3 / t_mm, "bytes_per_s": 2 * big.nbytes / t_cp}


def roofs_around(fn, run_roofs: dict):
    """``fn()`` between two measurements of the roofs, and their mean: a row's limit from
    the roofs of its own minutes, since this VM's speed moves within a run (the run's
    roofs, measured at its start, moved by 19 % (compute) and 35 % (memory) between three
    runs on 2026-12-21). Returns fn's result, the mean roofs, and the record of both
    measurements with the run's roofs beside them."""
    before = machine_roofs()
    result = fn()
    after = machine_roofs()
    roofs = {k: (before[k] + after[k]) / 2 for k in before}
    return result, roofs, {**roofs, "before": before, "after": after, "run": run_roofs}


def _wall(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def hardware_limit(n_modes, m, p, foh, roofs) -> dict:
    """Steps per second the hardware allows a modal time response, and why.

    Per step: flops 2 (4 n) for the recursion (n complex multiply-adds), 2 (2 n m) per
    hold term for the forcing, 2 (2 n p) for the outputs; bytes 8 (m + m + m + p): the
    user's input samples read, the model input matrix written and read, the outputs
    written. The dependent chain (one complex multiply-add per step per mode, the modes
    independent) is 2 fused multiply-adds deep, about 8 cycles: at 3 GHz 375 M steps/s,
    far above the other two roofs, so it is not what binds.
    """
    flops = 2 * (4 * n_modes + 2 * n_modes * m * (2 if foh else 1) + 2 * n_modes * p)
    nbytes = 8 * (3 * m + p)
    compute = roofs["flops_per_s"] / flops
    memory = roofs["bytes_per_s"] / nbytes
    latency = 3.0e9 / 8
    limit = min(compute, memory, latency)
    bound = {compute: "compute", memory: "memory", latency: "latency"}[limit]
    return {"flops_per_step": flops, "bytes_per_step": nbytes,
            "limit_steps_per_s": limit, "bound_by": bound}


def timed(fn, repeat, budget_s=1.0):
    """Median, min and max of at least ``repeat`` runs after a warm-up; a run of a few
    milliseconds is repeated until ``budget_s`` is spent, so that this machine's
    scheduling noise does not decide a ratio."""
    fn()  # warm-up (compilation, caches)
    times = []
    result = None
    while len(times) < repeat or (sum(times) < budget_s and len(times) < 1000):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), max(times), result


def timed_together(slow, fast, slow_repeat, fast_repeat, budget_s=1.0):
    """The baseline ``slow`` and each of ``fast`` (ours; ours on one thread) timed in
    alternation: a batch of each fast function, then one baseline run, ``slow_repeat``
    times, then a last batch. A change of this shared machine's speed (it moves by 20-40 %
    within minutes) then meets both sides of the ratio, which timing one side after the
    other did not. Each fast function runs at least ``fast_repeat`` times in all, and
    each batch until its share of ``budget_s`` is spent. Returns :func:`timed`'s tuple for
    the baseline and a list of them for ``fast``."""
    slow()  # warm-up
    for fn in fast:
        fn()
    batches = max(1, slow_repeat) + 1
    per_batch = -(-fast_repeat // batches)
    slow_times, fast_times = [], [[] for _ in fast]
    slow_result, fast_results = None, [None] * len(fast)

    def batch():
        for k, fn in enumerate(fast):
            spent = count = 0
            while count < per_batch or (spent < budget_s / batches and count < 1000 // batches):
                t0 = time.perf_counter()
                fast_results[k] = fn()
                fast_times[k].append(time.perf_counter() - t0)
                spent, count = spent + fast_times[k][-1], count + 1

    for _ in range(batches - 1):
        batch()
        t0 = time.perf_counter()
        slow_result = slow()
        slow_times.append(time.perf_counter() - t0)
    batch()

    def summary(times, result):
        return statistics.median(times), min(times), max(times), result

    return summary(slow_times, slow_result), [summary(t, r) for t, r in
                                              zip(fast_times, fast_results, strict=True)]


def one_thread(fn):
    """``fn`` run with mixervib's kernels on one thread (the rows' second figure)."""
    def run():
        with _one_thread():
            return fn()
    return run


def rel_error(ours, ref):
    ours, ref = np.asarray(ours), np.asarray(ref)
    scale = np.abs(ref).max()
    return float(np.max(np.abs(ours - ref)) / scale) if scale > 0 else 0.0


def row(case, ours, baseline_name, base, err, **extra):
    return {"case": case, "ours_s": ours[0], "ours_spread_s": [ours[1], ours[2]],
            "baseline": baseline_name, "baseline_s": base[0],
            "baseline_spread_s": [base[1], base[2]], "ratio": base[0] / ours[0],
            "max_rel_error": err, **extra}


def _ride_signals(car):
    """The inputs (every tyre, engine and drum) and outputs (seat, the foremost and the
    rearmost suspension) a time response row drives and reads, for any vehicle."""
    road = [t.input for t in car.tyres()]
    susp = [o for o in car.model.outputs if o.endswith("_susp_defl")]
    return road + ["engine_force", "drum_force"], ["seat_acc", "seat_disp", susp[0], susp[-1]]


def _label(car) -> str:
    return "half-car" if not hasattr(car, "spec") else car.name


def _loop_form() -> str:
    """The form of the time response's loop the last run used (its shape named)."""
    from mixervib.linear.kernels import generated

    forms = generated.forms()
    if not forms:
        return "blocked engine (no generated loop)"
    (n, m, p, foh), name = list(forms.items())[-1]
    return f"{name} ({n} modes, {m} inputs, {p} outputs, {'FOH' if foh else 'ZOH'})"


def case_time_passive(car, steps, repeat, roofs):
    from scipy import signal

    import mixervib as mv
    from mixervib.linear.time import time_grid

    ins, outs = _ride_signals(car)
    ss = car.state_space().select(inputs=ins, outputs=outs)
    t = time_grid(steps * 1e-4, 1e-4)
    rng = np.random.default_rng(1)
    u = np.cumsum(rng.normal(size=(len(ins), t.size)), axis=1) * 1e-6
    u[-2:] *= 1e6
    # from zero: a damped tyre's state carries E u(0), which lsim's x(0) = 0 would set moving
    u -= u[:, :1]
    inputs = dict(zip(ss.inputs, u, strict=True))
    sys_s = ss.to_scipy()
    (base, (ours,)), roofs, measured = roofs_around(lambda: timed_together(
        lambda: signal.lsim(sys_s, u.T, t, interp=False)[1].T,
        [lambda: mv.simulate(ss, t, inputs, hold="zoh").y], max(1, repeat // 2), repeat),
        roofs)
    hw = {**hardware_limit(len(car.dofs), len(ins), len(outs), False, roofs),
          "roofs": measured}
    return row(f"time response, passive {_label(car)}, {steps:,} steps, {len(ins)} inputs "
               "(ZOH)", ours, "scipy.signal.lsim (interp=False)", base,
               rel_error(ours[3], base[3]), steps_per_s=steps / ours[0], hardware=hw,
               loop=_loop_form(),
               hardware_fraction=steps / ours[0] / hw["limit_steps_per_s"])


def case_time_iff(car, steps, repeat, roofs):
    import control

    import mixervib as mv
    from mixervib.control.iff import IFFController, closed_loop
    from mixervib.linear.time import time_grid

    road = [t.input for t in car.tyres()]
    cl = closed_loop(car.state_space(), IFFController(20.0)).select(
        inputs=road, outputs=["seat_acc", "seat_disp"])
    t = time_grid(steps * 1e-4, 1e-4)
    rng = np.random.default_rng(2)
    u = np.cumsum(rng.normal(size=(len(road), t.size)), axis=1) * 1e-6
    u -= u[:, :1]  # from rest in both (see case_time_passive)
    inputs = dict(zip(cl.inputs, u, strict=True))
    sys_c = cl.to_control()
    (base, (ours,)), roofs, measured = roofs_around(lambda: timed_together(
        lambda: control.forced_response(sys_c, T=t, U=u).outputs,
        [lambda: mv.simulate(cl, t, inputs, hold="foh").y], 1, repeat), roofs)
    hw = {**hardware_limit(len(car.dofs) + 1, len(road), 2, True, roofs),  # and the integrator
          "roofs": measured}
    return row(f"time response, IFF closed loop of the {_label(car)} ({cl.A.shape[0]} states)"
               f", {steps:,} steps (FOH)", ours, "control.forced_response", base,
               rel_error(ours[3], base[3]), steps_per_s=steps / ours[0], hardware=hw,
               loop=_loop_form(),
               hardware_fraction=steps / ours[0] / hw["limit_steps_per_s"])


def case_frf(car, repeat):
    import control

    import mixervib as mv

    full = car.state_space()  # the outputs without the road's velocity (python-control's)
    ss = full.select(outputs=[o for o, d in zip(full.outputs, full.D_dot, strict=True)
                              if not d.any()])
    w = np.geomspace(1.0, 1.0e4, 2000)
    sys_c = ss.to_control()

    def ours_fn():
        return mv.frequency_response(ss, list(ss.inputs), list(ss.outputs), w).H

    base, (ours, one) = timed_together(lambda: control.frequency_response(sys_c, w).complex,
                                       [ours_fn, one_thread(ours_fn)], repeat, repeat)
    return row(f"FRF of the {_label(car)}, all {len(ss.inputs)} inputs to all "
               f"{len(ss.outputs)} outputs, 2,000 frequencies", ours,
               "control.frequency_response", base, rel_error(ours[3], base[3]),
               threads=_threads(), one_thread_s=one[0], one_thread_ratio=base[0] / one[0])


def _threads() -> int:
    from mixervib.threads import thread_count

    return thread_count()


@contextlib.contextmanager
def _one_thread():
    """mixervib's kernels on one thread for the block (the rows' second figure)."""
    saved = os.environ.get("MIXERVIB_THREADS")
    os.environ["MIXERVIB_THREADS"] = "1"
    try:
        yield
    finally:
        if saved is None:
            del os.environ["MIXERVIB_THREADS"]
        else:
            os.environ["MIXERVIB_THREADS"] = saved


def _variant_values(car, names, n, seed):
    rng = np.random.default_rng(seed)
    base = car.parameters() if hasattr(car, "spec") else car.params.to_dict(resolved=True)
    return {k: base[k] * rng.uniform(0.8, 1.2, n) for k in names}


def _scatter_names(car, kinds):
    """The half-car's names, or a vehicle's every parameter of these stems."""
    if not hasattr(car, "spec"):
        return kinds["half-car"]
    return [n for n in car.varied() if car.spec.info[n].stem in kinds["stems"]]


FRF_SCATTER = {"half-car": ["k_P", "c_P", "m_P", "k_F", "k_R", "k_WF", "k_WR", "m_V", "J"],
               "stems": ("k", "c", "mass", "pitch_inertia")}
MODES_SCATTER = {"half-car": ["k_P", "m_P", "k_F", "k_R", "k_WF", "k_WR", "k_M", "m_V", "J",
                              "m_F", "m_R"], "stems": ("k", "mass", "pitch_inertia",
                                                       "roll_inertia")}


def case_frf_variants(car, n_variants, repeat):
    import control

    from mixervib.linear.batch import batched_frf, stacked_matrices, state_matrices

    values = _variant_values(car, _scatter_names(car, FRF_SCATTER), n_variants, 3)
    so = car.model
    first = car.tyres()[0].input
    inputs = [so.inputs.index(first)]
    out = np.array([so.outputs.index("seat_acc")])
    w = np.geomspace(1.0, 2000.0, 500)

    def ours_fn():
        mats = stacked_matrices(car, values)
        return batched_frf(*state_matrices(mats, inputs, out), w)[:, 0, 0, :]

    systems = [car.with_values({k: float(v[i]) for k, v in values.items()})
               .state_space().select(inputs=[first], outputs=["seat_acc"]).to_control()
               for i in range(n_variants)]
    base, (ours, one) = timed_together(
        lambda: np.array([np.ravel(control.frequency_response(s, w).complex)
                          for s in systems]), [ours_fn, one_thread(ours_fn)], 1, repeat)
    return row(f"FRF of {n_variants:,} {_label(car)} variants ({len(values)} parameters), 500 "
               "frequencies, seat output (assembly included in ours)", ours,
               "loop of control.frequency_response", base, rel_error(ours[3], base[3]),
               threads=_threads(), one_thread_s=one[0], one_thread_ratio=base[0] / one[0])


def case_modes_variants(car, n_variants, repeat):
    from scipy import linalg

    from mixervib.linear.batch import batched_modes, stacked_matrices

    values = _variant_values(car, _scatter_names(car, MODES_SCATTER), n_variants, 4)
    mats = stacked_matrices(car, values)
    M, K = mats["M"], mats["K"]
    base, (ours,) = timed_together(
        lambda: np.array([np.sqrt(linalg.eigh(K[i], M[i], eigvals_only=True))
                          for i in range(n_variants)]), [lambda: batched_modes(M, K)], 1, repeat)
    return row(f"modes of {n_variants:,} {_label(car)} variants ({M.shape[1]} DOFs)", ours,
               "loop of scipy.linalg.eigh(K, M)", base, rel_error(ours[3], base[3]))


def case_nonlinear(duration_s, repeat):
    """mixer-6x4 on a rough road with lift-off, stops and dampers: the hermite integrator
    (the default) against solve_ivp (LSODA; Radau and BDF not timed in this row) at rtol
    1e-8 on the same equations written out (mixervib.vehicles.reference.nonlinear_rhs);
    the exact integrator timed beside it (``exact_s``, and its seat against the hermite
    one's, ``exact_vs_hermite``)."""
    from scipy.integrate import solve_ivp

    from mixervib.linear.time import assemble_inputs, time_grid
    from mixervib.vehicles import load_vehicle
    from mixervib.vehicles.catalogue import shipped_text
    from mixervib.vehicles.nonlinear import simulate_nonlinear
    from mixervib.vehicles.reference import dampers_of, nonlinear_rhs, reference_model

    car = load_vehicle("mixer-6x4")
    t = time_grid(duration_s, 1e-3)
    rng = np.random.default_rng(7)
    x = np.cumsum(rng.normal(size=t.size)) * 3e-4  # a rough random road under the steer tyre
    x -= np.linspace(0.0, x[-1], x.size)
    road = {"road": lambda tt: np.interp(tt, t, x)}
    v = 50 / 3.6
    elements = ("lift-off", "stops", "dampers")
    def run(integrator):
        return lambda: simulate_nonlinear(car, t, road, ["seat_disp"], speed_m_s=v,
                                          elements=elements, integrator=integrator).y

    ours = timed(run("hermite"), max(1, repeat // 3))
    exact = timed(run("exact"), max(1, repeat // 3))
    text = shipped_text("mixer-6x4")
    dampers = dampers_of(text)
    u = assemble_inputs(car.state_space(), t, road, v)
    rhs, _ = nonlinear_rhs(car, t, u, reference_model(text, "full", stops=True), dampers)
    n, seat = len(car.dofs), car.dofs.index("seat")

    def base_fn():
        sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(2 * n), method="LSODA", rtol=1e-8,
                        atol=1e-11, t_eval=t, max_step=1e-3)
        return sol.y[seat][None]

    base = timed(base_fn, 1)
    peak = np.abs(base[3]).max()
    return row(f"nonlinear, mixer-6x4 with lift-off, stops, dampers, {duration_s:g} s at 1 kHz",
               ours, "scipy solve_ivp (LSODA, rtol 1e-8)", base,
               float(np.abs(ours[3] - base[3]).max() / peak), exact_s=exact[0],
               exact_vs_hermite=rel_error(ours[3], exact[3]))


def case_nonlinear_every(duration_s, repeat):
    """mixer-6x4 with every element acting (lift-off, stops and end stops, dampers, both
    drive packs' friction, the seat's IFF loop at g = 300 saturating) on ISO 8608 class D
    at 60 km/h: the hermite integrator (the default) against the hybrid solve_ivp of
    mixervib.vehicles.hybrid_reference, LSODA at rtol 1e-9: of LSODA, BDF and Radau the
    fastest within 1e-6 of Radau at rtol 1e-10 on this record's seat (docs/nonlinear.md);
    ours also timed over 60 s (the issue's record, ``seconds_60``: the median of three), and
    the exact integrator on both records beside it."""
    from mixervib.control.iff import IFFController
    from mixervib.excitation.road import iso8608_profile
    from mixervib.linear.time import assemble_inputs, time_grid
    from mixervib.vehicles import load_vehicle
    from mixervib.vehicles.catalogue import shipped_text
    from mixervib.vehicles.hybrid_reference import hybrid_solution, leaves_of, seat_iff
    from mixervib.vehicles.nonlinear import simulate_nonlinear
    from mixervib.vehicles.reference import dampers_of, reference_model

    car, text, v, gain = load_vehicle("mixer-6x4"), shipped_text("mixer-6x4"), 60 / 3.6, 300.0

    def ours_on(t, integrator="hermite"):
        prof = iso8608_profile("D", length_m=v * t[-1] + 50.0, dx_m=0.05, seed=3)
        road = {"road": lambda tt: np.interp(v * np.asarray(tt), prof.x_m, prof.z_m)}
        return road, lambda: simulate_nonlinear(
            car, t, road, ["seat_disp", "actuator_force"], speed_m_s=v,
            controller=IFFController(gain, leak_rad_s=2.0),
            elements=("lift-off", "stops", "dampers", "friction", "saturation"),
            integrator=integrator).y

    t = time_grid(duration_s, 1e-3)
    road, run = ours_on(t)
    ours = timed(run, max(1, repeat // 3))
    exact = timed(ours_on(t, "exact")[1], max(1, repeat // 3))
    minute = time_grid(60.0, 1e-3)
    long = timed(ours_on(minute)[1], 3)
    long_exact = timed(ours_on(minute, "exact")[1], 1)
    dampers = dampers_of(text)
    iff = seat_iff(text, gain, 2.0)
    base = timed(lambda: hybrid_solution(
        car, t, assemble_inputs(car.state_space(), t, road, v), method="LSODA", rtol=1e-9,
        atol=1e-12, stops=reference_model(text, "full", stops=True), dampers=dampers,
        leaves=leaves_of(text), iff=iff), 1)
    seat = base[3][car.model.dofs.index("seat")]
    force = float(np.abs(ours[3][1] + iff.gain * base[3][-1]).max() / iff.limit)
    return row(f"nonlinear, mixer-6x4, every element, class D 60 km/h, {duration_s:g} s",
               ours, "hybrid solve_ivp (LSODA, rtol 1e-9)", base, rel_error(ours[3][0], seat),
               seconds_60=long[0], seconds_60_spread=[long[1], long[2]],
               seconds_60_exact=long_exact[0], exact_s=exact[0],
               exact_vs_hermite=rel_error(ours[3][0], exact[3][0]),
               exact_vs_baseline=rel_error(exact[3][0], seat), actuator_force_error=force)


STREAM_SCRIPT = """
import os, resource, time
os.environ["OPENBLAS_NUM_THREADS"] = "1"
import numpy as np
import mixervib as mv
from mixervib.comfort.stream import stream_metrics
car = mv.HalfCar(mv.load_params(preset="typical"))
steps, dt = {steps}, 1e-3

def source(k0, k1):
    rng = np.random.default_rng(k0)  # a chunk's inputs depend on where it starts only
    z = np.cumsum(rng.normal(size=k1 - k0 + 1)) * 1e-5
    return {{"road_front": z, "road_rear": z}}

import tracemalloc
stream_metrics(car, source, 1000, dt, chunk=250_000)  # compile and load before measuring
tracemalloc.start()
t0 = time.perf_counter()
m = stream_metrics(car, source, steps, dt, chunk=250_000)
seconds = time.perf_counter() - t0
traced = tracemalloc.get_traced_memory()[1] / 2**20
print(seconds, traced, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
      m.a_w_rms, m.vdv)
"""


def case_stream(steps):
    out = subprocess.run([sys.executable, "-c", STREAM_SCRIPT.format(steps=steps)],
                         capture_output=True, text=True, check=True).stdout.split()
    seconds, peak_mb, rss_mb = float(out[0]), float(out[1]), float(out[2])
    return {"case": f"{steps:,}-step record reduced to a_w and VDV (streamed)",
            "ours_s": seconds, "baseline": "peak memory, MB (target under 300)",
            "baseline_s": 300.0, "ratio": 300.0 / peak_mb, "max_rel_error": 0.0,
            "peak_memory_mb": peak_mb, "process_peak_rss_mb": rss_mb,
            "steps_per_s": steps / seconds}


def case_import():
    cmd = [sys.executable, "-c", "import time; t = time.perf_counter(); import mixervib; "
           "print(time.perf_counter() - t)"]
    times = [float(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
             for _ in range(5)]
    return {"case": "import mixervib", "ours_s": statistics.median(times),
            "baseline": "wall time (target 0.3 s)", "baseline_s": 0.3,
            "ratio": 0.3 / statistics.median(times), "max_rel_error": 0.0}


COLD_START_SCRIPT = """
import sys, time
t = time.perf_counter()
from mixervib.cli import main
main(["modes"])
print(time.perf_counter() - t, file=sys.stderr)
print(" ".join(sorted(m for m in ("numba", "matplotlib", "scipy.optimize", "scipy.signal",
                                   "scipy.stats", "scipy.sparse", "scipy.integrate")
                      if m in sys.modules)), file=sys.stderr)
"""


def case_cold_start():
    """``mixervib modes`` from a new interpreter (its kernels' cache warm), wall time: the
    interpreter's start, the imports, the parser, the command; median of 5 after one."""
    def once():
        t0 = time.perf_counter()
        run = subprocess.run([sys.executable, "-c", COLD_START_SCRIPT], capture_output=True,
                             text=True, check=True)
        return time.perf_counter() - t0, run.stderr.split("\n")

    once()
    runs = [once() for _ in range(5)]
    heavy = runs[0][1][1] or "none"
    return {"case": f"cold start: mixervib modes (heavy modules loaded: {heavy})",
            "ours_s": statistics.median(r[0] for r in runs), "baseline": "wall time (target 0.5 s)",
            "baseline_s": 0.5, "ratio": 0.5 / statistics.median(r[0] for r in runs),
            "max_rel_error": 0.0}


def case_report(tmp_dir: Path):
    """``mixervib report`` on the paper preset, FE section included, from a new interpreter
    in a user's environment (this script's ``MIXERVIB_GENERATED=sync`` left out): wall
    time of a first run (kernels for new shapes compiled) and the better of two after it."""
    import tempfile

    tmp_dir.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "MIXERVIB_GENERATED"}
    times = []
    for _ in range(3):
        with tempfile.TemporaryDirectory(dir=tmp_dir) as out:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", "import sys; from mixervib.cli import main; "
                            "sys.exit(main())", "report", "--preset", "paper", "-o", out],
                           capture_output=True, text=True, check=True, env=env)
            times.append(time.perf_counter() - t0)
    best = min(times[1:])
    return {"case": "mixervib report (paper preset, FE section and its convergence study)",
            "ours_s": best, "ours_spread_s": [best, max(times[1:])], "first_run_s": times[0],
            "baseline": "wall time (target 30 s)", "baseline_s": 30.0, "ratio": 30.0 / best,
            "max_rel_error": 0.0}


def fem_timings(params) -> list[dict]:
    """Mesh, assembly, static solve and eigen solve of the default FE truck, each timed."""
    try:
        import gmsh  # noqa: F401
    except ImportError:
        return []
    from mixervib.fem.analysis import supports
    from mixervib.fem.elasticity import assemble, gravity_load, solve_modes, solve_static
    from mixervib.fem.solver import SOLVER
    from mixervib.fem.truck import truck_mesh

    rows = []
    t0 = time.perf_counter()
    fe = truck_mesh(params)
    rows.append({"step": f"mesh ({fe.n_nodes} nodes, {fe.n_elements} tetrahedra)",
                 "seconds": time.perf_counter() - t0})
    t0 = time.perf_counter()
    a = assemble(fe)
    rows.append({"step": f"assembly of K and M ({a.K.shape[0]} DOFs)",
                 "seconds": time.perf_counter() - t0})
    fixed = supports(a)
    t0 = time.perf_counter()
    solve_static(a, gravity_load(a), fixed)
    rows.append({"step": f"static solve (gravity, {SOLVER})",
                 "seconds": time.perf_counter() - t0})
    t0 = time.perf_counter()
    solve_modes(a, fixed, 10)
    rows.append({"step": f"eigen solve (10 modes, shift-invert, {SOLVER})",
                 "seconds": time.perf_counter() - t0})
    return rows


def _fe_baseline(fe, fixed_of):
    """Static + 10 modes as scikit-fem's own assembly (``asm`` of the two forms) and
    SuperLU (``skfem.solve``; eigsh's shift-invert factors with splu) do them: the path
    before the batched element matrices and PARDISO."""
    from scipy.sparse.linalg import eigsh
    from skfem import Basis, ElementTetP0, ElementTetP1, ElementVector, condense, solve

    from mixervib.fem.elasticity import Assembled, gravity_load
    from mixervib.fem.element_matrices import scikit_fem_assembly

    basis = Basis(fe.mesh, ElementVector(ElementTetP1()))
    b0 = basis.with_element(ElementTetP0())
    E, nu, rho = (b0.interpolate(fe.element_field(k)) for k in ("E", "nu", "rho"))
    a = Assembled(fe, basis, *scikit_fem_assembly(basis, E, nu, rho), 1)
    fixed = fixed_of(a)
    solve(*condense(a.K, gravity_load(a), D=fixed))
    free = np.setdiff1d(np.arange(a.K.shape[0]), fixed)
    v0 = np.random.default_rng(0).standard_normal(free.size)
    lam = eigsh(a.K[free][:, free], k=10, M=a.M[free][:, free], sigma=-1.0, which="LM",
                v0=v0, return_eigenvectors=False)
    return np.sqrt(np.sort(lam))


def case_fem(params, repeat):
    """The default FE truck's assembly, static solve (gravity) and 10 modes, the mesh
    made once: ours (batched element matrices, mixervib.fem.solver's solver) against
    scikit-fem's assembly and SuperLU."""
    from mixervib.fem.analysis import supports
    from mixervib.fem.elasticity import assemble, gravity_load, solve_modes, solve_static
    from mixervib.fem.solver import SOLVER
    from mixervib.fem.truck import truck_mesh

    fe = truck_mesh(params)

    def ours_fn():
        a = assemble(fe)
        fixed = supports(a)
        solve_static(a, gravity_load(a), fixed)
        return solve_modes(a, fixed, 10)[0]

    ours = timed(ours_fn, repeat)
    base = timed(lambda: _fe_baseline(fe, supports), 1)
    return row(f"FE truck: assembly + static + 10 modes ({fe.n_elements} tetrahedra, "
               f"{SOLVER})", ours, "scikit-fem asm + SuperLU", base,
               rel_error(ours[3], base[3]))


STUDY_BENCH = """
[study]
preset = "typical"
load_cases = ["empty", "full"]
chunk_size = 250
seed = 7
[sampling]
method = "lhs"
n = 50
[parameters]
k_P = { grid = [30e3, 120e3], num = 5 }
c_P = { grid = [400.0, 2500.0], num = 2 }
m_V = { distribution = "uniform", relative = 0.2 }
k_F = { distribution = "uniform", relative = 0.2 }
[analyses]
metrics = ["modes", "transmissibility"]
"""


def case_study_throughput(repeat):
    """Cases per second of the batched engine (modes + peak transmissibility) against a
    Python loop over the single-case API (modes, closed loop, peak_in_window)."""
    from dataclasses import replace

    import mixervib as mv
    from mixervib.control.performance import peak_in_window
    from mixervib.params.loading import load_case
    from mixervib.study.evaluate import evaluate_cases
    from mixervib.study.spec import parse_study

    study = parse_study(STUDY_BENCH)
    cases = range(study.n_cases)
    ours = timed(lambda: evaluate_cases(study, cases), max(1, repeat // 2))
    loop_cases = range(0, study.n_cases, 10)  # every tenth case: the loop is slow
    base_params = mv.load_params(preset="typical")

    def single():
        table = evaluate_cases(study, loop_cases)  # for the sampled inputs only
        out = []
        for k in range(len(table["case"])):
            p = replace(load_case(base_params, table["load_case"][k]),
                        **{n: table[n][k] for n in ("k_P", "c_P", "m_V", "k_F")})
            car = mv.HalfCar(p)
            w = mv.modes(car).omega_rad_s
            out.append((w[0], peak_in_window(car.state_space(), 0.5 * w[0], 2 * w[0])[0]))
        return out, table

    single_cases, loop_cases = loop_cases, range(0, 2)
    single()  # warm-up of the single-case path, as every other baseline gets
    loop_cases = single_cases
    t0 = time.perf_counter()
    ref, table = single()
    t_loop = (time.perf_counter() - t0) * study.n_cases / len(loop_cases)
    got = np.array(ours[3]["peak_transmissibility"])[list(loop_cases)]
    err = float(np.max(np.abs(got - np.array([r[1] for r in ref])) / np.array(
        [r[1] for r in ref])))
    r = row(f"study: modes + peak transmissibility, {study.n_cases:,} cases, batched",
            ours, "loop of the single-case API (modes, peak_in_window)",
            (t_loop, t_loop, t_loop), err, cases_per_s=study.n_cases / ours[0],
            baseline_cases_per_s=study.n_cases / t_loop)
    return r


def _results_error(a: dict, b: dict) -> float:
    """Largest relative difference between two results tables' numbers (inf where any
    other entry differs), the chunk index left out: chunks of other sizes stack the cases
    otherwise, and LAPACK's and the kernels' rounding depends on where a matrix sits
    (1e-16 on a peak, 1e-9 on where a flat peak lies, measured)."""
    if a.keys() != b.keys():
        return float("inf")
    worst = 0.0
    for k in a.keys() - {"chunk"}:
        x, y = a[k], b[k]
        if x == y:
            continue
        try:
            xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        except (TypeError, ValueError):
            return float("inf")
        if not np.array_equal(np.isnan(xa), np.isnan(ya)):
            return float("inf")
        ok = ~np.isnan(xa)
        scale = np.maximum(np.abs(ya[ok]), 1e-300)
        worst = max(worst, float(np.max(np.abs(xa[ok] - ya[ok]) / scale, initial=0.0)))
    return worst


def case_study_dask(tmp_dir, study, what):
    """The same study through a LocalCluster of two workers (one kernel thread each)
    against local on one kernel thread (the single-process, single-core run the scaling is
    measured from): the cluster's start-up timed apart, then the per-chunk overhead over
    perfect two-way scaling. Local with the kernels on every core (the stacks' threads,
    a user's default) is timed too: on a 2-core machine it is Dask's rival."""
    import shutil

    from mixervib.study.dask_plugin import local_cluster
    from mixervib.study.runner import evaluate_chunk, read_results, sweep

    out = Path(tmp_dir)
    shutil.rmtree(out, ignore_errors=True)
    sweep(study, out / "warm.parquet", progress=False)  # warm-up, as for every baseline
    t0 = time.perf_counter()
    sweep(study, out / "threaded.parquet", progress=False)
    t_threaded = time.perf_counter() - t0
    with _one_thread():
        t0 = time.perf_counter()
        local = sweep(study, out / "local.parquet", progress=False)
        t_local = time.perf_counter() - t0
    t0 = time.perf_counter()
    with local_cluster(2) as (cluster, client):  # as sweep(workers=2) starts it
        t_start = time.perf_counter() - t0
        # each worker's first chunk pays its imports and loads the compiled kernels:
        # a cost per worker, timed apart from the steady per-chunk overhead
        t0 = time.perf_counter()
        client.run(evaluate_chunk, study.to_dict(), 0)
        t_warm = time.perf_counter() - t0
        t0 = time.perf_counter()
        dask = sweep(study, out / "dask.parquet", scheduler=cluster.scheduler_address,
                     progress=False, workers_write=True)  # the same file system, as --workers
        t_dask = time.perf_counter() - t0
    err = _results_error(read_results(out / "dask.parquet"), read_results(out / "local.parquet"))
    shutil.rmtree(out, ignore_errors=True)
    n = dask["chunks"]
    sizes = (f"{n} chunks of {dask['chunk_size']} (sized from the measured cost; local "
             f"{local['chunks']} of {local['chunk_size']})" if study.chunk_auto
             else f"{n} chunks of {study.chunk_size}")
    return {"case": f"{what} through a Dask LocalCluster (2 workers), {study.n_cases:,} "
                    f"cases, {sizes}",
            "ours_s": t_dask, "baseline": "the same sweep, scheduler local (one process, "
                                          "one kernel thread)",
            "local_threaded_s": t_threaded, "threads": _threads(),
            "baseline_s": t_local, "ratio": t_local / t_dask,
            "max_rel_error": err, "cluster_start_s": t_start, "worker_warm_up_s": t_warm,
            "overhead_per_chunk_s": max(0.0, (t_dask - t_local / 2) / n),
            "local_cases_per_s": study.n_cases / t_local,
            "dask_cases_per_s": study.n_cases / t_dask}


def _vehicle_cases(name, args, roofs):
    """The fast paths on a shipped mixer, against the same baselines as the half-car."""
    from mixervib.vehicles import load_vehicle

    car = load_vehicle(name)
    return [("time, passive", lambda: case_time_passive(car, args.steps, args.repeat, roofs)),
            ("time, IFF", lambda: case_time_iff(car, args.steps, args.repeat, roofs)),
            ("FRF", lambda: case_frf(car, args.repeat)),
            ("FRF of variants", lambda: case_frf_variants(car, args.variants, args.repeat)),
            ("modes of variants", lambda: case_modes_variants(car, args.mode_variants,
                                                              args.repeat))]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/bench.json")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--variants", type=int, default=1000)
    ap.add_argument("--mode-variants", type=int, default=10_000)
    ap.add_argument("--nonlinear-s", type=float, default=5.0,
                    help="length of the nonlinear rows' records, s (default 5; the issue's "
                         "is 60, which the every-element row also times ours over; "
                         "solve_ivp takes 4-9 s a second of it)")
    ap.add_argument("--only", nargs="*", metavar="WORD",
                    help="run only the cases whose label contains one of these words")
    args = ap.parse_args(argv)

    import warnings
    from dataclasses import replace

    # the time rows measure the loop generated for their shape: compiled (and tuned) in the
    # warm-up run, not in the background while the timed runs go on
    os.environ.setdefault("MIXERVIB_GENERATED", "sync")
    import mixervib as mv
    from mixervib.errors import ImplausibleParameterWarning
    from mixervib.files import write_text
    from mixervib.study.spec import parse_study, read_study

    examples = Path(__file__).resolve().parent.parent / "examples"

    warnings.simplefilter("ignore", ImplausibleParameterWarning)  # the scattered variants
    car = mv.HalfCar(mv.load_params(preset="paper"))
    print("measuring this machine's roofs ...", file=sys.stderr, flush=True)
    roofs = machine_roofs()
    cases = [
        ("time, passive", lambda: case_time_passive(car, args.steps, args.repeat, roofs)),
        ("time, IFF", lambda: case_time_iff(car, args.steps, args.repeat, roofs)),
        ("FRF", lambda: case_frf(car, args.repeat)),
        ("FRF of variants", lambda: case_frf_variants(car, args.variants, args.repeat)),
        ("modes of variants", lambda: case_modes_variants(car, args.mode_variants,
                                                          args.repeat)),
        *[(f"{name}: {what}", make) for name in ("mixer-8x4", "mixer-6x4-3d")
          for what, make in _vehicle_cases(name, args, roofs)],
        ("nonlinear", lambda: case_nonlinear(args.nonlinear_s, args.repeat)),
        ("nonlinear, every element", lambda: case_nonlinear_every(args.nonlinear_s,
                                                                  args.repeat)),
        ("import", case_import),
        ("cold start", case_cold_start),
        ("FE", lambda: case_fem(car.params, args.repeat)),
        ("report", lambda: case_report(Path(args.out).parent / "bench-report")),
        ("streamed record", lambda: case_stream(10 * args.steps)),
        ("study throughput", lambda: case_study_throughput(args.repeat)),
        ("study on Dask", lambda: case_study_dask(
            Path(args.out).parent / "bench-study",
            replace(parse_study(STUDY_BENCH), chunk_size=50), "study (modes, peak)")),
        ("large study on Dask", lambda: case_study_dask(
            Path(args.out).parent / "bench-study",
            replace(parse_study(STUDY_BENCH.replace("n = 50", "n = 5000")), chunk_auto=True),
            "study (modes, peak)")),
        ("seat study on Dask", lambda: case_study_dask(
            Path(args.out).parent / "bench-study", read_study(examples / "study-seat.toml"),
            "examples/study-seat.toml (ride metrics too)")),
    ]
    if args.only:
        cases = [c for c in cases if any(word in c[0] for word in args.only)]
    rows = []
    for label, fn in cases:
        print(f"running {label} ...", file=sys.stderr, flush=True)
        threadpool_limits(limits=1)  # again: scipy and numba load their own pools late
        rows.append(fn())
    print(f"{'case':<74} {'ours s':>9} {'baseline':<36} {'base s':>9} {'ratio':>7} "
          f"{'max err':>9}")
    for r in rows:
        spread = r.get("ours_spread_s")
        extra = f"  [{spread[0]:.4f}-{spread[1]:.4f}]" if spread else ""
        print(f"{r['case']:<74} {r['ours_s']:>9.4f} {r['baseline']:<36} "
              f"{r['baseline_s']:>9.4f} {r['ratio']:>7.1f} {r['max_rel_error']:>9.1e}{extra}")
        if "cases_per_s" in r:
            print(f"    {r['cases_per_s']:,.0f} cases/s batched, "
                  f"{r['baseline_cases_per_s']:,.0f} cases/s in a loop")
        if "overhead_per_chunk_s" in r:
            print(f"    local {r['local_cases_per_s']:,.0f} cases/s, Dask "
                  f"{r['dask_cases_per_s']:,.0f} cases/s; overhead "
                  f"{r['overhead_per_chunk_s'] * 1e3:.0f} ms a chunk over perfect 2-way "
                  f"scaling; cluster start {r['cluster_start_s']:.1f} s, workers' first "
                  f"chunk (imports, compiled kernels) {r['worker_warm_up_s']:.1f} s "
                  "(neither in the times)")
            print(f"    local with the kernels on {r['threads']} threads: "
                  f"{r['local_threaded_s']:.2f} s ({r['baseline_s'] / r['local_threaded_s']:.2f}x"
                  " the one-thread local run)")
        if "first_run_s" in r:
            print(f"    first run {r['first_run_s']:.1f} s (kernels for new shapes compiled)")
        if "seconds_60" in r:
            print(f"    60 s at 1 kHz: {r['seconds_60']:.2f} s (the issue's target: under "
                  f"1 s); the actuator's force within {r['actuator_force_error']:.1e} of its "
                  "limit")
        if "peak_memory_mb" in r:
            print(f"    peak memory allocated by the run {r['peak_memory_mb']:.0f} MB "
                  f"(tracemalloc); whole process {r['process_peak_rss_mb']:.0f} MB "
                  "(interpreter, numpy, scipy, numba included)")
        if "loop" in r:
            print(f"    loop: {r['loop']}")
        if "hardware" in r:
            hw = r["hardware"]
            print(f"    {r['steps_per_s'] / 1e6:.2f} million steps/s, "
                  f"{100 * r['hardware_fraction']:.0f} % of the estimated limit "
                  f"{hw['limit_steps_per_s'] / 1e6:.0f} million steps/s ({hw['bound_by']}: "
                  f"{hw['flops_per_step']} flops, {hw['bytes_per_step']} bytes a step)")
            if "roofs" in hw:
                rf = hw["roofs"]
                print(f"    roofs around the row: {rf['flops_per_s'] / 1e9:.1f} Gflop/s, "
                      f"{rf['bytes_per_s'] / 1e9:.1f} GB/s (the run's: "
                      f"{rf['run']['flops_per_s'] / 1e9:.1f}, "
                      f"{rf['run']['bytes_per_s'] / 1e9:.1f})")
        elif "steps_per_s" in r:
            print(f"    {r['steps_per_s'] / 1e6:.2f} million steps/s")
        if "one_thread_s" in r:
            print(f"    on {r['threads']} threads; on one: {r['one_thread_s']:.4f} s, "
                  f"{r['one_thread_ratio']:.1f}x")
    print(f"roofs measured on this machine: {roofs['flops_per_s'] / 1e9:.1f} Gflop/s "
          f"(one core, BLAS), {roofs['bytes_per_s'] / 1e9:.1f} GB/s (copy)")
    timings = []
    if not args.only or "FE" in args.only:
        print("running the FE timings ...", file=sys.stderr, flush=True)
        timings = fem_timings(car.params)
    for r in timings:
        print(f"FE {r['step']:<52} {r['seconds']:>9.3f} s")
    if timings:
        print(f"FE static plus modal run, in all: {sum(r['seconds'] for r in timings):.2f} s")
    pools = [{k: p.get(k) for k in ("user_api", "internal_api", "version", "num_threads")}
             for p in threadpool_info()]
    print("thread pools: " + "; ".join(f"{p['internal_api']} {p['version']}: "
                                       f"{p['num_threads']} thread(s)" for p in pools))
    write_text(Path(args.out), json.dumps({"rows": rows, "fem_timings": timings,
                                           "roofs": roofs, "thread_pools": pools}, indent=2))
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
