"""Body measurements from the torso sections, as a tape measure reads them.

Definitions (the same as the shared bodies' ground truth, so that they can be checked):

* girth at a level: perimeter of the convex hull of the torso section there (arms excluded);
* bust: the level of greatest girth between armpit - 0.3 (armpit - crotch) and armpit - 3 mm
  (armpit: the lower of the two armpit heights), leaving out a girth that rises again just
  under the armpit (the arm's cut left a little of the armpit folds on the torso: not the
  body's own girth, which the ground truth measures on the body alone);
* waist: the natural waist, the level of least girth between crotch + 0.3 (bust - crotch)
  and bust - 0.1 (bust - crotch);
* hip: the level of greatest buttock prominence (least y, the back being -Y) between
  crotch + 15 mm and waist - 30 mm, girth measured there (ISO 8559-1 style);
* neck girth: the horizontal girth of the neck at the side neck points' height (neck base);
* shoulder width: the straight distance between the two shoulder points (biacromial);
* stature: the top of the body above the floor (lowest body point; half a row
  below a scanner mesh's).
"""

from dataclasses import asdict, dataclass

import numpy as np
from scipy.ndimage import median_filter

from MTMWorkbench.core.sections import (_bin_by_angle, _bounding_centre, hull_perimeter, mirror_limits,
                                        process_section, torso_slab)
from MTMWorkbench.errors import GeometryError


@dataclass
class Measurements:
    """Body measurements, mm."""

    stature: float
    bust_girth: float
    bust_height: float
    waist_girth: float
    waist_height: float
    hip_girth: float
    hip_height: float
    neck_girth: float
    neck_height: float
    shoulder_width: float
    crotch_height: float
    armpit_height: float

    def to_dict(self):
        return {k: round(float(v), 2) for k, v in asdict(self).items()}


class SectionProbe:
    """Girth and back prominence of the torso section at any level (cached)."""

    def __init__(self, body):
        self.body = body
        self._cache = {}

    def _section(self, height):
        key = round(float(height), 3)
        if key not in self._cache:
            levels = self.body.levels
            slab = torso_slab(self.body.slicer, levels, height)[:, :2]
            try:
                # The symmetrised curve: the same one the section stack is built from.
                _, _, curve = process_section(slab, m=64, convex_hull=False,
                                              mirror_within=mirror_limits(self.body.slicer, levels, height))
            except GeometryError:
                self._cache[key] = (None, np.nan)
            else:
                self._cache[key] = (curve, float(_bin_by_angle(slab, _bounding_centre(slab))[:, 1].min()))
        return self._cache[key]

    def curve(self, height):
        return self._section(height)[0]

    def girth(self, height):
        curve = self.curve(height)
        return np.nan if curve is None else hull_perimeter(curve)

    def back(self, height):
        """The most posterior point of the section (least y), mm, never prouder than the
        slab's own outline (one median radius per angular bin).

        Across a hole the fit can only guess, and a guess that carried the buttocks'
        curvature on across an unseen back (114 mm of a woman's mesh) stood 9 mm proud of
        the body, where the hip level then landed (20 mm off). The fit stays the measure
        where the scan saw the back: the least of the slab's noisy bins lies prouder than
        the surface by about the noise."""
        curve, outline_back = self._section(height)
        if curve is None:
            return np.nan
        return max(float(curve[:, 1].min()), outline_back)


#: A girth that falls by more than this (mm) going down from just under the armpit, within
ARMPIT_RISE_MM = 2.0
#: this fraction of the armpit's height above the crotch, is the armpit folds' and not the bust's.
ARMPIT_RISE_REACH = 0.03


def _below_armpit_rise(girth, low, high, reach, step=1.0):
    """The top of the bust's search window: ``high``, or the level of least girth within
    ``reach`` mm below it, where the girth falls to by more than ARMPIT_RISE_MM and, further
    down, rises again by more than that to within ARMPIT_RISE_MM of the girth at ``high``
    (the bust, as full as what the armpit folds add). A girth that goes on falling, or one
    clearly fuller just under the arms than anywhere below, is the body's own (a chest, a
    small high bust): the window stays."""
    levels = np.arange(high, max(low, high - reach) - 1e-9, -step)
    values = np.array([girth(h) for h in levels])
    if len(values) < 3 or not np.isfinite(values).all():
        return high
    bottom = int(np.argmin(values))
    if values[0] - values[bottom] <= ARMPIT_RISE_MM:
        return high
    below = [girth(h) for h in np.arange(levels[bottom] - step, low, -4.0 * step)]
    fullest_below = np.nanmax(below) if below else np.nan
    if not (fullest_below > values[bottom] + ARMPIT_RISE_MM and fullest_below >= values[0] - ARMPIT_RISE_MM):
        return high
    return float(levels[bottom])


