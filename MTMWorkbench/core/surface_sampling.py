"""Points sampled on a triangle mesh's faces, so that a coarse scanner mesh reads like a
point scan of the same surface.

A scanner's own mesh has edges of 13-19 mm: its vertices alone are far too sparse for the
point-based stages (outlier cleaning, unit detection, sections). `sample_faces` fills its
faces with a deterministic barycentric lattice: no random numbers, and no outcome that
depends on a floating-point tie, so the same file gives the same points on any machine.
"""

import numpy as np

#: Relative slack on ``length / spacing`` before it is rounded up, so that a ratio which
#: is a whole number up to rounding error does not gain a subdivision on one machine and
#: not on another.
_TIE_SLACK = 1e-9


def _subdivisions(lengths, spacing):
    """Segments of at most ``spacing`` (up to `_TIE_SLACK`) each length is cut into (>= 1)."""
    return np.maximum(np.ceil(lengths / spacing * (1.0 - _TIE_SLACK)), 1.0).astype(np.int64)


def _lengths(vectors):
    """Euclidean lengths of row vectors, shape (m, 3) -> (m,), element-wise IEEE (no BLAS)."""
    return np.sqrt(vectors[:, 0] * vectors[:, 0] + vectors[:, 1] * vectors[:, 1] + vectors[:, 2] * vectors[:, 2])


def _interior_weights(n):
    """Barycentric weights (i, j, k) / n with i, j, k >= 1 and i + j + k = n, shape (q, 3)."""
    i, j = np.meshgrid(np.arange(1, n), np.arange(1, n), indexing="ij")
    inside = i + j <= n - 1
    i, j = i[inside], j[inside]
    return np.column_stack([i, j, n - i - j]).astype(np.float64) / n


