"""Seam allowance that changes along the net line: 6 mm at a neck, 15 mm at a side seam.

A pattern maker adds a different allowance to each seam class (:data:`MTMWorkbench.defaults.
SEAM_ALLOWANCE_BY_CLASS_MM`) and, where two seams meet at a corner, carries both allowance
edges on until they cross (a mitre), so that each seam's allowance folds back along its own
line; where the crossing would run out too far (a sharp corner, or two allowances of
different widths meeting where the net line runs on straight) the corner is squared off
between the two edges' ends instead; where the narrower edge crosses the wider strip's end
before the corner (a 6 mm armhole meeting a 12 mm panel seam at a shallow corner), the cut
line steps down that strip's end to the narrower edge.

The grown region is the net polygon, one strip per net edge (the edge offset outwards by its
allowance) and one corner patch per convex vertex, united by shapely; a reflex vertex needs
no patch (the strips overlap there). Entry points: :func:`edge_allowances`,
:func:`grow_by_edges`. Millimetres throughout.
"""

import numpy as np
from shapely.geometry import JOIN_STYLE, LineString, Polygon
from shapely.ops import unary_union

#: A mitre whose point lies farther from its corner than this many times the wider of the
#: two allowances is squared off (the same limit as the uniform allowance's buffer).
MITRE_LIMIT = 2.0
#: A corner patch's point this close (a fraction of the patch's size) to a strip's end is that end.
SNAP = 1e-9


def edge_allowances(net, stretches, allowance_of):
    """The allowance of every edge of a closed net line, mm, shape (n,).

    Parameters
    ----------
    net : array_like, shape (n, 2)
        The closed net line (first point not repeated); edge i runs from ``net[i]`` to
        ``net[i + 1]``.
    stretches : dict str -> array_like, shape (k, 2)
        Boundary stretch name -> its polyline along (an earlier state of) the net line.
    allowance_of : dict str -> float
        Stretch name -> allowance, mm; every stretch of ``stretches`` must be named.

    Each edge takes the allowance of the stretch nearest its midpoint, so an edge that no
    stretch holds exactly (the straight cut across a closed dart's mouth) takes its
    neighbours'.
    """
    net = np.asarray(net, dtype=float)
    middles = 0.5 * (net + np.roll(net, -1, axis=0))
    names = list(stretches)
    distances = np.stack([_distance_to_polyline(middles, stretches[n]) for n in names], axis=1)
    # ties (a midpoint on a shared corner) go to the first stretch in order: deterministic
    return np.array([float(allowance_of[names[k]]) for k in np.argmin(distances, axis=1)])


