"""``mesh SCAN --out DIR``: triangulate the pieces of a scan's torso, one OBJ per piece.

Pipeline: read and prepare the scan, cut its torso sections, skin them with a B-spline
surface, take the half torso (the subject's right), mesh it with the advancing front
(:func:`MTMWorkbench.cad.face_mesher.mesh_faces`). With ``--scheme`` the pieces of that
cutting scheme are meshed together (shared seam nodes); without, the whole half torso is
one piece, ``half-torso``. Needs FreeCAD (Debian's
freecad-python3) for the B-spline surface.
"""

import json
import os

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.defaults import MESH_SIZE_MM
from MTMWorkbench.errors import MTMError

HELP = "triangulate the pieces of the torso surface (advancing front); one OBJ file per piece"

SIZES = ("curvature", "uniform")


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--out", "-o", required=True,
                        help="folder to write the pieces' .obj files to (made if missing)")
    parser.add_argument("--h", type=float, default=MESH_SIZE_MM, dest="h", metavar="MM",
                        help=f"target edge length, mm (default {MESH_SIZE_MM:g}; with --size curvature the "
                             "largest one)")
    parser.add_argument("--size", choices=SIZES, default="curvature",
                        help="curvature (default): finer where flat triangles or straight chords would lose "
                             "more than about 0.05 %% of the area; uniform: h everywhere")
    parser.add_argument("--scheme", metavar="NAME",
                        help="cutting scheme (A, B, C or a scheme file): mesh its pieces, neighbours conforming "
                             "along their seams (default: the whole half torso as one piece)")
    parser.add_argument("--landmarks", metavar="FILE",
                        help="JSON landmarks (mm, scan axes) overriding the detected ones")


def mesh_scan(scan, out, h=MESH_SIZE_MM, size="curvature", overrides=None, scheme=None, landmarks_file=None):
    """Mesh the pieces of a scan's torso and write ``<out>/<piece>.obj``; a report as a dict.

    Raises
    ------
    MTMError
        Unreadable scan, no torso, FreeCAD missing, or a piece the mesher cannot take.
    """
    try:
        from MTMWorkbench.cad.freecad_env import ensure_freecad

        ensure_freecad()
    except ImportError:
        raise MTMError("FreeCAD", "not importable: meshing needs Debian's freecad-python3") from None
    from MTMWorkbench.cad.face_mesher import mesh_faces
    from MTMWorkbench.cad.torso_surface import half_torso_face, skin_sections
    from MTMWorkbench.core.body import load_body
    from MTMWorkbench.core.readers.obj import write_obj
    from MTMWorkbench.core.sections import torso_sections

    if not h > 0:
        raise MTMError("--h", f"the target edge length must be positive, not {h}")
    if scheme is not None:
        from MTMWorkbench.cli.pieces import scheme_pieces

        _, _, cut = scheme_pieces(scan, scheme, landmarks_file, **(overrides or {}))
        pieces = {name: piece["face"] for name, piece in cut.items()}
    else:
        body = load_body(scan, landmarks_file=landmarks_file, **(overrides or {}))
        stack = torso_sections(body)
        pieces = {"half-torso": half_torso_face(skin_sections(stack.points, stack.heights))}
    meshes = mesh_faces(list(pieces.values()), h=h, names=list(pieces),
                        size_function="curvature" if size == "curvature" else None)
    os.makedirs(out, exist_ok=True)
    report = {"scan": str(scan), "out": str(out), "h_mm": h, "size": size, "pieces": []}
    for name, mesh in meshes.items():
        path = os.path.join(out, f"{name}.obj")
        stats = mesh.stats
        write_obj(path, mesh.vertices, mesh.triangles,
                  comment=f"{name} of {scan}, meshed by MTM Workbench (advancing front, h {h} mm, "
                          f"{size} size)")
        report["pieces"].append({
            "name": name,
            "file": path,
            "vertices": stats["n_vertices"],
            "triangles": stats["n_triangles"],
            "min_angle_deg": stats["min_angle"],
            "percent_min_angle_30": 100.0 * stats["fraction_min_angle_30"],
            "angle_histogram": stats["angle_histogram"],
            "mesh_area_mm2": stats["area"],
            "face_area_mm2": stats["face_area"],
            "occ_face_area_mm2": stats["occ_face_area"],
            "area_error_pct": 100.0 * stats["area_error"],
            "seconds": stats["seconds"],
        })
    return report


def run(args):
    report = mesh_scan(args.scan, args.out, h=args.h, size=args.size, overrides=scan_overrides(args),
                       scheme=args.scheme, landmarks_file=args.landmarks)
    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    for piece in report["pieces"]:
        print(f"{piece['file']}: {piece['triangles']} triangles, {piece['vertices']} vertices")
        under_30 = sum(piece["angle_histogram"][:3])
        print(f"  min angle    {piece['min_angle_deg']:.1f} deg  ({under_30} triangles under 30 deg)")
        print(f"  area error   {piece['area_error_pct']:+.4f} %  (mesh {piece['mesh_area_mm2']:.1f} mm^2, "
              f"surface {piece['face_area_mm2']:.1f} mm^2)")
        print(f"  seconds      {piece['seconds']:.2f}")
    return 0
