"""Benchmark of the advancing-front mesher on analytic, piece-sized surfaces.

Prints, per surface and target size h (and a row "curv": a curvature size function of at
most 10 mm bounding the interior chordal area deficit, see sizing.py): wall time (best and median of --repeat runs, of
which the front itself), triangle count, minimum angle, share of triangles with a minimum
angle of 30 degrees or more, the minimum-angle histogram, and the mesh's (flat triangles')
area error against the surface's exact area.

    /usr/bin/python3 bench/mesh_core.py [--repeat 3] [--h 10 5 3.7]

FreeCAD's meshers are compared in bench/mesh.py (with the cutting-scheme pieces), not here.
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from MTMWorkbench.core.meshing import TrimEdge, discretise_boundary, mesh_piece  # noqa: E402
from MTMWorkbench.core.meshing.quality import ANGLE_BINS, check_triangulation  # noqa: E402
from MTMWorkbench.core.meshing.sizing import curvature_size  # noqa: E402
from MTMWorkbench.core.meshing.surfaces import Cylinder, Plane, Sphere, Torus  # noqa: E402


def rectangle(u0, v0, u1, v1):
    corners = [(u0, v0), (u1, v0), (u1, v1), (u0, v1)]
    return [TrimEdge(f"side-{i}", np.array([corners[i], corners[(i + 1) % 4]], dtype=float))
            for i in range(4)]


def panel_with_armhole(radius):
    """A 300 x 400 mm cylinder panel whose top-right corner is an 80 mm concave arc."""
    arc = 80.0

    def armhole(t):  # about the corner, from the side (150, 320) round to the top (70, 400)
        angle = -0.5 * np.pi - 0.5 * np.pi * np.asarray(t)
        return np.column_stack([(150.0 + arc * np.cos(angle)) / radius,
                                400.0 + arc * np.sin(angle)])

    u0, u1 = -150.0 / radius, 150.0 / radius
    loop = [TrimEdge("hem", np.array([(u0, 0.0), (u1, 0.0)])),
            TrimEdge("side", np.array([(u1, 0.0), (u1, 400.0 - arc)])),
            TrimEdge("armhole", armhole),
            TrimEdge("shoulder", np.array([(u1 - arc / radius, 400.0), (u0, 400.0)])),
            TrimEdge("centre", np.array([(u0, 400.0), (u0, 0.0)]))]
    # the cylinder is developable: its area is the developed (arc length, height) area
    return loop, 300.0 * 400.0 - np.pi * arc ** 2 / 4


def cases():
    """(label, surface, loops, exact area mm^2)."""
    sphere_150, sphere_100 = Sphere(150.0), Sphere(100.0)
    torus = Torus(400.0, 150.0)
    armhole, armhole_area = panel_with_armhole(150.0)
    return [
        ("plane 300x400", Plane(), [rectangle(0.0, 0.0, 300.0, 400.0)], 120000.0),
        ("cylinder R150 300x400", Cylinder(150.0), [rectangle(-1.0, 0.0, 1.0, 400.0)], 120000.0),
        ("cylinder R150 armhole", Cylinder(150.0), [armhole], armhole_area),
        ("torus 400/150 385x300", torus, [rectangle(-0.35, -1.0, 0.35, 1.0)],
         torus.area_inside(np.array([(-0.35, -1.0), (0.35, -1.0), (0.35, 1.0), (-0.35, 1.0)]))),
        ("sphere R150 cap 1 rad", sphere_150,
         [[TrimEdge("rim", sphere_150.cap_boundary((1.0, 0.0, 0.0), 1.0))]], sphere_150.cap_area(1.0)),
        ("sphere R100 cap 1.2 rad", sphere_100,
         [[TrimEdge("rim", sphere_100.cap_boundary((1.0, 0.0, 0.0), 1.2))]], sphere_100.cap_area(1.2)),
    ]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per case (timing)")
    parser.add_argument("--h", type=float, nargs="+", default=[10.0, 5.0, 3.7],
                        help="target edge lengths, mm")
    parser.add_argument("--area-error", type=float, default=3e-4,
                        help="interior chordal bound of the extra curvature-size row ('curv')")
    args = parser.parse_args(argv)
    bins = "/".join(f"{a}-{b}" for a, b in zip(ANGLE_BINS[:-1], ANGLE_BINS[1:]))
    print(f"{'surface':26s} {'h':>5s} {'tris':>6s} {'best s':>7s} {'median':>7s} {'front':>6s} "
          f"{'min deg':>7s} {'>=30':>7s} {'area err %':>10s}  histogram {bins} deg")
    for label, surface, loops, exact in cases():
        box = discretise_boundary(surface, loops, h=10.0).uv
        curvature = curvature_size(surface, box.min(axis=0), box.max(axis=0), h=10.0,
                                   max_area_error=args.area_error)
        for h in args.h + [curvature]:
            times, mesh = [], None
            for _ in range(args.repeat):
                started = time.perf_counter()
                mesh = mesh_piece(surface, loops, h=h)
                times.append(time.perf_counter() - started)
            stats = mesh.stats
            segments = np.concatenate([np.column_stack([loop, np.roll(loop, -1)])
                                       for loop in mesh.boundary_loops])
            problems = check_triangulation(mesh.uv, mesh.triangles, segments)
            h_text = "curv" if callable(h) else f"{h:5.1f}"
            print(f"{label:26s} {h_text:>5s} {stats['n_triangles']:6d} {min(times):7.3f} "
                  f"{statistics.median(times):7.3f} {stats['seconds_front']:6.3f} "
                  f"{stats['min_angle']:7.1f} {100 * stats['fraction_min_angle_30']:6.2f}% "
                  f"{100 * (stats['area'] - exact) / exact:+10.4f}  "
                  f"{stats['angle_histogram']}{'  INVALID: ' + '; '.join(problems) if problems else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
