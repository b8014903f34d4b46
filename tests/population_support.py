"""One body of the population report, end to end, as a plain dict; shared by
``bench/population.py`` and ``tests/test_population.py``.

A *case* is one scan file of one body: its point file, or its scanner mesh where the body
has one. :func:`evaluate_case` runs on it what a user runs (``load_body``, ``measure``,
``build_torso_model``, then ``run_pipeline(scan, out, schemes="all")``), compares every
number with the meta's ground truth and returns a dict of plain numbers, strings and
lists (JSON-ready). A failure at any stage is caught: the dict says which stage was
reached and holds the one-line error. :func:`evaluate_in_subprocess` runs the same in a
child process with a time limit, so that one body that hangs or crashes FreeCAD costs
only its own row. :func:`checks` turns a result into named pass/fail checks, the ones the
tests assert and the tables' verdict.

Run as a script, ``population_support.py --worker SCAN META RESULT.json`` evaluates one
case and writes its dict after every stage (what the parent reads on a timeout).
"""

import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
import traceback

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: The same folder as conftest.SHARED (``MTM_SHARED`` or ``../shared``).
SHARED = pathlib.Path(os.environ.get("MTM_SHARED", ROOT.parent / "shared"))
POPULATION_DIR = SHARED / "bodies-population"
BODIES_DIR = SHARED / "bodies"
PYTHON = "/usr/bin/python3"

#: Seconds one case may take in a child process (a whole run of schemes A, B and C takes
#: 30-40 s on two cores).
DEFAULT_TIMEOUT_S = 300.0

#: The stages of one case, in order (load: ``load_body``, reading the file, cleaning it and
#: finding its levels; measure; landmarks: ``build_torso_model``; run: ``run_pipeline``);
#: ``done`` means every stage finished.
STAGES = ("load", "measure", "landmarks", "run", "done")

# --- tolerances: one table for the tests and the docs -------------------------------------

#: Measurement tolerances, mm, with why.
TOLERANCE_MM = {
    "stature": (10.0, "exact in the meta; the scanner does not see the top of the head, so ours is an estimate"),
    "level": (10.0, "exact in the meta (section topology, to 0.1 mm); a level sets every girth below it"),
    "girth": (9.0, "ISO 20685-1's maximum allowable error for large girths"),
    "median_girth": (4.0, "the median of the absolute errors of each girth over the "
                     "population: no bias hides inside the 9 mm"),
    "seam": (1.0, "the two flat sides of a seam must sew without easing"),
}

#: Per landmark: the meta's name, the tolerance (3-D distance, mm; 20 at most) and why.
LANDMARK_TOLERANCE_MM = {
    "SNP": ("side_neck_point_right", 20.0,
            "meta: mid-angle corner of the neck/shoulder outline, +-10 mm; ours is a corner of the "
            "silhouette, whose neck side the trapezius fills out"),
    "SP": ("shoulder_point_right", 20.0,
           "meta: approximate acromion (shoulder/arm corner), +-20 mm; ours front to back over the "
           "upper arm's middle"),
    "FNP": ("front_neck_point", 20.0,
            "meta: suprasternal notch from the clavicle joints, +-15 mm; ours 20 mm below SP (the hull "
            "bridges the notch); compared on our centre front line at the meta's height"),
    "BNP": ("back_neck_point", 20.0,
            "meta: cervicale from the neck joint height, +-15 mm, on the skin; ours the side neck level, capped "
            "by the stature's expected cervicale (soft tissue hides the vertebra), on the hull, which bridges the "
            "spine's groove: compared on our centre back line at the meta's height"),
    "SXP": ("armpit_right", 20.0,
            "meta: midpoint of the arm-torso gap where the arm joins; ours on the torso's side under the "
            "middle of the arm's inner quarter"),
    "BP": ("bust_point_right", 20.0,
           "meta: most anterior point of the bust section at the girth's maximum; ours at the level where the "
           "bust's front peaks most (ISO 8559-1's bust point; the girth is flat over centimetres), the middle "
           "of a flat front; where the scan's front there is 3 mm or more ahead of its front at the meta's "
           "level (the meta's girth peak under the arms, its point on the bust's upper slope) compared at "
           "the meta's level"),
    "FWP": ("waist_front", 15.0, "meta: waist section at x = 0, front; the same rule at our waist level "
            "(a flat minimum: +-10 mm of level); compared on our centre front line at the meta's height"),
    "BWP": ("waist_back", 15.0, "meta: waist section at x = 0, back; the same rule at our waist level "
            "(a flat minimum: +-10 mm of level); compared on our centre back line at the meta's height"),
    "SWP": ("waist_side_right", 15.0, "meta: widest point of the waist section; the same rule at our waist "
            "level (a flat minimum: +-10 mm of level)"),
}

