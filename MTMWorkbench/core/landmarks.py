"""Landmarks: names, the rules that find them, and the JSON file a user edits.

All landmarks are on the subject's right half (+X) unless their name ends in ``_L``;
the centre ones (FNP, BNP, FWP, BWP) lie in the sagittal plane. Coordinates are body-frame
mm inside the program; landmark files hold mm in the scan's own axes (unit converted
only), the same numbers ``measure --json`` prints, so a user can read them off their scan.

This module finds the *approximate* points from the scan and the sections (pure numpy);
:mod:`MTMWorkbench.cad.feature_lines` places them exactly on the torso surface and builds
the construction points (P1, P2, P3) from the feature lines. Rules, in short (details in
``docs/landmarks.md``):

* SNP, SP: corners of the coronal silhouette (see :mod:`MTMWorkbench.core.torso`);
* SXP: the armpit (where the arm loop joins the torso), front to back under the middle of
  the arm's inner quarter (the side of the arm that meets the torso);
* FNP: centre front at the level of the sternoclavicular joints, taken 20 mm below the
  shoulder points (the clavicles rise gently towards the acromion);
* BNP: centre back at the side neck points' level (the neck base runs level from SNP
  round the back to the cervicale), but no higher than the cervicale height expected for
  the stature: soft tissue over the neck base hides the vertebra and lifts the surface's
  neck corner above it;
* FWP, BWP, SWP: the waistline (the natural waist level of the measurements) at the
  centre front, centre back and its most lateral point;
* BP: the most anterior point of the right bust at the level where its front peaks most
  over the bust's search window (before the hull): a bust's fullest girth often holds
  within a few millimetres from the apex up to the armpit, its prominence does not;
* SBP (shoulder blade point): the most posterior point of the right back between the
  armpit and the shoulder level, before the hull; the back princess line passes over it;
* FAP, BAP (armpit fold points): where the armhole plane (through SP and SXP, containing
  the anterior direction, 5 mm inside the arm cut) crosses 35 % of the height from SXP to
  SP on the front and on the back; the front and back armholes run SP-FAP-SXP and
  SP-BAP-SXP, each in the plane of its three points, so the armhole closes at SXP even on
  a body whose bust reaches out beyond the arm cut.
"""

import json

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.core.measurements import SectionProbe
from MTMWorkbench.errors import GeometryError, MTMError, give_hint

#: Every landmark the product knows, with a one-line meaning.
LANDMARKS = {
    "SNP": "side neck point",
    "SP": "shoulder point (acromion)",
    "FNP": "front neck point (suprasternal notch), centre front",
    "BNP": "back neck point (cervicale), centre back",
    "SXP": "armpit point, lowest point of the armhole",
    "SWP": "side waist point",
    "FWP": "front waist point, centre front",
    "BWP": "back waist point, centre back",
    "BP": "bust point",
    "SBP": "shoulder blade point",
    "FAP": "front armpit fold point, on the front armhole",
    "BAP": "back armpit fold point, on the back armhole",
    "FAH": "front armhole point on the arm's root, 70 % of the height from SXP up to SP",
    "BAH": "back armhole point on the arm's root, 70 % of the height from SXP up to SP",
    "P1": "princess line point on the shoulder line",
    "P2": "front princess line point on the waistline",
    "P3": "back princess line point on the waistline",
    "C2": "front side-panel point on the armhole, halfway between FAP and SXP",
    "B2": "back side-panel point on the armhole, halfway between BAP and SXP",
    "D2": "front side-panel point on the waistline, halfway between P2 and SWP",
    "D4": "back side-panel point on the waistline, halfway between P3 and SWP",
    "CROTCH": "crotch point (only its height is used: the crotch level)",
}

#: Depth of the bust's front taken as its apex region, mm.
BUST_FRONT_MM = 0.5

