"""Body frame: units, up axis, facing direction and the sagittal plane of a raw scan.

Downstream code works in one frame only, the *body frame*: millimetres, +Z up with the
floor at z = 0 (the lowest body point; under a scanner mesh, half a row below it:
`MTMWorkbench.core.surface_sampling.floor_below_mesh`), +Y anterior (the subject faces +Y),
+X towards the subject's right, and the sagittal (left/right symmetry) plane at x = 0. A
:class:`BodyFrame` holds the rigid-plus-scale map between that frame and the file's own,
so results can be reported in the scan's axes.
"""

from dataclasses import dataclass, field, replace
from typing import List

import numpy as np
from scipy.spatial import cKDTree

from MTMWorkbench.errors import ScanError

#: Millimetres per file unit.
UNIT_SCALE = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "inch": 25.4}

#: Statures a scanned adult or child can have, in mm; used to recognise the file's unit.
STATURE_RANGE_MM = (850.0, 2450.0)

AXIS_NAMES = {"+X": (0, 1), "-X": (0, -1), "+Y": (1, 1), "-Y": (1, -1), "+Z": (2, 1), "-Z": (2, -1)}


@dataclass
class BodyFrame:
    """Map between the file frame and the body frame.

    Attributes
    ----------
    unit : str
        The file's length unit (a key of :data:`UNIT_SCALE`).
    up_axis : str
        The file axis pointing up, e.g. ``"+Z"``.
    front_axis : str
        The file axis closest to the subject's facing direction, e.g. ``"+Y"``.
    to_body : ndarray, shape (4, 4)
        Homogeneous matrix taking file coordinates (file units) to body coordinates (mm).
    unit_detected, up_detected, front_detected : bool
        False where the user overrode the detection.
    notes : list of str
        How each part was decided, for ``info`` reports.
    """

    unit: str
    up_axis: str
    front_axis: str
    to_body: np.ndarray
    unit_detected: bool = True
    up_detected: bool = True
    front_detected: bool = True
    notes: List[str] = field(default_factory=list)

    @property
    def scale(self):
        """Millimetres per file unit."""
        return UNIT_SCALE[self.unit]

    @property
    def to_file(self):
        """Homogeneous matrix taking body coordinates (mm) back to file coordinates."""
        return np.linalg.inv(self.to_body)

    def points_to_body(self, points):
        """File coordinates, shape (n, 3) -> body coordinates in mm, shape (n, 3)."""
        return _apply(self.to_body, points)

    def points_to_file(self, points):
        """Body coordinates in mm -> file coordinates in file units."""
        return _apply(self.to_file, points)

    def points_to_file_axes_mm(self, points):
        """Body coordinates -> the file's own axes and origin, but in millimetres."""
        return self.points_to_file(points) * self.scale

    def sagittal_plane_in_file(self):
        """The sagittal plane in file coordinates: (point, unit normal)."""
        origin = self.points_to_file(np.zeros((1, 3)))[0]
        normal = self.to_file[:3, :3] @ np.array([1.0, 0.0, 0.0])
        return origin, normal / np.linalg.norm(normal)

    def with_floor_lowered(self, drop, why):
        """The same frame with the floor (z = 0) ``drop`` mm lower, noted with ``why``."""
        to_body = self.to_body.copy()
        to_body[2, 3] += float(drop)
        return replace(self, to_body=to_body, notes=[*self.notes, f"floor {drop:.1f} mm below the lowest point: {why}"])

    def to_dict(self):
        return {
            "unit": self.unit,
            "up_axis": self.up_axis,
            "front_axis": self.front_axis,
            "to_body": self.to_body.tolist(),
            "unit_detected": self.unit_detected,
            "up_detected": self.up_detected,
            "front_detected": self.front_detected,
            "notes": list(self.notes),
        }

    @classmethod
    def from_dict(cls, data):
        return cls(
            unit=data["unit"],
            up_axis=data["up_axis"],
            front_axis=data["front_axis"],
            to_body=np.asarray(data["to_body"], dtype=float),
            unit_detected=data.get("unit_detected", True),
            up_detected=data.get("up_detected", True),
            front_detected=data.get("front_detected", True),
            notes=list(data.get("notes", [])),
        )


def _apply(matrix, points):
    points = np.asarray(points, dtype=float)
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def _axis_vector(name):
    index, sign = AXIS_NAMES[name]
    vector = np.zeros(3)
    vector[index] = sign
    return vector


def _robust_extent(values):
    """Extent of a coordinate ignoring the few scattered outliers a scanner adds."""
    low, high = np.percentile(values, [0.2, 99.8])
    return high - low


