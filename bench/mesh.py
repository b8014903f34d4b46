"""Benchmark: the advancing-front mesher against FreeCAD's meshers on the torso, in one run.

    /usr/bin/python3 bench/mesh.py [--repeat N] [--bodies DIR] [--h 10]

For the half-torso face of each shared body (``DIR/*/*_scan_points.wrl``; the cutting
schemes' pieces are meshed too once they exist) prints one row per mesher and size:

- ``AF``: :func:`MTMWorkbench.cad.face_mesher.mesh_face` with h (uniform), with the
  curvature size function (h the largest; the default bound and a looser one, 5e-4,
  giving about 20k triangles on the torso), and uniform at the h that gives about 20,000
  triangles (the speed target: 20k triangles in under 2 s);
- ``MaxLength`` and ``LocalLength`` (SMESH's 1D hypotheses with the Mefisto 2D mesher)
  and ``LinearDeflection`` (OCC's BRepMesh, AngularDeflection 0.5) of
  ``MeshPart.meshFromShape`` at the same h and at the ~20k size; the deflection is the
  one giving about as many triangles as the AF row (found by a few trial meshes).

Columns: wall time (best of ``--repeat``; for AF the whole ``mesh_face`` call, with the
core's front and improvement passes in brackets), triangles, the minimum-angle
histogram (triangles per bin, degrees), the smallest minimum angle, and the area error
of the flat triangles against the exact area of the face (the quadrature of
:func:`MTMWorkbench.cad.face_mesher.face_area`; OCC's ``face.Area`` is off by
itself, shown in the header). FreeCAD meshes keep their points in single precision.
"""

import argparse
import glob
import math
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402
from flatten import best_time  # noqa: E402  (bench/flatten.py: best wall time of N runs)

BODIES = os.path.join(ROOT, "..", "shared", "bodies")
BINS = (0.0, 10.0, 20.0, 30.0, 90.0)
TARGET_TRIANGLES = 20000
LOOSE_AREA_ERROR = 5e-4  # a curvature size function with about as many triangles as the ~20k row


def half_torso(scan):
    from MTMWorkbench.cad.torso_surface import half_torso_face, skin_sections
    from MTMWorkbench.core.body import load_body
    from MTMWorkbench.core.sections import torso_sections

    stack = torso_sections(load_body(scan))
    return half_torso_face(skin_sections(stack.points, stack.heights))


def pieces_of(scan):
    """(name, face) of every piece to mesh: the half torso until cutting schemes exist."""
    return [("half-torso", half_torso(scan))]


def figures(vertices, triangles, exact_area):
    from MTMWorkbench.core.meshing.quality import min_angles, triangle_areas

    angles = min_angles(vertices, triangles)
    return {"triangles": len(triangles), "histogram": np.histogram(angles, bins=BINS)[0],
            "min_angle": float(angles.min()),
            "area_error": triangle_areas(vertices, triangles).sum() / exact_area - 1.0}


def freecad_mesh(face, **parameters):
    import MeshPart

    mesh = MeshPart.meshFromShape(Shape=face, **parameters)
    points, facets = mesh.Topology
    return np.array([(p.x, p.y, p.z) for p in points]), np.array(facets, dtype=np.int64)


def rows_for(face, h, repeat):
    """Benchmark rows (dicts) for one face."""
    from MTMWorkbench.cad.face_mesher import mesh_face

    rows = []

    def ours(label, **options):
        seconds, mesh = best_time(lambda: mesh_face(face, **options), repeat)
        row = figures(mesh.vertices, mesh.triangles, mesh.stats["face_area"])
        row.update(mesher=label, seconds=seconds,
                   core=(mesh.stats["seconds_front"], mesh.stats["seconds_improve"]))
        rows.append(row)
        return mesh

    reference = ours(f"AF h={h:g}", h=h)
    exact = reference.stats["face_area"]
    ours(f"AF curvature h<={h:g}", h=h, size_function="curvature")
    ours(f"AF curvature e={LOOSE_AREA_ERROR:g}", h=h, size_function="curvature",
         max_area_error=LOOSE_AREA_ERROR)
    h_20k = math.sqrt(4.0 * exact / (math.sqrt(3.0) * TARGET_TRIANGLES))
    ours(f"AF h={h_20k:.2f} (~20k)", h=h_20k)

    def theirs(label, **parameters):
        try:
            seconds, (vertices, triangles) = best_time(lambda: freecad_mesh(face, **parameters), repeat)
        except Exception as exc:  # a peer failing is a result, not a crash of the bench
            rows.append({"mesher": label, "failed": str(exc).splitlines()[0][:60]})
            return
        row = figures(vertices, triangles, exact)
        row.update(mesher=label, seconds=seconds)
        rows.append(row)

    for size, tag, count in ((h, "", reference.stats["n_triangles"]), (h_20k, " (~20k)", TARGET_TRIANGLES)):
        theirs(f"MaxLength={size:.2f}{tag}", MaxLength=size)
        theirs(f"LocalLength={size:.2f}{tag}", LocalLength=size)
        deflection = matched_deflection(face, count)
        theirs(f"LinearDeflection={deflection:.3f}{tag}", LinearDeflection=deflection,
               AngularDeflection=0.5, Relative=False)
    return rows, exact


def matched_deflection(face, triangles, trials=4):
    """The LinearDeflection (mm) giving about as many triangles as ``triangles``.

    The count goes about as 1 / deflection, so a few secant steps from 0.3 mm find it.
    """
    deflection = 0.3
    for _ in range(trials):
        count = len(freecad_mesh(face, LinearDeflection=deflection, AngularDeflection=0.5,
                                 Relative=False)[1])
        deflection *= count / triangles
    return deflection


def print_rows(rows):
    print(f"  {'mesher':<32} {'time s':>14} {'triangles':>9}  {'<10':>6} {'10-20':>6} {'20-30':>6} "
          f"{'>=30':>7}  {'min deg':>7}  {'area err %':>10}")
    for row in rows:
        if "failed" in row:
            print(f"  {row['mesher']:<32} failed: {row['failed']}")
            continue
        core = f" ({row['core'][0]:.2f}+{row['core'][1]:.2f})" if "core" in row else ""
        histogram = " ".join(f"{n:>6}" for n in row["histogram"][:3]) + f" {row['histogram'][3]:>7}"
        print(f"  {row['mesher']:<32} {row['seconds']:>5.2f}{core:<9} {row['triangles']:>9}  {histogram}  "
              f"{row['min_angle']:>7.1f}  {100 * row['area_error']:>+10.4f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="runs per row (best time)")
    parser.add_argument("--bodies", default=BODIES, help="folder of shared bodies")
    parser.add_argument("--h", type=float, default=10.0, help="target edge length, mm")
    args = parser.parse_args(argv)
    ensure_freecad()
    scans = sorted(glob.glob(os.path.join(args.bodies, "*", "*_scan_points.wrl")))
    if not scans:
        print(f"no shared bodies in {args.bodies}")
        return 1
    print(f"{os.cpu_count()} CPUs; cutting schemes A, B, C are not implemented yet: the half torso only")
    for scan in scans:
        for name, face in pieces_of(scan):
            rows, exact = rows_for(face, args.h, args.repeat)
            print(f"\n{os.path.basename(scan)}: {name}, exact area {exact:.1f} mm^2 "
                  f"(OCC face.Area {face.Area:.1f}, {100 * (face.Area / exact - 1):+.3f} %)")
            print_rows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
