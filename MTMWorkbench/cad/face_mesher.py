"""Mesh OCC faces with the advancing-front mesher of :mod:`MTMWorkbench.core.meshing`.

The adapter has three parts (see the notes in :mod:`MTMWorkbench.core.meshing.surfaces`):

- :class:`OccSurface`: the core's surface protocol ``evaluate(uv) -> (xyz, du, dv)`` on a
  face's ``Surface``. B-spline surfaces (the torso and every piece cut from it) are
  evaluated vectorised from their poles and knots
  (:class:`~MTMWorkbench.core.meshing.bspline.BSplineSurface`);
  planes, cylinders, cones, spheres and tori by closed forms in their own frame; anything
  else point by point (``value`` and ``getDN``, ~3 us a point). Every evaluator is checked
  against OCC at a few points when it is built and falls back to the point-by-point one
  if it disagrees.
- Trim loops: one :class:`~MTMWorkbench.core.meshing.boundary.TrimEdge` per edge of each
  wire (outer wire first), its curve the edge's pcurve ``face.curveOnSurface(edge)``
  rescaled to t in [0, 1], ``reversed`` when the wire runs the edge backwards. A face
  whose orientation is Reversed is meshed through its Forward twin (same surface, loops
  the other way round) and its triangles flipped, so they face the way the face does.
  A seam edge of a periodic surface (``edge.isSeam(face)``: the same edge twice in a
  wire, once per side of the seam) gets a second name ``<name>:other-side`` whose nodes
  are the first side's nodes.
- Names: every edge gets a name, stable for the edge (``isSame``: same shape, either
  orientation) across all faces meshed with one :class:`OccEdgeBook`, so an edge shared
  by two faces is discretised once and their meshes have the same nodes along it.

Units are millimetres.
"""

import math

import numpy as np
from scipy.spatial import cKDTree

from MTMWorkbench.cad import precomputed
from MTMWorkbench.core.meshing import EdgeBook, TrimEdge
from MTMWorkbench.core.meshing.advancing_front import mesh_boundary
from MTMWorkbench.core.meshing.boundary import discretise_boundary
from MTMWorkbench.core.meshing.slits import mouth_node, project_uv, slit_boundary
from MTMWorkbench.core.meshing.bspline import BSplineSurface, full_knots
from MTMWorkbench.core.meshing.quality import surface_area
from MTMWorkbench.core.meshing.sizing import chordal_deficit_density, curvatures
from MTMWorkbench.core.meshing.surfaces import as_uv
from MTMWorkbench.defaults import MESH_MAX_AREA_ERROR, MESH_SIZE_MM
from MTMWorkbench.errors import GeometryError

#: The suffix naming the second side of a periodic surface's seam edge.
OTHER_SIDE = ":other-side"

#: Default bound on the interior chordal area deficit of the "curvature" size function.
DEFAULT_MAX_AREA_ERROR = MESH_MAX_AREA_ERROR

# An evaluator agreeing with OCC to this (relative to the face's size) is kept.
_CHECK_TOLERANCE = 1e-8


# --- surfaces ---------------------------------------------------------------------------

def _vectors(vectors):
    """FreeCAD Vectors (or nested lists of them) as an array (..., 3)."""
    return np.array([[v.x, v.y, v.z] for v in vectors], dtype=np.float64)


def _vector(v):
    return np.array([v.x, v.y, v.z], dtype=np.float64)


class _PointwiseEvaluator:
    """Any OCC surface, one point at a time: ``value`` and two ``getDN`` calls per point."""

    def __init__(self, surface):
        self.surface = surface

    def evaluate(self, uv):
        uv = as_uv(uv)
        s = self.surface
        xyz = np.empty((len(uv), 3))
        du = np.empty((len(uv), 3))
        dv = np.empty((len(uv), 3))
        for k, (u, v) in enumerate(uv.tolist()):
            p, a, b = s.value(u, v), s.getDN(u, v, 1, 0), s.getDN(u, v, 0, 1)
            xyz[k] = (p.x, p.y, p.z)
            du[k] = (a.x, a.y, a.z)
            dv[k] = (b.x, b.y, b.z)
        return xyz, du, dv


