"""Pattern files: the AAMA-style DXF (R12 and R2000) read back by ezdxf, FreeCAD, LibreCAD and
Inkscape's DXF input, and the 1:1 SVG.

The pieces are drawn by hand with areas and lengths known in closed form: a rectangle on
the fold, an L-shape with a mitred 10 mm allowance (laid out rotated by 30 degrees) and a
triangle with no allowance.
"""

import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from conftest import freecad_available
from MTMWorkbench.errors import GeometryError
from MTMWorkbench.pattern.dxf import AAMA_LAYERS, DXF_VERSIONS, NOTCH_DEPTH, write_dxf
from MTMWorkbench.pattern.svg import write_svg
from MTMWorkbench.pattern.types import Notch, Pattern, PatternPiece

SVG = "{http://www.w3.org/2000/svg}"


def rotation(degrees):
    a = math.radians(degrees)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def shoelace(points):
    x, y = np.asarray(points, dtype=float).T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def front_piece():
    # 200 x 100 net on the fold at x = 0; 10 mm allowance on the three other sides.
    return PatternPiece(
        name="front", seam_allowance=10.0, cut_count=1, fold="CF",
        net=np.array([(0, 0), (200, 0), (200, 100), (0, 100)], float),
        cut=np.array([(0, -10), (210, -10), (210, 110), (0, 110)], float),
        stretches={"CF": np.array([(0, 100), (0, 0)], float)},
        internal_lines={"bust": np.array([(0, 60), (120, 60), (200, 70)], float)},
        grain=np.array([(100, 20), (100, 80)], float),
        notches=[Notch(np.array([100.0, 0.0]), np.array([0.0, -1.0]), "side:BP")],
        label=["front", "scheme B", "f01"])


def back_side_piece():
    # L-shape: net 120x40 + 40x110 = 9,200 mm^2; cut (mitred) 140x60 + 60x110 = 15,000 mm^2.
    return PatternPiece(
        name="back-side", seam_allowance=10.0, cut_count=2,
        net=np.array([(0, 0), (120, 0), (120, 40), (40, 40), (40, 150), (0, 150)], float),
        cut=np.array([(-10, -10), (130, -10), (130, 50), (50, 50), (50, 160), (-10, 160)], float),
        grain=np.array([(20, 20), (20, 130)], float),
        notches=[Notch(np.array([80.0, 40.0]), np.array([0.0, 1.0]), "waist"),
                 Notch(np.array([0.0, 75.0]), np.array([-1.0, 0.0]), "CB")],
        label=["back-side"])


def sleeve_piece():
    # Right triangle 150 x 80, no allowance: cut = net, 6,000 mm^2, perimeter 400 mm.
    triangle = np.array([(0, 0), (150, 0), (0, 80)], float)
    return PatternPiece(
        name="sleeve", net=triangle, cut=triangle.copy(), seam_allowance=0.0,
        grain=np.array([(20, 10), (20, 60)], float),
        notches=[Notch(np.array([75.0, 0.0]), np.array([0.0, -1.0]), "elbow")])


#: piece name -> (cut area, net area, cut perimeter) in mm^2 and mm, worked out by hand.
EXPECTED = {
    "front": (210 * 120, 200 * 100, 2 * (210 + 120)),
    "back-side": (15_000, 9_200, 140 + 60 + 80 + 110 + 60 + 170),
    "sleeve": (6_000, 6_000, 150 + 80 + 170),
}

#: piece name -> notch lines in the piece's own frame: start on the cut line, NOTCH_DEPTH inwards.
EXPECTED_NOTCHES = {
    "front": [[(100, -10), (100, -10 + NOTCH_DEPTH)]],
    "back-side": [[(80, 50), (80, 50 - NOTCH_DEPTH)], [(-10, 75), (-10 + NOTCH_DEPTH, 75)]],
    "sleeve": [[(75, 0), (75, NOTCH_DEPTH)]],
}

#: piece name -> where the layout puts it: p -> R p + offset.
PLACEMENTS = {"front": (0, (30, 40)), "back-side": (30, (420, 20)), "sleeve": (-90, (560, 200))}


