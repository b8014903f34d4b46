"""The command line as a user runs it: outputs, JSON keys, and one-line errors on bad input."""

import gzip
import json

import numpy as np
import pytest

from conftest import SAMPLE, SAMPLE_META, freecad_available, prepared_body, run_cli


def assert_clean_failure(result, *words):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in lines[0], lines[0]


def test_info_json():
    result = run_cli("info", SAMPLE, "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    meta = json.loads(SAMPLE_META.read_text())
    assert info["format"] == "vrml"
    assert info["points"] == meta["files"]["scan_points_wrl"]["points"]
    assert info["faces"] == 0
    assert info["unit_detected"] == "mm" and info["up_axis_detected"] == "+Z" and info["front_axis_detected"] == "+Y"
    assert isinstance(info["warnings"], list)
    assert len(info["bbox_min"]) == 3


def test_measure_json_keys_and_values():
    result = run_cli("measure", SAMPLE, "--json")
    assert result.returncode == 0, result.stderr
    m = json.loads(result.stdout)
    for key in ("stature", "bust_girth", "waist_girth", "hip_girth", "bust_height", "waist_height",
                "hip_height", "neck_girth", "unit_detected", "up_axis_detected"):
        assert key in m
    truth = json.loads(SAMPLE_META.read_text())["ground_truth"]["measurements"]
    assert abs(m["bust_girth"] - truth["bust"]["girth_mm"]) <= 9.0


def test_measure_text():
    result = run_cli("measure", SAMPLE)
    assert result.returncode == 0, result.stderr
    assert "bust girth" in result.stdout and "mm" in result.stdout


def test_sections_writes_a_stack(tmp_path):
    out = tmp_path / "stack.json"
    result = run_cli("sections", SAMPLE, "--out", out, "--spacing", "20", "--samples", "64")
    assert result.returncode == 0, result.stderr
    stack = json.loads(out.read_text())
    points = np.array(stack["points_mm"])
    assert points.shape[1:] == (64, 3)
    steps = np.diff(stack["heights_mm"])
    assert steps.min() >= 10.0 and steps.max() <= 30.0
    assert np.mean(steps) == pytest.approx(20.0, abs=2.0)


@pytest.fixture(scope="module")
def sample_points():
    return prepared_body(SAMPLE).points


def write_xyz(path, points):
    np.savetxt(path, points, fmt="%.3f")
    return path


def test_truncated_vrml(tmp_path):
    text = gzip.open(SAMPLE, "rt").read()
    broken = tmp_path / "truncated.wrl"
    broken.write_text(text[: len(text) // 2])
    assert_clean_failure(run_cli("measure", broken), "truncated.wrl")


def test_empty_point_list(tmp_path):
    empty = tmp_path / "empty.wrl"
    empty.write_text("#VRML V2.0 utf8\nShape { geometry PointSet { coord Coordinate { point [ ] } } }\n")
    assert_clean_failure(run_cli("info", empty), "empty.wrl")


def test_binary_garbage(tmp_path):
    garbage = tmp_path / "garbage.ply"
    garbage.write_bytes(np.random.default_rng(3).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    assert_clean_failure(run_cli("measure", garbage), "garbage.ply")


def test_scan_without_torso(tmp_path, sample_points):
    head = write_xyz(tmp_path / "head.xyz", sample_points[sample_points[:, 2] > 1450.0])
    assert_clean_failure(run_cli("measure", head), "head.xyz")


def test_unreadable_unit(tmp_path, sample_points):
    giant = write_xyz(tmp_path / "giant.xyz", sample_points[::5] * 20.0)
    assert_clean_failure(run_cli("measure", giant), "giant.xyz", "unit")


def test_nan_points_are_dropped_with_a_warning(tmp_path, sample_points):
    points = sample_points[::2].copy()
    points[::1000] = np.nan
    path = tmp_path / "nans.xyz"
    np.savetxt(path, points, fmt="%.3f")
    result = run_cli("info", path, "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert info["points"] == len(points) - len(points[::1000])
    assert any("non-finite" in w for w in info["warnings"])


def test_failed_run_leaves_no_output(tmp_path, sample_points):
    head = write_xyz(tmp_path / "head.xyz", sample_points[sample_points[:, 2] > 1450.0])
    out = tmp_path / "stack.json"
    assert_clean_failure(run_cli("sections", head, "--out", out), "head.xyz")
    assert not out.exists()
    assert not list(tmp_path.glob(".tmp-*"))


def info_json(path):
    """``info --json`` of a file that parses: exit 0, the report."""
    result = run_cli("info", path, "--json")
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    return json.loads(result.stdout)


def assert_no_body(info, *words):
    """The report of a parsed file without a body: the reading, no interpretation, the reason."""
    assert info["body_found"] is False
    for key in ("unit_detected", "up_axis_detected", "front_axis_detected", "stature_mm", "to_body_frame",
                "sagittal_plane_file", "outliers"):
        assert info[key] is None, key
    reasons = [w for w in info["warnings"] if w.startswith("no body found: ")]
    assert len(reasons) == 1, info["warnings"]
    for word in words:
        assert word in reasons[0], reasons[0]


def test_info_reports_a_sparse_random_cloud(tmp_path):
    points = np.random.default_rng(5).uniform(-500.0, 500.0, (500, 3))
    info = info_json(write_xyz(tmp_path / "sparse.xyz", points))
    assert info["format"] == "xyz" and info["points"] == 500 and info["faces"] == 0
    np.testing.assert_allclose(info["bbox_min"], points.min(axis=0), atol=1e-3)
    np.testing.assert_allclose(info["bbox_max"], points.max(axis=0), atol=1e-3)
    assert_no_body(info, "500 points")
    text = run_cli("info", tmp_path / "sparse.xyz")
    assert text.returncode == 0
    assert "warning: no body found: " in text.stdout and "unit           unknown" in text.stdout


def test_info_reports_a_partial_body(tmp_path, sample_points):
    top = sample_points[sample_points[:, 2] > 0.7 * sample_points[:, 2].max()]
    info = info_json(write_xyz(tmp_path / "top.xyz", top))
    assert info["points"] == len(top)
    np.testing.assert_allclose(info["bbox_min"], top.min(axis=0), atol=1e-3)
    assert_no_body(info)


def test_info_reports_a_file_of_nan_points(tmp_path):
    path = tmp_path / "nan.wrl"
    path.write_text("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate {\n"
                    "  point [ nan 0 0, 1.#QNAN 1 1, -1.#IND 2 2, 0 inf 0 ] } coordIndex [ 0 1 2 -1 1 2 3 ] } }\n")
    info = info_json(path)
    assert (info["format"], info["points"], info["faces"]) == ("vrml", 0, 0)
    assert info["bbox_min"] is None and info["bbox_max"] is None
    assert "dropped 4 point(s) with non-finite coordinates" in info["warnings"]
    assert_no_body(info, "no points with finite coordinates (all 4 are NaN or infinite)")


def test_info_of_a_body_says_it_found_one():
    info = info_json(SAMPLE)
    assert info["body_found"] is True
    assert not any(w.startswith("no body found") for w in info["warnings"])
    assert 1600.0 < info["stature_mm"] < 1660.0


def test_runs_file_options_reach_the_pipeline(monkeypatch, tmp_path):
    """``run``'s options for the pattern files arrive in run_pipeline as given (the pipeline
    itself is tested with them in test_run): size, customer, DXF version, seam allowance
    by class (under a pattern maker's names too) and ease."""
    if not freecad_available():
        pytest.skip("FreeCAD not importable")
    from types import SimpleNamespace

    from MTMWorkbench.cad import pipeline
    from MTMWorkbench.cli import main
    from MTMWorkbench.defaults import EASE_MM, SEAM_ALLOWANCE_BY_CLASS_MM

    called = {}

    def recorder(scan, out, **options):
        called.update(options, scan=scan, out=out)
        return SimpleNamespace(seconds={}, schemes={})

    monkeypatch.setattr(pipeline, "run_pipeline", recorder)
    code = main(["run", str(SAMPLE), "--out", str(tmp_path / "out"), "--scheme", "A", "--size", "38",
                 "--customer", "A. Smith", "--dxf-version", "R2000", "--seam-allowance", "neck=5",
                 "--seam-allowance", "princess=9", "--ease", "bust=60"])
    assert code == 0
    assert (called["schemes"], called["size"], called["customer"], called["dxf_version"]) == (
        "A", "38", "A. Smith", "R2000")
    assert called["seam_allowance"] == {"neck": 5.0, "panel": 9.0}  # the other classes keep their defaults
    assert set(called["seam_allowance"]) < set(SEAM_ALLOWANCE_BY_CLASS_MM)
    assert called["ease"] == {**EASE_MM, "bust": 60.0}
