"""Isotropic elasticity's stiffness and consistent mass, every element's matrix at once.

scikit-fem's ``asm`` evaluates a bilinear form once per pair of local basis functions
(144 pairs for vector P1 tetrahedra, 900 for P2), each on arrays of every element's
quadrature points. Here the same integrals, on the same basis and quadrature (scikit-fem's
``Basis``: its functions' values and gradients and its ``dx``), are taken for all pairs in
one batched matrix product per block of elements:

- stiffness: K_e = sum over quadrature points of dx (2 mu B' W B + lambda t t'), B the
  strains (xx, yy, zz, 2xy, 2yz, 2xz) of the local functions, W = diag(1, 1, 1, 1/2, 1/2,
  1/2), t their divergences; the form 2 mu eps(u):eps(v) + lambda tr eps(u) tr eps(v);
- mass: M_e = sum of dx rho v_i . v_j.

Linear tetrahedra need no quadrature: their gradients are constant, and
:func:`p1_element_matrices` writes both integrals in closed form (what ``assemble`` uses
for order 1; 0.46-0.52 s for the default truck's K and M with the global sum, against
0.95-1.23 s on the basis's four quadrature points).

The element matrices are then summed into the global ones by their DOFs, as ``asm`` does
(tested against it to 1e-12).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import bsr_matrix

BLOCK = 2048  # elements per block: the block's arrays stay within a few tens of MB


def _strains(grads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, t) from the gradients (local, 3, 3, elements, points): B (local, 6, elements,
    points), its shear rows times sqrt(1/2) (so that B'B carries W), and the divergences t
    (local, elements, points)."""
    g = grads
    h = np.sqrt(0.5)
    B = np.stack([g[:, 0, 0], g[:, 1, 1], g[:, 2, 2], h * (g[:, 0, 1] + g[:, 1, 0]),
                  h * (g[:, 1, 2] + g[:, 2, 1]), h * (g[:, 0, 2] + g[:, 2, 0])], axis=1)
    t = g[:, 0, 0] + g[:, 1, 1] + g[:, 2, 2]
    return B, t


def element_matrices(basis, E: np.ndarray, nu: np.ndarray, rho: np.ndarray):
    """(K_e, M_e), each (elements, local, local): ``E`` (Pa), ``nu``, ``rho`` (kg/m^3) at
    the quadrature points (elements, points), as the basis interpolates them."""
    n_el, n_loc = basis.dx.shape[0], len(basis.basis)
    Ke = np.empty((n_el, n_loc, n_loc))
    Me = np.empty((n_el, n_loc, n_loc))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    for lo in range(0, n_el, BLOCK):
        sl = slice(lo, min(lo + BLOCK, n_el))
        dx, n = basis.dx[sl], sl.stop - sl.start  # (the weights may be negative: no sqrt)
        grads = np.stack([f[0].grad[:, :, sl] for f in basis.basis])  # (loc, 3, 3, e, q)
        B, t = _strains(grads)  # (loc, 6, e, q), (loc, e, q)
        Bf = B.transpose(2, 0, 1, 3).reshape(n, n_loc, -1)
        Bg = (B * (2 * mu[sl] * dx)).transpose(2, 0, 1, 3).reshape(n, n_loc, -1)
        tf, tg = t.transpose(1, 0, 2), (t * (lam[sl] * dx)).transpose(1, 0, 2)
        Ke[sl] = Bf @ Bg.transpose(0, 2, 1) + tf @ tg.transpose(0, 2, 1)
        vals = np.stack([np.asarray(f[0])[:, sl] for f in basis.basis])  # (loc, 3, e, q)
        Vf = vals.transpose(2, 0, 1, 3).reshape(n, n_loc, -1)
        Vg = (vals * (rho[sl] * dx)).transpose(2, 0, 1, 3).reshape(n, n_loc, -1)
        Me[sl] = Vf @ Vg.transpose(0, 2, 1)
    return Ke, Me


