"""Landmarks on the torso surface and feature lines as surface-plane intersections.

Everything here works on the OCC B-spline torso surface of
:func:`MTMWorkbench.cad.torso_surface.skin_sections` (body frame, mm). The line rules are
data (``MTMWorkbench/schemes/feature_lines.json``): a plane built from landmarks, the two
landmarks the line runs between, and which arc of the intersection to keep.

A plane's intersection is contoured on the surface's own parameter grid and refined onto
the exact curve (OCC's face sections may silently return nothing or 10,000-pole polylines,
and its intersectSS costs 0.2-0.3 s a plane); an empty or non-matching result is an error
naming the line and its landmarks.
"""

import json

import numpy as np
from scipy.spatial import cKDTree

from MTMWorkbench.core.landmarks import LANDMARKS, LEVEL_ONLY, detect_landmarks, mirror
from MTMWorkbench.core.schemes import load_line_rules
from MTMWorkbench.errors import GeometryError, give_hint

#: A landmark counts as on an intersection curve when it is this close to its samples, mm
#: (the curve is sampled every millimetre and OCC's intersection is approximate); the
#: line then starts and ends exactly at the landmark.
ON_CURVE_MM = 1.5
#: Gauss-Newton steps of a projection onto the surface at most; from the nearest of the
#: samples (about 3 mm apart) it converges to 1e-6 mm in 4-6.
PROJECTION_STEPS = 30
#: (u, v) samples of the grid plane sections are contoured on: about 1.3 mm round a torso
#: and 1.5 mm up it.
SECTION_GRID = (720, 400)


def _vector(p):
    import FreeCAD

    return FreeCAD.Vector(float(p[0]), float(p[1]), float(p[2]))


def _array(v):
    return np.array([v.x, v.y, v.z])


