"""The whole run, as a user starts it: files of every scheme, read back by other tools."""

import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from conftest import ROOT, SAMPLE, freecad_available, run_cli

pytestmark = [pytest.mark.freecad, pytest.mark.slow,
              pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

SCHEMES = ("A", "B", "C")
PER_SCHEME = ("model.FCStd", "pattern.dxf", "pattern.svg", "pattern-A4.pdf", "pattern-Letter.pdf",
              "torso.step", "pieces.step", "layout.png", "report.json", "report.md", "report.csv")


@pytest.fixture(scope="module")
def run_all(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "out"
    run = run_cli("run", SAMPLE, "--scheme", "all", "--out", out, "--json")
    assert run.returncode == 0, run.stderr
    return out, json.loads(run.stdout)


def shoelace(points):
    x, y = np.asarray(points, dtype=float)[:, :2].T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_every_scheme_gets_every_file_and_nothing_half_written(run_all):
    out, summary = run_all
    assert set(summary["schemes"]) == set(SCHEMES)
    for scheme in SCHEMES:
        folder = out / scheme
        report = json.loads((folder / "report.json").read_text())
        for name in PER_SCHEME + tuple(f"strain-{p['name']}.png" for p in report["pieces"]):
            assert (folder / name).stat().st_size > 0, f"{scheme}/{name}"
    assert not [p for p in os.listdir(out) if p.startswith(".")], "staging folders left behind"
    comparison = (out / "report.md").read_text()
    assert all(f" {s} |" in comparison for s in SCHEMES)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_report_is_within_the_methods_bounds(run_all, scheme):
    from MTMWorkbench.cad.flat_scheme import METHOD_BOUNDS_PCT
    from MTMWorkbench.pattern.report import read_report_json

    out, _ = run_all
    report = read_report_json(out / scheme / "report.json")
    bounds = METHOD_BOUNDS_PCT[scheme]
    assert report["scheme"] == scheme and report["scan"] == SAMPLE.name
    surface = sum(p["area_surface_mm2"] for p in report["pieces"])
    pattern = sum(p["area_pattern_mm2"] for p in report["pieces"])
    assert abs(pattern - surface) / surface * 100.0 <= bounds["area"]
    for curve in report["curves"]:
        error = abs(curve["length_2d_mm"] - curve["length_3d_mm"]) / curve["length_3d_mm"] * 100.0
        assert error <= bounds["line"], curve
    names = {c["name"] for c in report["curves"]}
    assert {"FNP-FWP", "BNP-BWP", "SXP-SWP", "SNP-SP", "SNP-FNP", "SNP-BNP", "FWP-SWP", "BWP-SWP",
            "SP-SXP-front", "SP-SXP-back"} <= names
    if scheme == "B":
        assert {"P1-P2", "P1-P3"} <= names
    for seam in report["seams"]:
        # both sides of a seam are the same 3-D edge: flat, they differ by the strain only
        assert abs(seam["length_a_mm"] - seam["length_b_mm"]) < 1.0, seam


@pytest.mark.parametrize("scheme", SCHEMES)
def test_dxf_blocks_hold_the_pieces(run_all, scheme):
    import ezdxf

    out, _ = run_all
    report = json.loads((out / scheme / "report.json").read_text())
    doc = ezdxf.readfile(out / scheme / "pattern.dxf")
    assert not doc.audit().has_errors
    assert doc.dxfversion == "AC1009"  # R12 by default
    for piece in report["pieces"]:
        block = doc.blocks.get(piece["name"])
        assert block is not None, piece["name"]
        cut = [e for e in block if e.dxftype() == "POLYLINE" and e.dxf.layer == "1"]
        net = [e for e in block if e.dxftype() == "POLYLINE" and e.dxf.layer == "14"]
        assert len(cut) == 1 and cut[0].is_closed and len(net) == 1
        net_area = shoelace([v.dxf.location for v in net[0].vertices])
        # the net line is the flat mesh's boundary, trued where seams end
        assert net_area == pytest.approx(piece["area_net_mm2"], rel=1e-6)
        assert net_area == pytest.approx(piece["area_pattern_mm2"], rel=0.03)
        assert shoelace([v.dxf.location for v in cut[0].vertices]) > net_area
        turns = [e for e in block if e.dxftype() == "POINT" and e.dxf.layer == "2"]
        curves = [e for e in block if e.dxftype() == "POINT" and e.dxf.layer == "3"]
        assert 3 <= len(turns) < len(curves) and len(turns) + len(curves) == len(cut[0].vertices)
        # the piece's text lies inside its sew line, each line's full estimated width
        from shapely.geometry import Polygon as ShapelyPolygon

        from MTMWorkbench.pattern.dxf import text_block_box

        sew = ShapelyPolygon([tuple(v.dxf.location)[:2] for v in net[0].vertices])
        for text in (e for e in block if e.dxftype() == "TEXT"):
            line = text_block_box(tuple(text.dxf.insert)[:2], [text.dxf.text], text.dxf.height, text.dxf.rotation)
            assert sew.contains(line), (piece["name"], text.dxf.text)


def test_svg_is_one_to_one_in_mm(run_all):
    out, _ = run_all
    root = ET.parse(out / "B" / "pattern.svg").getroot()
    width, height = root.get("width"), root.get("height")
    assert width.endswith("mm") and height.endswith("mm")
    box = [float(v) for v in root.get("viewBox").split()]
    assert box[2] == pytest.approx(float(width[:-2])) and box[3] == pytest.approx(float(height[:-2]))


def test_step_files_read_back_with_the_same_areas(run_all):
    import Part

    out, _ = run_all
    report = json.loads((out / "C" / "report.json").read_text())
    pieces = Part.read(str(out / "C" / "pieces.step"))
    assert len(pieces.Faces) == len(report["pieces"]) == 6
    # the STEP holds the pieces as cut from the body; the report's surface is the garment's (with ease)
    body = sum(p["area_body_mm2"] for p in report["pieces"])
    assert pieces.Area == pytest.approx(body, rel=2e-3)  # OCC's quadrature vs the exact area
    assert sum(p["area_surface_mm2"] for p in report["pieces"]) > 1.02 * body
    torso = Part.read(str(out / "C" / "torso.step"))
    assert torso.Area > body
    # each piece a product a STEP reader lists by name, under one named after the scan and scheme
    products = re.findall(r"PRODUCT\('([^']*)'", (out / "C" / "pieces.step").read_text())
    assert set(products) == {p["name"] for p in report["pieces"]} | {"f01_avg_young_female_scan_points scheme C"}
    assert "f01_avg_young_female_scan_points half torso" in (out / "C" / "torso.step").read_text()
    assert all(oct(f.stat().st_mode & 0o777) == oct(0o666 & ~_umask()) for f in (out / "C").glob("*.step"))
    # STEP files are written like the others: the usual permissions, not mkstemp's 0600
    modes = {name: os.stat(out / "C" / name).st_mode & 0o777 for name in ("torso.step", "pieces.step", "pattern.dxf")}
    assert len(set(modes.values())) == 1, modes


GMSH_FACES = """
import json, sys
import gmsh
gmsh.initialize(readConfigFiles=False)
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.occ.importShapes(sys.argv[1])
gmsh.model.occ.synchronize()
print(json.dumps([[gmsh.model.getEntityName(d, t), gmsh.model.occ.getMass(d, t)]
                  for d, t in gmsh.model.getEntities(2)]))
gmsh.finalize()
"""


def test_a_second_step_reader_shows_each_piece_by_name(run_all):
    """gmsh's STEP import (OCC's XDE reader, as most CAD systems use) names each face after its
    piece, under the product named after the scan and scheme, with the piece's area."""
    if importlib.util.find_spec("gmsh") is None:
        pytest.skip("gmsh is not installed (make deps installs python3-gmsh)")
    out, _ = run_all
    report = json.loads((out / "C" / "report.json").read_text())
    # gmsh runs in a process of its own: its OCC and FreeCAD's must not share one.
    done = subprocess.run([sys.executable, "-c", GMSH_FACES, str(out / "C" / "pieces.step")],
                          capture_output=True, text=True, timeout=300, check=True)
    entities = json.loads(done.stdout.strip().splitlines()[-1])
    faces = {name.split("/")[-1]: area for name, area in entities}
    assert {name.split("/")[1] for name, _ in entities} == {"f01_avg_young_female_scan_points scheme C"}
    assert set(faces) == {p["name"] for p in report["pieces"]}
    for piece in report["pieces"]:
        assert faces[piece["name"]] == pytest.approx(piece["area_body_mm2"], rel=2e-3), piece["name"]


def test_model_reopens_with_every_object(run_all):
    import FreeCAD

    out, _ = run_all
    with zipfile.ZipFile(out / "B" / "model.FCStd") as archive:
        saved = re.findall(r'<Object type="[^"]+" name="([^"]+)"', archive.read("Document.xml").decode())
    doc = FreeCAD.openDocument(str(out / "B" / "model.FCStd"))
    try:
        assert [o.Name for o in doc.Objects] == saved  # opening adds nothing
        kinds = [o.TypeId for o in doc.Objects]
        assert kinds.count("Sketcher::SketchObject") == 4
        assert "Spreadsheet::Sheet" in kinds
        flats = [o for o in doc.Objects if "Area2D" in o.PropertiesList]
        assert len(flats) == 4 and all(o.Mesh.CountFacets > 1000 for o in flats)
        labels = {o.Label for o in doc.Objects}
        assert {"Torso sections", "Torso surface", "Landmarks"} <= labels
        assert not [o.Label for o in doc.Objects if "Invalid" in o.State]
    finally:
        FreeCAD.closeDocument(doc.Name)


def test_a_model_saved_before_the_proxy_renames_still_opens(run_all, tmp_path):
    """Saved documents name their proxies' modules and classes: the old names still load
    (the piece proxy was PatternPiece; the Feature line proxy lived in landmark_objects)."""
    import zipfile

    import FreeCAD

    out, _ = run_all
    old = tmp_path / "old.FCStd"
    renames = [(b'class="TorsoPiece"', b'class="PatternPiece"'),
               (b'module="MTMWorkbench.cad.feature_line_objects"', b'module="MTMWorkbench.cad.landmark_objects"')]
    with zipfile.ZipFile(out / "A" / "model.FCStd") as new, zipfile.ZipFile(old, "w") as again:
        for item in new.infolist():
            data = new.read(item.filename)
            if item.filename == "Document.xml":
                for now, before in renames:
                    assert now in data
                    data = data.replace(now, before)
            again.writestr(item, data)
    doc = FreeCAD.openDocument(str(old))
    try:
        pieces = [o for o in doc.Objects if {"Pieces", "PieceName"} <= set(o.PropertiesList)]
        assert {o.PieceName for o in pieces} == {"front", "back"}
        assert all(type(o.Proxy).__name__ == "TorsoPiece" for o in pieces)
        lines = [o for o in doc.Objects if "LineName" in o.PropertiesList]
        assert lines and all(type(o.Proxy).__name__ == "FeatureLine" for o in lines)
        line = lines[0]
        length = line.Length.Value
        line.touch()
        doc.recompute()
        assert "Invalid" not in line.State and abs(line.Length.Value - length) < 1e-6 and length > 50
    finally:
        FreeCAD.closeDocument(doc.Name)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


SCRIPT = textwrap.dedent(
    """
    import json
    from MTMWorkbench.cad.pipeline import run_pipeline
    result = run_pipeline({scan!r}, {out!r}, schemes="A", seam_allowance=0, size=" 38 ", customer="A. Smith",
                          dxf_version="R2000")
    with open({summary!r}, "w") as f:
        json.dump({{name: r.files for name, r in result.schemes.items()}}, f)
    """
)


def test_one_function_call_from_a_freecadcmd_script(tmp_path):
    out, summary = tmp_path / "out", tmp_path / "summary.json"
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.format(scan=str(SAMPLE), out=str(out), summary=str(summary)))
    run = subprocess.run(["freecadcmd", str(script), "-M", str(ROOT)], capture_output=True, text=True,
                         timeout=600, env=dict(os.environ, HOME=str(tmp_path)))
    assert summary.exists(), run.stdout + run.stderr
    files = json.loads(summary.read_text())["A"]
    assert (out / "A" / "pattern.dxf").exists() and len(files) >= len(PER_SCHEME) + 2
    # seam allowance 0: the cut line is the net line, straight across the mouths of the darts
    import ezdxf
    from shapely.geometry import Point, Polygon

    doc = ezdxf.readfile(out / "A" / "pattern.dxf")
    block = doc.blocks.get("front")
    lines = {e.dxf.layer: np.array([v.dxf.location for v in e.vertices])[:, :2] for e in block
             if e.dxftype() == "POLYLINE"}
    cut, net = lines["1"], lines["14"]
    assert Polygon(cut).buffer(1e-6).contains(Polygon(net))
    assert max(Polygon(net).exterior.distance(Point(p)) for p in cut) < 1e-6  # every cut vertex is the net's
    # the cut line bridges each open dart's mouth: the front's darts' triangles (legs, opening;
    # the legs bow out on the pattern, by a fifth of the triangles' area on the sample)
    darts = [d for d in json.loads((out / "A" / "report.json").read_text())["darts"]
             if d["piece"] == "front" and "dropped" not in d]
    wedges = sum(0.5 * d["leg_a_mm"] * d["leg_b_mm"] * np.sin(np.radians(d["opening_deg"])) for d in darts)
    assert darts and wedges < shoelace(cut) - shoelace(net) < 1.35 * wedges
    # the size and customer given reach the files, in the version asked for
    assert doc.dxfversion == "AC1015" and doc.header["$INSUNITS"] == 4
    assert "Size: 38" in [e.dxf.text for e in block if e.dxftype() == "TEXT"]
    assert "Customer: A. Smith" in [e.dxf.text for e in doc.modelspace().query("TEXT")]
    assert "for A. Smith" in (out / "A" / "pattern.svg").read_text()


@pytest.mark.parametrize("args, message", [
    (("--landmarks", "{far}"), "off the torso surface"),
    (("--scheme", "Z"), "no scheme"),
    (("--seam-allowance", "-5"), "seam-allowance"),
])
def test_bad_input_stops_with_one_line_and_no_scheme_folder(tmp_path, args, message):
    far = tmp_path / "far.json"
    far.write_text(json.dumps({"format": "MTMWorkbench.Landmarks", "units": "mm",
                               "landmarks": {"BP": [0.0, 5000.0, 0.0]}}))
    out = tmp_path / "out"
    run = run_cli("run", SAMPLE, "--out", out, *[a.format(far=far) for a in args])
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert lines[-1].startswith("error:") and message in lines[-1] and "Traceback" not in run.stderr
    assert not any((out / s).exists() for s in SCHEMES)


def test_a_scheme_whose_lines_do_not_meet_stops_naming_it(tmp_path):
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)

    scheme = load_scheme("A")
    scheme["name"] = "broken"
    scheme["pieces"]["front"]["boundary"] = ["FNP", "SWP", "SNP"]  # no line joins FNP and SWP
    scheme["pieces"]["front"].pop("on_grain")  # its side seam is gone
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(scheme))
    run = run_cli("run", SAMPLE, "--scheme", path, "--out", tmp_path / "out")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("error:") and "broken" in last and "FNP" in last
    assert not (tmp_path / "out" / "broken").exists()


