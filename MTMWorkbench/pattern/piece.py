"""A flat mesh piece -> a :class:`~MTMWorkbench.pattern.types.PatternPiece`.

The net (sew) line is the piece's outer boundary, chained from its boundary stretches in
the order of its landmark cycle; the cut line is the net line offset outwards by the seam
allowance (shapely, mitred corners), with none along a stretch on the fold; the grain
line, internal lines, landmarks and notches are carried from 3D into the plane through
the flattened mesh. Entry point: :func:`pattern_piece`. Units are millimetres.
"""

import numpy as np
from scipy.spatial import cKDTree
from shapely.geometry import LineString, Point, Polygon, JOIN_STYLE
from shapely.geometry.polygon import orient
from shapely.ops import polygonize, unary_union

from MTMWorkbench.core.schemes import cycle_stretches, stretch_name
from MTMWorkbench.defaults import SEAM_ALLOWANCE_MM
from MTMWorkbench.errors import GeometryError
from MTMWorkbench.pattern.allowance import MITRE_LIMIT, edge_allowances, grow_by_edges
from MTMWorkbench.pattern.types import Notch, PatternPiece
from MTMWorkbench.core.triangles import triangle_areas

#: The grain line spans this fraction of the piece's extent along the grain.
GRAIN_FRACTION = 0.6
#: A point mapped within this distance (mm) of the net line is on it: it becomes a notch.
NOTCH_TOLERANCE = 0.5
#: A 3D point (landmark, internal-line point) farther than this (mm) from the mesh is not
#: on the piece.
OFF_MESH_TOLERANCE = 5.0
#: The cut line of a piece on the fold runs through the fold's corners within this fraction
#: of the piece's extent (a check on the clipping, not a tolerance the user sees).
FOLD_TOLERANCE = 1e-9

#: A part of a cut line's polygon smaller than this is a floating-point sliver, mm^2 (a
#: fold stretch that wavers across its chord by nanometres leaves zero-area pockets).
SLIVER_AREA_MM2 = 1e-6


def _oriented_stretches(where, boundary_paths, corners):
    """The stretches as vertex-index paths, each running from ``corners[i]`` to ``corners[i+1]``."""
    names = [stretch_name(a, b) for a, b in cycle_stretches(corners)]
    if len(set(names)) != len(names):
        raise GeometryError(where, f"the corner cycle {'-'.join(corners)} names a stretch twice")
    paths = []
    for name in names:
        if name not in boundary_paths:
            raise GeometryError(where, f"no boundary path for the stretch {name} "
                                f"(known: {', '.join(sorted(boundary_paths)) or 'none'})")
        path = np.asarray(boundary_paths[name]).astype(np.int64).ravel()
        if len(path) < 2:
            raise GeometryError(where, f"the boundary path {name} has fewer than 2 vertices")
        paths.append(path)
    # The first stretch's direction is the one whose start is an end of the last stretch
    # and whose end is an end of the second one.
    ends_before, ends_after = {paths[-1][0], paths[-1][-1]}, {paths[1][0], paths[1][-1]}
    first = paths[0]
    if not (first[0] in ends_before and first[-1] in ends_after):
        first = first[::-1]
    if not (first[0] in ends_before and first[-1] in ends_after):
        raise GeometryError(where, f"the boundary path {names[0]} does not chain to "
                            f"{names[-1]} and {names[1]} (no shared end vertex)")
    oriented = [first]
    for name, path in zip(names[1:], paths[1:]):
        if path[-1] == oriented[-1][-1]:
            path = path[::-1]
        if path[0] != oriented[-1][-1]:
            raise GeometryError(where, f"the boundary path {name} does not start where "
                                f"the path before it ends (vertex {oriented[-1][-1]})")
        oriented.append(path)
    if oriented[-1][-1] != oriented[0][0]:
        raise GeometryError(where, f"the boundary paths do not close: {names[-1]} ends at "
                            f"vertex {oriented[-1][-1]}, {names[0]} starts at {oriented[0][0]}")
    return names, oriented