class TorsoGeometry:
    """The torso surface with the queries landmarks and lines need.

    Parameters
    ----------
    surface : Part.BSplineSurface
        u periodic (u = 0 centre back, 0.5 centre front), v from the lowest section up.
    """

    def __init__(self, surface, samples=(256, 160)):
        from MTMWorkbench.cad.face_mesher import OccSurface

        self.surface = surface
        # the surface's own B-spline evaluated from its poles, many points at once (OCC's
        # value() and parameter() cost a Python call each; parameter() 0.1 s on the torso)
        self._fast = OccSurface(surface)
        us = np.linspace(0.0, 1.0, samples[0], endpoint=False)
        vs = np.linspace(0.0, 1.0, samples[1])
        self._uv = np.column_stack([np.repeat(us, len(vs)), np.tile(vs, len(us))])
        self._points = self._fast.grid_points(us, vs).reshape(-1, 3)
        self._tree = cKDTree(self._points)

    def content_key(self):
        """The surface's B-spline data and the sampling: equal for the same torso (a
        computation on it made ahead is found again by it)."""
        return f"{self._fast.content_key()}:{len(self._uv)}"

    def nearest_uv(self, points):
        """(u, v) of the surface sample nearest each point, shape (n, 2): a start for Newton."""
        _, index = self._tree.query(np.asarray(points, dtype=float))
        return self._uv[index].copy()

    def value(self, u, v):
        return _array(self.surface.value(float(u), float(v)))

    def project(self, point):
        """Nearest surface point and its (u, v): the nearest sample (KD-tree), then
        Gauss-Newton steps on the distance (u periodic, v held in [0, 1])."""
        point = np.asarray(point, dtype=float)
        _, index = self._tree.query(point)
        start = self._points[index]
        uv = self._uv[index].astype(float)
        for _ in range(PROJECTION_STEPS):
            xyz, du, dv = (a[0] for a in self._fast.evaluate(uv[None, :]))
            jacobian = np.column_stack([du, dv])
            step = np.linalg.lstsq(jacobian, point - xyz, rcond=None)[0]
            uv = np.array([np.mod(uv[0] + step[0], 1.0), min(max(uv[1] + step[1], 0.0), 1.0)])
            if np.abs(step).max() < 1e-12:
                break
        candidate = self._fast.evaluate(uv[None, :])[0][0]
        if np.linalg.norm(candidate - point) > np.linalg.norm(start - point) + 1e-6:
            uv, candidate = self._uv[index], start  # a step that ran off to a far sheet: keep the sample
        return candidate, (float(uv[0]), float(uv[1]))

    def normal(self, point):
        _, (u, v) = self.project(point)
        n = self.surface.normal(u, v)
        n = _array(n)
        centre = np.array([0.0, point[1], point[2]])
        if n[:2] @ (point[:2] - centre[:2]) < 0:
            n = -n
        return n / np.linalg.norm(n)

    def centre_point(self, side, height):
        """Point of the centre front (``side='front'``) or back line at ``height``, mm."""
        u = 0.5 if side == "front" else 0.0
        low, high = 0.0, 1.0
        if not self.value(u, low)[2] <= height <= self.value(u, high)[2]:
            raise GeometryError("landmarks", f"height {height:.0f} mm is outside the torso surface")
        for _ in range(60):  # z grows with v along an iso-curve: bisection
            mid = 0.5 * (low + high)
            if self.value(u, mid)[2] < height:
                low = mid
            else:
                high = mid
        v = 0.5 * (low + high)
        return self.value(u, v), (u, v)

    def plane_curves(self, origin, normal, what):
        """The plane's intersection with the surface: pieces of polylines (k, 3), mm, about
        a millimetre apart, each point on the plane and the surface to 1e-9 mm.

        The zero contour of the plane's signed distance over a dense (u, v) grid of the
        surface (u wrapped round: a loop across u = 0 comes in two pieces, which
        :func:`_polylines` joins), each vertex then moved onto the exact intersection by
        Newton steps in (u, v). OCC's intersectSS gives the same curves at 0.2-0.3 s a
        plane; this costs a few milliseconds once the grid is evaluated.
        """
        import contourpy

        origin, normal = np.asarray(origin, dtype=float), np.asarray(normal, dtype=float)
        us, vs, grid = self._section_grid()
        distance = (grid - origin) @ normal
        lines = contourpy.contour_generator(us, vs, distance.T, line_type="Separate").lines(0.0)
        pieces = []
        for line in lines:
            uv = self._onto_plane(np.asarray(line, dtype=float), origin, normal)
            points = self._fast.evaluate(uv)[0]
            if len(points) > 1 and np.linalg.norm(np.diff(points, axis=0), axis=1).sum() > 1.0:
                pieces.append(points)
        if not pieces:
            raise GeometryError(what, "the plane does not cut the torso surface")
        return pieces

    def _section_grid(self):
        """(us, vs, points (nu, nv, 3)): the surface on a grid about a millimetre fine, u
        from 0 to 1 inclusive (its last column is its first: the loop closes)."""
        if getattr(self, "_grid", None) is None:
            us = np.linspace(0.0, 1.0, SECTION_GRID[0] + 1)
            vs = np.linspace(0.0, 1.0, SECTION_GRID[1])
            self._grid = us, vs, self._fast.grid_points(us, vs)
        return self._grid

    def _onto_plane(self, uv, origin, normal, steps=4):
        """Parameters moved along the gradient of the plane's distance until it is zero
        (Newton: the contour's 0.01 mm goes to 1e-9 mm in two steps)."""
        for _ in range(steps):
            xyz, du, dv = self._fast.evaluate(uv)
            f = (xyz - origin) @ normal
            if np.abs(f).max() < 1e-9:
                break
            g = np.column_stack([du @ normal, dv @ normal])
            size = (g * g).sum(axis=1)
            step = np.where(size[:, None] > 0, f[:, None] * g / np.maximum(size, 1e-300)[:, None], 0.0)
            uv = uv - step
            uv[:, 1] = np.clip(uv[:, 1], 0.0, 1.0)
        return uv


def build_plane(rule, points, geometry, what):
    """(origin, unit normal) of a plane rule with the given landmarks."""
    kind = rule.get("type")

    def named(name):
        if name not in points:
            raise GeometryError(what, f"landmark {name} is not defined")
        return points[name]

    if kind == "sagittal":
        origin, normal = np.zeros(3), np.array([1.0, 0.0, 0.0])
    elif kind == "horizontal":
        origin, normal = named(rule["through"]), np.array([0.0, 0.0, 1.0])
    elif kind == "points":
        a, b, c = (named(n) for n in rule["through"])
        normal = np.cross(b - a, c - a)
        origin = a
    elif kind == "normal":
        a, b = (named(n) for n in rule["through"])
        middle, _ = geometry.project(0.5 * (a + b))
        normal = np.cross(b - a, geometry.normal(middle))
        origin = a
    elif kind == "contains":
        a, b = (named(n) for n in rule["through"])
        normal = np.cross(b - a, np.asarray(rule["direction"], dtype=float))
        origin = a
    else:
        raise GeometryError(what, f"unknown plane type {kind!r}")
    length = np.linalg.norm(normal)
    if length < 1e-9:
        raise GeometryError(what, "its landmarks do not define a plane (they are aligned)")
    normal = normal / length
    offset = float(rule.get("offset_mm", 0.0))
    if offset:
        outward = np.sign(normal[0]) if abs(normal[0]) > 1e-9 else 1.0  # + away from the axis
        origin = origin + offset * outward * normal
    return origin, normal


