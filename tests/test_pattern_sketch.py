"""Pattern pieces as sketches and the report as a spreadsheet: exact outlines, solvable
constraints, construction parts where they belong, formulas that recompute, save and reopen."""

import json
import os
import subprocess
import textwrap

import numpy as np
import pytest

from conftest import ROOT, freecad_available

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

SEAM = 10.0
#: The L-shape is drawn this far right of the rectangle (laid out side by side).
L_OFFSET = np.array([400.0, 50.0])


@pytest.fixture
def doc():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    document = FreeCAD.newDocument("PatternSketchTest")
    yield document
    FreeCAD.closeDocument(document.Name)


def shoelace(points):
    x, y = np.asarray(points, dtype=float).T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def densified(corners, step):
    """The closed polygon through ``corners`` with extra points every ``step`` mm on each side."""
    points = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        points += [a + (b - a) * t for t in np.arange(count) / count]
    return np.array(points)


def rectangle_piece():
    """200 x 300 mm, net corners plus the side midpoints (waist ends), a mitred 10 mm allowance."""
    from MTMWorkbench.pattern.types import Notch, PatternPiece

    net = np.array([[0, 0], [200, 0], [200, 150], [200, 300], [0, 300], [0, 150]], dtype=float)
    cut = np.array([[-SEAM, -SEAM], [200 + SEAM, -SEAM], [200 + SEAM, 300 + SEAM], [-SEAM, 300 + SEAM]])
    return PatternPiece(
        name="front", net=net, cut=cut, seam_allowance=SEAM,
        stretches={"A-B": net[:2], "B-C": net[1:4]},
        internal_lines={"waist": np.array([[0, 150], [100, 150], [200, 150.0]]),
                        "dart": np.array([[60, 40], [100, 40], [80, 120], [60, 40.0]])},  # closed
        landmarks={"SNP": np.array([0, 300.0]), "BP": np.array([100, 200.0])},
        grain=np.array([[100, 50], [100, 250.0]]),
        notches=[Notch(np.array([0, 0.0]), np.array([-1, -1]) / np.sqrt(2), "A"),
                 Notch(np.array([200, 150.0]), np.array([1, 0.0]), "waist")],
        fold=None, cut_count=2, label=["front", "scheme T", "body t01"])


L_CORNERS = np.array([[0, 0], [300, 0], [300, 100], [100, 100], [100, 250], [0, 250]], dtype=float)
L_CUT_CORNERS = np.array([[-SEAM, -SEAM], [300 + SEAM, -SEAM], [300 + SEAM, 100 + SEAM],
                          [100 + SEAM, 100 + SEAM], [100 + SEAM, 250 + SEAM], [-SEAM, 250 + SEAM]])
L_AREA, L_CUT_AREA = 300 * 100 + 100 * 150, 320 * 120 + 120 * 150


def l_piece():
    """An L (45,000 mm^2) with a point every 10 mm (110 points), laid out at ``L_OFFSET``."""
    from MTMWorkbench.pattern.types import Notch, PatternPiece

    net = densified(L_CORNERS, 10.0) + L_OFFSET
    cut = densified(L_CUT_CORNERS, 7.0) + L_OFFSET
    return PatternPiece(
        name="back-side", net=net, cut=cut, seam_allowance=SEAM,
        internal_lines={"bust": np.array([[20, 50], [50, 60], [80, 70], [110, 60], [150, 50.0]]) + L_OFFSET},
        landmarks={name: c + L_OFFSET for name, c in zip("PQRSTU", L_CORNERS)},
        grain=np.array([[50, 30], [50, 220.0]]) + L_OFFSET,
        notches=[Notch(np.array([100, 175.0]) + L_OFFSET, np.array([1, 0.0]), "inner")],
        fold="P-U", cut_count=1, label=[])


def construction_count(sketch):
    return sum(sketch.getConstruction(i) for i in range(sketch.GeometryCount))