P1_GRADIENTS = np.array([[-1.0, -1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                         [0.0, 0.0, 1.0]])  # the linear tetrahedron's on the reference one


def p1_element_matrices(points: np.ndarray, tets: np.ndarray, E: np.ndarray, nu: np.ndarray,
                        rho: np.ndarray):
    """(K_e, M_e), each (elements, 12, 12), of vector linear tetrahedra in closed form:
    ``points`` (3, nodes; m), ``tets`` (4, elements), ``E`` (Pa), ``nu``, ``rho`` (kg/m^3)
    per element. A linear tetrahedron's gradients g_a are constant, so
    K_e[3a+i, 3b+j] = V (lambda g_ai g_bj + mu g_aj g_bi + mu delta_ij g_a . g_b) and the
    consistent mass M_e[3a+i, 3b+j] = rho V (1 + delta_ab) / 20 delta_ij, V the volume: the
    integrals that :func:`element_matrices` takes by quadrature, exactly (equal to
    scikit-fem's ``asm`` to rounding, tested), with no basis evaluated at quadrature points.
    Local DOFs as scikit-fem numbers them (the x, y, z of each vertex in turn). Taken
    :data:`BLOCK` elements at a time, so that the temporaries stay small."""
    n = tets.shape[1]
    Ke, Me = np.empty((n, 12, 12)), np.empty((n, 12, 12))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    eye = np.eye(3)[None, None, :, None, :]  # delta_ij
    for lo in range(0, n, BLOCK):
        sl = slice(lo, min(lo + BLOCK, n))
        X = points[:, tets[:, sl]]  # (3, 4, elements)
        J = (X[:, 1:] - X[:, :1]).transpose(2, 0, 1)  # (elements, 3, 3): dx_i / dxi_j
        G = P1_GRADIENTS @ np.linalg.inv(J)  # (elements, 4, 3): grad N_a . J^-1
        V = np.abs(np.linalg.det(J)) / 6.0
        gg = np.einsum("eai,ebj->eaibj", G, G)  # g_ai g_bj, indexed (e, a, i, b, j)
        dots = np.einsum("eak,ebk->eab", G, G)[:, :, None, :, None]  # g_a . g_b
        lv = (lam[sl] * V)[:, None, None, None, None]
        mv = (mu[sl] * V)[:, None, None, None, None]
        K = lv * gg + mv * (gg.transpose(0, 1, 4, 3, 2) + dots * eye)  # the swap: g_aj g_bi
        mass = (rho[sl] * V / 20.0)[:, None, None] * (1.0 + np.eye(4))  # (elements, a, b)
        Ke[sl] = K.reshape(-1, 12, 12)
        Me[sl] = (mass[:, :, None, :, None] * eye).reshape(-1, 12, 12)
    return Ke, Me


def assemble_global(basis, *element_sets: np.ndarray) -> list:
    """The global sparse matrices (CSR, sorted indices) of each set of element matrices,
    summed by their DOFs.

    A vector element's DOFs come in threes (x, y, z of one node or edge point: global
    3 g, 3 g + 1, 3 g + 2), so the element matrices are summed as 3 x 3 blocks keyed by
    the points' pair: one sort of the blocks' keys (a ninth of the entries) serves every
    set, and each set is then nine weighted counts and a block-to-CSR conversion (K and M
    of the default truck in 128-144 ms, against 285 ms through scipy's COO to CSR, whose
    duplicate summing sorts every row; the entries equal to 5.5e-16 of the largest, only
    the order of the sums differs). Other layouts take the COO route.
    """
    dofs = basis.element_dofs.T.astype(np.int64)  # (elements, local); int64: the keys below
    # reach n_points^2, past int32's range beyond 46,341 points (the typical truck's leaves
    # at their thickness: 265,579)
    n_el, n_loc = dofs.shape
    points = dofs[:, 0::3] // 3 if n_loc % 3 == 0 else None
    if points is None or basis.N % 3 or not np.array_equal(
            dofs.reshape(n_el, -1, 3), 3 * points[:, :, None] + np.arange(3)):
        return [_coo_global(basis, dofs, e) for e in element_sets]
    nb, n_pts = points.shape[1], basis.N // 3
    keys = (points[:, :, None] * n_pts + points[:, None, :]).ravel()  # (el, a, b)
    pattern, where = np.unique(keys, return_inverse=True)
    indptr = np.searchsorted(pattern, np.arange(n_pts + 1) * n_pts)
    out = []
    for e in element_sets:
        blocks = e.reshape(n_el, nb, 3, nb, 3).transpose(0, 1, 3, 2, 4).reshape(-1, 9)
        data = np.stack([np.bincount(where, weights=blocks[:, c], minlength=pattern.size)
                         for c in range(9)], axis=1).reshape(-1, 3, 3)
        out.append(bsr_matrix((data, pattern % n_pts, indptr),
                              shape=(basis.N, basis.N)).tocsr())
    return out


def _coo_global(basis, dofs, e):
    from scipy.sparse import coo_matrix

    rows = np.broadcast_to(dofs[:, :, None], e.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], e.shape).ravel()
    return coo_matrix((e.ravel(), (rows, cols)), shape=(basis.N, basis.N)).tocsr()


def scikit_fem_assembly(basis, E, nu, rho) -> tuple:
    """(K, M) by scikit-fem's own ``asm`` of the same two bilinear forms, one evaluation per
    pair of local functions: the reference the batched matrices are checked against (the
    tests) and timed against (``make bench``). ``E``, ``nu``, ``rho`` as the basis
    interpolates them."""
    from skfem import BilinearForm, asm
    from skfem.helpers import ddot, dot, sym_grad, trace

    @BilinearForm
    def stiffness(u, v, w):
        lam = w.E * w.nu / ((1 + w.nu) * (1 - 2 * w.nu))
        mu = w.E / (2 * (1 + w.nu))
        eu, ev = sym_grad(u), sym_grad(v)
        return 2 * mu * ddot(eu, ev) + lam * trace(eu) * trace(ev)

    @BilinearForm
    def mass(u, v, w):
        return w.rho * dot(u, v)

    return asm(stiffness, basis, E=E, nu=nu).tocsr(), asm(mass, basis, rho=rho).tocsr()