#: Pieces of one intersection loop are joined when their ends are this close, mm.
JOIN_MM = 2.0


def _polylines(curves):
    """Pieces of intersection polylines (:meth:`TorsoGeometry.plane_curves`), chained end
    to end: one loop may come in several pieces (split where u wraps round), and chaining
    them by their end points makes the choice of arc independent of where they split."""
    pieces = [np.asarray(piece, dtype=float) for piece in curves]
    chains = []
    while pieces:
        chain = pieces.pop(0)
        grown = True
        while grown:
            grown = False
            for i, piece in enumerate(pieces):
                if np.linalg.norm(chain[-1] - piece[0]) < JOIN_MM:
                    chain = np.vstack([chain, piece[1:]])
                elif np.linalg.norm(chain[-1] - piece[-1]) < JOIN_MM:
                    chain = np.vstack([chain, piece[::-1][1:]])
                elif np.linalg.norm(chain[0] - piece[-1]) < JOIN_MM:
                    chain = np.vstack([piece[:-1], chain])
                elif np.linalg.norm(chain[0] - piece[0]) < JOIN_MM:
                    chain = np.vstack([piece[::-1][:-1], chain])
                else:
                    continue
                pieces.pop(i)
                grown = True
                break
        closed = len(chain) > 2 and np.linalg.norm(chain[0] - chain[-1]) < JOIN_MM
        chains.append((chain[:-1] if closed else chain, closed))
    return chains


def _nearest_on(chain, point, closed=False):
    """Index of the chain vertex nearest ``point`` and the distance to the chain's segments."""
    index = int(np.argmin(np.linalg.norm(chain - point, axis=1)))
    best = np.inf
    n = len(chain)
    for j in (index - 1, index):
        if closed or 0 <= j < n - 1:
            p, q = chain[j % n], chain[(j + 1) % n]
            t = np.clip((point - p) @ (q - p) / max((q - p) @ (q - p), 1e-12), 0.0, 1.0)
            best = min(best, float(np.linalg.norm(p + t * (q - p) - point)))
    return index, best


def _arcs(chain, closed, ia, ib):
    """The one or two vertex sequences from index ia to index ib along a chain."""
    if not closed:
        return [chain[ia : ib + 1] if ia <= ib else chain[ib : ia + 1][::-1]]
    n = len(chain)
    forward = chain[np.arange(ia, ia + (ib - ia) % n + 1) % n]
    backward = chain[np.arange(ia, ia - (ia - ib) % n - 1, -1) % n]
    return [forward, backward]


