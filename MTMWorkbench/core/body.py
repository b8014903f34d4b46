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
    body = frame.points_to_body(body)
    slicer = BodySlicer(body)
    stature = robust_top(slicer.z)
    try:
        levels = find_levels(slicer, stature)
    except GeometryError as exc:
        raise GeometryError(scan.source, f"no torso found ({exc.problem})") from None
    warnings = list(scan.warnings)
    n_outliers = int((~keep).sum())
    if n_outliers:
        warnings.append(f"removed {n_outliers} outlier point(s)")
    return ScanPoints(
        points=slicer.points,
        frame=frame,
        levels=levels,
        source=scan.source,
        n_raw=len(points),
        n_outliers=n_outliers,
        warnings=warnings,
        slicer=slicer,
    )
