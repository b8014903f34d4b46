"""Time every stage of the whole run (scan -> pattern files) for one body and all three schemes.

Targets (issue 16): at most 15 s in all on a 2-core machine, the shared stages (scan,
sections, surface, landmarks) computed once, the torso stage at most 3 s and one scheme's
files at most 2 s; each stage's share of the wall time is printed. The schemes run in forked worker processes,
one per core; the per-scheme rows are each worker's own time, so they add up to more
than the wall time. Also prints the same run in one process, the reference the workers
are measured against. Run: ``/usr/bin/python3 bench/pipeline.py [SCAN]``.
"""

import pathlib
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

ensure_freecad()

from MTMWorkbench.cad.pipeline import run_pipeline  # noqa: E402

TARGET_S = 15.0
TORSO_TARGET_S = 3.0
FILES_TARGET_S = 2.0


def timed_run(scan, parallel):
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        result = run_pipeline(str(scan), out, schemes="all", parallel=parallel)
        return time.perf_counter() - started, result.seconds


def main():
    scan = (pathlib.Path(sys.argv[1]) if len(sys.argv) > 1
            else ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz")
    wall, seconds = timed_run(scan, parallel=None)
    print(f"{scan.name}: schemes A, B, C, every file (DXF, SVG, 2 PDF, 2 STEP, PNG, report, FCStd)")
    for stage, value in seconds.items():
        target = TORSO_TARGET_S if stage == "torso" else FILES_TARGET_S if stage.endswith(": files") else None
        verdict = f"  (target {target:.0f} s: {'met' if value <= target else 'NOT met'})" if target else ""
        print(f"  {stage:<18} {value:6.2f} s  {100.0 * value / wall:5.1f} % of the wall time{verdict}")
    serial, _ = timed_run(scan, parallel=False)
    print(f"wall time {wall:.1f} s (target {TARGET_S:.0f} s: {'met' if wall <= TARGET_S else 'NOT met'}); "
          f"one process: {serial:.1f} s, ratio {serial / wall:.2f}")


if __name__ == "__main__":
    main()
