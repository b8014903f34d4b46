"""A landmark move from a script: how long until the feature lines and the pieces follow.

    /usr/bin/python3 bench/landmark_move.py [SCAN] [--scheme B] [--repeat 3]

Builds the torso document of SCAN (default: the sample) with the scheme's Pattern pieces,
then moves BP 20 mm up the bust (and back) ``--repeat`` times and prints the best time of
each part of the recompute: the Landmarks object, the feature lines, the pieces. The peer,
measured in the same run, is building the torso model and cutting the pieces from scratch
(what a move cost before the document was parametric); the ratios are against it.
Targets (issue 16): lines within 0.5 s of the move, pieces within 2 s.
"""

import argparse
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

FreeCAD = ensure_freecad()

from MTMWorkbench.cad.import_scan import add_torso_model, import_scan  # noqa: E402
from MTMWorkbench.cad.landmark_objects import landmark_points, set_landmark  # noqa: E402
from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces, piece_children  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scan", nargs="?", default=str(ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"))
    parser.add_argument("--scheme", default="B")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    doc = FreeCAD.newDocument("LandmarkMove")
    _, sections = import_scan(args.scan, doc=doc)
    started = time.perf_counter()
    _, landmarks, lines = add_torso_model(doc, sections)
    parent, _ = make_pattern_pieces(doc, landmarks, args.scheme)
    rebuild = time.perf_counter() - started
    pieces = [parent] + piece_children(parent)
    home = landmark_points(landmarks)["BP"]
    best = {"landmarks": np.inf, "lines": np.inf, "pieces": np.inf}
    for i in range(2 * args.repeat):
        set_landmark(landmarks, "BP", home + (np.array([0.0, -4.0, 20.0]) if i % 2 == 0 else 0.0))
        times = {}
        for part, objects in (("landmarks", [landmarks]), ("lines", lines), ("pieces", pieces)):
            started = time.perf_counter()
            doc.recompute(objects)
            times[part] = time.perf_counter() - started
        broken = [o.Label for o in doc.Objects if "Invalid" in o.State]
        if broken:
            raise SystemExit(f"the move left {', '.join(broken)} invalid")
        best = {k: min(best[k], times[k]) for k in best}
    lines_at = best["landmarks"] + best["lines"]
    pieces_at = lines_at + best["pieces"]
    print(f"{pathlib.Path(args.scan).name}, scheme {args.scheme}: building the torso model and its pieces "
          f"{rebuild:.2f} s (the peer)")
    print(f"  move BP: landmarks {best['landmarks']:.2f} s, feature lines {best['lines']:.2f} s, "
          f"pieces {best['pieces']:.2f} s (best of {args.repeat} moves and returns)")
    print(f"  lines follow in {lines_at:.2f} s ({lines_at / rebuild:.2f} x the peer; target 0.5 s), "
          f"pieces in {pieces_at:.2f} s ({pieces_at / rebuild:.2f} x; target 2 s)")
    FreeCAD.closeDocument(doc.Name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
