"""Scan points: a raw scan cleaned and placed in the body frame, with its levels found."""

from dataclasses import dataclass, field
from typing import List

import numpy as np

from MTMWorkbench.core.frame import BodyFrame, detect_frame
from MTMWorkbench.core.outliers import outlier_mask
from MTMWorkbench.core.sampling import ScanSampling, measure_sampling
from MTMWorkbench.core.scan import RawScan
from MTMWorkbench.core.surface_sampling import floor_below_mesh, sample_faces
from MTMWorkbench.core.torso import LEVEL_LANDMARKS, BodyLevels, BodySlicer, find_levels
from MTMWorkbench.errors import GeometryError, LevelsNotFound, ScanError

#: Fewest body points that can describe a torso.
MIN_BODY_POINTS = 2000

#: A mesh's faces are sampled at its robust bounding-box diagonal / this (about 2.5 mm
#: on an adult).
MESH_SAMPLING_DIVISOR = 700.0

#: Most points sampled on a mesh's faces (a mesh of few huge triangles is sampled coarser).
MAX_MESH_SAMPLES = 3_000_000

#: Stray-point filter: voxel edge in point spacings, and the density (relative to the
#: scan's median) below which a neighbourhood is empty space.
STRAY_VOXEL_SPACINGS = 1.5
STRAY_DENSITY = 0.15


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
        Points read (with those sampled on a mesh's faces) and points removed as outliers.
    warnings : list of str
    slicer : BodySlicer
    sampling : ScanSampling
        The scan's measured point spacing and noise.
    given : dict name -> ndarray (3,)
        The landmarks the levels were given by (body frame; see `find_levels`).
    """

    points: np.ndarray
    frame: BodyFrame
    levels: BodyLevels
    source: str
    n_raw: int
    n_outliers: int
    warnings: List[str] = field(default_factory=list)
    slicer: BodySlicer = field(default=None, repr=False)
    sampling: ScanSampling = None
    given: dict = field(default_factory=dict)

    @property
    def stature(self):
        return self.levels.stature

    def content_key(self):
        """A digest of what the body is made of (points, frame, given levels): two bodies
        with one key are the same body (the levels, slicer and sampling follow from these)."""
        if getattr(self, "_content_key", None) is None:
            import hashlib

            sha = hashlib.sha256(np.ascontiguousarray(self.points, dtype=np.float64).tobytes())
            sha.update(np.ascontiguousarray(self.frame.to_body, dtype=np.float64).tobytes())
            sha.update(repr((self.frame.unit, self.frame.up_axis, self.frame.front_axis, self.source)).encode())
            for name in sorted(self.given):
                sha.update(name.encode() + np.asarray(self.given[name], dtype=np.float64).tobytes())
            self._content_key = sha.hexdigest()
        return self._content_key


def robust_top(z, count=20):
    """Height of a body's top: the mean of its ``count`` highest points (flying-point proof)."""
    return float(np.sort(z)[-count:].mean()) if len(z) >= count else float(z.max())


#: The crown is fitted over the points this far below the highest ones, mm: a cap of the
#: head. A wider band takes in the forehead and the back of the head, which a sphere through
#: the crown does not fit (over 61 scans the apex came out 3.6 mm high on average with 60
#: mm); a narrower one is too small a part of the sphere to fix its radius where a mesh's
#: faces flatten the cap. Over 90 scans (the population and 60 generated people) the
#: stature's |error| is 1.4 mm at the median and 6.6 at most with 30 mm (+0.7 on average),
#: 1.6 and 11.0 with 20 (a man's mesh, his crown fitted with an 84 mm radius).
CROWN_BAND_MM = 30.0

#: Radii a fitted crown may have, mm (a head's, child to large adult).
CROWN_RADIUS_MM = (50.0, 150.0)


def estimate_stature(points):
    """Stature of a body-frame scan (floor at z = 0), mm.

    Scanners see the top of the head at a grazing angle and leave the crown unsampled, so
    the highest scan points lie 2-30 mm below it. The crown is taken as the top of the
    sphere fitted (least squares) to the head points within :data:`CROWN_BAND_MM` of the
    highest ones; where that fit is not a head's, the mean of the highest points.
    """
    top = robust_top(points[:, 2])
    head = points[points[:, 2] > top - CROWN_BAND_MM]
    if len(head) < 30:
        return top
    design = np.column_stack([2.0 * head, np.ones(len(head))])
    solution, *_ = np.linalg.lstsq(design, (head**2).sum(axis=1), rcond=None)
    centre = solution[:3]
    radius_sq = solution[3] + centre @ centre
    if not radius_sq > 0:
        return top
    radius = float(np.sqrt(radius_sq))
    apex = float(centre[2] + radius)
    if not (CROWN_RADIUS_MM[0] <= radius <= CROWN_RADIUS_MM[1]) or centre[2] > top:
        return top
    return max(top, apex)


#: A file's faces make it a mesh when they join at least this fraction of its points; the
#: rest of a mesh's vertices are strays. Fewer joined, the file is points with a few stray
#: faces, which sampled would scatter points across the body (a face between two feet and
#: a shoulder).
MESH_VERTEX_FRACTION = 0.5


def _is_mesh(scan: RawScan):
    """Does the scan's surface come from its faces (see :data:`MESH_VERTEX_FRACTION`)?"""
    if scan.faces is None or not len(scan.faces):
        return False
    return len(np.unique(scan.faces)) >= MESH_VERTEX_FRACTION * len(scan.points)


def surface_points(scan: RawScan, notes=None):
    """The scan's points, and for a mesh points sampled on its faces too.

    A scanner's mesh has edges of 13-19 mm: its vertices alone are too sparse for the
    outlier cleaning and the unit detection, so its faces are sampled (`sample_faces`)
    at a pitch of the mesh's own size, its robust bounding-box diagonal / 700 (about
    2.5 mm on an adult, whatever the file's unit), like a point scan's rows. A mesh
    already denser than that gains (almost) nothing.

    Parameters
    ----------
    scan : RawScan
    notes : list of str, optional
        Appended to: how many points were sampled from how many faces.

    Returns
    -------
    ndarray, shape (n + k, 3)
        ``scan.points`` followed by the ``k`` sampled points (file units and axes).
    """
    points = np.asarray(scan.points, dtype=float)
    if not _is_mesh(scan):
        if scan.faces is not None and len(scan.faces) and notes is not None:
            notes.append(f"ignored the {scan.n_faces} face(s): they join only {len(np.unique(scan.faces))} of the "
                         f"{len(points)} points (a point file with stray faces, not a mesh)")
        return points
    low, high = np.percentile(points[np.unique(scan.faces)], [0.2, 99.8], axis=0)
    spacing = float(np.sqrt(((high - low) ** 2).sum())) / MESH_SAMPLING_DIVISOR
    if not spacing > 0.0:
        return points
    samples = sample_faces(points, scan.faces, spacing, max_points=MAX_MESH_SAMPLES)
    if len(samples) and notes is not None:
        notes.append(f"sampled {len(samples)} point(s) from the {scan.n_faces} face(s), "
                     f"{spacing:.3g} file units apart")
    return np.concatenate([points, samples])


def clean_and_orient(scan: RawScan, unit=None, up=None, front=None, notes=None):
    """Outlier removal and body frame of a raw scan (a mesh's faces sampled first).

    Parameters
    ----------
    scan : RawScan
    unit, up, front : str, optional
        Overrides, see :func:`prepare_body`.
    notes : list of str, optional
        Appended to: the points sampled from the faces (see `surface_points`).

    Returns
    -------
    body_points : ndarray, shape (k, 3)
        The kept points in the body frame, mm.
    frame : BodyFrame
    keep : ndarray, shape (n + s,), bool
        Which points were kept: the scan's ``n`` points, then the ``s`` sampled on its
        faces.

    Raises
    ------
    ScanError
        Too few points, no surface among them (``"no body found: ..."``), or no unit.
    """
    points = surface_points(scan, notes)
    if len(points) == 0:
        raise ScanError(scan.source, "the scan has no points")
    if len(points) < MIN_BODY_POINTS:
        plural = "s" if len(points) != 1 else ""
        raise ScanError(scan.source, f"only {len(points)} point{plural}: too few for a body scan")
    keep = outlier_mask(points)
    body = points[keep]
    if len(body) < MIN_BODY_POINTS:
        raise ScanError(scan.source, "no body found: the points are scattered, not a surface")
    frame = detect_frame(body, source=scan.source, unit=unit, up=up, front=front)
    if _is_mesh(scan):
        frame = _floor_under_mesh(scan, frame, keep[: len(scan.points)])
    body = frame.points_to_body(body)
    # Stray points near the surface (flying pixels, small clusters) at the scan's own
    # scale, so that outline extremes are the body's.
    sampling = measure_sampling(body)
    surface = outlier_mask(body, voxel=STRAY_VOXEL_SPACINGS * sampling.spacing, min_density=STRAY_DENSITY,
                           largest_component=False)
    keep[np.flatnonzero(keep)[~surface]] = False
    return body[surface], frame, keep


def _floor_under_mesh(scan, frame, vertex_kept):
    """``frame`` with its floor lowered to where a scanner mesh's rows stop (see
    `floor_below_mesh`), from the faces whose corners the outlier cleaning kept."""
    faces = np.asarray(scan.faces)
    faces = faces[vertex_kept[faces].all(axis=1)]
    drop = floor_below_mesh(frame.points_to_body(np.asarray(scan.points, dtype=float)), faces)
    if not drop > 0.0:
        return frame
    return frame.with_floor_lowered(drop, "half the height of the mesh's bottom faces (its rows stop "
                                          "up to a row above the floor)")


def prepare_body(scan: RawScan, unit=None, up=None, front=None, given=None, landmarks_file=None) -> ScanPoints:
    """Clean a raw scan, find its body frame and its levels.

    A mesh's faces are sampled into points first (see `surface_points`).

    Parameters
    ----------
    scan : RawScan
    unit, up, front : str, optional
        Overrides of the detected unit (``mm``, ``cm``, ``m``, ``inch``), up axis and
        front axis (``+X`` ... ``-Z``).
    given : dict name -> (3,), optional
        Landmarks in the body frame giving levels by hand (``CROTCH``, ``SXP``, ``SP``,
        ``SNP``; see `MTMWorkbench.core.torso.find_levels`); other names are kept for later
        stages but do not change the levels.
    landmarks_file : str, optional
        A landmark file (mm, the scan's axes), read once the body frame is known; merged
        under ``given``.

    Returns
    -------
    ScanPoints
        ``n_raw`` counts the points read and those sampled on the faces.

    Raises
    ------
    ScanError
        Empty scan or unreadable unit.
    LevelsNotFound
        No torso in the scan: a level (crotch, armpits, shoulder or side neck points)
        neither found nor given, or levels that contradict each other.
    MTMError
        An unreadable landmark file.
    """
    warnings = list(scan.warnings)
    body, frame, keep = clean_and_orient(scan, unit, up, front, notes=warnings)
    n_outliers = int((~keep).sum())
    if n_outliers:
        warnings.append(f"removed {n_outliers} outlier point(s)")
    if landmarks_file:
        from MTMWorkbench.core.landmarks import read_landmarks

        given = {**read_landmarks(landmarks_file, frame), **(given or {})}
    return body_from_points(body, frame, scan.source, n_raw=len(keep), warnings=warnings, given=given)


def body_from_points(points, frame, source, n_raw=None, warnings=(), given=None):
    """A prepared body from points already cleaned and in the body frame.

    Used when the cleaned points are stored (e.g. in a FreeCAD document) and only the
    levels have to be found again. ``given``: landmarks (body frame) giving levels by
    hand, see `prepare_body`.

    Raises
    ------
    LevelsNotFound
        Its ``frame`` is ``frame``, its ``found`` and ``missing`` those of `find_levels`.
    """
    points = np.asarray(points, dtype=float)
    given = {name: np.asarray(p, dtype=float) for name, p in (given or {}).items()}
    slicer = BodySlicer(points, measure_sampling(points))
    stature = estimate_stature(slicer.points)
    try:
        levels = find_levels(slicer, stature, given=given)
    except LevelsNotFound as exc:
        raise LevelsNotFound(source, f"no torso found ({exc.problem})", found=exc.found, missing=exc.missing,
                             frame=frame) from None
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
        sampling=slicer.sampling,
        given={name: p for name, p in given.items() if name in LEVEL_LANDMARKS},
    )


def load_body(path, unit=None, up=None, front=None, format=None, landmarks_file=None) -> ScanPoints:
    """Read a scan file and prepare its body: the first step of every script.

    Parameters
    ----------
    path : str or path-like
        VRML97 (.wrl, .wrl.gz), PLY, OBJ, STL or point list (.xyz, .asc, .txt).
    unit, up, front : str, optional
        Overrides, see :func:`prepare_body`.
    landmarks_file : str, optional
        Landmarks (mm, the scan's axes) whose CROTCH, SXP, SP and SNP give the levels
        by hand (see :func:`prepare_body`); pass the same file to
        ``build_torso_model(landmarks_file=...)`` for the surface landmarks.
    """
    from MTMWorkbench.core.readers import read_scan

    return prepare_body(read_scan(path, format=format), unit=unit, up=up, front=front,
                        landmarks_file=landmarks_file)