def closed_wire_areas(sketch):
    import Part

    return sorted(Part.Face(w).Area for w in sketch.Shape.Wires if w.isClosed())


def test_rectangle_sketch_solves_with_exact_net_and_cut(doc):
    import Part
    from shapely.geometry import Point, Polygon

    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires

    piece = rectangle_piece()
    source = doc.addObject("Part::Box", "FlatFront")
    sketch = make_pattern_sketch(doc, piece, source=source, scheme="T", body="t01")
    assert sketch.TypeId == "Sketcher::SketchObject"
    assert sketch.State == ["Up-to-date"] and sketch.solve() == 0  # -2 redundant, -3 conflicting
    # Net (6 sides) and cut (4) are closed chains; the waist has one joint and both ends on
    # net vertices, the closed dart three joints; SNP sits on a net vertex, BP does not.
    assert sketch.ConstraintCount == 6 + 4 + (1 + 2) + 3 + 1
    shape = sketch.Shape
    assert len(shape.Wires) == 2 and all(w.isClosed() for w in shape.Wires)
    assert len(shape.Edges) == 10 and not shape.Vertexes[0].isNull()
    net, cut = outline_wires(sketch)
    assert Part.Face(net).Area == pytest.approx(shoelace(piece.net), rel=1e-9) == 60000.0
    assert Part.Face(cut).Area == pytest.approx(shoelace(piece.cut), rel=1e-9) == 70400.0
    box = net.BoundBox
    assert (box.XMin, box.YMin, box.XMax, box.YMax, box.ZMax) == (0.0, 0.0, 200.0, 300.0, 0.0)

    # Construction: 4 internal-line segments, the grain, 2 landmarks and 2 notches.
    assert construction_count(sketch) == 2 + 3 + 1 + 2 + 2
    assert sketch.GeometryCount == 10 + 10
    layout = json.loads(sketch.GeometryJson)
    assert list(sketch.NetRange) == layout["net"] == [0, 6] and list(sketch.CutRange) == layout["cut"] == [6, 10]
    grain = sketch.Geometry[layout["grain"]]
    assert sketch.getConstruction(layout["grain"])
    assert (tuple(grain.StartPoint), tuple(grain.EndPoint)) == ((100, 50, 0), (100, 250, 0))
    bust_point = sketch.Geometry[layout["landmarks"]["BP"]]
    assert isinstance(bust_point, Part.Point) and (bust_point.X, bust_point.Y) == (100.0, 200.0)
    # Notches run from the cut line 5 mm inwards, towards their net point.
    (corner_name, corner), (waist_name, waist) = layout["notches"]
    assert (corner_name, waist_name) == ("A", "waist")
    start, end = sketch.Geometry[waist].StartPoint, sketch.Geometry[waist].EndPoint
    assert (start.x, start.y, end.x, end.y) == pytest.approx((210.0, 150.0, 205.0, 150.0))
    start = sketch.Geometry[corner].StartPoint
    assert (start.x, start.y) == pytest.approx((-SEAM, -SEAM))
    assert sketch.Geometry[corner].length() == pytest.approx(5.0)
    assert all(sketch.getConstruction(i) for i in (corner, waist))

    assert (sketch.PieceName, sketch.Scheme, sketch.Body, sketch.CutCount, sketch.Fold) == ("front", "T", "t01", 2, "")
    assert sketch.SeamAllowance.Value == SEAM and str(sketch.SeamAllowance).endswith("mm")
    assert sketch.Source is source and sketch in source.InList
    assert sketch.Label == "front T t01"
    assert sketch.Label2 == "front | scheme T | body t01 | cut 2"
    label = sketch.LabelObject
    assert label.TypeId == "App::Annotation" and list(label.LabelText) == ["front", "scheme T", "body t01", "cut 2"]
    assert Polygon(piece.net).contains(Point(label.Position.x, label.Position.y)) and label.Position.z == 0


