"""Our scheme A pattern beside FreeSewing's Bella bodice block, drafted for the same body.

For each shared body: ``measure --format freesewing`` (the tape measures of
``MTMWorkbench/core/tape.py``) -> FreeSewing's Bella back and front (v4.10.2) drafted at
zero ease by a few lines of node; and the body's own scheme A pattern from ``run`` with
``ease none``. Side by side, per half body: bust and waist, centre back length, HPS to waist
front and back, shoulder length and slope, armhole length, dart intakes, and our/Bella ratio.

Needs node and npm and the npm registry (the packages go to a cache folder,
``$XDG_CACHE_HOME/mtm-workbench/freesewing-4.10.2``), so it is a benchmark, not a test; without
them it says so and stops. Bella's own rules (neck widths from the neck girth, armhole depth
from HPS to waist back, its dart placement) are not ours, so the lengths it constructs
(armhole, shoulder from the shoulder slope) differ by design; the ones it takes from the
measurements (bust, waist, HPS to waist) show the files carry the same body.

Run with ``/usr/bin/python3 bench/freesewing.py [BODY_DIR ...]``.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

VERSION = "4.10.2"
PACKAGES = ["core", "bella", "plugin-transform", "library", "config"]  # Bella's undeclared ones too
ZERO_EASE = {"chestEase": 0.0, "waistEase": 0.0, "bustSpanEase": 0.0, "shoulderToShoulderEase": 0.0,
             "fullChestEaseReduction": 0.0}

DRAFT = """
import { Bella } from '@freesewing/bella'
import fs from 'node:fs'
const input = JSON.parse(fs.readFileSync(0, 'utf8'))
const pattern = new Bella({ measurements: input.measurements, options: input.options, complete: false, sa: 0 })
pattern.draft()
const out = { warnings: pattern.store.logs.warn, errors: pattern.store.logs.error, parts: {} }
for (const [name, part] of Object.entries(pattern.parts[0])) {
  const points = {}, paths = {}
  for (const [k, p] of Object.entries(part.points)) if (p && typeof p.x === 'number') points[k] = [p.x, p.y]
  for (const [k, p] of Object.entries(part.paths)) { try { paths[k] = p.length() } catch (e) {} }
  out.parts[name] = { points, paths }
}
console.log(JSON.stringify(out))
"""


def freesewing_folder():
    """The cache folder with FreeSewing installed, or None (and why)."""
    cache = pathlib.Path(os.environ.get("XDG_CACHE_HOME", pathlib.Path.home() / ".cache"))
    folder = cache / "mtm-workbench" / f"freesewing-{VERSION}"
    if (folder / "node_modules" / "@freesewing" / "bella").is_dir():
        return folder, ""
    if not shutil.which("node") or not shutil.which("npm"):
        return None, "node and npm are not installed (Debian: apt-get install nodejs npm)"
    folder.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["npm", "install", "--silent", "--no-audit", "--no-fund", "--prefix", str(folder),
                           *[f"@freesewing/{p}@{VERSION}" for p in PACKAGES]],
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        return None, f"npm install failed: {(done.stderr or done.stdout).strip().splitlines()[-1:]}"
    return folder, ""


def bella(folder, measurements):
    """Bella's back and front points and path lengths for ``measurements`` at zero ease."""
    script = folder / "draft.mjs"
    script.write_text(DRAFT)
    done = subprocess.run(["node", str(script)], input=json.dumps({"measurements": measurements,
                                                                  "options": ZERO_EASE}),
                          capture_output=True, text=True, cwd=folder, timeout=120)
    if done.returncode != 0:
        raise RuntimeError(done.stderr.strip().splitlines()[-1])
    return json.loads(done.stdout)


