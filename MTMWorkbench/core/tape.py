"""Tape measures of a body: what a pattern maker's tape reads off the scanned torso.

Three kinds, each measured on the same tape-measure body the patterns are flattened from:

* girths and arcs: on the convex hull of the torso section at a level (a tape pulled
  round the body bridges every hollow), the arcs between the side seam's points;
* tapes down the body: in a vertical plane, over the section stack from a landmark down
  to a level (the tape lies on the body, bridging between sections 10 mm apart);
* heights and straight distances between landmarks.

:func:`tape_measures` returns every measure by name; :data:`DEFINITIONS` says how each is
taken. ``docs/measurements.md`` maps them to FreeSewing's and Seamly2D/Valentina's names.
"""

import numpy as np
from scipy.spatial import ConvexHull

from MTMWorkbench.core.measurements import SectionProbe

#: The high bust is taken this far below the armpit: just under the arms, as a tape can be held.
BELOW_ARMPIT_MM = 25.0
#: An underbust crease is a hollow of at least this depth under the chord from the bust point
#: down to the waist, on the body's front through the bust point.
UNDERBUST_CREASE_MM = 5.0
#: Without a crease (most men, a bust resting on the waist) the underbust is taken this
#: fraction of the way from the bust level down to the waist.
UNDERBUST_FALLBACK_FRACTION = 0.3
#: The high hip lies this fraction of the way from the waist down to the hip (seat) level:
#: a scan has no hip bone to find.
HIGH_HIP_FRACTION = 0.5
#: Step of the front profile searched for the underbust crease, mm.
PROFILE_STEP_MM = 2.0

DEFINITIONS = {
    "stature": "top of the head above the floor",
    "bust_girth": "horizontal girth at the bust level (the fullest girth below the armpits)",
    "high_bust_girth": f"horizontal girth {BELOW_ARMPIT_MM:.0f} mm below the armpit (just under the arms)",
    "underbust_girth": "horizontal girth at the underbust level",
    "waist_girth": "horizontal girth at the natural waist (the least girth between bust and hip)",
    "high_hip_girth": "horizontal girth at the high hip level",
    "hip_girth": "horizontal girth at the hip (seat) level: the buttocks' greatest prominence",
    "neck_girth": "horizontal girth of the neck at the side neck points' height",
    "bust_front_arc": "bust girth's front part, between the side seam's points at that level",
    "high_bust_front_arc": "high bust girth's front part, side seam to side seam",
    "underbust_front_arc": "underbust girth's front part, side seam to side seam",
    "waist_front_arc": "waist girth's front part, side seam to side seam",
    "waist_back_arc": "waist girth's back part, side seam to side seam",
    "hip_back_arc": "hip girth's back part, side seam to side seam",
    "bust_span": "straight horizontal distance between the two bust points",
    "hps_to_bust": "from the side neck point (HPS) down the front, in the vertical plane through the "
                   "bust point, to the bust point's level",
    "hps_to_waist_front": "the same tape on down over the bust to the waist level",
    "hps_to_waist_back": "from the side neck point straight down the back (plane parallel to the "
                         "sagittal plane) to the waist level",
    "bust_point_to_underbust": "from the bust point down, in the same plane as hps_to_bust, to the "
                               "underbust level",
    "shoulder_to_shoulder": "straight distance between the two shoulder points (biacromial)",
    "shoulder_length": "straight distance from the side neck point to the shoulder point",
    "shoulder_slope_deg": "angle of the side neck point to shoulder point line below the horizontal, "
                          "seen from the front, degrees",
    "waist_to_armpit": "armpit height above the waist level",
    "waist_to_underbust": "underbust level above the waist level",
    "waist_to_high_hip": "waist level above the high hip level",
    "waist_to_hip": "waist level above the hip (seat) level",
    "armpit_height": "armpit above the floor",
    "bust_height": "bust level above the floor",
    "bust_point_height": "bust point above the floor",
    "underbust_height": "underbust level above the floor",
    "waist_height": "waist level above the floor",
    "high_hip_height": "high hip level above the floor",
    "hip_height": "hip (seat) level above the floor",
    "neck_side_height": "side neck point above the floor",
    "neck_front_height": "front neck point above the floor",
    "neck_back_height": "back neck point (cervicale) above the floor",
    "shoulder_tip_height": "shoulder point above the floor",
}


def convex_outline(curve_xy):
    """The convex hull of a closed section curve, counter-clockwise, shape (k, 2)."""
    curve_xy = np.asarray(curve_xy, dtype=float)
    return curve_xy[ConvexHull(curve_xy).vertices]


