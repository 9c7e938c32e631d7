"""The switched integrator's quiet steps: many sample steps in one mode until an element's
threshold is crossed.

Between events every step is x <- Phi x + G0 w_a + G1 w_b (the mode's exact first-order
hold) followed by each element's guard on z = [x; u_k; slope; 1]. The guards of a mode
are rows of z with a type:

- 0: r0 . z >= 0 (a tyre's or stop's force while it acts; a slipping slider's rate; a
  saturated actuator's push),
- 1: -min(r0 . z, r1 . z) >= 0 (a contact that does not act),
- 2: lo <= r0 . z <= hi (a damper's velocity in its interval),
- 3: lo - |r0 . z| >= 0 (a stuck slider's force, a free actuator's force, within lo),
- -1: none (an element that never changes).

Their values: :func:`mixervib.linear.kernels.events.guard_of`, the one definition. The
loop returns the first step whose end crosses a guard (not taken: the event search of
:mod:`mixervib.linear.kernels.events` locates the event inside it), or the end of the
record. The compiled loop and its numpy twin take the same arrays and give the same
steps (tested).
"""

from __future__ import annotations

import numpy as np

from mixervib.linear.kernels._numba import njit
from mixervib.linear.kernels.events import _value


def _quiet_steps(phi, g0, g1, x, u, dt, k0, types, r0, r1, lo, hi, X):  # pragma: no cover
    n_x, m, n_steps = phi.shape[0], u.shape[0], u.shape[1]
    nw = 2 * m + 1
    wa = np.empty(nw)
    wb = np.empty(nw)
    xn = np.empty(n_x)
    for k in range(k0, n_steps):
        for i in range(m):
            s = (u[i, k] - u[i, k - 1]) / dt
            wa[i] = u[i, k - 1]
            wb[i] = u[i, k]
            wa[m + i] = s
            wb[m + i] = s
        wa[nw - 1] = 1.0
        wb[nw - 1] = 1.0
        for i in range(n_x):
            acc = 0.0
            for j in range(n_x):
                acc += phi[i, j] * x[j]
            for j in range(nw):
                acc += g0[i, j] * wa[j] + g1[i, j] * wb[j]
            xn[i] = acc
        for e in range(types.shape[0]):
            t = types[e]
            if t < 0:
                continue
            a = 0.0
            b = 0.0
            for i in range(n_x):
                a += r0[e, i] * xn[i]
                b += r1[e, i] * xn[i]
            for j in range(nw):
                a += r0[e, n_x + j] * wb[j]
                b += r1[e, n_x + j] * wb[j]
            if _value(t, a, b, lo[e], hi[e]) < 0.0:
                return k
        for i in range(n_x):
            x[i] = xn[i]
            X[i, k] = xn[i]
    return n_steps


quiet_steps_compiled = (njit(cache=True, nogil=True, error_model="numpy")(_quiet_steps)
                        if njit is not None else None)


def guard_values(types, r0, r1, lo, hi, z) -> np.ndarray:
    """Every guard's value at z (inf where an element has none)."""
    a, b = r0 @ z, r1 @ z
    with np.errstate(invalid="ignore"):
        return np.select([types == 0, types == 1, types == 2, types == 3],
                         [a, -np.minimum(a, b), np.minimum(a - lo, hi - a), lo - np.abs(a)],
                         default=np.inf)


def quiet_steps_numpy(phi, g0, g1, x, u, dt, k0, types, r0, r1, lo, hi, X):
    """The same steps with numpy's products, one step at a time."""
    m, n_steps = u.shape
    for k in range(k0, n_steps):
        s = (u[:, k] - u[:, k - 1]) / dt
        wa = np.concatenate([u[:, k - 1], s, [1.0]])
        wb = np.concatenate([u[:, k], s, [1.0]])
        xn = phi @ x + g0 @ wa + g1 @ wb
        if np.any(guard_values(types, r0, r1, lo, hi, np.concatenate([xn, wb])) < 0.0):
            return k
        x[:] = xn
        X[:, k] = xn
    return n_steps