def test_dragging_a_net_vertex_keeps_the_net_closed_and_moves_what_is_pinned(doc):
    import FreeCAD
    import Part

    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires

    sketch = make_pattern_sketch(doc, rectangle_piece(), annotate=False)
    layout = json.loads(sketch.GeometryJson)
    # Net vertex 4 is (0, 300), the start of side 4: SNP is pinned to it.
    sketch.movePoint(4, 1, FreeCAD.Vector(-20.0, 320.0, 0.0))  # returns None
    doc.recompute()
    snp = sketch.Geometry[layout["landmarks"]["SNP"]]
    assert (snp.X, snp.Y) == pytest.approx((-20.0, 320.0))
    moved = np.array([[0, 0], [200, 0], [200, 150], [200, 300], [-20, 320], [0, 150]], dtype=float)
    net, _ = outline_wires(sketch)
    assert net.isClosed() and Part.Face(net).Area == pytest.approx(shoelace(moved), rel=1e-6)


def test_l_shape_with_many_points_and_no_source(doc):
    import Part

    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires

    piece = l_piece()
    assert len(piece.net) == 110
    sketch = make_pattern_sketch(doc, piece, name="Back", scheme="T", body="t01")
    assert sketch.Name == "Back" and sketch.solve() == 0
    assert "Source" not in sketch.PropertiesList
    net, cut = outline_wires(sketch)
    assert Part.Face(net).Area == pytest.approx(L_AREA, rel=1e-9)
    assert Part.Face(cut).Area == pytest.approx(L_CUT_AREA, rel=1e-9)
    assert len(net.Edges) == 110 and len(cut.Edges) == len(piece.cut)
    assert net.BoundBox.XMin == pytest.approx(L_OFFSET[0]) and net.BoundBox.YMax == pytest.approx(L_OFFSET[1] + 250)
    # 4 bust segments + grain + 6 corners + 1 notch; the 6 corners are pinned to the net.
    assert construction_count(sketch) == 4 + 1 + 6 + 1
    assert sketch.ConstraintCount == 110 + len(piece.cut) + 3 + 6
    assert (sketch.CutCount, sketch.Fold) == (1, "P-U")
    # No label lines: the label is made from the names.
    assert sketch.Label2 == "back-side | scheme T | t01 | cut 1 on the fold P-U"


def test_a_500_point_piece_solves_and_its_areas_match(doc):
    import Part
    from shapely.geometry import JOIN_STYLE, Point, Polygon

    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires
    from MTMWorkbench.pattern.types import PatternPiece

    net_polygon = Point(250.0, 400.0).buffer(200.0, resolution=125)  # 500 points
    cut_polygon = net_polygon.buffer(SEAM, join_style=JOIN_STYLE.mitre)
    net, cut = (np.asarray(p.exterior.coords)[:-1] for p in (net_polygon, cut_polygon))
    assert len(net) == 500
    piece = PatternPiece("round", net, cut, SEAM, stretches={"X-Y": net[:100]},
                         grain=np.array([[250, 300], [250, 500.0]]))
    sketch = make_pattern_sketch(doc, piece, stretches=True)
    assert sketch.solve() == 0 and "Invalid" not in sketch.State
    wire_net, wire_cut = outline_wires(sketch)
    assert Part.Face(wire_net).Area == pytest.approx(Polygon(net).area, rel=1e-6)
    assert Part.Face(wire_cut).Area == pytest.approx(Polygon(cut).area, rel=1e-6)
    assert len(sketch.Shape.Wires) == 2
    assert json.loads(sketch.GeometryJson)["stretches"] == {"X-Y": [500 + len(cut), 500 + len(cut) + 99]}
    assert construction_count(sketch) == 99 + 1 and sketch.ConstraintCount == 500 + len(cut) + 98