def _distance_to_polyline(points, polyline):
    """Distance of each of ``points`` (m, 2) to the open ``polyline`` (k, 2), shape (m,)."""
    polyline = np.asarray(polyline, dtype=float).reshape(-1, 2)
    if len(polyline) == 1:
        return np.linalg.norm(points - polyline[0], axis=1)
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(np.einsum("mij,ij->mi", points[:, None, :] - a[None], ab) / length2, 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def _normals(net):
    sides = np.roll(net, -1, axis=0) - net
    normals = np.stack([sides[:, 1], -sides[:, 0]], axis=1)  # right of a CCW side = outside
    return normals / np.linalg.norm(normals, axis=1)[:, None], sides


def _clip(points, normal, offset):
    """The convex polygon ``points`` (k, 2) cut down to the half-plane ``p @ normal <= offset``."""
    kept = []
    for p, q in zip(points, np.roll(points, -1, axis=0)):
        fp, fq = p @ normal - offset, q @ normal - offset
        if fp <= 0:
            kept.append(p)
        if fp * fq < 0:
            kept.append(p + fp / (fp - fq) * (q - p))
    return np.array(kept).reshape(-1, 2)


def _corner_patch(vertex, a_in, n_in, a_out, n_out, overlap):
    """The polygon filling the gap at a convex corner between the strip of the edge arriving
    (allowance a_in, outward normal n_in) and the strip of the edge leaving (a_out, n_out).

    The gap is the wedge between the two strips' end caps (the rays from the corner along
    n_in and n_out), cut by both allowance lines: where they cross inside it, a mitre; where
    the narrower line meets the wider strip's end cap first, a step down the cap. A mitre
    reaching farther than :data:`MITRE_LIMIT` times the wider allowance from the corner is
    squared off across the corner's bisector at that distance (as shapely's mitre limit is).
    The patch reaches ``overlap`` mm back over each strip, so that rounding cannot leave a
    hairline between them where the step's point lies on a cap.
    """
    bisector = n_in + n_out
    spread = np.linalg.norm(bisector)  # 2 cos(half the turn); 0 where the net turns right back
    reach = MITRE_LIMIT * max(a_in, a_out)
    if spread < 1e-9:
        return Polygon([vertex, vertex + a_in * n_in, vertex + a_out * n_out])
    bisector = bisector / spread
    back_in, ahead_out = overlap * np.array([n_in[1], -n_in[0]]), overlap * np.array([-n_out[1], n_out[0]])
    far = 2.0 * reach / spread + max(a_in, a_out)  # the wedge's points that matter lie closer
    wedge = np.array([back_in, back_in + far * n_in, far * (n_in + n_out), ahead_out + far * n_out, ahead_out])
    for normal, offset in ((n_in, a_in), (n_out, a_out), (bisector, reach)):
        wedge = _clip(wedge, normal, offset)
    # the strips' cap ends, exactly as the strips compute them: shared points then merge
    ends = [vertex + a_in * n_in, vertex + a_out * n_out]
    points = [next((e for e in ends if np.linalg.norm(vertex + w - e) <= SNAP * far), vertex + w) for w in wedge]
    return Polygon(points) if len(points) >= 3 else Polygon()


def _runs(allowances):
    """(first edge, edge count) of each maximal run of consecutive edges with one allowance,
    around the closed line; empty where every edge has the same one."""
    n = len(allowances)
    starts = np.flatnonzero(allowances != np.roll(allowances, 1))
    return [(int(s), int((starts[(k + 1) % len(starts)] - s) % n or n)) for k, s in enumerate(starts)]


def grow_by_edges(net_polygon, allowances):
    """The net polygon grown outwards edge by edge, a shapely geometry.

    Parameters
    ----------
    net_polygon : shapely Polygon
        Counter-clockwise exterior, no holes.
    allowances : array_like, shape (n,)
        mm per exterior edge (:func:`edge_allowances`), >= 0; 0 leaves the edge as it is.

    A run of edges with one allowance grows as the uniform allowance does (a one-sided
    mitred buffer of the run, so its corners are the uniform cut line's); only where two
    runs meet does :func:`_corner_patch` fill the corner.
    """
    net = np.asarray(net_polygon.exterior.coords, dtype=float)[:-1]
    allowances = np.asarray(allowances, dtype=float)
    runs = _runs(allowances)
    if not runs:
        if allowances[0] <= 0:
            return net_polygon
        return net_polygon.buffer(float(allowances[0]), join_style=JOIN_STYLE.mitre, mitre_limit=MITRE_LIMIT)
    normals, sides = _normals(net)
    lengths = np.linalg.norm(sides, axis=1)
    n = len(net)
    parts = [net_polygon]
    for first, count in runs:
        a = float(allowances[first])
        if a > 0:
            points = net[np.arange(first, first + count + 1) % n]
            # negative: the right of a counter-clockwise line, the outside
            parts.append(LineString(points).buffer(-a, single_sided=True, join_style=JOIN_STYLE.mitre,
                                                   mitre_limit=MITRE_LIMIT))
    for i, _ in runs:
        vertex, before = net[i], i - 1  # the edge arriving at vertex i ends the run before
        a_in, a_out = allowances[before], allowances[i]
        turn = sides[before, 0] * sides[i, 1] - sides[before, 1] * sides[i, 0]
        if turn > 0:  # convex (the net is counter-clockwise)
            overlap = 0.5 * min(lengths[before], lengths[i])
            patch = _corner_patch(vertex, a_in, normals[before], a_out, normals[i], overlap)
            if patch.area > 0:
                parts.append(patch)
        # straight on or reflex, the strips meet edge to edge or overlap
    grown = unary_union([part.buffer(0) for part in parts])
    # the strips and patches lie outside a net with no holes: a hole is rounding between them
    return Polygon(grown.exterior) if grown.geom_type == "Polygon" else grown