GIRTHS = ("bust", "waist", "hip")
#: The schemes every case runs (``run_pipeline(..., schemes="all")``).
SCHEMES = ("A", "B", "C")


# --- cases --------------------------------------------------------------------------------

def _case(body_id, kind, scan, meta, group):
    return {"id": f"{body_id}-{kind}", "body": body_id, "kind": kind, "scan": str(scan), "meta": str(meta),
            "group": group}


def _first(folder, names):
    for name in names:
        if (folder / name).is_file():
            return folder / name
    return None


def population_cases(population_dir=None, bodies_dir=None):
    """Every case: each population and shared body's point file, and its scanner mesh where
    it has one; population first, then the shared bodies, by id."""
    cases = []
    for group, folder in (("population", population_dir or POPULATION_DIR), ("shared", bodies_dir or BODIES_DIR)):
        folder = pathlib.Path(folder)
        if not folder.is_dir():
            continue
        for body in sorted(p for p in folder.iterdir() if p.is_dir()):
            meta = body / f"{body.name}_meta.json"
            if not meta.is_file():
                continue
            for kind in ("points", "mesh"):
                stem = f"{body.name}_scan_{kind}"
                scan = _first(body, (f"{stem}.wrl.gz", f"{stem}.wrl"))
                if scan is not None:
                    cases.append(_case(body.name, kind, scan, meta, group))
    return cases


# --- one case -----------------------------------------------------------------------------

def _one_line(exc):
    text = " ".join(str(exc).split()) or type(exc).__name__
    from MTMWorkbench.errors import MTMError

    return text if isinstance(exc, MTMError) else f"{type(exc).__name__}: {text}"


def _where(exc):
    """file:line of the innermost frame of an unexpected exception (to find it quickly)."""
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return None
    path = pathlib.Path(frames[-1].filename)
    return f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}:{frames[-1].lineno}"


def _truth(meta):
    gt = meta["ground_truth"]
    m = gt["measurements"]
    truth = {"stature": m["stature"]["value_mm"], "crotch": m["crotch_height"]["value_mm"],
             "armpit_right": m["armpit_height_right"]["value_mm"], "armpit_left": m["armpit_height_left"]["value_mm"]}
    for girth in GIRTHS:
        truth[girth] = m[girth]["girth_mm"]
        truth[f"{girth}_height"] = m[girth]["height_mm"]
    return truth


def _truth_to_body(meta, frame, xyz):
    """Truth-frame points (mm) -> file coordinates (inverse file_to_truth_4x4) -> body frame."""
    import numpy as np

    to_file = np.linalg.inv(np.asarray(meta["scan_frame"]["file_to_truth_4x4"], dtype=float))
    xyz = np.atleast_2d(np.asarray(xyz, dtype=float))
    return frame.points_to_body(xyz @ to_file[:3, :3].T + to_file[:3, 3])


def _truth_landmarks(meta, frame, names):
    """The meta's landmarks of ``names`` in the body frame."""
    landmarks = meta["ground_truth"]["landmarks"]
    names = [n for n in names if n in landmarks]
    points = _truth_to_body(meta, frame, [landmarks[n]["xyz"] for n in names]) if names else []
    return dict(zip(names, points))