def _choose_arc(curves, a, b, via, points, what):
    """Points of the arc from a to b (landmarks exactly at both ends), chosen by ``via``."""
    best = None
    for chain, closed in _polylines(curves):
        ia, da = _nearest_on(chain, a, closed)
        ib, db = _nearest_on(chain, b, closed)
        if da > ON_CURVE_MM or db > ON_CURVE_MM or ia == ib:
            continue
        for arc in _arcs(chain, closed, ia, ib):
            arc = np.vstack([a, arc[1:-1], b])
            if via in (None, "shortest"):
                score = float(np.linalg.norm(np.diff(arc, axis=0), axis=1).sum())
            elif via in ("front", "back"):
                sign = 1.0 if via == "front" else -1.0
                score = -sign * (arc[len(arc) // 2][1] - 0.5 * (a[1] + b[1]))
            else:
                if via not in points:
                    raise GeometryError(what, f"landmark {via} is not defined")
                score = float(np.min(np.linalg.norm(arc - points[via], axis=1)))
            if arc[:, 0].min() < -1.0:
                continue  # the half torso is the subject's right: a line never crosses to the left
            if best is None or score < best[0]:
                best = (score, arc)
    if best is None:
        raise GeometryError(what, "the plane's intersection with the surface misses its landmarks")
    return best[1]


def _arc_edge(arc_points):
    """A smooth edge through the arc's samples, ends exactly on the landmarks.

    The samples are exact points of the plane's intersection with the surface, 0.2-6 mm
    apart, so a cubic through them lies within 0.011 mm of a least-squares fit to 0.01 mm
    (on the sample's 14 arcs), and takes 0.3 ms where the fit takes 20-120 ms."""
    import Part

    # Drop samples closer than 0.2 mm: the interpolation wants distinct points.
    keep = np.concatenate([[True], np.linalg.norm(np.diff(arc_points, axis=0), axis=1) > 0.2])
    keep[-1] = True
    pts = arc_points[keep]
    if len(pts) > 2 and np.linalg.norm(pts[-1] - pts[-2]) <= 0.2:
        pts = np.delete(pts, -2, axis=0)
    curve = Part.BSplineCurve()
    curve.interpolate(Points=[_vector(p) for p in pts])
    return curve.toShape()


def _sagittal_edge(geometry, a, b, side):
    """Exact centre front/back line: the iso-curve u = 0.5 or 0 between two heights."""
    _, (ua, va) = geometry.centre_point(side, a[2])
    _, (_, vb) = geometry.centre_point(side, b[2])
    iso = geometry.surface.uIso(ua)
    lo, hi = sorted((va, vb))
    iso.segment(lo, hi)
    if va > vb:
        iso.reverse()  # lines run from their first landmark to their second
    return iso.toShape()


#: Feature lines a surface remembers (the Landmarks' constructions, the Feature line objects
#: and the Pattern pieces all cut the same lines; a landmark move changes a few).
LINES_KEPT = 256


def _strings_in(value):
    if isinstance(value, str):
        return {value}
    if isinstance(value, dict):
        return set().union(set(), *map(_strings_in, value.values()))
    if isinstance(value, (list, tuple)):
        return set().union(set(), *map(_strings_in, value))
    return set()


def feature_line(geometry, rule, points):
    """The edge (or wire) of one feature line, shape in the body frame; remembered on
    ``geometry`` by the rule and the landmarks it names (a copy each time).

    A rule with ``segments`` is a chain of sub-lines (each with its own plane) joined at
    their shared landmarks, e.g. a princess line P1-BP-P2.
    """
    inputs = sorted(_strings_in(rule) & set(points))
    key = json.dumps([rule, {n: [float(c) for c in points[n]] for n in inputs}], sort_keys=True)
    memo = geometry.__dict__.setdefault("_lines", {})
    if key not in memo:
        if len(memo) >= LINES_KEPT:
            memo.clear()
        memo[key] = _cut_feature_line(geometry, rule, points)
    return memo[key].copy()


def _cut_feature_line(geometry, rule, points):
    if "segments" in rule:
        import Part

        edges = []
        for i, segment in enumerate(rule["segments"]):
            sub = dict(segment, name=f"{rule['name']}[{i}]")
            edges.extend(feature_line(geometry, sub, points).Edges)
        return Part.Wire(edges)
    name = rule["name"]
    what = f"line {name} ({rule['from']}-{rule['to']})"
    for key in ("from", "to"):
        if rule[key] not in points:
            raise GeometryError(what, f"landmark {rule[key]} is not defined")
    a, b = points[rule["from"]], points[rule["to"]]
    if "spline" in rule:
        return _arc_edge(_spline_arc(geometry, rule, points, what))
    if rule["plane"].get("type") == "sagittal":
        return _sagittal_edge(geometry, a, b, rule.get("via", "front"))
    origin, normal = build_plane(rule["plane"], points, geometry, what)
    curves = geometry.plane_curves(origin, normal, what)
    try:
        return _arc_edge(_choose_arc(curves, a, b, rule.get("via"), points, what))
    except GeometryError:
        if rule["plane"].get("type") != "normal":
            raise
    # A normal section can split where the surface curves away between the two landmarks
    # (a shoulder tip standing above the slope towards the neck): the plane's curve from
    # the middle then closes before it reaches one end, and a loop of its own holds the
    # other. Planes through both landmarks that contain the surface's normal averaged
    # along the chord, or at either end, are tried next, in that order.
    for normal in _normal_section_fallbacks(geometry, a, b):
        try:
            curves = geometry.plane_curves(a, normal, what)
            return _arc_edge(_choose_arc(curves, a, b, rule.get("via"), points, what))
        except GeometryError:
            continue
    raise GeometryError(what, "the plane's intersection with the surface misses its landmarks")


#: A spline line is sampled this often along its length, mm.
SPLINE_STEP_MM = 1.0
#: ... and its ends are moved onto its landmarks over this length, mm.
SPLINE_END_FADE_MM = 10.0


def _spline_arc(geometry, rule, points, what):
    """Points of a line that runs through landmarks as one smooth curve on the surface.

    ``rule["spline"]["through"]`` lists the landmarks in order; the curve is a cubic spline
    in the surface's (u, v) through their parameters, the parameter along it their chord
    lengths (mm): ``"closed": true`` makes it a loop (the armhole through SP, FAP, SXP and
    BAP), else an end on the centre front or back crosses it square, as the line and its
    mirror image make one smooth curve there (the neckline through BNP, SNP and FNP). A
    plane section between two landmarks makes a corner where the next one starts; a
    pattern's neckline and armhole have none. The line is the spline's stretch from
    ``from`` to ``to``; on a loop the stretch that passes ``via``.
    """
    from scipy.interpolate import CubicSpline

    spec = rule["spline"]
    names = list(spec["through"])
    for name in names + [rule.get("via")] * bool(spec.get("closed")):
        if name not in points:
            raise GeometryError(what, f"landmark {name} is not defined")
    closed = bool(spec.get("closed"))
    knots = np.array([geometry.project(points[name])[1] for name in names], dtype=float)
    knots[:, 0] = knots[0, 0] + np.concatenate([[0.0], np.cumsum((np.diff(knots[:, 0]) + 0.5) % 1.0 - 0.5)])
    xyz = np.array([points[name] for name in names], dtype=float)
    if closed:
        knots, xyz = np.vstack([knots, knots[:1]]), np.vstack([xyz, xyz[:1]])
    t = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
    if np.any(np.diff(t) <= 0.0):
        raise GeometryError(what, f"two of its landmarks {', '.join(names)} coincide")
    if closed:
        spline = CubicSpline(t, knots, bc_type="periodic")
    else:
        spline = CubicSpline(t, knots, bc_type=tuple(_square_end(geometry, knots, end) for end in (0, -1)))
    ia, ib = names.index(rule["from"]), names.index(rule["to"])
    ta, tb = t[ia], t[ib]
    if closed:
        tv = t[names.index(rule["via"])]
        period = t[-1]
        forward = (tb - ta) % period
        if (tv - ta) % period > forward:  # the stretch that passes via runs the other way
            tb = ta - (ta - tb) % period
        else:
            tb = ta + forward
    samples = np.linspace(ta, tb, max(8, int(np.ceil(abs(tb - ta) / SPLINE_STEP_MM)) + 1))
    uv = spline(samples % t[-1] if closed else samples)
    uv[:, 0] = np.mod(uv[:, 0], 1.0)
    if uv[:, 1].min() < 0.0 or uv[:, 1].max() > 1.0:
        raise GeometryError(what, "the curve through its landmarks leaves the torso surface")
    arc = geometry._fast.evaluate(uv)[0]
    # The ends exactly on the landmarks: a landmark lies on the surface to within its
    # projection's tolerance, and that offset is faded out over the first and last
    # SPLINE_END_FADE_MM, so that it makes no jog in the line's direction at its ends.
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(arc, axis=0), axis=1))])
    fade = np.clip(1.0 - along / SPLINE_END_FADE_MM, 0.0, 1.0)[:, None]
    back = np.clip(1.0 - (along[-1] - along) / SPLINE_END_FADE_MM, 0.0, 1.0)[:, None]
    arc = arc + fade * (points[rule["from"]] - arc[0]) + back * (points[rule["to"]] - arc[-1])
    return arc


