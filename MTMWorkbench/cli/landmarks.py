"""``landmarks SCAN --out FILE``: detected landmarks as an editable JSON file."""

import json

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import load_body
from MTMWorkbench.core.landmarks import write_landmarks

HELP = "find the landmarks on the torso surface and write them as JSON (mm, scan axes) to edit"


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--out", "-o", required=True, help="landmark file to write (.json)")
    parser.add_argument("--landmarks", metavar="FILE", help="landmarks to start from (override detection)")


def run(args):
    from MTMWorkbench.cad.torso_model import build_torso_model
    from MTMWorkbench.core.landmarks import LANDMARKS

    body = load_body(args.scan, **scan_overrides(args))
    model = build_torso_model(body, landmarks_file=args.landmarks)
    points = {k: v for k, v in model.landmarks.items() if k in LANDMARKS}
    write_landmarks(args.out, points, body.frame, source=str(args.scan))
    if args.json:
        print(json.dumps({"out": args.out, "landmarks": sorted(points)}))
    else:
        print(f"wrote {len(points)} landmarks to {args.out}; edit and pass back with --landmarks")
    return 0