#: The landmarks on the torso surface's centre front or back line. The surface is the
#: tape-measure body (each section's convex hull), which bridges the grooves a tape does:
#: the spine's between the trapezius humps of a heavy or muscular man is 20-30 mm deep at
#: the cervicale, while the meta's points lie on the skin at x = 0. Each is compared with
#: the meta's point carried along the depth axis onto the surface's centre line at its
#: height (``truth``; ``truth_skin`` the meta's own, ``bridge_mm`` how far it was carried):
#: what the rule decides, the height, is what is checked.
CENTRE_LINE_LANDMARKS = {"FNP": "front", "FWP": "front", "BNP": "back", "BWP": "back"}


#: The meta's bust point lies at the meta's bust level (its girth's maximum), which ISO 8559-1
#: does not ask of it: BP is the bust's most prominent point and the bust girth is taken
#: through it. On a bust whose girth peaks twice, at the apex and again under the arms (the
#: chest's width there), within a millimetre or two, the meta's level can be the upper peak,
#: 20-45 mm above the apex on the bust's upper slope; on a heavy man's chest, 25-38 mm above
#: its peak (the true surfaces of three generated men: our BP 4-6 mm from their apexes, the
#: meta's 27-35 mm). Where the scan's own front at our BP stands this far ahead of its front
#: at the meta's level (those men: 4.1-8.7 mm; twice the scans' noise), the meta's point is
#: not a bust apex and what is compared is our rule's point at the meta's level (how the
#: rule places a bust point across the front); elsewhere our BP itself, mm.
BP_OFF_APEX_MM = 3.0


def bust_point_compared(body, ours, truth, row):
    """The point compared with the meta's bust point ``truth`` (see :data:`BP_OFF_APEX_MM`);
    notes the front's lead in ``row`` (``meta_off_apex_mm``) and the point (``compared``)
    where it is not ``ours``."""
    from MTMWorkbench.core.landmarks import bust_point_at
    from MTMWorkbench.errors import GeometryError

    try:
        at_meta = bust_point_at(body, float(truth[2]))
    except GeometryError:
        return ours
    lead = float(ours[1] - at_meta[1])
    row["meta_off_apex_mm"] = lead
    if lead < BP_OFF_APEX_MM:
        return ours
    row["compared"] = [float(c) for c in at_meta]
    return at_meta


def on_centre_line(geometry, side, point):
    """(``point`` carried along y onto the surface's centre ``side`` line at its height,
    how far it moved, mm); the point itself where its height is off the surface."""
    import numpy as np

    from MTMWorkbench.errors import GeometryError

    try:
        carried, _ = geometry.centre_point(side, float(point[2]))
    except GeometryError:
        return np.asarray(point, dtype=float), 0.0
    carried = np.array([float(point[0]), float(carried[1]), float(point[2])])
    return carried, float(abs(carried[1] - point[1]))


def _scheme_summary(run, expected_files):
    """Files, areas, line and seam errors of one scheme of a run, vs the method's bounds."""
    report = run.report
    folder = pathlib.Path(run.folder)
    files = folder.iterdir() if folder.is_dir() else []
    names = sorted(p.name for p in files if p.is_file() and p.stat().st_size > 0)
    strain = [f"strain-{p['name']}.png" for p in report["pieces"]]
    missing = [f for f in list(expected_files) + strain if f not in names]
    bounds = report.get("bounds") or {}
    areas = [100.0 * abs(p["area_pattern_mm2"] - p["area_surface_mm2"]) / p["area_surface_mm2"]
             for p in report["pieces"]]
    worst_area = max(range(len(areas)), key=lambda i: areas[i])
    lines = [(100.0 * abs(c["length_2d_mm"] / c["length_3d_mm"] - 1.0), f"{c['piece']} {c['name']}")
             for c in report["curves"]]
    seams = [(abs(s["length_a_mm"] - s["length_b_mm"]), s["name"]) for s in report["seams"]] or [(0.0, "-")]
    line, line_name = max(lines)
    seam, seam_name = max(seams)
    return {"files": names, "missing": missing, "pieces": len(report["pieces"]),
            "bounds": {"area": bounds.get("area"), "line": bounds.get("line")},
            "worst_area_pct": areas[worst_area], "worst_area_piece": report["pieces"][worst_area]["name"],
            "worst_line_pct": line, "worst_line": line_name, "worst_seam_mm": seam, "worst_seam": seam_name,
            **fit_summary(report)}


