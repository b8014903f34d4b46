"""Cutting schemes as data and the pattern pieces they cut from the half torso."""

import copy
import json
import pathlib

import numpy as np
import pytest

from conftest import BODY_IDS, SAMPLE, body_scan_path, freecad_available, prepared_body, run_cli, torso_document

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

_MODELS = {}


def model_of(path):
    from MTMWorkbench.cad.torso_model import build_torso_model

    if path not in _MODELS:
        _MODELS[path] = build_torso_model(prepared_body(path))
    return _MODELS[path]


@pytest.fixture(scope="module", params=BODY_IDS)
def body_id(request):
    return request.param


@pytest.mark.parametrize("scheme_name", ["A", "B", "C"])
def test_pieces_tile_the_pattern_region(body_id, scheme_name):
    from MTMWorkbench.cad.pieces import build_pieces, region_area, seam_lengths, surface_area
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)

    model = model_of(body_scan_path(body_id))
    scheme = load_scheme(scheme_name)
    pieces = build_pieces(model, scheme)
    assert set(pieces) == set(scheme["pieces"])
    # 0.05 mm tessellations: at 0.2 mm the chord error alone is 0.02 % on six pieces
    total = sum(surface_area(p["face"], 0.05) for p in pieces.values())
    region = region_area(model, 0.05)
    assert abs(total - region) / region < 1e-4, f"{body_id} {scheme_name}: {total:.1f} vs {region:.1f} mm2"
    for name, piece in pieces.items():
        face = piece["face"]
        assert face.isValid() and len(face.Wires) == 1, name
        assert len(face.OuterWire.Edges) == len(piece["boundary"]), name
    for seam in seam_lengths(pieces, scheme):
        assert abs(seam["length_a_mm"] - seam["length_b_mm"]) < 0.01, seam
        assert seam["length_a_mm"] > 30.0, seam
    # Neighbours share their seam edges exactly (conforming meshes need that).
    faces = [p["face"] for p in pieces.values()]
    shared = sum(1 for i, f in enumerate(faces) for g in faces[i + 1:] for e in f.Edges for d in g.Edges if e.isSame(d))
    assert shared >= len(scheme["seams"])


def test_scheme_c_is_eleven_parts_with_the_front_on_the_fold():
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)

    pieces = load_scheme("C")["pieces"]
    assert len(pieces) == 6
    assert sum(spec["cut"] for spec in pieces.values()) == 11
    assert [name for name, spec in pieces.items() if "fold" in spec] == ["front-centre"]
    assert all(spec["cut"] == (1 if "fold" in spec else 2) for spec in pieces.values())


def test_a_user_scheme_changes_the_pieces(tmp_path):
    from MTMWorkbench.cad.pieces import build_pieces, region_area, surface_area
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)

    scheme = copy.deepcopy(load_scheme("B"))
    # Only the front gets a princess seam: three pieces, no code change.
    scheme["name"] = "front-princess-only"
    del scheme["pieces"]["back-centre"], scheme["pieces"]["back-side"]
    scheme["pieces"]["back"] = copy.deepcopy(load_scheme("A")["pieces"]["back"])
    scheme["seams"] = [s for s in scheme["seams"] if s["name"] in ("side", "front-princess")]
    scheme["seams"][0]["b"] = "back"
    scheme.pop("_path")
    path = tmp_path / "my_scheme.json"
    path.write_text(json.dumps(scheme))
    model = model_of(SAMPLE)
    pieces = build_pieces(model, load_scheme(str(path)))
    assert sorted(pieces) == ["back", "front-centre", "front-side"]
    total = sum(surface_area(p["face"]) for p in pieces.values())
    assert total == pytest.approx(region_area(model), rel=1e-4)


def test_scheme_errors_name_the_scheme_and_the_element(tmp_path):
    from MTMWorkbench.cad.pieces import build_pieces
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)
    from MTMWorkbench.errors import MTMError

    model = model_of(SAMPLE)
    scheme = copy.deepcopy(load_scheme("A"))
    scheme["pieces"]["front"]["boundary"][0] = "XNP"
    with pytest.raises(MTMError, match="scheme A, piece front: unknown landmark XNP"):
        build_pieces(model, scheme)
    scheme = copy.deepcopy(load_scheme("A"))
    scheme["pieces"]["front"]["boundary"] = ["FNP", "BP", "SWP", "SXP", "SP", "SNP"]
    scheme["darts"] = [d for d in scheme["darts"] if d["piece"] != "front"]  # they name its old stretches
    with pytest.raises(MTMError, match="no feature line runs from FNP to BP"):
        build_pieces(model, scheme)
    with pytest.raises(MTMError, match="no scheme 'Z'"):
        load_scheme("Z")


