"""``diagnose SCAN --out DIR``: pictures of what each stage found, also when a stage fails."""

import io
import json

import numpy as np
import pytest
from matplotlib.image import imread

from conftest import SAMPLE, freecad_available, run_cli

PICTURES = ("front.png", "side.png", "back.png", "diagnosis.png")
ARM_ORANGE = (1.0, 0.498, 0.055)  # diagnosis.POINT_COLOURS[ARM]
LANDMARK_GOLD = (1.0, 0.831, 0.0)  # diagnosis.LANDMARK_COLOUR
OUTLIER_RED = (0.839, 0.153, 0.157)  # diagnosis.OUTLIER_COLOUR


def pixels_of(image, colour, tolerance=0.06):
    return int((np.abs(image[:, :, :3] - np.array(colour)).max(axis=2) < tolerance).sum())


def drawn_fraction(image):
    return float((image[:, :, :3].min(axis=2) < 0.95).mean())


@pytest.fixture(scope="module")
def cut_scan(tmp_path_factory):
    """The sample cut 80 mm below its armpits, as a point list in the file's own axes: no torso."""
    from MTMWorkbench.core.body import clean_and_orient, load_body
    from MTMWorkbench.core.readers import read_scan

    scan = read_scan(SAMPLE)
    _, frame, _ = clean_and_orient(scan)
    armpit = load_body(SAMPLE).levels.armpit_z
    raw = np.asarray(scan.points, dtype=float)
    path = tmp_path_factory.mktemp("cut") / "below-armpits.xyz"
    np.savetxt(path, raw[frame.points_to_body(raw)[:, 2] < armpit - 80.0], fmt="%.3f")
    return path


@pytest.mark.freecad
@pytest.mark.slow
@pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable (the landmarks stage needs it)")
def test_the_sample_passes_every_stage_and_gets_four_pictures(tmp_path):
    out = tmp_path / "diag"
    run = run_cli("diagnose", SAMPLE, "--out", out)
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
    assert sorted(run.stdout.split()) == sorted(str(out / name) for name in PICTURES)
    images = {name: imread(out / name) for name in PICTURES}
    for name, image in images.items():
        height, width = image.shape[:2]
        assert 1200 <= height <= 2400 and 800 <= width <= 4000, (name, image.shape)
        assert drawn_fraction(image) > 0.05, name
        assert pixels_of(image, LANDMARK_GOLD) > 200, f"{name}: no landmarks drawn"
        assert pixels_of(image, OUTLIER_RED) > 50, f"{name}: no outliers drawn"
    for name in ("front.png", "back.png", "diagnosis.png"):
        assert pixels_of(images[name], ARM_ORANGE) > 5000, f"{name}: no arm points drawn"
    side_by_side = images["diagnosis.png"].shape[1]
    assert side_by_side > max(images[n].shape[1] for n in ("front.png", "back.png"))


def test_a_scan_without_armpits_still_gets_its_pictures_and_exit_2(tmp_path, cut_scan):
    out = tmp_path / "diag"
    run = run_cli("diagnose", cut_scan, "--out", out, "--unit", "mm", "--json")
    assert run.returncode == 2
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: levels: "), run.stderr
    assert "Traceback" not in run.stderr
    summary = json.loads(run.stdout)
    assert summary["passed"] == ["read", "clean"] and summary["failed"] == "levels"
    for name in PICTURES:
        image = imread(out / name)
        assert image.shape[0] >= 1000 and drawn_fraction(image) > 0.03, name
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")], "staging folder left behind"


def test_a_broken_file_is_one_line_and_no_folder(tmp_path):
    broken = tmp_path / "broken.wrl"
    broken.write_text("#VRML V2.0 utf8\nShape { geometry PointSet { coord Coordinate { point [ 1 2 ")
    out = tmp_path / "diag"
    run = run_cli("diagnose", broken, "--out", out)
    assert run.returncode == 2
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: read: ") and "broken.wrl" in lines[0], run.stderr
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["broken.wrl"]


def test_an_output_path_in_the_way_is_one_line(tmp_path, cut_scan):
    in_the_way = tmp_path / "diag"
    in_the_way.write_text("not a folder")
    run = run_cli("diagnose", cut_scan, "--out", in_the_way)
    assert run.returncode == 2
    assert len(run.stderr.splitlines()) == 1 and "cannot make the output folder" in run.stderr, run.stderr
    assert in_the_way.read_text() == "not a folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["diag"]


