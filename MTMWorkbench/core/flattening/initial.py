"""Initial flattening of a piece: the method's triangle-by-triangle BFS layout and the
default rotation-field layout (triangles flattened one by one, assembled by least
squares)."""

import numpy as np
import scipy.sparse as sp

from MTMWorkbench.core.flattening.energy import factor_pinned, solve_pinned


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


def bfs_flattening(vertices, topo, level_order, level_start):
    """The method's triangle-by-triangle flattening, level by level of the BFS.

    Each triangle places the corner off the edge it shares with its BFS parent by the
    intersection of two circles with the 3D edge lengths (unconstrained flattening,
    counter-clockwise). A corner proposed several times (by triangles of one level, or
    again by a later triangle closing a fan) takes the running mean of all its
    candidates (constrained flattening, P3''' = (P3' + P3'') / 2). On strongly curved
    pieces the conflicts grow along the front and fold the result, hence the default
    :func:`rotation_field_flattening`. Returns uv, shape (n, 2).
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


def rotation_field_flattening(vertices, topo, level_order, level_start, solve_laplacian,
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
    theta = solve_pinned(factor_pinned(dual), rhs)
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
