"""The first type in the chain: a scan as read from a file, before any interpretation."""

from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from ..errors import ScanError


@dataclass
class RawScan:
    """Points (and optional faces) exactly as a scan file holds them.

    Attributes
    ----------
    points : ndarray, shape (n, 3), float64
        Finite coordinates in the file's own units and axes, transforms of the file
        (e.g. VRML ``Transform`` nodes) already applied.
    faces : ndarray, shape (m, 3), int64, or None
        Triangles indexing ``points`` (polygons are fan-triangulated); None for point sets.
    source : str
        Path of the file read.
    format : str
        One of ``"vrml"``, ``"ply"``, ``"obj"``, ``"stl"``, ``"xyz"``.
    warnings : list of str
        Everything the reader had to repair or ignore, one line each.
    """

    points: np.ndarray
    faces: Optional[np.ndarray]
    source: str
    format: str
    warnings: List[str] = field(default_factory=list)

    @property
    def n_points(self):
        return int(len(self.points))

    @property
    def n_faces(self):
        return 0 if self.faces is None else int(len(self.faces))


class NoFinitePointsError(ScanError):
    """A file read to its end whose points are all NaN or infinite.

    Attributes
    ----------
    scan : RawScan
        What was read: no points (faces, if any, none either), the format and the
        warnings, so that a report (``info``) can still say what the file held.
    """

    def __init__(self, scan, problem):
        super().__init__(scan.source, problem)
        self.scan = scan


def drop_nonfinite(points, faces, warnings):
    """Remove points with NaN or infinite coordinates, and the faces that use them.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    faces : ndarray, shape (m, 3) or None
    warnings : list of str
        Appended to (one line per kind of repair).

    Returns
    -------
    points : ndarray, shape (k, 3), float64
    faces : ndarray, shape (l, 3), int64, or None
        Re-indexed into the kept points.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    finite = np.isfinite(points).all(axis=1)
    n_bad = int((~finite).sum())
    if n_bad == 0:
        return points, faces
    warnings.append(f"dropped {n_bad} point(s) with non-finite coordinates")
    new_index = np.cumsum(finite) - 1
    points = points[finite]
    if faces is not None and len(faces):
        keep = finite[faces].all(axis=1)
        n_lost = int((~keep).sum())
        if n_lost:
            warnings.append(f"skipped {n_lost} face(s) using non-finite points")
        faces = new_index[faces[keep]].astype(np.int64)
    return points, faces
