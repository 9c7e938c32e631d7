"""The modes of the switched integrator (:mod:`mixervib.linear.switched`): each mode's
linear system, its exact step, its modal form and its guards, made on demand and cached.

A mode's modal form keeps its *slow* part apart: the eigenvalues inside the unit circle
(|lambda| <= 1 rad/s, |lambda| dt <= 1e-3 at 1 kHz). Among them are the mode's conserved
quantities (a stuck slider's position, a slipping slider's force, a clamped integrator:
zero eigenvalues, repeated) and the free drift of a body that a fully slipping leaf and a
lifted tyre leave without spring or damper (a double zero, a Jordan block): in a modal
form these have nearly parallel eigenvectors or none. The real Schur form, sorted, splits
A orthogonally into the slow block T0 and the rest; a Sylvester equation decouples them
(x = W xi + V eta, the columns of W the slow invariant subspace). The rest is carried in
modal form, mode by mode; the slow block by its exponential series, exact to rounding
since |T0 tau| is small (:mod:`mixervib.linear.kernels.events`).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, lapack

from mixervib.linear import kernels
from mixervib.linear.kernels.events import slow_phis, slow_series
from mixervib.linear.kernels.switched import guard_values
from mixervib.linear.modal_time import hold_coefficients

MODAL_COND_LIMIT = 1e6  # a mode's eigenvectors below this: its part-steps in modal form
EXACT_AFTER = 1000  # quiet steps in a mode before its step is the matrix exponential's
CACHE_MODES = 2048  # modes kept: form, step and guards, about 60 kB for mixer-6x4 (120 MB)
CACHE_ENTRIES = 3 * CACHE_MODES


@dataclass(frozen=True, eq=False)
class SwitchedForm:
    """A mode's solution: x(tau) = Re(V eta(tau)) + W xi(tau), eta the modal states
    (eigenvalues ``ev``, 1/s; eta(0) = Vinv x, forced by VB w) and xi the slow block's
    (xi' = T0 xi + WB w, xi(0) = Winv x). The modal arrays complex (one compiled
    signature), the slow block's real; p = 0 where the mode has no slow part."""

    ev: np.ndarray
    V: np.ndarray
    Vinv: np.ndarray
    VB: np.ndarray
    T0: np.ndarray
    W: np.ndarray
    Winv: np.ndarray
    WB: np.ndarray

    def state(self, x, wa, wb, h: float, tau: float) -> np.ndarray:
        """x(tau), the input going linearly from wa (0) to wb (h)."""
        e, c0, c1 = hold_coefficients(self.ev, tau)
        eta = e * (self.Vinv @ x) + c0 * (self.VB @ wa) + c1 * (self.VB @ ((wb - wa) * (tau / h)))
        xi = slow_series(self.T0, self.Winv @ x, self.WB @ wa, self.WB @ ((wb - wa) / h), tau)
        return (self.V @ eta).real + self.W @ xi

    def step(self, h: float):
        """(Phi, G0, G1) of the whole step, x(h) = Phi x + G0 wa + G1 wb: :meth:`state` at
        tau = h written as matrices (the modes' hold gains; the slow block's
        phi-functions)."""
        e, c0, c1 = hold_coefficients(self.ev, h)
        V = self.V
        phi = (V @ (e[:, None] * self.Vinv)).real
        g1 = (V @ (c1[:, None] * self.VB)).real
        g0 = (V @ ((c0 - c1)[:, None] * self.VB)).real
        if self.T0.shape[0]:  # the slow block's phi-functions (kernels.events.slow_phis)
            e0, f0, s0 = slow_phis(self.T0, h)
            ramp = self.W @ ((h * s0) @ self.WB)
            phi += self.W @ (e0 @ self.Winv)
            g0 += self.W @ ((h * f0) @ self.WB) - ramp
            g1 += ramp
        return phi, g0, g1


def switched_form(A, Bw, cond_limit: float = MODAL_COND_LIMIT) -> SwitchedForm | None:
    """The mode's :class:`SwitchedForm`, or None where its fast part's eigenvectors are
    conditioned worse than ``cond_limit`` or the two parts do not separate."""
    n = A.shape[0]
    try:
        T, Q, p = _slow_first(A)
    except np.linalg.LinAlgError:  # LAPACK's iteration failed: the exponential instead
        return None
    X = np.zeros((p, n - p))
    if 0 < p < n:  # T0 X - X T22 = -T12: the slow part decoupled
        X, scale, info = lapack.dtrsyl(T[:p, :p], T[p:, p:], -T[:p, p:], isgn=-1)
        X = X / scale
        if info < 0 or not np.all(np.isfinite(X)) or np.abs(X).max() > cond_limit:
            return None
    Q1, Q2 = Q[:, :p], Q[:, p:]
    fast = _fast_part(T[p:, p:], cond_limit)
    if fast is None:
        return None
    ev, Vf, Vfinv = fast
    Winv = Q1.T - X @ Q2.T
    V, Vinv = (Q1 @ X + Q2) @ Vf, Vfinv @ Q2.T
    c = np.ascontiguousarray
    return SwitchedForm(c(ev, complex), c(V, complex), c(Vinv, complex), c(Vinv @ Bw, complex),
                        c(T[:p, :p]), c(Q1), c(Winv), c(Winv @ Bw))