def arc_beyond(outline_xy, y_cut, front=True):
    """Length of a closed outline's part in front of (``front``) or behind the line y = y_cut.

    Parameters
    ----------
    outline_xy : ndarray, shape (k, 2)
        Closed polygon, mm (the last vertex joins the first).
    y_cut : float
        The side seam's y at this level, mm.

    Returns
    -------
    float
        mm; 0 when the outline lies wholly on the other side.
    """
    p = np.asarray(outline_xy, dtype=float)
    q = np.roll(p, -1, axis=0)
    sign = 1.0 if front else -1.0
    a, b = sign * (p[:, 1] - y_cut), sign * (q[:, 1] - y_cut)  # > 0 on the side measured
    with np.errstate(divide="ignore", invalid="ignore"):
        kept = np.select([(a >= 0) & (b >= 0), (a >= 0) & (b < 0), (a < 0) & (b >= 0)],
                         [1.0, a / (a - b), b / (b - a)], 0.0)
    return float((np.linalg.norm(q - p, axis=1) * kept).sum())


def plane_crossing(outline_xy, origin_xy, direction_xy):
    """Farthest crossing, along ``direction_xy``, of a closed outline with the vertical
    plane through ``origin_xy`` along ``direction_xy``.

    Returns
    -------
    ndarray (2,) or None
        The crossing farthest in the direction (the front of the body for a direction
        pointing forward), or None when the plane misses the outline.
    """
    p = np.asarray(outline_xy, dtype=float)
    q = np.roll(p, -1, axis=0)
    d = np.asarray(direction_xy, dtype=float)
    d = d / np.linalg.norm(d)
    n = np.array([-d[1], d[0]])
    sp, sq = (p - origin_xy) @ n, (q - origin_xy) @ n
    cross = (sp * sq <= 0) & (sp != sq)
    if not cross.any():
        return None
    t = sp[cross] / (sp[cross] - sq[cross])
    points = p[cross] + t[:, None] * (q[cross] - p[cross])
    return points[int(np.argmax((points - origin_xy) @ d))]


def vertical_tape(heights, outlines, start, direction_xy, levels):
    """Tape lengths from ``start`` down the body in a vertical plane to each of ``levels``.

    Parameters
    ----------
    heights : ndarray, shape (N,)
        Section levels, mm, increasing.
    outlines : sequence of ndarray (k_i, 2)
        Closed section outlines at those levels, mm.
    start : ndarray, shape (3,)
        Where the tape is held (a landmark), mm.
    direction_xy : ndarray, shape (2,)
        The plane's horizontal direction; the tape runs on the side it points to.
    levels : sequence of float
        Heights to read the tape at, below ``start``, mm.

    Returns
    -------
    list of float
        mm, one per level; nan for a level outside the sections.
    """
    start = np.asarray(start, dtype=float)
    path = [start]
    for z, outline in sorted(zip(heights, outlines), key=lambda item: -item[0]):
        if z >= start[2]:
            continue
        crossing = plane_crossing(outline, start[:2], direction_xy)
        if crossing is not None:
            path.append(np.array([crossing[0], crossing[1], z]))
    path = np.array(path)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    z = path[:, 2]
    # z falls along the path: interpolate the length at each level on the reversed arrays
    return [float(np.interp(level, z[::-1], along[::-1])) if z[-1] <= level <= z[0] else float("nan")
            for level in levels]


def underbust_level(front_profile_z, front_profile_y, min_depth=UNDERBUST_CREASE_MM):
    """Level of the underbust crease on a front profile running from the bust point down to
    the waist, or None.

    The crease is the deepest point of the profile under the chord from its first point
    (the bust point) to its last (the waist); a profile with no hollow of ``min_depth`` mm
    has none.
    """
    z = np.asarray(front_profile_z, dtype=float)
    y = np.asarray(front_profile_y, dtype=float)
    if len(z) < 3:
        return None
    chord = y[0] + (y[-1] - y[0]) * (z - z[0]) / (z[-1] - z[0])
    depth = chord - y
    i = int(np.argmax(depth[1:-1])) + 1
    return float(z[i]) if depth[i] >= min_depth else None


