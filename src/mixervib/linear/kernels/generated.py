"""The modal recursion generated for one exact shape (modes, inputs, outputs, hold).

The blocked engine (:func:`mixervib.linear.modal_time._blocked_run`) forms each block's
forcing and outputs with BLAS, whose inner dimension (the number of inputs) is too small
for BLAS's speed, and keeps the modal state in memory because its length is known only at
run time. Here the loop is written for one shape, the forcing, the recursion and the
outputs of a step fused, in three forms:

- ``scalar``: every modal state and gain a scalar local (the state lives in registers);
  quickest for the half-car (6 or 7 modes), where it is bound by scalar multiply-adds;
- ``lanes``: a loop over the modes of fixed length inside the loop over the steps, which
  the compiler turns into vector instructions;
- ``padded``: the same over a number of modes rounded up to a multiple of 8 (AVX-512's
  width in float64; the padding modes have zero gains);
- ``native``: the same loop in C on the compiler's four-lane vector types, built by the
  system's C compiler where there is one (:mod:`~mixervib.linear.kernels.native`).

Which is quickest depends on the shape and the processor, so the first time a shape is
met on a machine all of them are compiled and timed against the blocked engine on a
synthetic record (:data:`TUNE_STEPS` steps); the winner's name is written to the shape's
``.ready`` file and used from then on ("blocked" if the engine won). The source goes to a
per-user cache folder (``MIXERVIB_CACHE_DIR``, else ``$XDG_CACHE_HOME/mixervib``, else
``~/.cache/mixervib``; delete it to tune again) and numba's on-disk cache sits beside it,
so a shape compiles once per machine (1-5 s, growing with the shape). :func:`kernel_for` is
the policy (``MIXERVIB_GENERATED``):

- ``auto`` (default): a shape already tuned on this machine is loaded and used; a new one
  is compiled and tuned in a background thread (so that the next run has it) while this
  run takes the blocked engine; only for records of at least :data:`MIN_STEPS` steps and
  shapes of at most :data:`MAX_TERMS` multiply-adds a step;
- ``sync``: compile and tune a new shape now and use it (the benchmarks, the tests);
- ``off``: never (the blocked engine everywhere).

Every form computes what the blocked engine does (1e-12, tested on random shapes and
holds); a broken or unwritable cache leaves the blocked engine in use, never a failure.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import sys
import threading
from pathlib import Path

from mixervib.linear.kernels import native
from mixervib.linear.kernels._numba import njit

GENERATOR_VERSION = 4
"""Part of every cached file's name: a change to the generator writes new files."""

MIN_STEPS = 100_000
"""Records shorter than this take the blocked engine under ``auto`` (the generated loop
saves under 5 ms on them; a compilation costs about a second)."""

MAX_TERMS = 1500
"""Shapes whose loop would have more multiply-adds a step than this take the blocked
engine: the compilation time grows with the unrolled source (about 5 s at 500, the 3-D
mixer's passive row; a 30-mode model with 12 inputs and 10 outputs is 1,440)."""

POLICIES = ("auto", "sync", "off")

_loaded: dict[tuple, object] = {}
_compiling: dict[tuple, threading.Thread] = {}
_lock = threading.Lock()


def terms(n: int, m: int, p: int, foh: bool) -> int:
    """Multiply-adds a step of the loop for n modes, m inputs, p outputs."""
    return 2 * n * (m * (2 if foh else 1) + p) + 4 * n


def policy() -> str:
    """``MIXERVIB_GENERATED`` (auto, sync or off; an unknown value is ``off``)."""
    value = os.environ.get("MIXERVIB_GENERATED", "auto").strip().lower()
    return value if value in POLICIES else "off"


def cache_dir() -> Path:
    """The folder of the generated sources and their compiled cache."""
    root = os.environ.get("MIXERVIB_CACHE_DIR")
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = str(Path(xdg) / "mixervib") if xdg else str(Path.home() / ".cache" / "mixervib")
    import numba

    python = f"py{sys.version_info[0]}{sys.version_info[1]}"
    return Path(root) / f"kernels-{python}-numba{numba.__version__}"