def _fast_part(T22, cond_limit: float):
    """(eigenvalues, V, V^-1) of the fast block, or None where V's condition number (the
    1-norm estimate ||V|| ||V^-1||, within a factor n of the 2-norm's) passes the limit."""
    if T22.shape[0] == 0:
        return np.zeros(0), np.zeros((0, 0)), np.zeros((0, 0))
    ev, V = np.linalg.eig(T22)
    if not np.all(np.isfinite(ev)):
        return None
    try:
        Vinv = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return None
    cond = np.abs(V).sum(axis=0).max() * np.abs(Vinv).sum(axis=0).max()
    return None if not np.isfinite(cond) or cond > cond_limit else (ev, V, Vinv)


def _slow_first(A):
    """(T, Q, p): A's real Schur form A = Q T Q' with its p eigenvalues inside the unit
    circle first (LAPACK's gees, then trsen to reorder)."""
    T, _, wr, wi, Q, _, info = lapack.dgees(lambda *a: None, A, sort_t=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"the real Schur form did not converge (dgees {info})")
    select = (wr * wr + wi * wi <= 1.0).astype(np.int32)
    if not select.any():
        return T, Q, 0
    T, Q, _, _, p, _, _, info = lapack.dtrsen(select, T, Q, job="N")
    if info != 0:
        raise np.linalg.LinAlgError(f"the Schur form could not be reordered (trsen {info})")
    return T, Q, int(p)