def _bspline_evaluator(surface):
    """An OCC B-spline surface as a :class:`~MTMWorkbench.core.meshing.bspline.BSplineSurface`.

    A periodic direction is unrolled (``setUNotPeriodic`` on a copy: the same surface on
    the same parameter range, clamped knots) and its parameters are wrapped into its
    period; a non-periodic direction extrapolates its end spans like OCC does.
    """
    u0, u1, v0, v1 = surface.bounds()
    periods = (u1 - u0 if surface.isUPeriodic() else None, v1 - v0 if surface.isVPeriodic() else None)
    flat = surface.copy()
    if flat.isUPeriodic():
        flat.setUNotPeriodic()
    if flat.isVPeriodic():
        flat.setVNotPeriodic()
    poles = np.array([[[p.x, p.y, p.z] for p in row] for row in flat.getPoles()])
    weights = np.asarray(flat.getWeights(), dtype=np.float64) if flat.isURational() or flat.isVRational() else None
    knots = (full_knots(flat.getUKnots(), flat.getUMultiplicities()),
             full_knots(flat.getVKnots(), flat.getVMultiplicities()))
    return BSplineSurface(poles, knots, (flat.UDegree, flat.VDegree), weights=weights, periods=periods, starts=(u0, v0))


class _FrameEvaluator:
    """Elementary surfaces in their frame: origin and axes x, y, z read from OCC at (0, 0).

    ``shape(u, v) -> (a, b, c)`` and its derivatives give the point
    ``origin + a (cos u x + sin u y) + b z`` (``a`` the distance from the axis, ``b`` the
    height), or for the plane ``origin + u x + v y``.
    """

    def __init__(self, surface):
        kind = type(surface).__name__
        s = surface
        at = _vector(s.value(0.0, 0.0))
        du = _vector(s.getDN(0.0, 0.0, 1, 0))
        dv = _vector(s.getDN(0.0, 0.0, 0, 1))
        self.kind = kind
        if kind == "Plane":
            self.origin, self.x, self.y = at, du, dv
            return
        self.origin = _vector(s.Center)
        if kind == "Cylinder":
            self.radius = float(s.Radius)
            self.x, self.y, self.z = (at - self.origin) / self.radius, du / self.radius, dv
        elif kind == "Sphere":
            self.radius = float(s.Radius)
            self.x, self.y, self.z = (at - self.origin) / self.radius, du / self.radius, dv / self.radius
        elif kind == "Toroid":
            self.major, self.minor = float(s.MajorRadius), float(s.MinorRadius)
            ring = self.major + self.minor
            self.x, self.y, self.z = (at - self.origin) / ring, du / ring, dv / self.minor
        elif kind == "Cone":
            self.radius, self.angle = float(s.Radius), float(s.SemiAngle)
            self.x = (at - self.origin) / self.radius
            self.y = du / self.radius
            self.z = (dv - math.sin(self.angle) * self.x) / math.cos(self.angle)
        else:
            raise TypeError(kind)

    def content_key(self):
        fields = sorted((k, np.asarray(v, dtype=np.float64).tolist() if not isinstance(v, str) else v)
                        for k, v in vars(self).items())
        return repr(fields)

    def evaluate(self, uv):
        uv = as_uv(uv)
        u, v = uv[:, :1], uv[:, 1:]
        if self.kind == "Plane":
            k = len(uv)
            return (self.origin + u * self.x + v * self.y, np.tile(self.x, (k, 1)),
                    np.tile(self.y, (k, 1)))
        radial = np.cos(u) * self.x + np.sin(u) * self.y
        tangent = -np.sin(u) * self.x + np.cos(u) * self.y
        zero = np.zeros_like(u)
        if self.kind == "Cylinder":
            a, b, da, db = self.radius + zero, v, zero, 1.0 + zero
        elif self.kind == "Sphere":
            a, b = self.radius * np.cos(v), self.radius * np.sin(v)
            da, db = -self.radius * np.sin(v), self.radius * np.cos(v)
        elif self.kind == "Toroid":
            a, b = self.major + self.minor * np.cos(v), self.minor * np.sin(v)
            da, db = -self.minor * np.sin(v), self.minor * np.cos(v)
        else:  # Cone
            a, b = self.radius + v * math.sin(self.angle), v * math.cos(self.angle)
            da, db = math.sin(self.angle) + zero, math.cos(self.angle) + zero
        xyz = self.origin + a * radial + b * self.z
        return xyz, a * tangent, da * radial + db * self.z


def _underlying(surface):
    """The surface a trimmed surface is cut from (same parameters), else itself."""
    while type(surface).__name__ == "RectangularTrimmedSurface":
        surface = surface.BasisSurface
    return surface


