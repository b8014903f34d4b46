"""Ingest benchmark: read + preprocess (clean, frame, levels, measurements, sections).

Prints the time of each stage for the bundled sample and for a 1,000,000-point scan made
from it (the sample repeated with 0.5 mm jitter, written as VRML97 to a temporary file).
Target (issue 2): under 3 s in all for 1M points on a 2-core machine. Run with
``/usr/bin/python3 bench/ingest.py``.
"""

import os
import pathlib
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.core.body import prepare_body  # noqa: E402
from MTMWorkbench.core.measurements import measure  # noqa: E402
from MTMWorkbench.core.readers import read_scan  # noqa: E402
from MTMWorkbench.core.sections import torso_sections  # noqa: E402

SAMPLE = ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"


def write_vrml(path, points):
    with open(path, "w") as handle:
        handle.write("#VRML V2.0 utf8\nShape { geometry PointSet { coord Coordinate { point [\n")
        np.savetxt(handle, points, fmt="%.2f", delimiter=" ", newline=",\n")
        handle.write("] } } }\n")


def timed(label, function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    seconds = time.perf_counter() - start
    return result, (label, seconds)


def run(path):
    rows = []
    scan, row = timed("read", read_scan, path)
    rows.append(row)
    body, row = timed("clean + frame + levels", prepare_body, scan)
    rows.append(row)
    measured, row = timed("measurements", measure, body)
    rows.append(row)
    stack, row = timed("sections (10 mm, 128)", torso_sections, body)
    rows.append(row)
    return scan, measured, stack, rows


def report(title, scan, measured, stack, rows):
    total = sum(seconds for _, seconds in rows)
    print(f"\n{title}: {scan.n_points:,} points, {stack.n_sections} sections")
    for label, seconds in rows:
        print(f"  {label:<26} {seconds:7.3f} s")
    print(f"  {'total':<26} {total:7.3f} s")
    print(f"  bust {measured.bust_girth:.1f}  waist {measured.waist_girth:.1f}  hip {measured.hip_girth:.1f} mm")
    return total


def main():
    small = run(SAMPLE)
    report("sample", *small)
    points = small[0].points
    repeats = int(np.ceil(1_000_000 / len(points)))
    rng = np.random.default_rng(0)
    big = np.concatenate([points + rng.normal(0.0, 0.5, points.shape) for _ in range(repeats)])[:1_000_000]
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "million.wrl")
        write_vrml(path, big)
        total = report("1M points", *run(path))
    target = 3.0
    print(f"\n1M-point ingest: {total:.2f} s, target {target:.1f} s -> ratio {total / target:.2f} "
          f"({'meets' if total <= target else 'misses'} the target)")


if __name__ == "__main__":
    main()
