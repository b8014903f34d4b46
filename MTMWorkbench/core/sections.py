"""Torso cross-sections: the method's preprocessing steps 1-6.

For each horizontal level the torso points of a thin slab are

1. sorted (binned by angle about the slab's centre, one robust radius per bin),
2. fitted with a periodic smoothing B-spline (scipy.interpolate.splprep), whose
   bounding-rectangle centre O is taken,
3. re-sampled at M uniform angles about O, the first sample at the back centre,
4. symmetrised about the sagittal plane (x = 0 in the body frame): rho_k = rho_(M-k),
5. fitted again and re-sampled about the new centre O,
6. replaced by their convex hull (scipy.spatial.ConvexHull), re-sampled at the same
   angles: a tape-measure body.

The result is a :class:`SectionStack`, the second type of the pipeline.
"""

import json
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from scipy.interpolate import splev, splprep
from scipy.spatial import ConvexHull

from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.core.frame import BodyFrame
from MTMWorkbench.core.torso import SIDES, BodyLevels
from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM
from MTMWorkbench.errors import GeometryError, MTMError

#: Angular bins used to sort and de-noise a slab (2 degrees each).
SORT_BINS = 180

#: Widest stretch of a section's outline, as an angle about its centre, that the scan
#: may leave unseen (a hole, a dropout under the bust); the fitted curve bridges it.
MAX_UNSEEN_DEGREES = 90.0

#: Dense samples of a fitted section curve used for O, rays and the hull.
DENSE_SAMPLES = 720

FORMAT_VERSION = 1


def _angles(m):
    """M uniform angles starting at the back centre (-Y), counter-clockwise seen from above."""
    return -np.pi / 2.0 + 2.0 * np.pi * np.arange(m) / m


def mirror_limits(slicer, levels, height):
    """|x| within which a torso section at ``height`` may fill a hole in one flank from the
    other's mirror image (right, left), mm. Below the armpits, a gap
    (:attr:`ScanSampling.gap`) inside each side's arm cut: what the other side's flank
    holds nearer its cut may be left of its arm (a young man's mesh, 4 mm under the
    armpit: his left flank taken from the right's gained 13 mm of girth). Above them, the
    same gap inside each side's armscye plane, which cuts the arm off there; on the neck
    (a hole 60 mm across one side of a man's neck left 160 degrees of it unseen) the
    planes lie far outside."""
    margin = slicer.sampling.gap
    if height >= levels.armpit_z:
        return tuple(_armscye_x(levels, side, height) - margin for side in ("right", "left"))
    return tuple(levels.arm_cut_x(side, height) - margin for side in ("right", "left"))


def _armscye_x(levels, side, height):
    """|x| of the armscye plane (through the armpit and the shoulder point, containing +Y)
    at ``height`` on ``side``, mm; the vertical through the armpit where the two points
    stand one above the other."""
    sign = SIDES[side]
    ax, az = levels.armpit[side][0] * sign, levels.armpit[side][2]
    sx, sz = levels.shoulder[side][0] * sign, levels.shoulder[side][2]
    if not sz > az:
        return float(ax)
    return float(ax + (height - az) * (sx - ax) / (sz - az))


