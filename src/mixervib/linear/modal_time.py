"""Time response in modal form: one first-order recursion per mode, run in compiled code.

With A = V diag(lambda) V^-1 the states decouple into eta = V^-1 x, each obeying
eta' = lambda eta + (V^-1 B u). Over a step h with the input held (ZOH) or linear
(FOH) the exact update is eta[k+1] = e^(lambda h) eta[k] + g0 b u[k] + g1 b u[k+1] with
closed-form g0, g1 (series near lambda h = 0, so the integrator's pole at the origin is
exact too). Each recursion is a first-order IIR filter, run by ``scipy.signal.lfilter``
(C code); complex-conjugate pairs are computed once.

An eigenvector basis that is defective or ill-conditioned (cond(V) above a limit:
repeated poles, rigid-body modes) is refused here; :func:`mixervib.simulate` then
takes its dense path, so the answer is never wrong.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from mixervib.checks import one_of
from mixervib.errors import AnalysisInputError
from mixervib.linear import kernels

COND_LIMIT = 1e8


@dataclass(frozen=True, eq=False)
class ModalForm:
    """Eigen-decomposition of A kept for the time and frequency responses."""

    ev: np.ndarray  # eigenvalues, 1/s
    V: np.ndarray
    Vinv: np.ndarray
    keep: np.ndarray  # indices of the modes computed (real ones, and one of each pair)
    weight: np.ndarray  # 1 for a real mode, 2 for the kept one of a pair
    cond: float


def modal_form(A: np.ndarray, cond_limit: float = COND_LIMIT) -> ModalForm | None:
    """The modal form of A, or None when its eigenvector basis cannot be trusted."""
    ev, V = np.linalg.eig(A)
    if not np.all(np.isfinite(ev)):
        return None
    cond = float(np.linalg.cond(V))
    if not np.isfinite(cond) or cond > cond_limit:
        return None
    Vinv = np.linalg.inv(V)
    tol = 1e-9 * max(1.0, float(np.abs(ev).max()))
    keep, weight = [], []
    for k, lam in enumerate(ev):
        if abs(lam.imag) <= tol:
            keep.append(k)
            weight.append(1.0)
        elif lam.imag > 0:
            keep.append(k)
            weight.append(2.0)
    n_complex = int(np.sum(np.abs(ev.imag) > tol))
    if 2 * sum(w == 2.0 for w in weight) != n_complex:
        return None  # conjugate pairs did not pair up: do not trust the shortcut
    return ModalForm(ev, V, Vinv, np.array(keep), np.array(weight), cond)


METHODS = ("auto", "modal", "dense")


def check_method(method: str) -> str:
    """``method`` if it is one of auto, modal, dense (the analyses' path choice)."""

    return one_of("method", method, METHODS)


def choose_modal(A: np.ndarray, method: str) -> ModalForm | None:
    """The modal form for ``method`` auto or modal (None: take the dense path).

    ``modal`` insists: a system without a trustworthy eigenvector basis is an error.
    """

    if check_method(method) == "dense":
        return None
    mf = modal_form(A)
    if mf is None and method == "modal":
        raise AnalysisInputError("the modal path needs a well-conditioned eigenvector basis; "
                                 "this system has none (use method 'dense')")
    return mf


def hold_coefficients(lam: np.ndarray, h: float):
    """exp(lambda h), and the ZOH/FOH input gains g0 = (e^(lh) - 1)/l and
    g1 = (e^(lh) - 1 - lh)/(l^2 h), with their series where |lambda h| is small."""
    z = lam * h
    phi = np.exp(z)
    small = np.abs(z) < 1e-3
    zs = np.where(small, 1.0, z)
    g0 = np.where(small, h * (1 + z / 2 + z * z / 6 + z**3 / 24),
                  np.expm1(zs) / np.where(small, 1.0, lam))
    g1 = np.where(small, h * (0.5 + z / 6 + z * z / 24 + z**3 / 120),
                  (np.expm1(zs) - zs) / (np.where(small, 1.0, lam) ** 2 * h))
    return phi, g0, g1


BLOCK_STEPS = 4096  # steps per block: the block's arrays stay in the processor's cache


def _blocked_run(pr, pi, g0, g1, out, eta, u, y, *, foh: bool) -> None:
    """y = out [Re eta_k; Im eta_k] for eta_k+1 = phi eta_k + f_k, f_k = u_k g0 (+ u_k+1 g1
    for FOH), block by block: BLAS forms each block's forcing and outputs, the compiled
    loop runs the recursion. ``eta`` (real parts, imaginary parts) is the state at the
    first sample in and at the last sample out: the generated loops' arguments."""

    n = pr.size
    N = u.shape[1]
    er, ei = eta[:n].copy(), eta[n:].copy()
    block = min(BLOCK_STEPS, N)
    F = np.empty((block, 2 * n))
    E = np.empty((block, 2 * n))
    for k0 in range(0, N, block):
        k1 = min(N, k0 + block)
        L = k1 - k0
        last = k1 == N  # the last sample's forcing is never used
        lf = L - 1 if last else L
        np.matmul(u[:, k0:k0 + lf].T, g0, out=F[:lf])
        if foh:
            F[:lf] += u[:, k0 + 1:k0 + lf + 1].T @ g1
        if last:
            F[lf:L] = 0.0
        kernels.modal_recursion(pr, pi, F[:L], E[:L], er, ei)
        np.matmul(out, E[:L].T, out=y[:, k0:k1])
    # the recursion has stepped once past the last sample: its state is E's last row
    eta[:] = E[L - 1]


def _blocked_recursion(phi, a0, a1, cv, eta0, u):
    """Outputs Re(cv eta_k) of eta_k+1 = phi eta_k + a0 u_k (+ a1 u_k+1) for u (m, N), by
    the loop generated for this shape where :mod:`~mixervib.linear.kernels` gives one, else
    by :func:`_blocked_run`. Returns the outputs (p, N) and the modal state at the last
    sample."""

    n = phi.size
    N = u.shape[1]
    foh = a1 is not None
    # complex gains as real blocks: forcing [Re f, Im f] = u_k^T [Re a0; Im a0]^T
    g0 = np.ascontiguousarray(np.vstack([a0.real, a0.imag]).T)
    g1 = np.ascontiguousarray(np.vstack([a1.real, a1.imag]).T) if foh else g0
    out = np.ascontiguousarray(np.hstack([cv.real, -cv.imag]))  # Re(cv eta)
    pr, pi = np.ascontiguousarray(phi.real), np.ascontiguousarray(phi.imag)
    y = np.empty((cv.shape[0], N))
    eta = np.concatenate([eta0.real, eta0.imag])
    blocked = partial(_blocked_run, foh=foh)
    run = kernels.generated_recursion(n, u.shape[0], cv.shape[0], foh, N, blocked=blocked)
    if N > 0:
        (run or blocked)(pr, pi, g0, g1, out, eta, np.ascontiguousarray(u), y)
    return y, eta[:n] + 1j * eta[n:]


def simulate_modal(mf: ModalForm, B: np.ndarray, C: np.ndarray, u: np.ndarray, dt: float,
                   hold: str, x0: np.ndarray, keep_states: bool = False,
                   engine: str = "auto", eta_start=None, return_modal_state: bool = False):
    """Outputs C x (without feedthrough) for inputs ``u`` (m, N); optionally the states.

    ``engine``: ``compiled`` (the blocked engine with numba's loop), ``lfilter`` (one scipy
    filter per mode over the whole record, which can keep the states), or ``auto`` (the
    blocked engine, its loop compiled or its numpy twin as :mod:`~mixervib.linear.kernels`
    chooses, unless the states are kept).
    ``eta_start`` / ``return_modal_state``: continue from, and hand back, the modal state
    (the kept modes), so that a long record can be run in chunks.
    """

    lam = mf.ev[mf.keep]
    phi, g0, g1 = hold_coefficients(lam, dt)
    Bm = mf.Vinv[mf.keep] @ B  # (n_keep, m)
    if engine == "compiled" and not kernels.available():
        raise ImportError("the compiled engine needs numba: pip install 'mixervib[fast]'")
    if engine == "compiled" or (engine == "auto" and not keep_states):
        foh = hold == "foh"
        a0 = ((g0 - g1) if foh else g0)[:, None] * Bm
        a1 = g1[:, None] * Bm if foh else None
        cv = (C @ mf.V[:, mf.keep]) * mf.weight[None, :]
        eta0 = (mf.Vinv[mf.keep] @ x0 if eta_start is None
                else np.asarray(eta_start, dtype=complex))
        y, eta_end = _blocked_recursion(phi, a0, a1, cv, eta0, np.asarray(u, dtype=float))
        if return_modal_state:
            return y, eta_end
        return y, None
    from scipy.signal import lfilter

    bu = Bm @ u  # (n_keep, N) complex
    if hold == "zoh":
        forcing = g0[:, None] * bu[:, :-1]
    else:
        forcing = (g0 - g1)[:, None] * bu[:, :-1] + g1[:, None] * bu[:, 1:]
    eta0 = mf.Vinv[mf.keep] @ x0 if eta_start is None else np.asarray(eta_start, complex)
    eta = np.empty((lam.size, u.shape[1]), dtype=complex)
    eta[:, 0] = eta0
    for i in range(lam.size):
        eta[i, 1:], _ = lfilter([1.0], [1.0, -phi[i]], forcing[i], zi=[phi[i] * eta0[i]])
    CV = (C @ mf.V[:, mf.keep]) * mf.weight[None, :]
    y = (CV @ eta).real
    x = ((mf.V[:, mf.keep] * mf.weight[None, :]) @ eta).real if keep_states else None
    if return_modal_state:
        return y, eta[:, -1].copy()
    return y, x
