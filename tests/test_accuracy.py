"""The patterns of schemes A, B and C on every shared body, against the method's Tables 1-2."""

import pytest

from conftest import BODY_IDS, body_scan_path, freecad_available, prepared_body

pytestmark = [pytest.mark.freecad, pytest.mark.slow,
              pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


@pytest.fixture(scope="module", params=BODY_IDS)
def model(request):
    from MTMWorkbench.cad.torso_model import build_torso_model

    return build_torso_model(prepared_body(body_scan_path(request.param)))


@pytest.mark.parametrize("scheme", ["A", "B", "C"])
def test_pattern_areas_and_lines_within_the_methods_bounds(model, scheme):
    from MTMWorkbench.cad.flat_scheme import METHOD_BOUNDS_PCT, crossing_corners, flatten_scheme

    from MTMWorkbench.core.schemes import load_scheme
    from MTMWorkbench.cad.pipeline import scheme_report

    bounds = METHOD_BOUNDS_PCT[scheme]
    results = flatten_scheme(model, scheme)
    # the report's numbers (what report.json says) within the method's bounds too
    report = scheme_report("scan", load_scheme(scheme), {n: r.piece for n, r in results.items()}, results)
    surface = sum(p["area_surface_mm2"] for p in report["pieces"])
    pattern = sum(p["area_pattern_mm2"] for p in report["pieces"])
    assert 100.0 * abs(pattern - surface) / surface <= bounds["area"]
    for curve in report["curves"]:
        assert 100.0 * abs(curve["length_2d_mm"] / curve["length_3d_mm"] - 1.0) <= bounds["line"], curve
    for seam in report["seams"]:
        # both sides are one 3-D edge: flat, they must sew without easing (the report
        # flags a difference over 1 mm)
        assert abs(seam["length_a_mm"] - seam["length_b_mm"]) < 1.0, seam
    # Where seams cross (P1 of B and C: four pieces) the flattening keeps the body's
    # corners, so the sewn lines run on straight there (they made 196-199 degrees).
    crossing = crossing_corners({n: r.piece for n, r in results.items()})
    assert (scheme != "A") == bool(crossing)
    for junction in report["junctions"]:
        if junction["at"] in crossing:
            assert abs(junction["angle_deg"] - 180.0) <= 5.0, junction
    for name, result in results.items():
        flat, mesh = result.flat, result.mesh
        assert flat.flips == 0, name
        assert abs(100.0 * mesh.stats["area_error"]) < 0.05, name  # 3-D mesh vs surface
        assert abs(flat.area_error_pct) <= bounds["area"], name
        for line, (length_3d, length_2d) in result.lines.items():
            error = 100.0 * abs(length_2d - length_3d) / length_3d
            assert error <= bounds["line"], f"{name} {line}: {error:.2f} %"
