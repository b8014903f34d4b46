"""``landmarks SCAN --out FILE``: the landmarks as an editable JSON file.

The file holds what was found; where an automatic step could not decide (a level of the
body, a landmark's rule), it also lists the landmark under ``"missing"`` with the reason,
and the command exits 2. Adding the missing landmarks to the file and passing it back
with ``--landmarks FILE`` (to this command, ``measure``, ``pieces``, ``mesh``, ``run``)
gets the run through.
"""

import json
import sys

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import load_body
from MTMWorkbench.core.landmarks import HOW_MISSING, write_landmarks
from MTMWorkbench.errors import LevelsNotFound

HELP = ("find the landmarks on the torso surface and write them as JSON (mm, scan axes) to edit; "
        "what cannot be found is listed in the file (exit 2)")

EXIT_MISSING = 2

#: The reasons of landmarks not searched for want of another one.
WAITING = ("not searched: needs ", "not built: needs ")


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--out", "-o", required=True, help="landmark file to write (.json)")
    parser.add_argument("--landmarks", metavar="FILE", help="landmarks to start from (override detection)")


def find_landmarks(scan, landmarks_file=None, unit=None, up=None, front=None):
    """What ``landmarks`` writes: (landmarks in the body frame, missing name -> reason, frame).

    Landmarks and lines that cannot be made are listed as missing instead of stopping;
    where body preparation cannot decide a level, the levels found (and the landmarks
    given) are returned with the undecided ones missing.
    """
    from MTMWorkbench.core.landmarks import LANDMARKS, read_landmarks

    try:
        body = load_body(scan, unit=unit, up=up, front=front, landmarks_file=landmarks_file)
    except LevelsNotFound as exc:
        if exc.frame is None:
            raise
        given = read_landmarks(landmarks_file, exc.frame) if landmarks_file else {}
        points = {**given, **exc.found}
        return points, dict(exc.missing), exc.frame
    from MTMWorkbench.cad.torso_model import build_torso_model

    model = build_torso_model(body, landmarks_file=landmarks_file, partial=True)
    points = {k: v for k, v in model.landmarks.items() if k in LANDMARKS}
    points["CROTCH"] = model.given.get("CROTCH", [0.0, 0.0, body.levels.crotch_z])
    # The file lists the landmarks to give and the lines that fail on their own (not those
    # that only wait for a missing landmark).
    missing = {name: reason for name, reason in model.missing.items()
               if name in LANDMARKS or not reason.startswith(WAITING)}
    return points, missing, body.frame


def run(args):
    points, missing, frame = find_landmarks(args.scan, landmarks_file=args.landmarks, **scan_overrides(args))
    write_landmarks(args.out, points, frame, source=str(args.scan), missing=missing)
    if args.json:
        print(json.dumps({"out": args.out, "landmarks": sorted(points), "missing": missing}))
    else:
        print(f"wrote {len(points)} landmarks to {args.out}; edit and pass back with --landmarks")
        for name, reason in missing.items():
            print(f"  missing {name}: {reason}")
    if missing:
        waiting = [name for name, reason in missing.items() if reason.startswith(WAITING)]
        first = [name for name in missing if name not in waiting]
        later = f" ({', '.join(waiting)} will be found once {', '.join(first)} {'are' if len(first) > 1 else 'is'} " \
            f"given)" if waiting and first else ""
        print(f"error: {args.out}: not found: {', '.join(first or waiting)}{later}; {HOW_MISSING}", file=sys.stderr)
        return EXIT_MISSING
    return 0
