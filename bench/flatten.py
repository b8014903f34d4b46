"""Benchmark of the energy-model flattener against FreeCAD's flatmesh and libigl's ARAP, in one run.

    /usr/bin/python3 bench/flatten.py [--relax] [--repeat N] [--body PLY] [--no-arap] [--scaling-only]

Flattens developable patches (cylinder, cone), a 60 degree sphere cap and torso pieces
cut from a shared body's true mesh (~2k, ~10k, the ~12k front-bodice patch and that
patch midpoint-subdivided to ~47k triangles) with ``MTMWorkbench.core.flattening.flatten``
(default tolerance, and a tight one) and with
``flatmesh.FaceUnwrapper(points, triangles).findFlatNodes(5, 0.95)``; prints per mesh
the time, the spring energy W of eq. 1 with EA = 1, the W-rms strain
``sqrt(W / (1/2 sum l3d))``, the largest |strain|, the area error and the flips of each,
and the ratios ours / flatmesh. Timings are wall-clock, best of ``--repeat`` runs.

A libigl ARAP row too (tutorial 503's parametrisation, see ``bench/arap_igl.py``): Debian
has no libigl, so the benchmark makes a virtual environment once (in
``~/.cache/mtm-bench/arap-venv``, with the ``python3`` on PATH or this interpreter),
pip-installs libigl and numpy there from PyPI and runs ARAP in that environment's python
on the same meshes (passed as .npy files); if the environment can't be made it says so and
leaves ARAP out. ARAP's time is that of ``arap_precomputation`` and ``arap_solve`` as the
child measures them, without its start-up, file I/O or harmonic initial guess. Then the
scaling of ours (default options) and ARAP on the front-bodice patch at ~12k, ~47k and
~188k triangles (midpoint-subdivided twice): time, ratio, W-rms, max |strain|, flips and
area error side by side, and each one's growth exponent (slope of log time on log m).
"""

import argparse
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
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
ARAP_VENV = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                         "mtm-bench", "arap-venv")
ARAP_CHILD = os.path.join(HERE, "arap_igl.py")
ARAP_ITERATIONS = 100  # as libigl's tutorial 503
ARAP_PACKAGES = ["libigl>=2.6,<2.7", "numpy"]  # 2.6's nanobind API (arap_precomputation(V, F, dim, b, data))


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


def arap_python(venv=ARAP_VENV):
    """Python of a venv with libigl (made and pip-installed once), or None if it can't be made.

    Parameters
    ----------
    venv : str
        Folder of the environment, reused while its python imports igl.

    Returns
    -------
    str or None
        Path of the environment's python; None after printing one line why not.
    """
    python = os.path.join(venv, "bin", "python")

    def works():
        return os.path.exists(python) and subprocess.run(
            [python, "-c", "import igl, numpy"], capture_output=True).returncode == 0

    if works():
        return python
    # Debian's python3 may lack ensurepip (python3-venv); the one on PATH is tried first.
    makers = [m for m in (shutil.which("python3"), sys.executable) if m]
    reason = "no python3 to make it with"
    for maker in dict.fromkeys(makers):
        shutil.rmtree(venv, ignore_errors=True)
        made = subprocess.run([maker, "-m", "venv", venv], capture_output=True, text=True)
        if made.returncode != 0:
            reason = f"{maker} -m venv failed: {(made.stderr.strip().splitlines() or ['?'])[-1]}"
            continue
        print(f"making the ARAP environment {venv} (pip install {' '.join(ARAP_PACKAGES)}) ...", flush=True)
        pip = subprocess.run([python, "-m", "pip", "install", "--quiet", *ARAP_PACKAGES],
                             capture_output=True, text=True)
        if pip.returncode == 0 and works():
            return python
        reason = f"pip install failed: {(pip.stderr.strip().splitlines() or ['?'])[-1]}"
    shutil.rmtree(venv, ignore_errors=True)
    print(f"libigl ARAP skipped: no environment at {venv} ({reason})")
    return None


def run_arap(python, vertices, triangles):
    """libigl's ARAP parametrisation in the venv's python (``bench/arap_igl.py``).

    Parameters
    ----------
    python : str
        The venv's python (:func:`arap_python`).
    vertices : array_like, shape (n, 3)
    triangles : array_like, shape (m, 3), int

    Returns
    -------
    seconds : float
        ``arap_precomputation`` plus ``arap_solve``, timed in the child.
    uv : ndarray, shape (n, 2)
    times : dict
        The child's times (``initial``, ``precomputation``, ``solve``) and ``libigl`` version.
    """
    with tempfile.TemporaryDirectory(prefix="mtm-arap-") as folder:
        np.save(os.path.join(folder, "vertices.npy"), np.asarray(vertices, dtype=np.float64))
        np.save(os.path.join(folder, "triangles.npy"), np.asarray(triangles, dtype=np.int64))
        subprocess.run([python, ARAP_CHILD, folder, str(ARAP_ITERATIONS)], check=True)
        uv = np.load(os.path.join(folder, "uv.npy"))
        with open(os.path.join(folder, "times.json")) as source:
            times = json.load(source)
    return times["precomputation"] + times["solve"], uv, times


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