class OccSurface:
    """An OCC surface as the mesher's :class:`~MTMWorkbench.core.meshing.surfaces.Surface`.

    Parameters
    ----------
    surface : Part.GeometrySurface
        E.g. ``face.Surface``.
    check_box : tuple of 4 floats, optional
        (u0, u1, v0, v1), parameters where the fast evaluator is compared with OCC's own
        (default: the surface's bounds where they are finite, else [-1, 1]).

    Attributes
    ----------
    method : str
        "bspline", "frame" (elementary surfaces) or "pointwise".
    """

    def __init__(self, surface, check_box=None):
        self.surface = surface
        base = _underlying(surface)
        kind = type(base).__name__
        evaluator, method = None, "pointwise"
        try:
            if kind == "BSplineSurface":
                evaluator, method = _bspline_evaluator(base), "bspline"
            elif kind == "BezierSurface":
                evaluator, method = _bspline_evaluator(base.toBSpline()), "bspline"
            elif kind in ("Plane", "Cylinder", "Sphere", "Toroid", "Cone"):
                evaluator, method = _FrameEvaluator(base), "frame"
        except (TypeError, ValueError, ZeroDivisionError):
            evaluator = None
        pointwise = _PointwiseEvaluator(surface)
        if evaluator is not None and not _agrees(evaluator, pointwise, check_box, surface):
            evaluator = None
        self._evaluator = evaluator or pointwise
        self.method = method if evaluator is not None else "pointwise"

    def content_key(self):
        """The fast evaluator's data (a pointwise surface has none: TypeError, so a call on
        it is never made ahead, see :mod:`MTMWorkbench.cad.precomputed`)."""
        if not callable(getattr(self._evaluator, "content_key", None)):
            raise TypeError("a pointwise OCC surface has no content key")
        return f"{self.method}:{self._evaluator.content_key()}"

    def evaluate(self, uv):
        """Points (k, 3) mm and first derivatives (k, 3) at parameters uv (k, 2)."""
        return self._evaluator.evaluate(as_uv(uv))

    def grid_points(self, us, vs):
        """Points at every (u, v) of ``us`` x ``vs``, shape (len(us), len(vs), 3)."""
        if hasattr(self._evaluator, "grid_points"):
            return self._evaluator.grid_points(us, vs)
        uv = np.column_stack([np.repeat(us, len(vs)), np.tile(vs, len(us))])
        return self.evaluate(uv)[0].reshape(len(us), len(vs), 3)


def _check_parameters(surface, check_box):
    """A dozen parameters in ``check_box`` (or the surface's finite bounds), shape (12, 2)."""
    if check_box is None:
        bounds = np.asarray(surface.bounds(), dtype=np.float64)
        infinite = ~(np.abs(bounds) < 1e9)  # OCC's infinite is 2e100
        bounds[infinite] = np.array([-1.0, 1.0, -1.0, 1.0])[infinite]
        check_box = bounds
    u0, u1, v0, v1 = check_box
    grid = np.random.default_rng(0).uniform(size=(12, 2))
    return np.column_stack([u0 + grid[:, 0] * (u1 - u0), v0 + grid[:, 1] * (v1 - v0)])


def _agrees(fast, exact, check_box, surface):
    uv = _check_parameters(surface, check_box)
    mine, theirs = fast.evaluate(uv), exact.evaluate(uv)
    size = max(1.0, float(np.abs(theirs[0]).max()))
    return all(np.allclose(a, b, rtol=_CHECK_TOLERANCE, atol=_CHECK_TOLERANCE * size)
               for a, b in zip(mine, theirs))


# --- edges: names and trim curves ---------------------------------------------------------

class OccEdgeBook(EdgeBook):
    """An :class:`~MTMWorkbench.core.meshing.boundary.EdgeBook` that also names OCC edges.

    Mesh every face of a garment with one book: an edge shared by two faces (``isSame``)
    then has one name and one discretisation, and the faces' meshes conform along it.

    Parameters
    ----------
    h : float or callable
        Boundary spacing, mm (see the core's ``EdgeBook``).
    edge_names : dict of int to str, optional
        Names for edges by ``edge.hashCode()``; edges not in it are named ``edge<i>``,
        i counting the edges the book has named (skipping names already given).
    seam_tolerance : float
        mm, see the core's ``EdgeBook``; raised to twice the largest tolerance of the
        edges named (each face's curve of an edge is within the edge's tolerance of it).

    Attributes
    ----------
    named_edges : dict of str to Part.Edge
        Each name with the edge it was given to.
    """

    def __init__(self, h=MESH_SIZE_MM, edge_names=None, seam_tolerance=1e-3):
        super().__init__(h, seam_tolerance)
        self.edge_names = dict(edge_names or {})
        self.named_edges = {}
        self._by_hash = {}  # hashCode -> [(edge, name)] (isSame decides among equal hashes)

    def name_of(self, edge):
        """The edge's name (the same for every face sharing it, either orientation)."""
        key = edge.hashCode()
        seen = self._by_hash.setdefault(key, [])
        for other, name in seen:
            if other.isSame(edge):
                return name
        name = self.edge_names.get(key) if not seen else None
        if name is None or name in self.named_edges:
            counter = len(self.named_edges)
            taken = set(self.edge_names.values()) | set(self.named_edges)
            while f"edge{counter}" in taken:
                counter += 1
            name = f"edge{counter}"
        seen.append((edge, name))
        self.named_edges[name] = edge
        # two faces' curves of one edge are each within its tolerance of the edge
        self.seam_tolerance = max(self.seam_tolerance, 2.0 * float(edge.Tolerance))
        return name

    def nodes(self, edge, surface, min_segments=1):
        """As the core's ``EdgeBook.nodes``; an edge's end nodes are its OCC vertices' points.

        A corner node of a loop takes its point from one of the two edges meeting there,
        and two faces sharing an edge may meet it with different neighbours: ending every
        edge exactly on its vertices' points makes the corners the same in every face.
        """
        fresh = edge.name not in self.edges
        t, uv, xyz = super().nodes(edge, surface, min_segments)
        occ_edge = self.named_edges.get(edge.name)
        if fresh and occ_edge is not None:
            vertices = occ_edge.Vertexes
            corners = _vectors([vertex.Point for vertex in vertices])
            for end in (0, -1):
                gaps = np.linalg.norm(corners - xyz[end], axis=1)
                nearest = int(np.argmin(gaps))
                # a curve ending off its vertex is left for the loop's corner check to report
                if gaps[nearest] <= max(2.0 * vertices[nearest].Tolerance, 1e-6):
                    xyz[end] = corners[nearest]
        return t, uv, xyz