def _square_end(geometry, knots, end):
    """A spline end condition: square to the centre line where the end lies on it (its
    tangent along the u iso-line's normal: the section), else the natural end."""
    u, v = knots[end]
    if min(abs(u % 0.5), 0.5 - abs(u % 0.5)) > 1e-3:
        return "natural"
    across = geometry._fast.evaluate(np.array([[u % 1.0, v]]))[1][0]
    # The spline's parameter runs from the first knot to the last: away from the centre
    # line at the start, towards it at the end.
    toward = np.sign(knots[1, 0] - u if end == 0 else u - knots[-2, 0]) or 1.0
    return (1, np.array([toward / np.linalg.norm(across), 0.0]))


def _normal_section_fallbacks(geometry, a, b):
    """Unit normals of the planes through a and b tried when the normal section at the
    middle of the chord does not join them (see `feature_line`)."""
    chord = b - a
    along = [geometry.normal(geometry.project(a + t * chord)[0]) for t in np.linspace(0.0, 1.0, 5)]
    for direction in (np.mean(along, axis=0), along[0], along[-1]):
        normal = np.cross(chord, direction)
        length = np.linalg.norm(normal)
        if length > 1e-9:
            yield normal / length


def _point_along(shape, fraction):
    edges = shape.Edges
    total = sum(e.Length for e in edges)
    target = fraction * total
    for edge in edges:
        if target <= edge.Length + 1e-9:
            t = edge.getParameterByLength(max(0.0, min(target, edge.Length)))
            return _array(edge.valueAt(t))
        target -= edge.Length
    return _array(edges[-1].valueAt(edges[-1].LastParameter))


def _length_at(shape, point):
    """Arc length along a line's edges to the point of the line nearest ``point``, mm."""
    travelled = 0.0
    best = (np.inf, 0.0)
    for edge in shape.Edges:
        first, last = edge.FirstParameter, edge.LastParameter
        t = min(max(edge.Curve.parameter(_vector(point)), first), last)
        distance = float(np.linalg.norm(_array(edge.valueAt(t)) - point))
        if distance < best[0]:
            best = (distance, travelled + (edge.Curve.length(first, t) if t > first else 0.0))
        travelled += edge.Length
    return best[1]