def bella_numbers(drafted):
    back = {k: np.array(v) for k, v in drafted["parts"]["bella.back"]["points"].items()}
    front = {k: np.array(v) for k, v in drafted["parts"]["bella.frontSideDart"]["points"].items()}
    paths_b = drafted["parts"]["bella.back"]["paths"]
    paths_f = drafted["parts"]["bella.frontSideDart"]["paths"]

    def dist(a, b):
        return float(np.linalg.norm(a - b))

    def slope(hps, shoulder):
        d = shoulder - hps
        return float(np.degrees(np.arctan2(abs(d[1]), abs(d[0]))))

    half_bust = (dist(back["bustCenter"], back["bustDartLeft"]) + dist(back["bustDartRight"], back["bustSide"])
                 + dist(front["cfBust"], front["bustSide"]))
    half_waist = (dist(back["waistCenter"], back["dartBottomLeft"]) + dist(back["dartBottomRight"], back["waistSide"])
                  + dist(front["cfHem"], front["waistDartLeft"]) + dist(front["waistDartRight"], front["sideHem"]))
    return {
        "half bust": half_bust, "half waist": half_waist,
        "CB length": dist(back["cbNeck"], back["cbWaist"]),
        "HPS to waist front": float(front["cfHem"][1] - front["hps"][1]),
        "HPS to waist back": float(back["cbWaist"][1] - back["hps"][1]),
        "shoulder length front": dist(front["hps"], front["shoulder"]),
        "shoulder length back": dist(back["hps"], back["shoulder"]),
        "shoulder slope front, deg": slope(front["hps"], front["shoulder"]),
        "shoulder slope back, deg": slope(back["hps"], back["shoulder"]),
        "armhole length": float(paths_b.get("armhole", np.nan) + paths_f.get("armhole", np.nan)),
        "waist darts (back + front)": dist(back["dartBottomLeft"], back["dartBottomRight"])
        + dist(front["waistDartLeft"], front["waistDartRight"]),
        "bust dart": dist(front["bustDartTop"], front["bustDartBottom"]),
    }


def our_numbers(run):
    """The same numbers off our scheme A pattern (the run's report and pattern pieces)."""
    report = run.report
    pieces = {p.name: p for p in run.pattern.pieces}
    levels = {row["name"]: row["length_2d_mm"] for row in report["levels"]}
    curves = {(c["piece"], c["name"]): c["length_2d_mm"] for c in report["curves"]}

    def drop(piece, top, fold):
        """How far ``top`` lies above the waist corner of the fold, along the fold (the grain)."""
        a, b = (piece.landmarks[n] for n in fold)
        along = (a - b) / np.linalg.norm(a - b)
        return float((piece.landmarks[top] - b) @ along), along

    def slope(piece, along):
        d = piece.landmarks["SP"] - piece.landmarks["SNP"]
        return float(np.degrees(np.arcsin(abs(d @ along) / np.linalg.norm(d))))

    front, back = pieces["front"], pieces["back"]
    hps_front, along_f = drop(front, "SNP", ("FNP", "FWP"))
    hps_back, along_b = drop(back, "SNP", ("BNP", "BWP"))
    armhole = sum(v for (piece, name), v in curves.items() if name.startswith("SP-SXP"))
    return {
        "half bust": levels.get("bust", np.nan), "half waist": levels.get("waist", np.nan),
        "CB length": curves.get(("back", "BNP-BWP"), np.nan),
        "HPS to waist front": hps_front, "HPS to waist back": hps_back,
        "shoulder length front": curves.get(("front", "SNP-SP"), np.nan),
        "shoulder length back": curves.get(("back", "SNP-SP"), np.nan),
        "shoulder slope front, deg": slope(front, along_f), "shoulder slope back, deg": slope(back, along_b),
        "armhole length": armhole, "waist darts (back + front)": 0.0, "bust dart": 0.0,
    }


def main():
    folder, why = freesewing_folder()
    if folder is None:
        print(f"bench/freesewing.py: skipped: {why}")
        return 0
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    ensure_freecad()
    from MTMWorkbench.cad.pipeline import run_pipeline
    from MTMWorkbench.cli.measure import measure_scan
    from MTMWorkbench.core.measurement_files import freesewing_measurements

    dirs = [pathlib.Path(d) for d in sys.argv[1:]] or sorted((ROOT.parent / "shared" / "bodies").glob("*/"))
    scans = [next(d.glob("*_scan_points.wrl")) for d in dirs if list(d.glob("*_scan_points.wrl"))]
    scans = scans or [ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"]
    print(f"FreeSewing Bella {VERSION} at zero ease vs our scheme A (no ease), half body, mm")
    for scan in scans:
        measured = measure_scan(scan)
        drafted = bella(folder, freesewing_measurements(measured["tape"])["measurements"])
        with tempfile.TemporaryDirectory() as out:
            run = run_pipeline(str(scan), out, schemes="A", ease={}, seam_allowance=0.0).schemes["A"]
            ours = our_numbers(run)
        theirs = bella_numbers(drafted)
        print(f"\n{scan.name}" + (f"  (Bella warns: {'; '.join(drafted['warnings'])})" if drafted["warnings"] else ""))
        print(f"  {'':30s} {'ours':>8s} {'Bella':>8s} {'ours/Bella':>10s}")
        for key, value in theirs.items():
            mine = ours[key]
            ratio = mine / value if value else float("nan")
            print(f"  {key:30s} {mine:8.1f} {value:8.1f} {ratio:10.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