def make_pattern():
    pieces = [front_piece(), back_side_piece(), sleeve_piece()]
    placed = [p.transformed(rotation(PLACEMENTS[p.name][0]), PLACEMENTS[p.name][1]) for p in pieces]
    return Pattern(placed, scheme="B", body="f01")


def place(name, points):
    degrees, offset = PLACEMENTS[name]
    return np.asarray(points, dtype=float) @ rotation(degrees).T + offset


@pytest.fixture(scope="module")
def pattern():
    return make_pattern()


@pytest.fixture(scope="module", params=sorted(DXF_VERSIONS))
def dxf_path(pattern, tmp_path_factory, request):
    path = tmp_path_factory.mktemp(f"dxf-{request.param}") / "pattern.dxf"
    write_dxf(pattern, path, style_name="f01 bodice", version=request.param)
    return path


@pytest.fixture(scope="module")
def dxf_r2000_path(pattern, tmp_path_factory):
    path = tmp_path_factory.mktemp("dxf-r2000") / "pattern.dxf"
    write_dxf(pattern, path, style_name="f01 bodice", version="R2000")
    return path


@pytest.fixture(scope="module")
def dxf_doc(dxf_path):
    return ezdxf.readfile(dxf_path)


def entities_on(entities, layer, kind):
    return [e for e in entities if e.dxf.layer == layer and e.dxftype() == kind]


def xy(vector):
    return (vector.x, vector.y)


def polyline_points(polyline):
    return np.array([xy(v.dxf.location) for v in polyline.vertices])


def inserted(doc, name):
    """The INSERT of the piece's block and its entities in world coordinates."""
    inserts = [e for e in doc.modelspace().query("INSERT") if e.dxf.name == name]
    assert len(inserts) == 1
    return inserts[0], list(inserts[0].virtual_entities())


