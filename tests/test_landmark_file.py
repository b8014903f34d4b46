"""Landmarks given by hand: where an automatic step cannot decide, ``landmarks SCAN --out
L.json`` writes what it found and lists what it could not, and one edit of that file gets
the run through with ``--landmarks L.json`` (issue 11, item 7)."""

import json
import re

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available, prepared_body, run_cli

needs_freecad = pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")

HOW = "landmarks SCAN --out L.json, edit, --landmarks L.json"


@pytest.fixture(scope="module")
def true_landmarks(tmp_path_factory):
    """The unmodified sample's landmark file, as ``landmarks`` writes it."""
    path = tmp_path_factory.mktemp("true") / "true.json"
    result = run_cli("landmarks", SAMPLE, "--out", path)
    assert result.returncode == 0, result.stderr
    return json.loads(path.read_text())


@pytest.fixture(scope="module")
def armless_scan(tmp_path_factory):
    """The sample with both arms cut off (between the crotch and 30 mm below the shoulder
    points, everything lateral of the arm cut; cut off only below the armpits, the arm's
    root still gives the armpit): no arm gap, so no armpit is found.
    Written in the sample's own axes, so the sample's landmark file applies to it."""
    from MTMWorkbench.core.readers import read_scan

    body = prepared_body(SAMPLE)
    raw = np.asarray(read_scan(SAMPLE).points, dtype=float)
    points = body.frame.points_to_body(raw)
    keep = np.ones(len(points), dtype=bool)
    for side, sign in (("right", 1.0), ("left", -1.0)):
        armpit = body.levels.shoulder[side][2] - 30.0  # the whole arm: its root too gives an armpit
        below = (points[:, 2] < armpit) & (points[:, 2] > body.levels.crotch_z)
        cut = body.levels.arm_cut[side]
        keep &= ~(below & (points[:, 0] * sign > np.interp(points[:, 2], cut[:, 0], cut[:, 1])))
    path = tmp_path_factory.mktemp("armless") / "armless.xyz"
    np.savetxt(path, raw[keep], fmt="%.3f")
    return path


def test_an_undecided_armpit_is_named_with_how_to_give_it(armless_scan):
    result = run_cli("measure", armless_scan)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert re.search(r"no (right|left) armpit found", lines[0]) and f"give SXP in a landmark file: {HOW}" in lines[0]


@needs_freecad
@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="with the arms cut off up to the shoulders the armholes go too, and the run stops at the "
                          "B2-D4 line (naming B2 and D4); cut off only below the armpits, the arm's root gives the "
                          "armpit: the round trip needs a scan whose arms lie against the torso")
def test_one_edit_of_the_listed_armpit_gets_the_run_through(tmp_path, armless_scan, true_landmarks):
    out = tmp_path / "L.json"
    result = run_cli("landmarks", armless_scan, "--out", out)
    assert result.returncode == 2, result.stderr
    written = json.loads(out.read_text())
    assert "SXP" in written["missing"] and re.search(r"no (right|left) armpit found", written["missing"]["SXP"])
    assert written["how"].startswith("add the missing landmarks as [x, y, z]")
    # What body preparation found before it stopped: the crotch level.
    assert set(written["landmarks"]) == {"CROTCH"}
    assert written["landmarks"]["CROTCH"][2] == pytest.approx(true_landmarks["landmarks"]["CROTCH"][2], abs=10.0)
    assert re.search(r"missing SXP: no (right|left) armpit found", result.stdout)
    assert "Traceback" not in result.stderr and result.stderr.strip().splitlines()[-1].startswith("error:")
    # The one edit: the armpit, read off the whole scan.
    written["landmarks"]["SXP"] = true_landmarks["landmarks"]["SXP"]
    out.write_text(json.dumps(written, indent=1))

    measured = run_cli("measure", armless_scan, "--json", "--landmarks", out)
    assert measured.returncode == 0, measured.stderr
    data = json.loads(measured.stdout)
    sxp = np.array(true_landmarks["landmarks"]["SXP"])
    assert np.linalg.norm(np.array(data["landmarks"]["SXP"]) - sxp) < 1.0
    # The levels are the given armpit's and the crotch the file kept.
    assert data["armpit_height"] - data["crotch_height"] == pytest.approx(
        sxp[2] - written["landmarks"]["CROTCH"][2], abs=0.5)
    again = tmp_path / "L2.json"
    found = run_cli("landmarks", armless_scan, "--landmarks", out, "--out", again)
    assert found.returncode == 0, found.stderr
    complete = json.loads(again.read_text())
    assert complete["missing"] == {} and set(complete["landmarks"]) == set(true_landmarks["landmarks"])
    for name in ("SP", "SNP", "BP", "FWP"):  # found again on the armless scan, near the whole one's
        assert np.linalg.norm(np.subtract(complete["landmarks"][name], true_landmarks["landmarks"][name])) < 15.0