def fit_summary(report):
    """How the pattern fits, as a pattern maker reads the report (issue 13's targets): the
    level furthest from the body's girth plus its ease (signed %), the seam junction
    furthest from running on straight (degrees off 180), the side seam furthest off the
    grain (degrees), the largest edge strain (%), and the report's own fit flags."""
    from MTMWorkbench.pattern.report import fit_flags, level_error_pct

    levels = [(level_error_pct(row), row["name"]) for row in report.get("levels", [])]
    junctions = [(row["angle_deg"] - 180.0, f"{row['at']} {'+'.join(row['pieces'])}")
                 for row in report.get("junctions", [])]
    sides = [(row["angle_deg"], row["piece"]) for row in report.get("grain", []) if row.get("class") == "side"]
    level = max(levels, key=lambda v: abs(v[0]), default=(None, None))
    junction = max(junctions, key=lambda v: abs(v[0]), default=(None, None))
    side = max(sides, default=(None, None))
    return {"worst_level_pct": level[0], "worst_level": level[1],
            "worst_junction_deg": junction[0], "worst_junction": junction[1],
            "worst_side_grain_deg": side[0], "worst_side_grain": side[1],
            "max_strain_pct": max((p["strain_max_pct"] for p in report["pieces"]), default=None),
            "p99_strain_pct": max((p["strain_p99_pct"] for p in report["pieces"] if "strain_p99_pct" in p),
                                  default=None),
            "fit_flags": [f"{table} {what}: {why}" for table, what, why in fit_flags(report)]}


def evaluate_case(case, out_dir=None, schemes="all", progress=None):
    """Run one case through every stage; a plain dict (see the module docstring).

    Parameters
    ----------
    case : dict
        From :func:`population_cases` (``scan``, ``meta``, ``body``, ``kind``, ...).
    out_dir : str, optional
        Where the run writes its pattern files (kept); a temporary folder, removed, if None.
    schemes : str
        ``run_pipeline``'s choice of schemes.
    progress : callable(dict), optional
        Called with the result so far after each stage.
    """
    result = dict(case, stage="load", error=None, error_at=None, seconds=0.0, stage_seconds={}, truth=None,
                  measured={}, errors_mm={}, landmarks={}, levels={}, schemes={})
    started = time.perf_counter()
    stage_started = [started]

    def reached(stage):
        now = time.perf_counter()
        result["stage_seconds"][result["stage"]] = round(now - stage_started[0], 2)
        stage_started[0] = now
        result["stage"] = stage
        result["seconds"] = round(now - started, 2)
        if progress is not None:
            progress(result)

    scratch = None
    try:
        meta = json.loads(pathlib.Path(case["meta"]).read_text())
        truth = result["truth"] = _truth(meta)
        import numpy as np

        from MTMWorkbench.core.body import load_body
        from MTMWorkbench.core.measurements import measure

        body = load_body(case["scan"])
        levels = body.levels
        result["levels"] = {k: levels.to_dict()[k] for k in ("armpit", "shoulder", "side_neck", "crotch_z")}
        result["points"] = int(len(body.points))
        result["floor_mm"] = float(_truth_to_body(meta, body.frame, [0.0, 0.0, 0.0])[0, 2])  # true floor, our z
        reached("measure")

        m = measure(body)
        result["measured"] = {k: float(v) for k, v in m.to_dict().items()}
        result["measured"]["armpit_right"] = float(levels.armpit["right"][2])
        result["measured"]["armpit_left"] = float(levels.armpit["left"][2])
        errors = result["errors_mm"]
        errors["stature"] = m.stature - truth["stature"]
        errors["crotch"] = m.crotch_height - truth["crotch"]
        sides = {side: float(levels.armpit[side][2]) - truth[f"armpit_{side}"] for side in ("right", "left")}
        errors["armpit"] = max(sides.values(), key=abs)
        for girth in GIRTHS:
            errors[girth] = getattr(m, f"{girth}_girth") - truth[girth]
            errors[f"{girth}_height"] = getattr(m, f"{girth}_height") - truth[f"{girth}_height"]
        reached("landmarks")

        references = _truth_landmarks(meta, body.frame, [r for r, _, _ in LANDMARK_TOLERANCE_MM.values()])

        def landmark_rows(model):
            for name, point in model.landmarks.items():
                row = {"point": [float(c) for c in point]}
                reference = LANDMARK_TOLERANCE_MM.get(name, (None,))[0]
                if reference in references:
                    truth = references[reference]
                    if name in CENTRE_LINE_LANDMARKS:
                        row["truth_skin"] = [float(c) for c in truth]
                        truth, row["bridge_mm"] = on_centre_line(model.geometry, CENTRE_LINE_LANDMARKS[name], truth)
                    compared = point
                    if name == "BP":
                        compared = bust_point_compared(body, point, truth, row)
                    row["truth"] = [float(c) for c in truth]
                    row["error_mm"] = float(np.linalg.norm(np.asarray(compared) - truth))
                result["landmarks"][name] = row

        from MTMWorkbench.cad.pipeline import FILES, run_pipeline

        # The landmarks are the run's own (its torso model, built once); only when the run
        # fails are they built on their own, to tell a failure there from one after them.
        out = out_dir or (scratch := tempfile.mkdtemp(prefix=f"population-{case['id']}-"))
        try:
            run = run_pipeline(case["scan"], out, schemes=schemes)
        except Exception:
            from MTMWorkbench.cad.torso_model import build_torso_model

            landmark_rows(build_torso_model(body))
            reached("run")
            raise
        landmark_rows(run.model)
        reached("run")
        result["run_seconds"] = {k: round(v, 2) for k, v in run.seconds.items()}
        result["schemes"] = {name: _scheme_summary(r, FILES) for name, r in run.schemes.items()}
        result["comparison_written"] = os.path.isfile(os.path.join(out, "report.md"))
        reached("done")
    except Exception as exc:  # every failure is a row of the table
        result["error"] = _one_line(exc)
        result["error_at"] = _where(exc)
        result["seconds"] = round(time.perf_counter() - started, 2)
        if progress is not None:
            progress(result)
    finally:
        if scratch:
            shutil.rmtree(scratch, ignore_errors=True)
    return result