class Modes:
    """The linear system of each mode (tuple of regimes), discretised on demand."""

    def __init__(self, A, Bw, elements, n_x):
        self.A, self.Bw, self.elements, self.n_x = A, Bw, elements, n_x
        self.initial = tuple(getattr(e, "initial", 0) for e in elements)  # every first regime
        self._cache = OrderedDict()
        self._terms = {}
        self._steps = {}  # quiet steps taken in each mode so far

    def crossed(self, mode, z) -> list[int]:
        """The elements whose switching function is negative at z (they change in the
        step that ends there): the mode's guards, as the quiet-step loop evaluates them."""
        return np.flatnonzero(guard_values(*self.guards(mode), z) < 0.0).tolist()

    def matrices(self, mode):
        """(A, Bw) of ``mode``: the model's plus each element's terms in its regime."""
        M = np.hstack([self.A, self.Bw])
        for j, regime in enumerate(mode):
            term = self._term(j, regime)
            if term is not None:
                M = M + term
        return M[:, :self.n_x], M[:, self.n_x:]

    def _term(self, j, regime):
        """Element j's terms of [A | Bw] in ``regime`` (None: none): its correction's
        force through its column, and what it stamps besides."""
        key = (j, regime)
        if key not in self._terms:
            e = self.elements[j]
            c = e.correction(regime)
            terms = [] if c is None else [(e.state, c)]  # f = c . z, through its column
            terms += e.stamps(regime) if hasattr(e, "stamps") else []
            self._terms[key] = sum(np.outer(col, row) for col, row in terms) if terms else None
        return self._terms[key]

    def state_at(self, mode, x, wa, wb, h: float, tau: float) -> np.ndarray:
        """x(tau) from x in ``mode``, the input going linearly from wa (0) to wb (h): by the
        mode's modal form (the exact solution mode by mode, no matrix exponential) where it
        has one, else by the exponential."""
        if tau <= 0.0:
            return x
        if h == tau and (mode, h) in self._cache:
            phi, g0, g1 = self._cached((mode, h), None)
            return phi @ x + g0 @ wa + g1 @ wb
        form = self.form(mode)
        if form is not None:
            return form.state(x, wa, wb, h, tau)
        phi, g0, g1 = foh(*self.matrices(mode), tau)
        return phi @ x + g0 @ wa + g1 @ (wa + (wb - wa) * (tau / h))

    def locate(self, mode, x, x_end, wa, wb, h: float, flags):
        """(tau, changed elements, x(tau)) of the earliest change in (0, h] by the compiled
        search (:func:`mixervib.linear.kernels.locate`), or (None, x(h)); False where the
        mode has no modal form (the caller searches by the exponential). ``x_end``: x(h)
        if known (from the step's own matrices), else None."""
        form = self.form(mode)
        if form is None:
            return False
        have_end = x_end is not None
        x_end = x_end if have_end else np.empty_like(x)
        x_tau, changed = np.empty_like(x), np.zeros(len(self.elements), dtype=np.int8)
        tau = kernels.locate(*self.guards(mode), form.ev, form.V, form.Vinv, form.VB, form.T0,
                             form.W, form.Winv, form.WB, x, x_end, have_end, wa, wb, h, flags,
                             x_tau, changed)
        if tau < 0.0:
            return None, x_end
        return tau, np.flatnonzero(changed).tolist(), x_tau

    def _cached(self, key, make):
        """The cache's entry ``key``, made on a miss; the least recently used entries go
        beyond :data:`CACHE_ENTRIES` (on a rough road every element acting visits about a
        hundred new modes a second)."""
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        value = self._cache[key] = make()
        while len(self._cache) > CACHE_ENTRIES:
            self._cache.popitem(last=False)
        return value

    def form(self, mode) -> SwitchedForm | None:
        return self._cached(("modal", mode), lambda: switched_form(*self.matrices(mode)))

    def guards(self, mode):
        """The mode's guards as arrays for :func:`mixervib.linear.kernels.quiet_steps`."""
        def make():
            rows = [self._guard(j, r) for j, r in enumerate(mode)]
            types = np.array([g[0] for g in rows], dtype=np.int64)
            r0, r1 = np.array([g[1] for g in rows]), np.array([g[2] for g in rows])
            lo = np.array([g[3] for g in rows], dtype=float)
            hi = np.array([g[4] for g in rows], dtype=float)
            return types, r0, r1, lo, hi

        return self._cached(("guards", mode), make)

    def _guard(self, j, regime):
        """Element j's guard in ``regime`` (type -1, zero rows: it never changes)."""
        key = ("guard", j, regime)
        if key not in self._terms:
            e = self.elements[j]
            zero = np.zeros(self.n_x + self.Bw.shape[1])
            kind, r0, r1, lo, hi = (-1, None, None, 0.0, 0.0) if e.fixed else e.guard(regime)
            self._terms[key] = (kind, zero if r0 is None else r0, zero if r1 is None else r1,
                                lo, hi)
        return self._terms[key]

    def step(self, mode, h: float):
        """(Phi, G0, G1) of the exact first-order-hold step of length h in ``mode``. A
        mode met in passing (on a rough road every element acting meets about seventy a
        second, most for a few steps) takes them from its modal form, which its event
        search needs anyway (:meth:`SwitchedForm.step`: equal to the exponential's to
        rounding, 1.3e-13 of the largest entry at most over a class D record's modes; 180 us
        against 290-360 us for ``mixer-6x4``; scipy's ``expm`` of the FOH block runs
        threaded products, which stall when the other core is busy: a 60 s record then
        took 20 s against 8-10 s). The first mode, a mode without a form and
        one that has taken :data:`EXACT_AFTER` quiet steps take them from the matrix
        exponential: those steps are repeated thousands of times, and built from the modal
        form the linear limit drifted from the linear engine's to 1.2e-9 of the seat's
        acceleration, against 1.2e-10 by the exponential."""
        return self._cached((mode, h), lambda: self._step(mode, h))

    def _step(self, mode, h: float):
        settled = mode == self.initial or self._steps.get(mode, 0) >= EXACT_AFTER
        form = None if settled else self.form(mode)
        return foh(*self.matrices(mode), h) if form is None else form.step(h)

    def settle(self, mode, h: float, steps: int) -> None:
        """Count ``steps`` quiet steps of length h taken in ``mode``; at the count's
        passing :data:`EXACT_AFTER` its step is made again, by the exponential."""
        before = self._steps.get(mode, 0)
        self._steps[mode] = before + steps
        if before < EXACT_AFTER <= before + steps:
            self._cache.pop((mode, h), None)


def foh(A, B, h):
    """x(h) = Phi x(0) + G0 w(0) + G1 w(h) for an input w linear over [0, h] (exact)."""
    n, m = B.shape
    blk = np.zeros((n + 2 * m, n + 2 * m))
    blk[:n, :n] = A * h
    blk[:n, n:n + m] = B * h
    blk[n:n + m, n + m:] = np.eye(m)
    E = expm(blk)
    phi, g1, g2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    return phi, g1 - g2, g2