#: A given landmark farther than this from the torso surface is refused (outside the body), mm.
GIVEN_OFF_SURFACE_MM = 30.0


def place_landmarks(geometry, body, measurements, rules=None, given=None, partial=False, source="landmarks"):
    """All landmarks, exactly on the torso surface (body-frame mm).

    Parameters
    ----------
    geometry : TorsoGeometry
    body, measurements : the prepared body and its measurements
    rules : dict, optional
        The feature-line rules (default: ``schemes/feature_lines.json``).
    given : dict name -> ndarray (3,), optional
        Landmarks set by the user (body frame); they override detection and are only
        projected onto the surface (``CROTCH`` sets a level only and is not placed).
        One farther than :data:`GIVEN_OFF_SURFACE_MM` from the surface is an error.
    partial : bool
        Carry on past a landmark whose rule fails or whose inputs are missing, leaving it
        out: then ``(points, missing)`` is returned, ``missing`` name -> one-line reason.
    source : str
        Where the given landmarks came from (a file name), for the errors.

    Returns
    -------
    dict name -> ndarray (3,)
        Includes ``SNP_L``, the mirror of SNP, used by the neckline planes.

    Raises
    ------
    GeometryError
        A given landmark off the surface; (without ``partial``) a rule that fails, naming
        the landmark and how to give it.
    """
    rules = rules or load_line_rules()
    given = dict(given or {})
    unknown = set(given) - set(LANDMARKS)
    if unknown:
        raise GeometryError("landmarks", f"unknown landmark(s) {', '.join(sorted(unknown))}")
    given = {name: p for name, p in given.items() if name not in LEVEL_ONLY}
    for name, point in given.items():
        distance = float(np.linalg.norm(geometry.project(point)[0] - point))
        if distance > GIVEN_OFF_SURFACE_MM:
            raise GeometryError(source, f"landmark {name} lies {distance:.0f} mm off the torso surface "
                                        f"(outside the body?)")
    missing = {}

    def attempt(names, make):
        """``make()``; a GeometryError names how to give ``names`` and is raised, or with
        ``partial`` recorded for each of them. True where it worked."""
        try:
            make()
            return True
        except GeometryError as exc:
            problem = exc.problem if "in a landmark file" in exc.problem else f"{exc.problem} {give_hint(*names)}"
            where = exc.where
            if not where.startswith("landmark "):  # name the landmark, keep what failed
                where, problem = f"landmark {'+'.join(names)}", (
                    problem if exc.where == "landmarks" else f"{exc.where}: {problem}")
            if not partial:
                raise GeometryError(where, problem) from None
            for name in names:
                points.pop(name, None)
                missing[name] = problem
            return False

    def needing(names, inputs):
        """True if every input is there; else (partial only) ``names`` are missing for want of them."""
        lacking = [n for n in sorted(inputs) if n not in points]
        for name in names if lacking else ():
            points.pop(name, None)
            missing[name] = f"not built: needs {', '.join(lacking)}"
        return not lacking

    detected = detect_landmarks(body, measurements, skip=given, missing=missing if partial else None)
    points = {}
    for name in ("SNP", "SP", "SXP", "BP", "SBP"):
        if name in given or name in detected["points"]:
            points[name] = geometry.project(given.get(name, detected["points"].get(name)))[0]
    levels = detected["levels"]
    for name, side in (("FNP", "front"), ("BNP", "back"), ("FWP", "front"), ("BWP", "back")):
        height = given[name][2] if name in given else levels.get(name, levels["FWP"])
        attempt([name], lambda: points.__setitem__(name, geometry.centre_point(side, height)[0]))
    if "SWP" in given:
        points["SWP"] = geometry.project(given["SWP"])[0]
    elif needing(["SWP"], ["FWP"]):
        attempt(["SWP"], lambda: points.__setitem__("SWP", _side_waist_point(geometry, points["FWP"])))
    if "SXP" not in given:
        attempt(["SXP"], lambda: points.__setitem__("SXP", _armpit_surface_point(geometry, detected["points"]["SXP"])))
    for key, rule in rules.get("construction", {}).items():
        produced = [name for name in (rule["snap"] if rule["rule"] == "snap" else [key]) if name]
        if all(name in given for name in produced):
            for name in produced:
                points[name] = geometry.project(given[name])[0]
            continue
        if partial and not needing(produced, rule_landmarks(rule, rules)):
            continue
        attempt(produced, lambda: _construct_once(geometry, key, rule, points, rules, produced))
    if "SNP" in points:
        points["SNP_L"] = mirror(points["SNP"])
    return (points, missing) if partial else points