def torso_slab(slicer, levels, height, half=None):
    """The torso's points in the slab at ``height``: arms and hands removed, shape (k, 3).

    Below each armpit everything lateral of the arm cut (the middle of the arm-torso gap
    in the front view, :attr:`BodyLevels.arm_cut`) is an arm or a hand. Above it the
    armscye plane through the armpit and the shoulder point (which contains the anterior
    direction) cuts the arm off. The slab is about one scan row thick
    (:attr:`ScanSampling.slab_half`) unless ``half`` is given. Above the armpits, where a
    hole of the scan leaves a stretch of the outline unseen, the nearest slabs above and
    below that see it lend their points there (at this height).
    """
    points = _torso_points(slicer, levels, height, half)
    armpit = levels.armpit_z
    step = 2.0 * slicer.sampling.slab_half if half is None else 2.0 * half
    if height < armpit:
        # Below the armpits a hole is bridged by the section's fit, as a tape bridges it;
        # the flank just under the arm, which scanners rarely see, is narrower than the
        # flank lower down that would lend its points. Only a hole too wide to bridge
        # borrows from the nearest slabs that see it (never across the armpit or the crotch).
        if len(points) < 8 or _widest_unseen_degrees(_bin_by_angle(points[:, :2], _bounding_centre(
                points[:, :2])), _bounding_centre(points[:, :2])) <= MAX_UNSEEN_DEGREES:
            return points

        def below_armpit(other):
            if not levels.crotch_z < other < armpit:
                return np.zeros((0, 3))
            return _torso_points(slicer, levels, other, half)

        return _fill_unseen(points, below_armpit, height, step)

    neck = height > max(p[2] for p in levels.shoulder.values())

    def lender(other):
        # Never across the armpit: above it the arm is cut by a plane, below by the gap.
        # Above the shoulders only from below: the chin juts out over the neck's front,
        # which it hides from the scanner, so what lies above a neck hole is no stand-in.
        if other < armpit or (neck and other > height):
            return np.zeros((0, 3))
        return _torso_points(slicer, levels, other, half)

    return _fill_unseen(points, lender, height, step, narrowing=neck)


#: A run of at least this many empty angular bins is a hole, not sampling sparsity.
HOLE_BINS = 8

#: How far above and below a hole its stand-in points may come from, mm.
HOLE_REACH_MM = 50.0


def _empty_bins(points_xy, centre, bins=SORT_BINS):
    """Angular bin (about ``centre``) of each point and which bins lie in runs of at least
    :data:`HOLE_BINS` empty ones (circularly)."""
    offset = points_xy - centre
    angle = np.arctan2(offset[:, 1], offset[:, 0])
    index = np.minimum(((angle + np.pi) / (2.0 * np.pi) * bins).astype(int), bins - 1)
    filled = np.zeros(bins, dtype=bool)
    filled[index] = True
    if filled.all() or not filled.any():
        return index, ~filled
    start = int(np.argmax(filled))  # runs are counted from a filled bin, so none wraps
    rolled = np.roll(~filled, -start)
    hole = np.zeros(bins, dtype=bool)
    run = 0
    for i in range(bins + 1):
        if i < bins and rolled[i]:
            run += 1
            continue
        if run >= HOLE_BINS:
            hole[i - run : i] = True
        run = 0
    return index, np.roll(hole, start)


def _fill_unseen(points, points_at, height, step, narrowing=False):
    """Add, for the angular bins a slab leaves unseen, the points of the nearest slab above
    and the nearest below that see them, moved to ``height``.

    ``narrowing``: the body only narrows upwards here (above the shoulder points), so a
    point lent from below reaches no farther from the centre than the slab's own farthest
    point: from 50 mm down a neck's hole would take in the shoulders, and the surface
    through such a section folds over the shoulder line."""
    if len(points) < 8:
        return points
    centre = 0.5 * (points[:, :2].min(axis=0) + points[:, :2].max(axis=0))
    _, hole = _empty_bins(points[:, :2], centre)
    if not hole.any():
        return points
    reach = np.linalg.norm(points[:, :2] - centre, axis=1).max() if narrowing else np.inf
    lent = []
    for direction in (+1.0, -1.0):
        wanted = hole.copy()
        for k in range(1, int(HOLE_REACH_MM / step) + 1):
            other = points_at(height + direction * k * step)
            if len(other) == 0:
                break
            index, _ = _empty_bins(other[:, :2], centre)
            take = wanted[index]
            if take.any():
                offset = other[take, :2] - centre
                radius = np.linalg.norm(offset, axis=1)
                moved = centre + offset * np.minimum(1.0, reach / np.maximum(radius, 1e-9))[:, None]
                lent.append(np.column_stack([moved, np.full(int(take.sum()), height)]))
                wanted[index[take]] = False
            if not wanted.any():
                break
    return np.vstack([points] + lent) if lent else points


