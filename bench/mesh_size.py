"""Which mesh is fine enough: the method's errors against the triangle count, in one run.

    /usr/bin/python3 bench/mesh_size.py [SCAN ...] [--errors 2e-4 5e-4 1e-3] [--h 10 15] [--schemes A B C]

For each scan (default: the sample and, where ``../shared`` is present, one slim and one
heavy body of the population) the torso model is built once; then for every largest edge
``h`` (mm) and curvature bound ``max_area_error`` (see
:func:`MTMWorkbench.cad.face_mesher.curvature_size_function`) each scheme is meshed and
flattened with ease and darts, as ``run`` does. One row per (scan, h, bound, scheme):
triangles, seconds, the worst piece's mesh area error (mesh vs exact surface) and
pattern area error (2-D vs 3-D), the worst structure line's length error, each against
the method's bound (:data:`MTMWorkbench.cad.flat_scheme.METHOD_BOUNDS_PCT`), the worst
seam's two flat sides apart (mm, 1 mm allowed), the largest edge strain and each dart's
intake. ``MTMWorkbench.defaults.MESH_SIZE_MM`` and ``MESH_MAX_AREA_ERROR`` are the
coarsest pair whose rows keep every bound with a margin (at most a fifth of it), so the last
column says ``margin`` or names what runs short.
"""

import argparse
import os
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

ensure_freecad()

from MTMWorkbench.cad.flat_scheme import METHOD_BOUNDS_PCT, flatten_scheme  # noqa: E402
from MTMWorkbench.cad.torso_model import build_torso_model  # noqa: E402
from MTMWorkbench.core.body import load_body  # noqa: E402
from MTMWorkbench.core.schemes import as_scheme  # noqa: E402
from MTMWorkbench.defaults import EASE_MM, MESH_MAX_AREA_ERROR, MESH_SIZE_MM  # noqa: E402

SHARED = pathlib.Path(os.environ.get("MTM_SHARED", ROOT.parent / "shared"))
SEAM_TOLERANCE_MM = 1.0
MARGIN = 0.2  # a row keeps its bounds with margin when each error is at most this share of its bound


def default_scans():
    scans = [ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"]
    population = SHARED / "bodies-population"
    for pattern in ("p24_*/*_scan_points.wrl.gz", "p19_*/*_scan_points.wrl.gz"):
        scans += sorted(population.glob(pattern))[:1]
    return scans


def scheme_row(scheme, results):
    """The worst values of one flattened scheme."""
    mesh_err = pattern_err = line_err = strain = 0.0
    line_name = ""
    for name, r in results.items():
        stats, flat = r.mesh.stats, r.flat
        mesh_err = max(mesh_err, abs(100.0 * stats["area_error"]))
        pattern_err = max(pattern_err, abs(flat.area_error_pct))
        strain = max(strain, flat.max_strain_pct)
        for line, (l3, l2) in r.lines.items():
            if l3 > 0 and abs(100.0 * (l2 - l3) / l3) > line_err:
                line_err, line_name = abs(100.0 * (l2 - l3) / l3), f"{name} {line}"
    seam_mm = 0.0
    for seam in scheme.seams:
        a, b = (sum(results[s.piece].lines[st][1] for st in s.stretches) for s in seam.sides)
        seam_mm = max(seam_mm, abs(a - b))
    intakes = {d: round(r.darts[d][1], 1) for r in results.values() for d in r.darts}
    triangles = sum(len(r.flat.triangles) for r in results.values())
    return dict(triangles=triangles, mesh_pct=mesh_err, area_pct=pattern_err, line_pct=line_err, line=line_name,
                seam_mm=seam_mm, strain_pct=strain, intakes=intakes)


def verdict(row, bounds):
    short = [what for what, value, bound in (("area", row["area_pct"], bounds["area"]),
                                             ("mesh", row["mesh_pct"], bounds["area"]),
                                             ("line", row["line_pct"], bounds["line"]),
                                             ("seam", row["seam_mm"], SEAM_TOLERANCE_MM))
             if value > MARGIN * bound]
    return "margin" if not short else "short: " + ", ".join(short)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scans", nargs="*")
    parser.add_argument("--errors", nargs="+", type=float, default=[MESH_MAX_AREA_ERROR, 5e-4, 1e-3, 2e-3])
    parser.add_argument("--h", nargs="+", type=float, default=[MESH_SIZE_MM])
    parser.add_argument("--schemes", nargs="+", default=["A", "B", "C"])
    args = parser.parse_args()
    scans = [pathlib.Path(s) for s in args.scans] or default_scans()
    print(f"defaults: h {MESH_SIZE_MM:g} mm, max_area_error {MESH_MAX_AREA_ERROR:g}; "
          f"'margin': every error within {MARGIN:.0%} of its bound (seams {SEAM_TOLERANCE_MM:g} mm)")
    print("scan                      h   bound   scheme  triangles  seconds  mesh %  area %  line %  seam mm  "
          "max strain %  verdict  (worst line; dart intakes mm)")
    for scan in scans:
        model = build_torso_model(load_body(str(scan)))
        for h in args.h:
            for error in args.errors:
                for name in args.schemes:
                    scheme = as_scheme(name)
                    started = time.perf_counter()
                    results = flatten_scheme(model, scheme, h=h, ease=EASE_MM, max_area_error=error)
                    seconds = time.perf_counter() - started
                    row = scheme_row(scheme, results)
                    print(f"{scan.name[:24]:<24} {h:4g}  {error:6.0e}  {name:<6}  {row['triangles']:9d}  "
                          f"{seconds:7.1f}  {row['mesh_pct']:6.3f}  {row['area_pct']:6.3f}  {row['line_pct']:6.3f}  "
                          f"{row['seam_mm']:7.2f}  "
                          f"{row['strain_pct']:12.1f}  {verdict(row, METHOD_BOUNDS_PCT[name])}  "
                          f"({row['line']}; {row['intakes']})", flush=True)
        print(flush=True)
    return 0


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())
