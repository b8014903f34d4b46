"""``python3 -m MTMWorkbench mesh``: the half torso of the sample scan as an OBJ file."""

import json

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available, run_cli

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


def test_mesh_writes_one_obj_per_piece_and_reports_its_quality(tmp_path):
    from MTMWorkbench.core.meshing.quality import min_angles, triangle_areas
    from MTMWorkbench.core.readers.obj import read_obj

    out = tmp_path / "pieces"
    run = run_cli("mesh", SAMPLE, "--out", out, "--h", "12", "--size", "uniform", "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert [p["name"] for p in report["pieces"]] == ["half-torso"]
    piece = report["pieces"][0]
    assert sorted(p.name for p in out.iterdir()) == ["half-torso.obj"]
    mesh = read_obj(out / "half-torso.obj")
    assert len(mesh.faces) == piece["triangles"] and len(mesh.points) == piece["vertices"]
    assert triangle_areas(mesh.points, mesh.faces).sum() == pytest.approx(piece["mesh_area_mm2"], rel=1e-12)
    angles = min_angles(mesh.points, mesh.faces)
    assert angles.min() == pytest.approx(piece["min_angle_deg"], abs=1e-6) and angles.min() >= 20.0
    assert np.mean(angles >= 30.0) >= 0.95
    assert piece["area_error_pct"] == pytest.approx(
        100.0 * (piece["mesh_area_mm2"] / piece["face_area_mm2"] - 1), rel=1e-9)
    assert -1.0 < piece["area_error_pct"] < 0
    # a half torso of an adult: about 0.2 m^2 to 0.3 m^2; edges near 12 mm
    assert 1.5e5 < piece["face_area_mm2"] < 3.5e5
    equilateral = np.sqrt(3) / 4 * 12.0 ** 2
    assert 0.8 < piece["face_area_mm2"] / equilateral / piece["triangles"] < 1.25

    text = run_cli("mesh", SAMPLE, "--out", out, "--h", "12", "--size", "uniform")
    assert text.returncode == 0 and "half-torso.obj: " in text.stdout and "area error" in text.stdout


def test_scheme_pieces_mesh_and_conform_along_seams(tmp_path):
    from MTMWorkbench.core.readers import read_scan

    out = tmp_path / "B"
    run = run_cli("mesh", SAMPLE, "--out", out, "--scheme", "B", "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    names = [p["name"] for p in report["pieces"]]
    assert names == ["front-centre", "front-side", "back-centre", "back-side"]
    for piece in report["pieces"]:
        assert piece["min_angle_deg"] >= 20.0, piece["name"]
        assert piece["percent_min_angle_30"] >= 95.0, piece["name"]
        assert abs(piece["area_error_pct"]) < 0.05, piece["name"]
    # Neighbours share their seam nodes exactly: the princess seam between the two fronts.
    centre = {tuple(p) for p in np.round(read_scan(out / "front-centre.obj").points, 6)}
    side = {tuple(p) for p in np.round(read_scan(out / "front-side.obj").points, 6)}
    assert len(centre & side) >= 30
    unknown = run_cli("mesh", SAMPLE, "--out", tmp_path / "Z", "--scheme", "Z")
    assert unknown.returncode == 2 and "no scheme 'Z'" in unknown.stderr
    assert not (tmp_path / "Z").exists()


def test_bad_inputs_are_one_line_errors(tmp_path):
    missing = run_cli("mesh", tmp_path / "nothing.wrl", "--out", tmp_path / "pieces")
    assert missing.returncode == 2 and len(missing.stderr.strip().splitlines()) == 1
    assert "nothing.wrl" in missing.stderr
    zero = run_cli("mesh", SAMPLE, "--out", tmp_path / "pieces", "--h", "0")
    assert zero.returncode == 2 and "positive" in zero.stderr and "Traceback" not in zero.stderr
