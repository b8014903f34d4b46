"""Benchmark of the energy-model flattener against FreeCAD's flatmesh, in one run.

    /usr/bin/python3 bench/flatten.py [--relax] [--repeat N] [--body PLY]

Flattens developable patches (cylinder, cone), a 60 degree sphere cap and torso pieces
cut from a shared body's true mesh (~2k, ~10k, the ~12k front-bodice patch and that
patch midpoint-subdivided to ~47k triangles) with ``MTMWorkbench.core.flattening.flatten``
(default tolerance, and a tight one) and with
``flatmesh.FaceUnwrapper(points, triangles).findFlatNodes(5, 0.95)``; prints per mesh
the time, the spring energy W of eq. 1 with EA = 1, the W-rms strain
``sqrt(W / (1/2 sum l3d))``, the largest |strain|, the area error and the flips of each,
and the ratios ours / flatmesh. Timings are wall-clock, best of ``--repeat`` runs.
"""

import argparse
import glob
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "tests"))

from scipy.sparse import coo_matrix, csgraph  # noqa: E402

from MTMWorkbench.core.flattening import flatten, mesh_edges  # noqa: E402
from MTMWorkbench.core.readers import read_scan  # noqa: E402
from meshes import cone_patch, cylinder_patch, sphere_cap, subdivide_midpoint  # noqa: E402

BODY = os.path.join(ROOT, "..", "shared", "bodies", "f01_avg_young_female",
                    "f01_avg_young_female_true.ply")
WAIST_Z, TOP_Z = 1058.0, 1300.0
DEEP_TOL = 1e-5  # a second run to (nearly) the minimum, to show what the default leaves


def import_flatmesh():
    """FreeCAD's flatmesh in module mode (see docs/freecad-0.20-notes), or None."""
    sys.path.append("/usr/lib/freecad-python3/lib")
    sys.path.extend(sorted(glob.glob("/usr/share/freecad/Mod/*")))
    try:
        import FreeCAD  # noqa: F401
        import flatmesh
    except ImportError as exc:
        print(f"flatmesh not available ({exc}); only this flattener is timed")
        return None
    return flatmesh


def largest_patch(vertices, faces, keep_vertex):
    """Largest edge-connected set of triangles whose three vertices are all kept,
    re-indexed to its own vertices."""
    faces = faces[keep_vertex[faces].all(axis=1)]
    edges, triangle_edges = mesh_edges(faces)
    side = triangle_edges.ravel()
    order = np.argsort(side, kind="stable")
    shared = side[order][1:] == side[order][:-1]
    a, b = order[:-1][shared] // 3, order[1:][shared] // 3
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(faces), len(faces)))
    _, label = csgraph.connected_components(graph, directed=False)
    faces = faces[label == np.argmax(np.bincount(label))]
    used = np.unique(faces)
    index = np.full(len(vertices), -1)
    index[used] = np.arange(len(used))
    return vertices[used], index[faces]


def torso_pieces(path):
    """Pieces of the subject's right torso between waist and bust-top heights (mm)."""
    scan = read_scan(path)
    v, f = scan.points, scan.faces
    x, y, z = v.T
    right, front, back = x > 0, y > 0, y < 0
    band = (z > WAIST_Z) & (z < TOP_Z)
    torso = x < 140.0  # the arm hangs beyond
    front_patch = largest_patch(v, f, right & front & torso & (z > WAIST_Z) & (z < 1280.0))
    return [
        ("torso abdomen ~2k", largest_patch(v, f, right & front & (x < 70) & (z > WAIST_Z)
                                            & (z < 1140.0))),
        ("torso back ~10k", largest_patch(v, f, right & back & torso & band)),
        ("front bodice ~12k", front_patch),
        ("front bodice x4 ~47k", subdivide_midpoint(*front_patch)),
    ]


