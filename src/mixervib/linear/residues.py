"""The residue form of a frequency response, for one system or a stack, with its guard.

With A = V diag(lambda) V^-1, H(j w) = (C V) diag(1 / (j w - lambda)) (V^-1 B) + D: one
eigen-decomposition serves every frequency. The sum can lose digits where its terms
cancel (a velocity near w = 0, a mode the input barely reaches): its rounding error is
bounded by eps cond(V) sum_i |c_i| |b_i| / |j w - lambda_i| (computed with
(|Re d| + |Im d|) / |d|^2 for 1 / |d|, at most sqrt 2 larger: no square root in the
compiled sums, :func:`mixervib.linear.kernels.residue_sums`), and where that bound
exceeds :data:`GUARD` of the response the frequency is solved directly, (j w I - A) X = B,
so the residue form is never the less accurate answer. The single-system, batched and
study frequency responses all go through :class:`Residues`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mixervib import threads
from mixervib.linear import kernels

VARIANTS_PER_THREAD = 64  # a stack's decomposition is split over threads from 2 x this

GUARD = 1e-9
"""The relative rounding error the fast paths promise; beyond it, the direct solve."""
EPS = 2.2e-16


def equilibrated_cond(V, Vinv=None) -> np.ndarray:
    """An upper bound of the condition number of the eigenvector basis after its rows are
    equilibrated (the states scaled as LAPACK balances A before it computes them):
    ||W||_F ||W^-1||_F, W = V with unit rows, then unit columns. The residue products are
    invariant under such a scaling; the raw cond(V) is not (a stiff model's velocity
    states are 1e3 times its displacements), and would send good frequencies to the solve.
    With W = R^-1 V S^-1 (R, S the row and column norms), W^-1 = S V^-1 R: a known
    ``Vinv`` is scaled, not inverted again; ||W||_F^2 = n.
    """
    a2 = _abs2(V)
    r2 = a2.sum(axis=-1)  # squared row norms
    c2 = (a2 / r2[..., :, None]).sum(axis=-2)  # squared column norms of R^-1 V
    if Vinv is None:
        W = V / np.sqrt(r2)[..., :, None] / np.sqrt(c2)[..., None, :]
        inv2 = _abs2(np.linalg.inv(W)).sum(axis=(-2, -1))
    else:
        inv2 = np.einsum("...i,...ij,...j->...", c2, _abs2(Vinv), r2)
    return np.sqrt(V.shape[-1] * inv2)  # ||W||_F^2 = n: unit columns


def decomposed(A):
    """(eigenvalues, V, V^-1) of a matrix or a stack; a stack of at least twice
    :data:`VARIANTS_PER_THREAD` is split over the machine's threads
    (:mod:`mixervib.threads`: LAPACK releases the GIL), the arrays complex."""
    if A.ndim < 3 or len(threads.spans(A.shape[0], 1, VARIANTS_PER_THREAD)) < 2:
        ev, V = np.linalg.eig(A)
        return ev, V, np.linalg.inv(V)
    n = A.shape[-1]
    ev = np.empty(A.shape[:-1], dtype=complex)
    V = np.empty(A.shape, dtype=complex)
    Vinv = np.empty(A.shape, dtype=complex)

    def span(a, b):
        ev[a:b], V[a:b] = np.linalg.eig(A[a:b])
        Vinv[a:b] = np.linalg.inv(V[a:b]) if n else V[a:b]

    threads.run(span, threads.spans(A.shape[0], 1, VARIANTS_PER_THREAD))
    return ev, V, Vinv


def _abs2(a):
    return a.real * a.real + a.imag * a.imag if np.iscomplexobj(a) else a * a


@dataclass(frozen=True, eq=False)
class Residues:
    """Poles and residue vectors of (a stack of) state-space systems.

    Attributes (leading dimensions: the stack)
    -------------------------------------------
    ev : (..., n) complex
        Poles, 1/s.
    left, right : (..., p, n), (..., n, m) complex
        C V and V^-1 B.
    D : (..., p, m)
        Feedthrough.
    cond : (...)
        Condition number of V (the guard's factor).
    A, B, C : arrays or None
        The system, kept for the direct solve where the guard asks for it.
    """

    ev: np.ndarray
    V: np.ndarray
    left: np.ndarray
    right: np.ndarray
    D: np.ndarray
    cond: np.ndarray
    A: np.ndarray | None = None
    B: np.ndarray | None = None
    C: np.ndarray | None = None

    @classmethod
    def of(cls, A, B, C, D, ev=None, V=None, Vinv=None, cond=None) -> Residues:
        """The residue form of x' = A x + B u, y = C x + D u (stacks allowed); a known
        eigen-decomposition (``ev``, ``V``, ``Vinv``, ``cond``) is reused."""
        if ev is None and Vinv is None:
            ev, V, Vinv = decomposed(A)
        elif ev is None:
            ev, V = np.linalg.eig(A)
        Vinv = np.linalg.inv(V) if Vinv is None else Vinv
        if cond is None:
            cond = equilibrated_cond(V, Vinv)
        return cls(ev, V, C @ V, Vinv @ B, np.asarray(D, dtype=float), cond, A, B, C)

    @property
    def stacked(self) -> bool:
        return self.ev.ndim == 2

    def subset(self, keep) -> Residues:
        """The same decomposition for the variants ``keep`` (mask or indices) of a stack."""
        pick = [None if a is None else a[keep] for a in (self.A, self.B, self.C)]
        return Residues(self.ev[keep], self.V[keep], self.left[keep], self.right[keep],
                        self.D[keep], self.cond[keep], *pick)

    def response(self, omega, rows=None, weights=None, delays=None,
                 guard: bool = True) -> np.ndarray:
        """H at the angular frequencies ``omega`` (rad/s).

        Single system: ``omega`` (nw,), returns (p, m, nw). Stack: ``omega`` (nv, nw) or
        (nw,), returns (nv, p, m, nw). ``rows`` selects outputs; ``weights`` (m,) combines
        the inputs into one (m = 1 in the result), each delayed by ``delays`` (..., m) s
        when given. ``guard``: redo by the direct solve where the sum may have lost more
        than :data:`GUARD` (see the module docstring).
        """
        st = self if self.stacked else self._as_stack()
        w = np.asarray(omega, dtype=float)
        w = np.broadcast_to(w, (st.ev.shape[0],) + w.shape[-1:]) if w.ndim == 1 else w
        left = st.left if rows is None else st.left[:, rows, :]
        D = st.D if rows is None else st.D[:, rows, :]
        s = 1j * w[:, None, :]  # (nv, 1, nw)
        per_input = left[:, :, None, :] * np.swapaxes(st.right, 1, 2)[:, None, :, :]
        nv, p, m, n = per_input.shape
        H = np.empty((nv, p * m, w.shape[1]), dtype=complex)
        bound = np.empty(H.shape)
        ev = np.ascontiguousarray(st.ev, dtype=complex)
        terms = np.ascontiguousarray(per_input.reshape(nv, p * m, n), dtype=complex)
        w, Hv = np.ascontiguousarray(w), H.view(float).reshape(H.shape + (2,))

        def span(a, b):  # each thread its own variants
            kernels.residue_sums(ev[a:b], terms[a:b], w[a:b], Hv[a:b], bound[a:b])

        threads.run(span, threads.spans(nv, 1, VARIANTS_PER_THREAD))
        H = H.reshape(nv, p, m, -1)
        if guard and st.A is not None:
            H = st._guarded(H, bound.reshape(H.shape), w, rows)
        H = H + D[:, :, :, None]
        if delays is not None or weights is not None:
            wts = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
            phase = 1.0 if delays is None else np.exp(
                -s[:, :, None, :] * np.asarray(delays, dtype=float)[:, None, :, None])
            H = np.sum(wts[None, None, :, None] * H * phase, axis=2, keepdims=True)
        return H if self.stacked else H[0]

    def _as_stack(self) -> Residues:
        pick = [None if a is None else a[None] for a in (self.A, self.B, self.C)]
        return Residues(self.ev[None], self.V[None], self.left[None], self.right[None],
                        self.D[None], np.atleast_1d(self.cond), *pick)

    def _guarded(self, H, bound, w, rows):
        """The strictly proper part H with the frequencies whose rounding bound is too
        large solved directly, C (j w I - A)^-1 B."""
        floor = 1e-12 * np.abs(H).max(axis=3, keepdims=True)
        lost = EPS * self.cond[:, None, None, None] * bound > GUARD * np.maximum(np.abs(H),
                                                                              floor)
        cases, freqs = np.nonzero(np.any(lost, axis=(1, 2)))
        if cases.size == 0:
            return H
        C = self.C if rows is None else self.C[:, rows, :]
        n = self.A.shape[-1]
        lhs = 1j * w[cases, freqs][:, None, None] * np.eye(n) - self.A[cases]
        X = np.linalg.solve(lhs, self.B[cases].astype(complex))
        H = H.copy()
        H[cases, :, :, freqs] = C[cases] @ X
        return H
