"""``flatten IN.obj OUT.obj``: lay a triangle mesh piece flat by the energy model."""

import json
import sys

import numpy as np

from MTMWorkbench.core.flattening import DEFAULT_AREA_TOLERANCE, METHODS, flatten
from MTMWorkbench.core.readers import read_scan, write_obj
from MTMWorkbench.errors import GeometryError

HELP = "flatten a triangle mesh piece (OBJ) into the plane; writes the same vertices with z = 0"


def add_arguments(parser):
    parser.add_argument("mesh", help="piece to flatten: a triangle mesh (.obj; .ply, .stl read too)")
    parser.add_argument("output", help="flat piece written as .obj: the same vertices, same order, z = 0")
    parser.add_argument("--method", choices=METHODS, default="newton",
                        help="newton: global quasi-Newton minimiser (default); "
                             "relax: the method's node-wise relaxation")
    parser.add_argument("--area-tolerance", type=float, default=DEFAULT_AREA_TOLERANCE, metavar="EPS",
                        help=f"largest relative area error |A2d - A3d| / A3d (default {DEFAULT_AREA_TOLERANCE})")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def flatten_file(path, output, method="newton", area_tolerance=DEFAULT_AREA_TOLERANCE):
    """Flatten the mesh in ``path``, write it to ``output``; the report as a dict.

    Raises
    ------
    ScanError
        The file cannot be read.
    GeometryError
        No faces, non-finite vertices, or a mesh :func:`flatten` refuses (the message
        names ``path``).
    """
    scan = read_scan(path)
    # The reader drops non-finite points and re-numbers the rest; the output must keep
    # the input's vertices and order, so refuse instead.
    for warning in scan.warnings:
        if "non-finite" in warning:
            raise GeometryError(path, f"vertices with NaN or infinite coordinates ({warning})")
    if scan.faces is None or not len(scan.faces):
        raise GeometryError(path, "no faces: flatten needs a triangle mesh, not a point set")
    try:
        piece = flatten(scan.points, scan.faces, method=method, area_tolerance=area_tolerance)
    except GeometryError as error:
        raise GeometryError(path, error.problem) from None
    flat = np.column_stack([piece.uv, np.zeros(len(piece.uv))])
    write_obj(output, flat, piece.triangles,
              comment=f"flattened from {path} by MTM Workbench ({piece.method})")
    return {
        "input": str(path),
        "output": str(output),
        "vertices": int(len(piece.uv)),
        "triangles": int(len(piece.triangles)),
        "method": piece.method,
        "area_3d_mm2": piece.area_3d,
        "area_2d_mm2": piece.area_2d,
        "area_error_pct": piece.area_error_pct,
        "max_strain_pct": piece.max_strain_pct,
        "rms_strain_pct": piece.rms_strain_pct,
        "energy": piece.energy,
        "energy_unit": piece.energy_unit,
        "flips": piece.flips,
        "iterations": piece.iterations,
        "converged": piece.converged,
        "seconds": piece.seconds,
        "warnings": list(scan.warnings) + list(piece.warnings),
    }


def run(args):
    report = flatten_file(args.mesh, args.output, method=args.method,
                          area_tolerance=args.area_tolerance)
    if args.json:
        print(json.dumps(report, indent=1))
        return 0
    for warning in report["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"{report['output']}: {report['vertices']} vertices, {report['triangles']} triangles "
          f"flattened ({report['method']})")
    print(f"  area error   {report['area_error_pct']:+.4f} %")
    print(f"  max strain   {report['max_strain_pct']:.3f} %  (rms {report['rms_strain_pct']:.3f} %)")
    print(f"  energy       {report['energy']:.6g}")
    print(f"  flips        {report['flips']}")
    print(f"  seconds      {report['seconds']:.3f}  ({report['iterations']} iterations)")
    return 0