def test_pieces_cli_writes_step_that_reads_back(tmp_path):
    import Part

    result = run_cli("pieces", SAMPLE, "--scheme", "B", "--out", tmp_path, "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert [p["name"] for p in report["pieces"]] == ["front-centre", "front-side", "back-centre", "back-side"]
    shape = Part.Shape()
    shape.read(str(tmp_path / "pieces.step"))
    assert len(shape.Faces) == 4
    # STEP keeps the geometry: same total area (OCC's own measure on both sides).
    model = model_of(SAMPLE)
    from MTMWorkbench.cad.pieces import build_pieces
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)

    faces = [p["face"] for p in build_pieces(model, load_scheme("B")).values()]
    assert shape.Area == pytest.approx(sum(f.Area for f in faces), rel=1e-6)
    bad = run_cli("pieces", SAMPLE, "--scheme", "nope", "--out", tmp_path / "x")
    assert bad.returncode == 2 and "no scheme 'nope'" in bad.stderr
    assert not (tmp_path / "x").exists()


def test_pattern_pieces_object_follows_a_landmark(tmp_path):
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    from MTMWorkbench.cad.import_scan import add_torso_model, import_scan
    from MTMWorkbench.cad.landmark_objects import landmark_points, set_landmark
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces

    doc = FreeCAD.newDocument("PiecesDoc")
    try:
        _, sections = import_scan(str(SAMPLE), doc=doc)
        _, landmarks, _ = add_torso_model(doc, sections)
        parent, children = make_pattern_pieces(doc, landmarks, "B")
        assert [c.PieceName for c in children] == ["front-centre", "front-side", "back-centre", "back-side"]
        before = {c.PieceName: c.SurfaceArea.Value for c in children}
        seams = {s["name"]: s for s in json.loads(parent.SeamsJson)}
        assert abs(seams["side"]["length_a_mm"] - seams["side"]["length_b_mm"]) < 0.01
        # Move P2 along the waist towards the side: the front-centre piece grows.
        p2 = landmark_points(landmarks)["P2"] + np.array([15.0, -5.0, 0.0])
        set_landmark(landmarks, "P2", p2)
        doc.recompute()
        after = {c.PieceName: c.SurfaceArea.Value for c in children}
        assert all("Invalid" not in c.State for c in children)
        assert after["front-centre"] > before["front-centre"] + 100.0
        assert after["back-centre"] == pytest.approx(before["back-centre"], rel=1e-6)
        assert sum(after.values()) == pytest.approx(sum(before.values()), rel=1e-4)
    finally:
        FreeCAD.closeDocument(doc.Name)


def test_changing_the_scheme_of_pattern_pieces_rebuilds_its_children():
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces, piece_children

    with torso_document("SchemeSwitch") as (doc, landmarks):
        parent, children = make_pattern_pieces(doc, landmarks, "A")
        area_a = sum(c.SurfaceArea.Value for c in children)
        parent.Scheme = "C"
        doc.recompute()
        children = piece_children(parent)
        assert [c.PieceName for c in children] == ["front-centre", "front-middle", "front-side",
                                                   "back-centre", "back-middle", "back-side"]
        assert not [o for o in doc.Objects if getattr(o, "PieceName", None) in ("front", "back")]
        assert all("Invalid" not in c.State for c in children)
        # the same region, cut another way
        assert sum(c.SurfaceArea.Value for c in children) == pytest.approx(area_a, rel=2e-4)
        assert parent.Label == "Pattern pieces C"


def test_the_scheme_is_an_enumeration_and_a_scheme_file_its_last_choice(tmp_path):
    from MTMWorkbench.cad.pattern_pieces import FROM_FILE, make_pattern_pieces, piece_children, scheme_choices
    from MTMWorkbench.core.schemes import scheme_path

    with torso_document("SchemeEnum") as (doc, landmarks):
        parent, _ = make_pattern_pieces(doc, landmarks, "A")
        assert parent.getTypeIdOfProperty("Scheme") == "App::PropertyEnumeration"
        assert parent.getEnumerationsOfProperty("Scheme") == scheme_choices()
        assert scheme_choices()[:3] == ["A", "B", "C"] and scheme_choices()[-1] == FROM_FILE
        with pytest.raises(Exception):
            parent.Scheme = "Z"  # not offered
        own = tmp_path / "my_b.json"
        own.write_text(pathlib.Path(scheme_path("B")).read_text())
        parent.SchemeFile = str(own)
        parent.Scheme = FROM_FILE
        doc.recompute()
        assert [c.PieceName for c in piece_children(parent)] == ["front-centre", "front-side", "back-centre",
                                                                 "back-side"]
        assert all("Invalid" not in c.State for c in piece_children(parent))


