"""``info SCAN``: what was read from a scan file, and how it will be interpreted.

Any file that can be parsed is reported, body or not: format, counts and bounding box
always; unit, axes and stature where a body is found, else null with a warning saying
why (``no body found: ...``). Only a file that cannot be parsed is an error.
"""

import json

import numpy as np

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import clean_and_orient, robust_top
from MTMWorkbench.core.readers import read_scan
from MTMWorkbench.core.scan import NoFinitePointsError
from MTMWorkbench.errors import MTMError

HELP = "report format, counts, bounding box, detected unit and axes, and warnings of a scan"

_NO_BODY = "no body found: "
_FRAME_KEYS = ("unit_detected", "up_axis_detected", "front_axis_detected", "stature_mm", "outliers",
               "to_body_frame", "sagittal_plane_file")


def add_arguments(parser):
    add_scan_arguments(parser)


def scan_info(path, unit=None, up=None, front=None, format=None):
    """The facts ``info`` reports, as a plain dict (JSON-ready).

    Raises
    ------
    ScanError
        Only when the file cannot be parsed (a file whose points are all NaN is
        reported, with no points).
    """
    try:
        scan = read_scan(path, format=format)
    except NoFinitePointsError as error:
        scan, no_body = error.scan, error.problem
    else:
        no_body = None
    warnings, notes = list(scan.warnings), []
    info = {
        "file": str(path),
        "format": scan.format,
        "points": scan.n_points,
        "faces": scan.n_faces,
        "bbox_min": None,
        "bbox_max": None,
        "body_found": False,
        "unit_given": unit is not None,
        "up_given": up is not None,
        "front_given": front is not None,
    }
    info.update(dict.fromkeys(_FRAME_KEYS))
    if scan.n_points:
        low, high = scan.points.min(axis=0), scan.points.max(axis=0)
        info["bbox_min"], info["bbox_max"] = np.round(low, 4).tolist(), np.round(high, 4).tolist()
        try:
            body, frame, keep = clean_and_orient(scan, unit=unit, up=up, front=front, notes=notes)
        except MTMError as error:
            no_body = error.problem
        else:
            info.update(_frame_facts(body, frame, keep))
            notes.extend(frame.notes)
            if info["outliers"]:
                warnings.append(f"{info['outliers']} outlier point(s) will be removed")
    if no_body is not None:
        warnings.append(no_body if no_body.startswith(_NO_BODY) else _NO_BODY + no_body)
    info["notes"], info["warnings"] = notes, warnings
    return info


def _frame_facts(body, frame, keep):
    return {
        "body_found": True,
        "unit_detected": frame.unit,
        "up_axis_detected": frame.up_axis,
        "front_axis_detected": frame.front_axis,
        "stature_mm": round(robust_top(body[:, 2]), 1),
        "outliers": int((~keep).sum()),
        "to_body_frame": np.round(frame.to_body, 9).tolist(),
        "sagittal_plane_file": {
            k: np.round(v, 6).tolist() for k, v in zip(("point", "normal"), frame.sagittal_plane_in_file())
        },
    }


def _shown(value, given, unit=""):
    if value is None:
        return "unknown"
    return f"{value}{unit}{' (given)' if given else ' (detected)' if given is not None else ''}"


def run(args):
    info = scan_info(args.scan, **scan_overrides(args))
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print(f"{info['file']}: {info['format']}, {info['points']} points, {info['faces']} faces")
    if info["bbox_min"] is not None:
        print(f"  bounding box   {info['bbox_min']} .. {info['bbox_max']} (file units)")
    print(f"  unit           {_shown(info['unit_detected'], info['unit_given'])}")
    print(f"  up axis        {_shown(info['up_axis_detected'], info['up_given'])}")
    print(f"  front axis     {_shown(info['front_axis_detected'], info['front_given'])}")
    print(f"  stature        {_shown(info['stature_mm'], None, ' mm')}")
    for note in info["notes"]:
        print(f"  note: {note}")
    for warning in info["warnings"]:
        print(f"  warning: {warning}")
    return 0
