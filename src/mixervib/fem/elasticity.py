"""Linear elasticity on an FEMesh with scikit-fem: stiffness, mass, gravity, stresses."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mixervib.errors import AnalysisInputError
from mixervib.fem.mesh import check_elements

G_STANDARD = 9.80665
MODAL_SHIFT = -1.0
"""(rad/s)^2: the modes' shift-invert factors K - shift M, which also factorises where K is
singular (rigid-body modes), and the static solve is preconditioned with the same factor."""
STATIC_MAX_ITERATIONS = 200


@dataclass(frozen=True, eq=False)
class Assembled:
    """K (N/m), M (kg) and the basis of an FEMesh; ``order`` 1 or 2."""

    fe: object
    basis: object
    K: object
    M: object
    order: int
    factors: dict = field(default_factory=dict, repr=False)
    """(fixed DOFs, shift) -> (free DOFs, K_ff, M_ff, factor of K_ff - shift M_ff): one
    factorisation for the static solve and the modes of the same supports."""


def assemble(fe, order: int = 1) -> Assembled:
    """Stiffness and consistent mass matrices with the parts' materials, equal to
    scikit-fem's ``asm`` to rounding (:mod:`mixervib.fem.element_matrices`): linear
    tetrahedra's element matrices in closed form (their gradients are constant), quadratic
    ones' on scikit-fem's basis and quadrature in batched products. The linear basis
    carries one quadrature point, which its constant gradients and stresses need (the
    default four made a third of the assembly's time)."""
    from skfem import Basis, ElementTetP0, ElementTetP1, ElementTetP2, ElementVector

    from mixervib.fem.element_matrices import (
        assemble_global,
        element_matrices,
        p1_element_matrices,
    )

    if isinstance(order, bool) or order not in (1, 2):
        raise AnalysisInputError(f"order = {order!r}; accepted: 1 (linear tetrahedra) or 2 "
                                 "(quadratic)")
    check_elements(fe.n_elements, order, "the FE model")
    if order == 1:
        basis = Basis(fe.mesh, ElementVector(ElementTetP1()), intorder=1)
        E, nu, rho = (np.asarray(fe.element_field(a), float) for a in ("E", "nu", "rho"))
        K, M = assemble_global(basis, *p1_element_matrices(fe.mesh.p, fe.mesh.t, E, nu, rho))
        return Assembled(fe, basis, K, M, order)
    basis = Basis(fe.mesh, ElementVector(ElementTetP2()))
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


def constrained(a: Assembled, fixed: np.ndarray, shift: float = MODAL_SHIFT):
    """(free DOFs, K_ff, M_ff, factor of K_ff - shift M_ff) with the DOFs ``fixed`` held at
    zero: factored once by the sparse SPD solver (:mod:`mixervib.fem.solver`) and kept on
    ``a`` for every later solve with the same supports."""
    from mixervib.fem.solver import Factor

    fixed = np.unique(np.asarray(fixed, dtype=np.int64))
    key = (fixed.tobytes(), float(shift))
    if key not in a.factors:
        free = np.setdiff1d(np.arange(a.K.shape[0]), fixed)
        Kf = a.K[free][:, free].tocsr()
        Mf = a.M[free][:, free].tocsr()
        a.factors[key] = (free, Kf, Mf, Factor((Kf - shift * Mf).tocsr()))
    return a.factors[key]


def solve_static(a: Assembled, f: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Displacements (m) under ``f`` with the DOFs ``fixed`` held at zero.

    Conjugate gradients on K_ff u = f_ff preconditioned with the modes' factor of
    K_ff - shift M_ff (:func:`constrained`), so that a static solve and the modes of the
    same supports share one factorisation: the preconditioned operator's eigenvalues are
    w^2 / (w^2 - shift), within 1 % of 1 for the supported truck (lowest w^2 ~ 100-300), and
    a few iterations reach rounding. It stops when an update no longer changes u by more
    than rounding; where it does not get there (a support that leaves K_ff nearly singular)
    K_ff is factored itself.
    """
    from mixervib.fem.solver import Factor

    free, Kf, _, factor = constrained(a, fixed)
    b = np.asarray(f, dtype=float)[free]
    u = np.zeros(a.K.shape[0])
    x = _preconditioned_cg(Kf, b, factor.solve)
    u[free] = x if x is not None else Factor(Kf).solve(b)
    return u


def _preconditioned_cg(A, b, precondition, tol: float = 4e-16):
    """x with A x = b by conjugate gradients, ``precondition`` applying an approximate
    A^-1; None when ||dx|| <= tol ||x|| is not reached in :data:`STATIC_MAX_ITERATIONS`,
    or A is not positive definite along a search direction (supports that leave K_ff
    singular), or a step is not finite."""
    x = precondition(b)
    r = b - A @ x
    z = precondition(r)
    p, rz = z, float(r @ z)
    for _ in range(STATIC_MAX_ITERATIONS):
        if rz == 0.0:
            return x
        Ap = A @ p
        pAp = float(p @ Ap)
        if not pAp > 0.0:
            return None
        alpha = rz / pAp
        dx = alpha * p
        x = x + dx
        step = float(np.max(np.abs(dx)))
        if not np.isfinite(step):
            return None
        if step <= tol * np.max(np.abs(x)):
            return x
        r = r - alpha * Ap
        z = precondition(r)
        rz, rz_old = float(r @ z), rz
        p = z + (rz / rz_old) * p
    return None


def solve_modes(a: Assembled, fixed: np.ndarray, n: int = 10, shift: float = MODAL_SHIFT):
    """The ``n`` lowest modes: omega (rad/s) and mass-normalised shapes (full DOF vectors).

    Shift-invert Lanczos (``scipy.sparse.linalg.eigsh``) on the constrained generalised
    problem K phi = omega^2 M phi, shifted by ``shift`` (rad/s)^2 below zero so that
    rigid-body modes (K singular) factorise too; K - shift M factored once
    (:func:`constrained`, shared with the static solve of the same supports) and its factor
    used at every Lanczos step. The Lanczos start vector is seeded, so that the same model
    gives the same modes to the last digit (ARPACK's own random start moved them by up to
    1e-9 from run to run).

    Where a mode's residual ||K phi - omega^2 M phi|| / ||K phi|| passes
    :data:`MODAL_RESIDUAL_LIMIT` the modes are solved again with the shift at half the
    lowest elastic eigenvalue, on a factor of their own: with rigid-body modes the factor
    at the small shift has a condition number of lambda_max / |shift| (1e11 for NAFEMS
    FV52, whose bending modes then had residuals of 1e-4 and were off by up to 2.9e-6;
    after the second solve 1e-12, docs/performance.md).
    """
    from mixervib.fem.solver import Factor

    free, Kf, Mf, factor = constrained(a, fixed, shift)
    lam, vec = _lanczos(Kf, Mf, factor, shift, n)
    elastic = lam > RIGID_FRACTION * np.abs(lam).max()
    if elastic.any() and _residuals(Kf, Mf, lam, vec)[elastic].max() > MODAL_RESIDUAL_LIMIT:
        second = -0.5 * float(lam[elastic].min())
        refined = Factor((Kf - second * Mf).tocsr())
        try:
            lam, vec = _lanczos(Kf, Mf, refined, second, n)
        finally:
            refined.free()
    shapes = np.zeros((a.K.shape[0], n))
    shapes[free] = vec
    return np.sqrt(np.clip(lam, 0, None)), shapes


MODAL_RESIDUAL_LIMIT = 1e-6
"""A mode's relative residual above which :func:`solve_modes` solves again (the supported
FE truck's modes: 2e-10 to 1.3e-7 at any shift from -1 to -100, which agree to 3e-9)."""
RIGID_FRACTION = 1e-6
"""Eigenvalues below this fraction of the largest one found are rigid-body modes (zero up to
the solve's rounding), not the lowest elastic one that sets the second shift."""


def _lanczos(Kf, Mf, factor, shift: float, n: int):
    """The ``n`` eigenpairs of (K_ff, M_ff) nearest ``shift``, ascending, by shift-invert
    Lanczos on ``factor`` (of K_ff - shift M_ff) from the seeded start vector."""
    from scipy.sparse.linalg import LinearOperator, eigsh

    op = LinearOperator(Kf.shape, matvec=factor.solve, dtype=float)
    v0 = np.random.default_rng(0).standard_normal(Kf.shape[0])
    lam, vec = eigsh(Kf, k=n, M=Mf, sigma=shift, which="LM", v0=v0, OPinv=op)
    order = np.argsort(lam)
    return lam[order], vec[:, order]


def _residuals(Kf, Mf, lam, vec) -> np.ndarray:
    """||K phi - lambda M phi|| / ||K phi|| of each mode (meaningless for a rigid-body mode,
    whose K phi is rounding: the caller leaves those out)."""
    K_phi, M_phi = Kf @ vec, Mf @ vec
    num = np.linalg.norm(K_phi - M_phi * lam, axis=0)
    den = np.linalg.norm(K_phi, axis=0)
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