#: BP's level is where the right bust's front stands out most within the bust's search
#: window (the front profile's peak of greatest prominence, at least this, mm: a bust
#: stands out 7-20 mm on the women tried, a heavy man's chest 3-9 mm, and there the true
#: surfaces put the chest's apex 4-6 mm from that peak; sampling noise stays under 1.5 mm)
BUST_APEX_PROMINENCE_MM = 3.0
#: with the girth there within this fraction of the fullest; else the bust level.
BUST_APEX_GIRTH_FRACTION = 0.03

#: How far below the shoulder points the sternoclavicular joints (FNP) sit, mm.
FNP_BELOW_SP_MM = 20.0

#: Cervicale height expected for a stature: ``CERVICALE_PER_STATURE * stature +
#: CERVICALE_OFFSET_MM``, the least-squares line through the 27 reference bodies'
#: cervicale heights (residual 5 mm rms, 10 mm at most; about 0.85 of stature, as in
#: anthropometric surveys).
CERVICALE_PER_STATURE = 0.941
CERVICALE_OFFSET_MM = -152.0

#: How far above that expected height the side-neck level may still place BNP, mm.
CERVICALE_MARGIN_MM = 5.0

#: The arm's inner part, as a fraction of its thickness across, whose middle front to
#: back is the armpit's: the side of the arm that meets the torso.
ARM_INNER_FRACTION = 0.25

#: Arm sections read below the armpit for SXP's front-to-back place.
ARM_PROBES = 5

FILE_FORMAT = "MTMWorkbench.Landmarks"

#: Landmarks that only give a level of body preparation and are not placed on the surface.
LEVEL_ONLY = ("CROTCH",)

#: What a landmark file with missing landmarks tells its user to do.
HOW_MISSING = ("add the missing landmarks as [x, y, z] in mm, scan axes, and pass this file back "
               "with --landmarks")

#: Keys of a landmark file that are not landmarks.
FILE_KEYS = ("format", "units", "frame", "scan", "missing", "how")


def mirror(point):
    """The subject's left-side twin of a right-side point."""
    return np.asarray(point, dtype=float) * np.array([-1.0, 1.0, 1.0])


def _section_curve(body, height):
    from MTMWorkbench.core.sections import mirror_limits, process_section, torso_slab

    slab = torso_slab(body.slicer, body.levels, height)
    _, _, curve = process_section(slab[:, :2], m=128, convex_hull=False,
                                  mirror_within=mirror_limits(body.slicer, body.levels, height))
    return curve


def _bust_apex_level(body, measurements):
    """The level where the right bust stands out most, mm: of the peaks of its front (the
    torso section's most anterior y right of the middle) over the bust's search window,
    the most prominent (:data:`BUST_APEX_PROMINENCE_MM` or more) whose girth is within
    :data:`BUST_APEX_GIRTH_FRACTION` of the fullest; else the bust level.

    The fullest girth is often flat to a few mm from the bust's apex up to the armpit (a
    broad chest under the arms), so the apex can lie 50 mm below it; the front's peak is
    sharp."""
    from scipy.signal import find_peaks

    levels = body.levels
    armpit = levels.armpit_z
    low, high = armpit - 0.3 * (armpit - levels.crotch_z), armpit - 3.0
    heights = np.linspace(low, high, max(3, int(round((high - low) / 2.0)) + 1))
    probe = SectionProbe(body)
    front = np.full(len(heights), np.nan)
    for i, h in enumerate(heights):
        curve = probe.curve(h)
        right = curve[curve[:, 0] > 10.0] if curve is not None else np.empty((0, 2))
        if len(right):
            front[i] = right[:, 1].max()
    seen = np.isfinite(front)
    if seen.sum() < 3:
        return measurements.bust_height
    front = np.interp(heights, heights[seen], front[seen])  # a missing section: its neighbours'
    peaks, props = find_peaks(front, prominence=BUST_APEX_PROMINENCE_MM)
    full = (1.0 - BUST_APEX_GIRTH_FRACTION) * measurements.bust_girth
    # the most prominent first; equal prominences to the higher level (ties never hang on order)
    for k in sorted(range(len(peaks)), key=lambda k: (-round(float(props["prominences"][k]), 6), -peaks[k])):
        if probe.girth(heights[peaks[k]]) >= full:
            return float(heights[peaks[k]])
    return measurements.bust_height