def _torso_points(slicer, levels, height, half):
    slab = slicer.slab(height, half)
    keep = np.ones(len(slab), dtype=bool)
    cut_walls = []
    for side, sign in SIDES.items():
        lateral = slab[:, 0] * sign
        armpit = levels.armpit[side]
        shoulder = levels.shoulder[side]
        if height >= armpit[2]:
            # Plane through armpit and shoulder point containing +Y: in the coronal (x, z)
            # plane it is the line A-S; points beyond it, laterally, are arm.
            ax, az = armpit[0] * sign, armpit[2]
            sx, sz = shoulder[0] * sign, shoulder[2]
            normal = np.array([sz - az, -(sx - ax)])  # points laterally (outwards)
            if normal[0] < 0:
                normal = -normal
            side_of = (lateral - ax) * normal[0] + (slab[:, 2] - az) * normal[1]
            arm = (side_of > 0) & (lateral > 0)
            if arm.any():
                # Close the section along the cut, as the plane does: a straight wall at
                # the plane's x between the front and back ends of the torso contour.
                cut_x = _armscye_x(levels, side, height)
                rim = slab[keep & ~arm & (lateral > cut_x - 12.0)]
                if len(rim) >= 2:
                    wall_y = np.arange(rim[:, 1].min(), rim[:, 1].max(), 2.0)
                    cut_walls.append(np.stack([np.full(len(wall_y), sign * cut_x), wall_y,
                                               np.full(len(wall_y), height)], axis=1))
            keep &= ~arm
        else:
            keep &= lateral < levels.arm_cut_x(side, height)
    return np.vstack([slab[keep]] + cut_walls)


def _bin_by_angle(points_xy, centre, bins=SORT_BINS):
    """Step 1: order slab points by angle, one median radius per angular bin.

    Returns the ordered 2-D points of the filled bins, shape (k, 2).
    """
    offset = points_xy - centre
    angle = np.arctan2(offset[:, 1], offset[:, 0])
    radius = np.hypot(offset[:, 0], offset[:, 1])
    index = np.minimum(((angle + np.pi) / (2.0 * np.pi) * bins).astype(int), bins - 1)
    order = np.lexsort((radius, index))
    index, radius = index[order], radius[order]
    starts = np.searchsorted(index, np.arange(bins))
    counts = np.searchsorted(index, np.arange(bins), side="right") - starts
    filled = counts > 0
    low = starts[filled] + (counts[filled] - 1) // 2
    high = starts[filled] + counts[filled] // 2
    r = 0.5 * (radius[low] + radius[high])  # radii are sorted within each bin
    a = -np.pi + (np.flatnonzero(filled) + 0.5) * 2.0 * np.pi / bins
    return centre + np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def _widest_unseen_degrees(ordered_xy, centre):
    """Widest angle about ``centre`` between consecutive outline points, degrees."""
    if len(ordered_xy) < 8:
        return 360.0
    offset = ordered_xy - centre
    angles = np.sort(np.degrees(np.arctan2(offset[:, 1], offset[:, 0])))
    return float(np.diff(np.append(angles, angles[0] + 360.0)).max())


#: The outline's slope at each end of an unseen stretch is read over this many degrees of
#: the seen outline beside it (several bins, so the scan's noise does not tilt it).
BRIDGE_SLOPE_DEGREES = 12.0


