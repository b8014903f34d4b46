"""``run SCAN --scheme A|B|C|all --out DIR``: every stage, from the scan to the pattern files."""

import json
import sys
import time

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.ease import EASE_NAMES, parse_ease
from MTMWorkbench.core.schemes import SEAM_CLASS_ALIASES, SEAM_CLASSES, canonical_seam_class
from MTMWorkbench.defaults import DXF_VERSION, EASE_MM, MESH_SIZE_MM, SCHEMES, SEAM_ALLOWANCE_BY_CLASS_MM
from MTMWorkbench.errors import MTMError

HELP = "the whole run: pattern files (DXF, SVG, tiled PDF, STEP, FCStd) and the error report per scheme"


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--scheme", default=SCHEMES,
                        help="A, B, C, all (default), a comma list, or a scheme file (.json)")
    parser.add_argument("--out", "-o", required=True, help="output folder; DIR/<scheme>/ per scheme, DIR/report.md")
    parser.add_argument("--landmarks", metavar="FILE",
                        help="JSON landmarks (mm, scan axes) overriding the detected ones")
    parser.add_argument("--seam-allowance", action="append", metavar="MM|CLASS=MM",
                        help="seam allowance, mm: one number for every seam (0: the net prototype), or per seam "
                             f"class, repeatable ({', '.join(SEAM_CLASSES)}; "
                             f"{', '.join(f'{a} = {c}' for a, c in SEAM_CLASS_ALIASES.items())}); default by class: "
                             f"{', '.join(f'{k} {v:g}' for k, v in SEAM_ALLOWANCE_BY_CLASS_MM.items())}")
    parser.add_argument("--ease", action="append", metavar="NAME=MM",
                        help=f"wearing ease on the whole body's measure, repeatable: {', '.join(EASE_NAMES)} "
                             f"(default a close-fitting bodice block: "
                             f"{', '.join(f'{k}={v:g}' for k, v in EASE_MM.items())}); none: the body's own surface")
    parser.add_argument("--h", type=float, default=MESH_SIZE_MM, metavar="MM",
                        help=f"target mesh edge length, mm (default {MESH_SIZE_MM:g})")
    parser.add_argument("--size", help="the size the pattern files name (AAMA Size:); default the customer, "
                                       "else the scan's short id (f01 of f01_..._scan_points.wrl)")
    parser.add_argument("--customer", help="whom the pattern is made for: on the files' header text, and their "
                                           "size when --size is not given")
    parser.add_argument("--dxf-version", choices=("R12", "R2000"), default=DXF_VERSION,
                        help=f"pattern.dxf's version (default {DXF_VERSION}, what cutting-room software reads; "
                             "R2000 for FreeCAD's importer)")


def parse_seam_allowance(values):
    """``--seam-allowance`` values -> None (by class), one number, or class -> mm.

    A number sets every class; ``CLASS=MM`` one class (after any number)."""
    if not values:
        return None
    everywhere, by_class = None, {}
    for value in values:
        name, _, mm = value.rpartition("=")
        try:
            number = float(mm)
        except ValueError:
            raise MTMError("--seam-allowance", f"{value!r} is not MM or CLASS=MM") from None
        if not number >= 0 or number == float("inf"):
            raise MTMError("--seam-allowance", f"must be 0 or more mm, got {value!r}")
        if not name:
            everywhere = number
        elif canonical_seam_class(name) is not None:
            by_class[canonical_seam_class(name)] = number
        else:
            raise MTMError("--seam-allowance", f"unknown seam class {name!r} (known: {', '.join(SEAM_CLASSES)})")
    if not by_class:
        return everywhere
    return {**({c: everywhere for c in SEAM_CLASSES} if everywhere is not None else {}), **by_class}


def run(args):
    try:
        from MTMWorkbench.cad.freecad_env import ensure_freecad

        ensure_freecad()
    except ImportError:
        raise MTMError("FreeCAD", "not importable: the run needs Debian's freecad-python3") from None
    from MTMWorkbench.cad.pipeline import run_pipeline

    if not args.h > 0:
        raise MTMError("--h", f"the target edge length must be positive, not {args.h}")
    ease = parse_ease(args.ease, EASE_MM)
    seam_allowance = parse_seam_allowance(args.seam_allowance)
    started = time.perf_counter()

    def progress(stage, text):
        # progress goes to stderr, so that --json output stays one object on stdout
        print(f"[{time.perf_counter() - started:5.1f} s] {text}", file=sys.stderr, flush=True)

    result = run_pipeline(args.scan, args.out, schemes=args.scheme, landmarks_file=args.landmarks,
                          seam_allowance=seam_allowance, h=args.h, progress=progress, ease=ease,
                          size=args.size, customer=args.customer, dxf_version=args.dxf_version,
                          **scan_overrides(args))
    summary = {"out": args.out, "seconds": {k: round(v, 2) for k, v in result.seconds.items()},
               "schemes": {name: {"folder": r.folder, "files": r.files,
                                  "pieces": [p["name"] for p in r.report["pieces"]],
                                  "seam_allowances": {p.name: p.seam_allowance for p in r.pattern.pieces}}
                           for name, r in result.schemes.items()}}
    if args.json:
        print(json.dumps(summary, indent=1))
        return 0
    for name, r in result.schemes.items():
        pieces = r.report["pieces"]
        surface = sum(p["area_surface_mm2"] for p in pieces)
        pattern = sum(p["area_pattern_mm2"] for p in pieces)
        worst = max((abs(c["length_2d_mm"] - c["length_3d_mm"]) / c["length_3d_mm"] * 100.0, c["name"])
                    for c in r.report["curves"])
        print(f"scheme {name}: {len(pieces)} pieces, pattern area {100.0 * (pattern - surface) / surface:+.3f} % "
              f"of the surface, worst line {worst[1]} {worst[0]:.2f} % -> {r.folder}/")
        for path in r.files:
            print(f"  {path}")
    print(f"compared in {args.out}/report.md ({time.perf_counter() - started:.0f} s in all)")
    return 0
