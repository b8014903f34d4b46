"""Energy-model flattening of a triangle mesh piece into the plane.

Implements section "Surface mesh flattening" of the method (after Wang, Smith & Yuen
2002, "Surface flattening based on energy model", CAD 34): every mesh edge is an elastic
strut with energy ``W = 1/2 EA (l2d - l3d)**2 / l3d`` (eq. 1).

1. Initial flattening, grown from a seed triangle over the mesh (BFS). Every triangle is
   laid flat unconstrained (its own isometric copy, as the two-circle intersection
   gives it) and the conflicting candidates of a vertex are merged. The method merges
   them by their mean, triangle by triangle (``initial="bfs"``); on doubly curved
   pieces (a bust point) those conflicts grow along the front and fold the result, so
   by default the copies are merged by least squares with a smoothed rotation field
   (``initial="rotation"``). A start that still folds is untangled first.
2. Relaxation of the total energy with the area error ``|A2d - A3d| / A3d`` held within
   eps_S and no triangle flipped: the method's node-by-node relaxation (eq. 3 and 4,
   ``method="relax"``) or, by default, a global quasi-Newton minimiser (L-BFGS
   preconditioned by the factorised spring Laplacian; exact flip bound on each step; a
   barrier on squeezed triangles; the area bound as an active set).

Straight paths (a piece cut on the fold): exact linear constraints, every solver step
kept in the subspace where each path lies on one line (:class:`_StraightLines`).

Materials: EA per edge, orthotropic fabric (warp / weft along a grain, after McCartney,
Hinds & Chong 2005) and stiffer structure lines. Entry point: :func:`flatten`.
Lengths are millimetres (any unit works; energies are in ``EA x length``). Memory is
linear in the mesh size apart from the sparse LU fill (two factorisations of graph
Laplacians, near-linear for surface meshes).
"""

import time
from dataclasses import dataclass, field
from typing import List

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph
from scipy.sparse.linalg import splu

from MTMWorkbench.errors import GeometryError

STAGE = "flatten"
METHODS = ("newton", "relax")

DEFAULT_AREA_TOLERANCE = 1e-4
DEFAULT_TOL = 3e-3
STALL_WINDOW = 10
DEFAULT_MAX_ITERATIONS = {"newton": 500, "relax": 300}
LBFGS_MEMORY = 8
# A triangle thinner than this (twice its area over its longest edge squared) is degenerate.
DEGENERATE_ASPECT = 1e-9
# Lengths closer than this times the piece's size are ties (decided by index, not by
# rounding); areas below this times their 3D area are collapsed.
TIE_TOLERANCE = 1e-9
# A hole of a piece that can lie flat turns by about -360 degrees along its loop (seen
# with the piece on the left), a closed band's loops by about 0: loops turning by more
# than this (radians) besides the outer one make a band, not a piece with holes.
BAND_TURNING = -np.pi


@dataclass
class FlatPiece:
    """A mesh piece laid flat.

    Attributes
    ----------
    uv : ndarray, shape (n, 2), float64
        Flat position of every input vertex, same order (mm).
    energy : float
        Spring energy W of eq. 1 with the stiffness EA actually used (EA x mm).
    energy_unit : float
        The same energy with EA = 1 on every edge (mm), comparable between flatteners.
    edge_strain : ndarray, shape (k,), float64
        Signed strain ``(l2d - l3d) / l3d`` of every edge of ``edges``.
    edges : ndarray, shape (k, 2), int64
        Mesh edges, vertex indices ``i < j``, sorted (see :func:`mesh_edges`).
    area_3d, area_2d : float
        Surface area of the mesh and of the flat piece (mm^2).
    area_error_pct : float
        ``100 (area_2d - area_3d) / area_3d``.
    flips : int
        Triangles whose orientation is reversed (or collapsed) in the plane.
    iterations : int
        Solver iterations (Newton-type steps, or relaxation sweeps).
    seconds : float
        Wall time of :func:`flatten`.
    method : str
        ``"newton"`` or ``"relax"``.
    triangles : ndarray, shape (m, 3), int64
        The input triangles, consistently oriented so that every one is counter-clockwise
        in ``uv`` (reorders a triangle's vertices only where the input orientation was
        inconsistent).
    rest_lengths : ndarray, shape (k,)
        3D edge lengths (mm).
    stiffness : ndarray, shape (k,)
        EA used on every edge.
    converged : bool
        The solver met ``tol`` before ``max_iterations``.
    warnings : list of str
    """

    uv: np.ndarray
    energy: float
    energy_unit: float
    edge_strain: np.ndarray
    edges: np.ndarray
    area_3d: float
    area_2d: float
    area_error_pct: float
    flips: int
    iterations: int
    seconds: float
    method: str
    triangles: np.ndarray = None
    rest_lengths: np.ndarray = None
    stiffness: np.ndarray = None
    converged: bool = True
    warnings: List[str] = field(default_factory=list)

    @property
    def rms_strain_pct(self):
        """Length-weighted RMS strain in %, ``sqrt(W_unit / (1/2 sum l3d))``."""
        return 100.0 * float(np.sqrt(2.0 * self.energy_unit / self.rest_lengths.sum()))

    @property
    def max_strain_pct(self):
        """Largest absolute edge strain in %."""
        return 100.0 * float(np.abs(self.edge_strain).max())


# --------------------------------------------------------------------------- topology


