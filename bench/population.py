"""The population report: every body's scan through the whole chain, against its ground truth.

For each body of ``../shared/bodies-population/`` and ``../shared/bodies/``, from its point
file and, where it has one, from its scanner mesh: ``load_body``, ``measure``,
``build_torso_model`` and ``run_pipeline(scan, out, schemes="all")``, each case in its own
process with a time limit (``tests/population_support.py`` does one case; the tests use the
same function). Writes ``population.md``, ``population.csv`` and ``population.json`` to
``--out`` and, with ``--doc``, ``docs/accuracy.md``.

    /usr/bin/python3 bench/population.py [--out DIR] [--only ID ...] [--jobs N] [--points-only]
                                         [--timeout S] [--keep DIR] [--doc] [--from JSON]

``make population`` runs every case and regenerates ``docs/accuracy.md``.
"""

import argparse
import concurrent.futures
import csv
import datetime
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import population_support as ps  # noqa: E402

KNOWN = ROOT / "tests" / "population_known_failures.json"
DOC = ROOT / "docs" / "accuracy.md"

COLUMNS = ("body", "file", "stage", "seconds", "stature_mm", "crotch_mm", "armpit_mm", "bust_mm", "waist_mm",
           "hip_mm", "worst_landmark", "worst_landmark_mm", "worst_line_pct", "worst_line", "worst_seam_mm",
           "worst_seam", "floor_mm", "neck_girth_mm_ours", "verdict", "error")


def _signed(value, digits=1):
    return "" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:+.{digits}f}"


def row_of(result):
    """One table row (column -> value) of a case's result."""
    e = result.get("errors_mm") or {}
    landmarks = {n: r["error_mm"] for n, r in (result.get("landmarks") or {}).items() if "error_mm" in r}
    worst_mark = max(landmarks, key=landmarks.get) if landmarks else None
    schemes = result.get("schemes") or {}
    line = max(schemes, key=lambda k: schemes[k]["worst_line_pct"]) if schemes else None
    seam = max(schemes, key=lambda k: schemes[k]["worst_seam_mm"]) if schemes else None
    return {
        "body": result["body"], "file": result["kind"], "stage": result["stage"],
        "seconds": f"{result.get('seconds', 0.0):.0f}",
        "stature_mm": _signed(e.get("stature")), "crotch_mm": _signed(e.get("crotch")),
        "armpit_mm": _signed(e.get("armpit")), "bust_mm": _signed(e.get("bust")),
        "waist_mm": _signed(e.get("waist")), "hip_mm": _signed(e.get("hip")),
        "worst_landmark": worst_mark or "", "worst_landmark_mm": f"{landmarks[worst_mark]:.1f}" if worst_mark else "",
        "worst_line_pct": f"{schemes[line]['worst_line_pct']:.3f}" if line else "",
        "worst_line": f"{line} {schemes[line]['worst_line']}" if line else "",
        "worst_seam_mm": f"{schemes[seam]['worst_seam_mm']:.2f}" if seam else "",
        "worst_seam": f"{seam} {schemes[seam]['worst_seam']}" if seam else "",
        "floor_mm": _signed(result.get("floor_mm")),
        "neck_girth_mm_ours": f"{result['measured']['neck_girth']:.1f}" if result.get("measured") else "",
        "verdict": ps.verdict(result), "error": result.get("error") or "",
    }


def write_csv(results, path):
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        for result in results:
            writer.writerow(row_of(result))


def summary_lines(results):
    """Markdown lines under the table: medians, passes, stages reached."""
    medians = ps.median_abs_girth_errors(results)
    tol = ps.TOLERANCE_MM["median_girth"][0]
    passed = sum(ps.verdict(r) == "pass" for r in results)
    done = sum(r["stage"] == "done" for r in results)
    stages = {}
    for r in results:
        stages[r["stage"]] = stages.get(r["stage"], 0) + 1
    lines = ["| summary | value |", "|---|---|"]
    for girth, (median, count) in medians.items():
        mark = "" if math.isnan(median) else (" (within)" if median <= tol else " (OUTSIDE)")
        value = "-" if math.isnan(median) else f"{median:.1f} mm"
        lines.append(f"| median \\|{girth} girth error\\| (of {count} measured, <= {tol:g} mm) | {value}{mark} |")
    lines.append(f"| cases through every stage | {done} of {len(results)} |")
    lines.append(f"| cases passing every check | {passed} of {len(results)} |")
    lines.append("| stage reached | " + ", ".join(f"{s} {stages[s]}" for s in ps.STAGES if s in stages) + " |")
    seconds = sorted(r.get("seconds", 0.0) for r in results if r["stage"] == "done")
    if seconds:
        lines.append(f"| seconds per case through every stage (min / median / max) | "
                     f"{seconds[0]:.0f} / {seconds[len(seconds) // 2]:.0f} / {seconds[-1]:.0f} |")
    return lines


