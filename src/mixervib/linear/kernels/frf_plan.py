"""The plan of the second-order FRF kernel's Givens QR (:mod:`givens`): which rotations
it takes, the columns each one meets, R's nonzeros for the back substitution, and the
order of the unknowns with the least of that work. Structure only (boolean patterns),
made once per model and selection and kept."""

from __future__ import annotations

import functools

import numpy as np


def givens_pattern(pattern: np.ndarray) -> np.ndarray:
    """The (column, row) pairs of the Givens QR sequence of a matrix whose structural
    nonzeros are ``pattern`` (n, n) that meet a nonzero (fill-in included); the others
    are identities and are skipped. Shape (n_rotations, 2), int64."""
    plan = givens_plan(pattern, np.zeros((np.shape(pattern)[0], 0), dtype=bool))
    return np.stack([plan[0], plan[1]], axis=1)


def givens_plan(pattern: np.ndarray, rhs_pattern: np.ndarray) -> tuple[np.ndarray, ...]:
    """The kernel's Givens QR of a matrix whose structural nonzeros are ``pattern``
    (n, n), with right-hand sides whose structural nonzeros are ``rhs_pattern`` (n, b):
    eight read-only int64 arrays, kept per pattern (a model's every frequency response
    asks for the same plan).

    - ``rot_c``, ``rot_r``: the rotations (column, row) that meet a nonzero, fill-in
      included; the others are identities and are skipped.
    - ``z_start``, ``z_cols``: rotation e's columns of the matrix right of its pivot
      where either row is nonzero (``z_cols[z_start[e]:z_start[e + 1]]``).
    - ``x_start``, ``x_cols``: the same for the right-hand sides' columns.
    - ``r_start``, ``r_cols``: the triangle R's nonzeros right of the diagonal, row by row.

    A column skipped is zero in both rows, and a rotation leaves it zero: the plan
    changes no number, only the work (the 8x4's 12 x 12 solve in its own order of DOFs:
    142 of 192 matrix columns rotated, 146 of 240 right-hand-side columns, 53 of 66
    entries of R; :func:`givens_order` then lowers each)."""
    nz = np.array(pattern, dtype=bool)
    rhs = np.array(rhs_pattern, dtype=bool).reshape(nz.shape[0], -1)
    return _plan(nz.shape[0], rhs.shape[1], nz.tobytes(), rhs.tobytes())


@functools.lru_cache(maxsize=64)
def _plan(n: int, b: int, bits: bytes, rhs_bits: bytes) -> tuple[np.ndarray, ...]:
    nz = np.frombuffer(bits, dtype=bool).reshape(n, n).copy()
    x = np.frombuffer(rhs_bits, dtype=bool).reshape(n, b).copy()
    rot, zc, xc = [], [], []
    for c in range(n):
        for r in range(c + 1, n):
            if nz[r, c]:
                rot.append((c, r))
                nz[c, c:] |= nz[r, c:]
                nz[r, c:] = nz[c, c:]
                nz[r, c] = False
                x[c] |= x[r]
                x[r] = x[c]
                zc.append(np.flatnonzero(nz[c, c + 1:]) + c + 1)
                xc.append(np.flatnonzero(x[c]))
    rows = [np.flatnonzero(nz[c, c + 1:]) + c + 1 for c in range(n)]
    pairs = np.array(rot, dtype=np.int64).reshape(-1, 2)
    out = (pairs[:, 0].copy(), pairs[:, 1].copy(), *_csr(zc), *_csr(xc), *_csr(rows))
    for a in out:
        a.flags.writeable = False
    return out


def givens_order(pattern: np.ndarray, rhs_pattern: np.ndarray) -> np.ndarray:
    """An order of the unknowns for the Givens QR of a matrix with structural nonzeros
    ``pattern`` (n, n, symmetric) and right-hand sides ``rhs_pattern`` (n, b): the
    greedy minimum-degree order (the unknown with the fewest neighbours first, its
    neighbours then joined), or the given order where that is no more work. A different
    order changes the rounding, not the solution, and the rotations' fill-in: the 8x4's
    solve takes 21 rotations instead of 30, 83 matrix columns instead of 142, 94
    right-hand-side columns instead of 146, and 44 entries of R instead of 53."""
    nz = np.array(pattern, dtype=bool)
    nz |= nz.T
    rhs = np.array(rhs_pattern, dtype=bool).reshape(nz.shape[0], -1)
    n = nz.shape[0]
    joined, left, order = nz.copy(), list(range(n)), []
    while left:
        k = min(left, key=lambda i: (int(joined[i, left].sum()), i))
        near = [j for j in left if joined[k, j] and j != k]
        joined[np.ix_(near, near)] = True
        order.append(k)
        left.remove(k)
    p = np.array(order, dtype=np.int64)
    natural = np.arange(n, dtype=np.int64)
    return p if _work(nz[np.ix_(p, p)], rhs[p]) < _work(nz, rhs) else natural


def _work(nz: np.ndarray, rhs: np.ndarray) -> int:
    """The plan's work: the columns its rotations take, and R's entries times the
    right-hand sides in the back substitution."""
    plan = givens_plan(nz, rhs)
    return len(plan[0]) + len(plan[3]) + len(plan[5]) + len(plan[7]) * max(1, rhs.shape[1])


def _csr(lists: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    start = np.zeros(len(lists) + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(v) for v in lists])
    cols = np.concatenate(lists).astype(np.int64) if lists else np.zeros(0, np.int64)
    return start, cols