def test_stages_before_the_failure_are_kept(cut_scan):
    from MTMWorkbench.diagnosis import diagnose

    d = diagnose(cut_scan)
    assert d.passed == ["read", "clean"] and d.failed == "levels" and not d.ok
    assert "\n" not in d.error and str(cut_scan) in d.error
    assert d.oriented and len(d.points) > 50_000 and d.n_outliers == len(d.outliers)
    assert d.measurements is None and d.stack is None and not d.landmarks


def test_arm_points_lie_beside_the_torso_below_the_armpits(sample_body):
    from MTMWorkbench.diagnosis import ARM, TORSO, diagnosis_of

    d = diagnosis_of(sample_body)
    classes = d.classes()
    levels = sample_body.levels
    points = d.points
    assert (classes == TORSO).sum() > 20_000 and (classes == ARM).sum() > 10_000
    assert not (points[classes != 0, 2] < levels.crotch_z - 1.0).any(), "legs are neither torso nor arm"
    band = np.abs(points[:, 2] - (levels.armpit_z - 100.0)) < 10.0
    for side, sign in (("right", 1.0), ("left", -1.0)):
        lateral = points[:, 0] * sign
        arm, torso = band & (classes == ARM) & (lateral > 0), band & (classes == TORSO) & (lateral > 0)
        assert arm.any() and torso.any(), side
        assert lateral[arm].min() > lateral[torso].max(), f"{side} arm points overlap the torso"


def test_the_runs_picture_draws_sections_and_landmarks(sample_body):
    from MTMWorkbench.cad.pipeline import FILES
    from MTMWorkbench.core.sections import torso_sections
    from MTMWorkbench.diagnosis import diagnosis_of, diagnosis_png, level_lines

    assert "diagnosis.png" in FILES
    stack = torso_sections(sample_body)
    levels = sample_body.levels
    landmarks = {"SP": levels.shoulder["right"], "SXP": levels.armpit["right"], "SNP": levels.side_neck["right"]}
    d = diagnosis_of(sample_body, stack, landmarks)
    assert d.ok and d.passed[-1] == "landmarks"
    kinds = [kind for kind, _, _ in level_lines(d)]
    assert kinds == ["stature", "neck", "armpit", "bust", "waist", "hip", "crotch"]
    data = diagnosis_png(d)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    image = imread(io.BytesIO(data))
    assert pixels_of(image, LANDMARK_GOLD) > 100
    assert pixels_of(image, (0.122, 0.467, 0.706)) > 500, "no section outlines"


def test_dots_cover_the_pixels_within_their_radius_near_over_far():
    from MTMWorkbench.diagnosis import splat_points

    # a 10 x 8 mm image at 1 px/mm: pixel (row i, column j) is centred at (j + 0.5, 7.5 - i) mm
    points = np.array([[2.5, 5.5], [2.5, 5.5], [3.2, 5.9], [7.5, 1.5], [7.5, 1.5], [50.0, 50.0]])
    depth = np.array([0.0, 1.0, -1.0, 2.0, 2.0, 9.0])
    shown = splat_points(points, depth, (0.0, 10.0, 0.0, 8.0), 10, 8, radius=1.0)
    assert shown.shape == (8, 10)
    # point 1 lies nearer than 0 on the same spot and than 2 (0.8 mm off): it covers its own
    # pixel and the four whose centres are 1 mm away, not the diagonal ones (1.41 mm); of
    # point 2's four pixels only the one point 1 does not reach shows it
    assert (shown[1:4, 1:4] == [[-1, 1, 2], [1, 1, 1], [-1, 1, -1]]).all()
    assert (shown[5:8, 6:9] == [[-1, 4, -1], [4, 4, 4], [-1, 4, -1]]).all()  # equal depths: the later
    assert (shown >= 0).sum() == 5 + 1 + 5  # the point off the image draws nothing
    assert (splat_points(points[:1], depth[:1], (0.0, 10.0, 0.0, 8.0), 10, 8, radius=0.3) >= 0).sum() == 1
