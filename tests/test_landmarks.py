"""Torso surface, landmarks and feature lines on every shared body."""

import json

import numpy as np
import pytest

from conftest import BODIES_DIR, BODY_IDS, SAMPLE, body_meta, body_scan_path, freecad_available, prepared_body, run_cli

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

#: Detected landmark vs the meta's approximate reference: max 3-D distance, mm. The meta
#: gives +-10 (SNP), +-20 (SP), +-15 (FNP, BNP) for its own estimates; our rules add their
#: own spread (see docs/landmarks.md). The population's bounds (tests/population_support.py)
#: are 20 mm and 15 mm at the waist; the shared bodies keep within 18 and 10.
TOLERANCE_MM = {
    "SNP": ("side_neck_point_right", 20.0),
    "SP": ("shoulder_point_right", 20.0),
    "FNP": ("front_neck_point", 20.0),
    "BNP": ("back_neck_point", 20.0),
    "SXP": ("armpit_right", 20.0),
    "BP": ("bust_point_right", 20.0),
    "FWP": ("waist_front", 10.0),
    "BWP": ("waist_back", 10.0),
    "SWP": ("waist_side_right", 10.0),
}

_MODELS = {}


def model_of(body_id, spacing=10.0):
    from MTMWorkbench.cad.torso_model import build_torso_model

    key = (body_id, spacing)
    if key not in _MODELS:
        _MODELS[key] = build_torso_model(prepared_body(body_scan_path(body_id)), spacing=spacing)
    return _MODELS[key]


@pytest.fixture(scope="module", params=BODY_IDS)
def body_id(request):
    return request.param


def test_landmarks_near_the_references(body_id):
    model = model_of(body_id)
    meta = body_meta(body_id)["ground_truth"]["landmarks"]
    frame = model.body.frame
    for name, (reference, tolerance) in TOLERANCE_MM.items():
        truth = frame.points_to_body(np.array([meta[reference]["xyz"]]))[0]
        error = np.linalg.norm(model.landmarks[name] - truth)
        assert error <= tolerance, f"{body_id} {name}: {error:.1f} mm from the reference"


#: The shared women (their true surfaces are in ../shared/bodies): our BP against the true
#: surface's most anterior point of the right bust, mm (3 and 3 mm; f01's was 15 mm off
#: when BP's level was searched within 40 mm of the girth's maximum only).
BUST_APEX_TOLERANCE_MM = {"f01_avg_young_female": 8.0, "f02_heavier_older_female": 8.0}


@pytest.mark.parametrize("woman", sorted(BUST_APEX_TOLERANCE_MM))
def test_bust_point_is_the_apex_of_the_true_bust(woman):
    # ISO 8559-1's bust point: the bust's most prominent point. The meta's own BP lies at its
    # girth's maximum, which can be the chest's peak under the arms, 20-45 mm above the apex
    # (docs/landmarks.md); the true surface tells which point the bust stands out at.
    from population_support import _truth_to_body

    from MTMWorkbench.core.readers import read_scan

    true_ply = BODIES_DIR / woman / f"{woman}_true.ply"
    if not true_ply.is_file():
        pytest.skip(f"no true surface for {woman}")
    meta = body_meta(woman)
    surface = read_scan(true_ply).points
    level = meta["ground_truth"]["landmarks"]["bust_point_right"]["xyz"][2]
    bust = surface[(surface[:, 0] > 10.0) & (surface[:, 0] < 160.0) & (np.abs(surface[:, 2] - level) < 60.0)]
    model = model_of(woman)
    apex = _truth_to_body(meta, model.body.frame, bust[np.argmax(bust[:, 1])])[0]
    assert np.linalg.norm(model.landmarks["BP"] - apex) <= BUST_APEX_TOLERANCE_MM[woman]


def test_landmarks_lie_on_the_surface_in_order(body_id):
    model = model_of(body_id)
    p = model.landmarks
    for name, point in p.items():
        projected, _ = model.geometry.project(point)
        assert np.linalg.norm(projected - point) < 0.05, name
    assert p["SNP"][2] > p["SP"][2] > p["SXP"][2] > p["BP"][2] > p["FWP"][2]
    # SWP is the flank's middle projected onto the surface, whose normal there tilts a little:
    # it may leave the waist's level by hundredths of a millimetre (0.03-0.05 on f01 and m01)
    assert p["FWP"][2] == pytest.approx(p["BWP"][2]) and abs(p["SWP"][2] - p["FWP"][2]) < 0.1
    assert p["FWP"][2] == pytest.approx(model.measurements.waist_height)
    assert p["BP"][1] > 0 > p["SBP"][1]  # bust in front, shoulder blade at the back
    for name in ("FNP", "BNP", "FWP", "BWP"):
        assert abs(p[name][0]) < 1e-6, name  # on the sagittal plane
    assert p["FNP"][1] > 0 > p["BNP"][1]
    assert p["SP"][0] > p["SNP"][0] > 0