def test_no_allowance_gives_one_wire_and_a_touching_cut_is_refused(doc):
    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires
    from MTMWorkbench.errors import GeometryError
    from MTMWorkbench.pattern.types import Notch, PatternPiece

    corners = np.array([[0, 0], [100, 0], [100, 50], [0, 50.0]])
    one_point = {"button": np.array([[50, 25.0], [50, 25.0]])}  # a line of one point is a point
    flat = make_pattern_sketch(doc, PatternPiece("yoke", corners, corners.copy(), 0.0, internal_lines=one_point),
                               annotate=False)
    assert flat.solve() == 0 and len(flat.Shape.Wires) == 1
    button = json.loads(flat.GeometryJson)["internal_lines"]["button"]
    assert button == [4, 5] and (flat.Geometry[4].X, flat.Geometry[4].Y) == (50.0, 25.0)
    assert flat.getConstruction(4) and construction_count(flat) == 1
    assert list(flat.CutRange) == list(flat.NetRange) == [0, 4] and flat.SeamAllowance.Value == 0.0
    net, cut = outline_wires(flat)
    assert net.isSame(cut)
    # Zero allowance along one side (a fold): the cut shares the net's corners there.
    touching = np.array([[0, -10], [110, -10], [110, 60], [100, 50], [0, 50.0]])
    count = len(doc.Objects)
    with pytest.raises(GeometryError, match=r"cut line touches the net line at \(100\.000, 50\.000\)"):
        make_pattern_sketch(doc, PatternPiece("yoke", corners, touching, 10.0))
    duplicated = np.array([[0, 0], [0, 0], [50, 0], [50, 0], [50, 50], [0, 0]], dtype=float)
    with pytest.raises(GeometryError, match="net line has 2 distinct points"):
        make_pattern_sketch(doc, PatternPiece("sliver", duplicated[[0, 1, 2, 3, 5]], corners, 0.0))
    no_direction = [Notch(corners[0], np.zeros(2), "X")]
    with pytest.raises(GeometryError, match="notch 'X' has no direction"):
        make_pattern_sketch(doc, PatternPiece("yoke", corners, corners, 0.0, notches=no_direction))
    with pytest.raises(GeometryError, match="internal line 'hem' has no points"):
        make_pattern_sketch(doc, PatternPiece("yoke", corners, corners, 0.0, internal_lines={"hem": np.zeros((0, 2))}))
    assert len(doc.Objects) == count
    # Repeated points are merged rather than drawn as zero-length sides.
    merged = make_pattern_sketch(doc, PatternPiece("tri", duplicated, duplicated, 0.0), annotate=False)
    assert list(merged.NetRange) == [0, 3] and closed_wire_areas(merged) == pytest.approx([1250.0])


def test_pattern_group_holds_one_sketch_per_piece_with_sources(doc):
    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketches
    from MTMWorkbench.pattern.types import Pattern

    pattern = Pattern([rectangle_piece(), l_piece()], scheme="T", body="t01")
    sources = {"back-side": doc.addObject("Part::Box", "FlatBack")}
    group = make_pattern_sketches(doc, pattern, group_name="PatternT", sources=sources)
    assert group.TypeId == "App::DocumentObjectGroup" and group.Name == "PatternT"
    sketches = [o for o in group.Group if o.TypeId == "Sketcher::SketchObject"]
    labels = [o for o in group.Group if o.TypeId == "App::Annotation"]
    assert [s.PieceName for s in sketches] == ["front", "back-side"]
    assert [s.LabelObject for s in sketches] == labels
    assert "Source" not in sketches[0].PropertiesList and sketches[1].Source is sources["back-side"]
    assert all(s.Scheme == "T" and s.Body == "t01" for s in sketches)
    assert closed_wire_areas(sketches[0]) == pytest.approx([60000.0, 70400.0], rel=1e-9)
    assert closed_wire_areas(sketches[1]) == pytest.approx([L_AREA, L_CUT_AREA], rel=1e-9)
    doc.recompute()
    assert all(o.State == ["Up-to-date"] for o in group.Group)
    with pytest.raises(ValueError, match="1 sources for 2 pieces"):
        make_pattern_sketches(doc, pattern, sources=[None])