def _write_json(path, data):
    path = pathlib.Path(path)
    partial = path.with_name(path.name + ".part")
    partial.write_text(json.dumps(data, indent=1, default=float))
    os.replace(partial, path)


def evaluate_in_subprocess(case, timeout=DEFAULT_TIMEOUT_S, out_dir=None):
    """:func:`evaluate_case` in a child process, killed after ``timeout`` seconds; the same
    dict (on a timeout or crash: the stages the child reached, and the error)."""
    with tempfile.TemporaryDirectory(prefix="population-") as folder:
        path = pathlib.Path(folder) / "result.json"
        command = [PYTHON, str(pathlib.Path(__file__).resolve()), "--worker", case["scan"], case["meta"], str(path)]
        if out_dir:
            command += ["--keep", str(out_dir)]
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        started = time.perf_counter()
        child = subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 text=True, start_new_session=True)
        try:
            _, stderr = child.communicate(timeout=timeout)
            problem = None if child.returncode == 0 else f"the worker died (exit code {child.returncode})"
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, 9)  # the worker and the scheme processes it forked
            _, stderr = child.communicate()
            problem = f"timed out after {timeout:.0f} s"
        except BaseException:  # interrupted: take the worker down too
            os.killpg(child.pid, 9)
            raise
        result = json.loads(path.read_text()) if path.is_file() else dict(case, stage="load", schemes={})
        result.update({k: case[k] for k in ("id", "body", "kind", "group")})
        if problem and not result.get("error"):
            tail = [line for line in (stderr or "").splitlines() if line.strip()][-1:]
            result["error"] = problem + (f": {tail[0].strip()}" if tail else "")
            result["seconds"] = round(time.perf_counter() - started, 2)
        return result


# --- checks ---------------------------------------------------------------------------------

def _waist_spread(p):
    heights = [p[n][2] for n in ("FWP", "BWP", "SWP")]
    return max(heights) - min(heights)


