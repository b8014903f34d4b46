"""Benchmark: the advancing-front mesher against FreeCAD's meshers on the torso, in one run.

    /usr/bin/python3 bench/mesh.py [--repeat N] [--bodies DIR] [--h 10] [--schemes A B C]

For the half-torso face of each shared body (``DIR/*/*_scan_points.wrl``) prints one row
per mesher and size:

- ``AF``: :func:`MTMWorkbench.cad.face_mesher.mesh_face` with h (uniform), with the
  curvature size function (h the largest; the default bound and a looser one, 5e-4,
  giving about 20k triangles on the torso), and uniform at the h that gives about 20,000
  triangles (the speed target: 20k triangles in under 2 s);
- ``MaxLength`` and ``LocalLength`` (SMESH's 1D hypotheses with the Mefisto 2D mesher)
  and ``LinearDeflection`` (OCC's BRepMesh, AngularDeflection 0.5) of
  ``MeshPart.meshFromShape`` at the same h and at the ~20k size; the deflection is the
  one giving about as many triangles as the AF row (found by a few trial meshes).

Then, once ``MTMWorkbench.cad.pieces`` exists, the same for each piece of each cutting
scheme that can be built (no ~20k rows; the AF rows of a scheme's pieces share one edge
book, as conforming seams need, so each piece is meshed once).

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
SCHEMES = ("A", "B", "C")
LOOSE_AREA_ERROR = 5e-4  # a curvature size function with about as many triangles as the ~20k row


def half_torso(body):
    from MTMWorkbench.cad.torso_surface import half_torso_face, skin_sections
    from MTMWorkbench.core.sections import torso_sections

    stack = torso_sections(body)
    return half_torso_face(skin_sections(stack.points, stack.heights))


def scheme_pieces(body, schemes):
    """(scheme, {piece name: face}) for each cutting scheme that can be built, if any can."""
    try:
        from MTMWorkbench.cad.pieces import build_pieces
        from MTMWorkbench.cad.torso_model import build_torso_model
        from MTMWorkbench.core.schemes import load_scheme
    except ImportError:
        return
    from MTMWorkbench.errors import MTMError

    model = build_torso_model(body)
    for scheme in schemes:
        try:
            pieces = build_pieces(model, load_scheme(scheme))
        except MTMError as exc:
            print(f"  scheme {scheme}: {exc}")
            continue
        yield scheme, {name: piece["face"] for name, piece in pieces.items()}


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


def rows_for(face, h, repeat, books=None):
    """Benchmark rows (dicts) for one face, and its exact area (mm^2).

    ``books`` (for the pieces of a scheme, meshed in turn so that their seams conform):
    ``{"h": OccEdgeBook(h), "curvature": (OccEdgeBook(size), size)}`` shared by the
    scheme's pieces; then only the h and curvature rows are made, once each, and not the
    speed rows.
    """
    from MTMWorkbench.cad.face_mesher import mesh_face

    rows = []

    def ours(label, book=None, **options):
        seconds, mesh = best_time(lambda: mesh_face(face, book=book, **options),
                                  repeat if book is None else 1)
        row = figures(mesh.vertices, mesh.triangles, mesh.stats["face_area"])
        row.update(mesher=label, seconds=seconds,
                   core=(mesh.stats["seconds_front"], mesh.stats["seconds_improve"]))
        rows.append(row)
        return mesh

    books = books or {}
    reference = ours(f"AF h={h:g}", h=h, book=books.get("h"))
    exact = reference.stats["face_area"]
    book, size = books.get("curvature", (None, "curvature"))
    ours(f"AF curvature h<={h:g}", h=h, book=book, size_function=size)
    h_20k = math.sqrt(4.0 * exact / (math.sqrt(3.0) * TARGET_TRIANGLES))
    if not books:
        ours(f"AF curvature e={LOOSE_AREA_ERROR:g}", h=h, size_function="curvature",
             max_area_error=LOOSE_AREA_ERROR)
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

    sizes = [(h, "", reference.stats["n_triangles"])]
    if not books:
        sizes.append((h_20k, " (~20k)", TARGET_TRIANGLES))
    for size, tag, count in sizes:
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
    parser.add_argument("--schemes", nargs="*", default=list(SCHEMES),
                        help=f"cutting schemes whose pieces to mesh too (default {' '.join(SCHEMES)})")
    args = parser.parse_args(argv)
    ensure_freecad()
    from MTMWorkbench.cad.face_mesher import OccEdgeBook, OccSurface, curvature_size_function
    from MTMWorkbench.core.body import load_body

    scans = sorted(glob.glob(os.path.join(args.bodies, "*", "*_scan_points.wrl")))
    if not scans:
        print(f"no shared bodies in {args.bodies}")
        return 1
    print(f"{os.cpu_count()} CPUs")
    for scan in scans:
        body = load_body(scan)
        face = half_torso(body)
        rows, exact = rows_for(face, args.h, args.repeat)
        print(f"\n{os.path.basename(scan)}: half torso, exact area {exact:.1f} mm^2 "
              f"(OCC face.Area {face.Area:.1f}, {100 * (face.Area / exact - 1):+.3f} %)")
        print_rows(rows)
        built = False
        for scheme, faces in scheme_pieces(body, args.schemes):
            built = True
            size = curvature_size_function(
                [(f, OccSurface(f.Surface, f.ParameterRange)) for f in faces.values()], args.h)
            books = {"h": OccEdgeBook(args.h), "curvature": (OccEdgeBook(size), size)}
            for name, face in faces.items():
                rows, exact = rows_for(face, args.h, 1, books)
                print(f"\n{os.path.basename(scan)}: scheme {scheme}, {name}, exact area {exact:.1f} mm^2 "
                      f"(OCC face.Area {face.Area:.1f}, {100 * (face.Area / exact - 1):+.3f} %)")
                print_rows(rows)
        if not built:
            print("  (no cutting-scheme pieces yet: MTMWorkbench.cad.pieces is missing)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