def test_a_user_scheme_file_runs_to_its_model(tmp_path):
    from MTMWorkbench.core.schemes import scheme_data

    scheme = scheme_data("A")
    scheme.pop("_path")
    scheme["name"] = "mine"
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(scheme))
    run = run_cli("run", SAMPLE, "--scheme", path, "--out", tmp_path / "out")
    assert run.returncode == 0, run.stderr
    assert {"model.FCStd", "report.json"} <= set(os.listdir(tmp_path / "out" / "mine"))


def test_an_output_folder_that_cannot_be_made_is_one_line(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    run = run_cli("run", SAMPLE, "--scheme", "A", "--out", blocker / "out")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip().splitlines()[-1].startswith(f"error: {blocker / 'out'}: cannot make the output folder")


def test_a_scan_that_is_not_a_body_stops_cleanly(tmp_path):
    scan = tmp_path / "box.xyz"
    grid = np.stack(np.meshgrid(np.linspace(0, 100, 30), np.linspace(0, 100, 30), np.linspace(0, 100, 30)), -1)
    np.savetxt(scan, grid.reshape(-1, 3))
    run = run_cli("run", scan, "--out", tmp_path / "out")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip().splitlines()[-1].startswith("error:")
    assert not (tmp_path / "out" / "A").exists()


@pytest.mark.parametrize("scheme", SCHEMES)
def test_fold_lines_are_straight_and_on_the_grain(run_all, scheme):
    import ezdxf

    out, _ = run_all
    # the flattened fold stretch, every point (the SVG draws it as it is)
    svg = ET.parse(out / scheme / "pattern.svg").getroot()
    paths = [p for p in svg.iter("{http://www.w3.org/2000/svg}path") if p.get("class") == "fold"]
    for path in paths:
        numbers = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", path.get("d"))]
        points = np.array(numbers).reshape(-1, 2)
        chord = (points[-1] - points[0]) / np.linalg.norm(points[-1] - points[0])
        off = np.abs(np.cross(chord, points - points[0]))
        assert off.max() < 1e-5, f"the fold bows {off.max():.4f} mm"
    # the DXF's mirror line: two points, on the straight grain, which the layout stands upright
    doc = ezdxf.readfile(out / scheme / "pattern.dxf")
    folds = 0
    for block in doc.blocks:
        fold = [e for e in block if e.dxf.layer == "6" and e.dxftype() == "LINE"]
        grain = [e for e in block if e.dxf.layer == "7" and e.dxftype() == "LINE"]
        if not fold:
            continue
        folds += 1
        d = np.array(fold[0].dxf.end)[:2] - np.array(fold[0].dxf.start)[:2]
        assert abs(d[0]) < 1e-9 * np.linalg.norm(d)
        g = np.array(grain[0].dxf.end)[:2] - np.array(grain[0].dxf.start)[:2]
        assert abs(g[0]) < 1e-9 * np.linalg.norm(g)
    assert folds == len(paths) == (1 if scheme == "C" else 2)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_the_report_measures_the_body_levels_junctions_and_grain(run_all, scheme):
    from MTMWorkbench.core.body import load_body
    from MTMWorkbench.core.measurements import measure
    from MTMWorkbench.core.schemes import load_scheme

    out, _ = run_all
    report = json.loads((out / scheme / "report.json").read_text())
    measured = measure(load_body(str(SAMPLE)))
    levels = {row["name"]: row for row in report["levels"]}
    assert set(levels) == {"waist", "bust", "below armpit"}
    # The half torso surface at a level is half the tape-measure girth there.
    assert 2.0 * levels["bust"]["length_3d_mm"] == pytest.approx(measured.bust_girth, rel=0.01)
    assert 2.0 * levels["waist"]["length_3d_mm"] == pytest.approx(measured.waist_girth, rel=0.01)
    for row in levels.values():
        assert row["ease_mm"] == pytest.approx(2.0 * (row["length_2d_mm"] - row["length_3d_mm"]))
        # the half pattern is (girth + ease) / 2 along every level, darts closed: the
        # flattening holds the levels and the lowered underarm leaves the girths alone
        # (before, the sample's bust in A was 1.9 % short: 62 of its 80 mm)
        meant = row["length_3d_mm"] + 0.5 * row["ease_target_mm"]
        assert row["length_2d_mm"] == pytest.approx(meant, abs=2.0), row
    plan = load_scheme(scheme)
    ends = {(end, (seam.a, seam.b)) for seam in plan.seams for end in (seam.start, seam.end)}
    ends |= {(end, (fold.piece,)) for fold in plan.folds for end in (fold.stretch.start, fold.stretch.end)}
    assert {(row["at"], tuple(row["pieces"])) for row in report["junctions"]} == ends
    assert all(0.0 < row["angle_deg"] < 720.0 for row in report["junctions"])
    assert {(row["piece"], row["seam"]) for row in report["grain"]} == {
        (side.piece, seam.name) for seam in plan.seams for side in seam.sides}
    assert all(0.0 <= row["angle_deg"] <= 90.0 for row in report["grain"])
    assert "## Fit: body levels, seam junctions, grain" in (out / scheme / "report.md").read_text()


def test_scheme_a_has_its_darts_opened_drawn_and_drilled(run_all):
    import ezdxf

    out, _ = run_all
    report = json.loads((out / "A" / "report.json").read_text())
    darts = {d["name"]: d for d in report["darts"]}
    assert set(darts) == {"bust", "front-waist", "back-waist", "back-shoulder"}
    cut = [d for d in darts.values() if "dropped" not in d]
    assert darts["bust"] in cut and darts["bust"]["intake_mm"] > 30.0  # the bust's cup, taken in at the side
    for dart in cut:
        assert dart["opening_deg"] > 1.0 and dart["intake_mm"] > 1.0, dart
        assert dart["leg_a_mm"] == pytest.approx(dart["leg_b_mm"], abs=0.5), dart  # sewn leg to leg
    for dart in darts.values():
        if "dropped" in dart:
            assert dart["intake_mm"] == 0.0 and "would not open" in dart["dropped"]
    doc = ezdxf.readfile(out / "A" / "pattern.dxf")
    holes = [e for piece in ("front", "back") for e in doc.blocks.get(piece) if e.dxf.layer == "13"]
    # one at each cut dart's end, and one at BP, inside the front
    assert len(holes) == len(cut) + 1 and all(e.dxftype() == "POINT" for e in holes)
    assert sum(e.dxf.layer == "13" for e in doc.blocks.get("front")) == 1 + sum(d["piece"] == "front" for d in cut)
    svg = ET.parse(out / "A" / "pattern.svg").getroot()
    texts = [(t.get("class"), t.text) for t in svg.iter("{http://www.w3.org/2000/svg}text")]
    assert sum(1 for t in svg.iter("{http://www.w3.org/2000/svg}circle") if t.get("class") == "drill") == len(cut) + 1
    # the SVG carries what the PDF does: the fold, every landmark's name
    assert texts.count(("fold-text", "place on fold")) == 2
    assert {"SNP", "SP", "SXP", "SWP", "FNP", "BNP", "bust.apex"} <= {n for c, n in texts if c == "landmark-name"}


def test_scheme_a_side_seams_hang_on_the_grain_and_its_lines_run_on(run_all):
    # The side seams are on the grain (their chords within ON_GRAIN_WITHIN_DEG, 8 degrees); the waist
    # darts take the waist's suppression, which the side seams took before (18 and 15
    # degrees off the grain on the sample, the waist darts shut); every line still runs on
    # at every seam end, the waist across its darts' edges too.
    # (The report reads the whole seam's chord, across the front's open bust dart, whose
    # lower part is the one turned: within the report's flag, not always within 8.)
    from MTMWorkbench.pattern.report import SIDE_GRAIN_LIMIT_DEG

    out, _ = run_all
    report = json.loads((out / "A" / "report.json").read_text())
    sides = [row for row in report["grain"] if row["seam"] == "side"]
    assert len(sides) == 2 and all(row["angle_deg"] <= SIDE_GRAIN_LIMIT_DEG for row in sides), sides
    assert not any("note" in row for row in sides), sides  # both pieces were turned
    darts = {d["name"]: d for d in report["darts"]}
    assert darts["front-waist"]["opening_deg"] > 5.0 and darts["back-waist"]["opening_deg"] > 2.0
    assert all(abs(row["angle_deg"] - 180.0) <= 5.0 for row in report["junctions"]), report["junctions"]


def _laid_out_cut_lines(doc):
    """piece name -> its cut line (layer 1) where the layout put it, mm (k, 2)."""
    lines = {}
    for insert in doc.modelspace().query("INSERT"):
        for entity in insert.virtual_entities():
            if entity.dxftype() == "POLYLINE" and entity.dxf.layer == "1":
                lines[insert.dxf.name] = np.array([tuple(v.dxf.location)[:2] for v in entity.vertices])
    return lines


@pytest.mark.skipif(not (shutil.which("librecad") and shutil.which("pdftoppm")),
                    reason="needs Debian's librecad and poppler-utils (make deps)")
def test_librecad_prints_a_runs_pattern_at_one_to_one(run_all, tmp_path):
    """LibreCAD's dxf2pdf at scale 1 on A3 sheets (its paper; it ignores --paper), as many
    as the drawing needs: every piece's cut line comes out where the DXF's layout put it (a
    real run's R12 file, blocks, inserts, texts and all)."""
    import ezdxf

    from tests.test_pattern_files import LIBRECAD_SHEET_MM, _along, _on_ink, librecad_ink

    out, _ = run_all
    source = out / "B" / "pattern.dxf"
    doc = ezdxf.readfile(source)
    assert (np.array(doc.header["$EXTMIN"])[:2] > -1e-6).all()  # LibreCAD's sheets start at the origin
    sheet_w, sheet_h = LIBRECAD_SHEET_MM
    columns, rows = (int(np.ceil(v)) for v in np.array(doc.header["$EXTMAX"])[:2] / (sheet_w, sheet_h))
    (tmp_path / "pattern.dxf").write_bytes(source.read_bytes())
    px_per_mm = 4
    ink = librecad_ink(tmp_path / "pattern.dxf", columns, rows, px_per_mm)
    height = rows * sheet_h
    cut_lines = _laid_out_cut_lines(doc)
    assert set(cut_lines) == {p["name"] for p in json.loads((out / "B" / "report.json").read_text())["pieces"]}
    for name, line in cut_lines.items():
        assert _on_ink(ink, _along(line), px_per_mm, height) > 0.97, name
    assert ink.mean() < 0.05  # lines on white, not a page flooded with ink that any point would hit


@pytest.mark.skipif(not os.path.isfile("/usr/share/inkscape/extensions/dxf_input.py"),
                    reason="needs Debian's inkscape (make deps)")
def test_inkscape_reads_a_runs_pattern_scaled_from_its_extents(run_all):
    import ezdxf

    from tests.test_pattern_files import INKSCAPE_DXF_INPUT, SVG, path_points

    out, _ = run_all
    source = out / "B" / "pattern.dxf"
    doc = ezdxf.readfile(source)
    low, high = np.array(doc.header["$EXTMIN"])[:2], np.array(doc.header["$EXTMAX"])[:2]
    done = subprocess.run([sys.executable, INKSCAPE_DXF_INPUT, "--scalemethod=auto", str(source)],
                          cwd=os.path.dirname(INKSCAPE_DXF_INPUT), check=True, capture_output=True, timeout=180)
    root = ET.fromstring(done.stdout)
    scale = float(re.search(r"scale = ([\d.e+-]+)", root.find(f"{SVG}desc").text).group(1))
    assert scale == pytest.approx(210.0 / (high[0] - low[0]), rel=1e-5)
    px = 96.0 / 25.4 * scale
    symbols = {s.get("id"): s for s in root.iter(f"{SVG}symbol")}
    for name, line in _laid_out_cut_lines(doc).items():
        drawn = path_points(next(iter(symbols[name].iter(f"{SVG}path"))))
        assert np.ptp(drawn, axis=0) == pytest.approx(px * np.ptp(line, axis=0), rel=1e-4), name


def test_dxf_names_the_size_and_doubles_the_back_pieces_notches(run_all):
    import ezdxf

    from MTMWorkbench.pattern.notches import DOUBLE_NOTCH_GAP, NOTCH_DEPTH

    out, _ = run_all
    doc = ezdxf.readfile(out / "B" / "pattern.dxf")
    for piece in json.loads((out / "B" / "report.json").read_text())["pieces"]:
        block = doc.blocks.get(piece["name"])
        texts = [e.dxf.text for e in block if e.dxftype() == "TEXT"]
        assert "Size: " + SAMPLE.name.split("_")[0] in texts, texts  # the scan's short id
        notches = [np.array([tuple(e.dxf.start)[:2], tuple(e.dxf.end)[:2]]) for e in block
                   if e.dxftype() == "LINE" and e.dxf.layer == "4"]
        assert len(notches) >= 4, piece["name"]
        for notch in notches:
            assert np.linalg.norm(notch[1] - notch[0]) == pytest.approx(NOTCH_DEPTH, abs=1e-6)
        # a back piece's notches come in pairs of parallel lines DOUBLE_NOTCH_GAP apart; the front's alone
        starts = np.array([n[0] for n in notches])
        along = np.array([(n[1] - n[0]) / NOTCH_DEPTH for n in notches])
        across = np.abs(along[:, None, 0] * (starts[None, :, 1] - starts[:, None, 1])
                        - along[:, None, 1] * (starts[None, :, 0] - starts[:, None, 0]))
        parallel = np.abs(along[:, None, 0] * along[None, :, 1] - along[:, None, 1] * along[None, :, 0]) < 1e-6
        paired = (parallel & np.isclose(across, DOUBLE_NOTCH_GAP, atol=1e-6)).any(axis=1)
        if piece["name"].startswith("back"):
            assert paired.all(), piece["name"]
        else:
            assert not paired.all(), piece["name"]


def test_every_output_file_is_readable_by_all(run_all):
    out, _ = run_all
    files = [p for p in out.rglob("*") if p.is_file()]
    assert len(files) > 3 * len(PER_SCHEME)
    for path in files:
        assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask()), path