def _armhole_leans_little(armpit, shoulder):
    """The armpit lies inside the shoulder point or outside it by no more than body
    preparation allows (a slim sloping shoulder's acromion is only 10 mm outside it)."""
    from MTMWorkbench.core.torso import ARMHOLE_LEAN_MAX

    return armpit[0] - shoulder[0] <= ARMHOLE_LEAN_MAX * (shoulder[2] - armpit[2])


#: Anatomical order of landmarks ``p``, levels ``v`` (BodyLevels.to_dict) and measurements
#: ``m``, in the body frame (+Z up, +Y anterior, +X the subject's right): name -> test.
ORDER_CHECKS = {
    "armpit below the shoulder point": lambda p, v, m: p["SXP"][2] < p["SP"][2]
    and v["armpit"]["right"][2] < v["shoulder"]["right"][2],
    "armpit inside the shoulder point or a little outside": lambda p, v, m: _armhole_leans_little(p["SXP"], p["SP"])
    and _armhole_leans_little(v["armpit"]["right"], v["shoulder"]["right"]),
    "SNP above SP": lambda p, v, m: p["SNP"][2] > p["SP"][2],
    "SP lateral of SNP lateral of the centre": lambda p, v, m: p["SP"][0] > p["SNP"][0] > 0.0,
    "SNP > SP > SXP in height": lambda p, v, m: p["SNP"][2] > p["SP"][2] > p["SXP"][2],
    # the bust level lies at most at the armpit level - 3 mm (the meta's definition, ours too);
    # on men it is often right there, so BP may be above the armpit landmark SXP
    "BP between the waist and the armpit level": lambda p, v, m: p["FWP"][2] < p["BP"][2] < m["armpit_height"],
    "BP in front of the side and back waist points": lambda p, v, m: p["BP"][1] > p["SWP"][1] > p["BWP"][1],
    "FNP in front of BNP": lambda p, v, m: p["FNP"][1] > p["BNP"][1],
    "FWP in front of BWP": lambda p, v, m: p["FWP"][1] > p["BWP"][1],
    "waist points at one level": lambda p, v, m: _waist_spread(p) < 0.5,
    "crotch < hip < waist < bust < armpit < neck < stature": lambda p, v, m: m["crotch_height"] < m["hip_height"]
    < m["waist_height"] < m["bust_height"] < m["armpit_height"] < m["neck_height"] < m["stature"],
}


def checks(result):
    """Named checks of one result: a list of (group, name, ok, text). Groups: ``stage``,
    ``stature``, ``levels``, ``girths``, ``landmarks``, ``order``, ``files``, ``bounds``.
    A stage the case did not reach gives no checks of its own (``stage`` fails instead)."""
    rows = [("stage", "every stage done", result["stage"] == "done",
             f"stopped at {result['stage']}: {result.get('error')}")]
    e = result.get("errors_mm") or {}
    if "stature" in e:
        tol = TOLERANCE_MM["stature"][0]
        rows.append(("stature", "stature", abs(e["stature"]) <= tol, f"stature {e['stature']:+.1f} mm (<= {tol:g})"))
        tol = TOLERANCE_MM["level"][0]
        for name in ("crotch", "armpit"):
            rows.append(("levels", name, abs(e[name]) <= tol, f"{name} height {e[name]:+.1f} mm (<= {tol:g})"))
        tol = TOLERANCE_MM["girth"][0]
        for name in GIRTHS:
            rows.append(("girths", name, abs(e[name]) <= tol, f"{name} girth {e[name]:+.1f} mm (<= {tol:g})"))
    landmarks = result.get("landmarks") or {}
    if landmarks:
        for name, (_, tol, _) in LANDMARK_TOLERANCE_MM.items():
            error = landmarks.get(name, {}).get("error_mm")
            ok = error is not None and round(error, 1) <= tol  # at the 0.1 mm the tables show
            rows.append(("landmarks", name, ok, f"{name} {error if error is not None else math.nan:.1f} mm "
                                                f"from the meta's point (<= {tol:g})"))
        points = {n: r["point"] for n, r in landmarks.items()}
        for name, test in ORDER_CHECKS.items():
            try:
                ok = bool(test(points, result["levels"], result["measured"]))
            except KeyError as exc:
                ok, name = False, f"{name} (no {exc.args[0]})"
            rows.append(("order", name, ok, name))
    if result["stage"] == "done":
        made = sorted(result.get("schemes") or {})
        rows.append(("files", "every scheme", made == list(SCHEMES), f"schemes made: {', '.join(made)}"))
        rows.append(("files", "report.md", bool(result.get("comparison_written")),
                     "no DIR/report.md comparing the schemes"))
    for scheme, s in sorted((result.get("schemes") or {}).items()):
        rows.append(("files", scheme, not s["missing"], f"scheme {scheme} lacks {', '.join(s['missing'])}"))
        b = s["bounds"]
        rows.append(("bounds", f"{scheme} area", b["area"] is not None and round(s["worst_area_pct"], 2) <= b["area"],
                     f"scheme {scheme} {s['worst_area_piece']} area {s['worst_area_pct']:.3f} % (<= {b['area']})"))
        rows.append(("bounds", f"{scheme} line", b["line"] is not None and round(s["worst_line_pct"], 2) <= b["line"],
                     f"scheme {scheme} {s['worst_line']} {s['worst_line_pct']:.3f} % (<= {b['line']})"))
        tol = TOLERANCE_MM["seam"][0]
        rows.append(("bounds", f"{scheme} seam", s["worst_seam_mm"] < tol,
                     f"scheme {scheme} seam {s['worst_seam']}: sides {s['worst_seam_mm']:.2f} mm apart (< {tol:g})"))
    return rows