def table_lines(results):
    heads = ("body", "file", "stage", "s", "stature", "crotch", "armpit", "bust", "waist", "hip",
             "worst landmark (mm)", "worst line %", "worst seam mm", "verdict")
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for result in results:
        row = row_of(result)
        mark = f"{row['worst_landmark']} {row['worst_landmark_mm']}" if row["worst_landmark"] else ""
        verdict = row["verdict"] if len(row["verdict"]) < 60 else row["verdict"][:57] + "..."
        cells = (f"`{row['body']}`", row["file"], row["stage"], row["seconds"], row["stature_mm"], row["crotch_mm"],
                 row["armpit_mm"], row["bust_mm"], row["waist_mm"], row["hip_mm"], mark,
                 f"{row['worst_line_pct']} {row['worst_line'][:1]}".strip(),
                 f"{row['worst_seam_mm']} {row['worst_seam'][:1]}".strip(), verdict)
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def failure_lines(results):
    """Per failing case: the stage and error, then every failed check."""
    lines = []
    for result in results:
        failed = ps.failures(result)
        if not failed:
            continue
        where = f" ({result['error_at']})" if result.get("error_at") else ""
        head = f"- `{result['id']}`: "
        if result["stage"] != "done":
            head += f"stopped at **{result['stage']}**: {result.get('error')}{where}"
            failed = failed[1:]
        lines.append(head + ("; " if result["stage"] != "done" and failed else "") + "; ".join(failed))
    return lines


