"""Pattern pieces as Sketcher sketches on the XY plane, editable in FreeCAD.

One ``Sketcher::SketchObject`` per :class:`~MTMWorkbench.pattern.types.PatternPiece`, the
geometry at the piece's laid-out coordinates (mm), in this order:

* the net (sew) line: one line segment per polygon side, consecutive sides joined by
  ``Coincident`` constraints (normal geometry, a closed wire of the sketch's Shape);
* the cut line (normal geometry, the second closed wire); left out when it is the net line
  (no seam allowance), because equal edges would be joined into one broken wire; on the
  fold, construction geometry (below);
* notches, internal lines, stretches (optional), the grain line and the landmarks as
  construction geometry; internal lines are joined like the net, landmarks and internal-line
  ends lying on a net vertex are pinned to it.

Notches are construction lines, not normal ones: Sketcher builds its Shape by chaining every
normal edge that shares a vertex with a wire, and a notch meeting a net or cut vertex (seam
ends sit on corners, so this is the common case) turns that closed wire into an open,
branched one (checked on FreeCAD 0.20.2). The pattern files draw notches from the
PatternPiece itself (:func:`MTMWorkbench.pattern.dxf.notch_segment`, the same segment as
here).

A piece cut on the fold has no seam allowance along the fold: its cut line runs through the
net's fold corners (and along the net where the fold stretch bulges out). Any normal cut
geometry then shares vertices with the net, and Sketcher chains it into the net's wire: a
closed net and an open cut line ending on two of its vertices came out as one open,
branched wire of all their edges (checked on FreeCAD 0.20.2, in either geometry order), and
only a gap between them would keep them apart. So there the whole cut line is one closed
construction polyline (the piece's cut polygon, starting at the fold's first corner), its
vertices on net vertices pinned to them by ``Coincident`` constraints; the sketch's Shape
is the net wire alone, and :func:`outline_wires` builds the cut wire from the construction
segments. ``CutStorage`` says which of the three ways a sketch stores its cut line.

Where each part lies is stored on the sketch: ``NetRange`` and ``CutRange`` (geometry index
``[start, stop)``) and ``GeometryJson`` (every part by name; for a construction cut,
``cut_fold`` is the ``[start, stop)`` of its segments along the fold). The sketch solves with
no conflicting or redundant constraint; it is not fully constrained (the net can be dragged).
"""

import json

import numpy as np

from MTMWorkbench.cad.proxies import property_adder
from MTMWorkbench.errors import GeometryError

#: Points of a polyline closer than this (mm) are one point (Part refuses zero-length lines).
MERGE_TOLERANCE = 1e-6
#: Cut and net vertices closer than this (mm) would be chained into one wire by Sketcher.
TOUCH_TOLERANCE = 1e-4
#: ``CutStorage`` values: the cut is its own closed wire, is the net's wire (no seam
#: allowance), or is construction geometry (it touches the net along the fold).
CUT_WIRE, CUT_IS_NET, CUT_CONSTRUCTION = "wire", "net", "construction"


