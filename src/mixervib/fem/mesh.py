"""Box-built solids meshed by gmsh into tetrahedra, with a part name per element.

The truck and the verification beams are unions of boxes that share one lateral
extent; gmsh's OpenCASCADE kernel fragments them so that touching boxes share their
interface nodes (a conforming mesh: parts are bonded).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mixervib.errors import AnalysisInputError

MAX_ELEMENTS = 2_000_000
"""The most linear tetrahedra a FE run may have (for quadratic ones, this over
:data:`ELEMENT_COST`): meshing and solving the typical preset's 1.16 million took 7.6 GB
(6.5 KB each, mostly gmsh's), so this is about 13 GB of this 24 GB machine."""

GB_PER_ELEMENT = 6.5e-6
"""Peak memory of a linear tetrahedron, GB (the typical preset's 1.16 million: 7.6 GB)."""

ELEMENT_COST = {1: 1.0, 2: 10.0}
"""Memory of a tetrahedron of each order in linear ones, measured: ``fem static`` on the
default truck (38,095 tetrahedra) peaked at 0.37 GB with order 1 and 2.69 GB with order 2
(64 KB a tetrahedron over the interpreter's 0.25 GB)."""


def check_elements(n: int, order: int = 1, what: str = "the mesh", detail: str = "",
                   max_elements: int | None = None) -> None:
    """A one-line error when ``n`` tetrahedra of ``order`` exceed the memory limit
    (``max_elements`` linear ones, :data:`MAX_ELEMENTS` unless given)."""
    max_elements = MAX_ELEMENTS if max_elements is None else max_elements
    allowed = int(max_elements / ELEMENT_COST[order])
    if n > allowed:
        kind = "linear" if order == 1 else "quadratic"
        raise AnalysisInputError(
            f"{what} would have about {n:,} {kind} tetrahedra{detail}; accepted: at most "
            f"{allowed:,} (about {max_elements * GB_PER_ELEMENT:.0f} GB of memory): a coarser "
            "mesh, less refinement" + (" or linear elements (--order 1)" if order == 2 else ""))


@dataclass(frozen=True)
class Material:
    """Isotropic linear elastic material: E (Pa), nu (-), rho (kg/m^3), strength (Pa)."""

    name: str
    E: float
    nu: float
    rho: float
    strength: float | None = None


@dataclass(frozen=True)
class Box:
    """An axis-aligned block x0..x1 (forward), z0..z1 (up), full lateral width, in m."""

    part: str
    x0: float
    x1: float
    z0: float
    z1: float
    material: Material
    size: float | None = None  # local mesh size, m

    @property
    def volume_per_width(self) -> float:
        return (self.x1 - self.x0) * (self.z1 - self.z0)


@dataclass(frozen=True, eq=False)
class FEMesh:
    """A tetrahedral mesh with the part and material of every element.

    Attributes
    ----------
    mesh : skfem.MeshTet (first order; the element order is the basis's choice)
    part_index : ndarray of int, one per element, into ``parts``
    parts : tuple of str
    materials : dict of part name to Material
    width_m : float, lateral extent of the model
    regions : dict of name to :class:`~mixervib.fem.layout.Region`, the parts that move
        as each lumped DOF (None: the half-car's)
    """

    mesh: object
    part_index: np.ndarray
    parts: tuple[str, ...]
    materials: dict
    width_m: float
    regions: dict | None = None

    @property
    def n_nodes(self) -> int:
        return self.mesh.p.shape[1]

    @property
    def n_elements(self) -> int:
        return self.mesh.t.shape[1]

    def element_field(self, attr: str) -> np.ndarray:
        """A material property per element (``E``, ``nu``, ``rho``)."""
        values = np.array([getattr(self.materials[p], attr) for p in self.parts])
        return values[self.part_index]

    def to_meshio(self, point_data=None, cell_data=None):
        import meshio

        cells = [("tetra", self.mesh.t.T)]
        tag = self.part_index + 1  # gmsh's physical and geometrical tags, for .msh files
        cd = {"part": [self.part_index], "gmsh:physical": [tag], "gmsh:geometrical": [tag]}
        for k, v in (cell_data or {}).items():
            cd[k] = [np.asarray(v)]
        return meshio.Mesh(self.mesh.p.T, cells, point_data=point_data or {}, cell_data=cd)


def mesh_boxes(boxes: Sequence[Box], width_m: float, size_m: float) -> FEMesh:
    """Mesh the union of ``boxes`` (y from -width/2 to width/2) with first-order tetrahedra."""
    import gmsh
    from skfem import MeshTet

    materials: dict[str, Material] = {}
    for b in boxes:
        if materials.setdefault(b.part, b.material) != b.material:
            raise ValueError(f"part {b.part!r} is given two materials; name the boxes apart")
    if not (np.isfinite(size_m) and size_m > 0):
        raise AnalysisInputError(f"mesh size = {size_m!r} m; accepted: a number > 0 m")
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("mixervib")
        occ = gmsh.model.occ
        tags = [occ.addBox(b.x0, -width_m / 2, b.z0, b.x1 - b.x0, width_m, b.z1 - b.z0)
                for b in boxes]
        if len(tags) > 1:
            occ.fragment([(3, t) for t in tags], [])
        occ.synchronize()
        # each volume after fragmenting lies inside exactly one box: find it by its centre
        owner: dict[int, int] = {}
        for _, vol in gmsh.model.getEntities(3):
            cx, _, cz = occ.getCenterOfMass(3, vol)
            inside = [i for i, b in enumerate(boxes)
                      if b.x0 - 1e-9 <= cx <= b.x1 + 1e-9 and b.z0 - 1e-9 <= cz <= b.z1 + 1e-9]
            if not inside:
                raise AnalysisInputError(f"a volume at x = {cx:.3f} m, z = {cz:.3f} m "
                                         "belongs to no box")
            owner[vol] = inside[-1]
        # local sizes: the smallest requested by a box that owns the volume's points
        gmsh.option.setNumber("Mesh.MeshSizeMax", size_m)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)
        for vol, i in owner.items():
            if boxes[i].size:
                pts = gmsh.model.getBoundary([(3, vol)], combined=False, recursive=True)
                gmsh.model.mesh.setSize(pts, min(boxes[i].size, size_m))
        gmsh.model.mesh.generate(3)
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        points = coords.reshape(-1, 3)
        lookup = np.full(int(node_tags.max()) + 1, -1)
        lookup[node_tags.astype(int)] = np.arange(node_tags.size)
        cells, part_of = [], []
        for vol, i in owner.items():
            types, _, nodes = gmsh.model.mesh.getElements(3, vol)
            for typ, nd in zip(types, nodes, strict=True):
                if typ != 4:  # 4-node tetrahedra only
                    continue
                t = lookup[nd.astype(int)].reshape(-1, 4)
                cells.append(t)
                part_of.append(np.full(t.shape[0], i))
    finally:
        gmsh.finalize()
    t = np.vstack(cells)
    box_of = np.concatenate(part_of)
    used = np.unique(t)
    remap = np.full(points.shape[0], -1)
    remap[used] = np.arange(used.size)
    mesh = MeshTet(np.ascontiguousarray(points[used].T), np.ascontiguousarray(remap[t].T))
    parts = tuple(dict.fromkeys(b.part for b in boxes))
    part_index = np.array([parts.index(boxes[i].part) for i in box_of])
    return FEMesh(mesh, part_index, parts, materials, width_m)