def _bridge_radii(angle, radius, fill):
    """Radii at the unseen angles ``fill`` of an outline seen at sorted ``angle`` with
    ``radius`` (about a centre at the origin; periodic): across each unseen stretch a
    cubic in the angle that meets the seen outline's radius and slope at both ends, held
    between the straight chord joining the ends (what a tape spans) and the radius
    interpolated linearly (an arc about the centre). Radii linear in the angle alone
    bulge out across a flat or hollow stretch: across the hole a scanner left over a slim
    woman's buttocks, 80 mm wide and 100 mm from the centre, by 8 mm, which moved her hip
    level (the back's prominence) 18 mm."""
    two_pi = 2.0 * np.pi
    after = np.searchsorted(angle, fill) % len(angle)  # the first seen angle past each fill
    before = (after - 1) % len(angle)
    a0, a1 = angle[before], angle[after]
    a1 = np.where(a1 <= a0, a1 + two_pi, a1)
    t = np.mod(fill - a0, two_pi)
    span = a1 - a0
    r0, r1 = radius[before], radius[after]
    linear = r0 + (r1 - r0) * t / span
    p0 = np.stack([r0 * np.cos(a0), r0 * np.sin(a0)], axis=1)
    p1 = np.stack([r1 * np.cos(a1), r1 * np.sin(a1)], axis=1)
    ray = np.stack([np.cos(fill), np.sin(fill)], axis=1)
    edge = p1 - p0
    denom = ray[:, 0] * edge[:, 1] - ray[:, 1] * edge[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        chord = np.where(np.abs(denom) > 1e-12, (p0[:, 0] * edge[:, 1] - p0[:, 1] * edge[:, 0]) / denom, linear)
    window = np.radians(BRIDGE_SLOPE_DEGREES)

    def slope(end, side):
        # least-squares slope dr/d(angle) of the seen outline over the window beside ``end``
        offset = np.mod(side * (angle - angle[end]) + np.pi, two_pi) - np.pi  # >= 0 on the side
        near = (offset >= -1e-12) & (offset <= window)
        if near.sum() < 3:
            return np.nan
        x = side * offset[near]
        x = x - x.mean()
        return float(x @ (radius[near] - radius[near].mean()) / (x @ x))

    ends = {}
    for b, a in zip(before, after):
        if (b, a) not in ends:
            ends[(b, a)] = (slope(b, -1.0), slope(a, 1.0))
    d0 = np.array([ends[(b, a)][0] for b, a in zip(before, after)])
    d1 = np.array([ends[(b, a)][1] for b, a in zip(before, after)])
    chord_slope = (r1 - r0) / span
    d0, d1 = np.where(np.isfinite(d0), d0, chord_slope), np.where(np.isfinite(d1), d1, chord_slope)
    u = t / span  # cubic Hermite on [0, 1]
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    cubic = h00 * r0 + h10 * span * d0 + h01 * r1 + h11 * span * d1
    return np.clip(cubic, np.minimum(chord, linear), np.maximum(chord, linear))


def _mirror_image(points_xy, mirror):
    """The points' mirror images about x = 0 that land within ``mirror`` (|x| limits on
    the right and the left, see :func:`mirror_limits`), shape (k, 2); none without."""
    if mirror is None:
        return np.zeros((0, 2))
    image = points_xy * [-1.0, 1.0]
    return image[np.abs(image[:, 0]) < np.where(image[:, 0] > 0.0, mirror[0], mirror[1])]


def _bridge_unseen(ordered_xy, centre, bins=SORT_BINS, mirror=None):
    """Ordered outline points with every unseen stretch bridged: points at each empty
    bin's angle, their radius following the outline across the stretch
    (:func:`_bridge_radii`), so that the fitted spline cannot swing out across a hole.
    With ``mirror`` (|x| limits on the right and the left, for a section to be
    symmetrised about the sagittal plane x = 0), an empty bin whose mirror image was seen
    within the limit of its side takes the mirror's outline instead: a hole in one flank
    (the arm's shadow) is data missing on that side only, and a bridge across it would
    narrow both sides once the two are averaged (a heavy man's waist girth 8 mm short over
    30 mm of height)."""
    offset = ordered_xy - centre
    angle = np.arctan2(offset[:, 1], offset[:, 0])
    radius = np.hypot(offset[:, 0], offset[:, 1])
    step = 2.0 * np.pi / bins
    wanted = -np.pi + (np.arange(bins) + 0.5) * step

    def seen_at(angles, of):
        return np.abs(((angles[:, None] - of[None, :] + np.pi) % (2.0 * np.pi)) - np.pi).min(axis=1) < 0.75 * step

    seen = seen_at(wanted, angle)
    if seen.all():
        return ordered_xy
    fill = wanted[~seen]
    order = np.argsort(angle, kind="stable")
    r = _bridge_radii(angle[order], radius[order], fill)
    if mirror is not None:
        image = _mirror_image(ordered_xy, mirror) - centre
        image_angle = np.arctan2(image[:, 1], image[:, 0])
        order = np.argsort(image_angle)
        image_angle, image_radius = image_angle[order], np.hypot(image[order, 0], image[order, 1])
        mirrored = seen_at(fill, image_angle) if len(image_angle) else np.zeros(len(fill), dtype=bool)
        r[mirrored] = np.interp(fill[mirrored], image_angle, image_radius, period=2.0 * np.pi)
    merged_angle = np.concatenate([angle, fill])
    merged = np.vstack([ordered_xy, centre + np.stack([r * np.cos(fill), r * np.sin(fill)], axis=1)])
    return merged[np.argsort(merged_angle, kind="stable")]


def _fit_closed_curve(ordered_xy, smoothing_mm):
    """Step 2: periodic cubic smoothing B-spline through ordered points; dense samples (D, 2)."""
    closed = np.vstack([ordered_xy, ordered_xy[:1]])
    tck, _ = splprep(closed.T, s=len(ordered_xy) * smoothing_mm**2, per=1, quiet=2)
    u = np.linspace(0.0, 1.0, DENSE_SAMPLES, endpoint=False)
    return np.stack(splev(u, tck), axis=1)


def _bounding_centre(curve_xy):
    return 0.5 * (curve_xy.min(axis=0) + curve_xy.max(axis=0))


def _ray_radii(polygon_xy, centre, angles):
    """Distance from ``centre`` to a closed polygon along each ray (the farthest crossing)."""
    offset = polygon_xy - centre
    polar = np.unwrap(np.arctan2(offset[:, 1], offset[:, 0]))
    steps = np.diff(np.append(polar, polar[0] + np.copysign(2.0 * np.pi, polar[-1] - polar[0])))
    if (steps > 0).all() or (steps < 0).all():
        # Star-shaped about the centre (almost every torso section): each ray crosses once,
        # so the crossing is found by interpolating along the angle, O(D + M).
        if steps[0] < 0:
            offset, polar = offset[::-1], polar[::-1]
        start = polar[0]
        turn = np.mod(polar - start, 2.0 * np.pi)
        turn[0] = 0.0
        closed_turn = np.append(turn, 2.0 * np.pi)
        closed = np.vstack([offset, offset[:1]])
        wanted = np.mod(angles - start, 2.0 * np.pi)
        index = np.clip(np.searchsorted(closed_turn, wanted, side="right") - 1, 0, len(offset) - 1)
        p, q = closed[index], closed[index + 1]
        direction = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        edge = q - p
        denom = direction[:, 0] * edge[:, 1] - direction[:, 1] * edge[:, 0]
        good = np.abs(denom) > 1e-12
        if good.all():
            return (p[:, 0] * edge[:, 1] - p[:, 1] * edge[:, 0]) / denom
    return _ray_radii_general(polygon_xy, centre, angles)


def _ray_radii_general(polygon_xy, centre, angles):
    """Ray-polygon crossings for any closed polygon: every ray against every segment."""
    a = polygon_xy - centre
    b = np.roll(a, -1, axis=0)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (M, 2)
    # Solve centre + t*d = a + s*(b - a) for every ray/segment pair.
    edge = b - a  # (S, 2)
    denom = directions[:, None, 0] * edge[None, :, 1] - directions[:, None, 1] * edge[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a[None, :, 0] * edge[None, :, 1] - a[None, :, 1] * edge[None, :, 0]) / denom
        s = (a[None, :, 0] * directions[:, None, 1] - a[None, :, 1] * directions[:, None, 0]) / denom
    hit = (np.abs(denom) > 1e-12) & (s >= 0.0) & (s <= 1.0) & (t > 0.0)
    radii = np.where(hit, t, -np.inf).max(axis=1)
    if not np.isfinite(radii).all():
        raise GeometryError("sections", "a section curve does not surround its centre")
    return radii


def _resample(curve_xy, centre, m):
    angles = _angles(m)
    radii = _ray_radii(curve_xy, centre, angles)
    return radii, angles


def _polar(centre, radii, angles):
    return centre + np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)


