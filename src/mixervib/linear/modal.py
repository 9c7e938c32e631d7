"""Modal analysis: undamped (generalised symmetric eigenproblem) and damped (complex)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mixervib.display import Result, esc, fmt
from mixervib.errors import lookup
from mixervib.linear.engine import mass_reduced, state_matrix
from mixervib.lumped.assembly import SecondOrderModel
from mixervib.plotting.modes import mode_shapes


def best_pairs(score: np.ndarray):
    """(rows, columns) pairing each row with a column (or each column with a row, whichever
    are fewer) for the largest total ``score``, sorted by row: the Hungarian method with
    potentials (O(n^2 m), a few milliseconds for a vehicle's 40 modes). The same optimum as
    ``scipy.optimize.linear_sum_assignment(-score)`` (tested), without importing scipy:
    ``mixervib modes`` starts without it (issue 16's cold start)."""
    score = np.asarray(score, dtype=float)
    if score.size == 0 or not np.all(np.isfinite(score)):
        raise ValueError(f"best_pairs needs a finite, non-empty score; got shape {score.shape}")
    if score.shape[0] > score.shape[1]:
        cols, rows = best_pairs(score.T)
        order = np.argsort(rows)
        return rows[order], cols[order]
    col_of = _min_cost_assignment(score.max() - score)
    return np.arange(score.shape[0]), col_of


def _min_cost_assignment(cost: np.ndarray) -> np.ndarray:
    """The column of each row (rows <= columns) of the least total ``cost``: shortest
    augmenting paths with row and column potentials, one row added at a time."""
    n, m = cost.shape
    u, v = np.zeros(n + 1), np.zeros(m + 1)
    owner = np.zeros(m + 1, dtype=int)  # the row (from 1) of each column (from 1), 0: free
    way = np.zeros(m + 1, dtype=int)
    for i in range(1, n + 1):
        owner[0], j0 = i, 0
        dist = np.full(m + 1, np.inf)
        used = np.zeros(m + 1, dtype=bool)
        while owner[j0] != 0:
            used[j0] = True
            free = ~used[1:]
            reduced = cost[owner[j0] - 1] - u[owner[j0]] - v[1:]
            better = free & (reduced < dist[1:])
            dist[1:][better] = reduced[better]
            way[1:][better] = j0
            j1 = int(np.argmin(np.where(free, dist[1:], np.inf))) + 1
            delta = dist[j1]
            done = np.flatnonzero(used)
            u[owner[done]] += delta
            v[done] -= delta
            dist[1:][free] -= delta
            j0 = j1
        while j0:  # flip the augmenting path
            j1 = way[j0]
            owner[j0] = owner[j1]
            j0 = j1
    col_of = np.empty(n, dtype=int)
    taken = np.flatnonzero(owner[1:])
    col_of[owner[1:][taken] - 1] = taken
    return col_of


def generalized_eigh(K: np.ndarray, M: np.ndarray):
    """Eigenvalues (ascending) and M-orthonormal eigenvectors of K phi = lambda M phi, K
    symmetric, M symmetric positive definite: the standard problem of
    :func:`~mixervib.linear.engine.mass_reduced` by numpy's eigh, so that the modes need no
    scipy (the same values as ``scipy.linalg.eigh(K, M)`` to 1e-13, tested). Stacks of
    (..., n, n) matrices give stacks of both."""
    S, Linv = mass_reduced(K, M)
    lam, y = np.linalg.eigh(0.5 * (S + np.swapaxes(S, -1, -2)))
    return lam, np.swapaxes(Linv, -1, -2) @ y


def energy_fractions(phi: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Kinetic-energy fraction of each DOF (rows) in each mode (columns) of the shapes
    ``phi``, ``phi_i (M phi)_i / phi^T M phi``; each column sums to 1 (stacks allowed)."""
    kinetic = phi * (M @ phi)
    return kinetic / kinetic.sum(axis=-2, keepdims=True)


def mac(phi_a, phi_b) -> np.ndarray:
    """Modal assurance criterion between two sets of shapes (columns), 0 to 1.

    ``MAC[i, j] = |a_i^H b_j|^2 / ((a_i^H a_i)(b_j^H b_j))``.
    """
    a = np.asarray(phi_a)
    b = np.asarray(phi_b)
    a = a[:, None] if a.ndim == 1 else a
    b = b[:, None] if b.ndim == 1 else b
    if a.shape[0] != b.shape[0]:
        raise ValueError(f"shapes have {a.shape[0]} and {b.shape[0]} DOFs; they must match")
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / den


def weighted_mac(a, b, M) -> np.ndarray:
    """Mass-weighted MAC between the columns of ``a`` and ``b``: ``|a_i^T M b_j|^2 /
    ((a_i^T M a_i)(b_j^T M b_j))``, so that a rotation in rad and a displacement in m count
    by their kinetic energy."""
    num = np.abs(a.T @ M @ b) ** 2
    den = np.outer(np.einsum("ij,ik,kj->j", a, M, a), np.einsum("ij,ik,kj->j", b, M, b))
    return num / den


def _second_order(system) -> SecondOrderModel:
    if isinstance(system, SecondOrderModel):
        return system
    if hasattr(system, "model") and isinstance(system.model, SecondOrderModel):
        return system.model
    so = getattr(system, "second_order", None)
    if isinstance(so, SecondOrderModel):
        return so
    raise TypeError(f"expected a HalfCar, StateSpace or SecondOrderModel, not {system!r}")


@dataclass(frozen=True, eq=False, repr=False)
class ModalResult(Result):
    """Modes of a lumped model, ascending in undamped natural frequency.

    Attributes
    ----------
    dofs : tuple of str
        DOF names, the rows of the shape arrays.
    omega_rad_s : ndarray
        Undamped natural frequencies, rad/s.
    zeta : ndarray
        Damping ratio of each mode, from the damped (complex) eigenvalues.
    poles : ndarray of complex
        The damped eigenvalue of each mode (upper half-plane; for an overdamped
        mode the slower real pole), 1/s.
    omega_n_damped_rad_s : ndarray
        |pole| of each damped mode, rad/s (for an overdamped mode sqrt(p1 p2)).
    shapes : ndarray, shape (n_dofs, n_modes)
        Undamped shapes normalised to unit modal mass (phi^T M phi = 1), m/sqrt(kg)
        (rad/sqrt(kg m^2) for the pitch); largest entry positive.
    complex_shapes : ndarray of complex, shape (n_dofs, n_modes)
        Displacement part of the damped eigenvectors, unit norm.
    energy : ndarray, shape (n_dofs, n_modes)
        Kinetic-energy fraction of each DOF in each undamped mode; columns sum to 1.
    """

    dofs: tuple[str, ...]
    omega_rad_s: np.ndarray
    zeta: np.ndarray
    poles: np.ndarray
    omega_n_damped_rad_s: np.ndarray
    shapes: np.ndarray
    complex_shapes: np.ndarray
    energy: np.ndarray
    geometry: dict | None = None

    @property
    def f_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2 * np.pi)

    @property
    def dominant_dofs(self) -> list[str]:
        """For each mode, the DOF with the largest kinetic-energy fraction."""
        return [self.dofs[k] for k in np.argmax(self.energy, axis=0)]

    def __len__(self) -> int:
        return len(self.omega_rad_s)

    def find(self, dof: str) -> int:
        """Index of the mode in which ``dof`` has its largest energy fraction."""
        return int(np.argmax(self.energy[lookup("DOF", dof, self.dofs)]))

    def headline(self) -> str:
        return (f"{len(self)} modes, {self.omega_rad_s[0]:.4g} to {self.omega_rad_s[-1]:.4g} "
                f"rad/s ({', '.join(self.dominant_dofs)})")

    def summary(self) -> str:
        return self.table()

    def html_table(self):
        rows = []
        for r in range(len(self)):
            top = np.argsort(self.energy[:, r])[::-1][:2]
            rows.append([str(r + 1), fmt(self.omega_rad_s[r], 6), fmt(self.f_hz[r], 5),
                         fmt(self.zeta[r], 4), esc(self.dominant_dofs[r]),
                         esc(", ".join(f"{self.dofs[k]} {self.energy[k, r]:.0%}"
                                       for k in top))])
        return ["mode", "omega (rad/s)", "f (Hz)", "zeta", "dominant DOF", "energy"], rows

    def to_dict(self) -> dict:
        modes = []
        for r in range(len(self)):
            modes.append({
                "index": r + 1,
                "omega_rad_s": float(self.omega_rad_s[r]),
                "f_hz": float(self.f_hz[r]),
                "zeta": float(self.zeta[r]),
                "omega_n_damped_rad_s": float(self.omega_n_damped_rad_s[r]),
                "pole": [float(self.poles[r].real), float(self.poles[r].imag)],
                "dominant_dof": self.dominant_dofs[r],
                "energy": {d: float(e) for d, e in zip(self.dofs, self.energy[:, r],
                                                        strict=True)},
                "shape": {d: float(v) for d, v in zip(self.dofs, self.shapes[:, r],
                                                       strict=True)},
            })
        return {"modes": modes}

    def table(self) -> str:
        """A plain-text table of the modes."""
        head = (f"{'mode':>4} {'omega rad/s':>12} {'f Hz':>9} {'zeta':>8}  "
                f"{'dominant DOF':<12}  energy")
        lines = [head, "-" * len(head)]
        for r in range(len(self)):
            top = np.argsort(self.energy[:, r])[::-1][:2]
            share = ", ".join(f"{self.dofs[k]} {self.energy[k, r]:.0%}" for k in top)
            lines.append(f"{r + 1:>4} {self.omega_rad_s[r]:>12.2f} {self.f_hz[r]:>9.3f} "
                         f"{self.zeta[r]:>8.4f}  {self.dominant_dofs[r]:<12}  {share}")
        return "\n".join(lines)

    def plot(self, ax=None, **kwargs):
        """Mode shapes drawn on the half-car; see :func:`mixervib.plotting.modes.mode_shapes`."""

        return mode_shapes(self, ax=ax, **kwargs)


def modes(system) -> ModalResult:
    """Undamped and damped modes of a lumped model.

    Parameters
    ----------
    system : HalfCar, StateSpace or SecondOrderModel
        The model; M must be positive definite and K positive semi-definite.

    Returns
    -------
    ModalResult
        The undamped modes from ``K phi = omega^2 M phi``, each paired with the
        damped eigenvalue whose eigenvector it matches best (MAC).

    Examples
    --------
    The paper preset's seat mode is its mode 1, at the paper's 73.5 rad/s:

    >>> import mixervib as mv
    >>> m = mv.modes(mv.HalfCar("paper"))
    >>> m.dominant_dofs[0], round(float(m.omega_rad_s[0]), 1)
    ('seat', 73.5)
    """
    so = _second_order(system)
    M, C, K = so.M, so.C, so.K
    lam, phi = generalized_eigh(K, M)
    omega = np.sqrt(np.clip(lam, 0.0, None))
    for r in range(phi.shape[1]):
        if phi[np.argmax(np.abs(phi[:, r])), r] < 0:
            phi[:, r] = -phi[:, r]
    n = len(so.dofs)
    energy = energy_fractions(phi, M)

    ev, vec = np.linalg.eig(state_matrix(M, C, K))
    disp = vec[:n] / np.linalg.norm(vec[:n], axis=0)
    poles = np.zeros(n, dtype=complex)
    wn_d = np.zeros(n)
    zeta = np.zeros(n)
    cshapes = np.zeros((n, n), dtype=complex)

    osc = np.flatnonzero(ev.imag > 1e-9 * np.maximum(1.0, np.abs(ev)))
    matched = set()
    if osc.size:
        rows, cols = best_pairs(mac(phi, disp[:, osc]))
        for r, c in zip(rows, cols, strict=True):
            p = ev[osc[c]]
            poles[r], wn_d[r], zeta[r] = p, abs(p), -p.real / abs(p)
            cshapes[:, r] = disp[:, osc[c]]
            matched.add(r)
    real = [k for k in range(2 * n) if abs(ev[k].imag) <= 1e-9 * max(1.0, abs(ev[k]))]
    for r in [r for r in range(n) if r not in matched]:
        # overdamped: the two real poles whose shapes look most like this mode
        ranked = sorted(real, key=lambda k: -mac(phi[:, r], disp[:, k])[0, 0])
        if len(ranked) >= 2:
            p1, p2 = ev[ranked[0]].real, ev[ranked[1]].real
            real = [k for k in real if k not in ranked[:2]]
            wn = np.sqrt(p1 * p2) if p1 * p2 > 0 else 0.0
            poles[r] = max(p1, p2)
            wn_d[r] = wn
            zeta[r] = -(p1 + p2) / (2 * wn) if wn > 0 else np.inf
            cshapes[:, r] = disp[:, ranked[0]]
        else:  # should not happen for M > 0; fall back to the modal damping estimate
            zeta[r] = float(phi[:, r] @ C @ phi[:, r]) / (2 * omega[r]) if omega[r] else np.inf
            wn_d[r] = omega[r]
    geometry = system.geometry() if hasattr(system, "geometry") else None
    return ModalResult(tuple(so.dofs), omega, zeta, poles, wn_d, phi, cshapes, energy,
                       geometry)