@needs_freecad
def test_a_failing_construction_landmark_is_listed_and_the_others_written(tmp_path, monkeypatch, true_landmarks):
    from MTMWorkbench.cad import feature_lines
    from MTMWorkbench.cli import main
    from MTMWorkbench.core.landmarks import LANDMARKS
    from MTMWorkbench.errors import GeometryError

    construct = feature_lines._construct

    def failing(geometry, key, rule, points, rules):
        if key == "FAP":
            raise GeometryError(f"landmark {key}", "its plane does not pass between SXP and SP")
        return construct(geometry, key, rule, points, rules)

    monkeypatch.setattr(feature_lines, "_construct", failing)
    out = tmp_path / "L.json"
    assert main(["landmarks", str(SAMPLE), "--out", str(out)]) == 2
    written = json.loads(out.read_text())
    reason = written["missing"]["FAP"]
    assert "its plane does not pass between SXP and SP" in reason and f"give FAP in a landmark file: {HOW}" in reason
    assert written["missing"]["C2"] == "not built: needs FAP"  # halfway between FAP and SXP
    # the armhole is one loop through both fold points: B2, halfway along its back, waits too
    assert written["missing"]["B2"] == "not built: needs FAP"
    assert set(written["missing"]) == {"FAP", "C2", "B2"}  # lines waiting for FAP are not listed
    assert set(written["landmarks"]) == set(LANDMARKS) - {"FAP", "C2", "B2"}
    for name, point in written["landmarks"].items():
        assert point == pytest.approx(true_landmarks["landmarks"][name], abs=0.01), name

    # Without the partial file, the same failure stops the model, naming FAP and how to give it.
    from MTMWorkbench.cad.torso_model import build_torso_model

    with pytest.raises(GeometryError, match=r"landmark FAP: its plane .*\(give FAP in a landmark file"):
        build_torso_model(prepared_body(SAMPLE))
    model = build_torso_model(prepared_body(SAMPLE), partial=True)
    assert model.missing["line SP-SXP-front"] == "not built: needs FAP"
    assert model.missing["line SP-SXP-back"] == "not built: needs FAP"  # one loop through both fold points
    assert "SP-SXP-front" not in model.lines and "SP-SXP-back" not in model.lines and "SNP-SP" in model.lines


def test_missing_and_how_round_trip_through_read_landmarks(tmp_path, sample_body):
    from MTMWorkbench.core.landmarks import read_landmarks, write_landmarks

    frame = sample_body.frame
    points = {"SNP": np.array([60.0, -64.0, 1391.0]), "CROTCH": np.array([0.0, 0.0, 766.0])}
    path = tmp_path / "L.json"
    write_landmarks(path, points, frame, source="scan.wrl", missing={"SXP": "no right armpit found: why"})
    data = json.loads(path.read_text())
    assert data["missing"] == {"SXP": "no right armpit found: why"}
    assert data["how"] == ("add the missing landmarks as [x, y, z] in mm, scan axes, and pass this file back "
                           "with --landmarks")
    back = read_landmarks(path, frame)
    assert set(back) == {"SNP", "CROTCH"}
    for name, point in points.items():
        assert back[name] == pytest.approx(point, abs=1e-3)
    # The plain form {name: [x, y, z]} with the same keys.
    path.write_text(json.dumps({"SNP": data["landmarks"]["SNP"], "missing": {"SP": "why"}, "how": data["how"]}))
    back = read_landmarks(path, frame)
    assert set(back) == {"SNP"} and back["SNP"] == pytest.approx(points["SNP"], abs=1e-3)
    # Nothing missing: an empty list.
    write_landmarks(path, points, frame, missing={})
    assert json.loads(path.read_text())["missing"] == {}