def process_section(points_xy, m=128, symmetrise=True, convex_hull=True, smoothing_mm=0.5, mirror_within=None):
    """Steps 1-6 for one slab.

    Parameters
    ----------
    points_xy : ndarray, shape (k, 2)
        Torso points of the slab projected on the horizontal plane, body frame, mm.
    m : int
        Samples per section (even, so that the back and front centre are samples).
    symmetrise, convex_hull : bool
        Apply step 4 and step 6.
    smoothing_mm : float
        Expected radial scatter of the scan; the B-spline may deviate by about this much.
    mirror_within : (float, float), optional
        With ``symmetrise``: a stretch of the outline the slab does not see is filled from
        the other side's mirror image where that lies within these |x| on the right (+x)
        and the left (see :func:`mirror_limits`); elsewhere, and by default, it is
        bridged straight.

    Returns
    -------
    samples : ndarray, shape (m, 2)
        The section at uniform angles about its centre, sample 0 at the back centre.
    centre : ndarray, shape (2,)
        Centre O of the final section's bounding rectangle.
    curve : ndarray, shape (D, 2)
        Dense fitted curve before the hull (for girths and plots).
    """
    if m % 2 or m < 8:
        raise GeometryError("sections", f"samples per section must be even and at least 8, not {m}")
    rough_centre = _bounding_centre(points_xy)
    ordered = _bin_by_angle(points_xy, rough_centre) if len(points_xy) else np.zeros((0, 2))
    mirror = mirror_within if symmetrise else None
    unseen = _widest_unseen_degrees(np.vstack([ordered, _mirror_image(ordered, mirror)]), rough_centre)
    if unseen > MAX_UNSEEN_DEGREES:
        raise GeometryError("sections", f"too few points to close a section ({unseen:.0f} degrees of its outline "
                                        f"unseen, at most {MAX_UNSEEN_DEGREES:.0f})")
    curve = _fit_closed_curve(_bridge_unseen(ordered, rough_centre, mirror=mirror), smoothing_mm)
    centre = _bounding_centre(curve)
    if symmetrise:
        centre = np.array([0.0, centre[1]])  # rays from the sagittal plane pair up k and M-k
        radii, angles = _resample(curve, centre, m)
        mirrored = np.roll(radii[::-1], 1)  # index k -> M - k
        radii = 0.5 * (radii + mirrored)
        samples = _polar(centre, radii, angles)
        samples[:, 0] = 0.5 * (samples[:, 0] - np.roll(samples[::-1, 0], 1))  # exact mirror pairs
        samples[0, 0] = samples[m // 2, 0] = 0.0
        curve = _fit_closed_curve(samples, 0.0)
        centre = np.array([0.0, _bounding_centre(curve)[1]])
    radii, angles = _resample(curve, centre, m)
    if convex_hull:
        hull = ConvexHull(curve)
        radii, angles = _resample(curve[hull.vertices], centre, m)
    samples = _polar(centre, radii, angles)
    if symmetrise:
        samples[:, 0] = 0.5 * (samples[:, 0] - np.roll(samples[::-1, 0], 1))
        samples[0, 0] = samples[m // 2, 0] = 0.0
    return samples, centre, curve


def hull_perimeter(curve_xy):
    """Tape-measure girth: perimeter of the convex hull of a closed curve, mm."""
    hull = curve_xy[ConvexHull(curve_xy).vertices]
    return float(np.linalg.norm(hull - np.roll(hull, -1, axis=0), axis=1).sum())


@dataclass
class SectionStack:
    """Horizontal torso sections, the input of the torso surface.

    Attributes
    ----------
    heights : ndarray, shape (N,)
        Section levels in the body frame, mm, increasing.
    points : ndarray, shape (N, M, 3)
        Section samples, body frame, mm; sample 0 of each section at the back centre,
        counter-clockwise seen from above (so sample M/2 is the front centre and samples
        1..M/2-1 are on the subject's right, +X).
    centres : ndarray, shape (N, 3)
        Centre O of each section's bounding rectangle.
    frame : BodyFrame
        Body frame of the scan (back to the file's coordinates).
    levels : BodyLevels
        Crotch, armpits, shoulder and side neck points used to cut the torso.
    symmetrised, convex_hull : bool
    spacing : float
        Requested spacing, mm.
    source : str
        The scan file.
    """

    heights: np.ndarray
    points: np.ndarray
    centres: np.ndarray
    frame: BodyFrame
    levels: BodyLevels
    symmetrised: bool = True
    convex_hull: bool = True
    spacing: float = 10.0
    source: str = ""
    girths: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def n_sections(self):
        return int(self.points.shape[0])

    @property
    def samples_per_section(self):
        return int(self.points.shape[1])

    @property
    def symmetry_plane(self):
        """The sagittal plane (point, unit normal) in the body frame: x = 0."""
        return np.zeros(3), np.array([1.0, 0.0, 0.0])

    def perimeters(self):
        """Perimeter of each section polygon, shape (N,), mm."""
        closed = np.concatenate([self.points, self.points[:, :1]], axis=1)
        return np.linalg.norm(np.diff(closed, axis=1), axis=2).sum(axis=1)

    def to_dict(self):
        return {
            "format": "MTMWorkbench.SectionStack",
            "version": FORMAT_VERSION,
            "source": self.source,
            "spacing_mm": self.spacing,
            "symmetrised": self.symmetrised,
            "convex_hull": self.convex_hull,
            "heights_mm": self.heights.tolist(),
            "centres_mm": self.centres.tolist(),
            "points_mm": self.points.tolist(),
            "symmetry_plane": {"point": [0.0, 0.0, 0.0], "normal": [1.0, 0.0, 0.0], "frame": "body"},
            "symmetry_plane_file": dict(
                zip(("point", "normal"), (v.tolist() for v in self.frame.sagittal_plane_in_file()))
            ),
            "frame": self.frame.to_dict(),
            "levels": self.levels.to_dict(),
        }

    @classmethod
    def from_dict(cls, data, source="section stack"):
        if data.get("format") != "MTMWorkbench.SectionStack":
            raise MTMError(source, "not an MTM Workbench section stack file")
        points = np.asarray(data["points_mm"], dtype=float)
        if points.ndim != 3 or points.shape[2] != 3 or not np.isfinite(points).all():
            raise MTMError(source, "section points must be a finite N x M x 3 array")
        return cls(
            heights=np.asarray(data["heights_mm"], dtype=float),
            points=points,
            centres=np.asarray(data["centres_mm"], dtype=float),
            frame=BodyFrame.from_dict(data["frame"]),
            levels=BodyLevels.from_dict(data["levels"]),
            symmetrised=bool(data["symmetrised"]),
            convex_hull=bool(data["convex_hull"]),
            spacing=float(data["spacing_mm"]),
            source=data.get("source", ""),
        )

    def save(self, path):
        with atomic_write(path, "w") as handle:
            json.dump(self.to_dict(), handle)

    @classmethod
    def load(cls, path):
        try:
            with open(path) as handle:
                data = json.load(handle)
        except (OSError, ValueError) as exc:
            raise MTMError(path, f"cannot read section stack: {exc}") from None
        try:
            return cls.from_dict(data, source=str(path))
        except (KeyError, TypeError, ValueError) as exc:
            raise MTMError(path, f"broken section stack: {exc}") from None


def section_heights(bottom, top, spacing, keys=()):
    """Levels from ``bottom`` to ``top`` inclusive, as close to ``spacing`` apart as fits.

    ``keys`` are levels that must be sections themselves (the armpits and the shoulder
    points, where the section shape changes fastest): the surface then does not depend
    on where the regular levels happen to fall, so feature lines stay put when the
    spacing changes. Of two keys closer than half the spacing the one named first stays
    (whatever the spacing, so the same key is a section at every spacing).
    """
    if not spacing > 0:
        raise GeometryError("sections", f"section spacing must be positive, not {spacing}")
    if top <= bottom:
        raise GeometryError("sections", f"no torso between {bottom:.0f} and {top:.0f} mm")
    kept = []
    for key in keys:
        if bottom + spacing / 2 < key < top - spacing / 2 and all(abs(key - k) >= spacing / 2 for k in kept):
            kept.append(key)
    merged = [bottom] + sorted(kept) + [top]
    heights = [np.array([merged[0]])]
    for low, high in zip(merged[:-1], merged[1:]):
        count = max(1, int(round((high - low) / spacing)))
        heights.append(np.linspace(low, high, count + 1)[1:])
    return np.concatenate(heights)


def _taper_above(points, centres, level):
    """Above the shoulder points the torso only narrows towards the neck: a section
    reaching out past the one below it, in any direction, stands on a hole of the scan
    below it (the surface would fold over). Each is held within the one below: a sample
    outside it moves in along its ray from its own centre (so samples keep their angles)
    to where the ray leaves the section below, in place."""
    above = np.flatnonzero(points[:, 0, 2] > level)
    for i in above[above > 0]:
        origin = centres[i, :2]
        offset = points[i, :, :2] - origin
        radius = np.linalg.norm(offset, axis=1)
        exit_radius = _ray_exits(origin, offset / np.maximum(radius, 1e-9)[:, None], points[i - 1, :, :2])
        scale = np.minimum(1.0, exit_radius / np.maximum(radius, 1e-9))
        points[i, :, :2] = origin + offset * scale[:, None]


def _ray_exits(origin, directions, polygon):
    """Distance along each unit ray from ``origin`` to the first crossing of the closed
    ``polygon`` (k, 2), shape (n,); infinite where a ray never crosses it."""
    start = polygon - origin
    edge = np.roll(polygon, -1, axis=0) - polygon
    denominator = directions[:, None, 0] * edge[None, :, 1] - directions[:, None, 1] * edge[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (start[None, :, 0] * edge[None, :, 1] - start[None, :, 1] * edge[None, :, 0]) / denominator
        u = (start[None, :, 0] * directions[:, None, 1] - start[None, :, 1] * directions[:, None, 0]) / denominator
    crossing = (np.abs(denominator) > 1e-12) & (u >= 0.0) & (u <= 1.0) & (t > 0.0)
    return np.where(crossing, t, np.inf).min(axis=1)


def build_sections(slicer, levels, frame, bottom, top, spacing=SECTION_SPACING_MM, samples=SECTION_SAMPLES,
                   symmetrise=True, convex_hull=True, source="", keys=()):
    """Section stack of the torso between two levels.

    Parameters
    ----------
    slicer : BodySlicer
        Cleaned body-frame scan points.
    levels : BodyLevels
    frame : BodyFrame
    bottom, top : float
        Lowest and highest section level, mm.
    spacing : float
        Distance between sections, mm.
    samples : int
        Samples per section (M), even.
    keys : sequence of float
        Extra levels that must be sections (e.g. the waist and bust levels); the armpits
        and shoulder points always are, and win over an extra level closer than half the
        spacing.

    Returns
    -------
    SectionStack
    """
    keys = [p[2] for p in levels.armpit.values()] + [p[2] for p in levels.shoulder.values()] + list(keys)
    heights = section_heights(bottom, top, spacing, keys)
    points = np.empty((len(heights), samples, 3))
    centres = np.empty((len(heights), 3))
    for i, h in enumerate(heights):
        slab = torso_slab(slicer, levels, h)
        try:
            xy, centre, _ = process_section(slab[:, :2], samples, symmetrise, convex_hull,
                                            mirror_within=mirror_limits(slicer, levels, h))
        except GeometryError as exc:
            raise GeometryError(source or "sections", f"section at {h:.0f} mm: {exc.problem}") from None
        points[i, :, :2] = xy
        points[i, :, 2] = h
        centres[i] = (centre[0], centre[1], h)
    _taper_above(points, centres, max(p[2] for p in levels.shoulder.values()))
    return SectionStack(
        heights=heights,
        points=points,
        centres=centres,
        frame=frame,
        levels=levels,
        symmetrised=symmetrise,
        convex_hull=convex_hull,
        spacing=float(spacing),
        source=source,
    )


def torso_sections(body, spacing=SECTION_SPACING_MM, samples=SECTION_SAMPLES, symmetrise=True, convex_hull=True,
                   bottom=None, top=None):
    """Section stack of a prepared body, from the hip level to the neck base.

    Parameters
    ----------
    body : MTMWorkbench.core.body.ScanPoints
    spacing : float
        Distance between sections, mm (default 10).
    samples : int
        Samples per section, even (default 128).
    symmetrise, convex_hull : bool
        The method's steps 4 and 6.
    bottom, top : float, optional
        Lowest and highest level, mm; default the hip level and the neck column just above
        the side neck points.

    Returns
    -------
    SectionStack
    """
    from MTMWorkbench.core.measurements import measure

    measured = measure(body)
    if bottom is None:
        bottom = measured.hip_height
    if top is None:
        top = body.levels.neck_top_z
    return build_sections(
        body.slicer, body.levels, body.frame, bottom, top, spacing=spacing, samples=samples,
        symmetrise=symmetrise, convex_hull=convex_hull, source=body.source,
        keys=(measured.waist_height, measured.bust_height),
    )