def _lines(n: int, m: int, p: int, foh: bool) -> list[str]:
    """The body of ``run(pr, pi, g0, g1, out, eta, u, y)``: g0, g1 (m, 2 n) input gains
    (real parts, then imaginary), out (p, 2 n), eta (2 n) the state in and out, u (m, N),
    y (p, N)."""
    ind = "    "
    body = [f"{ind}p{i} = pr[{i}]; q{i} = pi[{i}]" for i in range(n)]
    gains = ["g0"] + (["g1"] if foh else [])
    body += [f"{ind}{g}_{j}_{c} = {g}[{j}, {c}]" for g in gains for j in range(m)
             for c in range(2 * n)]
    body += [f"{ind}o_{r}_{c} = out[{r}, {c}]" for r in range(p) for c in range(2 * n)]
    body += [f"{ind}x{i} = eta[{i}]; z{i} = eta[{n + i}]" for i in range(n)]
    state = [f"x{i}" for i in range(n)] + [f"z{i}" for i in range(n)]

    def outputs(k: str, pad: str) -> list[str]:
        return [f"{pad}y[{r}, {k}] = " + " + ".join(f"o_{r}_{c} * {state[c]}"
                                                   for c in range(2 * n)) for r in range(p)]

    body.append(f"{ind}N = u.shape[1]")
    if foh:
        body += [f"{ind}u{j} = u[{j}, 0]" for j in range(m)]
    body.append(f"{ind}for k in range(N - 1):")
    loop = ind * 2
    body += outputs("k", loop)
    if foh:
        body += [f"{loop}v{j} = u[{j}, k + 1]" for j in range(m)]
    else:
        body += [f"{loop}u{j} = u[{j}, k]" for j in range(m)]
    for c in range(2 * n):
        sums = [f"g0_{j}_{c} * u{j}" for j in range(m)]
        if foh:
            sums += [f"g1_{j}_{c} * v{j}" for j in range(m)]
        body.append(f"{loop}f{c} = " + " + ".join(sums))
    for i in range(n):
        body.append(f"{loop}t = p{i} * x{i} - q{i} * z{i} + f{i}")
        body.append(f"{loop}z{i} = p{i} * z{i} + q{i} * x{i} + f{n + i}")
        body.append(f"{loop}x{i} = t")
    if foh:
        body += [f"{loop}u{j} = v{j}" for j in range(m)]
    body += outputs("N - 1", ind)
    body += [f"{ind}eta[{i}] = x{i}; eta[{n + i}] = z{i}" for i in range(n)]
    return body


def _lane_lines(n: int, m: int, p: int, foh: bool, width: int) -> list[str]:
    """The body of the same ``run`` as a loop over the modes (the compiler's vector lanes)
    inside the loop over the steps, on ``width`` >= n lanes: the real and imaginary parts of
    the state and of every gain copied to arrays of their own, the lanes past n with zero
    gains (they stay at zero)."""
    a, b = "    ", "        "
    c = b + a
    parts = [("x", "eta[:{n}]", ""), ("z", "eta[{n}:]", ""), ("wr", "pr", ""),
             ("wi", "pi", "")]
    body = [f"{a}{name} = np.zeros({width})" for name, _, _ in parts]
    body += [f"{a}{name}[:{n}] = {src.format(n=n)}" for name, src, _ in parts]
    for g, rows in [("g0", m)] + ([("g1", m)] if foh else []) + [("out", p)]:
        body += [f"{a}{g}r = np.zeros(({rows}, {width}))", f"{a}{g}r[:, :{n}] = {g}[:, :{n}]",
                 f"{a}{g}i = np.zeros(({rows}, {width}))", f"{a}{g}i[:, :{n}] = {g}[:, {n}:]"]
    body.append(f"{a}N = u.shape[1]")
    if foh:
        body += [f"{a}u{j} = u[{j}, 0]" for j in range(m)]
    body.append(f"{a}for k in range(N - 1):")
    body += [f"{b}v{j} = u[{j}, k + 1]" if foh else f"{b}u{j} = u[{j}, k]" for j in range(m)]
    body += [f"{b}a{r} = 0.0" for r in range(p)]
    body += [f"{b}for i in range({width}):", f"{c}xi = x[i]", f"{c}zi = z[i]"]
    body += [f"{c}a{r} += outr[{r}, i] * xi + outi[{r}, i] * zi" for r in range(p)]
    for part, g in (("fr", "r"), ("fi", "i")):
        sums = [f"g0{g}[{j}, i] * u{j}" for j in range(m)]
        sums += [f"g1{g}[{j}, i] * v{j}" for j in range(m)] if foh else []
        body.append(f"{c}{part} = " + " + ".join(sums))
    body += [f"{c}x[i] = wr[i] * xi - wi[i] * zi + fr", f"{c}z[i] = wr[i] * zi + wi[i] * xi + fi"]
    body += [f"{b}y[{r}, k] = a{r}" for r in range(p)]
    if foh:
        body += [f"{b}u{j} = v{j}" for j in range(m)]
    body += [f"{a}for r in range({p}):", f"{b}acc = 0.0", f"{b}for i in range({width}):",
             f"{c}acc += outr[r, i] * x[i] + outi[r, i] * z[i]", f"{b}y[r, N - 1] = acc"]
    body += [f"{a}eta[:{n}] = x[:{n}]", f"{a}eta[{n}:] = z[:{n}]"]
    return body