def test_dxf_header_version_and_layers(dxf_doc):
    assert dxf_doc.audit().has_errors is False
    assert dxf_doc.dxfversion in DXF_VERSIONS.values()
    if dxf_doc.dxfversion != DXF_VERSIONS["R12"]:  # R12 has no unit variables
        assert dxf_doc.header["$INSUNITS"] == 4
        assert dxf_doc.header["$MEASUREMENT"] == 1
    layer_names = {layer.dxf.name for layer in dxf_doc.layers}
    assert {"1", "2", "3", "4", "6", "7", "8", "14", "15"} <= layer_names
    assert AAMA_LAYERS["cut"] == "1" and AAMA_LAYERS["sew"] == "14" and AAMA_LAYERS["grain"] == "7"
    assert AAMA_LAYERS["notch"] == "4" and AAMA_LAYERS["internal"] == "8" and AAMA_LAYERS["annotation"] == "15"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_dxf_block_has_one_closed_cut_line_and_sew_line_of_the_right_area(dxf_doc, name):
    cut_area, net_area, _ = EXPECTED[name]
    block = dxf_doc.blocks.get(name)
    assert block is not None
    assert not [e for e in block if e.dxf.layer == "1" and e.dxftype() not in ("POLYLINE", "TEXT")]
    (cut_line,) = entities_on(block, "1", "POLYLINE")
    (sew_line,) = entities_on(block, "14", "POLYLINE")
    assert cut_line.is_closed and sew_line.is_closed
    assert shoelace(polyline_points(cut_line)) == pytest.approx(cut_area, rel=1e-6)
    assert shoelace(polyline_points(sew_line)) == pytest.approx(net_area, rel=1e-6)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_dxf_insert_puts_the_piece_where_the_layout_did(dxf_doc, pattern, name):
    piece = next(p for p in pattern.pieces if p.name == name)
    insert, world = inserted(dxf_doc, name)
    # AAMA readers take the block in its own frame: the insert is a pure shift.
    assert insert.dxf.rotation == 0 and insert.dxf.xscale == insert.dxf.yscale == 1
    (cut_line,) = entities_on(world, "1", "POLYLINE")
    (sew_line,) = entities_on(world, "14", "POLYLINE")
    np.testing.assert_allclose(polyline_points(cut_line), piece.cut, rtol=0, atol=1e-9)
    np.testing.assert_allclose(polyline_points(sew_line), piece.net, rtol=0, atol=1e-9)
    (grain,) = entities_on(world, "7", "LINE")
    np.testing.assert_allclose([xy(grain.dxf.start), xy(grain.dxf.end)], piece.grain, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_dxf_notches_run_from_the_cut_line_inwards(dxf_doc, name):
    _, world = inserted(dxf_doc, name)
    notches = entities_on(world, "4", "LINE")
    got = sorted(np.round([[xy(n.dxf.start), xy(n.dxf.end)] for n in notches], 9).tolist())
    expected = sorted(np.round([place(name, segment) for segment in EXPECTED_NOTCHES[name]], 9).tolist())
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_dxf_fold_and_internal_lines(dxf_doc, pattern):
    front = next(p for p in pattern.pieces if p.name == "front")
    _, world = inserted(dxf_doc, "front")
    (fold,) = entities_on(world, "6", "LINE")  # the mirror line: two points
    (internal,) = entities_on(world, "8", "POLYLINE")
    assert not internal.is_closed
    np.testing.assert_allclose([xy(fold.dxf.start), xy(fold.dxf.end)], front.stretches["CF"][[0, -1]], rtol=0,
                               atol=1e-9)
    np.testing.assert_allclose(polyline_points(internal), front.internal_lines["bust"], rtol=0, atol=1e-9)
    _, others = inserted(dxf_doc, "sleeve")
    assert not entities_on(others, "6", "LINE") and not entities_on(others, "8", "POLYLINE")


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_dxf_piece_text_and_annotations(dxf_doc, pattern, name):
    piece = next(p for p in pattern.pieces if p.name == name)
    block = dxf_doc.blocks.get(name)
    keyed = [t.dxf.text for t in entities_on(block, "1", "TEXT")]
    assert keyed == [f"Piece Name: {name}", "Size: f01", f"Quantity: {piece.cut_count}", "Category: BODICE",
                     "Material: SHELL"]
    assert [t.dxf.text for t in entities_on(block, "15", "TEXT")] == piece.label
    # The text starts inside the net line (also for the L-shape), in world coordinates.
    _, world = inserted(dxf_doc, name)
    first_line = entities_on(world, "1", "TEXT")[0]
    assert Polygon(piece.net).contains(Point(xy(first_line.dxf.insert)))


def test_dxf_style_text(dxf_doc):
    style = [t.dxf.text for t in entities_on(dxf_doc.modelspace(), "1", "TEXT")]
    assert style[:3] == ["ANSI/AAMA VERSION: 1.0.0", "Product: f01 bodice", "Style Name: f01 bodice"]
    assert re.fullmatch(r"Creation Date: \d{4}-\d{2}-\d{2}", style[3])
    assert re.fullmatch(r"Creation Time: \d{2}:\d{2}:\d{2}", style[4])
    assert style[5].startswith("Author: MTM Workbench")
    assert style[6:] == ["Sample Size: f01", "Grade Rule Table: none (made to measure)", "Units: METRIC"]


def test_dxf_extents_hold_the_whole_drawing(dxf_doc, pattern):
    low, high = np.array(dxf_doc.header["$EXTMIN"])[:2], np.array(dxf_doc.header["$EXTMAX"])[:2]
    xmin, ymin, xmax, ymax = pattern.bounds()
    assert low == pytest.approx([xmin, ymin]) and high[0] >= xmax and high[1] > ymax
    for e in dxf_doc.modelspace().query("TEXT"):
        assert low[0] - 1e-9 <= e.dxf.insert[0] <= high[0] and low[1] <= e.dxf.insert[1] <= high[1]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_dxf_cut_line_has_turn_points_at_its_corners_and_curve_points_between(dxf_doc, pattern, name):
    piece = next(p for p in pattern.pieces if p.name == name)
    _, world = inserted(dxf_doc, name)
    turns = np.array([xy(e.dxf.location) for e in entities_on(world, "2", "POINT")])
    curves = np.array([xy(e.dxf.location) for e in entities_on(world, "3", "POINT")]).reshape(-1, 2)
    assert len(turns) + len(curves) == len(piece.cut)  # every vertex of the cut line, once
    # these pieces are polygons: every vertex is a corner (the run's pieces have curves too)
    assert len(curves) == 0 and sorted(map(tuple, np.round(turns, 9))) == sorted(
        map(tuple, np.round(piece.cut, 9)))


def test_dxf_write_failure_leaves_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "pattern.dxf"
    path.write_text("old")

    def broken_write(self, stream, fmt="asc"):
        stream.write("0\nSECTION\n")
        raise OSError("disk full")

    monkeypatch.setattr(ezdxf.document.Drawing, "write", broken_write)
    with pytest.raises(OSError):
        write_dxf(make_pattern(), path)
    assert path.read_text() == "old"
    assert os.listdir(tmp_path) == ["pattern.dxf"]


def nan_pattern():
    pattern = make_pattern()
    pattern.pieces[1].cut[2, 0] = np.nan
    return pattern


def twin_pattern():
    pattern = make_pattern()
    pattern.pieces[2].name = "FRONT"
    return pattern


@pytest.mark.parametrize("writer", [write_dxf, write_svg])
@pytest.mark.parametrize("bad, message", [(nan_pattern, "NaN"), (twin_pattern, "unique"),
                                          (lambda: Pattern([]), "no pieces")])
def test_writers_refuse_bad_patterns(tmp_path, writer, bad, message):
    path = tmp_path / "out"
    with pytest.raises(GeometryError, match=message):
        writer(bad(), path)
    assert os.listdir(tmp_path) == []


def test_dxf_refuses_a_name_a_block_cannot_have(tmp_path):
    pattern = make_pattern()
    pattern.pieces[0].name = "front/left"
    with pytest.raises(GeometryError, match="block name"):
        write_dxf(pattern, tmp_path / "p.dxf")


@pytest.mark.freecad
@pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")
def test_freecad_imports_cut_and_sew_lines(dxf_r2000_path, pattern):
    """FreeCAD 0.20's own DXF importer (Import.readDXF, headless) reads each inserted block of
    an R2000 file (of an R12 file it reads no block geometry: docs/dxf.md)."""
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    import Import
    import Part

    doc = FreeCAD.newDocument("pattern_dxf_import")
    try:
        FreeCAD.setActiveDocument(doc.Name)
        Import.readDXF(str(dxf_r2000_path))
        doc.recompute()
        edges = [edge for obj in doc.Objects if hasattr(obj, "Shape") for edge in obj.Shape.Edges]
        loops = [Part.Wire(group) for group in Part.sortEdges(edges)]
        loops = [(Part.Face(w).Area, w.Length, w.BoundBox) for w in loops if w.isClosed()]
    finally:
        FreeCAD.closeDocument(doc.Name)
    assert len(loops) == 2 * len(pattern.pieces)  # cut and sew line (the sleeve's coincide)
    for piece in pattern.pieces:
        cut_area, net_area, perimeter = EXPECTED[piece.name]
        xmin, ymin, xmax, ymax = piece.bounds()
        matches = [loop for loop in loops if abs(loop[0] - cut_area) <= 1e-6 * cut_area]
        assert len(matches) >= 1, piece.name
        _, length, box = matches[0]
        assert length == pytest.approx(perimeter, rel=1e-9)
        box_corners = [box.XMin, box.YMin, box.XMax, box.YMax]
        np.testing.assert_allclose(box_corners, [xmin, ymin, xmax, ymax], rtol=0, atol=1e-6)
        assert any(abs(loop[0] - net_area) <= 1e-6 * net_area for loop in loops)


@pytest.fixture(scope="module")
def svg_text(pattern, tmp_path_factory):
    path = tmp_path_factory.mktemp("svg") / "pattern.svg"
    write_svg(pattern, path)
    return path.read_text(encoding="utf-8")


def path_points(element):
    numbers = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", element.get("d"))]
    return np.array(numbers).reshape(-1, 2)


def piece_groups(root):
    return {g.get("data-name"): g for g in root.iter(f"{SVG}g") if g.get("class") == "piece"}


def test_svg_is_one_to_one_in_mm(svg_text, pattern):
    root = ET.fromstring(svg_text)
    width, height = (float(root.get(key).removesuffix("mm")) for key in ("width", "height"))
    assert root.get("width").endswith("mm") and root.get("height").endswith("mm")
    assert [float(v) for v in root.get("viewBox").split()] == [0, 0, width, height]
    xmin, ymin, xmax, ymax = pattern.bounds()
    assert width >= xmax - xmin and height >= ymax - ymin
    assert not re.search(r"nan|inf", svg_text, re.IGNORECASE)


def test_svg_pieces_are_flipped_not_mirrored(svg_text, pattern):
    """Every point maps by (x, y) -> (x + a, b - y) with one a and b: a shift and a y flip."""
    groups = piece_groups(ET.fromstring(svg_text))
    assert set(groups) == {p.name for p in pattern.pieces}
    pairs = []
    for piece in pattern.pieces:
        group = groups[piece.name]
        assert group.get("id") == f"piece-{piece.name}"
        for kind, points in (("cut", piece.cut), ("net", piece.net)):
            (element,) = [e for e in group.iter(f"{SVG}path") if e.get("class") == kind]
            assert element.get("d").endswith("Z")
            pairs.append((points, path_points(element)))
    shift = pairs[0][1][0] - pairs[0][0][0] * (1, -1)
    for points, page in pairs:
        np.testing.assert_allclose(page, points * (1, -1) + shift, rtol=0, atol=2e-6)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_svg_cut_and_net_areas(svg_text, name):
    group = piece_groups(ET.fromstring(svg_text))[name]
    paths = {e.get("class"): e for e in group.iter(f"{SVG}path")}
    cut_area, net_area, _ = EXPECTED[name]
    # A y flip turns counter-clockwise into clockwise: the signed area changes sign.
    assert -shoelace(path_points(paths["cut"])) == pytest.approx(cut_area, rel=1e-6)
    assert -shoelace(path_points(paths["net"])) == pytest.approx(net_area, rel=1e-6)
    assert "stroke-dasharray" not in paths["cut"].attrib and paths["net"].get("stroke-dasharray")
    labels = [t.text for t in group.iter(f"{SVG}text") if t.get("class") == "label"]
    assert labels[0] == name


def test_svg_grain_notches_internal_lines(svg_text, pattern):
    root = ET.fromstring(svg_text)
    marker_ids = {m.get("id") for m in root.iter(f"{SVG}marker")}
    groups = piece_groups(root)
    for piece in pattern.pieces:
        paths = [e for e in groups[piece.name].iter(f"{SVG}path")]
        (grain,) = [e for e in paths if e.get("class") == "grain"]
        heads = [re.fullmatch(r"url\(#(.+)\)", grain.get(end)).group(1) for end in ("marker-start", "marker-end")]
        assert set(heads) <= marker_ids and heads[0] != heads[1]  # a head at each end, as in the PDF
        texts = {t.get("class"): [] for t in groups[piece.name].iter(f"{SVG}text")}
        for t in groups[piece.name].iter(f"{SVG}text"):
            texts[t.get("class")].append(t.text)
        assert sorted(texts.get("landmark-name", [])) == sorted(piece.landmarks)  # every landmark named
        assert texts.get("fold-text", []) == (["place on fold"] if piece.fold else [])
        length = np.linalg.norm(np.diff(path_points(grain), axis=0))
        assert length == pytest.approx(np.linalg.norm(piece.grain[1] - piece.grain[0]), rel=1e-6)
        notches = [path_points(e) for e in paths if e.get("class") == "notch"]
        assert len(notches) == len(piece.notches)
        assert all(np.linalg.norm(n[1] - n[0]) == pytest.approx(NOTCH_DEPTH, rel=1e-6) for n in notches)
        internal = [e for e in paths if e.get("class") == "internal"]
        assert len(internal) == len(piece.internal_lines)
        if internal:
            assert float(internal[0].get("stroke-width")) < float(grain.get("stroke-width"))


# --- DXF: size, customer, version; other readers --------------------------------------------

def test_size_and_customer_name_the_pattern():
    assert make_pattern().size_name == "f01"  # the body's short id
    assert Pattern(make_pattern().pieces, body="f01_avg_young_female_scan_points").size_name == "f01"
    assert Pattern(make_pattern().pieces, body="customer 4711.scan").size_name == "customer"
    with_customer = Pattern(make_pattern().pieces, scheme="B", body="f01", customer="A. Smith")
    assert with_customer.size_name == "A. Smith"  # made to measure: the size is the customer
    assert Pattern(make_pattern().pieces, body="f01", size="38", customer="A. Smith").size_name == "38"


@pytest.mark.parametrize("version", sorted(DXF_VERSIONS))
def test_dxf_size_and_customer_texts(tmp_path, version):
    pattern = Pattern(make_pattern().pieces, scheme="B", body="f01", size="38", customer="A. Smith")
    path = tmp_path / "pattern.dxf"
    write_dxf(pattern, path, version=version)
    doc = ezdxf.readfile(path)
    assert doc.dxfversion == DXF_VERSIONS[version]
    style = [t.dxf.text for t in entities_on(doc.modelspace(), "1", "TEXT")]
    assert "Customer: A. Smith" in style and "Sample Size: 38" in style
    for name in EXPECTED:
        assert "Size: 38" in [t.dxf.text for t in entities_on(doc.blocks.get(name), "1", "TEXT")]


def test_dxf_refuses_an_unknown_version(tmp_path):
    with pytest.raises(GeometryError, match="R14"):
        write_dxf(make_pattern(), tmp_path / "pattern.dxf", version="R14")
    assert not (tmp_path / "pattern.dxf").exists()


def _on_ink(ink, points, px_per_mm, page_height_mm, reach=2):
    """Fraction of ``points`` (mm, y up) with ink within ``reach`` pixels."""
    rows = np.round((page_height_mm - points[:, 1]) * px_per_mm).astype(int)
    cols = np.round(points[:, 0] * px_per_mm).astype(int)
    hits = [ink[max(r - reach, 0): r + reach + 1, max(c - reach, 0): c + reach + 1].any() for r, c in zip(rows, cols)]
    return float(np.mean(hits))


def _along(polygon, step=2.0):
    """Points every ``step`` mm along a closed polygon's edges, (k, 2)."""
    points = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        count = max(1, int(np.linalg.norm(b - a) / step))
        points.extend(a + (b - a) * t for t in np.arange(count) / count)
    return np.array(points)


LIBRECAD_SHEET_MM = (420.0, 297.0)  # A3 landscape: dxf2pdf's paper (it ignores --paper)


def librecad_ink(dxf, columns, rows, px_per_mm):
    """Where LibreCAD's ``dxf2pdf -s 1`` on ``columns`` x ``rows`` A3 sheets puts ink, the
    sheets stitched into one image (row 0 at the top). LibreCAD tiles from the drawing's
    origin and numbers the sheets row by row from the bottom left."""
    import matplotlib.image

    folder = pathlib.Path(dxf).parent
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR=str(folder))
    subprocess.run(["librecad", "dxf2pdf", "-s", "1", "-z", f"{columns}x{rows}", "-f", "0,0,0,0",
                    pathlib.Path(dxf).name], cwd=folder, env=env, check=True, capture_output=True, timeout=180)
    subprocess.run(["pdftoppm", "-r", str(round(25.4 * px_per_mm, 3)), "-png", pathlib.Path(dxf).stem + ".pdf",
                    "sheet"], cwd=folder, check=True, capture_output=True, timeout=180)
    pages = sorted(folder.glob("sheet-*.png"), key=lambda p: int(p.stem.split("-")[1]))
    assert len(pages) == columns * rows
    sheets = [matplotlib.image.imread(p)[..., :3].min(axis=2) < 0.7 for p in pages]  # any colour on white
    assert all(abs(s.shape[0] - LIBRECAD_SHEET_MM[1] * px_per_mm) <= 1 for s in sheets)
    return np.vstack([np.hstack(sheets[r * columns:(r + 1) * columns]) for r in reversed(range(rows))])


