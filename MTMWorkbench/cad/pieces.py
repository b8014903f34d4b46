"""Pattern pieces: the half-torso surface cut along feature lines, as schemes say.

A scheme (:class:`MTMWorkbench.core.schemes.Scheme`) lists each piece as the cycle of
landmarks around its boundary; between two consecutive landmarks the boundary follows the
feature line that passes through both (as end points or on the way), or the line the
piece's ``lines`` map names for that pair (``{"SXP-SP": "SP-SXP-front"}``). Pieces are built in the
surface's parameter plane: every boundary stretch becomes one 2-D B-spline on the
surface (an edge with its curve on the surface), made once and used by both pieces it
separates, so neighbouring pieces share their edges exactly and meshes conform along
seams. This avoids boolean splitting of the face by nearly-coincident 3-D curves.
"""

import numpy as np

from MTMWorkbench.core.schemes import Stretch, as_scheme, cycle_stretches
from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.triangles import triangle_areas

#: A landmark is on a line when the line passes this close, mm (as for the feature lines;
#: the stretch then starts and ends exactly at the landmark).
ON_LINE_MM = 1.5

#: Spacing of the samples that carry a boundary stretch into the parameter plane, mm.
SAMPLE_MM = 2.0


def uv_of(surface, points, start_uv):
    """Parameters (u, v) of points on a B-spline surface by Newton steps from a start, (n, 2)."""
    result = np.array(start_uv, dtype=float)
    for i, p in enumerate(points):
        u, v = result[i]
        for _ in range(8):
            s = surface.value(u, v)
            su = surface.getDN(u, v, 1, 0)
            sv = surface.getDN(u, v, 0, 1)
            jac = np.array([[su.x, sv.x], [su.y, sv.y], [su.z, sv.z]])
            residual = np.asarray(p) - np.array([s.x, s.y, s.z])
            step, *_ = np.linalg.lstsq(jac, residual, rcond=None)
            u, v = u + step[0], float(np.clip(v + step[1], 0.0, 1.0))
            if np.abs(step).max() < 1e-10:
                break
        result[i] = (u, v)
    return result


def _samples(shape, spacing=SAMPLE_MM):
    """Dense points along an edge or wire of a feature line, in its order."""
    return np.array([tuple(p) for p in shape.discretize(Distance=spacing)])


def _locate(samples, point):
    """Arc-length position of the point of a polyline nearest ``point``, and the distance."""
    seg = np.diff(samples, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    offsets = samples[:-1] - point
    t = np.clip(-(offsets * seg).sum(axis=1) / np.maximum(lengths**2, 1e-12), 0.0, 1.0)
    nearest = samples[:-1] + t[:, None] * seg
    distance = np.linalg.norm(nearest - point, axis=1)
    i = int(np.argmin(distance))
    position = float(np.concatenate([[0.0], np.cumsum(lengths)])[i] + t[i] * lengths[i])
    return position, float(distance[i])


def _stretch(samples, a, b):
    """The part of a polyline between two of its points, from a to b, ends exact."""
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=1))])
    sa, _ = _locate(samples, a)
    sb, _ = _locate(samples, b)
    lo, hi = sorted((sa, sb))
    inner = samples[(cumulative > lo + 0.2) & (cumulative < hi - 0.2)]
    stretch = np.vstack([a, inner, b]) if sa <= sb else np.vstack([a, inner[::-1], b])
    return stretch