def test_lines_start_and_end_at_their_landmarks(body_id):
    from MTMWorkbench.cad.feature_lines import load_line_rules

    model = model_of(body_id)
    rules = {r["name"]: r for r in load_line_rules()["lines"]}
    assert set(model.lines) == set(rules)
    for name, shape in model.lines.items():
        vertices = shape.OrderedVertexes if hasattr(shape, "OrderedVertexes") else shape.Vertexes
        start = np.array(vertices[0].Point)
        end = np.array(vertices[-1].Point)
        assert np.linalg.norm(start - model.landmarks[rules[name]["from"]]) < 0.5, name
        assert np.linalg.norm(end - model.landmarks[rules[name]["to"]]) < 0.5, name
        # The line lies on the torso surface and on the right half.
        for edge in shape.Edges:
            for t in np.linspace(edge.FirstParameter, edge.LastParameter, 7):
                q = np.array(edge.valueAt(t))
                assert np.linalg.norm(model.geometry.project(q)[0] - q) < 0.1, name
                assert q[0] > -0.5, name


def test_line_lengths_stable_under_section_spacing(body_id):
    coarse = model_of(body_id, 10.0).line_lengths()
    fine = model_of(body_id, 8.0).line_lengths()
    for name, length in coarse.items():
        change = abs(fine[name] - length) / length * 100.0
        assert change < 1.0, f"{body_id} {name}: {change:.2f} %"


def test_armholes_go_round_the_arm(body_id):
    import FreeCAD
    import Part

    model = model_of(body_id)
    p = model.landmarks
    for name, fold in (("SP-SXP-front", "FAP"), ("SP-SXP-back", "BAP")):
        shape = model.lines[name]
        assert shape.distToShape(Part.Vertex(FreeCAD.Vector(*p[fold])))[0] < 0.5, name
    assert p["FAP"][1] > p["SXP"][1] > p["BAP"][1]


def _tangent(shape, at, point, reach=0.5):
    """Unit direction of a line at its end ``at`` ("start" or "end") over its first (last)
    ``reach`` mm, pointing from start to end, and that end's distance to ``point``."""
    samples = np.array([tuple(q) for q in shape.discretize(Distance=0.05)])
    if at == "end":
        samples = samples[::-1]
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=1))])
    direction = samples[np.searchsorted(along, reach)] - samples[0]
    direction /= np.linalg.norm(direction)
    return (direction if at == "start" else -direction), float(np.linalg.norm(samples[0] - point))


def _turn_on_surface(model, corner, leaving, arriving):
    """Degrees a line turns at ``corner`` within the surface: the angle between the
    direction it arrives in and the one it leaves in, both in the surface's tangent plane
    there (the surface's own bend across a fold, such as where the neck meets the
    shoulders, turns the line out of that plane: the flattening does not see it)."""
    normal = model.geometry.normal(model.landmarks[corner])
    a = arriving - (arriving @ normal) * normal
    b = leaving - (leaving @ normal) * normal
    return float(np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))))


def test_neckline_and_armhole_are_smooth_and_square_to_the_centre(body_id):
    """The neckline (BNP, SNP, FNP) and the armhole (SP, FAP, SXP, BAP) are single smooth
    curves: the front and back lines run on at SNP, SP and SXP (the sewn seams' ends) and
    the neckline crosses the centre front and back square, as its mirror image continues it.
    Smooth, not a corner: the turn between the lines' first half millimetres is small and
    about half the turn between their first millimetres (a bend's turn grows with the reach;
    a corner's is its angle at any reach). The lines bend tightly at SNP (radii down to
    13 mm on f02) where the surface's neck meets its shoulders."""
    model = model_of(body_id)
    lines, p = model.lines, model.landmarks
    joins = [("SNP-FNP", "start", "SNP-BNP", "start", "SNP"), ("SP-SXP-front", "start", "SP-SXP-back", "start", "SP"),
             ("SP-SXP-back", "end", "SP-SXP-front", "end", "SXP")]
    for one, one_end, other, other_end, corner in joins:
        turns = []
        for reach in (0.5, 1.0):
            a, gap_a = _tangent(lines[one], one_end, p[corner], reach)
            b, gap_b = _tangent(lines[other], other_end, p[corner], reach)
            assert gap_a < 0.5 and gap_b < 0.5
            # both pointing away from the corner: the line runs on where they are opposite
            turns.append(_turn_on_surface(model, corner, a if one_end == "start" else -a,
                                          -b if other_end == "start" else b))
        assert turns[0] < 5.0 and turns[0] <= 0.7 * turns[1] + 0.5, f"{body_id} {corner}: turns {turns}"
    for line, centre in (("SNP-FNP", "FNP"), ("SNP-BNP", "BNP")):
        arriving, gap = _tangent(lines[line], "end", p[centre])
        assert gap < 0.5
        off_square = np.degrees(np.arcsin(np.clip(np.hypot(arriving[1], arriving[2]), 0.0, 1.0)))
        assert off_square < 2.0, f"{body_id} {centre}: {off_square:.1f} degrees off square to the centre line"


