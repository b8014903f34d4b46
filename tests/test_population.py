"""Every population and shared body, from its point file and its scanner mesh, through the
whole run, against its ground truth (issue 11's "What must hold" 1-3).

Each case (one scan file) is computed once per session, in a child process with a time limit
(``population_support.evaluate_in_subprocess``, the function ``bench/population.py`` uses);
the tests below share its dict. The tolerances are ``population_support``'s tables, the ones
``docs/accuracy.md`` states.
"""

import json
import os
import pathlib
import time
import warnings

import numpy as np
import pytest

import population_support as ps
from conftest import SHARED, freecad_available

POPULATION = SHARED / "bodies-population"
CASES = ps.population_cases(POPULATION, SHARED / "bodies") if POPULATION.is_dir() else []


def population_test(test):
    """The marks of a test that runs the population (all but the last test here)."""
    for mark in (pytest.mark.freecad, pytest.mark.slow,
                 pytest.mark.skipif(not POPULATION.is_dir(), reason=f"no population bodies in {POPULATION}"),
                 pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")):
        test = mark(test)
    return test


#: Seconds from the first case on after which no further case starts: the ones left are
#: skipped, named (keeps CI's 90 minutes whole on a slow machine, or if something makes every
#: body hang until its own time limit; how fast a case runs is bench/'s business, not a test's).
BUDGET_S = float(os.environ.get("MTM_POPULATION_BUDGET_S", 35 * 60))
#: Cases run side by side (each in its own process): the stages before the schemes run on
#: one core, so two cases keep two cores busy.
JOBS = max(1, int(os.environ.get("MTM_POPULATION_JOBS", min(2, os.cpu_count() or 1))))

_POOL = []
_FUTURES = {}
_STARTED = []
NOT_RUN = "not run: the population tests' {:.0f} s budget was spent before it could start"


def _evaluate(case):
    if time.perf_counter() - _STARTED[0] > BUDGET_S:
        return dict(case, stage="load", error=NOT_RUN.format(BUDGET_S), schemes={}, not_run=True)
    return ps.evaluate_in_subprocess(case)


def _start(cases):
    """``cases`` queued at once, in order, ``JOBS`` at a time."""
    import concurrent.futures

    if not _POOL:
        _STARTED.append(time.perf_counter())
        _POOL.append(concurrent.futures.ThreadPoolExecutor(JOBS, thread_name_prefix="population"))
    for case in cases:
        if case["id"] not in _FUTURES:
            _FUTURES[case["id"]] = _POOL[0].submit(_evaluate, case)


def stop_the_rest():
    """Cancel the cases not yet started (pytest stopped early: -x, Ctrl-C)."""
    for pool in _POOL:
        pool.shutdown(wait=False, cancel_futures=True)


def result_of(case):
    _start([case])
    return _FUTURES[case["id"]].result()


def _run_or_skip(case):
    result = result_of(case)
    if result.get("not_run"):
        pytest.skip(f"{case['id']}: {result['error']}")
    return result


@pytest.fixture(scope="session", params=CASES, ids=[c["id"] for c in CASES])
def result(request):
    if not _POOL:  # the cases this session's tests use, all queued before the first is awaited
        request.session.config.add_cleanup(stop_the_rest)
        _start(item.callspec.params["result"] for item in request.session.items
               if "result" in getattr(getattr(item, "callspec", None), "params", {}))
    return _run_or_skip(request.param)


def _reached(result, stage):
    """Fail the test unless the case got past ``stage`` (a known early stop: xfail)."""
    if ps.STAGES.index(result["stage"]) <= ps.STAGES.index(stage):
        stopped = f"{result['id']}: stopped at {result['stage']}: {result.get('error')}"
        if "stage" in KNOWN_FAILURES.get(result["id"], {}):
            pytest.xfail(f"known: {stopped}")
        pytest.fail(stopped, pytrace=False)


#: Checks known to fail, case id -> {group: what fails}: written down, not hidden. A known
#: failure that passes only warns (a value just past its bound may land on either side of it
#: on another machine); `bench/population.py --known` rewrites the list.
KNOWN_FAILURES = json.loads((pathlib.Path(__file__).with_name("population_known_failures.json")).read_text())


def _assert_checks(result, *groups):
    failed = ps.failures(result, groups)
    known = {g: why for g, why in KNOWN_FAILURES.get(result["id"], {}).items() if g in groups}
    if known and failed:
        pytest.xfail(f"{result['id']}: known: " + "; ".join(failed))
    if known:
        warnings.warn(f"{result['id']}: {', '.join(known)} now pass: take them out of "
                      f"tests/population_known_failures.json")
    if failed:
        pytest.fail(f"{result['id']}: " + "; ".join(failed), pytrace=False)


@population_test
def test_every_scheme_writes_every_file(result):
    _reached(result, "run")
    _assert_checks(result, "files")


@population_test
def test_stature_and_levels(result):
    _reached(result, "measure")
    _assert_checks(result, "stature", "levels")


@population_test
def test_girths_within_iso_20685(result):
    _reached(result, "measure")
    _assert_checks(result, "girths")


@population_test
def test_landmarks_within_their_tolerance(result):
    _reached(result, "landmarks")
    _assert_checks(result, "landmarks")


@population_test
def test_landmarks_and_levels_in_order(result):
    _reached(result, "landmarks")
    _assert_checks(result, "order")


@population_test
def test_methods_bounds_and_seams_on_every_scheme(result):
    _reached(result, "run")
    _assert_checks(result, "bounds")


@population_test
def test_median_girth_errors_over_the_population():
    results = [r for r in map(result_of, CASES) if not r.get("not_run")]
    tolerance = ps.TOLERANCE_MM["median_girth"][0]
    for girth, (median, count) in ps.median_abs_girth_errors(results).items():
        assert count, f"no case measured its {girth} girth"
        assert median <= tolerance, f"median |{girth} girth error| {median:.1f} mm over {count} cases"


def test_checks_and_verdict_of_a_made_up_result():
    """The report's logic on a result that needs no scan: one girth and one seam out."""
    landmarks = {name: {"point": point, "error_mm": 1.0} for name, point in {
        "SNP": [70, 0, 1400], "SP": [180, 0, 1350], "SXP": [150, 0, 1250], "BP": [90, 100, 1200],
        "FNP": [0, 60, 1380], "BNP": [0, -60, 1420], "FWP": [0, 60, 1050], "BWP": [0, -80, 1050],
        "SWP": [130, -10, 1050]}.items()}
    measured = {"crotch_height": 760, "hip_height": 840, "waist_height": 1050, "bust_height": 1200,
                "armpit_height": 1250, "neck_height": 1400, "stature": 1630}
    scheme = {"missing": [], "bounds": {"area": 0.5, "line": 3.1}, "worst_area_pct": 0.02, "worst_area_piece": "back",
              "worst_line_pct": 0.02, "worst_line": "back SP-SXP-back", "worst_seam_mm": 0.01, "worst_seam": "side"}
    result = {"id": "x-points", "stage": "done", "error": None, "landmarks": landmarks, "measured": measured,
              "levels": {"armpit": {"right": [150, 0, 1250]}, "shoulder": {"right": [180, 0, 1350]}},
              "errors_mm": {"stature": 2.0, "crotch": 3.0, "armpit": -4.0, "bust": 1.0, "waist": -9.5, "hip": 0.0},
              "schemes": {name: dict(scheme) for name in ps.SCHEMES}, "comparison_written": True}
    result["schemes"]["B"]["worst_seam_mm"] = 1.2
    assert ps.verdict(result) == "FAIL: waist, B seam"
    assert ps.failures(result, ["girths"]) == ["waist girth -9.5 mm (<= 9)"]
    result["landmarks"]["SXP"]["point"] = [200, 0, 1250]  # 20 mm outside, 100 mm below: a sloping shoulder
    assert "armpit inside the shoulder point" not in ps.verdict(result)
    result["landmarks"]["SXP"]["point"] = [210, 0, 1250]  # 30 mm outside
    assert "armpit inside the shoulder point or a little outside" in ps.verdict(result)
    assert ps.verdict(dict(result, stage="landmarks", schemes={})).startswith("FAIL: stage landmarks")


def test_landmark_errors_after_a_rigid_alignment_of_made_up_points():
    """A rotated and moved copy of the truth aligns back exactly; one point moved by 5 mm
    along x shows about that much, shared out by the least squares."""
    truth = np.array([[70, -40, 1400], [180, -30, 1350], [150, -20, 1250], [90, 100, 1200], [0, 60, 1380]], float)
    names = ["SNP", "SP", "SXP", "BP", "FNP"]
    angle = np.radians(7.0)
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    ours = truth @ rotation.T + [12.0, -30.0, 4.0]
    result = {"landmarks": {n: {"point": p.tolist(), "truth": t.tolist()} for n, p, t in zip(names, ours, truth)}}
    assert max(ps.aligned_landmark_errors(result).values()) < 1e-9
    result["landmarks"]["BP"]["point"] = (ours[3] + rotation @ [5.0, 0.0, 0.0]).tolist()
    errors = ps.aligned_landmark_errors(result)
    assert max(errors, key=errors.get) == "BP" and 1.5 < errors["BP"] < 5.0
    assert ps.aligned_landmark_errors({"landmarks": {"SNP": result["landmarks"]["SNP"]}}) == {}


def test_fit_summary_and_fit_table_of_made_up_reports():
    """A level 2 % long with its ease, a junction 7 degrees off, a side seam 12 degrees off
    the grain: each is the worst of its kind, the report flags all three, and the
    population's fit table shows them per scheme."""
    import importlib.util

    report = {
        "pieces": [{"name": "front", "strain_max_pct": 4.0, "strain_p99_pct": 2.0},
                   {"name": "back", "strain_max_pct": 6.5, "strain_p99_pct": 3.0}],
        "levels": [{"name": "waist", "length_3d_mm": 300.0, "length_2d_mm": 315.0, "ease_target_mm": 30.0},
                   {"name": "bust", "length_3d_mm": 450.0, "length_2d_mm": 459.0}],
        "junctions": [{"at": "SNP", "pieces": ["front", "back"], "angle_deg": 173.0},
                      {"at": "SP", "pieces": ["front", "back"], "angle_deg": 182.0}],
        "grain": [{"piece": "front", "seam": "side", "class": "side", "angle_deg": 12.0},
                  {"piece": "back", "seam": "side", "class": "side", "angle_deg": 3.0},
                  {"piece": "front", "seam": "shoulder", "class": "shoulder", "angle_deg": 50.0}]}
    summary = ps.fit_summary(report)
    assert summary["worst_level"] == "bust" and summary["worst_level_pct"] == pytest.approx(2.0)
    assert summary["worst_junction"] == "SNP front+back" and summary["worst_junction_deg"] == pytest.approx(-7.0)
    assert summary["worst_side_grain"] == "front" and summary["worst_side_grain_deg"] == pytest.approx(12.0)
    assert summary["max_strain_pct"] == pytest.approx(6.5) and len(summary["fit_flags"]) == 3
    assert summary["p99_strain_pct"] == pytest.approx(3.0)
    # The waist is 315 against 300 + 30 / 2: exactly its ease, not flagged.
    assert not any(flag.startswith("levels waist") for flag in summary["fit_flags"])

    spec = importlib.util.spec_from_file_location("population_bench", ps.ROOT / "bench" / "population.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    quiet = dict(summary, worst_level_pct=0.5, worst_junction_deg=1.0, worst_side_grain_deg=2.0,
                 max_strain_pct=3.0, p99_strain_pct=1.0, fit_flags=[])
    results = [{"id": "a-points", "schemes": {"A": summary}}, {"id": "b-points", "schemes": {"A": quiet}}]
    table = "\n".join(bench.fit_lines(results))
    assert "| A | 2 | 1.2 | +2.0 (bust, `a-points`) | 4.0 | -7.0 (SNP front+back, `a-points`) |" in table
    assert "| 7.0 | +12.0 (front, `a-points`) | 4.8 | 6.5 | 2.0 | 1 of 2 |" in table


def test_a_centre_line_reference_is_carried_onto_the_surface_along_the_depth_axis_made_up():
    """The meta's BNP on the skin, 30 mm in front of the hull's centre back (the spine's
    groove between the trapezius humps), is compared where it meets the surface at its
    height; off the surface's heights it stays as it is."""
    from MTMWorkbench.errors import GeometryError

    class Hull:
        def centre_point(self, side, height):
            if not 1000.0 <= height <= 1500.0:
                raise GeometryError("landmarks", f"height {height:.0f} mm is outside the torso surface")
            return np.array([0.0, -130.0 if side == "back" else 90.0, height]), (0.0, 0.5)

    carried, bridge = ps.on_centre_line(Hull(), "back", np.array([0.2, -100.0, 1441.0]))
    assert carried.tolist() == [0.2, -130.0, 1441.0] and bridge == pytest.approx(30.0)
    carried, bridge = ps.on_centre_line(Hull(), "front", np.array([0.0, 80.0, 1200.0]))
    assert carried.tolist() == [0.0, 90.0, 1200.0] and bridge == pytest.approx(10.0)
    above, bridge = ps.on_centre_line(Hull(), "back", np.array([0.0, -90.0, 1600.0]))
    assert above.tolist() == [0.0, -90.0, 1600.0] and bridge == 0.0
    assert set(ps.CENTRE_LINE_LANDMARKS) == {"FNP", "FWP", "BNP", "BWP"}