def report(name, vertices, triangles, flatmesh, repeat, with_relax, arap=None):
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
    if arap is not None:
        seconds, uv = min((run_arap(arap, vertices, triangles)[:2] for _ in range(repeat)), key=lambda r: r[0])
        rows["libigl ARAP"] = (seconds, metrics(vertices, triangles, uv), "")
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
    if "libigl ARAP" in rows:
        ours, theirs = rows["this, newton"], rows["libigl ARAP"]
        if max(ours[1]["max"], theirs[1]["max"]) < 1e-4:
            w_text = "both keep every edge"
        else:
            w_text = f"W-rms {ours[1]['rms'] / theirs[1]['rms']:.3g}"
        print(f"  ours / ARAP: time {ours[0] / theirs[0]:.2f}, {w_text} (ARAP: precomputation + solve)")


def scaling(patch, arap):
    """Ours (default options) and ARAP on the patch, x4 and x16 by midpoint subdivision.

    Prints time, the ratio ours / ARAP, W-rms, max |strain|, flips and area error of both
    side by side per size, then each one's growth exponent: the least-squares slope of
    log time over log triangle count.

    Parameters
    ----------
    patch : (ndarray (n, 3), ndarray (m, 3))
        Vertices and triangles of the smallest mesh.
    arap : str
        The ARAP venv's python (:func:`arap_python`).
    """
    meshes = [patch]
    for _ in range(2):
        meshes.append(subdivide_midpoint(*meshes[-1]))
    print("\nscaling on the front bodice patch, ours (newton, defaults) and libigl ARAP"
          "\n  (ARAP s: arap_precomputation + arap_solve, timed in its process; init s: its harmonic"
          " initial guess, not in ARAP s; ours: the whole flatten() call)")
    print(f"  {'triangles':>9}{'ours s':>9}{'ARAP s':>9}{'init s':>8}{'ours/ARAP':>10}"
          f"{'W-rms % ours':>13}{'ARAP':>7}{'max|e| % ours':>14}{'ARAP':>7}"
          f"{'flips ours':>11}{'ARAP':>6}{'area % ours':>12}{'ARAP':>9}{'iter':>6}", flush=True)
    sizes, ours_s, arap_s = [], [], []
    for vertices, triangles in meshes:
        start = time.perf_counter()
        piece = flatten(vertices, triangles)
        seconds = time.perf_counter() - start
        ours = metrics(vertices, triangles, piece.uv)
        theirs_s, uv, times = run_arap(arap, vertices, triangles)
        theirs = metrics(vertices, triangles, uv)
        sizes.append(len(triangles))
        ours_s.append(seconds)
        arap_s.append(theirs_s)
        print(f"  {len(triangles):>9d}{seconds:>9.2f}{theirs_s:>9.2f}{times['initial']:>8.2f}"
              f"{seconds / theirs_s:>10.2f}{ours['rms']:>13.3f}{theirs['rms']:>7.3f}"
              f"{ours['max']:>14.2f}{theirs['max']:>7.2f}{ours['flips']:>11d}{theirs['flips']:>6d}"
              f"{ours['area']:>+12.4f}{theirs['area']:>+9.4f}{piece.iterations:>6}", flush=True)
    log_n = np.log(sizes)
    print(f"  growth exponent (time ~ m^k): ours k = {np.polyfit(log_n, np.log(ours_s), 1)[0]:.2f}, "
          f"ARAP k = {np.polyfit(log_n, np.log(arap_s), 1)[0]:.2f} (libigl {times['libigl']}, "
          f"{ARAP_ITERATIONS} iterations)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--relax", action="store_true", help="also time the node relaxation on the torso pieces")
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing on meshes under 5k triangles")
    parser.add_argument("--body", default=BODY, help="true body mesh (PLY) to cut torso pieces from")
    parser.add_argument("--no-arap", action="store_true", help="leave libigl's ARAP out (no venv made)")
    parser.add_argument("--scaling-only", action="store_true",
                        help="only the ours / ARAP scaling on the front bodice (~12k, ~47k, ~188k triangles)")
    args = parser.parse_args()
    arap = None if args.no_arap else arap_python()
    if args.scaling_only:
        if arap is None or not os.path.exists(args.body):
            print("the scaling needs libigl's ARAP and the body mesh")
            return
        scaling(torso_pieces(args.body)[2][1], arap)
        return
    flatmesh = import_flatmesh()
    analytic = [
        ("cylinder patch (developable)", cylinder_patch(n_around=60, n_up=40)),
        ("cone patch (developable)", cone_patch(n_around=60, n_along=40)),
        ("sphere cap 60 deg", sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=30)),
    ]
    for name, (vertices, triangles) in analytic:
        report(name, vertices, triangles, flatmesh, args.repeat, with_relax=True, arap=arap)
    if not os.path.exists(args.body):
        print(f"\n{args.body} not found: torso pieces skipped")
        return
    pieces = torso_pieces(args.body)
    for name, (vertices, triangles) in pieces:
        repeat = args.repeat if len(triangles) < 5000 else 1
        report(name, vertices, triangles, flatmesh, repeat,
               with_relax=args.relax or len(triangles) < 5000, arap=arap)
    if arap is not None:
        scaling(pieces[2][1], arap)


if __name__ == "__main__":
    main()