def _distinct(points, closed):
    """``points`` (k, 2) as floats without consecutive repeats (and, if closed, no repeated start)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not len(points):
        return points
    keep = np.r_[True, np.linalg.norm(np.diff(points, axis=0), axis=1) > MERGE_TOLERANCE]
    points = points[keep]
    if closed and len(points) > 1 and np.linalg.norm(points[-1] - points[0]) <= MERGE_TOLERANCE:
        points = points[:-1]
    return points


def _vector(point):
    import FreeCAD

    return FreeCAD.Vector(float(point[0]), float(point[1]), 0.0)


class _SketchBuilder:
    """Collects geometry and constraints, so the sketch gets each in one call."""

    def __init__(self):
        self.geometry, self.construction, self.constraints = [], [], []

    def _add(self, shapes, construction):
        start = len(self.geometry)
        self.geometry.extend(shapes)
        self.construction.extend([construction] * len(shapes))
        return start, len(self.geometry)

    def polyline(self, points, closed, construction):
        """Line segments through ``points`` (k, 2), consecutive ones coincident; (start, stop)."""
        import Part
        import Sketcher

        corners = [_vector(p) for p in points]
        ends = list(zip(corners, corners[1:] + corners[:1])) if closed else list(zip(corners, corners[1:]))
        start, stop = self._add([Part.LineSegment(a, b) for a, b in ends], construction)
        joints = range(start, stop) if closed else range(start, stop - 1)
        self.constraints += [Sketcher.Constraint("Coincident", i, 2, start + (i + 1 - start) % (stop - start), 1)
                             for i in joints]
        return start, stop

    def point(self, point):
        import Part

        return self._add([Part.Point(_vector(point))], True)[0]

    def pin(self, geometry, position, net_start, net_vertex):
        """Coincide a vertex (``position``: 1 start, 2 end) with net vertex ``net_vertex``."""
        import Sketcher

        self.constraints.append(Sketcher.Constraint("Coincident", geometry, position, net_start + net_vertex, 1))

    def add_to(self, sketch):
        """Normal geometry first, then construction, then the constraints: one call each
        (adding one by one re-solves the sketch every time)."""
        split = self.construction.index(True) if True in self.construction else len(self.geometry)
        if any(self.construction[:split]) or not all(self.construction[split:]):
            raise AssertionError("normal geometry must come before construction geometry")
        sketch.addGeometry(self.geometry[:split], False)
        sketch.addGeometry(self.geometry[split:], True)
        sketch.addConstraint(self.constraints)


def _vertex_at(points, point):
    """Index of the vertex of ``points`` (k, 2) at ``point`` (within ``MERGE_TOLERANCE``), or None."""
    distance = np.linalg.norm(points - np.asarray(point, dtype=np.float64), axis=1)
    at = int(np.argmin(distance))
    return at if distance[at] <= MERGE_TOLERANCE else None


def _cut_is_net(net, cut):
    return cut.shape == net.shape and np.allclose(cut, net, rtol=0.0, atol=MERGE_TOLERANCE)


def _cut_storage(where, piece, net, cut):
    """How the sketch draws the cut line: ``CUT_WIRE``, ``CUT_IS_NET`` or ``CUT_CONSTRUCTION``."""
    from scipy.spatial import cKDTree

    if _cut_is_net(net, cut):
        return CUT_IS_NET
    distance, _ = cKDTree(net).query(cut)
    closest = int(np.argmin(distance))
    if distance[closest] > TOUCH_TOLERANCE:
        return CUT_WIRE
    if piece.fold:
        return CUT_CONSTRUCTION
    x, y = cut[closest]
    raise GeometryError(where, f"the cut line touches the net line at ({x:.3f}, {y:.3f}) mm and the piece "
                        "has no fold: the sketch could not keep them as two closed wires")


def _construction_cut(builder, piece, net, net_start, cut):
    """The cut line as a closed construction polyline pinned to the net; its layout entries.

    The polygon is turned to start at the fold's first corner, so the segments along the
    fold are the first ones, up to the vertex at the fold's last corner.
    """
    fold = piece.stretches.get(piece.fold)
    first = last = None
    if fold is not None and len(fold) > 1:
        first, last = _vertex_at(cut, fold[0]), _vertex_at(cut, fold[-1])
    if first is not None:
        cut = np.roll(cut, -first, axis=0)
        last = None if last is None else (last - first) % len(cut)
    else:
        last = None
    start, stop = builder.polyline(cut, closed=True, construction=True)
    for i, point in enumerate(cut):
        vertex = _vertex_at(net, point)
        if vertex is not None:
            builder.pin(start + i, 1, net_start, vertex)
    fold_range = [start, start + last] if last else None
    return [start, stop], fold_range


def label_lines(piece, scheme="", body=""):
    """The text of a piece's label: its label lines (or name, scheme, body) and how to cut it."""
    lines = [str(line) for line in piece.label if line] or \
        [piece.name] + ([f"scheme {scheme}"] if scheme else []) + ([str(body)] if body else [])
    lines.append(f"cut {int(piece.cut_count)}" + (f" on the fold {piece.fold}" if piece.fold else ""))
    return lines