def _extremum(function, low, high, largest, coarse=4.0, fine=1.0, flat=False):
    """Level in [low, high] where ``function`` is greatest (or least): coarse then fine scan."""
    if high <= low:
        raise GeometryError("measurements", f"empty search window [{low:.0f}, {high:.0f}] mm")
    sign = -1.0 if largest else 1.0

    def best(levels):
        values = np.array([sign * function(h) for h in levels])
        if np.isnan(values).all():
            raise GeometryError("measurements", f"no torso section between {low:.0f} and {high:.0f} mm")
        return float(levels[int(np.nanargmin(values))])

    first = best(np.append(np.arange(low, high, coarse), high))
    levels = np.arange(max(low, first - coarse), min(high, first + coarse) + 1e-9, fine)
    found = best(levels)
    if not flat:
        return found
    # A flat extremum (the buttocks' prominence spans centimetres) is located by the
    # vertex of a parabola fitted over +-25 mm, far steadier than the noisy sample minimum.
    levels = np.arange(max(low, found - 25.0), min(high, found + 25.0) + 1e-9, 2.0)
    values = np.array([function(h) for h in levels])
    usable = np.isfinite(values)
    if usable.sum() >= 5:
        a, b, _ = np.polyfit(levels[usable] - found, values[usable], 2)
        if sign * a > 0:
            vertex = found - b / (2.0 * a)
            if levels[0] <= vertex <= levels[-1]:
                return float(vertex)
    return found


#: The girth curve's sampling step over the waist's window (mm of height).
VALLEY_STEP_MM = 2.0
#: Half the height over which the waist's girth curve is median-filtered (mm): a dip narrower
#: than this (a hole the fit cut into) is ignored, while a waist's valley spans centimetres.
VALLEY_FILTER_HALF_MM = 8.0
#: Filtered girths within this of the least (mm) are one floor; the level is its middle.
VALLEY_FLOOR_MM = 0.5
#: A girth that changes by more than this between neighbouring samples (mm; 10 mm of girth per
#: mm of height, several times a torso's steepest slope) is a step: an elbow or an arm joined
#: the section there. The median does not reach across a step.
VALLEY_STEP_JUMP_MM = 20.0


def _valley(girth, low, high):
    """Level in [low, high] of least girth, read from the median-filtered girth curve.

    A single section's girth can dip where a hole lets the fitted curve cut in (5 mm less
    over 8 mm of a slim man's scan, 25 mm from the true waist on a nearly flat curve), and a
    waist's valley is often flat over centimetres, where the sample minimum wanders with the
    noise. A running median drops dips narrower than VALLEY_FILTER_HALF_MM; it runs between
    the curve's steps (see VALLEY_STEP_JUMP_MM), since reaching across one would move a floor
    that ends at the step by half its width. Stretches between steps too short to filter are
    no valley (unless nothing else is left). The level is the middle of the filtered floor:
    it does not depend on which of equal samples is least."""
    if high <= low:
        raise GeometryError("measurements", f"empty search window [{low:.0f}, {high:.0f}] mm")
    levels = np.append(np.arange(low, high, VALLEY_STEP_MM), high)
    values = np.array([girth(h) for h in levels])
    usable = np.isfinite(values)
    if not usable.any():
        raise GeometryError("measurements", f"no torso section between {low:.0f} and {high:.0f} mm")
    levels, values = levels[usable], values[usable]
    width = 2 * int(round(VALLEY_FILTER_HALF_MM / VALLEY_STEP_MM)) + 1
    cuts = np.flatnonzero(np.abs(np.diff(values)) > VALLEY_STEP_JUMP_MM) + 1
    runs = list(zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [len(values)]])))
    if any(b - a >= width for a, b in runs):
        runs = [(a, b) for a, b in runs if b - a >= width]
    filtered = np.full(len(values), np.inf)
    run_of = np.full(len(values), -1)
    for k, (a, b) in enumerate(runs):
        filtered[a:b] = median_filter(values[a:b], size=width, mode="nearest")
        run_of[a:b] = k
    least = int(np.argmin(filtered))
    floor = (filtered <= filtered[least] + VALLEY_FLOOR_MM) & (run_of == run_of[least])
    first, last = least, least
    while first > 0 and floor[first - 1]:
        first -= 1
    while last < len(floor) - 1 and floor[last + 1]:
        last += 1
    return float(0.5 * (levels[first] + levels[last]))


def measure(body):
    """Measurements of a prepared body.

    Parameters
    ----------
    body : MTMWorkbench.core.body.ScanPoints

    Returns
    -------
    Measurements
    """
    cached = getattr(body, "_measurements", None)
    if cached is not None:
        return cached
    levels = body.levels
    probe = SectionProbe(body)
    crotch, armpit = levels.crotch_z, levels.armpit_z
    low = armpit - 0.3 * (armpit - crotch)
    top = _below_armpit_rise(probe.girth, low, armpit - 3.0, ARMPIT_RISE_REACH * (armpit - crotch))
    bust = _extremum(probe.girth, low, top, largest=True)
    waist = _valley(probe.girth, crotch + 0.3 * (bust - crotch), bust - 0.1 * (bust - crotch))
    hip = _extremum(probe.back, crotch + 15.0, waist - 30.0, largest=False, flat=True)
    neck = float(np.mean([p[2] for p in levels.side_neck.values()]))
    shoulder = float(np.linalg.norm(levels.shoulder["right"] - levels.shoulder["left"]))
    result = Measurements(
        stature=levels.stature,
        bust_girth=probe.girth(bust),
        bust_height=bust,
        waist_girth=probe.girth(waist),
        waist_height=waist,
        hip_girth=probe.girth(hip),
        hip_height=hip,
        neck_girth=probe.girth(neck),
        neck_height=neck,
        shoulder_width=shoulder,
        crotch_height=crotch,
        armpit_height=armpit,
    )
    body._measurements = result  # a body's measurements never change: compute them once
    return result
