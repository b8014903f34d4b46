"""Triangle-mesh quality: angles, areas, validity checks, and an edge-swap/smoothing pass.

Validity is judged in the parameter plane, where a correct mesh of a piece is a planar
triangulation: every triangle counterclockwise, every interior edge shared by exactly two
triangles in opposite directions, and the edges used once exactly the boundary segments.
Those three together mean no overlaps: every point of the piece is then covered by as many
triangles as the boundary winds around it, i.e. once.

Shape (angles, areas) is judged in 3D.
"""

import numpy as np

from MTMWorkbench.core.meshing.surfaces import first_fundamental_form
from MTMWorkbench.core.triangles import triangle_areas

#: Bin edges (degrees) of :func:`angle_histogram`.
ANGLE_BINS = (0, 10, 20, 30, 40, 50, 60)

# Smoothing never takes a node's worst angle below min(its old worst, this), degrees.
_SMOOTHING_GUARD = 35.0


def triangle_angles(vertices, triangles):
    """Interior angles of each triangle, degrees.

    Parameters
    ----------
    vertices : ndarray, shape (n, 3) or (n, 2)
    triangles : ndarray, shape (m, 3), int

    Returns
    -------
    ndarray, shape (m, 3)
        Column k is the angle at vertex ``triangles[:, k]``.
    """
    p = np.asarray(vertices, dtype=np.float64)[triangles]
    if p.shape[-1] == 2:
        p = np.concatenate([p, np.zeros(p.shape[:-1] + (1,))], axis=-1)
    angles = np.empty(np.shape(triangles), dtype=np.float64)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        angles[:, k] = np.arctan2(np.linalg.norm(np.cross(u, w), axis=1),
                                  np.einsum("ij,ij->i", u, w))
    return np.degrees(angles)