def test_centre_lines_and_waist_are_exact_curves(body_id):
    model = model_of(body_id)
    waist = model.lines["FWP-SWP"].Length + model.lines["BWP-SWP"].Length
    # Half the waist girth of the (hull) section at the waist level.
    assert waist == pytest.approx(model.measurements.waist_girth / 2.0, rel=0.01)
    front = model.lines["FNP-FWP"]
    assert front.Length >= model.landmarks["FNP"][2] - model.landmarks["FWP"][2]


def test_user_landmarks_override_detection(tmp_path):
    from MTMWorkbench.cad.torso_model import build_torso_model
    from MTMWorkbench.core.landmarks import write_landmarks

    body = prepared_body(SAMPLE)
    detected = model_of_sample = build_torso_model(body)
    _, (u, v) = detected.geometry.project(detected.landmarks["BP"])
    moved = detected.geometry.value(u + 0.06, v + 0.04)  # about 25 mm higher and to one side, on the surface
    path = tmp_path / "landmarks.json"
    write_landmarks(path, {"BP": moved}, body.frame)
    edited = build_torso_model(body, landmarks_file=str(path))
    assert np.linalg.norm(edited.landmarks["BP"] - moved) < 0.5
    assert edited.landmarks["BP"][2] > detected.landmarks["BP"][2] + 15.0
    assert edited.line_lengths()["P1-P2"] != pytest.approx(model_of_sample.line_lengths()["P1-P2"], abs=1.0)
    assert edited.line_lengths()["SNP-SP"] == pytest.approx(model_of_sample.line_lengths()["SNP-SP"], abs=1e-6)


def test_landmark_file_errors(tmp_path):
    from MTMWorkbench.cad.torso_model import build_torso_model
    from MTMWorkbench.errors import MTMError

    body = prepared_body(SAMPLE)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"XYZ": [0, 0, 0]}))
    with pytest.raises(MTMError, match="unknown landmark"):
        build_torso_model(body, landmarks_file=str(bad))
    bad.write_text(json.dumps({"BP": [0, 0, 5000]}))
    with pytest.raises(MTMError, match="off the torso surface"):
        build_torso_model(body, landmarks_file=str(bad))
    bad.write_text("{not json")
    with pytest.raises(MTMError, match="not valid JSON"):
        build_torso_model(body, landmarks_file=str(bad))


def test_measure_json_has_landmarks_and_lines(tmp_path):
    result = run_cli("measure", SAMPLE, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert {"SNP", "SP", "FNP", "BNP", "SXP", "SWP", "FWP", "BWP", "BP", "P1", "P2", "P3"} <= set(data["landmarks"])
    assert "P1-P2" in data["lines"] and data["lines"]["SNP-SP"] > 50.0
    # Landmarks come in the scan's own axes: the sample's file frame is its body frame
    # up to a translation, so heights above the floor match the measurements' levels.
    assert data["landmarks"]["FWP"][2] == pytest.approx(data["waist_height"] - 4.4, abs=6.0)
    # Round trip through the landmarks command and --landmarks.
    out = tmp_path / "lm.json"
    assert run_cli("landmarks", SAMPLE, "--out", out).returncode == 0
    again = run_cli("measure", SAMPLE, "--json", "--landmarks", out)
    assert again.returncode == 0, again.stderr
    lines = json.loads(again.stdout)["lines"]
    for name, length in data["lines"].items():
        assert lines[name] == pytest.approx(length, rel=0.01), name


def test_bad_landmark_file_in_the_cli(tmp_path):
    bad = tmp_path / "broken.json"
    bad.write_text("[1, 2")
    result = run_cli("measure", SAMPLE, "--landmarks", bad)
    assert result.returncode == 2
    assert "broken.json" in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