def read_mesh(path, parts: Sequence[str], materials: dict, width_m: float) -> FEMesh:
    """A mesh written by :meth:`FEMesh.to_meshio` (``.vtu`` or ``.msh``), read back with
    meshio; ``parts`` and ``materials`` are those of the model it was made from."""
    import meshio
    from skfem import MeshTet

    suffix = Path(path).suffix.lower()
    if suffix not in (".vtu", ".msh"):
        raise AnalysisInputError(f"mesh {str(path)!r}: unknown file type {suffix or '(none)'!r}"
                                 "; accepted: .vtu or .msh written by mixervib fem mesh")
    try:
        m = meshio.read(path, file_format="vtu" if suffix == ".vtu" else "gmsh")
    except Exception as exc:  # meshio raises many kinds for a file that is not a mesh
        raise AnalysisInputError(f"mesh {str(path)!r} cannot be read as {suffix}: "
                                 f"{exc.__class__.__name__}; accepted: a mesh written by "
                                 "mixervib fem mesh") from None
    tets = [(i, c) for i, c in enumerate(m.cells) if c.type == "tetra"]
    if not tets:
        raise AnalysisInputError(f"mesh {str(path)!r} has no tetrahedra")
    key = "part" if "part" in m.cell_data else "gmsh:physical"
    if key not in m.cell_data:
        raise AnalysisInputError(f"mesh {str(path)!r} has no part data; write it with "
                                 "mixervib fem mesh")
    t = np.vstack([c.data for _, c in tets])
    part = np.concatenate([np.asarray(m.cell_data[key][i]) for i, _ in tets]).astype(int)
    if key == "gmsh:physical":
        part = part - 1
    if part.min() < 0 or part.max() >= len(parts):
        raise AnalysisInputError(f"mesh {str(path)!r} names parts this model does not have")
    used = np.unique(t)
    remap = np.full(m.points.shape[0], -1)
    remap[used] = np.arange(used.size)
    mesh = MeshTet(np.ascontiguousarray(m.points[used].T), np.ascontiguousarray(remap[t].T))
    flat = flat_tetrahedra(mesh.p, mesh.t)
    if flat.size:
        more = f", and {flat.size - 1} more" if flat.size > 1 else ""
        raise AnalysisInputError(f"mesh {str(path)!r}: tetrahedron {flat[0]} has no volume "
                                 f"(its four points lie in one plane){more}; accepted: a mesh "
                                 "of proper tetrahedra, as mixervib fem mesh writes")
    return FEMesh(mesh, part, tuple(parts), dict(materials), width_m)


def flat_tetrahedra(points: np.ndarray, tets: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """The indices of the tetrahedra (``tets`` (4, elements) into ``points`` (3, nodes))
    whose volume is below ``tol`` times the cube of their longest edge over 6: four points
    in one plane, for which no element matrix exists."""
    X = points[:, tets]  # (3, 4, elements)
    edges = X[:, [1, 2, 3, 2, 3, 3]] - X[:, [0, 0, 0, 1, 1, 2]]
    longest = np.sqrt((edges ** 2).sum(axis=0)).max(axis=0)
    six_v = np.abs(np.linalg.det((X[:, 1:] - X[:, :1]).transpose(2, 0, 1)))
    return np.flatnonzero(~(six_v > tol * longest ** 3))
