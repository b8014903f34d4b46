"""Surface, landmarks and feature lines benchmark (issue 3 target: under 5 s per body).

For each shared body (and the bundled sample if the shared bodies are missing) prints the
time of: sections, skinning the B-spline surface, the scan-to-surface distance report,
landmarks, and all feature lines; plus the fit (median / 95th percentile distances,
outward and inward). Run with ``/usr/bin/python3 bench/surface.py``.
"""

import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

ensure_freecad()

from MTMWorkbench.cad.feature_lines import TorsoGeometry, all_feature_lines, place_landmarks  # noqa: E402
from MTMWorkbench.cad.torso_surface import distance_report, skin_sections  # noqa: E402
from MTMWorkbench.core.body import load_body  # noqa: E402
from MTMWorkbench.core.measurements import measure  # noqa: E402
from MTMWorkbench.core.sections import torso_sections  # noqa: E402

TARGET_S = 5.0


def scans():
    shared = ROOT.parent / "shared" / "bodies"
    found = sorted(shared.glob("*/*_scan_points.wrl"))
    return found or [ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"]


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start


def main():
    print(f"{'body':<28} {'sections':>8} {'surface':>8} {'landmk':>8} {'lines':>8} {'total':>8}   "
          f"fit out med/p95   in med/p95 (mm)   [distance report {'':>1}s]")
    for path in scans():
        body = load_body(path)
        measured = measure(body)
        stack, t_sections = timed(torso_sections, body)
        surface, t_skin = timed(skin_sections, stack.points, stack.heights)
        geometry, t_geometry = timed(TorsoGeometry, surface)
        points, t_landmarks = timed(place_landmarks, geometry, body, measured)
        lines, t_lines = timed(all_feature_lines, geometry, points)
        report, t_report = timed(distance_report, surface, stack, body)
        total = t_sections + t_skin + t_geometry + t_landmarks + t_lines
        name = path.name.replace("_scan_points.wrl", "").replace(".gz", "")
        out, inn = report["outward"], report["inward"]
        print(f"{name:<28} {t_sections:8.2f} {t_skin + t_geometry:8.2f} {t_landmarks:8.2f} {t_lines:8.2f} "
              f"{total:8.2f}   {out['median_mm']:5.2f}/{out['p95_mm']:5.2f}"
              f"   {inn['median_mm']:5.2f}/{inn['p95_mm']:5.2f}"
              f"   [{t_report:.2f}]  ratio to target {total / TARGET_S:.2f}")


if __name__ == "__main__":
    main()