def _pcurve(face, edge, piece):
    """The edge's curve on the face as t (k,) in [0, 1] -> uv (k, 2), in the edge's direction."""
    found = face.curveOnSurface(edge)
    if not found:
        raise GeometryError(piece, "an edge of the face has no curve on its surface: cut the face "
                            "from a larger one (BOPTools.SplitAPI.slice) or make its edges from "
                            "2D curves on the surface (curve2d.toShape(surface))")
    curve2d, first, last = found
    value = curve2d.value
    span = last - first

    def curve(t):
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        return np.array([(p.x, p.y) for p in (value(first + s * span) for s in t.tolist())],
                        dtype=np.float64).reshape(-1, 2)

    return curve


def face_loops(face, book, surface, piece="piece"):
    """The trim loops of a face as the mesher's named edges.

    Parameters
    ----------
    face : Part.Face
        Its orientation must be Forward (see :func:`mesh_face` for Reversed faces).
    book : OccEdgeBook
        Names the edges (and pre-discretises the two sides of a seam edge together).
    surface : OccSurface
        The face's surface.
    piece : str
        Name for error messages.

    Returns
    -------
    list of list of TrimEdge
        Outer loop first (counterclockwise in (u, v)), then the holes.
    """
    outer = face.OuterWire
    wires = [outer] + [w for w in face.Wires if not w.isSame(outer)]
    loops = []
    for wire in wires:
        loop, names = [], set()
        for edge in wire.OrderedEdges:
            if edge.Degenerated:
                raise GeometryError(piece, "the face has a degenerated edge (a pole of its "
                                    "surface): cut the piece away from the pole")
            name = book.name_of(edge)
            if name in names:  # the second side of a seam edge of a periodic surface
                name += OTHER_SIDE
            names.add(name)
            curve = _pcurve(face, edge, piece)
            _check_on_edge(edge, curve, surface, name, piece)
            loop.append(TrimEdge(name, curve, reversed=edge.Orientation == "Reversed"))
        loops.append(loop)
    _share_seam_sides(loops, book, surface)
    return loops


def _check_on_edge(edge, curve, surface, name, piece, samples=7):
    """Raise if the face's curve of an edge strays from the edge by more than its tolerance."""
    import Part

    points = surface.evaluate(curve(np.linspace(0.0, 1.0, samples)))[0]
    gap = max(edge.distToShape(Part.Vertex(*p))[0] for p in points.tolist())
    if gap > 2.0 * float(edge.Tolerance) + 1e-6:
        raise GeometryError(piece, f"the curve on the surface of edge {name} lies {gap:.3g} mm off "
                            "the edge (a face whose edges were projected onto its surface?)")


def _share_seam_sides(loops, book, surface):
    """Give the second side of each seam edge the first side's nodes (one discretisation)."""
    for loop in loops:
        sides = {e.name: e for e in loop}
        for edge in loop:
            if not edge.name.endswith(OTHER_SIDE):
                continue
            first = sides[edge.name[:-len(OTHER_SIDE)]]
            if first.name not in book.edges:
                book.nodes(first, surface, min_segments=max(1, 4 - len(loop)))
            book.edges[edge.name] = book.edges[first.name]


# --- size functions -------------------------------------------------------------------------