#: The fold piece lies here (laid out), its left side on the fold.
FOLD_OFFSET = np.array([-300.0, 120.0])


def fold_piece(seam_allowance=SEAM):
    """200 x 300 mm grid piece from :func:`pattern_piece`, its left side (A-D) on the fold.

    The fold stretch is an S, x = 0.6 sin(2 pi y / 300) mm: the lower half bulges into the
    piece (the cut runs along the chord x = 0), the upper half out of it (the cut runs along
    the net there, sharing its vertices). Notches at the fold's corners.
    """
    from MTMWorkbench.pattern.piece import pattern_piece
    from tests.meshes import grid_triangles

    rows, cols = 16, 11
    u, v = np.meshgrid(np.linspace(0, 200, cols), np.linspace(0, 300, rows))
    uv = np.stack([u.ravel(), v.ravel()], axis=1)
    uv[:, 0] += (1 - uv[:, 0] / 200) * 0.6 * np.sin(2 * np.pi * uv[:, 1] / 300)
    paths = {"A-B": np.arange(cols), "B-C": np.arange(rows) * cols + cols - 1,
             "C-D": (rows - 1) * cols + np.arange(cols), "A-D": np.arange(rows) * cols}
    return pattern_piece("centre-front", uv + FOLD_OFFSET, grid_triangles(rows, cols), paths, ["A", "B", "C", "D"],
                         fold="A-D", cut_count=1, seam_allowance=seam_allowance, notch_points=["A", "D"],
                         label=["front", "on the fold"])


def pinned_cut_vertices(piece):
    from scipy.spatial import cKDTree

    distance, _ = cKDTree(piece.net).query(piece.cut)
    return int(np.sum(distance <= 1e-6))


def test_fold_piece_keeps_the_net_wire_and_draws_the_cut_as_construction(doc):
    import Part
    from shapely.geometry import Polygon

    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires

    piece = fold_piece()
    net_area, cut_area = shoelace(piece.net), shoelace(piece.cut)
    assert cut_area > net_area > 0
    sketch = make_pattern_sketch(doc, piece, scheme="A", body="t01")
    assert sketch.State == ["Up-to-date"] and sketch.solve() == 0
    # The Shape is the net alone: one closed wire, every net side, the exact area.
    assert len(sketch.Shape.Wires) == 1 and sketch.Shape.Wires[0].isClosed()
    assert len(sketch.Shape.Edges) == len(piece.net)
    assert Part.Face(sketch.Shape.Wires[0]).Area == pytest.approx(net_area, rel=1e-12)
    layout = json.loads(sketch.GeometryJson)
    assert sketch.CutStorage == layout["cut_storage"] == "construction"
    n, m = len(piece.net), len(piece.cut)
    assert list(sketch.NetRange) == [0, n] and list(sketch.CutRange) == layout["cut"] == [n, n + m]
    assert all(sketch.getConstruction(i) for i in range(n, n + m))
    assert not any(sketch.getConstruction(i) for i in range(n))
    # Cut vertices on net vertices (the fold's corners, the upper half of the fold) are
    # pinned; the lower half runs along the chord, off the net.
    pins = pinned_cut_vertices(piece)
    fold = piece.stretches["A-D"]
    assert len(fold) + 1 > pins > len(fold) // 2
    assert sketch.ConstraintCount == n + m + pins + 4  # + the 4 corner landmarks
    net, cut = outline_wires(sketch)
    assert Part.Face(net).Area == pytest.approx(net_area, rel=1e-12)
    assert cut.isClosed() and Part.Face(cut).Area == pytest.approx(cut_area, rel=1e-12)
    assert Polygon([(v.X, v.Y) for v in cut.Vertexes]).equals_exact(Polygon(piece.cut), 1e-9)
    # The segments along the fold run from its first corner (D) to its last (A).
    start, stop = layout["cut_fold"]
    assert start == n
    along = sketch.Geometry[start:stop]
    assert tuple(along[0].StartPoint)[:2] == tuple(fold[0]) and tuple(along[-1].EndPoint)[:2] == tuple(fold[-1])
    x = np.array([g.EndPoint.x for g in along]) - FOLD_OFFSET[0]
    assert x.min() >= -0.6 - 1e-9 and x.max() <= 1e-9  # on the chord or on the outward bulge
    assert sketch.Label2 == "front | on the fold | cut 1 on the fold A-D"


