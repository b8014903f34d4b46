"""Torso extraction: from the cleaned body scan to the points of the torso alone.

The body is read slab by slab (thin horizontal layers of points, in the body frame of
:mod:`MTMWorkbench.core.frame`). Rules, each written down where it is applied:

* crotch: the gap between the legs in the front-view silhouette, followed up from the
  knees, closes at or just below the crotch; from there up, the crotch is the first level
  where the mid-sagittal strip of the slab meets a front or back wall of the pelvis loop
  (where the thighs touch, the strip meets only their inner walls, mid-depth);
* armpit (per side): the gap between arm and torso in the front-view silhouette, followed
  up by continuity from where it is widest; the armpit is where it closes (see
  :mod:`MTMWorkbench.core.silhouette`). The gap's middle, row by row, is the arm cut below
  the armpit;
* shoulder point and side neck point (per side): corners of the upper outline in the
  coronal view, traced as the lateral extent of each slab, where the outline turns from
  the arm's slope to the shoulder's and from the shoulder's to the neck's (mid-angle rule);
* arms: below the armpit, everything lateral of the arm cut is dropped; above it,
  everything lateral of the armscye plane through the armpit and the shoulder point (the
  plane contains the anterior direction).
"""

from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from MTMWorkbench.core.sampling import REFERENCE_SAMPLING
from MTMWorkbench.core.silhouette import PHASES, CoronalImage, empty_runs, track_gap
from MTMWorkbench.errors import GeometryError, LevelsNotFound, give_hint

SIDES = {"right": 1.0, "left": -1.0}

#: Fraction of the slab's depth, at the front and at the back, where a point of the
#: mid-sagittal strip counts as a wall of the pelvis loop (the inner walls of touching
#: thighs lie in between).
PELVIS_WALL_FRACTION = 0.3