def aligned_lines(results):
    """Per landmark: the median and largest distance from the meta's point after a rigid
    alignment of each case's landmarks to the meta's (``ps.aligned_landmark_errors``)."""
    per = {}
    for result in results:
        for name, error in ps.aligned_landmark_errors(result).items():
            per.setdefault(name, []).append((error, result["id"]))
    if not per:
        return []
    lines = ["## Landmarks after a rigid alignment", "",
             "Each case's landmarks laid onto the meta's by the best rotation and translation (least "
             "squares, no scaling): what remains is the rules' own error, free of where the frames put the "
             "body. Tolerances as above.", "",
             "| landmark | median, mm | largest, mm | where | tolerance, mm |", "|---|---|---|---|---|"]
    for name in sorted(per):
        errors = sorted(per[name])
        median = errors[len(errors) // 2][0] if len(errors) % 2 else 0.5 * (
            errors[len(errors) // 2 - 1][0] + errors[len(errors) // 2][0])
        tolerance = ps.LANDMARK_TOLERANCE_MM.get(name, (None, None))[1]
        lines.append(f"| {name} | {median:.1f} | {errors[-1][0]:.1f} | `{errors[-1][1]}` | "
                     f"{'' if tolerance is None else f'{tolerance:g}'} |")
    return lines + [""]


def fit_lines(results):
    """Per scheme: how the patterns fit over the cases run through (issue 13's targets:
    levels within 1 % of the girth plus its ease, junctions at 180 +- 5 degrees, side seams
    within 10 degrees of the grain, scheme A's largest strain at most scheme B's); reported,
    not part of a case's verdict."""
    rows = {}
    for result in results:
        for scheme, summary in (result.get("schemes") or {}).items():
            if summary.get("worst_level_pct") is not None:
                rows.setdefault(scheme, []).append((result["id"], summary))
    if not rows:
        return []

    def worst(cases, key, name):
        case, summary = max(cases, key=lambda c: abs(c[1][key] if c[1][key] is not None else 0.0))
        value = summary[key]
        return "-" if value is None else f"{value:+.1f} ({summary[name]}, `{case}`)"

    def median(values):
        values = [abs(v) for v in values if v is not None]
        return "-" if not values else f"{statistics.median(values):.1f}"

    lines = ["## How the patterns fit", "",
             "Per scheme over the cases run through: the body level furthest from its girth plus the ease "
             "(pattern vs body, %; target within 1), the seam junction furthest from running on straight "
             "(degrees off 180; target 5), the side seam furthest off the grain (degrees; target 10), the "
             "largest edge strain of the flattening and the strain 99 % of the edge length stays within (%; "
             "the largest is one edge's, at a dart's point it grows as the mesh is refined), and how many cases "
             "the report flags. Medians are "
             "of each case's worst. Reported here, not part of a case's verdict.", "",
             "| scheme | cases | level, median | level, worst | junction, median | junction, worst | "
             "side grain, median | side grain, worst | max strain, median | max strain, worst | "
             "p99 strain, median | cases flagged |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for scheme in sorted(rows):
        cases = rows[scheme]
        flagged = sum(1 for _, s in cases if s.get("fit_flags"))
        lines.append(
            f"| {scheme} | {len(cases)} | {median(s['worst_level_pct'] for _, s in cases)} | "
            f"{worst(cases, 'worst_level_pct', 'worst_level')} | "
            f"{median(s['worst_junction_deg'] for _, s in cases)} | "
            f"{worst(cases, 'worst_junction_deg', 'worst_junction')} | "
            f"{median(s['worst_side_grain_deg'] for _, s in cases)} | "
            f"{worst(cases, 'worst_side_grain_deg', 'worst_side_grain')} | "
            f"{median(s['max_strain_pct'] for _, s in cases)} | "
            f"{max(s['max_strain_pct'] for _, s in cases):.1f} | "
            f"{median(s.get('p99_strain_pct') for _, s in cases)} | {flagged} of {len(cases)} |")
    return lines + [""]


def write_markdown(results, path, title="Population report", intro=()):
    lines = [f"# {title}", "", *intro, "", "Errors are ours minus the truth, mm; the worst line is the largest "
             "structure-line length error (2-D vs 3-D) over schemes A, B and C and the worst seam the largest "
             "difference between a seam's two flat sides (the letter is the scheme).", "",
             *table_lines(results), "", *summary_lines(results), "", *aligned_lines(results),
             *fit_lines(results)]
    failures = failure_lines(results)
    if failures:
        lines += ["## What fails", "", *failures, ""]
    pathlib.Path(path).write_text("\n".join(lines))


def doc_intro(results, seconds):
    """The intro of docs/accuracy.md: how it is made, the tolerances and why."""
    stamp = results[0].get("run") or {} if results else {}
    commits = {}
    for r in results:
        commits.setdefault((r.get("run") or {}).get("commit", "?"), []).append(r["id"])
    if len(commits) > 1:  # a few cases run again after a fix: name them
        main_commit = max(commits, key=lambda c: len(commits[c]))
        commit_text = f"commit {main_commit}" + "".join(
            f"; {', '.join(ids)} at {c}" for c, ids in commits.items() if c != main_commit)
    else:
        commit_text = f"commit {stamp.get('commit', '?')}"
    lines = [
        "Every body of `../shared/bodies-population/` (24 simulated people and scanners) and "
        "`../shared/bodies/` (3), from its point file and, where it has one, its scanner mesh, through "
        "what a user runs: `load_body`, `measure`, `build_torso_model` and `run_pipeline(scan, out, "
        "schemes=\"all\")`, each case in its own process, compared with the ground truth in the body's "
        "`<id>_meta.json`. The truth landmarks are mapped into our body frame through the inverse of "
        "the meta's `scan_frame.file_to_truth_4x4` and the scan's detected frame; heights are compared "
        "as heights above the floor, as a user reads them (our floor is the lowest body point, on a "
        "scanner mesh half a row below it; the "
        "`floor_mm` column of the CSV says where the true floor lies in our frame).",
        "",
        f"Regenerate with `make population` (or `/usr/bin/python3 bench/population.py --doc`; "
        f"`--only ID`, `--jobs N`, `--points-only`; the tables also go to `out/population/`). "
        f"This one: {stamp.get('date', '?')}, {commit_text}; {len(results)} cases, {seconds / 60:.0f} min of "
        f"case time (the cases' own seconds added up). `tests/test_population.py` asserts every row.",
        "",
        "## Tolerances",
        "",
        "| quantity | tolerance | why |",
        "|---|---|---|",
    ]
    names = {"stature": "stature", "level": "crotch and armpit heights (each side)",
             "girth": "bust, waist and hip girths", "median_girth": "median \\|girth error\\|",
             "seam": "seam: the two flat sides"}
    for key, (tol, why) in ps.TOLERANCE_MM.items():
        lines.append(f"| {names[key]} | {tol:g} mm | {why} |")
    for name, (reference, tol, why) in ps.LANDMARK_TOLERANCE_MM.items():
        lines.append(f"| landmark {name} vs `{reference}` (3-D distance) | {tol:g} mm | {why} |")
    lines += [
        "| areas and structure lines per scheme | the method's bounds (`METHOD_BOUNDS_PCT`: A 0.50 / 3.10 %, "
        "B 0.27 / 1.51 %, C 0.19 / 1.92 %) | Yang & Zhang's Tables 1 and 2 |",
        "",
        "Order checks on every case: " + "; ".join(ps.ORDER_CHECKS) + ".",
        "",
        "The metas hold no neck girth, so neck girth is not checked: the CSV has ours "
        "(`neck_girth_mm_ours`) for reference only.",
    ]
    return lines


def select(cases, only, points_only):
    if points_only:
        cases = [c for c in cases if c["kind"] == "points"]
    if only:
        wanted = set(only)
        unknown = wanted - {c["body"] for c in cases} - {c["id"] for c in cases}
        if unknown:
            sys.exit(f"population: no case {', '.join(sorted(unknown))} (ids: body or body-points/body-mesh)")
        cases = [c for c in cases if c["body"] in wanted or c["id"] in wanted]
    return cases


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "out" / "population"), help="folder for the tables")
    parser.add_argument("--only", nargs="+", metavar="ID", help="body ids (or ID-points / ID-mesh)")
    parser.add_argument("--jobs", type=int, default=1, help="cases in parallel (processes), default 1")
    parser.add_argument("--points-only", action="store_true", help="skip the scanner meshes")
    parser.add_argument("--timeout", type=float, default=ps.DEFAULT_TIMEOUT_S, help="seconds per case")
    parser.add_argument("--keep", metavar="DIR", help="keep each run's pattern files in DIR/<case id>/")
    parser.add_argument("--from", dest="saved", metavar="JSON",
                        help="no run: write the tables (and with --doc the doc) from a saved population.json")
    parser.add_argument("--doc", action="store_true", help=f"write {DOC.relative_to(ROOT)} too")
    parser.add_argument("--known", action="store_true",
                        help=f"write the failing checks to {KNOWN.relative_to(ROOT)} (the tests' known failures)")
    args = parser.parse_args(argv)
    if args.doc and (args.only or args.points_only):
        parser.error("--doc describes the whole population: not with --only or --points-only")
    os.makedirs(args.out, exist_ok=True)
    if args.saved:
        ordered = json.loads(pathlib.Path(args.saved).read_text())
        seconds = sum(r.get("seconds", 0.0) for r in ordered)
    else:
        ordered, seconds = run_cases(args)
    out = pathlib.Path(args.out)
    (out / "population.json").write_text(json.dumps(ordered, indent=1))
    write_csv(ordered, out / "population.csv")
    write_markdown(ordered, out / "population.md")
    if args.doc:
        write_markdown(ordered, DOC, title="Accuracy over the population", intro=doc_intro(ordered, seconds))
    if args.known:
        KNOWN.write_text(json.dumps(known_failures(ordered), indent=1, sort_keys=True) + "\n")
    print("\n".join(summary_lines(ordered)))
    print(f"tables in {out}/population.md, .csv, .json" + (f"; {DOC}" if args.doc else "")
          + f"; {seconds:.0f} s")


def known_failures(results):
    """case id -> {check group: the failed checks' texts} of every case that fails one."""
    known = {}
    for result in results:
        for group, _, ok, text in ps.checks(result):
            if not ok:
                entry = known.setdefault(result["id"], {})
                entry[group] = f"{entry[group]}; {text}" if group in entry else text
    return known


def run_cases(args):
    """Every selected case, ``--jobs`` at a time: (results in case order, seconds)."""
    cases = select(ps.population_cases(), args.only, args.points_only)
    if not cases:
        sys.exit(f"population: no bodies in {ps.POPULATION_DIR} or {ps.BODIES_DIR}")
    started = time.perf_counter()
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True, text=True)
    stamp = {"commit": commit.stdout.strip() or "?", "date": datetime.date.today().isoformat()}
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as pool:
        futures = {pool.submit(ps.evaluate_in_subprocess, case, args.timeout,
                               os.path.join(args.keep, case["id"]) if args.keep else None): case for case in cases}
        for future in concurrent.futures.as_completed(futures):
            result = dict(future.result(), run=stamp)
            results[result["id"]] = result
            line = f"{result['id']:<34} {result['stage']:<9} {result.get('seconds', 0):5.0f} s  {ps.verdict(result)}"
            line = line if len(line) < 140 else line[:137] + "..."
            print(line + (f"\n{'':<34} {result['error']}" if result.get("error") else ""), flush=True)
    return [results[c["id"]] for c in cases], time.perf_counter() - started


if __name__ == "__main__":
    main()
