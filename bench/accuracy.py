"""Accuracy of the whole chain against the method's Tables 1 and 2.

For each shared body and schemes A, B and C: pieces -> advancing-front meshes (h = 10 mm,
curvature size) -> energy-model flattening with stiff structure lines (every boundary
stretch of every piece) -> the area error of each piece (3-D surface vs 2-D pattern) and
the length error of every boundary stretch (3-D vs 2-D), next to the method's bounds.
Run with ``/usr/bin/python3 bench/accuracy.py [STRUCTURE_STIFFNESS]`` \
(default: flat_scheme.DEFAULT_STRUCTURE_STIFFNESS).
"""

import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

ensure_freecad()

from MTMWorkbench.cad.flat_scheme import DEFAULT_STRUCTURE_STIFFNESS, METHOD_BOUNDS_PCT, flatten_scheme  # noqa: E402
from MTMWorkbench.cad.torso_model import build_torso_model  # noqa: E402
from MTMWorkbench.core.body import load_body  # noqa: E402


def main():
    stiffness = float(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_STRUCTURE_STIFFNESS
    bodies = sorted((ROOT.parent / "shared" / "bodies").glob("*/*_scan_points.wrl"))
    bodies = bodies or [ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"]
    print(f"structure-line stiffness x{stiffness:g}; method's bounds (area %, line %): "
          + ", ".join(f"{k} {v['area']}/{v['line']}" for k, v in METHOD_BOUNDS_PCT.items()))
    for path in bodies:
        model = build_torso_model(load_body(path))
        for scheme in ("A", "B", "C"):
            bounds = METHOD_BOUNDS_PCT[scheme]
            start = time.perf_counter()
            result = flatten_scheme(model, scheme, structure_stiffness=stiffness)
            seconds = time.perf_counter() - start
            for name, r in result.items():
                flat = r.flat
                errors = {k: 100.0 * (l2 - l3) / l3 for k, (l3, l2) in r.lines.items()}
                worst = max(errors, key=lambda k: abs(errors[k]))
                ok = abs(flat.area_error_pct) <= bounds["area"] and abs(errors[worst]) <= bounds["line"]
                print(f"{path.name[:24]:<24} {scheme} {name:<13} {len(flat.triangles):6d} tris  "
                      f"mesh {100 * r.mesh.stats['area_error']:+.3f} %  pattern area {flat.area_error_pct:+.3f} %  "
                      f"W-rms {flat.rms_strain_pct:.2f} %  flips {flat.flips}  "
                      f"worst line {worst} {errors[worst]:+.2f} %"
                      f"  {'within' if ok else 'OUTSIDE'} the method's bounds")
            print(f"{'':<24} {scheme} mesh + flatten {seconds:.1f} s")


if __name__ == "__main__":
    main()
