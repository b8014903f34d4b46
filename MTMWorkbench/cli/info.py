"""``info SCAN``: what was read from a scan file, and how it will be interpreted."""

import json

import numpy as np

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import clean_and_orient, robust_top
from MTMWorkbench.core.readers import read_scan

HELP = "report format, counts, bounding box, detected unit and axes, and warnings of a scan"


def add_arguments(parser):
    add_scan_arguments(parser)


def scan_info(path, unit=None, up=None, front=None, format=None):
    """The facts ``info`` reports, as a plain dict (JSON-ready)."""
    scan = read_scan(path, format=format)
    body, frame, keep = clean_and_orient(scan, unit=unit, up=up, front=front)
    warnings = list(scan.warnings)
    n_outliers = int((~keep).sum())
    if n_outliers:
        warnings.append(f"{n_outliers} outlier point(s) will be removed")
    low, high = scan.points.min(axis=0), scan.points.max(axis=0)
    return {
        "file": str(path),
        "format": scan.format,
        "points": scan.n_points,
        "faces": scan.n_faces,
        "bbox_min": np.round(low, 4).tolist(),
        "bbox_max": np.round(high, 4).tolist(),
        "unit_detected": frame.unit,
        "up_axis_detected": frame.up_axis,
        "front_axis_detected": frame.front_axis,
        "unit_given": not frame.unit_detected,
        "up_given": not frame.up_detected,
        "front_given": not frame.front_detected,
        "stature_mm": round(robust_top(body[:, 2]), 1),
        "outliers": n_outliers,
        "to_body_frame": np.round(frame.to_body, 9).tolist(),
        "sagittal_plane_file": {
            k: np.round(v, 6).tolist() for k, v in zip(("point", "normal"), frame.sagittal_plane_in_file())
        },
        "notes": frame.notes,
        "warnings": warnings,
    }


def run(args):
    info = scan_info(args.scan, **scan_overrides(args))
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print(f"{info['file']}: {info['format']}, {info['points']} points, {info['faces']} faces")
    print(f"  bounding box   {info['bbox_min']} .. {info['bbox_max']} (file units)")
    print(f"  unit           {info['unit_detected']}{' (given)' if info['unit_given'] else ' (detected)'}")
    print(f"  up axis        {info['up_axis_detected']}{' (given)' if info['up_given'] else ' (detected)'}")
    print(f"  front axis     {info['front_axis_detected']}{' (given)' if info['front_given'] else ' (detected)'}")
    print(f"  stature        {info['stature_mm']} mm")
    for note in info["notes"]:
        print(f"  note: {note}")
    for warning in info["warnings"]:
        print(f"  warning: {warning}")
    return 0