def min_angles(vertices, triangles):
    """Smallest angle of each triangle, degrees, shape (m,).

    The smallest angle is opposite the shortest side (law of cosines): cheaper than
    :func:`triangle_angles` and accurate to ~1e-6 degrees above a tenth of a degree.
    """
    p = np.asarray(vertices, dtype=np.float64)[triangles]
    squared = np.stack([np.einsum("ij,ij->i", d, d) for d in
                        (p[:, 1] - p[:, 2], p[:, 2] - p[:, 0], p[:, 0] - p[:, 1])], axis=1)
    squared.sort(axis=1)
    a2, b2, c2 = squared[:, 0], squared[:, 1], squared[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = (b2 + c2 - a2) / (2.0 * np.sqrt(b2 * c2))
    return np.degrees(np.arccos(np.clip(np.nan_to_num(cosine, nan=1.0), -1.0, 1.0)))


def signed_uv_areas(uv, triangles):
    """Signed area of each triangle in the parameter plane, positive when counterclockwise."""
    p = np.asarray(uv, dtype=np.float64)[triangles]
    a, b = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def angle_histogram(angles, bins=ANGLE_BINS):
    """Counts of minimum angles (degrees) per bin; the last bin is closed at 60."""
    return np.histogram(angles, bins=bins)[0]


def surface_area(surface, uv, triangles):
    """Area of the surface over the uv triangles (the curved patches, not the flat triangles).

    A 7-point degree-5 Gauss rule of sqrt(EG - F^2) per triangle; for a mesh of a piece
    this is the exact area of the surface inside the boundary polygon in (u, v), whatever
    the mesh's own chordal error.

    Returns
    -------
    float
        mm^2.
    """
    a = 0.470142064105115
    b = 0.101286507323456
    weights = np.array([0.225, *[0.132394152788506] * 3, *[0.125939180544827] * 3])
    bary = np.array([[1 / 3, 1 / 3, 1 / 3], [a, a, 1 - 2 * a], [a, 1 - 2 * a, a],
                     [1 - 2 * a, a, a], [b, b, 1 - 2 * b], [b, 1 - 2 * b, b],
                     [1 - 2 * b, b, b]])
    corners = np.asarray(uv, dtype=np.float64)[triangles]  # (m, 3, 2)
    samples = np.einsum("qk,mkd->mqd", bary, corners).reshape(-1, 2)
    _, du, dv = surface.evaluate(samples)
    e, f, g = first_fundamental_form(du, dv)
    density = np.sqrt(np.maximum(e * g - f * f, 0.0)).reshape(len(corners), len(weights))
    return float(np.sum(density @ weights * signed_uv_areas(uv, triangles)))


def check_triangulation(uv, triangles, boundary_segments):
    """Problems that make a piece's mesh invalid in the parameter plane.

    Parameters
    ----------
    uv : ndarray, shape (n, 2)
    triangles : ndarray, shape (m, 3), int
    boundary_segments : ndarray, shape (k, 2), int
        Directed boundary segments, the piece on their left.

    Returns
    -------
    list of str
        Empty for a valid triangulation of the piece (oriented, manifold, covering it once).
    """
    problems = []
    triangles = np.asarray(triangles, dtype=np.int64)
    n = max(len(uv), int(triangles.max(initial=0)) + 1)
    n_inverted = int((signed_uv_areas(uv, triangles) <= 0).sum())
    if n_inverted:
        problems.append(f"{n_inverted} triangle(s) inverted or degenerate in (u, v)")
    starts = triangles.ravel()
    ends = triangles[:, [1, 2, 0]].ravel()
    keys = starts * n + ends
    unique, counts = np.unique(keys, return_counts=True)
    if np.any(counts > 1):
        problems.append(f"{int((counts > 1).sum())} directed edge(s) used by two triangles "
                        "(overlap or flipped neighbour)")
    twin = np.isin(ends * n + starts, unique)
    lone = np.sort(keys[~twin])
    segments = np.asarray(boundary_segments, dtype=np.int64)
    expected = np.sort(segments[:, 0] * n + segments[:, 1])
    if len(lone) != len(expected) or np.any(lone != expected):
        problems.append(f"the mesh's open edges ({len(lone)}) are not the boundary segments "
                        f"({len(expected)}): a hole, an overlap or a wrong boundary")
    return problems


def mesh_stats(vertices, uv, triangles):
    """Counts, angle and area figures of a mesh, as a dict of plain values."""
    angles = min_angles(vertices, triangles)
    return {
        "n_vertices": int(len(vertices)),
        "n_triangles": int(len(triangles)),
        "min_angle": float(angles.min()) if len(angles) else 0.0,
        "fraction_min_angle_30": float(np.mean(angles >= 30.0)) if len(angles) else 0.0,
        "angle_histogram": angle_histogram(angles).tolist(),
        "area": float(triangle_areas(vertices, triangles).sum()),
        "n_inverted": int((signed_uv_areas(uv, triangles) <= 0).sum()),
    }


def _half_edge_twins(triangles, n):
    """For each half-edge (triangle t, side k from corner k to k+1): its twin's flat index or -1."""
    starts = triangles.ravel()
    ends = triangles[:, [1, 2, 0]].ravel()
    keys = starts * n + ends
    order = np.argsort(keys)
    sorted_keys = keys[order]
    wanted = ends * n + starts
    position = np.minimum(np.searchsorted(sorted_keys, wanted), len(keys) - 1)
    return np.where(sorted_keys[position] == wanted, order[position], -1)


def swap_edges(vertices, uv, triangles, max_passes=20):
    """Swap interior edges where that raises the smaller minimum angle of the two triangles.

    Only swaps that keep both new triangles counterclockwise in (u, v) are made, so the
    mesh stays a valid triangulation; boundary edges are never swapped. Each pass swaps a
    set of edges no two of which share a triangle, best gains first.

    Parameters
    ----------
    vertices : ndarray, shape (n, 3)
    uv : ndarray, shape (n, 2)
    triangles : ndarray, shape (m, 3), int

    Returns
    -------
    ndarray, shape (m, 3)
        The new triangles (the input array is not changed).
    """
    triangles = np.array(triangles, dtype=np.int64)
    n = len(vertices)
    m = len(triangles)
    for _ in range(max_passes):
        twin = _half_edge_twins(triangles, n)
        half = np.flatnonzero(twin > np.arange(3 * m))  # each interior edge once
        if len(half) == 0:
            break
        t, k = np.divmod(half, 3)
        t2, k2 = np.divmod(twin[half], 3)
        p = triangles[t, k]
        q = triangles[t, (k + 1) % 3]
        r = triangles[t, (k + 2) % 3]
        s = triangles[t2, (k2 + 2) % 3]
        old = np.minimum(min_angles(vertices, np.column_stack([p, q, r])),
                         min_angles(vertices, np.column_stack([q, p, s])))
        first = np.column_stack([p, s, r])
        second = np.column_stack([s, q, r])
        new = np.minimum(min_angles(vertices, first), min_angles(vertices, second))
        gain = new - old
        ok = (gain > 1e-6) & (signed_uv_areas(uv, first) > 0) & (signed_uv_areas(uv, second) > 0)
        if not np.any(ok):
            break
        candidates = np.flatnonzero(ok)
        candidates = candidates[np.argsort(-gain[candidates], kind="stable")]
        # a triangle takes part in at most one swap per pass: its best candidate
        owner = np.full(m, -1, dtype=np.int64)
        for side in (t2, t):  # t written last wins ties, harmless: both must agree below
            owner[side[candidates[::-1]]] = candidates[::-1]
        chosen = candidates[(owner[t[candidates]] == candidates)
                            & (owner[t2[candidates]] == candidates)]
        if len(chosen) == 0:
            break
        triangles[t[chosen]] = first[chosen]
        triangles[t2[chosen]] = second[chosen]
    return triangles


def _vertex_triangle_matrix(triangles, n):
    """Sparse (n, m) incidence of vertices in triangles."""
    from scipy.sparse import csr_matrix
    m = len(triangles)
    return csr_matrix((np.ones(3 * m), (triangles.ravel(), np.repeat(np.arange(m), 3))),
                      shape=(n, m))


def smooth(surface, uv, triangles, n_fixed, iterations=3):
    """Laplacian smoothing in the surface metric; boundary nodes fixed; no worse triangles.

    Each free node moves towards the 3D centroid of its neighbours, the step taken in the
    tangent plane (least squares in du, dv). A node's move is kept only if no triangle
    around it inverts in (u, v) and the worst minimum angle around it does not drop.

    Parameters
    ----------
    surface : Surface
    uv : ndarray, shape (n, 2)
    triangles : ndarray, shape (m, 3), int
    n_fixed : int
        The first ``n_fixed`` nodes (the boundary) never move.
    iterations : int

    Returns
    -------
    ndarray, shape (n, 2)
        The new parameters.
    """
    from scipy.sparse import coo_matrix
    uv = np.array(uv, dtype=np.float64)
    n = len(uv)
    if n <= n_fixed:
        return uv
    pairs = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    # each interior edge appears twice (once per direction): weights of 1 either way
    adjacency = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    adjacency = ((adjacency + adjacency.T) > 0).astype(np.float64)
    degree = np.asarray(adjacency.sum(axis=1)).ravel()
    incidence = _vertex_triangle_matrix(triangles, n)
    free = np.arange(n) >= n_fixed
    xyz, du, dv = surface.evaluate(uv)
    for _ in range(iterations):
        angles = min_angles(xyz, triangles)
        # a move may lower a node's worst angle only while it stays at least GUARD degrees
        floor = np.minimum(_min_per_vertex(incidence, angles), _SMOOTHING_GUARD) - 1e-9
        step3 = adjacency @ xyz / np.maximum(degree, 1)[:, None] - xyz
        e, f, g = first_fundamental_form(du, dv)
        b1 = np.einsum("ij,ij->i", du, step3)
        b2 = np.einsum("ij,ij->i", dv, step3)
        det = e * g - f * f
        step = np.column_stack([g * b1 - f * b2, e * b2 - f * b1]) / det[:, None]
        moving = free & np.isfinite(step).all(axis=1)
        trial = uv.copy()
        trial[moving] += step[moving]
        while True:
            trial_xyz = surface.evaluate(trial)[0]
            new_angles = min_angles(trial_xyz, triangles)
            bad_triangle = (signed_uv_areas(trial, triangles) <= 0)
            bad = (incidence @ bad_triangle.astype(np.float64)) > 0
            bad |= _min_per_vertex(incidence, new_angles) < floor
            bad &= moving
            if not np.any(bad):
                break
            moving &= ~bad
            trial[bad] = uv[bad]
        if not np.any(moving):
            break
        uv = trial
        xyz, du, dv = surface.evaluate(uv)
    return uv


def _min_per_vertex(incidence, values):
    """Minimum over the triangles around each vertex of a per-triangle value (inf if none)."""
    counts = np.diff(incidence.indptr)
    result = np.full(len(counts), np.inf)
    used = counts > 0
    result[used] = np.minimum.reduceat(values[incidence.indices], incidence.indptr[:-1][used])
    return result


def improve(surface, uv, triangles, n_fixed, rounds=2):
    """Edge swaps then smoothing, ``rounds`` times, then a last round of swaps.

    Returns
    -------
    uv : ndarray, shape (n, 2)
    triangles : ndarray, shape (m, 3)
    """
    for _ in range(rounds):
        triangles = swap_edges(surface.evaluate(uv)[0], uv, triangles)
        uv = smooth(surface, uv, triangles, n_fixed)
    return uv, swap_edges(surface.evaluate(uv)[0], uv, triangles)
