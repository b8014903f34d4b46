"""Topology of a piece: checks of the input mesh, its edges and adjacency, the BFS order
of its triangles from a seed, a consistent orientation, and the refusal of meshes no plane
piece can be (handles, closed bands); mesh paths checked against the edges."""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.flattening.common import STAGE, TIE_TOLERANCE
from MTMWorkbench.core.triangles import triangle_areas

# A triangle thinner than this (twice its area over its longest edge squared) is degenerate.
DEGENERATE_ASPECT = 1e-9
# A hole of a piece that can lie flat turns by about -360 degrees along its loop (seen
# with the piece on the left), a closed band's loops by about 0: loops turning by more
# than this (radians) besides the outer one make a band, not a piece with holes.
BAND_TURNING = -np.pi


def mesh_edges(triangles):
    """Unique edges of a triangle mesh, in the order :func:`flatten` uses.

    Parameters
    ----------
    triangles : array_like, shape (m, 3), int

    Returns
    -------
    edges : ndarray, shape (k, 2), int64
        ``i < j``, sorted lexicographically (the order of ``edge_stiffness`` and of
        ``FlatPieceResult.edge_strain``).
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
class Topology:
    triangles: np.ndarray  # (m, 3) consistently oriented
    edges: np.ndarray  # (k, 2)
    triangle_edges: np.ndarray  # (m, 3)
    edge_triangles: np.ndarray  # (k, 2), -1 where the edge is on the boundary
    boundary_halfedges: np.ndarray  # (b, 2) boundary edges directed as the triangles run
    bfs_depth: np.ndarray  # (m,) triangle steps from the seed
    bfs_parent: np.ndarray  # (m,) triangle the BFS reached each triangle from (-1 for seed)
    parent_edge: np.ndarray  # (m,) edge shared with the BFS parent (-1 for seed)
    seed: int


def validate(vertices, triangles):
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
    double_area = 2.0 * triangle_areas(vertices, triangles)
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


def default_seed(vertices, triangles, triangle_areas):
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


def check_flat_topology(vertices, triangles, euler, boundary_halfedges):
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


def topology(vertices, triangles, triangle_areas, seed):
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
        seed = default_seed(vertices, triangles, triangle_areas)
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
    check_flat_topology(vertices, oriented, n - k + m, boundary_halfedges)
    return Topology(oriented, edges, triangle_edges, edge_triangles, boundary_halfedges,
                    depth, parent, parent_edge, seed), level_order, level_start


def path_edges(path, label, edges, n):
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
