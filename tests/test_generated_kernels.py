"""The loops generated per shape equal the blocked engine, and their policy never fails a run."""

import os
import subprocess
import sys
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from mixervib import simulate
from mixervib.control.iff import IFFController, closed_loop
from mixervib.linear import kernels
from mixervib.linear.kernels import generated, native
from mixervib.linear.modal_time import _blocked_run
from mixervib.linear.time import time_grid

pytestmark = pytest.mark.skipif(not kernels.available(), reason="needs numba")


@pytest.fixture(scope="module")
def shared_cache(tmp_path_factory):
    """One cache folder for the tests that only need the loops compiled once."""
    folder = tmp_path_factory.mktemp("generated")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MIXERVIB_CACHE_DIR", str(folder))
        mp.setattr(generated, "_loaded", {})
        yield folder


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache folder and a process that has loaded no generated loop."""
    monkeypatch.setenv("MIXERVIB_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(generated, "_loaded", {})
    monkeypatch.setattr(generated, "_compiling", {})
    return tmp_path


def _random_shape(n, m, p, seed):
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0.0, 0.5, n)
    radius = rng.uniform(0.5, 0.999, n)
    angle[: n // 3] = 0.0  # real modes too
    return (radius * np.cos(angle), radius * np.sin(angle), rng.normal(size=(m, 2 * n)),
            rng.normal(size=(m, 2 * n)), rng.normal(size=(p, 2 * n)), rng.normal(size=2 * n),
            rng.normal(size=(m, 3001)))


@pytest.mark.parametrize(("n", "m", "p", "foh"), [(1, 1, 1, False), (6, 4, 4, False),
                                                  (7, 2, 2, True), (13, 3, 5, True)])
def test_every_generated_form_equals_the_blocked_engine(cache, n, m, p, foh):
    pr, pi, g0, g1, out, eta0, u = _random_shape(n, m, p, seed=n)
    key = (n, m, p, foh)
    module = generated._module(key)
    ref_y, ref_eta = np.empty((p, u.shape[1])), eta0.copy()
    _blocked_run(pr, pi, g0, g1, out, ref_eta, u, ref_y, foh=foh)
    assert (native.NAME in generated.candidates()) == native.available()
    for name in generated.candidates():  # the native loop too, where there is a compiler
        y, eta = np.empty_like(ref_y), eta0.copy()
        generated._form(module, key, name)(pr, pi, g0, g1, out, eta, u, y)
        assert np.max(np.abs(y - ref_y)) <= 1e-12 * np.abs(ref_y).max(), name
        assert np.max(np.abs(eta - ref_eta)) <= 1e-12 * np.abs(ref_eta).max(), name


def test_the_blocked_engine_with_the_numpy_twin_is_the_reference_too(cache):
    pr, pi, g0, g1, out, eta0, u = _random_shape(5, 3, 2, seed=3)
    module = generated._module((5, 3, 2, True))
    y, eta = np.empty((2, u.shape[1])), eta0.copy()
    module.scalar(pr, pi, g0, g1, out, eta, u, y)
    # the recursion written out in complex arithmetic, one step at a time
    phi = pr + 1j * pi
    state = eta0[:5] + 1j * eta0[5:]
    gc0, gc1 = g0[:, :5] + 1j * g0[:, 5:], g1[:, :5] + 1j * g1[:, 5:]
    oc = out[:, :5] - 1j * out[:, 5:]  # out [Re; Im] = Re((Re out - i Im out) eta)
    ref = np.empty_like(y)
    for k in range(u.shape[1]):
        ref[:, k] = (oc @ state).real
        if k + 1 < u.shape[1]:
            state = phi * state + u[:, k] @ gc0 + u[:, k + 1] @ gc1
    assert np.max(np.abs(y - ref)) <= 1e-11 * np.abs(ref).max()


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_simulate_gives_the_same_numbers_with_and_without_the_generated_loop(
        shared_cache, monkeypatch, car, hold):
    t = time_grid(2.0, 1e-3)
    rng = np.random.default_rng(1)
    ss = car.state_space()
    for system in (ss, closed_loop(ss, IFFController(20.0))):
        system = system.select(outputs=["seat_acc", "seat_disp", ss.outputs[-1]])
        u = {n: np.cumsum(rng.normal(size=t.size)) * 1e-6 for n in system.inputs}
        monkeypatch.setenv("MIXERVIB_GENERATED", "off")
        a = simulate(system, t, u, hold=hold).y
        monkeypatch.setenv("MIXERVIB_GENERATED", "sync")
        b = simulate(system, t, u, hold=hold).y
        assert np.max(np.abs(a - b) / np.abs(a).max(axis=1, keepdims=True)) < 1e-12
    assert list(shared_cache.glob("*/*.ready"))  # the shapes were tuned and marked


def test_auto_compiles_in_the_background_and_the_next_process_loads_it(cache):
    blocked = partial(_blocked_run, foh=False)
    key = (3, 2, 2, False)
    assert generated.kernel_for(*key, 10, blocked=blocked, mode="auto") is None  # short
    assert generated.kernel_for(*key, 10**6, blocked=blocked, mode="auto") is None  # compiling
    generated.wait()
    marker = next(cache.glob("*/*.ready"))
    assert marker.read_text().strip() in (*generated.candidates(), "blocked")
    generated._loaded.clear()  # as a new process: the marker says the shape is ready
    run = generated.kernel_for(*key, 10**6, blocked=blocked, mode="auto")
    assert (run is None) == (marker.read_text().strip() == "blocked")


def test_simulate_under_auto_switches_to_the_generated_loop_once_compiled(
        cache, monkeypatch, paper):
    monkeypatch.setenv("MIXERVIB_GENERATED", "auto")
    monkeypatch.setattr(generated, "MIN_STEPS", 1000)  # a long record, made short here
    ss = paper.state_space().select(outputs=["seat_acc", "seat_disp"])
    t = time_grid(2.0, 1e-3)
    u = {n: np.sin((k + 1) * 3.0 * t) * 1e-3 for k, n in enumerate(ss.inputs)}
    first = simulate(ss, t, u, hold="zoh").y  # the blocked engine; compiling meanwhile
    generated.wait()
    assert generated.forms()  # the shape is now tuned, its form in use
    second = simulate(ss, t, u, hold="zoh").y
    assert np.max(np.abs(first - second) / np.abs(first).max(axis=1, keepdims=True)) < 1e-12


def test_a_new_interpreter_reuses_the_compiled_loop(cache):
    code = ("import time, numpy as np\n"
            "from mixervib.linear.kernels import generated as g\n"
            "run = g.kernel_for(4, 2, 2, True, 10, mode='sync')\n"
            "print(run.__name__ if run else 'blocked')\n")
    env = {**os.environ, "MIXERVIB_CACHE_DIR": str(cache)}
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True).stdout.split()
    second = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, check=True).stdout.split()
    assert first == second and first[0] in generated.candidates()  # the same, chosen once
    module = next(cache.glob("*/modal_n4_*.py"))
    if first[0] == native.NAME:  # the binary built once, for this processor
        assert native.library_path(module.parent, (4, 2, 2, True)).exists()
    else:
        assert list((module.parent / "__pycache__").glob(f"{module.stem}.{first[0]}-*.nbi"))


def test_a_broken_or_unwritable_cache_never_fails_a_run(cache, monkeypatch):
    blocked = partial(_blocked_run, foh=False)
    folder = generated.cache_dir()
    folder.mkdir(parents=True)
    key = (2, 1, 1, False)
    (folder / f"{generated._module_name(key)}.ready").write_text("nonsense\n")
    run = generated.kernel_for(*key, 10**6, blocked=blocked, mode="auto")  # tuned again
    assert run is None or run.__name__ in generated.candidates()
    monkeypatch.setenv("MIXERVIB_CACHE_DIR", "/proc/no-such-folder")
    monkeypatch.setattr(generated, "_loaded", {})
    assert generated.kernel_for(3, 1, 1, False, 10**6, blocked=blocked, mode="auto") is None
    generated.wait()  # the background attempt failed quietly
    assert generated.kernel_for(3, 1, 1, False, 10**6, blocked=blocked, mode="auto") is None


def test_policy_and_limits(monkeypatch):
    monkeypatch.setenv("MIXERVIB_GENERATED", "Sync ")
    assert generated.policy() == "sync"
    monkeypatch.setenv("MIXERVIB_GENERATED", "yes")
    assert generated.policy() == "off"  # unknown: the engine that needs no compiler
    assert generated.kernel_for(3, 1, 1, False, 10**6, mode="off") is None
    assert generated.kernel_for(60, 20, 20, True, 10**6, mode="sync") is None  # too large
    assert generated.terms(60, 20, 20, True) > generated.MAX_TERMS


needs_cc = pytest.mark.skipif(not native.available(),
                              reason="needs a C compiler (make installs gcc)")


@needs_cc
def test_the_native_loop_refuses_arrays_of_another_shape(cache):
    run = native.load((3, 2, 1, False), generated.cache_dir())
    pr, pi, g0, g1, out, eta, u = _random_shape(3, 2, 1, seed=1)
    y = np.empty((1, u.shape[1]))
    with pytest.raises(ValueError, match="shape"):
        run(pr, pi, g0[:1], g1, out, eta, u, y)  # one input's gains short: read past the end
    with pytest.raises(ValueError, match="float64"):
        run(pr, pi, g0, g1, out, eta, np.asfortranarray(u), y)
    run(pr, pi, g0, g1, out, eta, u, y)
    assert np.all(np.isfinite(y))


@needs_cc
def test_a_chosen_native_loop_that_cannot_be_built_again_is_tuned_away(cache, monkeypatch):
    key = (2, 1, 1, False)
    generated.cache_dir().mkdir(parents=True)
    marker = generated.cache_dir() / f"{generated._module_name(key)}.ready"
    marker.write_text("native\n")  # chosen on a machine that had a compiler; its binary gone
    monkeypatch.setattr(native, "c_compiler", lambda: (None, "no cc or gcc on the path"))
    run = generated.kernel_for(*key, 10**6, blocked=partial(_blocked_run, foh=False),
                               mode="sync")
    assert run is None or run.__name__ in generated.VARIANTS
    assert marker.read_text().strip() in (*generated.VARIANTS, "blocked")


def test_the_processor_tag_names_the_binary():
    path = native.library_path(Path("/x"), (6, 4, 4, False))
    assert path.name.startswith("native_n6_m4_p4_zoh_") and path.name.endswith(
        f"_{native.processor_tag()}.so")
    assert native.library_path(Path("/x"), (6, 4, 4, True)) != path


@needs_cc
def test_a_native_binary_cut_short_is_built_again(cache):
    key = (2, 1, 1, True)
    path = native.library_path(generated.cache_dir(), key)
    path.parent.mkdir(parents=True)
    path.write_bytes(b"\x7fELF not a whole library")
    run = native.load(key, generated.cache_dir())
    pr, pi, g0, g1, out, eta, u = _random_shape(*key[:3], seed=2)
    ref_y, ref_eta, y = np.empty((1, u.shape[1])), eta.copy(), np.empty((1, u.shape[1]))
    _blocked_run(pr, pi, g0, g1, out, ref_eta, u, ref_y, foh=True)
    run(pr, pi, g0, g1, out, eta, u, y)
    assert np.max(np.abs(y - ref_y)) <= 1e-12 * np.abs(ref_y).max()


def test_a_compiler_that_fails_leaves_nothing_behind(cache, monkeypatch):
    """CC names a program that fails: a RuntimeError (the numba forms are then tuned), and
    neither a binary nor a temporary file in the cache folder."""
    monkeypatch.setenv("CC", "false")
    folder = generated.cache_dir()
    with pytest.raises(RuntimeError, match="did not compile"):
        native.load((2, 1, 1, False), folder)
    assert not folder.exists() or list(folder.iterdir()) == []