@pytest.mark.skipif(shutil.which("librecad") is None or shutil.which("pdftoppm") is None,
                    reason="needs Debian's librecad and poppler-utils (make deps)")
@pytest.mark.parametrize("version", sorted(DXF_VERSIONS))
def test_librecad_prints_every_piece_at_one_to_one(tmp_path, pattern, version):
    """LibreCAD's ``dxf2pdf`` at scale 1 on A3 sheets (its default paper): each piece's cut and
    sew lines come out where the layout put them, to the pixel (0.2 mm)."""
    write_dxf(pattern, tmp_path / "pattern.dxf", version=version)
    sheet_w, sheet_h = LIBRECAD_SHEET_MM
    xmin, ymin, xmax, ymax = pattern.bounds()
    assert xmin > 0 and ymin > 0 and ymax < sheet_h  # the sheets below tile from the origin
    columns = int(math.ceil(xmax / sheet_w))
    px_per_mm = 5
    ink = librecad_ink(tmp_path / "pattern.dxf", columns, 1, px_per_mm)
    for piece in pattern.pieces:
        for line in (piece.cut, piece.net):
            assert _on_ink(ink, _along(np.asarray(line, dtype=float)), px_per_mm, sheet_h) > 0.97, piece.name
    # and nothing drawn where there is no piece: a line shifted by 5 mm finds (almost) no ink
    shifted = _along(np.asarray(pattern.pieces[0].cut, dtype=float)) + [0.0, 5.0]
    assert _on_ink(ink, shifted, px_per_mm, sheet_h, reach=1) < 0.5