def _bust_point(body, measurements):
    return bust_point_at(body, _bust_apex_level(body, measurements))


def bust_point_at(body, level):
    """The right bust's most anterior point in the torso section at ``level``, mm.

    The front of a fitted bust section is often flat to within a millimetre over
    centimetres, so its single most anterior sample wanders along it: the point is the
    middle of what lies within :data:`BUST_FRONT_MM` of the front. BP is this point at
    the bust's most prominent level (:func:`find_landmarks`).

    Returns
    -------
    ndarray, shape (3,)
    """
    bust = _section_curve(body, level)
    right = bust[bust[:, 0] > 10.0]
    if len(right) == 0:
        raise GeometryError("landmark BP", f"no torso section at the bust level {level:.0f} mm "
                                           + give_hint("BP"))
    front = right[right[:, 1] >= right[:, 1].max() - BUST_FRONT_MM]
    return np.array([0.5 * (front[:, 0].min() + front[:, 0].max()), right[:, 1].max(), level])


def back_neck_level(levels):
    """BNP's height: the side neck level, capped by the stature's expected cervicale, mm."""
    expected = CERVICALE_PER_STATURE * levels.stature + CERVICALE_OFFSET_MM
    return float(min(levels.side_neck["right"][2], expected + CERVICALE_MARGIN_MM))


def _armpit_point(body):
    """SXP at the armpit's height, front to back where the arm's inner side meets the torso.

    Just below the armpit the arm is a loop of its own; the middle (front to back) of its
    inner quarter, across from the side facing the torso, is where arm and torso close
    first. The loop is taken as a tape would go round it (its convex hull), since the
    scanner often leaves the arm's inner side, which faces the torso, unseen. The torso's
    own side there is a flat wall left by the arm cut, so it cannot place SXP.
    """
    levels, slicer = body.levels, body.slicer
    armpit = levels.armpit["right"]
    step = max(4.0, 2.0 * slicer.sampling.slab_half)
    places = []
    for k in range(1, ARM_PROBES + 1):
        height = armpit[2] - k * step
        slab = slicer.slab(height)
        arm = slab[slab[:, 0] > levels.arm_cut_x("right", height), :2]
        try:
            places.append(_inner_middle(arm, ARM_INNER_FRACTION))
        except (ValueError, QhullError):  # fewer than three points, or all in a line
            continue
    if not places:
        return armpit.copy()
    return np.array([armpit[0], float(np.median(places)), armpit[2]])


def _inner_middle(section, fraction):
    """Middle in y of the part of ``section``'s convex hull (points (k, 2), mm) within
    ``fraction`` of its width from its least x."""
    hull = section[ConvexHull(section).vertices]
    limit = hull[:, 0].min() + fraction * np.ptp(hull[:, 0])
    ends = np.roll(hull, -1, axis=0)
    ys = list(hull[hull[:, 0] <= limit, 1])
    crossing = (hull[:, 0] - limit) * (ends[:, 0] - limit) < 0
    t = (limit - hull[crossing, 0]) / (ends[crossing, 0] - hull[crossing, 0])
    ys.extend(hull[crossing, 1] + t * (ends[crossing, 1] - hull[crossing, 1]))
    return 0.5 * (min(ys) + max(ys))


def _blade_point(body):
    levels = body.levels
    blade = None
    for h in np.linspace(levels.armpit["right"][2], levels.shoulder["right"][2] - 20.0, 6):
        curve = _section_curve(body, h)
        back = curve[(curve[:, 0] > 20.0) & (curve[:, 0] < 0.8 * levels.armpit["right"][0])]
        if len(back) == 0:
            continue
        candidate = np.array([*back[np.argmin(back[:, 1])], h])
        if blade is None or candidate[1] < blade[1]:
            blade = candidate
    if blade is None:
        raise GeometryError("landmark SBP", "no back between the armpit and the shoulder levels " + give_hint("SBP"))
    return blade


