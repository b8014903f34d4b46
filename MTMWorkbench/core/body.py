"""Scan points: a raw scan cleaned and placed in the body frame, with its levels found."""

from dataclasses import dataclass, field
from typing import List

import numpy as np

from MTMWorkbench.core.frame import BodyFrame, detect_frame
from MTMWorkbench.core.outliers import outlier_mask
from MTMWorkbench.core.scan import RawScan
from MTMWorkbench.core.torso import BodyLevels, BodySlicer, find_levels
from MTMWorkbench.errors import GeometryError, ScanError

#: Fewest body points that can describe a torso.
MIN_BODY_POINTS = 2000


@dataclass
class ScanPoints:
    """The cleaned body scan in the body frame.

    Attributes
    ----------
    points : ndarray, shape (n, 3)
        Body-frame points (mm, floor z = 0, +Y anterior, sagittal plane x = 0), sorted by z.
    frame : BodyFrame
    levels : BodyLevels
    source : str
    n_raw, n_outliers : int
        Points read and points removed as outliers.
    warnings : list of str
    """

    points: np.ndarray
    frame: BodyFrame
    levels: BodyLevels
    source: str
    n_raw: int
    n_outliers: int
    warnings: List[str] = field(default_factory=list)
    slicer: BodySlicer = field(default=None, repr=False)

    @property
    def stature(self):
        return self.levels.stature


def robust_top(z, count=20):
    """Height of a body's top: the mean of its ``count`` highest points (flying-point proof)."""
    return float(np.sort(z)[-count:].mean()) if len(z) >= count else float(z.max())


def clean_and_orient(scan: RawScan, unit=None, up=None, front=None):
    """Outlier removal and body frame of a raw scan.

    Returns
    -------
    body_points : ndarray, shape (k, 3)
        The kept points in the body frame, mm.
    frame : BodyFrame
    keep : ndarray, shape (n,), bool
        Which raw points were kept.
    """
    points = np.asarray(scan.points, dtype=float)
    if len(points) == 0:
        raise ScanError(scan.source, "the scan has no points")
    if len(points) < MIN_BODY_POINTS:
        raise ScanError(scan.source, f"only {len(points)} points: too few for a body scan")
    keep = outlier_mask(points)
    body = points[keep]
    if len(body) < MIN_BODY_POINTS:
        raise ScanError(scan.source, "no body found: the points are scattered, not a surface")
    frame = detect_frame(body, source=scan.source, unit=unit, up=up, front=front)
    return frame.points_to_body(body), frame, keep


def prepare_body(scan: RawScan, unit=None, up=None, front=None) -> ScanPoints:
    """Clean a raw scan, find its body frame and its levels.

    Parameters
    ----------
    scan : RawScan
    unit, up, front : str, optional
        Overrides of the detected unit (``mm``, ``cm``, ``m``, ``inch``), up axis and
        front axis (``+X`` ... ``-Z``).

    Returns
    -------
    ScanPoints

    Raises
    ------
    ScanError
        Empty scan or unreadable unit.
    GeometryError
        No torso in the scan (no crotch, armpits or neck found).
    """
    body, frame, keep = clean_and_orient(scan, unit, up, front)
    warnings = list(scan.warnings)
    n_outliers = int((~keep).sum())
    if n_outliers:
        warnings.append(f"removed {n_outliers} outlier point(s)")
    return body_from_points(body, frame, scan.source, n_raw=scan.n_points, warnings=warnings)


def body_from_points(points, frame, source, n_raw=None, warnings=()):
    """A prepared body from points already cleaned and in the body frame.

    Used when the cleaned points are stored (e.g. in a FreeCAD document) and only the
    levels have to be found again.
    """
    points = np.asarray(points, dtype=float)
    slicer = BodySlicer(points)
    stature = robust_top(slicer.z)
    try:
        levels = find_levels(slicer, stature)
    except GeometryError as exc:
        raise GeometryError(source, f"no torso found ({exc.problem})") from None
    n_raw = len(points) if n_raw is None else n_raw
    return ScanPoints(
        points=slicer.points,
        frame=frame,
        levels=levels,
        source=source,
        n_raw=n_raw,
        n_outliers=n_raw - len(points),
        warnings=list(warnings),
        slicer=slicer,
    )


def load_body(path, unit=None, up=None, front=None, format=None) -> ScanPoints:
    """Read a scan file and prepare its body: the first step of every script.

    Parameters
    ----------
    path : str or path-like
        VRML97 (.wrl, .wrl.gz), PLY, OBJ, STL or point list (.xyz, .asc, .txt).
    unit, up, front : str, optional
        Overrides, see :func:`prepare_body`.
    """
    from MTMWorkbench.core.readers import read_scan

    return prepare_body(read_scan(path, format=format), unit=unit, up=up, front=front)