def failures(result, groups=None):
    """The texts of the failed checks (of ``groups`` only, if given)."""
    return [text for group, _, ok, text in checks(result) if not ok and (groups is None or group in groups)]


def verdict(result):
    """``pass``, or ``FAIL`` and the failed checks' short names."""
    failed = [name if group not in ("stage",) else f"stage {result['stage']}"
              for group, name, ok, _ in checks(result) if not ok]
    return "pass" if not failed else "FAIL: " + ", ".join(failed)


def aligned_landmark_errors(result):
    """name -> distance (mm) from the meta's point after the rigid motion (rotation and
    translation, no scaling; Kabsch's least squares) that best lays this case's landmarks
    onto the meta's: what is left once the two frames' placement is taken out (the meta
    says how approximate its own points are). Empty with fewer than three landmarks."""
    import numpy as np

    landmarks = {n: r for n, r in (result.get("landmarks") or {}).items() if "truth" in r}
    if len(landmarks) < 3:
        return {}
    names = sorted(landmarks)
    ours = np.array([landmarks[n].get("compared", landmarks[n]["point"]) for n in names], dtype=float)
    truth = np.array([landmarks[n]["truth"] for n in names], dtype=float)
    ours_mean, truth_mean = ours.mean(axis=0), truth.mean(axis=0)
    u, _, vt = np.linalg.svd((ours - ours_mean).T @ (truth - truth_mean))
    flip = np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T))])
    rotation = vt.T @ flip @ u.T
    moved = (ours - ours_mean) @ rotation.T + truth_mean
    return {n: float(d) for n, d in zip(names, np.linalg.norm(moved - truth, axis=1))}


def median_abs_girth_errors(results):
    """girth -> (median |error| over the results that measured it, how many), mm."""
    import statistics

    out = {}
    for girth in GIRTHS:
        values = [abs(r["errors_mm"][girth]) for r in results if girth in (r.get("errors_mm") or {})]
        out[girth] = (statistics.median(values) if values else math.nan, len(values))
    return out


def _worker(argv):
    scan, meta, result_path = argv[:3]
    keep = argv[argv.index("--keep") + 1] if "--keep" in argv else None
    name = pathlib.Path(scan).name
    body = name.split("_scan_")[0]
    kind = "mesh" if "_scan_mesh" in name else "points"
    case = _case(body, kind, scan, meta, "population" if "bodies-population" in scan else "shared")
    result = evaluate_case(case, out_dir=keep, progress=lambda r: _write_json(result_path, r))
    _write_json(result_path, result)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--worker"]:
        sys.path.insert(0, str(ROOT))
        _worker(sys.argv[2:])
    else:
        sys.exit("usage: population_support.py --worker SCAN META RESULT.json [--keep DIR]")