def detect_landmarks(body, measurements, skip=(), missing=None):
    """Approximate landmarks of a prepared body, body-frame mm.

    Parameters
    ----------
    body : MTMWorkbench.core.body.ScanPoints
    measurements : MTMWorkbench.core.measurements.Measurements
    skip : collection of str
        Landmarks not to search (the user gives them).
    missing : dict, optional
        Where given, a landmark whose search fails is recorded here (name -> one-line
        reason) and left out, instead of stopping.

    Returns
    -------
    dict
        ``points``: name -> ndarray (3,) for SNP, SP, SXP, BP, SBP (to be projected on the
        surface); ``levels``: name -> height in mm for FNP, BNP and the waist (``FWP``).
    """
    levels = body.levels
    points = {
        "SNP": levels.side_neck["right"].copy(),
        "SP": levels.shoulder["right"].copy(),
        "SXP": _armpit_point(body),
    }
    for name, search in (("BP", lambda: _bust_point(body, measurements)), ("SBP", lambda: _blade_point(body))):
        if name in skip:
            continue
        try:
            points[name] = search()
        except GeometryError as exc:
            if missing is None:
                raise
            missing[name] = exc.problem
    return {
        "points": points,
        "levels": {
            "FNP": float(levels.shoulder["right"][2] - FNP_BELOW_SP_MM),
            "BNP": back_neck_level(levels),
            "FWP": float(measurements.waist_height),
        },
    }


def write_landmarks(path, landmarks, frame, source="", missing=None):
    """Write landmarks (body-frame mm) as JSON: name -> [x, y, z] in the scan's axes, mm.

    ``missing`` (name -> one-line reason) lists what could not be found (``{}``: nothing);
    where it lists any, the file says how to give them (``how``).
    """
    points = {name: np.round(frame.points_to_file_axes_mm(np.asarray(p, dtype=float)[None])[0], 3).tolist()
              for name, p in landmarks.items()}
    data = {"format": FILE_FORMAT, "units": "mm", "frame": "scan axes, unit converted to mm",
            "scan": source, "landmarks": points}
    data["missing"] = dict(missing or {})
    if missing:
        data["how"] = HOW_MISSING
    with atomic_write(path, "w") as handle:
        json.dump(data, handle, indent=1)


def read_landmarks(path, frame):
    """Landmarks from a JSON file, converted into the body frame (mm).

    The file is either ``{"landmarks": {name: [x, y, z]}}`` as written by
    :func:`write_landmarks` or a plain ``{name: [x, y, z]}`` object; coordinates are mm in
    the scan's own axes. Unknown names and malformed points are errors naming the file.
    """
    try:
        with open(path) as handle:
            data = json.load(handle)
    except OSError as exc:
        raise MTMError(path, f"cannot read landmarks: {exc.strerror}") from None
    except ValueError as exc:
        raise MTMError(path, f"landmarks are not valid JSON ({exc})") from None
    entries = data.get("landmarks", data) if isinstance(data, dict) else None
    if not isinstance(entries, dict):
        raise MTMError(path, "landmarks must be a JSON object of name: [x, y, z]")
    result = {}
    for name, value in entries.items():
        if name in FILE_KEYS:
            continue
        if name not in LANDMARKS:
            raise MTMError(path, f"unknown landmark {name!r} (known: {', '.join(LANDMARKS)})")
        point = np.asarray(value, dtype=float) if isinstance(value, (list, tuple)) else np.array([])
        if point.shape != (3,) or not np.isfinite(point).all():
            raise MTMError(path, f"landmark {name} must be three finite numbers [x, y, z] in mm")
        file_units = point / frame.scale
        result[name] = frame.points_to_body(file_units[None])[0]
    return result
