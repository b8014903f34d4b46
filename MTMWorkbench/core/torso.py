"""Torso extraction: from the cleaned body scan to the points of the torso alone.

The body is read slab by slab (thin horizontal layers of points, in the body frame of
:mod:`MTMWorkbench.core.frame`). Rules, each written down where it is applied:

* crotch: the lowest level where the mid-sagittal strip of the slab holds the front and
  the back wall of one pelvis loop and nothing in between (below it the strip is empty or
  cuts the inner walls of the two thighs);
* armpit (per side): the lowest level where no separate arm loop exists beside the torso,
  i.e. where the gap in lateral coverage between torso and arm closes;
* shoulder point and side neck point (per side): corners of the upper outline in the
  coronal view, traced as the lateral extent of each slab, where the outline turns from
  the arm's slope to the shoulder's and from the shoulder's to the neck's (mid-angle rule);
* arms: below the armpit, everything lateral of the torso-arm gap is dropped; above it,
  everything lateral of the armscye plane through the armpit and the shoulder point (the
  plane contains the anterior direction).
"""

from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from MTMWorkbench.errors import GeometryError

#: Half thickness of the slab of scan points taken as one horizontal section, mm.
SLAB_HALF_MM = 1.5

#: A gap in lateral coverage wider than this separates an arm loop from the torso, mm.
ARM_GAP_MM = 7.0

SIDES = {"right": 1.0, "left": -1.0}


class BodySlicer:
    """Fast access to the horizontal slabs of a point cloud.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Body-frame points, mm.
    """

    def __init__(self, points):
        order = np.argsort(points[:, 2], kind="stable")
        self.points = points[order]
        self.z = self.points[:, 2]

    def slab(self, height, half=SLAB_HALF_MM):
        """Points with ``|z - height| <= half``, shape (k, 3)."""
        lo, hi = np.searchsorted(self.z, [height - half, height + half], side="left")
        return self.points[lo:hi]

    @property
    def top(self):
        return float(self.z[-1]) if len(self.z) else 0.0


@dataclass
class BodyLevels:
    """Levels and points found on the body, all in body-frame mm.

    Attributes
    ----------
    stature : float
    crotch_z : float
    armpit : dict side -> ndarray (3,)
        ``"right"`` and ``"left"`` armpit points.
    shoulder : dict side -> ndarray (3,)
        Shoulder points (acromion, scan outline corner).
    side_neck : dict side -> ndarray (3,)
        Side neck points (outline corner between shoulder slope and neck).
    neck_top_z : float
        Top of the torso sections (above the side neck points, on the neck column).
    """

    stature: float
    crotch_z: float
    armpit: Dict[str, np.ndarray]
    shoulder: Dict[str, np.ndarray]
    side_neck: Dict[str, np.ndarray]
    neck_top_z: float
    notes: List[str] = field(default_factory=list)

    @property
    def armpit_z(self):
        """The lower of the two armpit heights."""
        return float(min(p[2] for p in self.armpit.values()))

    def to_dict(self):
        return {
            "stature": self.stature,
            "crotch_z": self.crotch_z,
            "armpit": {k: v.tolist() for k, v in self.armpit.items()},
            "shoulder": {k: v.tolist() for k, v in self.shoulder.items()},
            "side_neck": {k: v.tolist() for k, v in self.side_neck.items()},
            "neck_top_z": self.neck_top_z,
        }

    @classmethod
    def from_dict(cls, data):
        as_points = lambda d: {k: np.asarray(v, dtype=float) for k, v in d.items()}  # noqa: E731
        return cls(
            stature=float(data["stature"]),
            crotch_z=float(data["crotch_z"]),
            armpit=as_points(data["armpit"]),
            shoulder=as_points(data["shoulder"]),
            side_neck=as_points(data["side_neck"]),
            neck_top_z=float(data["neck_top_z"]),
        )


def _runs_true(flags, length):
    """Index of the first run of at least ``length`` True values (one miss allowed)."""
    misses = 0
    start = None
    for i, flag in enumerate(flags):
        if flag:
            if start is None:
                start, misses = i, 0
            if i - start + 1 >= length:
                return start
        elif start is not None:
            misses += 1
            if misses > 1:
                start = None
    return None


def find_crotch(slicer, stature, step=2.0):
    """Height of the crotch, mm (see the module notes for the rule)."""
    heights = np.arange(0.35 * stature, 0.62 * stature, step)
    joined = []
    for h in heights:
        slab = slicer.slab(h)
        strip = np.sort(slab[np.abs(slab[:, 0]) < 6.0, 1])
        if len(strip) < 2 or len(slab) < 20:
            joined.append(False)
            continue
        depth = np.ptp(slab[:, 1])
        gaps = np.diff(strip)
        widest = int(np.argmax(gaps))
        # One loop: the strip meets a front and a back wall with the body's inside between.
        joined.append(gaps[widest] > 0.4 * depth)
    start = _runs_true(joined, int(30.0 / step))
    if start is None:
        raise GeometryError("torso", "no crotch found: the legs never join into one pelvis loop")
    return float(heights[start])


def lateral_gap(slab, side, start=0.0):
    """Lateral coordinate (|x|) where the torso loop ends on one side of a slab.

    Returns the middle of the first gap wider than :data:`ARM_GAP_MM` in the lateral
    coverage of the slab beyond ``start``, or None if the coverage is unbroken (arm and
    torso are one loop, or no arm is at this level). Callers that know the torso's width
    start the search well inside it but past the middle, so that scanner holes near the
    middle of the torso (under the bust, along the spine) do not pass for the arm gap.
    """
    lateral = np.sort(slab[:, 0] * SIDES[side])
    lateral = lateral[lateral > start]
    if len(lateral) < 2:
        return None
    gaps = np.diff(lateral)
    wide = np.flatnonzero(gaps > ARM_GAP_MM)
    if len(wide) == 0:
        return None
    i = wide[0]
    return float(0.5 * (lateral[i] + lateral[i + 1]))


