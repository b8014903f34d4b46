"""Seam allowance that changes along the net line: 6 mm at a neck, 15 mm at a side seam.

A pattern maker adds a different allowance to each seam class (:data:`MTMWorkbench.defaults.
SEAM_ALLOWANCE_BY_CLASS_MM`) and, where two seams meet at a corner, carries both allowance
edges on until they cross (a mitre), so that each seam's allowance folds back along its own
line; where the crossing would run out too far (a sharp corner, or two allowances of
different widths meeting where the net line runs on straight) the corner is squared off
between the two edges' ends instead.

The grown region is the net polygon, one strip per net edge (the edge offset outwards by its
allowance) and one corner patch per convex vertex, united by shapely; a reflex vertex needs
no patch (the strips overlap there). Entry points: :func:`edge_allowances`,
:func:`grow_by_edges`. Millimetres throughout.
"""

import numpy as np
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

#: A mitre whose point lies farther from its corner than this many times the wider of the
#: two allowances is squared off (the same limit as the uniform allowance's buffer).
MITRE_LIMIT = 2.0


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
    lines = [LineString(np.asarray(stretches[n], dtype=float)) for n in names]
    distances = np.array([[line.distance(Point(m)) for line in lines] for m in middles])
    # ties (a midpoint on a shared corner) go to the first stretch in order: deterministic
    return np.array([float(allowance_of[names[int(np.argmin(row))]]) for row in distances])


def _normals(net):
    sides = np.roll(net, -1, axis=0) - net
    normals = np.stack([sides[:, 1], -sides[:, 0]], axis=1)  # right of a CCW side = outside
    return normals / np.linalg.norm(normals, axis=1)[:, None], sides


def _corner_patch(vertex, a_in, n_in, d_in, a_out, n_out, d_out):
    """The polygon filling the gap at a convex corner between the strips of the edge
    arriving (allowance a_in, outward normal n_in, direction d_in) and the edge leaving:
    the two allowance edges carried on to where they cross (a mitre), or, where that lies
    farther than :data:`MITRE_LIMIT` times the wider allowance from the corner, squared
    off across the corner's bisector at that distance (as shapely's mitre limit does)."""
    end_in, start_out = vertex + a_in * n_in, vertex + a_out * n_out
    reach = MITRE_LIMIT * max(a_in, a_out)
    # where the two offset lines cross: end_in + s d_in = start_out + t d_out
    matrix = np.column_stack([d_in, -d_out])
    if abs(np.linalg.det(matrix)) > 1e-12:
        s, _ = np.linalg.solve(matrix, start_out - end_in)
        mitre = end_in + s * d_in
        if s >= 0 and np.linalg.norm(mitre - vertex) <= reach:
            return Polygon([vertex, end_in, mitre, start_out])
    bisector = n_in + n_out
    bisector = bisector / np.linalg.norm(bisector)
    ahead, behind = d_in @ bisector, -(d_out @ bisector)
    if ahead <= 0 or behind <= 0:
        return Polygon([vertex, end_in, start_out])
    # each allowance edge carried on to the square cut at ``reach`` along the bisector
    past_in = end_in + max(0.0, (reach - (end_in - vertex) @ bisector) / ahead) * d_in
    past_out = start_out - max(0.0, (reach - (start_out - vertex) @ bisector) / behind) * d_out
    return Polygon([vertex, end_in, past_in, past_out, start_out])


def grow_by_edges(net_polygon, allowances):
    """The net polygon grown outwards edge by edge, a shapely geometry.

    Parameters
    ----------
    net_polygon : shapely Polygon
        Counter-clockwise exterior, no holes.
    allowances : array_like, shape (n,)
        mm per exterior edge (:func:`edge_allowances`), >= 0; 0 leaves the edge as it is.
    """
    net = np.asarray(net_polygon.exterior.coords, dtype=float)[:-1]
    allowances = np.asarray(allowances, dtype=float)
    normals, sides = _normals(net)
    lengths = np.linalg.norm(sides, axis=1)
    directions = sides / lengths[:, None]
    parts = [net_polygon]
    for i, (p, a) in enumerate(zip(net, allowances)):
        if a > 0 and lengths[i] > 0:
            q = net[(i + 1) % len(net)]
            parts.append(Polygon([p, q, q + a * normals[i], p + a * normals[i]]))
    for i, vertex in enumerate(net):
        before = i - 1  # the edge arriving at vertex i
        a_in, a_out = allowances[before], allowances[i]
        if max(a_in, a_out) <= 0:
            continue
        turn = sides[before, 0] * sides[i, 1] - sides[before, 1] * sides[i, 0]
        if turn > 0:  # convex (the net is counter-clockwise)
            patch = _corner_patch(vertex, a_in, normals[before], directions[before], a_out, normals[i], directions[i])
            if patch.area > 0:
                parts.append(patch)
        # straight on, the strips meet edge to edge (a step where the allowance changes)
    return unary_union([part.buffer(0) for part in parts])