def sample_faces(points, faces, spacing, max_points=None):
    """Sample the surface of a triangle mesh into points about ``spacing`` apart.

    ``spacing`` plays the part of a point scanner's row pitch. Every edge, shared or not,
    gets its own evenly spaced points once (``ceil(length / spacing)`` segments), so that
    no point is repeated where triangles meet; every triangle gets the interior points of
    a barycentric lattice of ``n`` subdivisions, ``n`` the smallest whole number for which
    each lattice cell (the triangle scaled by ``1 / n``) has no point farther than
    ``spacing / sqrt(2)`` from its corners, as on a square grid of pitch ``spacing``.
    With the mesh's vertices the samples leave no point of a face farther than about
    0.8 ``spacing`` from a sample (0.71 on a regular grid). Within a triangle the points
    are uniform in area; across triangles of one shape the density is the same (at
    least ``1 / spacing**2`` on right isosceles triangles and ``0.77 / spacing**2`` on
    equilateral ones, more where the subdivisions are rounded up on small triangles, and
    more on slivers).

    The result depends on nothing but the input: no random numbers, and a subdivision
    count is rounded up with a small slack so that no float tie decides it.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Mesh vertices, finite.
    faces : array_like, shape (m, 3), int
        Triangles indexing ``points``. Degenerate triangles are harmless (their samples
        fall on a segment or a point).
    spacing : float
        Pitch of the samples, in the points' unit; > 0.
    max_points : int, optional
        Most samples to return: where ``spacing`` would give more (a mesh of huge
        triangles), it is widened until they fit.

    Returns
    -------
    ndarray, shape (k, 3), float64
        The new points: on the edges (end points excluded), then inside the triangles,
        grouped by subdivision count. The vertices themselves are not repeated: stack
        them with the result for the whole sampled surface. ``k`` is 0 when every edge
        is already at most ``spacing`` long.

    Raises
    ------
    ValueError
        For a non-positive or non-finite ``spacing``, or faces of the wrong shape or
        indexing outside ``points``.

    Examples
    --------
    >>> square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> sample_faces(square, [[0, 1, 2], [0, 2, 3]], 0.5).shape  # 1 per side, 2 on the diagonal
    (6, 3)
    """
    spacing = float(spacing)
    if not np.isfinite(spacing) or spacing <= 0.0:
        raise ValueError(f"spacing must be a positive length, not {spacing!r}")
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces)
    if faces.size == 0:
        return np.empty((0, 3))
    if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
        raise ValueError(f"faces must be integers of shape (m, 3), not {faces.dtype} {faces.shape}")
    faces = faces.astype(np.int64)
    if faces.min() < 0 or faces.max() >= len(points):
        raise ValueError("faces index points out of range")
    edges = np.unique(np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    edge_lengths = _lengths(points[edges[:, 1]] - points[edges[:, 0]])
    corners = points[faces]  # (m, 3 corners, 3)
    # A lattice cell is covered as a square grid of pitch ``spacing`` covers the plane.
    cell_sizes = _covering_radius(corners) * np.sqrt(2.0)
    while True:
        segments = _subdivisions(edge_lengths, spacing)
        n = _subdivisions(cell_sizes, spacing)
        count = int((segments - 1).sum()) + int(((n - 1) * (n - 2) // 2).sum())
        if max_points is None or count <= max_points:
            break
        spacing *= 1.01 * np.sqrt(count / max(int(max_points), 1))
    return np.concatenate([_edge_samples(points, edges, segments), _interior_samples(corners, n)])


def _edge_samples(points, edges, segments):
    """Points strictly inside each edge (sorted vertex pairs) cut into ``segments``."""
    inner = segments - 1
    if not inner.sum():
        return np.empty((0, 3))
    start, end = points[edges[:, 0]], points[edges[:, 1]]
    edge = np.repeat(np.arange(len(edges)), inner)
    step = np.arange(int(inner.sum())) - np.repeat(np.cumsum(inner) - inner, inner) + 1
    t = (step / segments[edge])[:, None]
    return start[edge] * (1.0 - t) + end[edge] * t


def _covering_radius(corners):
    """How far a point of each triangle can be from its nearest corner, shape (m,).

    The circumradius of an acute triangle; half the longest edge of any other (its
    circumcentre lies outside it). Both agree on a right triangle, so no tie matters.
    """
    edges = [_lengths(corners[:, 1] - corners[:, 0]), _lengths(corners[:, 2] - corners[:, 1]),
             _lengths(corners[:, 0] - corners[:, 2])]
    longest = np.maximum.reduce(edges)
    squares = edges[0] * edges[0] + edges[1] * edges[1] + edges[2] * edges[2]
    double_area = _lengths(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))
    acute = (squares > 2.0 * longest * longest * (1.0 + _TIE_SLACK)) & (double_area > 0.0)
    radius = 0.5 * longest
    radius[acute] = edges[0][acute] * edges[1][acute] * edges[2][acute] / (2.0 * double_area[acute])
    return radius


def _interior_samples(corners, n):
    """The interior points of each triangle's lattice of ``n`` subdivisions, grouped by n."""
    blocks = []
    for count in np.unique(n[n >= 3]).tolist():  # fewer than 3 subdivisions: no interior point
        weights = _interior_weights(count)  # (q, 3)
        blocks.append(np.einsum("qc,tcx->tqx", weights, corners[n == count]).reshape(-1, 3))
    return np.concatenate(blocks) if blocks else np.empty((0, 3))


#: The mesh's bottom: its lowest vertices, this fraction of them.
BOTTOM_VERTEX_FRACTION = 0.01

#: Fewest faces at an open bottom that read as a scanner's rows there: round two soles a
#: mesh has dozens; a point file with a stray face or two (which can be as tall as the
#: body) stands on its lowest point.
MIN_BOTTOM_FACES = 10


def floor_below_mesh(vertices, faces):
    """How far below a scanner mesh's lowest vertex the floor lies, in the vertices' unit.

    A scanner meshes its range images on a subset of their rows, so where its surface
    stops at the bottom (an open edge: the soles are not seen) the lowest vertex is some
    way above the lowest surface seen: anywhere up to one row above it, half a row on
    average. A row's height there is read off the mesh itself, as the median height
    (vertical extent) of the faces at its open bottom: those with a corner on the mesh's
    boundary among the lowest :data:`BOTTOM_VERTEX_FRACTION` of its vertices. Half of that
    is returned. A mesh closed at the bottom (a filled sole), or with fewer than
    :data:`MIN_BOTTOM_FACES` faces there, stands on its lowest vertex.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertices with z up (the floor below), finite.
    faces : array_like, shape (m, 3), int
        Triangles indexing ``vertices``.

    Returns
    -------
    float
        >= 0; 0 for an empty mesh or one closed at the bottom.
    """
    vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if not len(faces):
        return 0.0
    used = np.unique(faces)
    z = vertices[:, 2]
    count = max(1, int(np.ceil(BOTTOM_VERTEX_FRACTION * len(used))))
    # The count-th lowest height, not a quantile's interpolation: no tie to round.
    limit = np.partition(z[used], count - 1)[count - 1]
    edges, uses = np.unique(np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0,
                            return_counts=True)
    rim = np.zeros(len(vertices), dtype=bool)
    rim[edges[uses == 1].ravel()] = True
    rim &= z <= limit
    bottom = rim[faces].any(axis=1)
    if bottom.sum() < MIN_BOTTOM_FACES:
        return 0.0
    corner_z = z[faces[bottom]]
    return float(0.5 * np.median(corner_z.max(axis=1) - corner_z.min(axis=1)))