def test_dragging_a_fold_corner_moves_the_cut_with_it(doc):
    import FreeCAD
    import Part

    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires

    piece = fold_piece()
    sketch = make_pattern_sketch(doc, piece, annotate=False)
    corner = int(np.argmin(np.linalg.norm(piece.net - piece.stretches["A-D"][0], axis=1)))  # D
    target = piece.net[corner] + (-15.0, 25.0)
    sketch.movePoint(corner, 1, FreeCAD.Vector(*target, 0.0))
    doc.recompute()
    cut_start = sketch.Geometry[sketch.CutRange[0]].StartPoint
    assert (cut_start.x, cut_start.y) == pytest.approx(tuple(target))
    assert len(sketch.Shape.Wires) == 1 and sketch.Shape.Wires[0].isClosed()
    moved = piece.net.copy()
    moved[corner] = target
    net, cut = outline_wires(sketch)
    assert Part.Face(net).Area == pytest.approx(shoelace(moved), rel=1e-6)
    assert cut.isClosed() and Part.Face(cut).Area > Part.Face(net).Area


def test_fold_piece_with_no_allowance_and_touching_cut_without_fold(doc):
    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketch, outline_wires
    from MTMWorkbench.errors import GeometryError

    flat = make_pattern_sketch(doc, fold_piece(seam_allowance=0.0), annotate=False)
    assert flat.CutStorage == "net" and list(flat.CutRange) == list(flat.NetRange)
    assert len(flat.Shape.Wires) == 1 and flat.solve() == 0
    net, cut = outline_wires(flat)
    assert net.isSame(cut)
    unfolded = fold_piece()
    unfolded.fold = None
    with pytest.raises(GeometryError, match="touches the net line .* has no fold"):
        make_pattern_sketch(doc, unfolded)


def report():
    return {
        "scan": "t01", "scheme": "T",
        "pieces": [{"name": "front", "area_surface_mm2": 100.0, "area_mesh_mm2": 99.9, "area_pattern_mm2": 99.5,
                    "triangles": 1200, "strain_rms_pct": 0.3, "strain_max_pct": 1.25},
                   {"name": "back-side", "area_surface_mm2": 300.0, "area_mesh_mm2": 297.0,
                    "area_pattern_mm2": 301.5, "triangles": np.int64(800), "strain_rms_pct": 0.25,
                    "strain_max_pct": np.float64(2.5)}],
        "curves": [{"name": "FNP-FWP", "piece": "front", "length_3d_mm": 400.0, "length_2d_mm": 402.0},
                   {"name": "1", "piece": "back-side", "length_3d_mm": 250.0, "length_2d_mm": 249.0}],
        "seams": [{"name": "side", "a": "front", "b": "back-side", "length_a_mm": 300.0, "length_b_mm": 299.25}],
    }