def _add_properties(sketch, piece, scheme, body, source, layout):
    add = property_adder(sketch)
    group = "Pattern piece"
    add("App::PropertyString", "PieceName", group, "Piece name in the cutting scheme", piece.name)
    add("App::PropertyString", "Scheme", group, "Cutting scheme the piece comes from", str(scheme))
    add("App::PropertyString", "Body", group, "Scan (body) the pattern was made for", str(body))
    add("App::PropertyInteger", "CutCount", group, "How many to cut (1 on the fold, 2 for a pair)",
        int(piece.cut_count))
    add("App::PropertyString", "Fold", group, "Net-line stretch laid on the fold, if any", piece.fold or "")
    add("App::PropertyLength", "SeamAllowance", group, "Cut line = net line offset outwards by this (where "
        "SeamAllowances does not name the stretch)", float(piece.seam_allowance))
    add("App::PropertyStringList", "SeamAllowances", group, "Each stretch's own seam allowance, 'stretch=mm' "
        "(by its seam class; none on the fold)", [f"{k}={v:g}" for k, v in sorted(piece.allowances.items())])
    add("App::PropertyStringList", "LabelText", group, "The piece's label lines", [str(t) for t in piece.label])
    add("App::PropertyIntegerList", "NetRange", group,
        "Geometry indices [start, stop) of the net (sew) line segments", list(layout["net"]))
    add("App::PropertyIntegerList", "CutRange", group,
        "Geometry indices [start, stop) of the cut line segments (the net's when there is no allowance)",
        list(layout["cut"]))
    add("App::PropertyString", "CutStorage", group,
        "How the cut line is stored: 'wire' = CutRange is its own closed wire of the Shape; 'net' = no "
        "seam allowance, the cut is the net's wire; 'construction' = cut on the fold, it shares the net's "
        "fold corners, so (as Sketcher would chain it into the net's wire) CutRange is a closed "
        "construction polyline pinned to the net, its segments along the fold at GeometryJson's cut_fold, "
        "and the Shape holds the net wire alone", layout["cut_storage"])
    add("App::PropertyString", "GeometryJson", group,
        "Where every part lies: name -> geometry index [start, stop) or index (JSON)", json.dumps(layout))
    for name in ("PieceName", "NetRange", "CutRange", "CutStorage", "GeometryJson"):
        sketch.setEditorMode(name, 1)
    if source is not None:
        add("App::PropertyLink", "Source", group, "Object the piece was made from", source)


def _label_object(doc, sketch, piece, lines):
    """An ``App::Annotation`` with the label lines where the DXF writer puts the piece text
    (carried with the sketch's Placement: an annotation has none of its own)."""
    from MTMWorkbench.pattern.dxf import label_anchor

    text = doc.addObject("App::Annotation", f"{sketch.Name}_label")
    text.LabelText = lines
    text.Position = sketch.Placement.multVec(_vector(label_anchor(piece)))
    text.Label = f"{sketch.Label} label"
    return text