def tape_measures(body, measurements, stack, landmarks):
    """Every tape measure of :data:`DEFINITIONS`, by name.

    Parameters
    ----------
    body : ScanPoints
        The prepared body (its torso sections give the girths).
    measurements : Measurements
        Its levels and girths (:func:`MTMWorkbench.core.measurements.measure`).
    stack : SectionStack
        The section stack the torso surface goes through (the tapes down the body).
    landmarks : dict name -> ndarray (3,)
        Body frame, mm, right side (+X): SNP, SP, FNP, BNP, SXP, SWP, BP at least.

    Returns
    -------
    measures : dict name -> float
        mm (``shoulder_slope_deg`` in degrees).
    notes : list of str
        What was assumed (e.g. no underbust crease found).
    """
    probe = SectionProbe(body)
    m = measurements
    snp, sp, bp, sxp, swp = (np.asarray(landmarks[k], dtype=float) for k in ("SNP", "SP", "BP", "SXP", "SWP"))
    notes = []

    def outline(z):
        curve = probe.curve(z)
        if curve is None:
            from MTMWorkbench.errors import GeometryError

            raise GeometryError("measurements", f"no torso section at {z:.0f} mm")
        return convex_outline(curve)

    def side_y(z):
        # the side seam runs from the armpit to the side waist; beyond its ends it holds still
        return float(np.interp(z, [swp[2], sxp[2]], [swp[1], sxp[1]]))

    def girth(z):
        hull = outline(z)
        return float(np.linalg.norm(hull - np.roll(hull, -1, axis=0), axis=1).sum())

    def arc(z, front):
        return arc_beyond(outline(z), side_y(z), front=front)

    waist, bust, hip = m.waist_height, m.bust_height, m.hip_height
    high_bust = m.armpit_height - BELOW_ARMPIT_MM
    high_hip = waist - HIGH_HIP_FRACTION * (waist - hip)

    profile_z = np.arange(bp[2], waist, -PROFILE_STEP_MM)
    profile_y = []
    for z in profile_z:
        crossing = plane_crossing(outline(z), np.array([bp[0], 0.0]), np.array([0.0, 1.0]))
        profile_y.append(np.nan if crossing is None else crossing[1])
    seen = np.isfinite(profile_y)
    underbust = underbust_level(profile_z[seen], np.asarray(profile_y)[seen])
    if underbust is None:
        underbust = bust - UNDERBUST_FALLBACK_FRACTION * (bust - waist)
        notes.append(f"no underbust crease (a hollow of {UNDERBUST_CREASE_MM:.0f} mm under the bust): "
                     f"the underbust is taken {UNDERBUST_FALLBACK_FRACTION:.0%} of the way from the bust "
                     "down to the waist")

    over_bust = bp[:2] - snp[:2]
    if over_bust[1] <= 0:
        over_bust = np.array([0.0, 1.0])  # a bust point behind the neck: straight down the front
    heights, outlines = stack.heights, [s[:, :2] for s in stack.points]
    hps_to_bust, hps_to_waist_front = vertical_tape(heights, outlines, snp, over_bust, [bp[2], waist])
    hps_to_underbust, = vertical_tape(heights, outlines, snp, over_bust, [underbust])
    hps_to_waist_back, = vertical_tape(heights, outlines, snp, np.array([0.0, -1.0]), [waist])
    sp_left = np.array([-sp[0], sp[1], sp[2]])
    drop = snp[2] - sp[2]

    measures = {
        "stature": m.stature,
        "bust_girth": m.bust_girth,
        "high_bust_girth": girth(high_bust),
        "underbust_girth": girth(underbust),
        "waist_girth": m.waist_girth,
        "high_hip_girth": girth(high_hip),
        "hip_girth": m.hip_girth,
        "neck_girth": m.neck_girth,
        "bust_front_arc": arc(bust, True),
        "high_bust_front_arc": arc(high_bust, True),
        "underbust_front_arc": arc(underbust, True),
        "waist_front_arc": arc(waist, True),
        "waist_back_arc": arc(waist, False),
        "hip_back_arc": arc(hip, False),
        "bust_span": 2.0 * abs(bp[0]),
        "hps_to_bust": hps_to_bust,
        "hps_to_waist_front": hps_to_waist_front,
        "hps_to_waist_back": hps_to_waist_back,
        "bust_point_to_underbust": hps_to_underbust - hps_to_bust,
        "shoulder_to_shoulder": float(np.linalg.norm(sp - sp_left)),
        "shoulder_length": float(np.linalg.norm(sp - snp)),
        "shoulder_slope_deg": float(np.degrees(np.arctan2(drop, abs(sp[0] - snp[0])))),
        "waist_to_armpit": m.armpit_height - waist,
        "waist_to_underbust": underbust - waist,
        "waist_to_high_hip": waist - high_hip,
        "waist_to_hip": waist - hip,
        "armpit_height": m.armpit_height,
        "bust_height": bust,
        "bust_point_height": float(bp[2]),
        "underbust_height": underbust,
        "waist_height": waist,
        "high_hip_height": high_hip,
        "hip_height": hip,
        "neck_side_height": float(snp[2]),
        "neck_front_height": float(landmarks["FNP"][2]),
        "neck_back_height": float(landmarks["BNP"][2]),
        "shoulder_tip_height": float(sp[2]),
    }
    return {k: round(float(v), 1) for k, v in measures.items()}, notes