def test_report_sheet_tables_formulas_and_totals(doc):
    from MTMWorkbench.cad.report_sheet import make_report_sheet

    sheet = make_report_sheet(doc, report())
    assert sheet.TypeId == "Spreadsheet::Sheet" and sheet.State == ["Up-to-date"]
    assert [sheet.get(c) for c in ("A1", "B1", "C1", "D1")] == ["scan", "t01", "scheme", "T"]
    assert [sheet.get(f"{c}4") for c in "ABDHI"] == ["name", "area_surface_mm2", "area_pattern_mm2",
                                                     "mesh_error_pct", "pattern_error_pct"]
    assert (sheet.get("A5"), sheet.get("B5"), sheet.get("E6"), sheet.get("G6")) == ("front", 100.0, 800, 2.5)
    assert sheet.getContents("I5") == "=(D5 - B5) / B5 * 100"
    assert sheet.get("I5") == pytest.approx(-0.5, abs=1e-12)
    assert sheet.get("H6") == pytest.approx(-1.0, abs=1e-12) and sheet.get("I6") == pytest.approx(0.5, abs=1e-12)
    assert sheet.total_area_surface == 400.0 and sheet.total_area_pattern == 401.0
    assert sheet.getCellFromAlias("total_area_pattern") == "D7" and sheet.total_triangles == 2000
    assert sheet.max_strain_pct == 2.5
    assert sheet.total_pattern_error_pct == pytest.approx(0.25, abs=1e-12)
    assert sheet.total_mesh_error_pct == pytest.approx(-0.775, abs=1e-12)
    # Curves: title in row 9, header 10, rows 11-12; seams: title 14, header 15, row 16.
    # A name "1" stays text.
    assert [sheet.get(f"{c}10") for c in "ABCDEF"] == list(("name", "piece", "length_3d_mm", "length_2d_mm",
                                                            "length_error_mm", "length_error_pct"))
    assert sheet.get("F11") == pytest.approx(0.5) and sheet.get("E12") == pytest.approx(-1.0)
    assert sheet.get("A12") == "1" and sheet.get("F12") == pytest.approx(-0.4)
    assert (sheet.get("A14"), sheet.get("C16"), sheet.get("F16")) == ("Seams", "back-side", 0.75)
    # Editing a value recomputes its error and the totals.
    sheet.set("D5", "100.5")
    doc.recompute()
    assert sheet.get("I5") == pytest.approx(0.5, abs=1e-12) and sheet.total_area_pattern == 402.0


def test_report_sheet_refuses_bad_entries_and_takes_empty_tables(doc):
    from MTMWorkbench.cad.report_sheet import make_report_sheet
    from MTMWorkbench.errors import MTMError

    bad = report()
    bad["pieces"][1]["area_mesh_mm2"] = float("nan")
    with pytest.raises(MTMError, match=r"pieces\[1\].area_mesh_mm2 is nan"):
        make_report_sheet(doc, bad)
    del bad["curves"][0]["length_2d_mm"]
    bad["pieces"] = []
    with pytest.raises(MTMError, match=r"curves\[0\] lacks length_2d_mm"):
        make_report_sheet(doc, bad)
    assert not doc.Objects
    sheet = make_report_sheet(doc, {"scan": "t01", "scheme": "T", "pieces": [], "curves": [], "seams": []},
                              name="Empty")
    assert sheet.get("A3") == "Pieces" and sheet.get("A6") == "Curves" and sheet.get("A9") == "Seams"
    assert sheet.getCellFromAlias("total_area_pattern") is None