def find_armpit(slicer, side, crotch_z, stature, step=2.0):
    """Armpit point of one side, body-frame mm (see the module notes for the rule).

    Scans upwards from well below the armpit; the armpit height is the first level from
    which the arm gap stays closed for 20 mm.
    """
    start = crotch_z + 0.55 * (0.82 * stature - crotch_z)
    heights = np.arange(start, 0.85 * stature, step)
    gaps = [lateral_gap(slicer.slab(h), side) for h in heights]
    closed = [g is None for g in gaps]
    first = _runs_true(closed, int(20.0 / step))
    if first is None or first == 0:
        raise GeometryError("torso", f"no {side} armpit found: the {side} arm never separates from the torso")
    below = heights[first - 1]
    gap_x = next(g for g in reversed(gaps[:first]) if g is not None)
    slab = slicer.slab(below, half=3.0)
    near = slab[np.abs(slab[:, 0] * SIDES[side] - gap_x) < 15.0]
    y = float(np.median(near[:, 1])) if len(near) else 0.0
    return np.array([SIDES[side] * gap_x, y, float(heights[first])])


def _smooth(values, width):
    kernel = np.ones(width) / width
    padded = np.pad(values, width // 2, mode="edge")
    return np.convolve(padded, kernel, mode="valid")[: len(values)]


def find_shoulder_and_neck(slicer, side, armpit, stature, step=2.0):
    """Shoulder point and side neck point of one side, and the neck's narrowest level.

    The coronal upper outline is traced as the lateral extent w(z) of each slab above the
    armpit (in the A-pose the arm's top edge, then the shoulder, then the neck). Its slope
    angle is about 45-60 degrees on the arm, 15-30 on the shoulder and near 90 on the
    neck; each corner is where the angle crosses the mean of the two neighbouring ones.
    """
    sign = SIDES[side]
    heights = np.arange(armpit[2] + 10.0, 0.95 * stature, step)
    extent = np.full(len(heights), np.nan)
    for i, h in enumerate(heights):
        lateral = slicer.slab(h)[:, 0] * sign
        lateral = lateral[lateral > 0]
        if len(lateral) >= 5:
            extent[i] = np.percentile(lateral, 99.0)
    valid = np.isfinite(extent)
    extent = np.interp(heights, heights[valid], extent[valid])
    extent = _smooth(extent, 5)
    # The neck: the first level above the shoulders where the outline stops narrowing.
    window = int(20.0 / step)
    neck_index = None
    for i in range(window, len(heights) - window):
        if extent[i] <= extent[i - window : i + window + 1].min() + 1e-9 and extent[i] < 0.6 * extent[0]:
            neck_index = i
            break
    if neck_index is None:
        raise GeometryError("torso", f"no neck found above the {side} shoulder")
    angle = np.degrees(np.arctan2(step, -np.gradient(extent)))  # 90 = vertical outline
    arm_angle = float(np.median(angle[: int(60.0 / step)]))
    flattest = int(np.argmin(angle[: neck_index]))
    shoulder_angle = float(angle[flattest])
    neck_angle = float(np.median(angle[max(flattest, neck_index - int(10.0 / step)) : neck_index + 1]))
    corner_low = (arm_angle + shoulder_angle) / 2.0
    # The silhouette's neck side leans less than a coronal section through the neck (the
    # trapezius behind fills it out), so the side neck corner is taken 10 degrees earlier;
    # this puts SNP within about 10 mm of the shared bodies' reference points.
    corner_high = (shoulder_angle + neck_angle) / 2.0 - 10.0
    sp_index = flattest
    while sp_index > 0 and angle[sp_index - 1] < corner_low:
        sp_index -= 1
    snp_index = flattest
    while snp_index < neck_index and angle[snp_index] < corner_high:
        snp_index += 1

    def outline_point(index):
        h = heights[index]
        slab = slicer.slab(h, half=2.0)
        lateral = slab[:, 0] * sign
        rim = slab[lateral > extent[index] - 6.0]
        y = float(np.median(rim[:, 1])) if len(rim) else 0.0
        return np.array([sign * extent[index], y, h])

    return outline_point(sp_index), outline_point(snp_index), float(heights[neck_index])


def find_levels(points, stature=None):
    """Crotch, armpits, shoulder and side neck points of a cleaned body-frame scan.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Body-frame points (mm, floor at z = 0), outliers removed.

    Returns
    -------
    BodyLevels
    """
    slicer = points if isinstance(points, BodySlicer) else BodySlicer(points)
    if stature is None:
        stature = slicer.top
    crotch = find_crotch(slicer, stature)
    armpit, shoulder, side_neck, neck_levels = {}, {}, {}, []
    for side in SIDES:
        armpit[side] = find_armpit(slicer, side, crotch, stature)
        sp, snp, neck_z = find_shoulder_and_neck(slicer, side, armpit[side], stature)
        shoulder[side], side_neck[side] = sp, snp
        neck_levels.append(neck_z)
    # Sections stop on the neck column: above both side neck points (so that the
    # neckline through FNP, SNP and BNP lies on the surface) and below the narrowest neck.
    snp_top = max(p[2] for p in side_neck.values())
    neck_top = min(snp_top + 15.0, min(neck_levels))
    return BodyLevels(
        stature=float(stature),
        crotch_z=crotch,
        armpit=armpit,
        shoulder=shoulder,
        side_neck=side_neck,
        neck_top_z=float(max(neck_top, snp_top)),
    )