def curvature_size_function(faces_and_surfaces, h=MESH_SIZE_MM, max_area_error=DEFAULT_MAX_AREA_ERROR,
                            samples=65, grading=0.3):
    """One size function for faces: finer where flat triangles or straight chords lose area.

    Two bounds, each ``max_area_error`` of a face's area (so about twice that at worst):

    - inside, the rule of :func:`MTMWorkbench.core.meshing.sizing.curvature_size`: a flat
      triangle of edge a loses a^2 |H^2 / 8 + K / 12| of its area;
    - along the edges, a chord of length a cuts a sliver of kappa_g a^3 / 12 off a trim
      curve of geodesic curvature kappa_g; with a = sqrt(12 e A / (P kappa_g)) (A the
      face's area, P its perimeter) the slivers add up to at most e A.

    The samples of all faces share one KD-tree (nearest sample), so an edge between two
    faces gets the same size from either side. Sizes are graded (no sample larger than
    another's size plus ``grading`` times their distance): the edges are discretised
    with these sizes as they are, and a jump from fine to coarse nodes along an edge
    would leave thin triangles at the jump.

    Parameters
    ----------
    faces_and_surfaces : sequence of (Part.Face, Surface)
        Forward faces and their surfaces.
    h : float
        Largest edge length, mm.
    max_area_error : float
        e above.
    samples : int
        Curvature samples per parameter axis of each face.
    grading : float
        Largest change of size per mm.

    Returns
    -------
    callable
        xyz (k, 3) -> (k,) mm.
    """
    points, sizes = [], []
    for face, surface in faces_and_surfaces:
        u0, u1, v0, v1 = face.ParameterRange
        xyz, mean, gaussian = curvatures(surface, np.linspace(u0, u1, samples),
                                         np.linspace(v0, v1, samples))
        density = np.abs(chordal_deficit_density(mean, gaussian)).ravel()
        with np.errstate(divide="ignore"):
            sizes.append(np.minimum(float(h), np.sqrt(max_area_error / density)))
        points.append(xyz.reshape(-1, 3))
        sliver_budget = 12.0 * max_area_error * face.Area / sum(e.Length for e in face.Edges)
        for edge in face.Edges:
            if edge.Degenerated:
                continue
            xyz, curvature = _geodesic_curvature(face, edge, surface, max(64, int(4 * edge.Length / h)))
            with np.errstate(divide="ignore"):
                sizes.append(np.minimum(float(h), np.sqrt(sliver_budget / curvature)))
            points.append(xyz)
    points = np.concatenate(points)
    tree = cKDTree(points)
    return SizeField(tree, _graded(tree, np.concatenate(sizes), float(h), grading))


class SizeField:
    """Target edge length at any point: the size of the nearest sample, mm.

    Parameters
    ----------
    tree : scipy.spatial.cKDTree
        The samples, mm.
    sizes : ndarray, shape (k,)
        mm, one per sample.
    """

    def __init__(self, tree, sizes):
        self.tree, self.sizes = tree, np.asarray(sizes, dtype=np.float64)

    def __call__(self, xyz):
        """xyz (k, 3) mm -> (k,) mm."""
        return self.sizes[self.tree.query(np.asarray(xyz, dtype=np.float64).reshape(-1, 3))[1]]

    def content_key(self):
        import hashlib

        sha = hashlib.sha256(np.ascontiguousarray(self.tree.data).tobytes())
        sha.update(self.sizes.tobytes())
        return sha.hexdigest()


def _graded(tree, sizes, largest, grading, near=4.0):
    """Sizes lowered to min_j (size_j + grading * distance_ij) over the samples of a tree.

    Exact, and cheaper than taking every pair within the largest reach: a sample j lowered
    by a neighbour k (size_k + grading d_kj < size_j) lowers no sample i below what k
    does (triangle inequality), so only the samples no neighbour within ``near`` mm
    lowers are spread over the full reach.
    """
    reach = (largest - sizes.min()) / grading
    if reach <= 0:
        return sizes
    graded = sizes.copy()
    pairs = tree.sparse_distance_matrix(tree, min(near, reach), output_type="ndarray")
    _lower(graded, pairs["i"], sizes[pairs["j"]] + grading * pairs["v"])
    sources = np.flatnonzero((graded >= sizes) & (sizes < largest))
    if len(sources):
        pairs = tree.sparse_distance_matrix(cKDTree(tree.data[sources]), reach, output_type="ndarray")
        _lower(graded, pairs["i"], sizes[sources[pairs["j"]]] + grading * pairs["v"])
    return graded


def _lower(values, index, limits):
    """values[index[k]] = min(values[index[k]], limits[k]) for every k (np.minimum.at, faster)."""
    if not len(index):
        return
    order = np.argsort(index, kind="stable")
    index, limits = index[order], limits[order]
    starts = np.flatnonzero(np.r_[True, index[1:] != index[:-1]])
    values[index[starts]] = np.minimum(values[index[starts]], np.minimum.reduceat(limits, starts))