@pytest.mark.skipif(not shutil.which("pdftoppm"), reason="needs poppler-utils (make deps)")
@pytest.mark.parametrize("paper", ["A4", "Letter"])
def test_page_one_shows_both_test_squares_at_size_with_no_piece_under_them(run_all, tmp_path, paper):
    """Page 1 rendered as a printer would: the two test squares (the only blue ink) measure
    100 mm and 4 in, and no black (piece) ink lies inside either."""
    import matplotlib.colors
    import matplotlib.image
    from scipy import ndimage

    from MTMWorkbench.pattern.pdf import TEST_SQUARE_COLOUR, TEST_SQUARES_MM

    out, _ = run_all
    px_per_mm = 4
    subprocess.run(["pdftoppm", "-r", str(round(25.4 * px_per_mm, 3)), "-f", "1", "-l", "1", "-png", "-singlefile",
                    str(out / "B" / f"pattern-{paper}.pdf"), str(tmp_path / "page")],
                   check=True, capture_output=True, timeout=120)
    rgb = matplotlib.image.imread(tmp_path / "page.png")[..., :3]
    blue = np.linalg.norm(rgb - matplotlib.colors.to_rgb(TEST_SQUARE_COLOUR), axis=2) < 0.25
    black = rgb.max(axis=2) < 0.35
    labels, count = ndimage.label(blue, structure=np.ones((3, 3)))
    boxes = sorted(ndimage.find_objects(labels), key=lambda b: -(b[0].stop - b[0].start) * (b[1].stop - b[1].start))
    squares = boxes[:2]
    sizes = sorted((b[0].stop - b[0].start) / px_per_mm for b in squares)
    assert sizes == pytest.approx(sorted(side for side, _ in TEST_SQUARES_MM), abs=1.0)
    for rows, cols in squares:
        assert not black[rows, cols].any(), (paper, rows, cols)