def detect_up_axis(points):
    """The file axis along which the standing body is longest, with its sign.

    The sign puts the head up: the lowest tenth of a standing body (the lower legs, apart)
    spreads wider about its own centre than the highest tenth (the head).

    Parameters
    ----------
    points : ndarray, shape (n, 3)

    Returns
    -------
    str
        ``"+X"``, ``"-X"``, ``"+Y"``, ``"-Y"``, ``"+Z"`` or ``"-Z"``.
    """
    extents = [_robust_extent(points[:, i]) for i in range(3)]
    axis = int(np.argmax(extents))
    height = points[:, axis]
    low, high = np.percentile(height, [0.2, 99.8])
    span = high - low
    others = [i for i in range(3) if i != axis]

    def spread(lo, hi):
        band = points[(height >= lo) & (height <= hi)][:, others]
        if len(band) < 10:
            return 0.0
        return float(np.sqrt(((band - np.median(band, axis=0)) ** 2).sum(axis=1).mean()))

    bottom = spread(low + 0.04 * span, low + 0.14 * span)
    top = spread(high - 0.14 * span, high - 0.04 * span)
    sign = "+" if bottom >= top else "-"
    return sign + "XYZ"[axis]


def detect_unit(stature_file_units):
    """The length unit in which a body of this height is a plausible human stature.

    Returns
    -------
    str or None
        A key of :data:`UNIT_SCALE`, or None if no unit fits.
    """
    low, high = STATURE_RANGE_MM
    for unit in ("mm", "cm", "m", "inch"):
        if low <= stature_file_units * UNIT_SCALE[unit] <= high:
            return unit
    return None


def _rotation_about_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _facing_sign(points_mm, lateral_angle, stature):
    """+1 if the subject faces +Y' after rotating the lateral axis onto X, else -1.

    Feet point forward: the feet (lowest 3 % of the stature) reach further anterior than
    the shins above them. Returns the sign and the size of that offset in mm.
    """
    rotated = points_mm @ _rotation_about_z(-lateral_angle).T
    z = rotated[:, 2] - rotated[:, 2].min()
    feet = rotated[z < 0.03 * stature, 1]
    shins = rotated[(z > 0.08 * stature) & (z < 0.16 * stature), 1]
    if len(feet) < 10 or len(shins) < 10:
        return 1.0, 0.0
    # The toes are the extreme of the feet along the facing direction; heels barely
    # reach behind the shins.
    forward = np.percentile(feet, 99) - np.percentile(shins, 99)
    backward = np.percentile(shins, 1) - np.percentile(feet, 1)
    return (1.0 if forward >= backward else -1.0), float(abs(forward - backward))


