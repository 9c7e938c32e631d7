"""The switching elements as inputs corrected within the step: the *hermite* integrator
of :mod:`mixervib.linear.switched`'s elements, one eigen-decomposition for the whole run.

The linear part is the model with every element in its first regime (the tyres on the
ground, the stops open, the dampers at their bound rate, the sliders stuck, the actuator
free): x' = A0 x + B0 w, w = [u; u'; 1], stepped exactly (its first-order-hold
discretisation and its modal form, computed once). An element away from its first
regime adds one rank-one term, x' += col (row . z): a tyre off the ground cancels its
force, a closed stop adds its own, a damper in another interval adds its difference of
rates, a slipping slider's position follows the deflection, a clamped integrator stops.
The sum of those terms, c = R z, is an input to the linear part; over a step it is held
by the cubic Hermite polynomial through its values and rates at both ends (c' = R z',
z' from the model), and the end's values, which depend on the end's state, are solved for
within the step (a linear system of twice the active terms). That hold is exact for a
cubic c; its error is of order (omega h)^4 / 384 of the correction, omega the fastest
motion it follows (wheel hop at 1 kHz: about 1e-7).

Events are located on each crossed guard's cubic Hermite interpolant over the step (its
values and rates at both ends), the step is cut there and the rest of it continued in the
new regime (the modal form gives the solution at any time: one evaluation of the
phi-functions per mode). As in :mod:`mixervib.linear.switched`, elements that change at
the same instant change together, a grazing touch is held to the step's end and listed,
and a change that reverts within one step is not seen. No mode is ever decomposed: the
cost of an event is two part-steps, whatever regime the elements are in.

:func:`corrected_model` returns None where the first regime's model has no trustworthy
modal form (its conserved states apart, see there), where the step is too long for its
fastest mode (:data:`HOLD_LIMIT`) or an element's change is not one rank-one term; the
exact integrator is then the one to use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from mixervib.errors import AnalysisInputError
from mixervib.linear import kernels
from mixervib.linear.kernels import corrected
from mixervib.linear.switched import MAX_EVENTS_PER_STEP, SwitchedResult, switched_result
from mixervib.linear.switched_modes import foh

COND_LIMIT = 1e8  # the first regime's eigenvectors, as the linear engine's modal form
EVENT_ROWS, GRAZING_ROWS = 32768, 1024  # the run's buffers (a minute's record: one call)
HOLD_LIMIT = 0.4
"""The largest |lambda| h (the first regime's fastest eigenvalue times the step) the hold
is used at; beyond it the exact integrator runs. The hold's error grows as its fourth
power: on the stiffest shipped model (paper-halfcar, |lambda| = 2,503 rad/s, lift-off,
stops, dampers over a 15 cm bump) 6.9e-8 of the seat's acceleration peak at 0.25, 4.6e-7
at 0.4, 3.4e-5 at 1.25 and 5.8e-4 at 2.5 (its 1 ms); the mixers at 1 kHz are at 0.38."""


@dataclass(frozen=True, eq=False)
class CorrectedModel:
    """The arrays of the hermite integrator (n states, T terms, E elements of at most R
    regimes, nz = n + nw entries of z). Real unless said."""

    A0: np.ndarray  # (n, n) the first regime's state matrix
    B0: np.ndarray  # (n, nw)
    U: np.ndarray  # (n, T) each term's column
    Rx: np.ndarray  # (T, n) its row's state part
    Rw: np.ndarray  # (T, nw) its row's input part
    RxA: np.ndarray  # (T, n) Rx A0
    RxB: np.ndarray  # (T, nw) Rx B0
    RxU: np.ndarray  # (T, T) Rx U
    phi: np.ndarray  # (n, n) the whole step: x(h) = phi x + ga w(0) + gb w(h) + M c
    ga: np.ndarray
    gb: np.ndarray
    M: np.ndarray  # (4, n, T): the hold's four shapes (c0, h c0', c1, h c1') over a step
    K: np.ndarray  # (4, T, T): Rx M[2], Rx M[3], RxA M[2], RxA M[3]
    ev: np.ndarray  # (q,) complex: A0's eigenvalues kept (the real, one of each pair), 1/s
    V: np.ndarray  # (n, q) complex: their eigenvectors, times 2 for a pair's
    Vinv: np.ndarray  # (q, n) complex: the rows of V^-1
    Bq: np.ndarray  # (q, nw) complex Vinv B0
    Uq: np.ndarray  # (q, T) complex Vinv U
    Rq: np.ndarray  # (T, q) complex Rx V (weighted as V)
    RU: np.ndarray  # (T, T, q) complex: Rq[i, m] Uq[m, j], each term pair's modal products
    kind: np.ndarray  # (E,) int: 0 toggles, 1 interval (damper), 2 stuck/slipping
    init: np.ndarray  # (E,) int: its first regime
    term: np.ndarray  # (E, R) int: its term in each regime, -1 none
    gtype: np.ndarray  # (E, R) int: its guard's type (kernels.switched), -1 none
    g0: np.ndarray  # (E, R, nz) the guard's rows
    g1: np.ndarray
    glo: np.ndarray  # (E, R)
    ghi: np.ndarray
    held: np.ndarray  # (E,) int: the state its threshold holds away from regime 0, or -1
    h: float
    _arrays: dict | None = None  # the kernels' arrays, by the inputs they keep

    @property
    def n(self) -> int:
        return self.A0.shape[0]

    def arrays(self, inputs=None) -> tuple:
        """The arrays in the order of :data:`mixervib.linear.kernels.corrected.FIELDS`,
        with only the ``inputs`` (indices; default all) among the columns of w = [u; u'; 1]
        (a record's inputs that are zero throughout add nothing: the run skips them), the
        guards' rows also as their nonzero entries (gi, gv, gn: indices, values, counts)."""
        m = (self.B0.shape[1] - 1) // 2
        key = tuple(range(m)) if inputs is None else tuple(int(i) for i in inputs)
        if self._arrays is None:
            object.__setattr__(self, "_arrays", {})
        if key not in self._arrays:
            self._arrays[key] = self._sliced(np.array([*key, *(m + i for i in key), 2 * m],
                                                      dtype=np.int64))
        return self._arrays[key]

    def _sliced(self, cols) -> tuple:
        t = np.ascontiguousarray
        z = np.concatenate([np.arange(self.n), self.n + cols])
        g0, g1 = t(self.g0[:, :, z]), t(self.g1[:, :, z])
        gi, gv, gn = _sparse(g0, g1)
        named = {**self.__dict__, "Ut": t(self.U.T), "Mt": t(self.M.transpose(0, 2, 1)),
                 "Uqt": t(self.Uq.T), "B0": t(self.B0[:, cols]), "Rw": t(self.Rw[:, cols]),
                 "RxB": t(self.RxB[:, cols]), "ga": t(self.ga[:, cols]),
                 "gb": t(self.gb[:, cols]), "Bq": t(self.Bq[:, cols]), "g0": g0, "g1": g1,
                 "gi": gi, "gv": gv, "gn": gn}
        return tuple(named[f] for f in corrected.FIELDS)


def _pairs(e, regime):
    """Element e's (column, row) terms of [A | Bw] in ``regime``."""
    c = e.correction(regime)
    out = [] if c is None else [(e.state, c)]
    return out + (e.stamps(regime) if hasattr(e, "stamps") else [])


def _difference(e, regime, init):
    """The one (column, row) by which ``regime`` differs from ``init``, () where they are
    the same (a damper's rate unchanged past a knee), None where it is more than one
    rank-one term."""
    rows = {}
    for sign, r in ((1.0, regime), (-1.0, init)):
        for col, row in _pairs(e, r):
            key = col.tobytes()
            c, acc = rows.get(key, (col, 0.0))
            rows[key] = (c, acc + sign * row)
    terms = [(c, r) for c, r in rows.values() if np.any(r != 0.0)]
    return terms[0] if len(terms) == 1 else (() if not terms else None)


def _elements(elements, n_x, nz):
    """The base's terms (every element in its first regime), each regime's term and
    guard: (base, cols, rows, tables) or None."""
    if not all(hasattr(e, "leaving") and hasattr(e, "held") for e in elements):
        return None  # an element that does not say how it leaves its regimes
    E, R = len(elements), max(e.regimes for e in elements) if elements else 1
    base = np.zeros((n_x, nz))
    cols, rows, index = [], [], {}
    term, gtype = -np.ones((E, R), dtype=np.int64), -np.ones((E, R), dtype=np.int64)
    g0, g1 = np.zeros((E, R, nz)), np.zeros((E, R, nz))
    glo, ghi = np.zeros((E, R)), np.zeros((E, R))
    for j, e in enumerate(elements):
        init = getattr(e, "initial", 0)
        for col, row in _pairs(e, init):
            base += np.outer(col, row)
        if e.fixed:
            continue
        for r in range(e.regimes):
            gtype[j, r], g0[j, r], g1[j, r], glo[j, r], ghi[j, r] = e.guard(r)
            if r == init:
                continue
            d = _difference(e, r, init)
            if d is None:
                return None
            if d == ():
                continue
            key = (d[0].tobytes(), d[1].tobytes())
            if key not in index:
                index[key] = len(cols)
                cols.append(d[0])
                rows.append(d[1])
            term[j, r] = index[key]
    kind = np.array([e.leaving for e in elements], dtype=np.int64)
    held = np.array([-1 if e.fixed else e.held for e in elements], dtype=np.int64)
    init = np.array([getattr(e, "initial", 0) for e in elements], dtype=np.int64)
    tables = (kind, init, term, gtype, g0, g1, glo, ghi, held)
    return base, np.array(cols).T.reshape(n_x, -1), np.array(rows).reshape(-1, nz), tables


def _base_form(A0, B0):
    """(ev, V, Vinv) of A0 with its conserved states (rows of [A0 | B0] that are zero:
    stuck sliders' positions) apart: their eigenvectors are written out, [y_j; e_j] with
    A_rr y_j = -A_rc e_j for eigenvalue 0, and the rest's from eig. A singular rest (a
    pure IFF integrator's line of equilibria) has such y_j where A_rc is in its range (a
    constant slider offset moves the equilibrium, it does not drive the integrator: so on
    the shipped vehicles, residual 4e-15); None where it is not (a Jordan block) or the
    eigenvectors are conditioned worse than COND_LIMIT."""
    n = A0.shape[0]
    still = np.flatnonzero(~np.any(np.hstack([A0, B0]) != 0.0, axis=1))
    rest = np.setdiff1d(np.arange(n), still)
    Arr = A0[np.ix_(rest, rest)]
    ev, Vr = np.linalg.eig(Arr)
    if not np.all(np.isfinite(ev)) or np.linalg.cond(Vr) > COND_LIMIT:
        return None
    Arc = A0[np.ix_(rest, still)]
    try:
        Y = -np.linalg.lstsq(Arr, Arc, rcond=None)[0] if still.size else \
            np.zeros((rest.size, 0))
        Vr_inv = np.linalg.inv(Vr)
    except np.linalg.LinAlgError:
        return None
    if still.size and np.abs(Arr @ Y + Arc).max() > 1e-9 * np.abs(Arc).max():
        return None  # the conserved states drive the rest's zero mode: a Jordan block
    nr = rest.size
    V = np.zeros((n, n), complex)
    Vinv = np.zeros((n, n), complex)
    V[rest, :nr], V[np.ix_(rest, np.arange(nr, n))] = Vr, Y
    V[still, np.arange(nr, n)] = 1.0
    Vinv[:nr, rest], Vinv[:nr, still] = Vr_inv, -Vr_inv @ Y
    Vinv[np.arange(nr, n), still] = 1.0
    if not np.isfinite(np.linalg.cond(V)) or np.linalg.cond(V) > COND_LIMIT:
        return None
    return np.concatenate([ev, np.zeros(n - nr)]).astype(complex), V, Vinv


def _kept(ev, V, Vinv):
    """(ev, V weighted, Vinv) of the real modes and one of each complex pair: a real sum
    over all modes is the real part of the weighted sum over these. None where the
    eigenvalues are not in exact conjugate pairs."""
    keep = np.flatnonzero(ev.imag >= 0.0)
    pairs = ev.imag > 0.0
    if np.count_nonzero(pairs) != np.count_nonzero(ev.imag < 0.0):
        return None
    wt = np.where(pairs[keep], 2.0, 1.0)
    return ev[keep], V[:, keep] * wt, Vinv[keep]


def _sparse(g0, g1):
    """The guard rows' nonzero entries: (indices, values, counts)."""
    rows = np.stack([g0, g1], axis=2)  # (E, R, 2, nz)
    counts = np.count_nonzero(rows, axis=3)
    L = max(1, int(counts.max()) if counts.size else 1)
    idx = np.zeros(rows.shape[:3] + (L,), dtype=np.int64)
    val = np.zeros(rows.shape[:3] + (L,))
    for pos in np.ndindex(*rows.shape[:3]):
        nz = np.flatnonzero(rows[pos])
        idx[pos][:nz.size], val[pos][:nz.size] = nz, rows[pos][nz]
    return idx, val, counts.astype(np.int64)


def _hold_shapes(A0, U, h):
    """(4, n, T): the responses at h to a term input shaped as the cubic Hermite basis
    (h00, h h10, h01, h h11 in s / h), from one exponential of the input chain."""
    n, T = U.shape
    blk = np.zeros((n + 4 * T, n + 4 * T))
    blk[:n, :n], blk[:n, n:n + T] = A0 * h, U * h
    for i in range(3):
        blk[n + i * T:n + (i + 1) * T, n + (i + 1) * T:n + (i + 2) * T] = np.eye(T)
    E = expm(blk)
    p0, p1 = E[:n, n:n + T], E[:n, n + T:n + 2 * T]  # psi_k U = k! E[0, k + 1]
    p2, p3 = 2.0 * E[:n, n + 2 * T:n + 3 * T], 6.0 * E[:n, n + 3 * T:]
    return np.array([p0 - 3 * p2 + 2 * p3, h * (p1 - 2 * p2 + p3), 3 * p2 - 2 * p3, h * (p3 - p2)])


def corrected_model(A, Bw, elements, h: float) -> CorrectedModel | None:
    """The hermite integrator's arrays for the model x' = A x + Bw w with ``elements``
    (:mod:`mixervib.linear.elements`) at the step h, s; None where it does not apply (the
    module's docstring)."""
    n, nw = A.shape[0], Bw.shape[1]
    made = _elements(elements, n, n + nw)
    if made is None:
        return None
    base, U, Rall, tables = made
    A0, B0 = A + base[:, :n], Bw + base[:, n:]
    form = _base_form(A0, B0)
    if form is None:
        return None
    kept = _kept(*form)
    if kept is None or np.abs(form[0]).max() * h > HOLD_LIMIT:
        return None
    ev, V, Vinv = kept
    if U.shape[1] == 0:  # no element can change: one inert term keeps the shapes
        U, Rall = np.zeros((n, 1)), np.zeros((1, n + nw))
    Rx, Rw = Rall[:, :n], Rall[:, n:]
    phi, ga, gb = foh(A0, B0, h)
    M = _hold_shapes(A0, U, h)
    RxA = Rx @ A0
    K = np.array([Rx @ M[2], Rx @ M[3], RxA @ M[2], RxA @ M[3]])
    Uq, Rq = Vinv @ U, Rx @ V
    RU = Rq[:, None, :] * Uq.T[None, :, :]
    c = np.ascontiguousarray
    return CorrectedModel(c(A0), c(B0), c(U), c(Rx), c(Rw), c(RxA), c(Rx @ B0), c(Rx @ U),
                          c(phi), c(ga), c(gb), c(M), c(K), c(ev), c(V), c(Vinv),
                          c(Vinv @ B0), c(Uq), c(Rq), c(RU), *tables, float(h))


def simulate_corrected(A, Bw, C, Dw, elements: list, u: np.ndarray, dt: float,
                       x0: np.ndarray, u_dot: np.ndarray, *, model=None) -> SwitchedResult:
    """:func:`mixervib.linear.switched.simulate_switched`'s response (the same arguments
    and result) by the hermite integrator; ``model``: :func:`corrected_model`'s arrays for
    these matrices and dt, if made already. Raises ValueError where it does not apply."""
    m = corrected_model(A, Bw, elements, dt) if model is None else model
    if m is None:
        raise ValueError("the hermite integrator does not apply to this model")
    n_x, N = A.shape[0], u.shape[1]
    X = np.empty((n_x, N))
    R = np.empty((len(elements), N), dtype=np.int64)
    x, reg = np.array(x0, dtype=float), m.init.copy()
    X[:, 0], R[:, 0] = x, reg
    ev_room, gz_room = corrected.step_room(MAX_EVENTS_PER_STEP, len(elements))
    buffers = (np.empty((max(EVENT_ROWS, ev_room), 3)), np.empty((max(GRAZING_ROWS, gz_room), 2)))
    used = np.flatnonzero(np.any(u != 0.0, axis=1))  # inputs zero throughout: skipped
    arrays, u_used = m.arrays(used), np.ascontiguousarray(u[used])
    events, grazings, k = [], [], 1
    while True:  # resumed where the event buffers filled
        with kernels.first_compile_notice("corrected_run", "the hermite integrator"):
            k, status, n_ev, n_gz = kernels.corrected_run(arrays, u_used, dt, k, x, reg, X,
                                                          R, *buffers, MAX_EVENTS_PER_STEP)
        events += [(t, int(j), int(r)) for t, j, r in buffers[0][:n_ev].tolist()]
        grazings += [(t, int(j)) for t, j in buffers[1][:n_gz].tolist()]
        if status != 1:
            break
    if status == 2:
        raise AnalysisInputError(
            f"more than {MAX_EVENTS_PER_STEP} changes of the nonlinear elements in one step "
            f"at t = {(k - 1) * dt:.6g} s: an element chatters on its threshold; "
            "accepted: a smaller time step")
    names = [e.name for e in elements]
    named = [(t, names[j], r) for t, j, r in events]
    zs = np.vstack([X, u, u_dot, np.ones((1, N))])
    out = switched_result(C, Dw, elements, zs, R, dt, named)
    out.grazings = [(t, names[j]) for t, j in grazings]
    out.integrator = "hermite"
    return out