def mesh_edges(triangles):
    """Unique edges of a triangle mesh, in the order :func:`flatten` uses.

    Parameters
    ----------
    triangles : array_like, shape (m, 3), int

    Returns
    -------
    edges : ndarray, shape (k, 2), int64
        ``i < j``, sorted lexicographically (the order of ``edge_stiffness`` and of
        ``FlatPiece.edge_strain``).
    triangle_edges : ndarray, shape (m, 3), int64
        Edge of each triangle side: side ``s`` joins corners ``s`` and ``s + 1 (mod 3)``.
    """
    triangles = np.asarray(triangles, dtype=np.int64)
    n = int(triangles.max()) + 1 if triangles.size else 0
    sides = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    key = sides.min(axis=1) * n + sides.max(axis=1)
    unique_keys, inverse = np.unique(key, return_inverse=True)
    if not n:
        return np.zeros((0, 2), np.int64), inverse.reshape(-1, 3)
    return np.stack([unique_keys // n, unique_keys % n], axis=1), inverse.reshape(-1, 3)


@dataclass
class _Topology:
    triangles: np.ndarray  # (m, 3) consistently oriented
    edges: np.ndarray  # (k, 2)
    triangle_edges: np.ndarray  # (m, 3)
    edge_triangles: np.ndarray  # (k, 2), -1 where the edge is on the boundary
    boundary_halfedges: np.ndarray  # (b, 2) boundary edges directed as the triangles run
    bfs_depth: np.ndarray  # (m,) triangle steps from the seed
    bfs_parent: np.ndarray  # (m,) triangle the BFS reached each triangle from (-1 for seed)
    parent_edge: np.ndarray  # (m,) edge shared with the BFS parent (-1 for seed)
    seed: int


def _validate(vertices, triangles):
    """Arrays as float64 / int64 and the checks a caller's data can fail, one line each."""
    try:
        vertices = np.asarray(vertices, dtype=np.float64)
        triangles = np.asarray(triangles)
    except (TypeError, ValueError) as exc:
        raise GeometryError(STAGE, f"vertices or triangles are not numeric arrays ({exc})")
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise GeometryError(STAGE, f"vertices must have shape (n, 3), got {vertices.shape}")
    if triangles.size == 0:
        raise GeometryError(STAGE, "the mesh has no triangles")
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        raise GeometryError(STAGE, f"triangles must have shape (m, 3), got {triangles.shape}")
    if not np.issubdtype(triangles.dtype, np.integer):
        if not np.all(np.isfinite(triangles)) or np.any(triangles != np.round(triangles)):
            raise GeometryError(STAGE, "triangle indices are not integers")
    triangles = triangles.astype(np.int64)
    n = len(vertices)
    bad_points = ~np.isfinite(vertices).all(axis=1)
    if bad_points.any():
        raise GeometryError(
            STAGE, f"{int(bad_points.sum())} vertices have NaN or infinite coordinates "
            f"(first: vertex {int(np.argmax(bad_points))})")
    if triangles.min() < 0 or triangles.max() >= n:
        raise GeometryError(STAGE, f"triangle indices outside 0..{n - 1}")
    repeated = ((triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2])
                | (triangles[:, 2] == triangles[:, 0]))
    corners = vertices[triangles]
    double_area = np.linalg.norm(
        np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    longest = np.max(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2), axis=1)
    degenerate = repeated | (double_area <= DEGENERATE_ASPECT * longest ** 2)
    if degenerate.any():
        raise GeometryError(
            STAGE, f"{int(degenerate.sum())} degenerate triangles (repeated or collinear "
            f"vertices; first: triangle {int(np.argmax(degenerate))})")
    used = np.zeros(n, dtype=bool)
    used[triangles.ravel()] = True
    if not used.all():
        raise GeometryError(
            STAGE, f"{int((~used).sum())} vertices belong to no triangle "
            f"(first: vertex {int(np.argmax(~used))}); remove them first")
    return vertices, triangles, 0.5 * double_area


def _default_seed(vertices, triangles, triangle_areas):
    """Triangle whose centroid is nearest the area-weighted centroid of the piece.

    On a symmetric piece several triangles are equally near (the fan round a cap's apex)
    and rounding alone (summation order, the corner order of a triangle) would pick one:
    every triangle within ``TIE_TOLERANCE`` of the piece's size of the nearest counts as
    tied, and the first of them by index is taken.
    """
    centroids = vertices[triangles].mean(axis=1)
    centre = (centroids * triangle_areas[:, None]).sum(axis=0) / triangle_areas.sum()
    distance = np.linalg.norm(centroids - centre, axis=1)
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    return int(np.flatnonzero(distance <= distance.min() + TIE_TOLERANCE * size)[0])


def _successor_is(triangles, owners, a, b):
    """For each row: does vertex ``b`` follow vertex ``a`` in triangle ``owners``' cycle?"""
    corners = triangles[owners]
    slot = np.argmax(corners == a[:, None], axis=1)
    return corners[np.arange(len(owners)), (slot + 1) % 3] == b


def _boundary_loops(boundary_halfedges, n):
    """Loop number of every boundary half-edge (b,) and the number of loops."""
    start, end = boundary_halfedges[:, 0], boundary_halfedges[:, 1]
    graph = sp.coo_matrix((np.ones(len(start)), (start, end)), shape=(n, n))
    _, label = csgraph.connected_components(graph, directed=False)
    loops, loop_of = np.unique(label[start], return_inverse=True)
    return loop_of, len(loops)


def _corner_angles(vertices, triangles):
    """Angle of every triangle at each of its corners, (m, 3) radians."""
    p = vertices[triangles]
    after, before = np.roll(p, -1, axis=1) - p, np.roll(p, 1, axis=1) - p
    return np.arctan2(np.linalg.norm(np.cross(after, before), axis=2),
                      np.einsum("msj,msj->ms", after, before))


def _check_flat_topology(vertices, triangles, euler, boundary_halfedges):
    """Refuse a connected, orientable mesh with a boundary that no plane piece can be.

    Combinatorial first: a plane piece with ``b`` boundary loops (the outline and b - 1
    holes) has Euler characteristic ``V - E + F = 2 - b``; less means handles. A piece
    with holes and a closed band (a tube) are alike to topology, so their loops decide:
    along a loop (the piece on its left) the surface turns by ``sum(pi - corner angles)``
    over its vertices, which in a flat piece is +360 degrees for the outline and -360 for
    every hole. On a tube every loop turns by about 0 (a band round a cone or the body:
    a fraction of 360), and no strain lays that flat. So: the loop turning most is the
    outline, and every other loop must turn by less than ``BAND_TURNING`` (-180 degrees,
    halfway between a hole and a band, far from both).
    """
    n = len(vertices)
    loop_of, n_loops = _boundary_loops(boundary_halfedges, n)
    handles = (2 - n_loops - euler) // 2
    if handles > 0:
        raise GeometryError(
            STAGE, f"the mesh has {handles} handle(s) (Euler characteristic {euler} with "
            f"{n_loops} boundary loop(s)); no plane piece has one: cut it into disc-like pieces")
    if n_loops < 2:
        return
    angle_sum = np.bincount(triangles.ravel(), _corner_angles(vertices, triangles).ravel(), n)
    start = boundary_halfedges[:, 0]
    turning = np.bincount(loop_of, np.pi - angle_sum[start], n_loops)
    outline = int(np.argmax(turning))
    bands = np.flatnonzero((turning > BAND_TURNING) & (np.arange(n_loops) != outline))
    if len(bands):
        first = int(start[np.argmax(loop_of == bands[0])])
        raise GeometryError(
            STAGE, f"the mesh is a closed band (a tube round the body), not a piece with "
            f"holes: its boundary loop through vertex {first} turns by "
            f"{int(round(np.degrees(turning[bands[0]])))} degrees where a hole turns by -360; "
            "it must be cut open first")


def _topology(vertices, triangles, triangle_areas, seed):
    """Edges, adjacency, BFS order from the seed and a consistent orientation."""
    n, m = len(vertices), len(triangles)
    edges, triangle_edges = mesh_edges(triangles)
    k = len(edges)
    side_edge = triangle_edges.ravel()
    uses = np.bincount(side_edge, minlength=k)
    if uses.max() > 2:
        bad = int(np.argmax(uses > 2))
        raise GeometryError(
            STAGE, f"non-manifold mesh: {int((uses > 2).sum())} edges are shared by more than "
            f"two triangles (first: vertices {edges[bad, 0]}-{edges[bad, 1]})")
    on_boundary = uses == 1
    if not on_boundary.any():
        raise GeometryError(STAGE, "the mesh is closed (no boundary); cut it into pieces first")
    boundary_degree = np.bincount(edges[on_boundary].ravel(), minlength=n)
    if boundary_degree.max() > 2:
        raise GeometryError(
            STAGE, f"non-manifold mesh: vertex {int(np.argmax(boundary_degree > 2))} joins "
            "separate fans of triangles")
    order = np.argsort(side_edge, kind="stable")
    first = np.searchsorted(side_edge[order], np.arange(k))
    t_first = order[first] // 3
    t_second = np.where(uses == 2, order[np.minimum(first + 1, len(order) - 1)] // 3, -1)
    edge_triangles = np.stack([t_first, t_second], axis=1)

    interior = uses == 2
    t1, t2 = t_first[interior], t_second[interior]
    adjacency = sp.coo_matrix((np.ones(len(t1)), (t1, t2)), shape=(m, m)).tocsr()
    if seed is None:
        seed = _default_seed(vertices, triangles, triangle_areas)
    elif not 0 <= int(seed) < m:
        raise GeometryError(STAGE, f"seed triangle {seed} is not in 0..{m - 1}")
    seed = int(seed)
    depth, parent = csgraph.dijkstra(adjacency, directed=False, indices=seed,
                                     unweighted=True, return_predecessors=True)
    if not np.isfinite(depth).all():
        n_parts = csgraph.connected_components(adjacency, directed=False)[0]
        raise GeometryError(
            STAGE, f"the mesh has {n_parts} separate parts (joined by edges); flatten each "
            "part on its own")
    depth = depth.astype(np.int64)
    parent = parent.astype(np.int64)
    parent[seed] = -1

    # Orientation: a triangle agrees with its BFS parent when they run their shared edge
    # in opposite directions. Flip flags propagate level by level from the seed.
    a_e, b_e = edges[:, 0], edges[:, 1]
    same_direction = np.zeros(k, dtype=bool)
    same_direction[interior] = (_successor_is(triangles, t1, a_e[interior], b_e[interior])
                                == _successor_is(triangles, t2, a_e[interior], b_e[interior]))
    level_order = np.argsort(depth, kind="stable")
    level_start = np.searchsorted(depth[level_order], np.arange(depth.max() + 2))
    flipped = np.zeros(m, dtype=bool)
    parent_edge = np.full(m, -1, dtype=np.int64)
    for level in range(1, depth.max() + 1):
        tris = level_order[level_start[level]:level_start[level + 1]]
        par = parent[tris]
        sides = triangle_edges[tris]
        neighbour = edge_triangles[sides, 0] + edge_triangles[sides, 1] - tris[:, None]
        shared = sides[np.arange(len(tris)), np.argmax(neighbour == par[:, None], axis=1)]
        flipped[tris] = flipped[par] ^ same_direction[shared]
        parent_edge[tris] = shared
    # The orientation most input triangles have wins (an exact count, the same for any
    # order of the triangles); an even split keeps the seed's.
    if 2 * int(flipped.sum()) > m:
        flipped = ~flipped
    oriented = triangles.copy()
    oriented[flipped] = oriented[flipped][:, [0, 2, 1]]
    triangle_edges = triangle_edges.copy()
    triangle_edges[flipped] = triangle_edges[flipped][:, [2, 1, 0]]
    # Checked on every edge, not only where something was flipped: the BFS tree leaves
    # out the edges that close loops, and a Moebius twist may sit on one of them.
    consistent = (_successor_is(oriented, t1, a_e[interior], b_e[interior])
                  != _successor_is(oriented, t2, a_e[interior], b_e[interior]))
    if not consistent.all():
        raise GeometryError(STAGE, "the mesh is not orientable (Moebius-like); it cannot be "
                            "flattened")
    owner = t_first[on_boundary]
    ba, bb = a_e[on_boundary], b_e[on_boundary]
    forward = _successor_is(oriented, owner, ba, bb)
    boundary_halfedges = np.where(forward[:, None], np.stack([ba, bb], 1), np.stack([bb, ba], 1))
    _check_flat_topology(vertices, oriented, n - k + m, boundary_halfedges)
    return _Topology(oriented, edges, triangle_edges, edge_triangles, boundary_halfedges,
                     depth, parent, parent_edge, seed), level_order, level_start


# ------------------------------------------------------------------ initial flattening


def _third_vertex(pa, pb, r_ac, r_bc):
    """Intersection of circles (pa, r_ac) and (pb, r_bc) left of pa->pb, shapes (p, 2).

    Where the circles miss each other the point on the line pa-pb is taken.
    """
    ab = pb - pa
    d = np.linalg.norm(ab, axis=1)
    unit = ab / d[:, None]
    along = (r_ac ** 2 - r_bc ** 2 + d ** 2) / (2.0 * d)
    height = np.sqrt(np.maximum(r_ac ** 2 - along ** 2, 0.0))
    left = np.stack([-unit[:, 1], unit[:, 0]], axis=1)
    return pa + along[:, None] * unit + height[:, None] * left


def _bfs_flattening(vertices, topo, level_order, level_start):
    """The method's triangle-by-triangle flattening, level by level of the BFS.

    Each triangle places the corner off the edge it shares with its BFS parent by the
    intersection of two circles with the 3D edge lengths (unconstrained flattening,
    counter-clockwise). A corner proposed several times (by triangles of one level, or
    again by a later triangle closing a fan) takes the running mean of all its
    candidates (constrained flattening, P3''' = (P3' + P3'') / 2). On strongly curved
    pieces the conflicts grow along the front and fold the result, hence the default
    :func:`_rotation_field_flattening`. Returns uv, shape (n, 2).
    """
    n = len(vertices)
    tris = topo.triangles
    uv = np.zeros((n, 2))
    placed = np.zeros(n, dtype=bool)
    a, b, c = tris[topo.seed]
    uv[b] = (np.linalg.norm(vertices[b] - vertices[a]), 0.0)
    uv[c] = _third_vertex(uv[[a]], uv[[b]], np.linalg.norm(vertices[[c]] - vertices[[a]], axis=1),
                          np.linalg.norm(vertices[[c]] - vertices[[b]], axis=1))[0]
    placed[[a, b, c]] = True
    votes = np.zeros(n)
    votes[[a, b, c]] = 1.0
    edges = topo.edges
    for level in range(1, len(level_start) - 1):
        level_tris = level_order[level_start[level]:level_start[level + 1]]
        corners = tris[level_tris]
        base = edges[topo.parent_edge[level_tris]]
        # The apex is the corner off the edge shared with the parent (already flat).
        slot = np.argmax((corners != base[:, [0]]) & (corners != base[:, [1]]), axis=1)
        r = np.arange(len(corners))
        vc = corners[r, slot]
        va = corners[r, (slot + 1) % 3]
        vb = corners[r, (slot + 2) % 3]
        proposal = _third_vertex(uv[va], uv[vb],
                                 np.linalg.norm(vertices[vc] - vertices[va], axis=1),
                                 np.linalg.norm(vertices[vc] - vertices[vb], axis=1))
        targets, which = np.unique(vc, return_inverse=True)
        count = np.bincount(which).astype(float)
        # Running mean of every candidate a vertex has had (constrained flattening).
        old = votes[targets]
        total = old + count
        for axis in (0, 1):
            uv[targets, axis] = (uv[targets, axis] * old
                                 + np.bincount(which, proposal[:, axis])) / total
        votes[targets] = total
    return uv


def _local_triangle_frames(vertices, triangles):
    """Isometric copy of every triangle in its own plane frame: corner 0 at the origin,
    corner 1 on +x, corner 2 above (counter-clockwise). Returns shape (m, 3, 2)."""
    p = vertices[triangles]
    e01, e02 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    l01 = np.linalg.norm(e01, axis=1)
    local = np.zeros((len(triangles), 3, 2))
    local[:, 1, 0] = l01
    local[:, 2, 0] = np.einsum("ij,ij->i", e01, e02) / l01
    local[:, 2, 1] = np.linalg.norm(np.cross(e01, e02), axis=1) / l01
    return local


def _rotation_field_flattening(vertices, topo, level_order, level_start, solve_laplacian,
                               edge_weights):
    """Flip-robust initial flattening: triangles flattened one by one, then assembled.

    Every triangle is laid flat on its own (unconstrained flattening) and gets a rotation
    in the plane. Across each interior edge its neighbour's copy should continue it; the
    rotations that best agree over all edges are found by least squares on the dual graph
    (so the angle defect of a strongly curved region, like a bust point, is spread instead
    of piling up where the growing fronts meet). The vertices then take the least-squares
    mean of all their rotated copies (a Poisson solve with the spring Laplacian).
    Returns uv, shape (n, 2).
    """
    tris, edges = topo.triangles, topo.edges
    m, k = len(tris), len(edges)
    local = _local_triangle_frames(vertices, tris)
    side_vectors = np.roll(local, -1, axis=1) - local  # side s: corner s -> s+1
    side_edge = topo.triangle_edges.ravel()
    side_start = tris.ravel()
    side_forward = side_start == edges[side_edge, 0]  # side runs i -> j of its edge
    side_vectors = side_vectors.reshape(-1, 2)
    side_angle = np.arctan2(side_vectors[:, 1], side_vectors[:, 0])
    # Angle of each edge i -> j as seen in the frame of each of its triangles.
    edge_angle = np.where(side_forward, side_angle, side_angle + np.pi)
    order = np.argsort(side_edge, kind="stable")
    first = np.searchsorted(side_edge[order], np.arange(k))
    uses = np.bincount(side_edge, minlength=k)
    interior = np.flatnonzero(uses == 2)
    s1, s2 = order[first[interior]], order[first[interior] + 1]
    t1, t2 = s1 // 3, s2 // 3
    # Rotations along the BFS tree, each triangle continuing its parent exactly: they
    # fix the winding (the frames of a fan turn a full circle round its vertex), so the
    # mismatch left on the other edges is the small holonomy of the surface.
    tree = np.zeros(m)
    side_of = topo.triangle_edges
    for level in range(1, len(level_start) - 1):
        t = level_order[level_start[level]:level_start[level + 1]]
        p = topo.bfs_parent[t]
        e = topo.parent_edge[t]
        slot_t = np.argmax(side_of[t] == e[:, None], axis=1)
        slot_p = np.argmax(side_of[p] == e[:, None], axis=1)
        tree[t] = tree[p] + edge_angle[3 * p + slot_p] - edge_angle[3 * t + slot_t]
    # R(theta_t1) d1 = R(theta_t2) d2  ->  theta_t2 - theta_t1 = angle(d1) - angle(d2),
    # taken on the branch nearest the tree's rotations.
    tree_step = tree[t2] - tree[t1]
    rho = tree_step - np.angle(np.exp(1j * (tree_step - (edge_angle[s1] - edge_angle[s2]))))
    w = edge_weights[interior]
    dual = sp.coo_matrix((np.concatenate([w, w, -w, -w]),
                          (np.concatenate([t1, t2, t1, t2]), np.concatenate([t1, t2, t2, t1]))),
                         shape=(m, m)).tocsc()
    rhs = np.bincount(t2, w * rho, m) - np.bincount(t1, w * rho, m)
    theta = _solve_pinned(_factor_pinned(dual), rhs)
    # Mean over each edge's copies of its vector i -> j, rotated into the plane.
    angle = edge_angle + np.repeat(theta, 3)
    length = np.linalg.norm(side_vectors, axis=1)
    target = np.zeros((k, 2))
    target[:, 0] = np.bincount(side_edge, length * np.cos(angle), k) / uses
    target[:, 1] = np.bincount(side_edge, length * np.sin(angle), k) / uses
    n = len(vertices)
    i, j = edges[:, 0], edges[:, 1]
    rhs = np.empty((n, 2))
    for axis in (0, 1):
        flow = edge_weights * target[:, axis]
        rhs[:, axis] = np.bincount(j, flow, n) - np.bincount(i, flow, n)
    uv = solve_laplacian(rhs)
    return uv


# ----------------------------------------------------------------- energy and area


class _LaplacianSolver:
    """Factorised spring Laplacian, solving for a (n, 2) right side with the mean of the
    solution removed (translations cost nothing)."""

    def __init__(self, laplacian):
        self.lu = _factor_pinned(laplacian)

    def __call__(self, rhs):
        x = _solve_pinned(self.lu, rhs)
        return x - x.mean(axis=0)


def _factor_pinned(laplacian):
    """Sparse LU of a connected graph Laplacian with its first node pinned (the rest is
    positive definite, so the solve is exact, with no regularising shift)."""
    return _factor_definite(laplacian.tocsc()[1:, 1:])


def _factor_definite(matrix):
    """Sparse LU of a symmetric positive definite matrix, in symmetric mode."""
    return splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                options=dict(SymmetricMode=True))


def _solve_pinned(lu, rhs):
    """Solution of L x = rhs (rhs summing to zero) with x[0] = 0."""
    x = np.zeros(rhs.shape)
    x[1:] = lu.solve(np.ascontiguousarray(rhs[1:]))
    return x


class _Springs:
    """The struts of eq. 1: edges, rest lengths l3d and stiffness EA."""

    def __init__(self, edges, rest_lengths, stiffness, n):
        self.i, self.j = edges[:, 0], edges[:, 1]
        self.rest = rest_lengths
        self.k = stiffness
        self.k_over_rest = stiffness / rest_lengths
        self.n = n

    def lengths(self, uv):
        d = uv[self.j] - uv[self.i]
        return d, np.sqrt(np.einsum("ij,ij->i", d, d))

    def energy(self, uv):
        stretch = self.lengths(uv)[1] - self.rest
        return 0.5 * float(np.dot(self.k_over_rest, stretch * stretch))

    def laplacian(self):
        """Weighted graph Laplacian sum k/l (e_i - e_j)(e_i - e_j)^T, shape (n, n).

        It bounds the spring Hessian from above on each axis, hence a safe preconditioner.
        """
        w = self.k_over_rest
        i, j = self.i, self.j
        return sp.coo_matrix((np.concatenate([w, w, -w, -w]),
                              (np.concatenate([i, j, i, j]), np.concatenate([i, j, j, i]))),
                             shape=(self.n, self.n)).tocsc()


def _signed_double_areas(uv, triangles):
    p0, p1, p2 = uv[triangles[:, 0]], uv[triangles[:, 1]], uv[triangles[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    return e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]


def _area(uv, boundary):
    """Signed area enclosed by the directed boundary edges (shoelace), mm^2."""
    pa, pb = uv[boundary[:, 0]], uv[boundary[:, 1]]
    return 0.5 * float(np.sum(pa[:, 0] * pb[:, 1] - pb[:, 0] * pa[:, 1]))


def _start_area(uv, boundary, band):
    """Area enclosed by a start of the solvers; GeometryError where it is none.

    A layout collapsed onto a line has an area of zero whose sign rounding decides (and
    scaling it into the band would blow it up): below ``TIE_TOLERANCE`` of the 3D area it
    counts as none.
    """
    area = _area(uv, boundary)
    if not area > TIE_TOLERANCE * band.area_3d:
        raise GeometryError(STAGE, "the flattening encloses no area: a closed band (a tube "
                            "round the body) must be cut open first")
    return area


def _folded(uv, triangles, areas_3d):
    """Triangles reversed or collapsed in uv: flat area at most ``TIE_TOLERANCE`` of the
    3D area (a zero area's sign is rounding's)."""
    return int(np.sum(0.5 * _signed_double_areas(uv, triangles) <= TIE_TOLERANCE * areas_3d))


def _area_gradient(uv, boundary, n):
    a, b = boundary[:, 0], boundary[:, 1]
    pa, pb = uv[a], uv[b]
    grad = np.empty((n, 2))
    grad[:, 0] = 0.5 * (np.bincount(a, pb[:, 1], n) - np.bincount(b, pa[:, 1], n))
    grad[:, 1] = 0.5 * (np.bincount(b, pa[:, 0], n) - np.bincount(a, pb[:, 0], n))
    return grad


def _flip_roots(side1, side2, direction1, direction2):
    """Step t at which each triangle would first collapse, (m,) (inf: never, or already
    collapsed).

    ``side1``, ``side2`` (m, 2) are the sides corner0->1 and corner0->2 of every
    triangle, ``direction1``, ``direction2`` their change per unit step. The doubled
    signed area along the step is c0 + c1 t + c2 t^2; the first positive root is the
    bound (Smith & Schaefer 2015).
    """
    def cross(x, y):
        return x[:, 0] * y[:, 1] - x[:, 1] * y[:, 0]

    c0 = cross(side1, side2)
    c1 = cross(side1, direction2) + cross(direction1, side2)
    c2 = cross(direction1, direction2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        linear = np.abs(c2) <= 1e-12 * (np.abs(c0) + np.abs(c1))
        lin_root = np.where(c1 < 0, -c0 / c1, np.inf)
        disc = c1 * c1 - 4.0 * c2 * c0
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (c1 + np.where(c1 >= 0, sq, -sq))  # numerically stable pair of roots
        r1 = np.where(q / c2 > 0, q / c2, np.inf)
        r2 = np.where(c0 / q > 0, c0 / q, np.inf)
        quad_root = np.where(disc >= 0, np.minimum(r1, r2), np.inf)
        roots = np.where(linear, lin_root, quad_root)
    return np.where(c0 > 0, roots, np.inf)


# ------------------------------------------------------------------- straight paths


def _straight_paths(straight_paths, edges, n):
    """Checked straight paths as vertex arrays; two-vertex paths (always straight) dropped."""
    paths = []
    for number, path in enumerate(straight_paths):
        label = f"straight path {number}"
        path = _path_edges(path, label, edges, n)[0]
        if len(np.unique(path)) < len(path):
            raise GeometryError(STAGE, f"{label} visits a vertex twice")
        if len(path) > 2:
            paths.append(path)
    return paths


class _StraightLines:
    """Flat positions with each straight path on one line: the subspace ``x = Z z``.

    A path keeps the direction d of its chord in the start ``uv``; its nodes slide along
    the line (one coordinate each) and the line may shift across (one offset for the
    path), so that scaling and translating the piece stay in the subspace (the area bound
    scales). A vertex on two paths sits where their lines cross. Solves with
    ``Z (Z^T L Z)^-1 Z^T`` (L the spring Laplacian on both axes, two translation
    coordinates pinned): the preconditioner of the constrained minimisation, and with
    :meth:`project` the nearest start on the lines.

    Attributes
    ----------
    slide : ndarray, shape (n, 2)
        Direction a vertex may move along: its line's for a vertex on one path, zero
        elsewhere.
    paths_at : ndarray, shape (n,), int
        Number of straight paths through each vertex (0, 1 or 2).
    """

    def __init__(self, paths, uv, laplacian):
        n = len(uv)
        chords = np.array([uv[path[-1]] - uv[path[0]] for path in paths])
        chord_lengths = np.linalg.norm(chords, axis=1)
        path_lengths = np.array([np.linalg.norm(np.diff(uv[path], axis=0), axis=1).sum()
                                 for path in paths])
        if not np.all(chord_lengths > TIE_TOLERANCE * path_lengths):
            raise GeometryError(STAGE, f"straight path {int(np.argmin(chord_lengths))} "
                                "starts and ends at one point")
        direction = chords / chord_lengths[:, None]
        normal = np.stack([-direction[:, 1], direction[:, 0]], axis=1)
        self.paths_at = np.zeros(n, dtype=np.int64)
        through = np.full((n, 2), -1)  # the (up to two) paths through each vertex
        for number, path in enumerate(paths):
            self.paths_at[path] += 1
            crowded = path[self.paths_at[path] > 2]
            if len(crowded):
                raise GeometryError(STAGE, f"vertex {crowded[0]} lies on more than two "
                                    "straight paths")
            through[path, self.paths_at[path] - 1] = number
        free = np.flatnonzero(self.paths_at == 0)
        single = np.flatnonzero(self.paths_at == 1)
        crossing = np.flatnonzero(self.paths_at == 2)
        p, q = through[crossing, 0], through[crossing, 1]
        if len(np.unique(p * len(paths) + q)) < len(crossing):
            raise GeometryError(STAGE, "two straight paths share more than one vertex")
        # Where lines p and q cross: the point x with n_p . x = c_p and n_q . x = c_q.
        rows = np.stack([normal[p], normal[q]], axis=1)  # (c, 2, 2)
        det = np.linalg.det(rows) if len(crossing) else np.zeros(0)
        if np.any(np.abs(det) < 1e-6):
            raise GeometryError(STAGE, f"straight paths {p[np.argmin(np.abs(det))]} and "
                                f"{q[np.argmin(np.abs(det))]} meet at a vertex but are parallel")
        crossing_map = np.linalg.inv(rows) if len(crossing) else np.zeros((0, 2, 2))
        # Columns of Z: (u, v) of every free vertex, the slide of every vertex on one
        # path, then one offset per path. Rows: uv.ravel() (u0, v0, u1, v1, ...).
        slide_col = 2 * len(free) + np.arange(len(single))
        offset_col = 2 * len(free) + len(single) + np.arange(len(paths))
        line = through[single, 0]
        entries = [
            (2 * free, 2 * np.arange(len(free)), np.ones(len(free))),
            (2 * free + 1, 2 * np.arange(len(free)) + 1, np.ones(len(free)))]
        for axis in (0, 1):
            entries += [(2 * single + axis, slide_col, direction[line, axis]),
                        (2 * single + axis, offset_col[line], normal[line, axis]),
                        (2 * crossing + axis, offset_col[p], crossing_map[:, axis, 0]),
                        (2 * crossing + axis, offset_col[q], crossing_map[:, axis, 1])]
        rows_z, cols_z, values = (np.concatenate(part) for part in zip(*entries))
        self.basis = sp.csr_matrix((values, (rows_z, cols_z)),
                                   shape=(2 * n, offset_col[-1] + 1))
        self.slide = np.zeros((n, 2))
        self.slide[single] = direction[line]
        # Translations are free: pin two coordinates they move independently.
        if len(free):
            pinned = [0, 1]
        elif len(single):
            pinned = [slide_col[0], offset_col[line[0]]]
        else:
            raise GeometryError(STAGE, "every vertex lies where two straight paths cross")
        both_axes = sp.kron(laplacian, sp.identity(2), format="csr")
        reduced = (self.basis.T @ both_axes @ self.basis).tocsc()
        self.keep = np.setdiff1d(np.arange(reduced.shape[0]), pinned)
        self.lu = _factor_definite(reduced[self.keep][:, self.keep])
        self.laplacian = laplacian

    def __call__(self, rhs):
        """``Z (Z^T L Z)^-1 Z^T rhs`` for rhs (n, 2), mean removed: a point of the subspace."""
        reduced_rhs = self.basis.T @ rhs.ravel()
        z = np.zeros(len(reduced_rhs))
        z[self.keep] = self.lu.solve(np.ascontiguousarray(reduced_rhs[self.keep]))
        x = (self.basis @ z).reshape(-1, 2)
        return x - x.mean(axis=0)

    def project(self, uv):
        """The point of the subspace nearest uv (n, 2) in the spring Laplacian's norm: the
        smoothest correction that puts the paths on their lines."""
        return self(self.laplacian @ uv)


# --------------------------------------------------------------------- solvers


class _AreaBand:
    """Scale a flat piece into the allowed area band [low, high] (mm^2)."""

    def __init__(self, area_3d, tolerance):
        # A hair inside the bound so that rounding never reports an error past it.
        margin = tolerance * (1.0 - 1e-9)
        self.area_3d = area_3d
        self.low = area_3d * (1.0 - margin)
        self.high = area_3d * (1.0 + margin)

    def scale(self, area):
        if area < self.low:
            return np.sqrt(self.low / area)
        if area > self.high:
            return np.sqrt(self.high / area)
        return 1.0


def _lbfgs_direction(grad, history, precondition):
    q = grad.ravel().copy()
    alphas = []
    for s, y, rho in reversed(history):
        alpha = rho * np.dot(s, q)
        q -= alpha * y
        alphas.append(alpha)
    r = precondition(q.reshape(-1, 2)).ravel()
    for (s, y, rho), alpha in zip(history, reversed(alphas)):
        beta = rho * np.dot(y, r)
        r += (alpha - beta) * s
    return -r.reshape(-1, 2)


def _difference_matrix(n, start, end):
    """Sparse (p, n) matrix whose product with uv (n, 2) is uv[end] - uv[start]."""
    p = len(start)
    return sp.csr_matrix((np.tile([-1.0, 1.0], p),
                          (np.repeat(np.arange(p), 2), np.stack([start, end], 1).ravel())),
                         shape=(p, n))


class _Objective:
    """Spring energy of eq. 1 plus a flip barrier, with sparse difference matrices.

    The barrier acts on triangles squeezed below ``threshold`` of their 3D area. The
    spring energy alone is lowest with some triangles folded over (the issue's peer
    table: 221 flips), and a line search that merely stops short of the first flip then
    crawls towards that fold forever. The term ``w (x - 1 - log x)``, x = area /
    (threshold area_3d), is zero and flat at the threshold, grows like -log(area) below
    and keeps every triangle open; elsewhere it leaves the minimiser alone.
    """

    def __init__(self, springs, triangles, triangle_edges, areas_3d, threshold=0.25,
                 untangle=0.0):
        n = springs.n
        self.n = n
        self.springs = springs
        self.edge_diff = _difference_matrix(n, springs.i, springs.j)
        self.edge_diff_t = self.edge_diff.T.tocsr()
        self.side1 = _difference_matrix(n, triangles[:, 0], triangles[:, 1])
        self.side2 = _difference_matrix(n, triangles[:, 0], triangles[:, 2])
        self.triangles = triangles
        self.area_3d = areas_3d
        # Barrier weight: the triangle's mean edge stiffness k/l times its area.
        self.weight = springs.k_over_rest[triangle_edges].mean(axis=1) * areas_3d
        self.threshold = threshold
        # Untangling (a folded start): instead of the barrier, a finite penalty
        # untangle * w (threshold - ratio)^2 that pulls folded triangles open.
        self.untangle = untangle

    def value(self, x):
        """Objective at x (n, 2) and a cache for :meth:`gradient` and step bounds."""
        d = self.edge_diff @ x
        length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
        stretch = length - self.springs.rest
        energy = 0.5 * float(np.dot(self.springs.k_over_rest, stretch * stretch))
        side1, side2 = self.side1 @ x, self.side2 @ x
        ratio = 0.5 * (side1[:, 0] * side2[:, 1] - side1[:, 1] * side2[:, 0]) / self.area_3d
        near = np.flatnonzero(ratio < self.threshold)
        squeeze = ratio[near] / self.threshold
        if self.untangle:
            energy += self.untangle * float(np.sum(self.weight[near] * (1.0 - squeeze) ** 2))
        elif len(near):
            if np.any(squeeze <= 0):
                return np.inf, None
            energy += float(np.sum(self.weight[near] * (squeeze - 1.0 - np.log(squeeze))))
        return energy, (x, d, length, stretch, side1, side2, near, squeeze, ratio)

    def gradient(self, cache):
        x, d, length, stretch, _, _, near, squeeze, _ = cache
        force = (self.springs.k_over_rest * stretch / np.maximum(length, 1e-300))[:, None] * d
        grad = self.edge_diff_t @ force
        if len(near):
            # d/d(area) of the barrier w (x - 1 - log x) (or of the penalty), then
            # d(area)/d(corner) = 1/2 R(next - prev) with R(x, y) = (y, -x).
            if self.untangle:
                slope = -2.0 * self.untangle * (1.0 - squeeze)
            else:
                slope = 1.0 - 1.0 / squeeze
            coef = self.weight[near] * slope / (self.threshold * self.area_3d[near])
            corners = self.triangles[near]
            p = x[corners]
            for slot in range(3):
                diff = p[:, (slot + 1) % 3] - p[:, (slot + 2) % 3]
                grad[:, 0] += np.bincount(corners[:, slot], 0.5 * coef * diff[:, 1], self.n)
                grad[:, 1] -= np.bincount(corners[:, slot], 0.5 * coef * diff[:, 0], self.n)
        return grad

    def roots(self, cache, direction):
        return _flip_roots(cache[4], cache[5], self.side1 @ direction, self.side2 @ direction)

    def max_step(self, cache, direction, fraction=0.8):
        """Largest step in (0, 1] along ``direction`` (times ``fraction``) with no new
        flip (any step while untangling)."""
        if self.untangle:
            return 1.0
        return min(1.0, fraction * float(self.roots(cache, direction).min()))

    def folded(self, cache):
        """Triangles collapsed or reversed, at the point ``cache`` was made for."""
        return int(np.sum(cache[8] <= TIE_TOLERANCE))


def _solve_global(uv, objective, precondition, boundary, band, max_iterations, tol,
                  move_bound, stop_when=None):
    """Minimise the spring energy with the area inside ``band`` and no flipped triangle.

    L-BFGS preconditioned by the factorised spring Laplacian (an upper bound of the
    spring Hessian), on springs plus the flip barrier of :class:`_Objective`. The area
    bound is an active set: while the energy pulls the area out of the band, the piece is
    parametrised as ``s(y) y`` with s scaling it exactly onto the band edge (area is
    homogeneous of degree 2) and the step keeps the area to first order; the bound is
    released when the multiplier changes sign. No step goes past the first triangle flip
    (exact root of each triangle's area along the step). ``stop_when(objective, cache)``
    may end the run early (counted as converged). Returns uv, iterations, converged.
    """
    n = len(uv)
    springs = objective.springs

    def evaluate(y, edge):
        area = _area(y, boundary)
        if area <= 0:
            return np.inf, None, None
        x = y * (band.scale(area) if edge is None else np.sqrt(edge / area))
        energy, cache = objective.value(x)
        return energy, cache, _area(x, boundary)

    def multiplier(x, grad, area):
        return float(np.vdot(grad, x)) / (2.0 * area)  # dW/dA along a scaling

    def edge_to_hold(x, grad, area, current):
        """Band edge the area must stay on, or None when it may move freely."""
        lam = multiplier(x, grad, area)
        if current is not None:
            keep = lam > 0 if current == band.low else lam < 0
            return current if keep else None
        if area <= band.low * (1 + 1e-10) and lam > 0:
            return band.low
        if area >= band.high * (1 - 1e-10) and lam < 0:
            return band.high
        return None

    def held_gradient(x, grad, area, edge):
        if edge is None:
            return grad
        return grad - multiplier(x, grad, area) * _area_gradient(x, boundary, n)

    def keep_area(direction, x, area):
        """Remove the first-order area change (a multiple of x, a pure scaling)."""
        change = float(np.vdot(_area_gradient(x, boundary, n), direction))
        return direction - (change / (2.0 * area)) * x

    _start_area(uv, boundary, band)
    energy, cache, area = evaluate(uv, None)
    if not np.isfinite(energy):
        raise GeometryError(STAGE, "the initial flattening has folded triangles")
    if stop_when is not None and stop_when(objective, cache):
        return cache[0], 0, True
    x = cache[0]
    grad = objective.gradient(cache)
    edge = edge_to_hold(x, grad, area, None)
    gtilde = held_gradient(x, grad, area, edge)
    history = []
    energy_floor = 1e-20 * float(np.sum(springs.k * springs.rest))
    converged = False
    iteration = 0
    recent = [energy]
    while iteration < max_iterations:
        direction = _lbfgs_direction(gtilde, history, precondition)
        if edge is not None:
            direction = keep_area(direction, x, area)
        slope = float(np.vdot(gtilde, direction))
        if slope >= 0:  # stale memory: fall back to the preconditioned gradient
            history.clear()
            direction = -precondition(gtilde)
            if edge is not None:
                direction = keep_area(direction, x, area)
            slope = float(np.vdot(gtilde, direction))
        if -slope <= 1e-12 * energy + energy_floor:
            converged = True  # at the minimum to rounding (developable pieces)
            break
        if len(recent) > STALL_WINDOW and recent[-1 - STALL_WINDOW] - energy <= tol * energy:
            converged = True  # the last STALL_WINDOW steps gained less than tol
            break
        step = objective.max_step(cache, direction)
        if move_bound is not None:
            longest = float(np.sqrt(np.max(np.einsum("ij,ij->i", direction, direction))))
            step = min(step, move_bound / max(longest, 1e-300))
        accepted = False
        while step > 1e-12:
            trial = evaluate(x + step * direction, edge)
            if trial[0] <= energy + 1e-4 * step * slope:
                accepted = True
                break
            # Backtrack to the minimum of the quadratic through E(0), E'(0), E(step).
            curvature = trial[0] - energy - slope * step
            guess = -slope * step * step / (2.0 * curvature) if np.isfinite(curvature) else 0.0
            step = min(max(guess, 0.1 * step), 0.5 * step)
        iteration += 1
        if not accepted:
            if history:
                history.clear()
                continue
            break
        new_energy, new_cache, new_area = trial
        new_x = new_cache[0]
        new_grad = objective.gradient(new_cache)
        new_edge = edge_to_hold(new_x, new_grad, new_area, edge)
        new_gtilde = held_gradient(new_x, new_grad, new_area, new_edge)
        if new_edge != edge:
            history.clear()
        else:
            s = (new_x - x).ravel()
            y = (new_gtilde - gtilde).ravel()
            sy = float(np.dot(s, y))
            if sy > 1e-12 * float(np.dot(y, y)):
                history.append((s, y, 1.0 / sy))
                if len(history) > LBFGS_MEMORY:
                    history.pop(0)
        energy, cache, x, area, gtilde, edge = (new_energy, new_cache, new_x, new_area,
                                                new_gtilde, new_edge)
        recent.append(energy)
        if stop_when is not None and stop_when(objective, cache):
            converged = True
            break
    return x, iteration, converged


# ------------------------------------------------------------------- materials


def _base_stiffness(edge_stiffness, edges, vertices):
    """EA per edge from None (1), a number, an array (k,) or a callable(edges, vertices)."""
    k = len(edges)
    if edge_stiffness is None:
        return np.ones(k)
    if callable(edge_stiffness):
        edge_stiffness = edge_stiffness(edges, vertices)
    values = np.asarray(edge_stiffness, dtype=np.float64)
    if values.ndim == 0:
        values = np.full(k, float(values))
    if values.shape != (k,):
        raise ValueError(f"edge_stiffness must be a number or have shape ({k},) in the order "
                         f"of mesh_edges(triangles), got shape {values.shape}")
    if not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise ValueError("edge_stiffness must be finite and positive")
    return values


def _tangent_grain(grain, vertices, triangles):
    """Unit grain direction in the plane of every triangle, (m, 3); rows of zeros where
    the grain is normal to the triangle."""
    grain = np.asarray(grain, dtype=np.float64)
    m = len(triangles)
    if grain.shape == (3,):
        grain = np.broadcast_to(grain, (m, 3))
    if grain.shape != (m, 3) or not np.all(np.isfinite(grain)):
        raise ValueError(f"grain must be a 3D direction or have shape ({m}, 3)")
    p = vertices[triangles]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    tangent = grain - np.einsum("ij,ij->i", grain, normal)[:, None] * normal
    size = np.linalg.norm(tangent, axis=1)
    ok = size > 1e-9 * np.maximum(np.linalg.norm(grain, axis=1), 1e-300)
    tangent[ok] /= size[ok][:, None]
    tangent[~ok] = 0.0
    return tangent


def _orthotropic_factor(tangent_grain, vertices, triangles, triangle_edges, edges, warp_weft):
    """Stiffness factor of every edge of an orthotropic fabric.

    After McCartney, Hinds & Chong (2005) the tensile stiffness of a woven fabric
    depends on the direction: ``warp`` along the grain, ``weft`` across it. An edge at
    angle theta to the grain (in each of its triangles' planes) gets
    ``warp cos^2 theta + weft sin^2 theta``, the mean over its triangles. The shear
    (bias) stiffness of real fabric is lower still; the strut model has no shear term.
    """
    warp, weft = (float(v) for v in warp_weft)
    if not (warp > 0 and weft > 0):
        raise ValueError("warp_weft stiffnesses must be positive")
    k = len(edges)
    p = vertices[triangles]
    side = np.roll(p, -1, axis=1) - p  # side s: corner s -> s+1, shape (m, 3, 3)
    cos = np.einsum("msj,mj->ms", side, tangent_grain) / np.linalg.norm(side, axis=2)
    # Where the grain is undefined (normal to the triangle) count the side as bias.
    cos2 = np.where((tangent_grain == 0).all(axis=1)[:, None], 0.5, cos ** 2)
    side_edge = triangle_edges.ravel()
    mean_cos2 = np.bincount(side_edge, cos2.ravel(), k) / np.bincount(side_edge, minlength=k)
    return warp * mean_cos2 + weft * (1.0 - mean_cos2)


def _path_edges(path, label, edges, n):
    """A path of vertex indices checked against the mesh: returns the path (p,) int64 and
    the index in ``edges`` of each of its p - 1 edges; GeometryError naming ``label``."""
    path = np.asarray(path, dtype=np.int64).ravel()
    if len(path) < 2:
        raise GeometryError(STAGE, f"{label} has fewer than two vertices")
    if path.min() < 0 or path.max() >= n:
        raise GeometryError(STAGE, f"{label} has vertices outside 0..{n - 1}")
    keys = edges[:, 0] * n + edges[:, 1]
    a, b = np.minimum(path[:-1], path[1:]), np.maximum(path[:-1], path[1:])
    where = np.searchsorted(keys, a * n + b)
    found = (where < len(keys)) & (keys[np.minimum(where, len(keys) - 1)] == a * n + b)
    if not found.all():
        bad = int(np.argmax(~found))
        raise GeometryError(STAGE, f"{label}: vertices {a[bad]} and {b[bad]} are not joined "
                            "by a mesh edge")
    return path, where


def _structure_mask(structure_edges, edges, n):
    """Edges along the structure lines: each item a path of vertex indices (an edge
    list is a list of two-vertex paths). Returns a boolean mask (k,)."""
    mask = np.zeros(len(edges), dtype=bool)
    for number, path in enumerate(structure_edges):
        mask[_path_edges(path, f"structure line {number}", edges, n)[1]] = True
    return mask


# ------------------------------------------------------------- node relaxation


def _independent_sets(edges, n):
    """Colour classes of the vertex graph (no class holds both ends of an edge).

    Deterministic Jones-Plassmann rounds: an uncoloured vertex whose hashed priority is
    below all of its uncoloured neighbours' takes the smallest colour none of its
    neighbours has (kept as a bit mask), so the classes stay few (about the degree).
    Returns the list of classes (vertex indices) and the colour of every vertex.
    """
    i, j = edges[:, 0], edges[:, 1]
    priority = (np.arange(n, dtype=np.uint64) * np.uint64(2654435761)) % np.uint64(2 ** 32)
    priority = priority.astype(np.int64) * n + np.arange(n)  # unique
    colour = np.full(n, -1)
    taken = np.zeros(n, dtype=np.int64)  # bit c set: a neighbour has colour c
    ends = np.concatenate([i, j])
    others = np.concatenate([j, i])
    while (colour < 0).any():
        open_ = colour < 0
        both = open_[i] & open_[j]
        loses = np.zeros(n, dtype=bool)
        loses[i[both & (priority[j] < priority[i])]] = True
        loses[j[both & (priority[i] < priority[j])]] = True
        pick = open_ & ~loses
        mask = taken[pick]
        lowest_free = ~mask & (mask + 1)
        colour[pick] = np.round(np.log2(lowest_free.astype(np.float64))).astype(np.int64)
        tell = pick[ends]
        np.bitwise_or.at(taken, others[tell], np.left_shift(1, colour[ends[tell]]))
    classes = [np.flatnonzero(colour == c) for c in range(colour.max() + 1)]
    return classes, colour


def _relax_nodes(uv, springs, triangles, boundary, band, max_sweeps, tol, move_bound,
                 lines=None):
    """The method's node-wise energy relaxation (eq. 3 and 4), vectorised.

    Each node moves to lower its own energy W_i (eq. 3, its incident edges) by a
    projected 2x2 Newton step, at most ``move_bound`` long, halved until W_i drops and
    none of its triangles flips; the global area stays inside ``band`` (moves that push
    it out are shortened). Nodes of one independent set move together (they share no
    edge, so their moves do not interact: Gauss-Seidel by colour). With ``lines``
    (:class:`_StraightLines`) a node on a straight path takes the 1D Newton step along its
    line and a node where two lines cross stays (a node cannot shift a whole line).
    Returns uv, sweeps, converged.
    """
    n = len(uv)
    edges = np.stack([springs.i, springs.j], axis=1)
    classes, colour = _independent_sets(edges, n)
    i, j = springs.i, springs.j
    plans = []
    for members in classes:
        local = np.full(n, -1)
        local[members] = np.arange(len(members))
        side_i, side_j = colour[i] == colour[members[0]], colour[j] == colour[members[0]]
        node = np.concatenate([local[i[side_i]], local[j[side_j]]])
        other = np.concatenate([j[side_i], i[side_j]])
        edge = np.concatenate([np.flatnonzero(side_i), np.flatnonzero(side_j)])
        corner_in = local[triangles]
        tri, slot = np.nonzero(corner_in >= 0)
        plans.append((members, node, other, springs.k_over_rest[edge], springs.rest[edge],
                      corner_in[tri, slot], triangles[tri, (slot + 1) % 3],
                      triangles[tri, (slot + 2) % 3]))

    def node_energy(p, plan):
        members, node, other, kr, rest = plan[:5]
        stretch = np.linalg.norm(p[node] - uv[other], axis=1) - rest
        return np.bincount(node, 0.5 * kr * stretch * stretch, len(members))

    def node_areas(p, plan):
        owner, nxt, prv = plan[5:]
        a, b = uv[nxt] - p[owner], uv[prv] - p[owner]
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    area = _area(uv, boundary)
    energy = springs.energy(uv)
    recent = [energy]
    converged = False
    sweep = 0
    while sweep < max_sweeps:
        for plan in plans:
            members, node, other, kr, rest, owner = plan[:6]
            m = len(members)
            p = uv[members]
            d = p[node] - uv[other]
            length = np.maximum(np.linalg.norm(d, axis=1), 1e-300)
            unit = d / length[:, None]
            stretch = length - rest
            g0 = np.bincount(node, kr * stretch * unit[:, 0], m)
            g1 = np.bincount(node, kr * stretch * unit[:, 1], m)
            lateral = np.maximum(0.0, 1.0 - rest / length)
            h00 = np.bincount(node, kr * ((1 - lateral) * unit[:, 0] ** 2 + lateral), m)
            h01 = np.bincount(node, kr * (1 - lateral) * unit[:, 0] * unit[:, 1], m)
            h11 = np.bincount(node, kr * ((1 - lateral) * unit[:, 1] ** 2 + lateral), m)
            h00, h11 = h00 * (1 + 1e-9), h11 * (1 + 1e-9)
            det = h00 * h11 - h01 * h01
            step = -np.stack([h11 * g0 - h01 * g1, h00 * g1 - h01 * g0], axis=1) / det[:, None]
            if lines is not None:
                on_lines = lines.paths_at[members]
                d = lines.slide[members]
                curvature = h00 * d[:, 0] ** 2 + 2 * h01 * d[:, 0] * d[:, 1] + h11 * d[:, 1] ** 2
                along = -(g0 * d[:, 0] + g1 * d[:, 1]) / np.where(on_lines == 1, curvature, 1.0)
                step = np.where(on_lines[:, None] == 0, step, along[:, None] * d)
            size = np.linalg.norm(step, axis=1)
            step *= np.minimum(1.0, move_bound / np.maximum(size, 1e-300))[:, None]
            before = node_energy(p, plan)
            old_areas = node_areas(p, plan)
            move = np.zeros((m, 2))
            pending = np.ones(m, dtype=bool)
            factor = 1.0
            for _ in range(5):
                trial = p + factor * step * pending[:, None]
                flipped = np.bincount(owner, node_areas(trial, plan) <= 0, m) > 0
                better = (node_energy(trial, plan) < before) & ~flipped & pending
                move[better] = factor * step[better]
                pending &= ~better
                if not pending.any():
                    break
                factor *= 0.5
            # Exact area change: a triangle's area is affine in each of its corners.
            gain = np.bincount(owner, node_areas(p + move, plan) - old_areas, m) * 0.5
            total = area + gain.sum()
            if total > band.high or total < band.low:
                # Shorten the moves that push the area out, just enough; a shortened
                # move that no longer lowers its node's energy is dropped.
                limit = band.high if total > band.high else band.low
                worse = gain > 0 if total > band.high else gain < 0
                push = gain[worse].sum()
                room = limit - area - gain[~worse].sum()
                shrink = float(np.clip(room / push, 0.0, 1.0)) if push else 0.0
                move[worse] *= shrink
                gain[worse] *= shrink
                drop = worse & (node_energy(p + move, plan) >= before)
                move[drop] = 0.0
                gain[drop] = 0.0
            uv[members] = p + move
            area += float(gain.sum())
        sweep += 1
        energy = springs.energy(uv)
        recent.append(energy)
        if energy <= 1e-20 * float(np.sum(springs.k * springs.rest)):
            converged = True
            break
        if len(recent) > STALL_WINDOW and recent[-1 - STALL_WINDOW] - energy <= tol * energy:
            converged = True
            break
    return uv, sweep, converged


def _untangle(uv, springs, topo, triangle_areas, precondition, band,
              strengths=(10.0, 100.0, 1000.0), steps=40):
    """Open the triangles a start has folded: minimise springs plus a finite penalty on
    squeezed or reversed triangles (no flip guard) until none is reversed, with a
    stronger penalty each round. Returns uv, success."""
    for strength in strengths:
        objective = _Objective(springs, topo.triangles, topo.triangle_edges, triangle_areas,
                               untangle=strength)
        uv, _, unfolded = _solve_global(uv, objective, precondition, topo.boundary_halfedges,
                                        band, steps, 0.0, None,
                                        stop_when=lambda o, c: o.folded(c) == 0)
        if unfolded:
            return uv, True
    return uv, False


# ---------------------------------------------------------------------- output


def _turn_upright(uv, vertices, triangles, triangle_areas, up):
    """Rotate uv so that the 3D direction ``up`` (3,) or (m, 3) points along +v.

    Each triangle maps ``up`` (projected into its plane) by its own 3D -> 2D map; the
    area-weighted mean of the images gives the rotation. Left as is when ``up`` is
    normal to the piece on average. Then translated so that min(u) = min(v) = 0.
    """
    tangent = _tangent_grain(up, vertices, triangles)
    p = vertices[triangles]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    q = uv[triangles]
    f1, f2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    # Coefficients of the tangent in the basis (e1, e2), by the 2x2 Gram system.
    g11, g12, g22 = (np.einsum("ij,ij->i", a, b) for a, b in ((e1, e1), (e1, e2), (e2, e2)))
    r1, r2 = np.einsum("ij,ij->i", e1, tangent), np.einsum("ij,ij->i", e2, tangent)
    det = g11 * g22 - g12 * g12
    alpha, beta = (g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det
    image = alpha[:, None] * f1 + beta[:, None] * f2
    mean = (image * triangle_areas[:, None]).sum(axis=0)
    spread = float((np.linalg.norm(image, axis=1) * triangle_areas).sum())
    if np.linalg.norm(mean) > 0.1 * spread:
        turn = np.pi / 2 - np.arctan2(mean[1], mean[0])
        c, s = np.cos(turn), np.sin(turn)
        uv = uv @ np.array([[c, s], [-s, c]])
    return uv - uv.min(axis=0)


# --------------------------------------------------------------------- entry point


def flatten(vertices, triangles, *, edge_stiffness=None, grain=None, warp_weft=(1.0, 1.0),
            structure_edges=None, structure_stiffness=10.0, seed_triangle=None,
            method="newton", move_bound=None, area_tolerance=DEFAULT_AREA_TOLERANCE,
            max_iterations=None, tol=DEFAULT_TOL, initial="rotation", straight_paths=None):
    """Flatten a triangle mesh piece into the plane by the energy model.

    Every edge is a strut of stiffness EA with energy ``1/2 EA (l2d - l3d)^2 / l3d``
    (eq. 1 of the method). The piece is laid flat triangle by triangle from a seed
    triangle, then its total energy W is relaxed with the area error held within
    ``area_tolerance`` and no triangle flipped (and every path of ``straight_paths`` on
    one straight line).

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions (mm). Every vertex must belong to a triangle.
    triangles : array_like, shape (m, 3), int
        One connected, manifold, orientable piece with a boundary (a disc-like patch).
        Inconsistent orientation is repaired: the result is counter-clockwise in uv for
        the orientation most triangles have (an even split: that of ``seed_triangle``).
    edge_stiffness : None, float, array_like (k,) or callable, optional
        EA of every edge in the order of :func:`mesh_edges`; a callable gets
        ``(edges (k, 2), vertices (n, 3))`` and returns (k,). Default 1.
    grain : array_like, shape (3,) or (m, 3), optional
        Straight-grain (warp) direction in 3D, one for the piece or one per triangle.
        Used by ``warp_weft`` and to turn the result: the grain points along +v. Without
        it the +z axis (the body's vertical) is put along +v where it lies in the piece.
    warp_weft : (float, float)
        Relative stiffness along and across the grain (orthotropic fabric after
        McCartney, Hinds & Chong 2005); an edge at angle theta to the grain gets
        ``warp cos^2 + weft sin^2``. (1, 1) is isotropic.
    structure_edges : list of paths, optional
        Key structure lines (each a sequence of vertex indices joined by mesh edges; an
        edge list is a list of two-vertex paths). Their edges get ``structure_stiffness``
        times their EA so that their lengths are kept (the method's first principle).
    structure_stiffness : float
        Stiffness multiplier of the structure-line edges.
    seed_triangle : int, optional
        Triangle the flattening grows from (default: the one nearest the piece's
        area-weighted centroid; among equally near ones the first).
    method : {"newton", "relax"}
        ``"newton"``: a global quasi-Newton minimiser of the total energy (L-BFGS
        preconditioned by the factorised spring Laplacian, exact flip bound on every
        step, area bound as an active set). ``"relax"``: the method's node-by-node
        relaxation (eq. 3 and 4).
    move_bound : float, optional
        The method's r (mm): the largest move of a node in one step. Default: unbounded
        for "newton", a quarter of the median edge length for "relax".
    area_tolerance : float
        The method's eps_S: ``|A2d - A3d| / A3d`` is kept at or below it.
    max_iterations : int, optional
        Solver steps ("newton") or sweeps over all nodes ("relax").
    tol : float
        Stop when the last 10 steps (or sweeps) lowered the energy by less than ``tol``
        times its value.
    initial : {"rotation", "bfs"}
        ``"bfs"``: the method's literal initial flattening (:func:`_bfs_flattening`);
        where it folds triangles the default ``"rotation"`` is used instead, with a
        warning. ``"rotation"``: triangles flattened one by one and assembled by least
        squares with a smoothed rotation field (:func:`_rotation_field_flattening`).
    straight_paths : list of paths, optional
        Paths that must come out straight, such as the edge of a piece cut on the fold:
        each a sequence of vertex indices (p,) joined by mesh edges, usually along the
        boundary. An exact constraint, not a penalty: the nodes of each path are put on
        a line in the direction of its chord in the initial flattening (the rest of the
        piece follows by the smoothest correction) and then move only along it, so the
        path can still stretch or shrink. With ``method="newton"`` the line may also shift sideways
        (several paths: their directions relative to each other stay those of the
        initial flattening; two paths may share a vertex, which stays where their lines
        cross); with ``"relax"`` the lines stay put. In the result every path's nodes lie
        on the line through its two ends to rounding.

    Returns
    -------
    FlatPiece

    Raises
    ------
    GeometryError
        Empty, non-finite, degenerate, non-manifold, disconnected, closed or
        non-orientable meshes, meshes with handles, closed bands (tubes; see
        :func:`_check_flat_topology`), bad structure lines or straight paths (not along mesh
        edges, a repeated vertex, a vertex on three paths, two paths sharing two
        vertices), or a start that cannot be unfolded.
    """
    started = time.perf_counter()
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if initial not in ("rotation", "bfs"):
        raise ValueError(f"initial must be 'rotation' or 'bfs', got {initial!r}")
    if not area_tolerance > 0:
        raise ValueError("area_tolerance must be positive")
    vertices, triangles, triangle_areas = _validate(vertices, triangles)
    topo, level_order, level_start = _topology(vertices, triangles, triangle_areas,
                                               seed_triangle)
    n = len(vertices)
    edges = topo.edges
    rest = np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)
    stiffness = _base_stiffness(edge_stiffness, edges, vertices)
    if tuple(float(v) for v in warp_weft) != (1.0, 1.0):
        tangent = _tangent_grain((0.0, 0.0, 1.0) if grain is None else grain, vertices,
                                 topo.triangles)
        stiffness = stiffness * _orthotropic_factor(tangent, vertices, topo.triangles,
                                                    topo.triangle_edges, edges, warp_weft)
    if structure_edges is not None and len(structure_edges):
        if not structure_stiffness > 0:
            raise ValueError("structure_stiffness must be positive")
        mask = _structure_mask(structure_edges, edges, n)
        stiffness = np.where(mask, stiffness * float(structure_stiffness), stiffness)
    area_3d = float(triangle_areas.sum())
    band = _AreaBand(area_3d, area_tolerance)
    springs = _Springs(edges, rest, stiffness, n)
    laplacian = springs.laplacian()
    solve_laplacian = _LaplacianSolver(laplacian)
    warnings = []
    uv = None
    if initial == "bfs":
        uv = _bfs_flattening(vertices, topo, level_order, level_start)
        folded = _folded(uv, topo.triangles, triangle_areas)
        if folded:
            warnings.append(f"the triangle-by-triangle flattening folded {folded} triangles; "
                            "started from the rotation-field flattening instead")
            uv = None
    if uv is None:
        uv = _rotation_field_flattening(vertices, topo, level_order, level_start,
                                        solve_laplacian, springs.k_over_rest)
    if max_iterations is None:
        max_iterations = DEFAULT_MAX_ITERATIONS[method]
    lines = None
    precondition = solve_laplacian
    paths = _straight_paths(straight_paths, edges, n) if straight_paths is not None else []
    if paths:
        # L-BFGS stays in the subspace of straight paths (every step is an image of the
        # preconditioner, a combination of earlier steps, or a scaling); the node
        # relaxation moves path nodes along their lines.
        lines = _StraightLines(paths, uv, laplacian)
        uv = lines.project(uv)
        precondition = lines
    folded = _folded(uv, topo.triangles, triangle_areas)
    if folded:
        uv, untangled = _untangle(uv, springs, topo, triangle_areas, precondition, band)
        if not untangled:
            raise GeometryError(STAGE, f"could not unfold {folded} triangles of the initial "
                                "flattening (a fold or pleat in the piece?)")
        warnings.append(f"unfolded {folded} triangles of the initial flattening")
    if method == "newton":
        objective = _Objective(springs, topo.triangles, topo.triangle_edges, triangle_areas)
        uv, iterations, converged = _solve_global(uv, objective, precondition,
                                                  topo.boundary_halfedges, band,
                                                  max_iterations, tol, move_bound)
    else:
        uv = uv * band.scale(_start_area(uv, topo.boundary_halfedges, band))
        if move_bound is None:
            move_bound = 0.25 * float(np.median(rest))
        uv, iterations, converged = _relax_nodes(uv, springs, topo.triangles,
                                                 topo.boundary_halfedges, band,
                                                 max_iterations, tol, move_bound, lines)
    uv = _turn_upright(uv, vertices, topo.triangles, triangle_areas,
                       (0.0, 0.0, 1.0) if grain is None else grain)
    length = springs.lengths(uv)[1]
    strain = (length - rest) / rest
    area_2d = _area(uv, topo.boundary_halfedges)
    flips = int(np.sum(_signed_double_areas(uv, topo.triangles) <= 0))
    if not converged:
        warnings.append(f"stopped after {iterations} iterations before reaching tol={tol}")
    return FlatPiece(
        uv=uv, energy=springs.energy(uv),
        energy_unit=0.5 * float(np.dot(rest, strain * strain)),
        edge_strain=strain, edges=edges, area_3d=area_3d, area_2d=area_2d,
        area_error_pct=100.0 * (area_2d - area_3d) / area_3d, flips=flips,
        iterations=iterations, seconds=time.perf_counter() - started, method=method,
        triangles=topo.triangles, rest_lengths=rest, stiffness=stiffness,
        converged=converged, warnings=warnings)