VARIANTS = ("scalar", "lanes", "padded")
"""The generated forms of the loop; each shape uses the one measured quickest here."""


def source(n: int, m: int, p: int, foh: bool) -> str:
    """The module that defines each of :data:`VARIANTS`, all computing the recursion
    ``run(pr, pi, g0, g1, out, eta, u, y)`` for this shape."""
    jit = '@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")'
    signature = "(pr, pi, g0, g1, out, eta, u, y):"
    return "\n".join([
        '"""Generated by mixervib.linear.kernels.generated: the modal recursion for',
        f'{n} modes, {m} inputs, {p} outputs, {"FOH" if foh else "ZOH"}. Do not edit."""',
        "", "import numpy as np", "from numba import njit", "", "", jit,
        "def scalar" + signature, *_lines(n, m, p, foh), "", "", jit,
        "def lanes" + signature, *_lane_lines(n, m, p, foh, n), "", "", jit,
        "def padded" + signature, *_lane_lines(n, m, p, foh, -(-n // 8) * 8)]) + "\n"


@functools.lru_cache(maxsize=256)
def _module_name(key: tuple) -> str:
    n, m, p, foh = key
    tag = hashlib.sha1(source(*key).encode()).hexdigest()[:10]
    return f"modal_n{n}_m{m}_p{p}_{'foh' if foh else 'zoh'}_v{GENERATOR_VERSION}_{tag}"


def _module(key: tuple):
    """Write (once) and import the shape's module; registered under its name, by which
    numba's cache finds it again."""
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    name = _module_name(key)
    path = folder / f"{name}.py"
    if not path.exists():
        tmp = folder / f".{name}.{os.getpid()}.{threading.get_ident()}.tmp"
        tmp.write_text(source(*key))
        os.replace(tmp, path)  # atomic: another process never sees half a file
    module = sys.modules.get(name)
    if module is None:
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module


TUNE_STEPS = 20_000
"""Length of the synthetic record on which a shape's forms are timed, once per machine."""


def _quickest(key: tuple, candidates: dict) -> str:
    """The name of the quickest of ``candidates`` (name: run) on a synthetic record."""
    import time

    import numpy as np

    n, m, p, _ = key
    rng = np.random.default_rng(0)
    angle = rng.uniform(0.0, 0.3, n)
    args = (0.99 * np.cos(angle), 0.99 * np.sin(angle), rng.normal(size=(m, 2 * n)),
            rng.normal(size=(m, 2 * n)), rng.normal(size=(p, 2 * n)))
    u = rng.normal(size=(m, TUNE_STEPS))
    y = np.empty((p, TUNE_STEPS))
    best = {}
    for name, run in candidates.items():
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            run(*args, np.zeros(2 * n), u, y)
            times.append(time.perf_counter() - t0)
        best[name] = min(times)
    return min(best, key=best.get)


def candidates() -> tuple[str, ...]:
    """The forms the tuning times on this machine: :data:`VARIANTS`, and the native loop
    (:mod:`~mixervib.linear.kernels.native`) where there is a C compiler."""
    return VARIANTS + ((native.NAME,) if native.available() else ())


def _form(module, key: tuple, name: str):
    """The form ``name`` of the shape's loop, compiled (numba's from its cache, the native
    one built where its binary is missing)."""
    if name == native.NAME:
        return native.load(key, cache_dir())
    import numba

    v1, v2 = numba.float64[::1], numba.float64[:, ::1]
    function = getattr(module, name)
    function.compile((v1, v1, v2, v2, v2, v1, v2, v2))
    return function


def _compile(key: tuple, blocked):
    """The form of the loop to use for this shape, compiled, or None where ``blocked`` (the
    engine's own run) was measured quicker. The first time on a machine every form of
    :func:`candidates` is compiled and timed against ``blocked``; the winner is written to
    the shape's ``.ready`` file. A native loop that was chosen but can no longer be built
    (its binary deleted, no compiler) makes the shape be tuned again without it."""
    module = _module(key)
    marker = cache_dir() / f"{_module_name(key)}.ready"
    chosen = marker.read_text().strip() if marker.exists() else ""
    if chosen == "blocked":
        return None
    forms = candidates()
    if chosen in VARIANTS or chosen == native.NAME:
        try:
            return _form(module, key, chosen)
        except RuntimeError:  # the native loop's binary is gone and cannot be built
            forms = VARIANTS
    runs = {}
    for name in forms:
        try:
            runs[name] = _form(module, key, name)
        except RuntimeError:  # the native loop does not build here: the numba forms only
            if name != native.NAME:
                raise
    chosen = _quickest(key, {**runs, "blocked": blocked} if blocked else runs)
    tmp = marker.with_name(f".{marker.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    tmp.write_text(chosen + "\n")
    os.replace(tmp, marker)
    return None if chosen == "blocked" else runs[chosen]


def _ready(key: tuple) -> bool:
    return (cache_dir() / f"{_module_name(key)}.ready").exists()


def _background(key: tuple, blocked) -> None:
    try:
        function = _compile(key, blocked)
    except Exception:  # noqa: BLE001 - the blocked engine stays in use; never fail a run
        return
    _remember(key, function)


def _remember(key: tuple, function):
    with _lock:
        _loaded[key] = function
    return function


def kernel_for(n: int, m: int, p: int, foh: bool, steps: int, *, blocked=None,
               mode: str | None = None):
    """The generated loop for this shape, or None (take the blocked engine), by
    :func:`policy` (or ``mode``). ``blocked``: the engine's own run with the same
    arguments, timed against the generated forms the first time a shape is met."""
    mode = policy() if mode is None else mode
    if njit is None or mode == "off" or terms(n, m, p, foh) > MAX_TERMS or n == 0:
        return None
    key = (n, m, p, bool(foh))
    with _lock:
        if key in _loaded:
            return _loaded[key]
    if mode == "auto" and steps < MIN_STEPS:
        return None
    if mode == "sync":  # compile now; a failure is raised (the benchmarks and tests)
        return _remember(key, _compile(key, blocked))
    try:
        if _ready(key):
            return _remember(key, _compile(key, blocked))
    except Exception:  # noqa: BLE001 - a broken cache never fails a run: the blocked engine
        return None
    with _lock:
        if key not in _compiling:
            thread = threading.Thread(target=_background, args=(key, blocked),
                                      name=f"mixervib-compile-{_module_name(key)}")
            _compiling[key] = thread
            thread.start()
    return None


def forms() -> dict[tuple, str]:
    """The form in use for each shape this process has met: {(n, m, p, foh): name}, name
    one of :func:`candidates` or "blocked"."""
    with _lock:
        return {key: "blocked" if f is None else f.__name__ for key, f in _loaded.items()}


def wait() -> None:
    """Wait for the background compilations started so far (tests, benchmarks)."""
    for thread in list(_compiling.values()):
        thread.join()
