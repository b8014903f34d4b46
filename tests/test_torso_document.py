"""Torso surface, Landmarks and Feature line objects in a FreeCAD document."""

import textwrap

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available, prepared_body, reopen_in_freecadcmd

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


@pytest.fixture(scope="module")
def model_doc():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    from MTMWorkbench.cad.import_scan import add_torso_model, import_scan

    doc = FreeCAD.newDocument("TorsoDoc")
    _, sections = import_scan(str(SAMPLE), doc=doc)
    surface, landmarks, lines = add_torso_model(doc, sections)
    yield doc, sections, surface, landmarks, lines
    FreeCAD.closeDocument(doc.Name)


def test_the_document_chain_and_the_script_chain_give_one_torso(model_doc):
    """The document objects (GUI, ``run``) and build_torso_model (CLI, benchmarks) are one chain."""
    from MTMWorkbench.cad.landmark_objects import landmark_points
    from MTMWorkbench.cad.torso_model import build_torso_model
    from MTMWorkbench.cad.torso_sections import stack_of

    _, sections, surface, landmarks, lines = model_doc
    model = build_torso_model(prepared_body(SAMPLE))
    assert np.allclose(stack_of(sections).points, model.stack.points, atol=1e-3)  # JSON keeps 3 decimals
    assert surface.HalfArea.Value == pytest.approx(model.half_face.Area, rel=1e-6)
    placed = landmark_points(landmarks)
    assert set(placed) == set(model.landmarks)
    for name, point in model.landmarks.items():
        assert np.linalg.norm(placed[name] - point) < 0.01, name
    assert {line.LineName: line.Length.Value for line in lines} == pytest.approx(model.line_lengths(), rel=1e-6)


def test_surface_object(model_doc, tmp_path):
    import Part

    from MTMWorkbench.cad.torso_surface import export_step

    doc, sections, surface, _, _ = model_doc
    assert surface.HalfArea.Value == pytest.approx(surface.FullArea.Value / 2.0, rel=1e-3)  # OCC area quadrature
    assert surface.MedianDistance.Value < 2.0
    assert surface.MedianOutward.Value < 2.0
    # STEP round trip with the same area.
    path = tmp_path / "torso.step"
    export_step([surface.Shape], str(path))
    again = Part.Shape()
    again.read(str(path))
    assert again.Area == pytest.approx(surface.Shape.Area, rel=1e-6)
    # The surface follows the sections.
    before = surface.HalfArea.Value
    sections.Spacing = 12.0
    doc.recompute()
    assert "Invalid" not in surface.State
    assert surface.HalfArea.Value != before and surface.HalfArea.Value == pytest.approx(before, rel=0.01)
    sections.Spacing = 10.0
    doc.recompute()


def test_moving_a_landmark_moves_its_lines(model_doc):
    from MTMWorkbench.cad.landmark_objects import landmark_points, set_landmark

    doc, _, _, landmarks, lines = model_doc
    by_name = {line.LineName: line for line in lines}
    princess = by_name["P1-P2"].Length.Value
    shoulder = by_name["SNP-SP"].Length.Value
    bp = landmark_points(landmarks)["BP"]
    set_landmark(landmarks, "BP", bp + np.array([0.0, -4.0, 20.0]))
    doc.recompute()
    moved = landmark_points(landmarks)["BP"]
    assert moved[2] > bp[2] + 10.0
    assert by_name["P1-P2"].Length.Value != pytest.approx(princess, abs=0.5)
    assert by_name["SNP-SP"].Length.Value == pytest.approx(shoulder, abs=1e-6)
    start = np.array(by_name["P1-P2"].Shape.OrderedVertexes[0].Point)
    assert np.linalg.norm(start - landmark_points(landmarks)["P1"]) < 0.5
    landmarks.Given = {}
    doc.recompute()
    assert by_name["P1-P2"].Length.Value == pytest.approx(princess, abs=1e-6)


def test_a_landmark_move_recuts_only_the_lines_whose_landmarks_moved(model_doc, monkeypatch):
    import MTMWorkbench.cad.feature_line_objects as objects
    from MTMWorkbench.cad.landmark_objects import landmark_points, set_landmark

    doc, _, _, landmarks, lines = model_doc
    before = landmark_points(landmarks)
    lengths = {line.LineName: line.Length.Value for line in lines}
    cut = []
    real = objects.feature_line
    monkeypatch.setattr(objects, "feature_line", lambda geometry, rule, points: cut.append(rule["name"])
                        or real(geometry, rule, points))
    set_landmark(landmarks, "BP", before["BP"] + np.array([0.0, -4.0, 20.0]))
    doc.recompute()
    after = landmark_points(landmarks)
    moved = {n for n in after if np.linalg.norm(after[n] - before[n]) > 0}
    assert "BP" in moved and "SNP" not in moved
    through = {line.LineName for line in lines if objects._names_in(rule_of(line)) & moved}
    assert set(cut) == through and 0 < len(cut) < len(lines)  # the others are kept as they were
    assert all(line.Length.Value == lengths[line.LineName] for line in lines if line.LineName not in through)
    assert all("Invalid" not in line.State for line in lines)
    landmarks.Given = {}
    doc.recompute()
    assert {line.LineName: line.Length.Value for line in lines} == pytest.approx(lengths, abs=1e-9)


