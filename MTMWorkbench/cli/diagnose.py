"""``diagnose SCAN --out DIR``: pictures of what each stage finds, for a scan that fails or looks wrong."""

import json
import sys

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.diagnosis import diagnose, write_diagnosis

HELP = ("pictures of the cleaned scan (front, side, back) with its levels, arm cuts, sections and "
        "landmarks, drawn up to the stage that fails")

EXIT_STAGE_FAILED = 2


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--out", "-o", required=True,
                        help="output folder: front.png, side.png, back.png and diagnosis.png (all three)")
    parser.add_argument("--landmarks", metavar="FILE",
                        help="JSON landmarks (mm, scan axes) overriding the detected ones")


def run(args):
    d = diagnose(args.scan, landmarks_file=args.landmarks, **scan_overrides(args))
    files = write_diagnosis(d, args.out) if d.points is not None else []
    if args.json:
        print(json.dumps({"file": d.source, "passed": d.passed, "failed": d.failed, "error": d.error,
                          "files": files}, indent=1))
    else:
        for path in files:
            print(path)
    if not d.ok:
        print(f"error: {d.failed}: {d.error}", file=sys.stderr)
        return EXIT_STAGE_FAILED
    return 0
