"""``pieces SCAN --scheme A|B|C --out DIR``: the 3-D pattern pieces of a cutting scheme."""

import json
import os

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import load_body
from MTMWorkbench.defaults import SCHEME

HELP = "cut the half-torso surface into a scheme's pattern pieces; write them as STEP"


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--scheme", default=SCHEME, help="built-in scheme name (A, B, C) or a scheme file (.json)")
    parser.add_argument("--landmarks", metavar="FILE",
                        help="JSON landmarks (mm, scan axes) overriding the detected ones")
    parser.add_argument("--out", "-o", required=True, help="folder for pieces.step")


def scheme_pieces(path, scheme=SCHEME, landmarks_file=None, unit=None, up=None, front=None):
    """Torso model, scheme and pieces of a scan: what ``pieces`` (and later stages) start from."""
    from MTMWorkbench.cad.pieces import build_pieces
    from MTMWorkbench.cad.torso_model import build_torso_model
    from MTMWorkbench.core.schemes import load_scheme

    scheme_data = load_scheme(scheme)
    body = load_body(path, unit=unit, up=up, front=front, landmarks_file=landmarks_file)
    model = build_torso_model(body, landmarks_file=landmarks_file)
    return model, scheme_data, build_pieces(model, scheme_data)


def run(args):
    from MTMWorkbench.cad.pieces import seam_lengths, surface_area
    from MTMWorkbench.cad.torso_surface import export_step

    model, scheme, pieces = scheme_pieces(args.scan, args.scheme, args.landmarks, **scan_overrides(args))
    os.makedirs(args.out, exist_ok=True)
    step = os.path.join(args.out, "pieces.step")
    export_step([p["face"] for p in pieces.values()], step, names=list(pieces))
    report = {
        "scheme": scheme.name,
        "step": step,
        "pieces": [{"name": n, "area_mm2": round(surface_area(p["face"]), 1)} for n, p in pieces.items()],
        "seams": [{k: (round(v, 3) if isinstance(v, float) else v) for k, v in s.items()}
                  for s in seam_lengths(pieces, scheme)],
    }
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        print(f"scheme {scheme.name}: {len(pieces)} pieces -> {step}")
        for piece in report["pieces"]:
            print(f"  {piece['name']:<14} {piece['area_mm2'] / 100.0:9.1f} cm2")
    return 0