def _signed_area(points):
    """Shoelace area of a closed polygon (n, 2), positive when counter-clockwise."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _closest_on_triangles(points, a, b, c):
    """Closest point of triangle (a, b, c) to each point, all of shape (k, 3).

    Returns
    -------
    barycentric : ndarray, shape (k, 3)
        Weights of a, b, c of the closest point.
    distance : ndarray, shape (k,)
    """
    e1, e2, w = b - a, c - a, points - a
    g11, g12, g22 = (np.einsum("ij,ij->i", p, q) for p, q in ((e1, e1), (e1, e2), (e2, e2)))
    r1, r2 = np.einsum("ij,ij->i", e1, w), np.einsum("ij,ij->i", e2, w)
    det = g11 * g22 - g12 * g12
    with np.errstate(divide="ignore", invalid="ignore"):
        s, t = (g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det
    inside = (s >= 0) & (t >= 0) & (s + t <= 1)
    options = [np.stack([1 - s - t, s, t], axis=1)]
    distances = [np.where(inside, np.linalg.norm(w - s[:, None] * e1 - t[:, None] * e2, axis=1),
                          np.inf)]
    # Outside the triangle (or degenerate) the closest point is on one of its sides.
    for i, j, start, end in ((0, 1, a, b), (1, 2, b, c), (2, 0, c, a)):
        side = end - start
        length2 = np.einsum("ij,ij->i", side, side)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.clip(np.einsum("ij,ij->i", points - start, side) / length2, 0.0, 1.0)
        u = np.where(length2 > 0, u, 0.0)
        weights = np.zeros((len(points), 3))
        weights[:, i], weights[:, j] = 1.0 - u, u
        options.append(weights)
        distances.append(np.linalg.norm(points - start - u[:, None] * side, axis=1))
    best = np.argmin(np.stack(distances, axis=1), axis=1)
    rows = np.arange(len(points))
    return np.stack(options, axis=1)[rows, best], np.stack(distances, axis=1)[rows, best]


class MeshMap:
    """Carries 3D points on a mesh to the plane by their barycentric coordinates.

    Candidate triangles come from a k-d tree of triangle centroids: the closest triangle
    of a point is within (distance to the nearest centroid + largest centroid-to-corner
    distance) of it, so the search is exact.
    """

    def __init__(self, vertices_3d, triangles, uv):
        self.corners = vertices_3d[triangles]
        self.uv_corners = uv[triangles]
        centroids = self.corners.mean(axis=1)
        self.reach = float(np.linalg.norm(self.corners - centroids[:, None], axis=2).max())
        self.tree = cKDTree(centroids)

    def __call__(self, points):
        """Flat positions (k, 2) and 3D distances to the mesh (k,) of points (k, 3)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        nearest, _ = self.tree.query(points)
        candidates = self.tree.query_ball_point(points, nearest + self.reach + 1e-9)
        owner = np.repeat(np.arange(len(points)), [len(c) for c in candidates])
        triangle = np.concatenate([np.asarray(c, dtype=np.int64) for c in candidates])
        corners = self.corners[triangle]
        weights, distance = _closest_on_triangles(points[owner], corners[:, 0], corners[:, 1],
                                                  corners[:, 2])
        # The best candidate of every point: sort by (point, distance), take each first.
        order = np.lexsort((distance, owner))
        first = order[np.r_[0, np.flatnonzero(np.diff(owner[order])) + 1]]
        flat = np.einsum("ij,ijk->ik", weights[first], self.uv_corners[triangle[first]])
        return flat, distance[first]


def _grain_direction(where, grain_3d, vertices_3d, triangles, uv):
    """Unit 2D image of the 3D grain, the area-weighted mean of every triangle's map."""
    grain_3d = np.asarray(grain_3d, dtype=np.float64)
    if grain_3d.shape != (3,) or not np.all(np.isfinite(grain_3d)) or not grain_3d.any():
        raise ValueError(f"grain_3d must be a non-zero 3D direction, got {grain_3d!r}")
    p, q = vertices_3d[triangles], uv[triangles]
    edges_3d = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)  # (m, 3, 2)
    edges_2d = np.stack([q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]], axis=2)  # (m, 2, 2)
    # Jacobian of each triangle's 3D -> 2D linear map (its tangent plane onto the plane);
    # the pseudo-inverse drops the grain's component normal to the triangle.
    jacobian = edges_2d @ np.linalg.pinv(edges_3d)
    image = jacobian @ (grain_3d / np.linalg.norm(grain_3d))
    area = triangle_areas(vertices_3d, triangles)
    mean = (image * area[:, None]).sum(axis=0)
    # A unit grain in the plane of a nearly isometric map has an image of length about 1.
    if not np.linalg.norm(mean) > 0.1 * area.sum():
        raise GeometryError(where, "the grain direction is normal to the piece (or turns "
                            "round it): no grain line in the plane")
    return mean / np.linalg.norm(mean)