INKSCAPE_DXF_INPUT = "/usr/share/inkscape/extensions/dxf_input.py"


@pytest.mark.skipif(not os.path.isfile(INKSCAPE_DXF_INPUT), reason="needs Debian's inkscape (make deps)")
@pytest.mark.parametrize("version", sorted(DXF_VERSIONS))
def test_inkscape_dxf_input_auto_scales_from_the_extents(tmp_path, pattern, version):
    """Inkscape's DXF input in its "automatic scaling to A4" mode fits the drawing by $EXTMIN /
    $EXTMAX: the scale and origin it reports are the extents', and each piece keeps its size."""
    write_dxf(pattern, tmp_path / "pattern.dxf", version=version)
    doc = ezdxf.readfile(tmp_path / "pattern.dxf")
    low, high = np.array(doc.header["$EXTMIN"])[:2], np.array(doc.header["$EXTMAX"])[:2]
    done = subprocess.run([sys.executable, INKSCAPE_DXF_INPUT, "--scalemethod=auto", str(tmp_path / "pattern.dxf")],
                          cwd=os.path.dirname(INKSCAPE_DXF_INPUT), check=True, capture_output=True, timeout=120)
    root = ET.fromstring(done.stdout)
    desc = root.find(f"{SVG}desc").text
    scale, x0, y0 = map(float, re.search(r"scale = ([\d.e+-]+), origin = \(([\d.e+-]+), ([\d.e+-]+)\)", desc).groups())
    assert scale == pytest.approx(210.0 / (high[0] - low[0]), rel=1e-5)  # A4's width, mm
    assert (x0, y0) == pytest.approx(tuple(low), abs=1e-5)
    px = 96.0 / 25.4 * scale  # SVG px per drawing mm
    symbols = {s.get("id"): s for s in root.iter(f"{SVG}symbol")}
    for piece in pattern.pieces:
        cut = path_points(next(iter(symbols[piece.name].iter(f"{SVG}path"))))
        width, height = np.ptp(cut, axis=0)
        xmin, ymin, xmax, ymax = piece.bounds()
        assert (width, height) == pytest.approx((px * (xmax - xmin), px * (ymax - ymin)), rel=1e-5), piece.name