def _side_waist_point(geometry, front_waist_point):
    """The most lateral point of the waistline: the middle of its flank (the samples within
    :data:`FLANK_DEPTH_MM` of the most lateral), as for SXP. The tape-measure body's waist
    is often straight at the side, where the single most lateral sample wandered 17 mm
    front or back with the scan's noise."""
    waist = geometry.plane_curves(front_waist_point, np.array([0.0, 0.0, 1.0]), "waistline")
    samples = np.vstack([chain for chain, _ in _polylines(waist)])
    return geometry.project(_flank_middle(samples, float(front_waist_point[2])))[0]


def _flank_middle(samples, height):
    """The middle of the side of a level's samples (n, 3): halfway front to back between
    those within :data:`FLANK_DEPTH_MM` of the most lateral, at their mean |x|."""
    flank = samples[samples[:, 0] >= samples[:, 0].max() - FLANK_DEPTH_MM]
    return np.array([flank[:, 0].mean(), 0.5 * (flank[:, 1].min() + flank[:, 1].max()), height])


def rule_landmarks(rule, rules=None):
    """The landmarks a line or construction rule needs (``SNP_L`` counts as SNP)."""
    names = set()
    for kind in ("plane", "spline"):
        through = rule.get(kind, {}).get("through", [])
        names.update([through] if isinstance(through, str) else through)
    for key in ("between", "snap"):
        names.update(rule.get(key, []))
    for key in ("level", "x_of", "from", "to"):
        if key in rule:
            names.add(rule[key])
    if rule.get("via") not in (None, "front", "back", "shortest"):
        names.add(rule["via"])
    for segment in rule.get("segments", []):
        names |= rule_landmarks(segment, rules)
    if "line" in rule and rules is not None:
        line = next((r for r in rules["lines"] if r["name"] == rule["line"]), None)
        if line is not None:
            names |= rule_landmarks(line, rules)
    return {"SNP" if name == "SNP_L" else name for name in names}


#: The flank of the torso at a level: its points within this of the most lateral one, mm.
FLANK_DEPTH_MM = 1.0


def _armpit_surface_point(geometry, armpit):
    """SXP on the surface: the torso's side at the armpit's height and front-to-back place
    (the surface's most lateral crossing of that place); where the level's curve never
    reaches it, the middle of the torso's side there, whose single most lateral sample
    would wander along the flat wall the arm cut leaves."""
    height = float(armpit[2])
    level = geometry.plane_curves(np.array([0.0, 0.0, height]), np.array([0.0, 0.0, 1.0]), "SXP's level")
    chains = [chain for chain, _ in _polylines(level)]
    crossings = []
    for chain in chains:
        offset = chain[:, 1] - armpit[1]
        for i in np.flatnonzero(np.sign(offset[:-1]) * np.sign(offset[1:]) < 0):
            t = offset[i] / (offset[i] - offset[i + 1])
            crossings.append(chain[i] + t * (chain[i + 1] - chain[i]))
    crossings = [p for p in crossings if p[0] > 0.0]
    if crossings:
        return geometry.project(max(crossings, key=lambda p: p[0]))[0]
    return geometry.project(_flank_middle(np.vstack(chains), height))[0]


def _level_crossings(curves, level):
    """Points where sampled curves cross the height ``level``, shape (k, 3)."""
    found = []
    for samples, _ in _polylines(curves):
        for i in np.flatnonzero(np.diff(np.sign(samples[:, 2] - level)) != 0):
            p, q = samples[i], samples[i + 1]
            found.append(p + (level - p[2]) / (q[2] - p[2]) * (q - p))
    return np.array(found).reshape(-1, 3)


#: Constructions a surface remembers (a landmark move recomputes only what it changes).
CONSTRUCTIONS_KEPT = 256


def _construct_once(geometry, key, rule, points, rules, produced):
    """:func:`_construct`, remembered on ``geometry`` by the rule and the landmarks it reads:
    moving BP leaves the armhole's constructions, which never read it, as they were."""
    inputs = sorted(rule_landmarks(rule, rules) & set(points))
    memo_key = json.dumps([key, rule, {n: [float(c) for c in points[n]] for n in inputs},
                           rules.get("lines", []) if rule["rule"] == "along" else None], sort_keys=True)
    memo = geometry.__dict__.setdefault("_constructions", {})
    if memo_key not in memo:
        _construct(geometry, key, rule, points, rules)
        if len(memo) >= CONSTRUCTIONS_KEPT:
            memo.clear()
        memo[memo_key] = {name: np.array(points[name], dtype=float) for name in produced}
    points.update({name: value.copy() for name, value in memo[memo_key].items()})