def _grain_line(net_polygon, direction):
    """Grain segment (2, 2) along ``direction`` through the centroid, clipped to the net."""
    anchor = net_polygon.centroid
    if not net_polygon.contains(anchor):
        anchor = net_polygon.representative_point()
    centre = np.array(anchor.coords[0])
    along = np.asarray(net_polygon.exterior.coords) @ direction
    half = 0.5 * GRAIN_FRACTION * float(along.max() - along.min())
    segment = LineString([centre - half * direction, centre + half * direction])
    clipped = segment.intersection(net_polygon)
    parts = getattr(clipped, "geoms", [clipped])
    part = min((g for g in parts if g.length > 0), key=lambda g: g.distance(anchor))
    ends = np.asarray(part.coords)[[0, -1]]
    return ends if (ends[1] - ends[0]) @ direction > 0 else ends[::-1]


#: Landmarks marked by a drill hole where they lie inside a piece (on a seam they are
#: notched): the bust point, which the fitter needs on a dartless or darted front.
DRILLED_LANDMARKS = ("BP",)


#: Drill holes closer than this are one (a dart drafted to BP ends on BP's own hole), mm.
DRILL_MERGE_MM = 0.5


def _distinct(points):
    """The points, each within :data:`DRILL_MERGE_MM` of an earlier one left out, shape (k, 2)."""
    kept = []
    for point in points:
        if all(np.hypot(*(np.asarray(point) - other)) > DRILL_MERGE_MM for other in kept):
            kept.append(np.asarray(point, dtype=float))
    return np.array(kept).reshape(-1, 2)


def outward_normal(net, point, tolerance):
    """Outward unit normal (2,) of the counter-clockwise net line (n, 2) at a point on it.

    At a vertex (within ``tolerance``) it bisects the normals of the two sides there.
    """
    sides = np.roll(net, -1, axis=0) - net
    normals = np.stack([sides[:, 1], -sides[:, 0]], axis=1)  # right of a CCW side = outside
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    vertex_distance = np.linalg.norm(net - point, axis=1)
    at = int(np.argmin(vertex_distance))
    if vertex_distance[at] <= tolerance:
        normal = normals[at] + normals[at - 1]
    else:
        length2 = np.einsum("ij,ij->i", sides, sides)
        u = np.clip(np.einsum("ij,ij->i", point - net, sides) / length2, 0.0, 1.0)
        normal = normals[int(np.argmin(np.linalg.norm(net + u[:, None] * sides - point,
                                                      axis=1)))]
    return normal / np.linalg.norm(normal)


def _notch_specs(notch_points):
    """``notch_points`` as a list of (name, corner name or 3D point)."""
    if isinstance(notch_points, dict):
        return list(notch_points.items())
    specs = []
    for item in notch_points:
        if isinstance(item, str):
            specs.append((item, item))
        elif (isinstance(item, (tuple, list)) and len(item) == 2 and isinstance(item[0], str)):
            specs.append((item[0], item[1]))
        else:
            specs.append(("", item))
    return specs


