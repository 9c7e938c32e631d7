"""Linear elasticity on an FEMesh with scikit-fem: stiffness, mass, gravity, stresses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

G_STANDARD = 9.80665


@dataclass(frozen=True, eq=False)
class Assembled:
    """K (N/m), M (kg) and the basis of an FEMesh; ``order`` 1 or 2."""

    fe: object
    basis: object
    K: object
    M: object
    order: int


def assemble(fe, order: int = 1) -> Assembled:
    """Stiffness and consistent mass matrices with the parts' materials: scikit-fem's
    basis and quadrature, every element's matrix in batched products
    (:mod:`mixervib.fem.element_matrices`, equal to scikit-fem's ``asm`` to 1e-15)."""
    from skfem import Basis, ElementTetP0, ElementTetP1, ElementTetP2, ElementVector

    from mixervib.fem.element_matrices import assemble_global, element_matrices

    elem = {1: ElementTetP1(), 2: ElementTetP2()}[order]
    basis = Basis(fe.mesh, ElementVector(elem))
    b0 = basis.with_element(ElementTetP0())
    E, nu, rho = (np.asarray(b0.interpolate(fe.element_field(a))) for a in ("E", "nu", "rho"))
    K, M = assemble_global(basis, *element_matrices(basis, E, nu, rho))
    return Assembled(fe, basis, K, M, order)


def gravity_load(a: Assembled, g: float = G_STANDARD) -> np.ndarray:
    """Nodal forces of the weight, -rho g in z, N (the consistent mass times -g e_z)."""
    r = np.zeros(a.K.shape[0])
    r[a.basis.nodal_dofs[2]] = 1.0
    if a.order == 2:
        r[a.basis.facet_dofs[2]] = 1.0
        r[a.basis.edge_dofs[2]] = 1.0
    return -g * (a.M @ r)


def translation(a: Assembled, axis: int) -> np.ndarray:
    """The rigid translation along ``axis`` (0 x, 1 y, 2 z) as a DOF vector."""
    r = np.zeros(a.K.shape[0])
    for dofs in _dof_sets(a):
        r[dofs[axis]] = 1.0
    return r


def rotation_about_y(a: Assembled, x0: float = 0.0, z0: float = 0.0) -> np.ndarray:
    """Rigid rotation about the lateral axis through (x0, z0), nose-up positive.

    A point at (x, z) moves by u_x = (z - z0) theta... with theta nose-up: u_z = (x - x0)
    theta, u_x = -(z - z0) theta.
    """
    r = np.zeros(a.K.shape[0])
    for dofs, xyz in zip(_dof_sets(a), _dof_points(a), strict=True):
        r[dofs[2]] = xyz[0] - x0
        r[dofs[0]] = -(xyz[2] - z0)
    return r


def _dof_sets(a: Assembled):
    sets = [a.basis.nodal_dofs]
    if a.order == 2:
        sets.append(a.basis.edge_dofs)
    return sets


def _dof_points(a: Assembled):
    m = a.fe.mesh
    pts = [m.p]
    if a.order == 2:
        pts.append(m.p[:, m.edges].mean(axis=1))
    return pts


def dofs_at(a: Assembled, where, axes=(0, 1, 2)) -> np.ndarray:
    """DOFs along ``axes`` of the nodes (and, for order 2, edge midpoints) where
    ``where(x)`` is true, ``x`` the (3, n) coordinates."""
    out = []
    for dofs, pts in zip(_dof_sets(a), _dof_points(a), strict=True):
        sel = np.flatnonzero(where(pts))
        out += [dofs[ax][sel] for ax in axes]
    return np.unique(np.concatenate(out)) if out else np.zeros(0, dtype=int)


def von_mises(a: Assembled, u: np.ndarray) -> np.ndarray:
    """Von Mises stress per element (Pa), averaged over the element's quadrature points."""
    from skfem import ElementTetP0

    b0 = a.basis.with_element(ElementTetP0())
    E, nu = (np.asarray(b0.interpolate(a.fe.element_field(k))) for k in ("E", "nu"))
    grad = a.basis.interpolate(u).grad  # (3, 3, nelems, nqp)
    eps = 0.5 * (grad + grad.transpose(1, 0, 2, 3))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
    s = 2 * mu * eps
    for i in range(3):
        s[i, i] += lam * tr
    vm = np.sqrt(0.5 * ((s[0, 0] - s[1, 1]) ** 2 + (s[1, 1] - s[2, 2]) ** 2
                        + (s[2, 2] - s[0, 0]) ** 2)
                 + 3 * (s[0, 1] ** 2 + s[1, 2] ** 2 + s[0, 2] ** 2))
    return vm.mean(axis=1)


def stress_component(a: Assembled, u: np.ndarray, i: int, j: int) -> np.ndarray:
    """Stress sigma_ij per element (Pa), quadrature-point average."""
    from skfem import ElementTetP0

    b0 = a.basis.with_element(ElementTetP0())
    E, nu = (np.asarray(b0.interpolate(a.fe.element_field(k))) for k in ("E", "nu"))
    grad = a.basis.interpolate(u).grad
    eps = 0.5 * (grad + grad.transpose(1, 0, 2, 3))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
    s = 2 * mu * eps[i, j] + (lam * tr if i == j else 0.0)
    return s.mean(axis=1)


def solve_static(a: Assembled, f: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Displacements (m) under ``f`` with the DOFs ``fixed`` held at zero (the sparse SPD
    solver of :mod:`mixervib.fem.solver`)."""
    from mixervib.fem.solver import Factor

    free = np.setdiff1d(np.arange(a.K.shape[0]), fixed)
    u = np.zeros(a.K.shape[0])
    u[free] = Factor(a.K[free][:, free]).solve(f[free])
    return u


def solve_modes(a: Assembled, fixed: np.ndarray, n: int = 10, shift: float = -1.0):
    """The ``n`` lowest modes: omega (rad/s) and mass-normalised shapes (full DOF vectors).

    Shift-invert Lanczos (``scipy.sparse.linalg.eigsh``) on the constrained generalised
    problem K phi = omega^2 M phi, shifted by ``shift`` (rad/s)^2 below zero so that
    rigid-body modes (K singular) factorise too; K - shift M factored once by the sparse SPD
    solver (:mod:`mixervib.fem.solver`) and its factor used at every Lanczos step. The
    Lanczos start vector is seeded, so that the same model gives the same modes to the
    last digit (ARPACK's own random start moved them by up to 1e-9 from run to run).
    """
    from scipy.sparse.linalg import LinearOperator, eigsh

    from mixervib.fem.solver import Factor

    free = np.setdiff1d(np.arange(a.K.shape[0]), fixed)
    Kf = a.K[free][:, free]
    Mf = a.M[free][:, free]
    factor = Factor((Kf - shift * Mf).tocsr())
    op = LinearOperator(Kf.shape, matvec=factor.solve, dtype=float)
    v0 = np.random.default_rng(0).standard_normal(Kf.shape[0])
    lam, vec = eigsh(Kf, k=n, M=Mf, sigma=shift, which="LM", v0=v0, OPinv=op)
    order = np.argsort(lam)
    lam, vec = lam[order], vec[:, order]
    shapes = np.zeros((a.K.shape[0], n))
    shapes[free] = vec
    return np.sqrt(np.clip(lam, 0, None)), shapes