def rule_of(line):
    from MTMWorkbench.cad.feature_lines import load_line_rules

    return next(r for r in load_line_rules(line.Landmarks.RulesFile)["lines"] if r["name"] == line.LineName)


REOPEN = textwrap.dedent(
    """
    import json, FreeCAD
    doc = FreeCAD.openDocument({path!r})
    lines = [o for o in doc.Objects if o.Name.startswith("Line")]
    result = {{"proxies": all(o.Proxy is not None for o in lines + [doc.getObject("Landmarks")]),
               "saved": {{o.LineName: o.Length.Value for o in lines}}}}
    doc.getObject("TorsoSections").Spacing = 9.0
    doc.recompute()
    result["states"] = sorted({{s for o in doc.Objects for s in o.State}})
    result["after"] = {{o.LineName: o.Length.Value for o in lines}}
    with open({out!r}, "w") as f:
        json.dump(result, f)
    """
)


def test_document_reopens_and_recomputes_in_a_fresh_process(model_doc, tmp_path):
    doc = model_doc[0]
    result = reopen_in_freecadcmd(doc, tmp_path, REOPEN, "torso.FCStd")
    assert result["proxies"]
    assert "Invalid" not in result["states"] and "Touched" not in result["states"]
    from MTMWorkbench.cad.feature_lines import load_line_rules

    assert set(result["saved"]) == {rule["name"] for rule in load_line_rules()["lines"]}
    for name, length in result["saved"].items():
        assert result["after"][name] == pytest.approx(length, rel=0.03), name


def test_the_body_faces_freecads_front_view_and_keeps_body_frame_shapes(model_doc):
    """The body-frame objects sit in one Body container turned half round Z: their shapes
    stay body-frame mm (the subject faces +Y), and in the document the subject faces -Y,
    where FreeCAD's Front view looks from."""
    from MTMWorkbench.cad.body_container import body_container, to_body, world_box

    doc, sections, surface, landmarks, lines = model_doc
    body = body_container(doc, create=False)
    assert body is not None and body.Placement.Rotation.Angle == pytest.approx(np.pi)
    assert abs(body.Placement.Rotation.Axis.z) == pytest.approx(1.0)
    for obj in (doc.getObject("ScanPoints"), sections, surface, landmarks, *lines):
        assert obj.getParentGeoFeatureGroup() == body, obj.Label
    local, world = surface.Shape.optimalBoundingBox(False), world_box(surface)
    assert (world.XMin, world.XMax, world.YMin, world.YMax) == pytest.approx(
        (-local.XMax, -local.XMin, -local.YMax, -local.YMin), abs=1e-6)
    bp = dict(zip(landmarks.Names, landmarks.Points))["BP"]
    assert bp.y > 50.0  # body frame: the bust in front, +Y
    assert to_body(landmarks, body.Placement.multVec(bp)).isEqual(bp, 1e-9)


def test_the_landmarks_placed_ahead_in_a_worker_are_the_recompute_s(model_doc, monkeypatch):
    """The GUI places the landmarks in a worker (add_torso_model's run_jobs) while the
    window stays live: the same points, and the recompute does not place them again."""
    import MTMWorkbench.cad.landmark_objects as landmark_objects
    from MTMWorkbench.cad import precomputed
    from MTMWorkbench.cad.import_scan import add_torso_model
    from MTMWorkbench.cad.landmark_objects import landmark_points

    doc, sections, _, landmarks, _ = model_doc
    precomputed.discard()
    jobs, placed = [], []
    original = landmark_objects.place_landmarks

    def place(*args, **kwargs):
        placed.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(landmark_objects, "place_landmarks", place)
    before = {o.Name for o in doc.Objects}
    try:
        surface, ahead, lines = add_torso_model(doc, sections, run_jobs=lambda given: jobs.extend(given)
                                                or [job() for _, job in given])
        assert [label for label, _ in jobs] == [ahead.Label] and placed == [1]  # once, in the "worker"
        assert precomputed.pending() == 0 and "Invalid" not in ahead.State
        mine, theirs = landmark_points(ahead), landmark_points(landmarks)
        assert set(mine) == set(theirs) and all(np.array_equal(mine[n], theirs[n]) for n in mine)
    finally:
        for obj in list(doc.Objects):
            if obj.Name not in before:
                doc.removeObject(obj.Name)