def metrics(vertices, triangles, uv):
    """W (EA = 1), W-rms %, max |strain| %, area error %, flips of a flat map."""
    edges, _ = mesh_edges(triangles)
    rest = np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)
    flat = np.linalg.norm(uv[edges[:, 1]] - uv[edges[:, 0]], axis=1)
    strain = (flat - rest) / rest
    energy = 0.5 * float(np.sum(rest * strain ** 2))
    p = vertices[triangles]
    area_3d = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    q = uv[triangles]
    signed = 0.5 * ((q[:, 1, 0] - q[:, 0, 0]) * (q[:, 2, 1] - q[:, 0, 1])
                    - (q[:, 1, 1] - q[:, 0, 1]) * (q[:, 2, 0] - q[:, 0, 0]))
    # A mirrored result is not folded: count against the majority orientation.
    sign = 1.0 if signed.sum() >= 0 else -1.0
    flips = int(np.sum(sign * signed <= 0))
    return {
        "W": energy,
        "rms": 100.0 * np.sqrt(energy / (0.5 * rest.sum())),
        "max": 100.0 * float(np.abs(strain).max()),
        "area": 100.0 * (abs(signed.sum()) - area_3d) / area_3d,
        "flips": flips,
    }


def best_time(run, repeat):
    best, result = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return best, result


def run_flatmesh(flatmesh, vertices, triangles):
    unwrapper = flatmesh.FaceUnwrapper(vertices, triangles.astype(np.int64))
    unwrapper.findFlatNodes(5, 0.95)
    return np.asarray(unwrapper.ze_nodes, dtype=np.float64)


def report(name, vertices, triangles, flatmesh, repeat, with_relax):
    print(f"\n{name}: {len(vertices)} vertices, {len(triangles)} triangles")
    print(f"  {'method':<22}{'time s':>9}{'W (EA=1)':>12}{'W-rms %':>9}{'max|e| %':>10}"
          f"{'area %':>10}{'flips':>7}{'iter':>6}")
    rows = {}
    methods = [("this, newton", dict(method="newton")),
               (f"this, newton tol {DEEP_TOL:g}", dict(method="newton", tol=DEEP_TOL))]
    if with_relax:
        methods.append(("this, relax", dict(method="relax")))
    for label, options in methods:
        seconds, piece = best_time(lambda: flatten(vertices, triangles, **options), repeat)
        rows[label] = (seconds, metrics(vertices, triangles, piece.uv), piece.iterations)
    if flatmesh is not None:
        seconds, uv = best_time(lambda: run_flatmesh(flatmesh, vertices, triangles), repeat)
        rows["FreeCAD flatmesh"] = (seconds, metrics(vertices, triangles, uv), "")
    for label, (seconds, m, iterations) in rows.items():
        print(f"  {label:<22}{seconds:>9.3f}{m['W']:>12.5g}{m['rms']:>9.3f}{m['max']:>10.2f}"
              f"{m['area']:>+10.4f}{m['flips']:>7d}{str(iterations):>6}")
    if "FreeCAD flatmesh" in rows:
        ours, theirs = rows["this, newton"], rows["FreeCAD flatmesh"]
        if max(ours[1]["max"], theirs[1]["max"]) < 1e-4:
            w_text = "both keep every edge (W zero to rounding)"
        else:
            w_text = f"W {ours[1]['W'] / theirs[1]['W']:.3g}"
        print(f"  ours / flatmesh: time {ours[0] / theirs[0]:.2f}, {w_text}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--relax", action="store_true", help="also time the node relaxation on the torso pieces")
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing on meshes under 5k triangles")
    parser.add_argument("--body", default=BODY, help="true body mesh (PLY) to cut torso pieces from")
    args = parser.parse_args()
    flatmesh = import_flatmesh()
    analytic = [
        ("cylinder patch (developable)", cylinder_patch(n_around=60, n_up=40)),
        ("cone patch (developable)", cone_patch(n_around=60, n_along=40)),
        ("sphere cap 60 deg", sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=30)),
    ]
    for name, (vertices, triangles) in analytic:
        report(name, vertices, triangles, flatmesh, args.repeat, with_relax=True)
    if not os.path.exists(args.body):
        print(f"\n{args.body} not found: torso pieces skipped")
        return
    for name, (vertices, triangles) in torso_pieces(args.body):
        repeat = args.repeat if len(triangles) < 5000 else 1
        report(name, vertices, triangles, flatmesh, repeat,
               with_relax=args.relax or len(triangles) < 5000)


if __name__ == "__main__":
    main()