class PieceBuilder:
    """Builds the pieces of a scheme on one torso model, sharing boundary edges."""

    def __init__(self, model):
        self.model = model
        self.surface = model.surface
        self.samples = {name: _samples(shape) for name, shape in model.lines.items()}
        self.edges = {}

    def line_through(self, a_name, b_name, what, named=None):
        """The feature line passing through two landmarks (ends or interior).

        ``named`` forces a line (two lines may join the same landmarks: the front and the
        back armhole both run from SP to SXP); otherwise the shortest stretch wins.
        """
        a, b = self.model.landmarks[a_name], self.model.landmarks[b_name]
        if named is not None:
            if named not in self.samples:
                raise GeometryError(what, f"unknown feature line {named}")
            candidates = {named: self.samples[named]}
        else:
            candidates = self.samples
        best = None
        for name, samples in candidates.items():
            sa, da = _locate(samples, a)
            sb, db = _locate(samples, b)
            if da < ON_LINE_MM and db < ON_LINE_MM and abs(sa - sb) > 1.0:
                span = abs(sa - sb)
                if best is None or span < best[0]:
                    best = (span, name)
        if best is None:
            raise GeometryError(what, f"no feature line runs from {a_name} to {b_name}")
        return best[1]

    def edge(self, a_name, b_name, what, named=None):
        """The boundary edge from landmark a to b (made once; reversed for the neighbour)."""
        import Part
        from FreeCAD import Base

        key = tuple(sorted((a_name, b_name))) + (named,)
        if key not in self.edges:
            line = self.line_through(a_name, b_name, what, named)
            first, second = key[:2]
            points = _stretch(self.samples[line], self.model.landmarks[first], self.model.landmarks[second])
            uv = uv_of(self.surface, points, self.model.geometry.nearest_uv(points))
            curve = Part.Geom2d.BSplineCurve2d()
            # 1e-5 in (u, v) is about 0.01 mm on the torso; tighter tolerances make the fit wiggle.
            curve.approximate(Points=[Base.Vector2d(u, v) for u, v in uv], DegMin=3, DegMax=5, Tolerance=1e-5)
            self.edges[key] = (curve.toShape(self.surface, curve.FirstParameter, curve.LastParameter), line)
        edge, line = self.edges[key]
        return edge if (a_name, b_name) == key[:2] else edge.reversed(), line

    def boundary(self, name, stretches, scheme_name):
        """The edge keys (with direction) and line names round one piece, from its
        stretches in order (:class:`~MTMWorkbench.core.schemes.Stretch`)."""
        what = f"scheme {scheme_name}, piece {name}"
        for stretch in stretches:
            if stretch.start not in self.model.landmarks:
                raise GeometryError(what, f"unknown landmark {stretch.start}")
        keys, lines = [], []
        for a, b, named in ((s.start, s.end, s.line) for s in stretches):
            _, line = self.edge(a, b, what, named)
            key = tuple(sorted((a, b))) + (named,)
            keys.append((key, (a, b) != key[:2]))
            lines.append(line)
        return keys, lines

    def faces(self, boundaries, scheme_name, sew=True):
        """Faces of all pieces, sewn so that neighbours share their common edges."""
        import Part

        faces = {}
        for name, (edge_keys, _) in boundaries.items():
            what = f"scheme {scheme_name}, piece {name}"
            edges = [self.edges[key][0].reversed() if backwards else self.edges[key][0]
                     for key, backwards in edge_keys]
            wire = Part.Wire(edges)
            if not wire.isClosed():
                raise GeometryError(what, "its boundary does not close")
            face = Part.Face(self.surface, wire)
            if not face.isValid() or face.Area <= 0:
                raise GeometryError(what, "its boundary does not enclose a valid face")
            faces[name] = face
        if sew and len(faces) > 1:
            # The same 2-D curves bound both neighbours, so sewing at a tight tolerance
            # only merges their copies into one shared edge (meshes then conform).
            shell = Part.Shell(list(faces.values()))
            shell.sewShape(1e-4)
            sewn = shell.Faces
            if len(sewn) == len(faces):
                for name, face in list(faces.items()):
                    centre = face.CenterOfMass
                    faces[name] = min(sewn, key=lambda f: (f.CenterOfMass - centre).Length)
        return faces


def build_pieces(model, scheme):
    """Faces of a scheme's pieces on a torso model, neighbours sharing their edges.

    ``scheme``: a :class:`~MTMWorkbench.core.schemes.Scheme`, a scheme's name or file, or
    its data (see :func:`~MTMWorkbench.core.schemes.as_scheme`).

    Returns
    -------
    dict name -> {"face": Part.Face, "boundary": [landmark, ...], "lines": [line per edge], "spec": Piece}
    """
    scheme = as_scheme(scheme)
    builder = PieceBuilder(model)
    boundaries = {}
    for piece in scheme.pieces:
        boundaries[piece.name] = builder.boundary(piece.name, piece.stretches, scheme.name)
    faces = builder.faces(boundaries, scheme.name)
    return {piece.name: {"name": piece.name, "face": faces[piece.name], "boundary": list(piece.boundary),
                         "lines": boundaries[piece.name][1], "spec": piece, "points": model.landmarks}
            for piece in scheme.pieces}