def make_pattern_sketch(doc, piece, name=None, source=None, scheme="", body="", stretches=False,
                        annotate=True, placement=None):
    """Add a sketch drawing ``piece`` where it lies (XY plane, mm); solved and recomputed.

    Parameters
    ----------
    doc : FreeCAD document
    piece : PatternPiece
        ``net`` and ``cut`` closed polygons (n, 2) and (m, 2), mm, laid out.
    name : str, optional
        Object name; ``"Pattern_<piece name>"`` by default (FreeCAD makes it unique).
    source : document object, optional
        What the piece was made from (a Flat piece); linked in ``Source``.
    scheme, body : str
        Cutting scheme and scan names, in ``Scheme``, ``Body`` and the label.
    stretches : bool
        Also draw the net-line stretches as construction polylines (they repeat the net).
    annotate : bool
        Add an ``App::Annotation`` with the label lines inside the piece (where the DXF
        writer puts the piece text); it is linked in the sketch's ``LabelObject``.
    placement : FreeCAD.Placement, optional
        Where the sketch's XY plane lies in the document (the geometry stays in the
        pattern's own coordinates, as in the DXF); the identity by default.

    Returns
    -------
    Sketcher::SketchObject
        Its Shape holds the net and cut lines as closed wires (one wire when there is no
        seam allowance). A cut line touching the net line (a piece on the fold) is
        construction geometry and the Shape is the net wire alone (``CutStorage`` is
        ``"construction"``; see the module's notes).

    Raises
    ------
    GeometryError
        A net or cut line with fewer than 3 distinct points, a cut line touching the net
        line of a piece with no fold (Sketcher would chain them into one wire), a notch
        without direction, an internal line without points. Nothing is added to ``doc``
        then.
    """
    from MTMWorkbench.pattern.dxf import notch_segment
    from MTMWorkbench.pattern.notches import drawn_notches

    where = f"pattern sketch {piece.name}"
    net = _distinct(piece.net, closed=True)
    cut = _distinct(piece.cut, closed=True)
    for line, points in (("net", net), ("cut", cut)):
        if len(points) < 3:
            raise GeometryError(where, f"the {line} line has {len(points)} distinct points, fewer than 3")
    storage = _cut_storage(where, piece, net, cut)
    for notch in piece.notches:
        if not np.linalg.norm(notch.direction) > 0:
            raise GeometryError(where, f"notch {notch.name!r} has no direction")
    for line, points in piece.internal_lines.items():
        if not len(_distinct(points, closed=False)):
            raise GeometryError(where, f"internal line {line!r} has no points")

    builder = _SketchBuilder()
    layout = {"net": builder.polyline(net, closed=True, construction=False), "cut_storage": storage}
    if storage == CUT_WIRE:
        layout["cut"] = builder.polyline(cut, closed=True, construction=False)
    elif storage == CUT_IS_NET:
        layout["cut"] = layout["net"]
    else:
        layout["cut"], layout["cut_fold"] = _construction_cut(builder, piece, net, layout["net"][0], cut)
    notch_start = len(builder.geometry)
    notches = drawn_notches(piece)
    for notch in notches:
        builder.polyline(notch_segment(piece, notch), closed=False, construction=True)
    layout["notches"] = [[notch.name, notch_start + i] for i, notch in enumerate(notches)]
    layout["internal_lines"] = {}
    for line, points in piece.internal_lines.items():
        layout["internal_lines"][line] = _internal_line(builder, net, layout["net"][0], points)
    if stretches:
        layout["stretches"] = {}
        for key, points in piece.stretches.items():
            points = _distinct(points, closed=False)
            if len(points) > 1:
                layout["stretches"][key] = builder.polyline(points, closed=False, construction=True)
    grain = _distinct(piece.grain, closed=False)
    layout["grain"] = builder.polyline(grain, closed=False, construction=True)[0] if len(grain) == 2 else None
    layout["landmarks"] = {}
    for mark, point in piece.landmarks.items():
        index = builder.point(point)
        vertex = _vertex_at(net, point)
        if vertex is not None:
            builder.pin(index, 1, layout["net"][0], vertex)
        layout["landmarks"][mark] = index

    sketch = doc.addObject("Sketcher::SketchObject", name or f"Pattern_{piece.name}")
    if placement is not None:
        sketch.Placement = placement
    builder.add_to(sketch)
    lines = label_lines(piece, scheme, body)
    sketch.Label = " ".join(str(part) for part in (piece.name, scheme, body) if part)
    sketch.Label2 = " | ".join(lines)
    _add_properties(sketch, piece, scheme, body, source, layout)
    if annotate:
        label = _label_object(doc, sketch, piece, lines)
        add = property_adder(sketch)
        add("App::PropertyLink", "LabelObject", "Pattern piece", "Text with the piece's label", label)
    doc.recompute([sketch])  # this sketch only (sketch.recompute() leaves it Touched)
    return sketch


def _internal_line(builder, net, net_start, points):
    """Construction polyline of one internal line, its ends pinned to net vertices they lie on."""
    points = _distinct(points, closed=False)
    if len(points) == 1:
        return [builder.point(points[0]), len(builder.geometry)]
    closed = len(points) > 2 and np.linalg.norm(points[-1] - points[0]) <= MERGE_TOLERANCE
    start, stop = builder.polyline(points[:-1] if closed else points, closed=closed, construction=True)
    if not closed:
        for geometry, position, point in ((start, 1, points[0]), (stop - 1, 2, points[-1])):
            vertex = _vertex_at(net, point)
            if vertex is not None:
                builder.pin(geometry, position, net_start, vertex)
    return [start, stop]