REOPEN = textwrap.dedent(
    """
    import json, FreeCAD, Part
    doc = FreeCAD.openDocument({path!r})

    def areas(sketch):
        return sorted(Part.Face(w).Area for w in sketch.Shape.Wires if w.isClosed())

    def construction(sketch):
        return sum(sketch.getConstruction(i) for i in range(sketch.GeometryCount))

    def construction_cuts(sketch):
        start, stop = sketch.CutRange
        wire = Part.Wire([g.toShape() for g in sketch.Geometry[start:stop]])
        return [sketch.CutStorage, wire.isClosed() and Part.Face(wire).Area]

    sketches = [o for o in doc.Objects if o.TypeId == "Sketcher::SketchObject"]
    result = {{"opened": {{s.PieceName: areas(s) for s in sketches}},
               "states": {{o.Name: o.State for o in doc.Objects if o.State != ["Up-to-date"]}},
               "properties": {{s.PieceName: [s.Scheme, s.Body, s.CutCount, s.SeamAllowance.Value, s.Label,
                                             list(s.NetRange), list(s.CutRange), s.LabelObject.LabelText,
                                             s.Source.Name if "Source" in s.PropertiesList else None]
                              for s in sketches}},
               "construction": {{s.PieceName: construction(s) for s in sketches}},
               "cuts": {{s.PieceName: construction_cuts(s) for s in sketches}},
               "group": [o.Name for o in doc.getObject("Pattern").Group]}}
    for s in sketches:
        s.touch()
    sheet = doc.getObject("Report")
    result["saved_error"] = sheet.get("I5")
    sheet.set("D5", "99.75")
    doc.recompute()
    result["states_after"] = {{o.Name: o.State for o in doc.Objects if o.State != ["Up-to-date"]}}
    result["recomputed"] = {{s.PieceName: areas(s) for s in sketches}}
    result["cuts_after"] = {{s.PieceName: construction_cuts(s) for s in sketches}}
    result["solve"] = [s.solve() for s in sketches]
    result["error_after"] = sheet.get("I5")
    result["total_after"] = sheet.total_area_pattern
    with open({out!r}, "w") as f:
        json.dump(result, f)
    """
)


def test_sketches_and_sheet_reopen_and_recompute_in_a_fresh_process(doc, tmp_path):
    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketches
    from MTMWorkbench.cad.report_sheet import make_report_sheet
    from MTMWorkbench.pattern.types import Pattern

    source = doc.addObject("Part::Box", "FlatFront")
    folded = fold_piece()
    make_pattern_sketches(doc, Pattern([rectangle_piece(), l_piece(), folded], scheme="T", body="t01"),
                          sources=[source, None, None])
    make_report_sheet(doc, report())
    doc.recompute()  # the box standing in for a source
    path = str(tmp_path / "pattern.FCStd")
    doc.saveAs(path)
    script, out = tmp_path / "reopen.py", tmp_path / "reopen.json"
    script.write_text(REOPEN.format(path=path, out=str(out)))
    run = subprocess.run(["freecadcmd", str(script)], capture_output=True, text=True, timeout=300,
                         env=dict(os.environ, HOME=str(tmp_path)), cwd=str(ROOT))
    assert out.exists(), run.stdout[-3000:] + run.stderr[-3000:]
    result = json.loads(out.read_text())
    # The fold piece keeps only its net in the Shape.
    expected = {"front": [60000.0, 70400.0], "back-side": [L_AREA, L_CUT_AREA],
                "centre-front": [shoelace(folded.net)]}
    for when in ("opened", "recomputed"):
        for piece, areas in expected.items():
            assert result[when][piece] == pytest.approx(areas, rel=1e-9), (when, piece)
        cuts = result["cuts" if when == "opened" else "cuts_after"]
        assert [cuts[name][0] for name in ("front", "back-side", "centre-front")] == ["wire", "wire", "construction"]
        assert cuts["centre-front"][1] == pytest.approx(shoelace(folded.cut), rel=1e-9)
    assert result["states"] == result["states_after"] == {}
    assert result["solve"] == [0, 0, 0]
    # Fold piece: its cut, 4 landmarks, 2 notches and the grain.
    assert result["construction"] == {"front": 10, "back-side": 12, "centre-front": len(folded.cut) + 4 + 2 + 1}
    assert result["properties"]["front"] == ["T", "t01", 2, SEAM, "front T t01", [0, 6], [6, 10],
                                             ["front", "scheme T", "body t01", "cut 2"], "FlatFront"]
    assert result["properties"]["back-side"][2:4] == [1, SEAM] and result["properties"]["back-side"][-1] is None
    assert len(result["group"]) == 6
    assert result["saved_error"] == pytest.approx(-0.5, abs=1e-12)
    assert result["error_after"] == pytest.approx(-0.25, abs=1e-12) and result["total_after"] == 401.25