def cut_line(where, net_polygon, seam_allowance, fold_points=None, edge_allowance=None):
    """The net polygon offset outwards by the allowance, (m, 2), counter-clockwise.

    With ``fold_points`` (the fold stretch (k, 2) along the counter-clockwise net) there is
    no allowance along the fold (see :func:`_clip_at_fold`) and the cut line starts at the
    fold's first corner. ``edge_allowance`` (n,), mm per edge of the polygon's exterior,
    gives each edge its own allowance (:mod:`MTMWorkbench.pattern.allowance`); without it,
    or where it is the same everywhere, every edge gets ``seam_allowance``.
    """
    if edge_allowance is not None:
        edge_allowance = np.asarray(edge_allowance, dtype=float)
        if np.ptp(edge_allowance) == 0:
            seam_allowance, edge_allowance = float(edge_allowance[0]), None
    if edge_allowance is not None:
        grown = grow_by_edges(orient(net_polygon, 1.0), edge_allowance)
    elif seam_allowance == 0:
        return np.asarray(net_polygon.exterior.coords)[:-1]
    else:
        grown = net_polygon.buffer(seam_allowance, join_style=JOIN_STYLE.mitre,
                                   mitre_limit=MITRE_LIMIT)
    if fold_points is not None:
        grown = _clip_at_fold(where, net_polygon, grown, fold_points)
    if grown.geom_type in ("MultiPolygon", "GeometryCollection"):
        parts = [g for g in grown.geoms if g.geom_type == "Polygon" and g.area > SLIVER_AREA_MM2]
        grown = parts[0] if len(parts) == 1 else grown
    if grown.geom_type != "Polygon" or grown.is_empty:
        raise GeometryError(where, f"the seam allowance gives a {grown.geom_type}, "
                            "not one polygon")
    # An inlet narrower than twice the allowance closes into a hole: the cut line is the
    # outer boundary only.
    cut = np.asarray(orient(Polygon(grown.exterior), 1.0).exterior.coords)[:-1]
    if fold_points is None:
        return cut
    scale = float(np.ptp(cut, axis=0).max())
    for corner in (fold_points[0], fold_points[-1]):
        cut = _through(cut, np.asarray(corner, dtype=float), FOLD_TOLERANCE * scale)
        if cut is None:
            raise GeometryError(where, "the cut line does not run through the fold's corners "
                                "(a neighbouring stretch crosses the fold line?)")
    to_start = np.linalg.norm(cut - fold_points[0], axis=1)
    return np.roll(cut, -int(np.argmin(to_start)), axis=0)


