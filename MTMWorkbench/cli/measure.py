"""``measure SCAN``: stature, girths and levels of a body scan."""

import json
import sys

import numpy as np

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import load_body
from MTMWorkbench.core.measurement_files import FORMATS, freesewing_measurements, vit_text, write_measurements
from MTMWorkbench.core.measurements import measure
from MTMWorkbench.errors import MTMError

HELP = "measure stature, bust, waist, hip and neck girths and their heights (mm)"

LABELS = (
    ("stature", "stature"),
    ("bust_girth", "bust girth"),
    ("bust_height", "bust height"),
    ("waist_girth", "waist girth"),
    ("waist_height", "waist height"),
    ("hip_girth", "hip girth"),
    ("hip_height", "hip height"),
    ("neck_girth", "neck base girth"),
    ("neck_height", "neck base height"),
    ("shoulder_width", "shoulder width"),
    ("crotch_height", "crotch height"),
    ("armpit_height", "armpit height"),
)


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--landmarks", metavar="FILE",
                        help="JSON landmarks (mm, scan axes) overriding the detected ones")
    parser.add_argument("--no-landmarks", dest="with_landmarks", action="store_false",
                        help="measurements only: skip the torso surface, landmarks and feature lines")
    parser.add_argument("--format", choices=("text",) + FORMATS, default="text",
                        help="freesewing: FreeSewing's measurements (JSON); vit: a Seamly2D/Valentina "
                             "individual-measurements file (default: text, or JSON with --json)")
    parser.add_argument("--out", metavar="FILE", help="write the --format file here instead of printing it")


def measure_scan(path, unit=None, up=None, front=None, landmarks_file=None, with_landmarks=True):
    """The object ``measure --json`` prints: lengths in mm, plus what was detected.

    With landmarks (the default), ``landmarks`` maps each landmark to [x, y, z] in mm in
    the scan's own axes (unit converted only) and ``lines`` each feature line to its
    length in mm, ``tape`` every tape measure (:mod:`MTMWorkbench.core.tape`) and
    ``tape_notes`` what they assumed. ``landmarks_file`` gives landmarks by hand: its
    CROTCH, SXP, SP and SNP the body's levels, all of them the surface landmarks.
    """
    body = load_body(path, unit=unit, up=up, front=front, landmarks_file=landmarks_file)
    result = measure(body).to_dict()
    if with_landmarks:
        from MTMWorkbench.cad.torso_model import build_torso_model
        from MTMWorkbench.core.tape import tape_measures

        model = build_torso_model(body, landmarks_file=landmarks_file)
        result["landmarks"] = {k: np.round(v, 2).tolist() for k, v in model.landmarks_in_file_axes().items()}
        result["lines"] = {k: round(v, 2) for k, v in model.line_lengths().items()}
        result["tape"], result["tape_notes"] = tape_measures(body, model.measurements, model.stack,
                                                             model.landmarks)
    result.update(
        {
            "file": str(path),
            "unit_detected": body.frame.unit,
            "up_axis_detected": body.frame.up_axis,
            "front_axis_detected": body.frame.front_axis,
            "warnings": body.warnings,
        }
    )
    return result


def run(args):
    if args.format != "text" and not args.with_landmarks:
        raise MTMError(args.scan, f"--format {args.format} needs the landmarks: drop --no-landmarks")
    if args.out and args.format == "text":
        raise MTMError(args.scan, "--out writes a --format file: give --format freesewing or vit")
    result = measure_scan(args.scan, landmarks_file=args.landmarks, with_landmarks=args.with_landmarks,
                          **scan_overrides(args))
    if args.format != "text":
        if args.out:
            write_measurements(result["tape"], args.out, args.format, source=args.scan, notes=result["tape_notes"])
        elif args.format == "freesewing":
            print(json.dumps(freesewing_measurements(result["tape"], args.scan), indent=1))
        else:
            print(vit_text(result["tape"], args.scan, result["tape_notes"]), end="")
        for note in result["tape_notes"]:
            print(f"note: {note}", file=sys.stderr)
        return 0
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    print(f"{result['file']} (unit {result['unit_detected']}, up {result['up_axis_detected']}, "
          f"front {result['front_axis_detected']})")
    for key, label in LABELS:
        print(f"  {label:<18} {result[key]:8.1f} mm")
    for name, length in result.get("lines", {}).items():
        print(f"  line {name:<13} {length:8.1f} mm")
    for name, point in result.get("landmarks", {}).items():
        print(f"  {name:<18} [{point[0]:8.1f} {point[1]:8.1f} {point[2]:8.1f}] mm (scan axes)")
    for warning in result["warnings"]:
        print(f"  warning: {warning}")
    return 0
