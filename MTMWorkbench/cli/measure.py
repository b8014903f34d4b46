"""``measure SCAN``: stature, girths and levels of a body scan."""

import json

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import load_body
from MTMWorkbench.core.measurements import measure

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


def measure_scan(path, unit=None, up=None, front=None):
    """The object ``measure --json`` prints: lengths in mm, plus what was detected."""
    body = load_body(path, unit=unit, up=up, front=front)
    result = measure(body).to_dict()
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
    result = measure_scan(args.scan, **scan_overrides(args))
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    print(f"{result['file']} (unit {result['unit_detected']}, up {result['up_axis_detected']}, "
          f"front {result['front_axis_detected']})")
    for key, label in LABELS:
        print(f"  {label:<18} {result[key]:8.1f} mm")
    for warning in result["warnings"]:
        print(f"  warning: {warning}")
    return 0