def _construct(geometry, key, rule, points, rules):
    what = f"landmark {key}"
    kind = rule["rule"]
    if kind == "snap":
        origin, normal = build_plane(rule["plane"], points, geometry, what)
        curves = geometry.plane_curves(origin, normal, what)
        samples = np.vstack([chain for chain, _ in _polylines(curves)])
        # The armhole's top and bottom are flat along y, so its extremes wander; the
        # points of the curve nearest the scan's estimates are stable.
        for name in rule["snap"]:
            distance = np.linalg.norm(samples - points[name], axis=1)
            if distance.min() > float(rule.get("reach_mm", 40.0)):
                raise GeometryError(what, f"the plane's curve passes nowhere near {name}")
            points[name] = geometry.project(samples[np.argmin(distance)])[0]
    elif kind == "plane_level":
        # A point of a plane's intersection at a fraction of the height between two
        # landmarks, on the front or the back, within reach of the first landmark.
        origin, normal = build_plane(rule["plane"], points, geometry, what)
        low, high = (points[n] for n in rule["between"])
        level = low[2] + float(rule["fraction"]) * (high[2] - low[2])
        reach = float(rule.get("reach_mm", 150.0))
        curves = geometry.plane_curves(origin, normal, what)
        candidates = [c for c in _level_crossings(curves, level) if c[0] > 0 and np.linalg.norm(c - low) < reach]
        sign = 1.0 if rule.get("via") == "front" else -1.0
        if not candidates:
            # Where the torso's side is steeper than the plane (the armpit well inside the
            # shoulder point), the plane meets the surface in two curves with the level in
            # the gap between them: the point of either, on the asked side, nearest it.
            near = [q for samples, _ in _polylines(curves) for q in samples
                    if q[0] > 0 and sign * (q[1] - low[1]) > 0 and np.linalg.norm(q - low) < reach]
            if not near:
                raise GeometryError(what, f"its plane does not pass between {rule['between'][0]} and "
                                          f"{rule['between'][1]} " + give_hint(key))
            candidates = [min(near, key=lambda q: abs(q[2] - level))]
        points[key] = geometry.project(max(candidates, key=lambda c: sign * c[1]))[0]
    elif kind == "along":
        line = next((r for r in rules["lines"] if r["name"] == rule["line"]), None)
        if line is None:
            raise GeometryError(what, f"its rule names the unknown line {rule['line']}")
        shape = feature_line(geometry, line, points)
        fraction = float(rule["fraction"])
        if "between" in rule:
            # A fraction of the stretch between two landmarks on the line (D2 halfway
            # between P2 and SWP), whichever way the line runs.
            start, end = (_length_at(shape, points[n]) for n in rule["between"])
            fraction = (start + fraction * (end - start)) / sum(e.Length for e in shape.Edges)
        points[key] = _point_along(shape, fraction)
    elif kind == "level_at_x":
        level = points[rule["level"]][2]
        target_x = points[rule["x_of"]][0]
        curves = geometry.plane_curves(np.array([0.0, 0.0, level]), np.array([0.0, 0.0, 1.0]), what)
        candidates = []
        for samples, _ in _polylines(curves):
            crossing = np.flatnonzero(np.diff(np.sign(samples[:, 0] - target_x)) != 0)
            for i in crossing:
                p, q = samples[i], samples[i + 1]
                t = (target_x - p[0]) / (q[0] - p[0])
                candidates.append(p + t * (q - p))
        if not candidates:
            raise GeometryError(what, f"the {rule['level']} level has no point at x = {target_x:.0f} mm")
        sign = 1.0 if rule.get("via") == "front" else -1.0
        points[key] = geometry.project(max(candidates, key=lambda c: sign * c[1]))[0]
    else:
        raise GeometryError(what, f"unknown construction rule {kind!r}")


def all_feature_lines(geometry, points, rules=None, partial=False):
    """name -> edge/wire for every line of the rules.

    A line that cannot be built is an error naming it and the landmarks to correct; with
    ``partial`` it is left out and ``(lines, missing)`` returned, ``missing``
    ``"line <name>"`` -> one-line reason (``not built: needs SXP`` where a landmark is
    missing).
    """
    rules = rules or load_line_rules()
    lines, missing = {}, {}
    for rule in rules["lines"]:
        needs = sorted(rule_landmarks(rule, rules))
        lacking = [n for n in needs if n not in points]
        if partial and lacking:
            missing[f"line {rule['name']}"] = f"not built: needs {', '.join(lacking)}"
            continue
        try:
            lines[rule["name"]] = feature_line(geometry, rule, points)
        except GeometryError as exc:
            problem = f"{exc.problem} " + give_hint(*needs, verb="give or correct")
            if not partial:
                raise GeometryError(exc.where, problem) from None
            missing[f"line {rule['name']}"] = f"{exc.where}: {problem}"
    return (lines, missing) if partial else lines