def _geodesic_curvature(face, edge, surface, n):
    """Points (n, 3) along an edge and the absolute geodesic curvature there (n,), 1/mm."""
    t = np.linspace(0.0, 1.0, n)
    xyz, du, dv = surface.evaluate(_pcurve(face, edge, "piece")(t))
    normal = np.cross(du, dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    first = np.gradient(xyz, t, axis=0)
    second = np.gradient(first, t, axis=0)
    speed = np.linalg.norm(first, axis=1)
    bend = np.einsum("ij,ij->i", second, np.cross(normal, first))
    return xyz, np.abs(bend) / np.maximum(speed, 1e-300) ** 3


def _size(size_function, h, faces_and_surfaces, max_area_error):
    if size_function is None:
        return float(h)
    if size_function == "curvature":
        return curvature_size_function(faces_and_surfaces, h, max_area_error)
    if callable(size_function):
        return size_function
    raise ValueError(f"size_function must be None, 'curvature' or a callable, not {size_function!r}")


# --- areas ----------------------------------------------------------------------------------

def face_area(surface, mesh, loops, book, samples_per_segment=8):
    """The face's exact area (mm^2): the surface over the mesh, plus the slivers between each
    boundary segment and its trim curve, by quadrature.

    The mesh covers the polygon of its boundary nodes in (u, v) exactly, so the quadrature
    of the area element over its triangles is the surface's area over that polygon; each
    segment's sliver up to the curve is a fan of small uv triangles (signed: a curve bulging
    out of the polygon adds, one bulging in takes away). Independent of OCC's ``face.Area``,
    which was 0.07 % too large on the half-torso face (BRepGProp's default integration).

    Parameters
    ----------
    surface : Surface
    mesh : PieceMeshResult
        Triangles counterclockwise in (u, v).
    loops : list of list of TrimEdge
        The loops the mesh was made from.
    book : EdgeBook
        Holds each edge's node parameters.
    """
    area = surface_area(surface, mesh.uv, mesh.triangles)
    k = samples_per_segment
    for loop in loops:
        for edge in loop:
            t = book.edges[edge.name].t
            steps = t[:-1, None] + np.diff(t)[:, None] * np.linspace(0.0, 1.0, k + 1)[None, :]
            uv = edge.parametrised(surface)(steps.ravel())  # (segments * (k + 1), 2)
            first = np.arange(len(t) - 1)[:, None] * (k + 1)
            j = np.arange(1, k)[None, :]
            fan = np.stack(np.broadcast_arrays(first, first + j, first + j + 1), -1).reshape(-1, 3)
            # the fan's own chords leave an error ~ 1 / k^2: extrapolate from k and k / 2
            fine = surface_area(surface, uv, fan)
            j = np.arange(2, k, 2)[None, :]
            half = np.stack(np.broadcast_arrays(first, first + j, first + j + 2), -1).reshape(-1, 3)
            sliver = fine + (fine - surface_area(surface, uv, half)) / 3.0
            area += -sliver if edge.reversed else sliver
    return area


# --- meshing ---------------------------------------------------------------------------------

def mesh_face(face, h=MESH_SIZE_MM, book=None, edge_names=None, size_function=None,
              max_area_error=DEFAULT_MAX_AREA_ERROR, name="piece", improve=True, slits=()):
    """Mesh one OCC face with the advancing front.

    Parameters
    ----------
    face : Part.Face
    h : float
        Target edge length, mm (with a size function: the largest one).
    book : OccEdgeBook, optional
        Shared by faces whose meshes must conform along shared edges. Its own ``h`` sets
        the spacing along the edges; without a book one is made with this face's size.
    edge_names : dict of int to str, optional
        Names by ``edge.hashCode()`` (added to ``book``'s); others are ``edge<i>``.
    size_function : None, "curvature" or callable
        None: h everywhere. "curvature": finer where the surface is curved, bounding the
        interior chordal area deficit by ``max_area_error`` (see
        :func:`curvature_size_function`). A callable: xyz (k, 3) -> (k,) mm.
    max_area_error : float
        For ``size_function="curvature"``.
    name : str
        The piece's name in error messages.
    improve : bool
        The core's edge-swap and smoothing passes.
    slits : sequence of Slit
        Darts cut into the face before meshing (:class:`Slit`); their sides and the two
        parts of their edge are named as :func:`MTMWorkbench.core.meshing.slits.slit_boundary`
        names them.

    Returns
    -------
    PieceMeshResult
        As :func:`MTMWorkbench.core.meshing.mesh_piece`, with ``uv`` in the face's surface
        parameters and ``boundary_nodes`` by edge name. Triangles face the way the face
        does (``face.normalAt``): for a Reversed face they are clockwise in (u, v), and
        its ``boundary_loops`` run the other way round. ``stats`` adds ``face_area``
        (exact, mm^2, see :func:`face_area`), ``area_error`` (mesh area / face area - 1),
        ``occ_face_area`` (``face.Area``), ``reversed`` and ``evaluator``.

    Raises
    ------
    GeometryError
        A face the mesher cannot handle (a pole, no curve on the surface, loops that
        cross, an edge whose two faces disagree about its points, ...).
    """
    if book is not None and not isinstance(book, OccEdgeBook):
        raise TypeError("book must be an OccEdgeBook (it names the OCC edges)")
    reversed_face = face.Orientation == "Reversed"
    forward = face.reversed() if reversed_face else face
    surface = OccSurface(forward.Surface, forward.ParameterRange)
    size = _size(size_function, h, [(forward, surface)], max_area_error)
    if book is None:
        book = OccEdgeBook(size)
    for key, edge_name in (edge_names or {}).items():
        if book.edge_names.setdefault(key, edge_name) != edge_name:
            raise ValueError(f"edge {key} is already named {book.edge_names[key]!r}")
    loops = face_loops(forward, book, surface, piece=name)
    boundary = discretise_boundary(surface, loops, h=size, book=book, piece=name)
    for slit in slits:
        boundary = _cut_slit(boundary, forward, surface, slit, size, name)
    # the advancing front is pure numpy: a command may have run this very call in a worker
    mesh = precomputed.call(mesh_boundary, surface, boundary, h=size, improve=improve)
    exact_area = face_area(surface, mesh, loops, book)
    if reversed_face:
        mesh.triangles = mesh.triangles[:, ::-1].copy()
        mesh.boundary_loops = [loop[::-1].copy() for loop in mesh.boundary_loops]
    mesh.stats.update(face_area=exact_area, area_error=mesh.stats["area"] / exact_area - 1.0,
                      occ_face_area=float(face.Area), reversed=reversed_face,
                      evaluator=surface.method)
    return mesh


class Slit:
    """A dart to cut into a face before meshing.

    Attributes
    ----------
    name : str
    edge : str
        The face's edge (its name in the book) the dart starts on.
    apex : ndarray (3,)
        Where the dart points, mm (on the surface).
    start : ndarray (3,)
        The end of ``edge`` that ``fraction`` counts from, mm.
    fraction : float or None
        The mouth's place along the edge from ``start``; None: the edge's node nearest the apex.
    short_mm : float
        The cut ends this far short of the apex.
    """

    def __init__(self, name, edge, apex, start, fraction=None, short_mm=0.0):
        self.name, self.edge, self.fraction, self.short_mm = name, edge, fraction, float(short_mm)
        self.apex, self.start = np.asarray(apex, dtype=float), np.asarray(start, dtype=float)


def _cut_slit(boundary, face, surface, slit, size, piece):
    import FreeCAD

    nodes = boundary.edge_nodes.get(slit.edge)
    if nodes is None:
        raise GeometryError(piece, f"dart {slit.name}: the piece has no edge {slit.edge}")
    if slit.fraction is None:
        mouth = mouth_node(boundary, slit.edge, slit.apex)
    else:
        xyz = boundary.xyz[nodes]
        if np.linalg.norm(xyz[-1] - slit.start) < np.linalg.norm(xyz[0] - slit.start):
            xyz, nodes = xyz[::-1], nodes[::-1]
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
        inner = np.arange(1, len(nodes) - 1)
        if not len(inner):
            raise GeometryError(piece, f"dart {slit.name}: its edge {slit.edge} has no inner node")
        mouth = int(nodes[inner[np.argmin(np.abs(along[inner] - slit.fraction * along[-1]))]])
    mouth_xyz = boundary.xyz[mouth]
    towards = slit.apex - mouth_xyz
    length = float(np.linalg.norm(towards))
    if not length > slit.short_mm + 1.0:
        raise GeometryError(piece, f"dart {slit.name}: its apex is within {slit.short_mm + 1.0:g} mm of its mouth")
    target = slit.apex - slit.short_mm * towards / length
    u, v = face.Surface.parameter(FreeCAD.Vector(*target))
    apex_uv = project_uv(surface, target, [u, v])
    spacing = float(np.mean(size(np.array([mouth_xyz, target])))) if callable(size) else float(size)
    return slit_boundary(boundary, surface, slit.edge, mouth, apex_uv, spacing, slit.name)


def shared_book(faces, h=MESH_SIZE_MM, size_function=None, max_area_error=DEFAULT_MAX_AREA_ERROR, edge_names=None):
    """The edge book :func:`mesh_faces` makes for ``faces``: its size function (one for all
    the faces, "curvature" or not, see :func:`mesh_face`) is ``book.h``. Meshing some of the
    faces again with it (``mesh_faces(..., book=book, size_function=book.h)``) gives them
    the same nodes along every edge they share with the others."""
    oriented = [f.reversed() if f.Orientation == "Reversed" else f for f in faces]
    surfaces = [(f, OccSurface(f.Surface, f.ParameterRange)) for f in oriented]
    return OccEdgeBook(_size(size_function, h, surfaces, max_area_error), edge_names)


def mesh_faces(faces, h=MESH_SIZE_MM, names=None, edge_names=None, size_function=None,
               max_area_error=DEFAULT_MAX_AREA_ERROR, book=None, improve=True, slits=None):
    """Mesh faces with one shared book, so that meshes conform along shared edges.

    Parameters
    ----------
    faces : sequence of Part.Face
    h, size_function, max_area_error, improve
        As :func:`mesh_face`; a "curvature" size function is one for all the faces.
    names : sequence of str, optional
        A name per face (default ``piece<i>``).
    edge_names : dict of int to str, optional
        As :func:`mesh_face`.
    book : OccEdgeBook, optional
        Default: a new one with the common size.
    slits : dict of str to sequence of Slit, optional
        Darts to cut into faces, by face name (see :func:`mesh_face`).

    Returns
    -------
    dict of str to PieceMeshResult
        In the order of ``faces``.
    """
    faces = list(faces)
    names = [f"piece{i}" for i in range(len(faces))] if names is None else list(names)
    if len(names) != len(faces) or len(set(names)) != len(names):
        raise ValueError("names must give each face its own name")
    if book is None:
        book = shared_book(faces, h, size_function, max_area_error, edge_names)
        size_function = book.h if size_function == "curvature" else size_function
    elif edge_names:
        for key, edge_name in edge_names.items():
            book.edge_names.setdefault(key, edge_name)
    return {name: mesh_face(face, h=h, book=book, size_function=size_function,
                            max_area_error=max_area_error, name=name, improve=improve,
                            slits=(slits or {}).get(name, ()))
            for name, face in zip(names, faces)}


def boundary_offsets(mesh, book):
    """Largest distance (mm) of each named edge's mesh nodes from its OCC edge.

    Parameters
    ----------
    mesh : PieceMeshResult
        From :func:`mesh_face` with ``book``.
    book : OccEdgeBook

    Returns
    -------
    dict of str to float
    """
    import Part

    offsets = {}
    for name, nodes in mesh.boundary_nodes.items():
        edge = book.named_edges[name[:-len(OTHER_SIDE)] if name.endswith(OTHER_SIDE) else name]
        offsets[name] = max(edge.distToShape(Part.Vertex(*p))[0]
                            for p in mesh.vertices[nodes].tolist())
    return offsets


def surface_offset(surface, mesh, sample=200):
    """Largest distance (mm) of mesh vertices from OCC's points at their parameters.

    ``surface`` is the OCC surface (``face.Surface``); up to ``sample`` vertices are checked.
    """
    index = np.linspace(0, len(mesh.uv) - 1, min(sample, len(mesh.uv))).astype(int)
    exact = _PointwiseEvaluator(surface).evaluate(mesh.uv[index])[0]
    return float(np.linalg.norm(exact - mesh.vertices[index], axis=1).max())


def join_meshes(meshes):
    """One mesh of several faces' meshes, the nodes they share (seams) merged.

    Meshes from one :class:`OccEdgeBook` have bit-identical points along shared edges
    (and along the two sides of a periodic seam), so merging exact duplicates glues them.

    Parameters
    ----------
    meshes : sequence of PieceMeshResult

    Returns
    -------
    vertices : ndarray, shape (n, 3)
        mm, in order of first appearance.
    triangles : ndarray, shape (m, 3), int64
    boundary_nodes : dict of str to ndarray of int
        Each named edge's nodes in the joined mesh (an edge of two faces once).
    """
    meshes = list(meshes)
    stacked = np.concatenate([m.vertices for m in meshes])
    _, first, inverse = np.unique(stacked, axis=0, return_index=True, return_inverse=True)
    # number the merged points in order of first appearance
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    index = rank[inverse.ravel()]
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes])
    triangles = np.concatenate([index[m.triangles + offset] for m, offset in zip(meshes, offsets)])
    boundary = {}
    for m, offset in zip(meshes, offsets):
        for name, nodes in m.boundary_nodes.items():
            boundary.setdefault(name.split(OTHER_SIDE)[0], index[nodes + offset])
    return stacked[first[order]], triangles, boundary