def make_pattern_sketches(doc, pattern, group_name="Pattern", sources=None, **options):
    """One sketch per piece of ``pattern`` in a new ``App::DocumentObjectGroup``.

    Parameters
    ----------
    doc : FreeCAD document
    pattern : Pattern
        Laid-out pieces; its ``scheme`` and ``body`` go into every sketch.
    group_name : str
        Name and Label of the group.
    sources : dict str -> document object, or sequence, optional
        Source object of each piece, by piece name or in the pieces' order.
    **options
        ``stretches``, ``annotate``, ``placement`` (the same for every sketch), as in
        :func:`make_pattern_sketch`.

    Returns
    -------
    App::DocumentObjectGroup
        Holds the sketches in the pieces' order, each followed by its label text if any.
    """
    if sources is None:
        sources = {}
    elif not isinstance(sources, dict):
        sources = list(sources)
        if len(sources) != len(pattern.pieces):
            raise ValueError(f"{len(sources)} sources for {len(pattern.pieces)} pieces")
        sources = {piece.name: obj for piece, obj in zip(pattern.pieces, sources)}
    group = doc.addObject("App::DocumentObjectGroup", group_name)
    group.Label = group_name
    group.Label2 = " ".join(part for part in (pattern.body, f"scheme {pattern.scheme}" if pattern.scheme else "")
                            if part)
    for piece in pattern.pieces:
        sketch = make_pattern_sketch(doc, piece, source=sources.get(piece.name), scheme=pattern.scheme,
                                     body=pattern.body, **options)
        group.addObject(sketch)
        if getattr(sketch, "LabelObject", None) is not None:
            group.addObject(sketch.LabelObject)
    return group


def outline_wires(sketch):
    """The net and cut wires of a pattern sketch, found in its Shape by their vertices.

    A construction cut line (``CutStorage`` ``"construction"``, a piece on the fold) is not
    in the Shape: its wire is built from the ``CutRange`` segments, placed like the Shape.

    Returns
    -------
    net, cut : Part.Wire
        Closed. ``cut`` is ``net`` when the piece has no seam allowance.

    Raises
    ------
    GeometryError
        No closed wire of the Shape runs through the net (or cut) line's points, or the
        construction cut segments do not close.
    """
    def corners(start, stop):
        return np.array([[g.StartPoint.x, g.StartPoint.y] for g in sketch.Geometry[start:stop]])

    wires = [w for w in sketch.Shape.Wires if w.isClosed()]
    lines = [("net", sketch.NetRange), ("cut", sketch.CutRange)]
    construction_cut = getattr(sketch, "CutStorage", CUT_WIRE) == CUT_CONSTRUCTION
    if construction_cut:
        lines.pop()
    found = []
    for line, (start, stop) in lines:
        expected = corners(start, stop)
        for wire in wires:
            points = np.array([[v.X, v.Y] for v in wire.Vertexes])
            if len(points) == len(expected) and _same_points(points, expected):
                found.append(wire)
                break
        else:
            raise GeometryError(sketch.Label, f"no closed wire of the sketch runs along its {line} line")
    if construction_cut:
        found.append(_construction_wire(sketch, *sketch.CutRange))
    return tuple(found)


def _construction_wire(sketch, start, stop):
    """The closed wire of the sketch's segments ``[start, stop)``, placed like its Shape."""
    import Part

    wire = Part.Wire([segment.toShape() for segment in sketch.Geometry[start:stop]])
    if not wire.isClosed():
        raise GeometryError(sketch.Label, "the construction cut line of the sketch does not close")
    wire.Placement = sketch.Placement
    return wire


def _same_points(a, b):
    from scipy.spatial import cKDTree

    distance, _ = cKDTree(b).query(a)
    return bool(distance.max() <= MERGE_TOLERANCE)