def test_a_document_saved_with_a_free_text_scheme_opens_with_the_enumeration(tmp_path):
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces, piece_children

    with torso_document("SchemeOld") as (doc, landmarks):
        parent, _ = make_pattern_pieces(doc, landmarks, "B")
        # as version 0.x saved it: Scheme a string property
        parent.Proxy._migrating = True
        parent.removeProperty("Scheme")
        parent.addProperty("App::PropertyString", "Scheme", "Scheme", "Cutting scheme")
        parent.Scheme = "B"
        parent.Proxy._migrating = False
        path = str(tmp_path / "old.FCStd")
        doc.saveAs(path)
        name = parent.Name
    old = FreeCAD.openDocument(path)
    try:
        parent = old.getObject(name)
        assert parent.getTypeIdOfProperty("Scheme") == "App::PropertyEnumeration"
        assert parent.Scheme == "B"
        assert [c.PieceName for c in piece_children(parent)] == ["front-centre", "front-side", "back-centre",
                                                                 "back-side"]
        assert not [o.Name for o in old.Objects if "Invalid" in o.State]
    finally:
        FreeCAD.closeDocument(old.Name)


def test_another_scheme_takes_the_meshes_and_flat_pieces_of_the_pieces_it_drops_with_them():
    from MTMWorkbench.cad.flat_piece import make_flat_pieces
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces, piece_children
    from MTMWorkbench.cad.piece_mesh import make_piece_meshes

    with torso_document("SchemeDependents") as (doc, landmarks):
        parent, children = make_pattern_pieces(doc, landmarks, "B")
        side = next(c for c in children if c.PieceName == "front-side")
        meshes = make_piece_meshes(doc, [side], h=25.0)
        flats = make_flat_pieces(doc, meshes)
        assert meshes[0].Name in {o.Name for o in side.InListRecursive}
        assert flats[0].Name in {o.Name for o in side.InListRecursive}
        parent.Scheme = "A"
        doc.recompute()
        assert [c.PieceName for c in piece_children(parent)] == ["front", "back"]
        # names are reused by the new pieces: look for the kinds
        assert not [o.Name for o in doc.Objects if hasattr(o, "TargetEdgeLength") or hasattr(o, "StrainRange")]
        assert not [o.Name for o in doc.Objects if getattr(o, "PieceName", "") == "front-side"]
        assert not [o.Label for o in doc.Objects if "Invalid" in o.State or "Error" in o.State]


def test_apply_cutting_scheme_names_why_the_pieces_could_not_be_cut(monkeypatch):
    """The GUI command's failure (no GUI needed: the same function the button runs) names the
    piece and why, from the Pattern pieces' own status, and leaves nothing behind."""
    from MTMWorkbench.cad import pieces
    from MTMWorkbench.commands_package import load as load_commands
    from MTMWorkbench.errors import GeometryError

    load_commands()
    import FreeCAD
    import MTMWorkbench.commands.common as common
    from MTMWorkbench.commands.apply_scheme import apply_scheme_in_active_document

    def no_face(self, boundaries, scheme_name, sew=True):
        raise GeometryError(f"scheme {scheme_name}, piece front", "its boundary does not enclose a valid face")

    from MTMWorkbench.commands.apply_scheme import ApplySchemeCommand
    from MTMWorkbench.commands.torso_model import TorsoModelCommand

    empty = FreeCAD.newDocument("NothingYet")
    FreeCAD.setActiveDocument(empty.Name)
    # greyed out until the document has what each works on: sections, landmarks
    assert not TorsoModelCommand().IsActive() and not ApplySchemeCommand().IsActive()
    FreeCAD.closeDocument(empty.Name)
    monkeypatch.setattr(pieces.PieceBuilder, "faces", no_face)
    with torso_document("SchemeFailure") as (doc, landmarks):
        FreeCAD.setActiveDocument(doc.Name)
        assert TorsoModelCommand().IsActive() and ApplySchemeCommand().IsActive()
        doc.UndoMode = 1  # as in the GUI
        before = [o.Name for o in doc.Objects]
        assert apply_scheme_in_active_document("A") is None
        assert "piece front: its boundary does not enclose a valid face" in common.last_error, common.last_error
        assert [o.Name for o in doc.Objects] == before  # undone


@pytest.mark.parametrize("scheme_name", ["A", "B", "C"])
def test_a_schemes_outlines_run_where_its_pieces_are_cut(scheme_name):
    from MTMWorkbench.cad.pieces import build_pieces, scheme_outlines
    from MTMWorkbench.core.schemes import as_scheme

    model = model_of(SAMPLE)
    outlines = scheme_outlines(model, scheme_name)
    pieces = build_pieces(model, scheme_name)
    assert set(outlines) == set(pieces)
    for piece in as_scheme(scheme_name).pieces:
        polylines = outlines[piece.name]
        assert len(polylines) == len(piece.stretches)
        for stretch, polyline, following in zip(piece.stretches, polylines, polylines[1:] + polylines[:1]):
            # each runs from its stretch's first landmark to its last, and the next goes on from there
            assert np.allclose(polyline[0], model.landmarks[stretch.start])
            assert np.allclose(polyline[-1], model.landmarks[stretch.end])
            assert np.allclose(polyline[-1], following[0])
        # round the piece as long as the cut face's outline (its edges fitted through the same lines)
        length = sum(np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in polylines)
        assert length == pytest.approx(pieces[piece.name]["face"].OuterWire.Length, abs=0.5)
