"""The first-order form of a second-order model: one builder, for one system or a stack.

From M q'' + C q' + K q = F0 u + F1 u' and y = Yq q + Yv q' + Ya q'' + Y0 u + Y1 u', the
states are x = [q, w] with w = q' - E u and E = M^-1 F1 (the shift removes u' from the
state equation; a tyre damper is driven by the road's velocity):

    x' = A x + B u,    y = Cy x + D u + D_dot u'

    A = [[0, I], [-M^-1 K, -M^-1 C]],   B = [E; M^-1 (F0 - C E)],
    Cy = [Yq - Ya M^-1 K, Yv - Ya M^-1 C],   D = Yv E + Ya M^-1 (F0 - C E) + Y0,
    D_dot = Ya M^-1 F1 + Y1.

Every array may carry leading dimensions (a stack of variants): the same expressions run
on (n_variants, rows, cols) arrays, so the single system, the batched variants and the
study's chunks are built by this one function.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class FirstOrder(NamedTuple):
    """``A, B, C, D, D_dot`` of the first-order form (see the module docstring)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    D_dot: np.ndarray


def state_matrix(M, C, K, Minv=None) -> np.ndarray:
    """A = [[0, I], [-M^-1 K, -M^-1 C]] for (..., n, n) arrays."""
    Minv = np.linalg.inv(M) if Minv is None else Minv
    n = M.shape[-1]
    A = np.zeros(M.shape[:-2] + (2 * n, 2 * n))
    A[..., :n, n:] = np.eye(n)
    A[..., n:, :n] = -Minv @ K
    A[..., n:, n:] = -Minv @ C
    return A


def mass_reduced(K, M) -> tuple[np.ndarray, np.ndarray]:
    """(S, L^-1) with M = L L' (Cholesky) and S = L^-1 K L^-T, for (..., n, n) arrays: the
    symmetric standard problem S y = lambda y whose eigenvalues are those of
    K phi = lambda M phi, with phi = L^-T y M-orthonormal (LAPACK's sygvd reduces the same
    way). The modes of one system and of a stack of variants both use it."""
    Linv = np.linalg.inv(np.linalg.cholesky(M))
    return Linv @ K @ np.swapaxes(Linv, -1, -2), Linv


def first_order(M, C, K, F0, F1=None, Yq=None, Yv=None, Ya=None, Y0=None,
                Y1=None) -> FirstOrder:
    """The first-order form of a (stack of) second-order model(s).

    ``F1`` (the inputs' derivative, tyre dampers) and ``Y1`` may be None (zero); the output
    maps ``Yq, Yv, Ya, Y0`` may be None for a model without outputs.
    """
    n = M.shape[-1]
    m = F0.shape[-1]
    lead = M.shape[:-2]
    Minv = np.linalg.inv(M)
    F1 = np.zeros(lead + (n, m)) if F1 is None else F1
    E = Minv @ F1
    Bw = Minv @ (F0 - C @ E)
    A = state_matrix(M, C, K, Minv)
    B = np.concatenate([E, Bw], axis=-2)
    if Yq is None:
        z = np.zeros(lead + (0, 2 * n))
        return FirstOrder(A, B, z, np.zeros(lead + (0, m)), np.zeros(lead + (0, m)))
    Cy = np.concatenate([Yq - Ya @ Minv @ K, Yv - Ya @ Minv @ C], axis=-1)
    D = Yv @ E + Ya @ Bw + Y0
    D_dot = Ya @ Minv @ F1 + (0.0 if Y1 is None else Y1)
    return FirstOrder(A, B, Cy, D, np.broadcast_to(D_dot, D.shape).copy())