class BodySlicer:
    """Fast access to the horizontal slabs of a point cloud.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Body-frame points, mm.
    sampling : ScanSampling, optional
        The scan's point spacing and noise; sets the default slab thickness.
    """

    def __init__(self, points, sampling=None):
        order = np.argsort(points[:, 2], kind="stable")
        self.points = points[order]
        self.z = self.points[:, 2]
        self.sampling = sampling or REFERENCE_SAMPLING

    def slab(self, height, half=None):
        """Points with ``|z - height| <= half``, shape (k, 3); ``half`` defaults to the
        scan's :attr:`ScanSampling.slab_half`."""
        half = self.sampling.slab_half if half is None else half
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
    arm_cut : dict side -> ndarray (k, 2)
        Below each armpit, the middle of the arm-torso gap: rows of (z, |x|), z
        increasing. Points laterally beyond it are arm.
    """

    stature: float
    crotch_z: float
    armpit: Dict[str, np.ndarray]
    shoulder: Dict[str, np.ndarray]
    side_neck: Dict[str, np.ndarray]
    neck_top_z: float
    notes: List[str] = field(default_factory=list)
    arm_cut: Dict[str, np.ndarray] = field(default_factory=dict)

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
            "arm_cut": {k: np.round(v, 3).tolist() for k, v in self.arm_cut.items()},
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
            arm_cut={k: np.asarray(v, dtype=float).reshape(-1, 2) for k, v in data.get("arm_cut", {}).items()},
        )

    def arm_cut_x(self, side, height):
        """|x| beyond which the points of a slab below the armpit are arm, mm."""
        cut = self.arm_cut.get(side)
        if cut is None or len(cut) == 0:
            return float(abs(self.armpit[side][0]))
        return float(np.interp(height, cut[:, 0], cut[:, 1]))


def _over_phases(measure):
    """``measure(phase)`` for every grid phase; None if any phase finds nothing."""
    results = [measure(phase) for phase in PHASES]
    if any(r is None for r in results):
        return None
    return results


def _leg_gap_closure(points, cell, stature, phase):
    """Top of the gap between the legs in the front view, mm, or None."""
    image = CoronalImage.of(points, cell, phase)
    middle = image.col_of(0.0)
    for row in range(image.row_of(0.25 * stature), image.row_of(0.4 * stature)):
        runs = [r for r in empty_runs(image.occupied[row]) if r[0] <= middle + 1 and r[1] >= middle]
        if runs:
            trail = track_gap(image, row, runs[0], +1, image.row_of(0.7 * stature))
            return image.z_top(trail[-1][0])
    return None


def _meets_pelvis_wall(slab, strip_half):
    if len(slab) < 20:
        return False
    front, back = slab[:, 1].max(), slab[:, 1].min()
    depth = front - back
    strip = slab[np.abs(slab[:, 0]) < strip_half, 1]
    wall = PELVIS_WALL_FRACTION * depth
    return bool(((strip < back + wall) | (strip > front - wall)).any())


def find_crotch(slicer, stature):
    """Height of the crotch, mm (see the module notes for the rule)."""
    sampling = slicer.sampling
    closures = _over_phases(lambda f: _leg_gap_closure(slicer.points, sampling.spacing, stature, f))
    if closures is None:
        raise GeometryError("torso", "no crotch found: no gap between the legs in the front view "
                                     + give_hint("CROTCH"))
    closure = float(np.median(closures))
    for height in np.arange(closure, closure + 0.1 * stature, 1.0):
        if _meets_pelvis_wall(slicer.slab(height), sampling.strip_half):
            return float(height)
    raise GeometryError("torso", f"no crotch found: the legs' gap closes at {closure:.0f} mm "
                                 f"but no pelvis loop follows " + give_hint("CROTCH"))


#: How many of the front view's widest gaps beside the torso are followed up when looking
#: for the arm's (a heavy man's mesh: the gap past his hand was the widest in half the grid
#: phases, and its top put the armpit 76 mm low).
ARM_GAP_CANDIDATES = 6


def _arm_gap(points, sign, cell, crotch_z, stature, phase):
    """The arm-torso gap of one side in the front view: its trail of (row, start, stop)
    from the crotch level up to where it closes, and the image; None if there is none."""
    lateral = points[:, 0] * sign
    side = points[lateral > -2.0 * cell]
    mirrored = np.column_stack([side[:, 0] * sign, side[:, 1], side[:, 2]])
    image = CoronalImage.of(mirrored, cell, phase)
    middle = image.col_of(0.0)
    candidates = []
    for row in range(image.row_of(crotch_z + 0.1 * (stature - crotch_z)), image.row_of(0.85 * stature)):
        candidates += [(b - a, row, (a, b)) for a, b in empty_runs(image.occupied[row]) if a > middle]
    # The arm gap runs from the hand up to the armpit: past the hand or between the
    # fingers a gap may be wider, but it is short (a hole near the armpit too).
    trails, tracked = [], set()
    for _, row, run in sorted(candidates, key=lambda c: (-c[0], c[1], c[2])):
        if len(trails) == ARM_GAP_CANDIDATES:
            break
        if (row, run) in tracked:
            continue  # a row of a gap already followed
        up = track_gap(image, row, run, +1, image.occupied.shape[0] - 2, narrowing=True)
        down = track_gap(image, row, run, -1, image.row_of(crotch_z))
        tracked.update((r, (a, b)) for r, a, b in up + down)
        trails.append(down[::-1] + up[1:])
    if not trails:
        return None
    # Where a gap stops depends a little on where it is followed from (a narrower start
    # may run on past the armpit's hole): the widest of those that run at least half as
    # long as the longest.
    longest = max(len(trail) for trail in trails)
    return next(trail for trail in trails if 2 * len(trail) >= longest), image


def find_armpit(slicer, side, crotch_z, stature):
    """Armpit point of one side and the arm cut below it (see the module notes for the rule).

    Returns
    -------
    armpit : ndarray, shape (3,)
        Body-frame mm.
    arm_cut : ndarray, shape (k, 2)
        (z, |x|) of the gap's middle, z increasing, up to the armpit.
    """
    sign = SIDES[side]
    cell = slicer.sampling.spacing
    gaps = _over_phases(lambda f: _arm_gap(slicer.points, sign, cell, crotch_z, stature, f))
    if gaps is None:
        raise GeometryError("torso", f"no {side} armpit found: no gap between the {side} arm and the torso "
                                     f"in the front view " + give_hint("SXP"))
    tops, xs = [], []
    for trail, image in gaps:
        row, a, b = trail[-1]
        # The gap is open in its last row and closed in the next: take the middle of that.
        tops.append(image.z_top(row) + 0.5 * cell)
        xs.append(image.x_of(0.5 * (a + b)))
    height, gap_x = float(np.median(tops)), float(np.median(xs))
    trail, image = gaps[0]
    cut = np.array([(image.z0 + (r + 0.5) * cell, image.x_of(0.5 * (a + b))) for r, a, b in trail])
    cut = np.vstack([cut[cut[:, 0] < height], [[height, gap_x]]])
    # The gap's middle steps by whole cells; sections at any level must see the same
    # smooth cut (so the surface does not depend on where the sections fall).
    cut[:-1, 1] = _smooth(cut[:, 1], 5)[:-1]
    slab = slicer.slab(height - cell, half=2.0 * cell)
    near = slab[np.abs(slab[:, 0] * sign - gap_x) < 15.0]
    y = float(np.median(near[:, 1])) if len(near) else 0.0
    return np.array([sign * gap_x, y, height]), cut


def _smooth(values, width):
    kernel = np.ones(width) / width
    padded = np.pad(values, width // 2, mode="edge")
    return np.convolve(padded, kernel, mode="valid")[: len(values)]


def find_shoulder_and_neck(slicer, side, armpit, stature, step=2.0):
    """Shoulder point and side neck point of one side, and the neck's narrowest level.

    The outline is read on a grid of levels ``step`` apart, whose corners move by a whole
    step as the grid shifts: each is found on grids shifted by the :data:`PHASES` of a
    step (from a fixed origin, not from the armpit) and the median taken, so the points
    do not hinge on where the grid falls.
    """
    found = [_shoulder_and_neck_on_grid(slicer, side, armpit, stature, step, phase) for phase in PHASES]
    sp = np.median([f[0] for f in found], axis=0)
    snp = np.median([f[1] for f in found], axis=0)
    return sp, snp, float(np.median([f[2] for f in found]))


def _shoulder_and_neck_on_grid(slicer, side, armpit, stature, step, phase):
    """`find_shoulder_and_neck` on the levels ``(k + phase) * step``, k whole, above the armpit.

    The coronal upper outline is traced as the lateral extent w(z) of each slab above the
    armpit, the wider of the two sides' (in the A-pose the arm's top edge, then the
    shoulder, then the neck). Its slope angle is about 45-60 degrees on the arm, 15-30 on
    the shoulder and near 90 on the neck; each corner is where the angle crosses the mean
    of the two neighbouring ones.
    """
    sign = SIDES[side]
    start = (np.ceil((armpit[2] + 10.0) / step - phase) + phase) * step
    heights = np.arange(start, 0.95 * stature, step)
    extent = _outline_extent(slicer, heights)
    neck_index = _neck_index(extent, step)
    if neck_index is None:
        raise GeometryError("torso", f"no neck found above the {side} shoulder " + give_hint("SP", "SNP"))
    angle = np.degrees(np.arctan2(step, -np.gradient(extent)))  # 90 = vertical outline
    arm_angle = float(np.median(angle[: int(60.0 / step)]))
    flattest = int(np.argmin(angle[: neck_index]))
    shoulder_angle = float(angle[flattest])
    neck_angle = float(np.median(angle[max(flattest, neck_index - int(10.0 / step)) : neck_index + 1]))
    corner_low = (arm_angle + shoulder_angle) / 2.0
    # The silhouette's neck side leans less than a coronal section through the neck (the
    # trapezius behind fills it out), so the side neck corner is taken 10 degrees earlier.
    corner_high = (shoulder_angle + neck_angle) / 2.0 - 10.0
    # A bump on the shoulder (a muscular deltoid, the acromion's edge) steepens the
    # outline for a few millimetres: the arm begins only where it stays steep.
    steep_run = max(3, int(np.ceil(3.0 * slicer.sampling.spacing / step)))
    sp_index = flattest
    while sp_index > 0 and not (angle[max(0, sp_index - steep_run) : sp_index] >= corner_low).all():
        sp_index -= 1
    neck_run = max(steep_run, int(round(NECK_SIDE_RUN_MM / step)))
    snp_index = _first_lasting(angle, flattest, neck_index, corner_high, neck_run)

    def outline_point(index):
        h = heights[index]
        slab = slicer.slab(h, half=max(2.0, slicer.sampling.slab_half))  # a row at least
        # The rim of both sides together, as the outline is the wider side's: a hole in the
        # scan on one side (60 mm across behind one side of a slim neck) leaves that side's
        # rim only its front, and the neck's depth with it.
        lateral = np.abs(slab[:, 0])
        edge = min(extent[index], percentile_99(lateral)) if len(lateral) >= 5 else extent[index]
        rim = slab[lateral > edge - 6.0]
        # The middle of the rim from front to back: scanners see one side of a shoulder's
        # top better than the other, which pulls a median that way.
        y = float(np.mean(np.percentile(rim[:, 1], [10.0, 90.0]))) if len(rim) else 0.0
        return np.array([sign * extent[index], y, h])

    snp = outline_point(snp_index)
    # SNP is where the neck's side meets the shoulder at the neck's own depth. Behind it the
    # trapezius rises above that corner, on heavy and muscular bodies by 15-30 mm, and fills
    # out the whole silhouette's corner: the corner is read again on the silhouette of the
    # body in front of the first SNP's depth, which the trapezius does not reach.
    front = _outline_extent(slicer, heights, in_front_of=snp[1])
    front_neck = _neck_index(front, step)
    if front_neck is not None and front_neck > sp_index:
        front_angle = np.degrees(np.arctan2(step, -np.gradient(front)))
        front_flattest = sp_index + int(np.argmin(front_angle[sp_index:front_neck]))
        front_neck_angle = float(np.median(front_angle[max(front_flattest, front_neck - int(10.0 / step)):
                                                       front_neck + 1]))
        corner_front = (float(front_angle[front_flattest]) + front_neck_angle) / 2.0 - FRONT_CORNER_OFFSET_DEG
        index = _first_lasting(front_angle, front_flattest, front_neck, corner_front, neck_run)
        snp = np.array([sign * front[index], snp[1], heights[index]])
    return outline_point(sp_index), snp, float(heights[neck_index])


#: The neck's side stays steep for at least this long above the side neck point, mm.
NECK_SIDE_RUN_MM = 10.0


def _first_lasting(angle, start, stop, corner, run):
    """The first index from ``start`` (at most ``stop``) where the outline's slope angle
    reaches ``corner`` and stays there for ``run`` levels (or up to ``stop``): the neck's
    side, not a few steep levels where holes on both sides of a shoulder at once (a slim
    woman's scanner mesh) narrowed the outline early, 20 mm below her neck."""
    index = start
    while index < stop and not (angle[index : min(index + run, stop + 1)] >= corner).all():
        index += 1
    return index


def percentile_99(values):
    """``np.percentile(values, 99.0)`` to the bit (numpy's default linear method: the same
    two order statistics and the same interpolation), without its overhead per call, which
    made the outline's thousands of small slabs 2 s of a body's preparation. ``values``:
    (n,) finite, n >= 1."""
    n = len(values)
    virtual = (n - 1) * 0.99
    lo = int(np.floor(virtual))
    hi = min(lo + 1, n - 1)
    part = np.partition(values, [lo, hi])
    a, b = part[lo], part[hi]
    t = virtual - lo
    step = b - a
    return b - step * (1.0 - t) if t >= 0.5 else a + step * t  # numpy's _lerp, both branches


def _outline_extent(slicer, heights, in_front_of=None):
    """The coronal upper outline: lateral extent (mm) of each slab at ``heights``, the wider
    of the two sides' (a hole in the scan narrows one side's outline, never widens it: stray
    points are gone, and the torso is symmetrised), smoothed; only of the points in front of
    ``in_front_of`` (y, mm) when given."""
    extent = np.full(len(heights), np.nan)
    for i, h in enumerate(heights):
        slab = slicer.slab(h)
        x = slab[:, 0] if in_front_of is None else slab[slab[:, 1] > in_front_of, 0]
        for lateral in (x[x > 0], -x[x < 0]):
            if len(lateral) >= 5:
                extent[i] = np.fmax(extent[i], percentile_99(lateral))
    valid = np.isfinite(extent)
    if not valid.any():
        return np.zeros(len(heights))
    return _smooth(np.interp(heights, heights[valid], extent[valid]), 5)


def _neck_index(extent, step):
    """The neck: the first level above the shoulders where the outline stops narrowing."""
    window = int(20.0 / step)
    for i in range(window, len(extent) - window):
        if extent[i] <= extent[i - window : i + window + 1].min() + 1e-9 and extent[i] < 0.6 * extent[0]:
            return i
    return None


#: The torso surface reaches this far up the neck above the side neck points (the narrowest
#: neck permitting): the back neckline's normal section rises above SNP where it crosses a
#: trapezius that slopes up behind the neck (on a heavy man 10 mm above SNP was not enough).
NECK_ABOVE_SNP_MM = 30.0


#: On the outline of the body in front of the neck's depth, SNP is this many degrees before
#: the mean of the shoulder's and the neck's slope angles: the front's neck side still
#: leans a little where the shoulder's front slopes into it (of 0, 5 and 10 degrees, 5 puts
#: SNP nearest the 27 reference bodies' points: median 4 mm, 17 at most).
FRONT_CORNER_OFFSET_DEG = 5.0


#: The landmarks that give body preparation's levels by hand (the subject's right; the
#: left side takes their mirror): the crotch (only its height is used), the armpit, the
#: shoulder point and the side neck point.
LEVEL_LANDMARKS = ("CROTCH", "SXP", "SP", "SNP")

#: What each level's search needs found first.
_NEEDS = {"SXP": "CROTCH", "SP": "SXP", "SNP": "SXP"}

#: A given armpit, shoulder or side neck point this close to the one found (in the coronal
#: |x|-z plane) is the found one written back: the landmark file holds the surface's
#: landmarks, which lie a few millimetres from the levels' points, mm.
LEVEL_MATCH_MM = 3.0

#: The SP landmark lies on the armhole, the torso surface's curve this far inside the
#: arm's cut (``offset_mm`` of the rules' SP+SXP plane, ``schemes/feature_lines.json``):
#: the cut for a given SP passes this far outside it, mm.
GIVEN_SP_INSIDE_CUT_MM = 5.0


def find_levels(points, stature=None, given=None):
    """Crotch, armpits, shoulder and side neck points of a cleaned body-frame scan.

    Parameters
    ----------
    points : ndarray, shape (n, 3) or BodySlicer
        Body-frame points (mm, floor at z = 0), outliers removed.
    stature : float, optional
    given : dict name -> ndarray (3,), optional
        Landmarks set by the user (body frame, the subject's right; other names are
        ignored): ``CROTCH``'s height is the crotch level, ``SXP`` the armpit, ``SP`` the
        shoulder point and ``SNP`` the side neck point, each in place of the search (the
        left side takes the mirror). Below a given armpit the arm cut is the arm gap's
        middle where the gap can be followed, else the vertical at the armpit's |x|.
        A given SP is the landmark on the armhole: the arm's cut above the armpit passes
        :data:`GIVEN_SP_INSIDE_CUT_MM` outside it. A given point within
        :data:`LEVEL_MATCH_MM` of the found one is taken as the found one, so a landmark
        file written by the ``landmarks`` command gives back the levels it was found with.

    Returns
    -------
    BodyLevels

    Raises
    ------
    LevelsNotFound
        A level neither found nor given, or levels that contradict each other: the first
        problem met; its ``found`` and ``missing`` say what was decided and what was not.
    """
    slicer = points if isinstance(points, BodySlicer) else BodySlicer(points)
    if stature is None:
        stature = slicer.top
    given = {name: np.asarray(given[name], dtype=float) for name in LEVEL_LANDMARKS if name in (given or {})}
    missing, problems = {}, []

    def undecided(names, exc):
        for name in names:
            missing.setdefault(name, exc.problem)
        problems.append(exc.problem)

    crotch = float(given["CROTCH"][2]) if "CROTCH" in given else None
    if crotch is None:
        try:
            crotch = find_crotch(slicer, stature)
        except GeometryError as exc:
            undecided(["CROTCH"], exc)
    armpit, arm_cut, shoulder, side_neck, neck_levels = {}, {}, {}, {}, []
    for side in SIDES if crotch is not None else ():
        try:
            armpit[side], arm_cut[side] = _armpit_of(slicer, side, crotch, stature, given)
        except GeometryError as exc:
            undecided(["SXP"], exc)
            continue
        try:
            sp, snp, neck_z = find_shoulder_and_neck(slicer, side, armpit[side], stature)
            neck_levels.append(neck_z)
        except GeometryError as exc:
            if "SP" not in given or "SNP" not in given:
                undecided([n for n in ("SP", "SNP") if n not in given], exc)
                continue
            sp = snp = None
        if sp is not None:
            sp[1] = _arm_middle(slicer, side, armpit[side], arm_cut[side], default=sp[1])
        shoulder[side] = _given_or_found(_cut_top(given["SP"], armpit[side]) if "SP" in given else None, sp, side)
        side_neck[side] = _given_or_found(given.get("SNP"), snp, side)
    # The torso is made symmetric about the sagittal plane (its sections are), so are its
    # points: each is the mean of its two sides' findings, which also halves what a hole
    # or a bump on one side of the scan does to it.
    for points in (armpit, shoulder, side_neck):
        if len(points) == len(SIDES):
            mean = 0.5 * (points["right"] + points["left"] * np.array([-1.0, 1.0, 1.0]))
            points["right"], points["left"] = mean, mean * np.array([-1.0, 1.0, 1.0])
    found = {"CROTCH": np.array([0.0, 0.0, crotch])} if crotch is not None else {}
    for name, points in (("SXP", armpit), ("SP", shoulder), ("SNP", side_neck)):
        if name in missing:
            continue
        if len(points) == len(SIDES):
            found[name] = points["right"].copy()
        else:
            missing[name] = f"not searched: needs {_NEEDS[name]}"
    if missing:
        raise LevelsNotFound("torso", problems[0], found=found, missing=missing)
    try:
        for side in SIDES:
            check_order(side, armpit[side], shoulder[side], side_neck[side])
    except GeometryError as exc:
        names = getattr(exc, "landmarks", ("SXP", "SP", "SNP"))
        raise LevelsNotFound("torso", exc.problem, found={k: v for k, v in found.items() if k not in names},
                             missing={n: exc.problem for n in names}) from None
    if crotch >= armpit["right"][2]:
        problem = (f"the crotch ({crotch:.0f} mm) is not below the armpits ({armpit['right'][2]:.0f} mm) "
                   + give_hint("CROTCH", "SXP", verb="give or correct"))
        raise LevelsNotFound("torso", problem, found={"SP": found["SP"], "SNP": found["SNP"]},
                             missing={"CROTCH": problem, "SXP": problem})
    # Sections stop on the neck column: above both side neck points (so that the
    # neckline through FNP, SNP and BNP lies on the surface) and below the narrowest neck.
    snp_top = max(p[2] for p in side_neck.values())
    neck_top = min([snp_top + NECK_ABOVE_SNP_MM] + neck_levels)
    return BodyLevels(
        stature=float(stature),
        crotch_z=crotch,
        armpit=armpit,
        shoulder=shoulder,
        side_neck=side_neck,
        neck_top_z=float(max(neck_top, snp_top)),
        notes=[f"{name} given in a landmark file" for name in given],
        arm_cut=arm_cut,
    )


#: The upper arm's section this far below the armpit gives the shoulder point's place
#: front to back, mm.
ARM_AXIS_BELOW_ARMPIT_MM = 30.0


def _arm_middle(slicer, side, armpit, arm_cut, default, below=ARM_AXIS_BELOW_ARMPIT_MM):
    """Front-to-back middle of the upper arm just below the armpit, mm (``default`` where
    the arm has no section there).

    The acromion sits over the humeral head, from which the arm hangs, so the arm's middle
    places the shoulder point front to back; the shoulder's own top does not: on a heavy
    back it reaches far behind the joint.
    """
    height = armpit[2] - below
    cut = float(np.interp(height, arm_cut[:, 0], arm_cut[:, 1])) if len(arm_cut) else abs(armpit[0])
    slab = slicer.slab(height)
    arm = slab[slab[:, 0] * SIDES[side] > cut]
    if len(arm) < 5:
        return default
    return float(np.mean(np.percentile(arm[:, 1], [1.0, 99.0])))


def _on_side(point, side):
    """A right-side landmark (or its mirror) on ``side``."""
    return np.array([SIDES[side] * abs(point[0]), point[1], point[2]])


def _cut_top(sp, armpit, inside=GIVEN_SP_INSIDE_CUT_MM):
    """The shoulder point of the arm's cut for a given SP landmark, on the subject's right.

    The cut is the plane through the armpit and the shoulder point containing +Y, a line
    A-S in the coronal (|x|, z) plane; the landmark P lies ``inside`` mm inside it. S is P
    moved ``inside`` mm along the line's outward normal n, with n . (P - A) = -inside.
    """
    p, a = np.array([abs(sp[0]), sp[2]]), np.array([abs(armpit[0]), armpit[2]])
    w = p - a
    d = float(np.linalg.norm(w))
    if d <= inside:
        return np.array([abs(sp[0]), sp[1], sp[2]])
    along = w / d
    across = np.array([along[1], -along[0]]) * (1.0 if along[1] >= 0 else -1.0)  # lateral
    sin_phi = -inside / d
    normal = np.sqrt(1.0 - sin_phi**2) * across + sin_phi * along
    top = p + inside * normal
    return np.array([top[0], sp[1], top[1]])


def _given_or_found(given, found, side):
    """A level's point on ``side``: the given one (right side), unless it is the found one."""
    if given is None:
        return found
    point = _on_side(given, side)
    if found is not None and np.hypot(abs(point[0]) - abs(found[0]), point[2] - found[2]) <= LEVEL_MATCH_MM:
        return found
    return point


def _armpit_of(slicer, side, crotch_z, stature, given):
    """Armpit and arm cut of one side: found, or the given SXP with the arm gap's middle
    below it (an empty cut, the vertical at the armpit's |x|, where no gap is found)."""
    if "SXP" not in given:
        return find_armpit(slicer, side, crotch_z, stature)
    try:
        found, cut = find_armpit(slicer, side, crotch_z, stature)
    except GeometryError:
        return _on_side(given["SXP"], side), np.empty((0, 2))
    point = _given_or_found(given["SXP"], found, side)
    if point is found:
        return found, cut
    return point, np.vstack([cut[cut[:, 0] < point[2]], [[point[2], abs(point[0])]]])


#: How far the armpit may lie outside the shoulder point, as a fraction of the height between
#: them (about 14 degrees of lean outwards): on slim sloping shoulders the acromion is only
#: 10 mm outside the armpit and each is found within about 12 mm, while an armpit found on
#: the arm lies 40 mm and more outside.
ARMHOLE_LEAN_MAX = 0.25


def check_order(side, armpit, shoulder, side_neck):
    """Levels and points that contradict each other stop the run, naming both."""
    sign = SIDES[side]
    if armpit[2] >= shoulder[2]:
        raise _contradiction(f"the {side} armpit ({armpit[2]:.0f} mm) is not below the {side} shoulder "
                             f"point ({shoulder[2]:.0f} mm)", "SXP", "SP")
    if armpit[0] * sign - shoulder[0] * sign > ARMHOLE_LEAN_MAX * (shoulder[2] - armpit[2]):
        raise _contradiction(f"the {side} armpit (|x| {abs(armpit[0]):.0f} mm) lies outside the {side} "
                             f"shoulder point (|x| {abs(shoulder[0]):.0f} mm)", "SXP", "SP")
    if side_neck[2] <= shoulder[2]:
        raise _contradiction(f"the {side} side neck point ({side_neck[2]:.0f} mm) is not above the {side} "
                             f"shoulder point ({shoulder[2]:.0f} mm)", "SNP", "SP")


def _contradiction(problem, *names):
    """The error of two levels that contradict each other; ``landmarks`` names them."""
    error = GeometryError("torso", f"{problem} " + give_hint(*names, verb="give or correct"))
    error.landmarks = names
    return error