def scheme_outlines(model, scheme):
    """Where a scheme's pieces would be cut, without cutting them: piece name -> one polyline
    (k, 3) per stretch round the piece, in order, each along its feature line between its
    two landmarks (body-frame mm). No curve is fitted and no face split, so it is cheap
    beside :func:`build_pieces`: the scheme chooser's preview.

    Raises
    ------
    GeometryError
        A stretch whose landmark is unknown or that no feature line runs along, naming
        the scheme and the piece (as :func:`build_pieces` would).
    """
    scheme = as_scheme(scheme)
    builder = PieceBuilder(model)
    outlines = {}
    for piece in scheme.pieces:
        what = f"scheme {scheme.name}, piece {piece.name}"
        polylines = []
        for stretch in piece.stretches:
            for name in (stretch.start, stretch.end):
                if name not in model.landmarks:
                    raise GeometryError(what, f"unknown landmark {name}")
            line = builder.line_through(stretch.start, stretch.end, what, stretch.line)
            polylines.append(_stretch(builder.samples[line], model.landmarks[stretch.start],
                                      model.landmarks[stretch.end]))
        outlines[piece.name] = polylines
    return outlines


def region_area(model, deflection=0.2):
    """Area of the pattern region: inside the centre lines, the waistline and the neckline,
    outside the armhole, mm^2 (what a scheme's pieces must add up to; ``deflection`` as in
    :func:`surface_area`)."""
    builder = PieceBuilder(model)
    outer, _ = builder.boundary("outline", _stretches(["FNP", "FWP", "SWP", "BWP", "BNP", "SNP"]), "region")
    hole, _ = builder.boundary("armhole", _stretches(["SP", "FAP", "SXP", "BAP"]), "region")
    faces = builder.faces({"outline": (outer, None), "armhole": (hole, None)}, "region", sew=False)
    return surface_area(faces["outline"], deflection) - surface_area(faces["armhole"], deflection)


def _stretches(cycle):
    return [Stretch(a, b) for a, b in cycle_stretches(cycle)]


def seam_lengths(pieces, scheme):
    """For each seam of a scheme: its length on either piece (the shared boundary), mm."""
    scheme = as_scheme(scheme)
    result = []
    for seam in scheme.seams:
        lengths = [_side_length(pieces[side.piece], side) for side in seam.sides]
        result.append({"name": seam.name, "a": seam.a, "b": seam.b,
                       "length_a_mm": lengths[0], "length_b_mm": lengths[1]})
    return result


def stretch_edges(piece):
    """The piece's boundary edges in the order of its landmark cycle (stretch k runs from
    landmark k to landmark k+1)."""
    points = piece["points"]
    edges = list(piece["face"].OuterWire.Edges)
    ordered = []
    for a, b in cycle_stretches(piece["boundary"]):
        ends = {a: points[a], b: points[b]}
        match = None
        for edge in edges:
            p, q = np.array(edge.Vertexes[0].Point), np.array(edge.Vertexes[-1].Point)
            close = lambda x, y: np.linalg.norm(x - y) < 0.05  # noqa: E731  (sewing may nudge vertices)
            if (close(p, ends[a]) and close(q, ends[b])) or (close(p, ends[b]) and close(q, ends[a])):
                match = edge
                break
        if match is None:
            raise GeometryError(f"piece {piece.get('name', '')}", f"no boundary edge from {a} to {b}")
        ordered.append(match)
    return ordered


def _side_length(piece, side):
    """Length of a piece's side of a seam (a :class:`~MTMWorkbench.core.schemes.SeamSide`), mm."""
    boundary = piece["boundary"]
    n = len(boundary)
    way = [boundary.index(a) if boundary[(boundary.index(a) + 1) % n] == b else boundary.index(b)
           for a, b in zip(side.path, side.path[1:])]
    if len(way) > 1 and way[1] != (way[0] + 1) % n:
        way.reverse()  # summed in the cycle's order, from the side's first stretch round
    edges = stretch_edges(piece)
    return float(sum(edges[k].Length for k in way))


def surface_area(face, deflection=0.2):
    """Area of a face from a fine tessellation, mm^2.

    OCC's ``face.Area`` integrates trimmed B-spline faces with a fixed quadrature and was
    0.08 % off on the torso's outline face; a 0.2 mm tessellation agrees between a region
    and its pieces to a few parts per million.
    """
    vertices, triangles = face.tessellate(deflection, True)
    v = np.array([tuple(p) for p in vertices])
    t = np.asarray(triangles)
    return float(triangle_areas(v, t).sum())