def _schemes_waiting_for_the_picture(monkeypatch, tmp_path, draw):
    """_run_schemes with two workers whose scheme only takes the picture it would write."""
    from types import SimpleNamespace

    from MTMWorkbench.cad import pipeline

    def scheme_taking_the_picture(job, stages):
        png = job.diagnosis.png()
        return pipeline.SchemeRun(scheme=job.scheme.name, folder="", files=[], report={"png": png}, pattern=None)

    monkeypatch.setattr(pipeline, "_run_scheme", scheme_taking_the_picture)
    later = pipeline.DrawnLater(str(tmp_path))
    jobs = [SimpleNamespace(scheme=SimpleNamespace(name=name, pieces=[name]), diagnosis=later) for name in "AB"]
    try:
        return pipeline._run_schemes(jobs, pipeline._Stages(None), True, draw)
    finally:
        later.remove()
        assert not os.listdir(tmp_path)  # its hidden folder gone


def test_scheme_workers_take_the_picture_drawn_meanwhile_and_stop_when_it_fails(monkeypatch, tmp_path):
    import time

    def slow_picture():
        time.sleep(0.3)  # the workers ask for it first
        return b"\x89PNG picture"

    runs = _schemes_waiting_for_the_picture(monkeypatch, tmp_path, slow_picture)
    assert [runs[name].report["png"] for name in "AB"] == [b"\x89PNG picture"] * 2

    def no_picture():
        raise ValueError("the picture's own error")

    with pytest.raises(ValueError, match="the picture's own error"):
        _schemes_waiting_for_the_picture(monkeypatch, tmp_path, no_picture)
