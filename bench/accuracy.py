"""Accuracy of the whole chain against the method's Tables 1 and 2.

For each shared body and schemes A and B: pieces -> advancing-front meshes (h = 10 mm,
curvature size) -> energy-model flattening with stiff structure lines (the boundary
lines of every piece) -> area error of each piece (3-D surface vs 2-D pattern) and the
length error of every boundary line (3-D vs 2-D), printed next to the method's bounds
(Yang & Zhang, Tables 1 and 2: model A area 0.50 %, lines 3.10 %; model B 0.27 %, 1.51 %).
Run with ``/usr/bin/python3 bench/accuracy.py [STRUCTURE_STIFFNESS]``.
"""

import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

ensure_freecad()

from MTMWorkbench.cad.face_mesher import mesh_faces  # noqa: E402
from MTMWorkbench.cad.pieces import build_pieces, load_scheme, stretch_edges  # noqa: E402
from MTMWorkbench.cad.torso_model import build_torso_model  # noqa: E402
from MTMWorkbench.core.body import load_body  # noqa: E402
from MTMWorkbench.core.flattening import flatten  # noqa: E402

METHOD_BOUNDS = {"A": (0.50, 3.10), "B": (0.27, 1.51)}  # area %, line %


def stretch_names(pieces):
    names = {}
    for piece in pieces.values():
        cycle = piece["boundary"]
        for (a, b), edge in zip(zip(cycle, cycle[1:] + cycle[:1]), stretch_edges(piece)):
            names[edge.hashCode()] = "-".join(sorted((a, b)))
    return names


def scheme_accuracy(model, scheme_name, stiffness):
    pieces = build_pieces(model, load_scheme(scheme_name))
    meshes = mesh_faces([p["face"] for p in pieces.values()], h=10.0, names=list(pieces),
                        size_function="curvature", edge_names=stretch_names(pieces))
    rows = []
    for name, mesh in meshes.items():
        paths = [np.asarray(nodes) for nodes in mesh.boundary_nodes.values()]
        start = time.perf_counter()
        flat = flatten(mesh.vertices, mesh.triangles, structure_edges=paths, structure_stiffness=stiffness)
        seconds = time.perf_counter() - start
        lines = {}
        for line, nodes in mesh.boundary_nodes.items():
            nodes = np.asarray(nodes)
            length_3d = np.linalg.norm(np.diff(mesh.vertices[nodes], axis=0), axis=1).sum()
            length_2d = np.linalg.norm(np.diff(flat.uv[nodes], axis=0), axis=1).sum()
            lines[line] = 100.0 * (length_2d - length_3d) / length_3d
        rows.append((name, len(mesh.triangles), mesh.stats["area_error"] * 100.0, flat.area_error_pct,
                     flat.rms_strain_pct, flat.flips, lines, seconds))
    return rows


def main():
    stiffness = float(sys.argv[1]) if len(sys.argv) > 1 else 100.0
    bodies = sorted((ROOT.parent / "shared" / "bodies").glob("*/*_scan_points.wrl"))
    bodies = bodies or [ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"]
    print(f"structure-line stiffness x{stiffness:g}; bounds from the method: A area 0.50 % lines 3.10 %, "
          f"B area 0.27 % lines 1.51 %")
    for path in bodies:
        model = build_torso_model(load_body(path))
        for scheme in ("A", "B"):
            area_bound, line_bound = METHOD_BOUNDS[scheme]
            for name, tris, mesh_err, area_err, rms, flips, lines, seconds in scheme_accuracy(model, scheme, stiffness):
                worst = max(lines, key=lambda k: abs(lines[k]))
                ok = abs(area_err) <= area_bound and abs(lines[worst]) <= line_bound
                print(f"{path.name[:24]:<24} {scheme} {name:<13} {tris:6d} tris  mesh {mesh_err:+.3f} %  "
                      f"pattern area {area_err:+.3f} %  W-rms {rms:.2f} %  flips {flips}  worst line {worst} "
                      f"{lines[worst]:+.2f} %  {seconds:.2f} s  {'within' if ok else 'OUTSIDE'} the method's bounds")


if __name__ == "__main__":
    main()