def _through(ring, point, tolerance):
    """The closed polyline ``ring`` (m, 2) with ``point`` as one of its vertices: where it
    runs through the point between two vertices (the union of the allowance strips drops a
    corner that lies on a straight run) the point is put in; None if the ring misses it by
    more than ``tolerance``."""
    ring = ring[np.linalg.norm(ring - np.roll(ring, 1, axis=0), axis=1) > 0]  # no repeated vertex
    if np.linalg.norm(ring - point, axis=1).min() <= tolerance:
        return ring
    a, b = ring, np.roll(ring, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    gaps = np.linalg.norm(a + t[:, None] * ab - point, axis=1)
    i = int(np.argmin(gaps))
    if gaps[i] > tolerance:
        return None
    return np.insert(ring, i + 1, point, axis=0)


def _clip_at_fold(where, net_polygon, grown, fold_points):
    """The grown net with no seam allowance along the fold stretch, a shapely geometry.

    The fold of the fabric is the straight line through the fold stretch's two corners (the
    chord): the allowance is cut off there, so the neighbouring stretches' allowance ends on
    that line extended, and the cut line runs along the chord between the corners. The
    flattened fold stretch is nearly straight but not exactly, and the cut line must never
    cut into the net: where the stretch bulges out past the chord the net itself is the cut
    line (the cut runs through the stretch's points); where it bulges in, the pocket
    between stretch and chord is filled and the cut follows the chord, the fold itself (a
    cut inside the chord would cut the folded fabric through).

    Limits: at a fold corner sharper than about 30 degrees the mitre limit's bevel ends
    the neighbour's allowance before the fold line; a net part past the fold line (a
    corner of more than 180 degrees there, which no piece cut on the fold has) keeps no
    allowance, the cut line runs along the net.
    """
    start, end = fold_points[0], fold_points[-1]
    length = float(np.linalg.norm(end - start))
    if not length > 0:
        raise GeometryError(where, "the fold stretch starts and ends at the same point")
    along = (end - start) / length
    inward = np.array([-along[1], along[0]])  # the net is counter-clockwise: inside is left
    bounds = np.asarray(grown.bounds).reshape(2, 2)
    reach = 4.0 * float(np.linalg.norm(bounds[1] - bounds[0]) + length)
    # The piece's side of the chord; the corners are vertices so the clip runs through them.
    half_plane = Polygon([start - reach * along, start, end, end + reach * along,
                          end + reach * (along + inward), start + reach * (inward - along)])
    fold_line = LineString(fold_points)
    pockets = [p for p in polygonize(unary_union([fold_line, LineString([end, start])]))
               if p.area > SLIVER_AREA_MM2]
    return unary_union([grown.intersection(half_plane), net_polygon, *pockets])


def _square_to(stretches, corner, point, seams):
    """Outward unit normals, square to the stretches a notch at ``corner`` marks (see
    `pattern_piece`'s ``seams``); empty: bisect the corner."""
    if seams is None:
        return []
    ends = []
    for name, points in stretches.items():
        points = np.asarray(points, dtype=float)
        if np.array_equal(points[0], point):
            ends.append((name, points[1] - points[0]))
        elif np.array_equal(points[-1], point):
            ends.append((name, points[-1] - points[-2]))
    chosen = [e for e in ends if e[0] in seams]
    if not chosen:
        chosen = [e for e in ends if not any(c.endswith(".apex") for c in e[0].split("-"))]
        chosen = chosen if len(chosen) == 1 else []
    return [np.array([d[1], -d[0]]) / np.linalg.norm(d) for _, d in chosen if np.linalg.norm(d) > 0]


def stretch_allowances(stretches, fold, seam_allowance, allowances=None):
    """Stretch name -> allowance, mm: ``allowances``' value, else ``seam_allowance``; none on
    the fold."""
    for stretch, mm in (allowances or {}).items():
        if not (np.isfinite(mm) and mm >= 0):
            raise ValueError(f"the seam allowance of {stretch} must be >= 0 mm, got {mm!r}")
    own = {n: float((allowances or {}).get(n, seam_allowance)) for n in stretches}
    if fold is not None:
        own[fold] = 0.0
    return own


def piece_cut_line(where, polygon, stretches, fold, allowances):
    """`cut_line` of a piece's (dart-closed) net polygon with each stretch's own allowance."""
    fold_points = None if fold is None else stretches[fold]
    values = set(v for n, v in allowances.items() if n != fold)
    if len(values) <= 1:
        return cut_line(where, polygon, values.pop() if values else 0.0, fold_points)
    net = np.asarray(orient(polygon, 1.0).exterior.coords)[:-1]
    return cut_line(where, Polygon(net), 0.0, fold_points, edge_allowances(net, stretches, allowances))


def with_darts_closed(net_polygon, landmarks, darts):
    """The net polygon with each dart's open wedge (mouth, apex, twin) filled: the cut line
    runs straight across a dart's mouth, as the allowance is cut before the dart is sewn.

    The wedge is the net line's own run from the mouth round the apex to the twin, cut off
    by the straight chord between the two: the legs bow on the pattern, either way, and a
    straight-sided triangle in their place may touch the net at its corners only."""
    filled = orient(net_polygon, 1.0)
    for dart in darts:
        filled = _mouth_bridged(filled, [np.asarray(landmarks[c], dtype=float) for c in dart])
    return filled


def _mouth_bridged(polygon, corners):
    """``polygon`` with the run of its outline from ``corners[0]`` through ``corners[1]`` to
    ``corners[2]`` replaced by the straight chord; ``polygon`` itself where the corners are
    not on its outline or the chord would cross it."""
    ring = np.asarray(polygon.exterior.coords)[:-1]
    scale = float(np.ptp(ring, axis=0).max())
    at = []
    for corner in corners:
        distance = np.hypot(*(ring - corner).T)
        nearest = int(np.argmin(distance))
        if distance[nearest] > 1e-6 * scale:
            return polygon
        at.append(nearest)
    mouth, apex, twin = at
    n = len(ring)
    steps = lambda a, b: (b - a) % n  # noqa: E731 (from a to b along the outline)
    if steps(mouth, apex) < steps(mouth, twin):
        kept = [(twin + k) % n for k in range(steps(twin, mouth) + 1)]
    else:
        kept = [(mouth + k) % n for k in range(steps(mouth, twin) + 1)]
    if len(kept) < 3 or len(kept) == n:
        return polygon
    bridged = Polygon(ring[kept])
    if not bridged.is_valid or bridged.area <= polygon.area:
        return polygon
    return orient(bridged, 1.0)


def _fold_name(fold):
    if fold is None or isinstance(fold, str):
        return fold
    return stretch_name(*fold)


def pattern_piece(name, uv, triangles, boundary_paths, corners, vertices_3d=None,
                  grain_3d=(0, 0, 1), internal_lines=None, notch_points=(), fold=None,
                  cut_count=2, seam_allowance=SEAM_ALLOWANCE_MM, label=(), darts=(), allowances=None,
                  seams=None, double_notches=False):
    """Build the pattern piece of a flattened mesh piece.

    Parameters
    ----------
    name : str
        Piece name (``"front"``).
    uv : array_like, shape (n, 2)
        Flat vertex positions (mm), e.g. ``FlatPieceResult.uv``.
    triangles : array_like, shape (m, 3), int
        The mesh triangles, counter-clockwise in ``uv``.
    boundary_paths : dict str -> array_like of int
        Stretch name (``"SNP-SP"``, landmark names sorted, joined by ``-``) -> vertex
        indices along that stretch of the outer boundary, in either direction.
    corners : list of str
        The landmark cycle round the piece; consecutive names (and the last with the
        first) name its stretches. Any orientation.
    vertices_3d : array_like, shape (n, 3), optional
        The same mesh in 3D (mm). Needed for ``grain_3d``, internal lines and 3D notch
        points; without it the grain is +v of ``uv`` (where the flattening puts it).
    grain_3d : array_like, shape (3,)
        Straight-grain direction on the body.
    internal_lines : dict str -> array_like, shape (k, 3), optional
        Polylines on the mesh (3D, mm), carried to the plane point by point.
    notch_points : dict or sequence
        Marks to carry over: ``{name: 3D point (3,) or corner name}``, or a sequence of
        corner names, ``(name, point)`` pairs or bare 3D points. A corner, or a point
        that lands within ``NOTCH_TOLERANCE`` mm of the net line, becomes a
        :class:`Notch` (and a landmark); a point inside becomes a landmark.
    fold : str or (str, str), optional
        The stretch on the fold of the fabric (``"FNP-FWP"`` or ``("FNP", "FWP")``). It gets
        no seam allowance: the cut line runs along the fold line (the straight line through
        the stretch's two corners), or along the stretch where it bulges out past that
        line, and the neighbouring stretches' allowance ends on the fold line. The cut line
        then starts at the stretch's first corner (``cut[0] == stretches[fold][0]``).
    cut_count : int
        How many to cut.
    seam_allowance : float
        mm, >= 0. The cut line is the net line offset outwards by it with mitred corners
        (bevelled where sharper than the mitre limit ``MITRE_LIMIT``), except along the fold.
        The allowance of the stretches ``allowances`` does not name.
    label : sequence of str
        Text lines of the piece's label.
    darts : sequence of (str, str, str)
        Each dart's corners (mouth, apex, twin; :attr:`MTMWorkbench.core.schemes.Dart.corners`):
        the net line runs round the open dart, the cut line straight across its mouth.
    allowances : dict str -> float, optional
        Stretch name -> its own seam allowance, mm (a pattern maker's 6 mm at the neck and
        15 mm at the side; :mod:`MTMWorkbench.pattern.allowance`). Where two allowances
        meet at a corner the cut line is mitred, or squared off where a mitre would run out.
    seams : collection of str, optional
        The stretches sewn to another piece. A notch at a corner is then made square to each
        seam that ends there (from the end of that seam's allowance, not from a mitre's
        point), or, with no seam there, to the one stretch there that is not a dart leg;
        without ``seams`` it bisects the corner.
    double_notches : bool
        Every notch drawn doubled (:func:`MTMWorkbench.pattern.notches.drawn_notches`): a
        back piece.

    Returns
    -------
    PatternPiece
        ``net`` counter-clockwise starting at ``corners[0]``; ``stretches`` along it;
        ``landmarks`` with every corner.

    Raises
    ------
    GeometryError
        Non-finite ``uv``, missing or unchained boundary paths, a net line with fewer
        than 3 points or crossing itself, a grain normal to the piece, a fold that is not
        one of the stretches (or whose cut line misses its corners), points off the mesh.
    """
    where = f"pattern piece {name}"
    uv = np.asarray(uv, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    if uv.ndim != 2 or uv.shape[1] != 2 or not len(uv):
        raise GeometryError(where, f"uv must have shape (n, 2), got {uv.shape}")
    if not np.all(np.isfinite(uv)):
        raise GeometryError(where, f"{int(np.sum(~np.isfinite(uv).all(axis=1)))} flat "
                            "positions are not finite")
    if triangles.ndim != 2 or triangles.shape[1] != 3 or not len(triangles) \
            or triangles.min() < 0 or triangles.max() >= len(uv):
        raise GeometryError(where, "triangles must have shape (m, 3) with indices into uv")
    if not seam_allowance >= 0 or not np.isfinite(seam_allowance):
        raise ValueError(f"seam_allowance must be >= 0 mm, got {seam_allowance!r}")
    corners = list(corners)
    if len(corners) < 3:
        raise GeometryError(where, f"needs at least 3 corners, got {len(corners)}")
    names, paths = _oriented_stretches(where, boundary_paths, corners)
    if any(p.min() < 0 or p.max() >= len(uv) for p in paths):
        raise GeometryError(where, "a boundary path has vertex indices outside uv")

    corner_vertex = {c: p[0] for c, p in zip(corners, paths)}
    loop = np.concatenate([p[:-1] for p in paths])
    if len(loop) < 3:
        raise GeometryError(where, f"the net line has {len(loop)} points, fewer than 3")
    if _signed_area(uv[loop]) < 0:
        # Walk the cycle the other way; the net still starts at corners[0].
        loop = np.roll(loop[::-1], 1)
        paths = [p[::-1] for p in paths]
    net = uv[loop]
    net_polygon = Polygon(net)
    if len(np.unique(loop)) != len(loop) or not net_polygon.is_valid \
            or not net_polygon.area > 0:
        raise GeometryError(where, "the net line crosses or touches itself (not a simple "
                            "polygon)")
    stretches = {n: uv[p] for n, p in zip(names, paths)}
    landmarks = {c: uv[v].copy() for c, v in corner_vertex.items()}

    mesh_map = None
    if vertices_3d is not None:
        vertices_3d = np.asarray(vertices_3d, dtype=np.float64)
        if vertices_3d.shape != (len(uv), 3) or not np.all(np.isfinite(vertices_3d)):
            raise GeometryError(where, f"vertices_3d must be finite with shape ({len(uv)}, 3)")
        mesh_map = MeshMap(vertices_3d, triangles, uv)
        direction = _grain_direction(where, grain_3d, vertices_3d, triangles, uv)
    else:
        direction = np.array([0.0, 1.0])

    def to_plane(what, points):
        if mesh_map is None:
            raise ValueError(f"{what}: 3D points need vertices_3d")
        flat, distance = mesh_map(points)
        if distance.max() > OFF_MESH_TOLERANCE:
            raise GeometryError(where, f"{what} is {distance.max():.1f} mm off the piece's "
                                f"mesh (more than {OFF_MESH_TOLERANCE} mm)")
        return flat

    lines = {line: to_plane(f"internal line {line}", points)
             for line, points in (internal_lines or {}).items()}

    scale = float(np.ptp(net, axis=0).max())
    notches, drilled = [], []
    for mark, spec in _notch_specs(notch_points):
        if isinstance(spec, str):
            if spec not in corner_vertex:
                raise GeometryError(where, f"notch {mark or spec}: {spec} is not a corner "
                                    f"({', '.join(corners)})")
            point = landmarks[spec]
            square = _square_to(stretches, spec, point, seams)
            if square:
                notches.extend(Notch(point.copy(), normal, mark) for normal in square)
                continue
        else:
            point = to_plane(f"point {mark or '(unnamed)'}", spec)[0]
            on_net = net_polygon.exterior
            if on_net.distance(Point(point)) > NOTCH_TOLERANCE:
                if mark:
                    landmarks[mark] = point
                    if mark in DRILLED_LANDMARKS:
                        drilled.append(point)
                continue
            point = np.array(on_net.interpolate(on_net.project(Point(point))).coords[0])
            if mark:
                landmarks[mark] = point
        notches.append(Notch(point.copy(), outward_normal(net, point, 1e-9 * scale), mark))

    fold = _fold_name(fold)
    if fold is not None and fold not in stretches:
        raise GeometryError(where, f"the fold {fold} is not a stretch of the piece "
                            f"({', '.join(names)})")
    own = stretch_allowances(stretches, fold, seam_allowance, allowances)
    cut = piece_cut_line(where, with_darts_closed(net_polygon, landmarks, darts), stretches, fold, own)
    return PatternPiece(
        name=name, net=net, cut=cut, allowances=own,
        seam_allowance=float(seam_allowance), stretches=stretches, internal_lines=lines,
        landmarks=landmarks, grain=_grain_line(net_polygon, direction), notches=notches,
        fold=fold, cut_count=int(cut_count), label=list(label),
        drill_holes=_distinct([landmarks[apex] for _, apex, _ in darts] + drilled),
        double_notches=bool(double_notches))