def test_crotch_given_by_hand_moves_the_crotch_level(tmp_path, sample_body):
    from MTMWorkbench.core.body import body_from_points, load_body
    from MTMWorkbench.core.landmarks import write_landmarks

    detected = sample_body.levels
    crotch = np.array([0.0, 0.0, detected.crotch_z + 30.0])
    body = body_from_points(sample_body.points, sample_body.frame, "sample", given={"CROTCH": crotch})
    assert body.levels.crotch_z == pytest.approx(detected.crotch_z + 30.0)
    assert body.given["CROTCH"][2] == pytest.approx(crotch[2])
    assert body.levels.armpit_z == pytest.approx(detected.armpit_z, abs=1.0)
    # Through a landmark file in the scan's axes, as the command line reads it.
    path = tmp_path / "crotch.json"
    write_landmarks(path, {"CROTCH": np.array([0.0, 0.0, detected.crotch_z - 25.0])}, sample_body.frame)
    assert load_body(SAMPLE, landmarks_file=path).levels.crotch_z == pytest.approx(detected.crotch_z - 25.0)


def test_given_levels_that_contradict_each_other_name_both(sample_body):
    from MTMWorkbench.core.body import body_from_points
    from MTMWorkbench.errors import LevelsNotFound

    levels = sample_body.levels
    outside = levels.armpit["right"] + np.array([60.0, 0.0, 0.0])  # beyond the shoulder point
    with pytest.raises(LevelsNotFound) as caught:
        body_from_points(sample_body.points, sample_body.frame, "sample", given={"SXP": outside})
    error = caught.value
    assert "the right armpit (|x| " in error.problem and "lies outside the right shoulder point" in error.problem
    assert f"give or correct SXP and SP in a landmark file: {HOW}" in error.problem
    assert set(error.missing) == {"SXP", "SP"} and "CROTCH" in error.found and "SNP" in error.found
    assert error.frame is sample_body.frame
    crotch = np.array([0.0, 0.0, levels.armpit_z + 20.0])
    with pytest.raises(LevelsNotFound, match="the crotch .* is not below the armpits"):
        body_from_points(sample_body.points, sample_body.frame, "sample",
                         given={"CROTCH": crotch, "SXP": levels.armpit["right"]})


def test_a_landmark_file_of_the_found_levels_gives_them_back(tmp_path, sample_body, true_landmarks):
    """The file ``landmarks`` writes holds the surface landmarks, a few mm from the levels'
    points; passed back, it gives the levels it was found with."""
    from MTMWorkbench.core.body import load_body

    path = tmp_path / "true.json"
    path.write_text(json.dumps(true_landmarks))
    given = load_body(SAMPLE, landmarks_file=path)
    assert set(given.given) == {"CROTCH", "SXP", "SP", "SNP"}
    for name in ("armpit", "shoulder", "side_neck"):
        assert getattr(given.levels, name)["right"] == pytest.approx(getattr(sample_body.levels, name)["right"])
    assert given.levels.crotch_z == pytest.approx(sample_body.levels.crotch_z, abs=1e-3)
    assert given.levels.neck_top_z == pytest.approx(sample_body.levels.neck_top_z)
    # Moved by hand, the shoulder point moves the arm's cut: the landmark lies 5 mm inside it.
    moved = json.loads(json.dumps(true_landmarks))
    moved["landmarks"]["SP"][2] += 12.0
    path.write_text(json.dumps(moved))
    shoulder = load_body(SAMPLE, landmarks_file=path).levels.shoulder["right"]
    assert shoulder[2] == pytest.approx(sample_body.levels.shoulder["right"][2] + 12.0, abs=4.0)