def _sagittal_refinement(points_mm, stature, iterations=100):
    """Yaw angle and lateral offset of the best mirror plane of the upper body.

    Iterative closest point for a reflection: mirror a sample of the trunk and arms
    (30-80 % of the stature) about the current plane, pair each point with the scan point
    nearest its mirror image, and refit the plane to the pairs (its normal is the mean
    direction p - q of the pairs, its offset the median of their midpoints), until the
    plane stops moving. A plane started far off (a scanner mesh's yaw came 1.8 degrees and
    22 mm off after 12 steps) takes a few tens of steps; each costs milliseconds.

    Returns
    -------
    angle : float
        Yaw of the plane normal from +X, radians.
    offset : float
        The plane is x = offset in the frame turned by ``angle``.
    """
    z = points_mm[:, 2] - points_mm[:, 2].min()
    trunk = points_mm[(z > 0.30 * stature) & (z < 0.80 * stature)]
    if len(trunk) < 100:
        return 0.0, float(np.median(points_mm[:, 0]))
    # A few tens of thousands of points pin the plane to well under 0.1 mm; more only cost.
    trunk = trunk[:: max(1, len(trunk) // 60000)]
    tree = cKDTree(trunk[:, :3])
    sample = trunk[:: max(1, len(trunk) // 5000)]
    normal = np.array([1.0, 0.0])
    offset = float(np.median(sample[:, 0]))
    for _ in range(iterations):
        signed = sample[:, :2] @ normal - offset
        mirrored = sample.copy()
        mirrored[:, :2] -= 2.0 * signed[:, None] * normal
        distance, index = tree.query(mirrored, distance_upper_bound=20.0)
        good = np.isfinite(distance) & (np.abs(signed) > 20.0)
        if good.sum() < 50:
            break
        partner = trunk[index[good], :2]
        own = sample[good, :2]
        difference = (own - partner) * np.sign(signed[good])[:, None]
        new_normal = difference.sum(axis=0)
        new_normal /= np.linalg.norm(new_normal)
        new_offset = float(np.median((own + partner) @ new_normal / 2.0))
        converged = abs(new_offset - offset) < 1e-3 and np.linalg.norm(new_normal - normal) < 1e-6
        normal, offset = new_normal, new_offset
        if converged:
            break
    return float(np.arctan2(normal[1], normal[0])), offset


def detect_frame(points, source="scan", unit=None, up=None, front=None):
    """Find the body frame of a raw scan.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Raw scan points in file units and axes (outliers allowed).
    source : str
        Name used in error messages (the file path).
    unit : str, optional
        Override: one of ``mm``, ``cm``, ``m``, ``inch``.
    up, front : str, optional
        Overrides: file axes such as ``"+Z"`` or ``"-Y"``.

    Returns
    -------
    BodyFrame

    Raises
    ------
    ScanError
        If no unit makes the body a plausible human stature, or overrides contradict.
    """
    points = np.asarray(points, dtype=float)
    if len(points) < 100:
        raise ScanError(source, f"only {len(points)} point(s): too few for a body scan")
    notes = []
    for name, value in (("up", up), ("front", front)):
        if value is not None and value not in AXIS_NAMES:
            raise ScanError(source, f"--{name} must be one of {', '.join(AXIS_NAMES)}, not {value!r}")
    if unit is not None and unit not in UNIT_SCALE:
        raise ScanError(source, f"--unit must be one of {', '.join(UNIT_SCALE)}, not {unit!r}")

    up_axis = up or detect_up_axis(points)
    up_vector = _axis_vector(up_axis)
    height_file = _robust_extent(points @ up_vector)
    notes.append(f"up axis {up_axis} ({'given' if up else 'longest extent, head end narrower'})")

    if unit is None:
        unit_found = detect_unit(height_file)
        if unit_found is None:
            raise ScanError(
                source,
                f"cannot tell the unit: the body is {height_file:.4g} file units tall, "
                f"which is no human stature in mm, cm, m or inch (pass --unit)",
            )
        notes.append(f"unit {unit_found} (body {height_file:.4g} units tall)")
    else:
        unit_found = unit
        notes.append(f"unit {unit} (given)")
    scale = UNIT_SCALE[unit_found]
    stature = height_file * scale

    # A right-handed provisional frame with Z along the up axis.
    helper = np.array([1.0, 0.0, 0.0]) if abs(up_vector[0]) < 0.5 else np.array([0.0, 1.0, 0.0])
    provisional_x = np.cross(helper, up_vector)
    provisional_x = np.cross(up_vector, np.cross(provisional_x, up_vector))
    provisional_x /= np.linalg.norm(provisional_x)
    provisional_y = np.cross(up_vector, provisional_x)
    base = np.vstack([provisional_x, provisional_y, up_vector]) * scale  # rows: file -> mm
    mm = points @ base.T

    if front is not None:
        front_vector = _axis_vector(front)
        if abs(front_vector @ up_vector) > 0.5:
            raise ScanError(source, f"front axis {front} is the up axis {up_axis}")
        f = base @ front_vector / scale
        yaw = np.arctan2(f[1], f[0]) - np.pi / 2.0
        notes.append(f"front {front} (given)")
    else:
        # The lateral axis: arms spread sideways, so the upper body is widest left-right.
        z = mm[:, 2] - mm[:, 2].min()
        upper = mm[(z > 0.45 * stature) & (z < 0.85 * stature), :2]
        upper = upper - np.median(upper, axis=0)
        eigenvalues, eigenvectors = np.linalg.eigh(np.cov(upper.T))
        lateral = eigenvectors[:, np.argmax(eigenvalues)]
        lateral_angle = np.arctan2(lateral[1], lateral[0])
        sign, offset = _facing_sign(mm, lateral_angle, stature)
        yaw = lateral_angle if sign > 0 else lateral_angle + np.pi
        notes.append(f"front from the feet (toes {offset:.0f} mm ahead of the heels' side)")

    rotated = mm @ _rotation_about_z(-yaw).T
    # The mirror search returns the plane x = offset of the frame turned by fine_yaw.
    fine_yaw, offset = _sagittal_refinement(rotated, stature)
    rotation = _rotation_about_z(-(yaw + fine_yaw)) @ base
    turned = points @ rotation.T
    floor = turned[:, 2].min()
    height = turned[:, 2] - floor
    # Origin: on the floor, in the sagittal plane, below the middle of the trunk's depth.
    trunk_y = np.median(turned[(height > 0.45 * stature) & (height < 0.75 * stature), 1])
    translation = np.array([-offset, -trunk_y, -floor])
    normal_file = rotation.T @ np.array([1.0, 0.0, 0.0])
    normal_file /= np.linalg.norm(normal_file)
    notes.append(
        f"sagittal plane normal {np.round(normal_file, 4).tolist()} (file axes), "
        f"{offset:.1f} mm off the file's origin"
    )

    to_body = np.eye(4)
    to_body[:3, :3] = rotation
    to_body[:3, 3] = translation

    front_file = rotation.T @ np.array([0.0, 1.0, 0.0]) / scale
    front_axis = _nearest_axis_name(front_file)
    return BodyFrame(
        unit=unit_found,
        up_axis=up_axis,
        front_axis=front or front_axis,
        to_body=to_body,
        unit_detected=unit is None,
        up_detected=up is None,
        front_detected=front is None,
        notes=notes,
    )


def _nearest_axis_name(vector):
    index = int(np.argmax(np.abs(vector)))
    return ("+" if vector[index] > 0 else "-") + "XYZ"[index]
