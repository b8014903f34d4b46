"""Wearing ease: the garment's surface stands off the body by what each girth needs.

A pattern cut to the body's own surface has no room to move in. Ease is added on the
surface, by region, before flattening: each point of a piece's mesh moves horizontally
out along the body's normal (the normal of its convex section there) by

    girth ease / (2 pi)

(a convex section offset by d gains 2 pi d of girth), interpolated between the levels
that carry an ease (hip, waist, bust, held up to the armpit, then to the neck). On top:

* ``across_back``: the back alone stands off by ``ease / pi`` more at the back armpit
  fold's level (the back's half-arcs turn through about pi/2 each), fading to nothing at
  the armpit and at the side neck point;
* ``armhole_depth``: the underarm is lowered by the ease at the armpit point, fading out
  with the distance from it (a bump of :data:`ARMHOLE_REACH_MM`), so the armhole deepens
  and the side seam shortens by as much. The bump tilts the levels round the armpit,
  which lengthens them (3 mm on the sample's half bust line); the girth stand-off at
  each height gives that back, so the girths stay what the girth eases make them.

The displacement is a function of position only, so the vertices two pieces share at a
seam move alike and the seam still sews. Pure numpy; mm.
"""

import numpy as np

from MTMWorkbench.errors import MTMError

#: The eases a user can give, mm each (added to the whole body's measure).
EASE_NAMES = ("bust", "waist", "hip", "across_back", "armhole_depth", "neck")
#: How far from the armpit point the lowering of the underarm reaches, mm: it falls as
#: (1 - (r / reach)^2)^2, smooth, and nothing beyond.
ARMHOLE_REACH_MM = 100.0
#: The back's extra stand-off blends in over this band across the side seam, mm.
SIDE_BLEND_MM = 30.0


def parse_ease(items, default):
    """Eases from ``NAME=MM`` strings (``--ease``), over ``default``; ``none`` zeroes all.

    Parameters
    ----------
    items : sequence of str or None
    default : dict name -> mm

    Returns
    -------
    dict name -> float
        Every name of :data:`EASE_NAMES`.

    Raises
    ------
    MTMError
        An unknown name, a value that is not a finite number, or a negative ease.
    """
    ease = {name: float(default.get(name, 0.0)) for name in EASE_NAMES}
    for item in items or ():
        if item.strip().lower() == "none":
            ease = {name: 0.0 for name in EASE_NAMES}
            continue
        name, _, value = item.partition("=")
        name = name.strip().replace("-", "_")
        if name not in EASE_NAMES:
            raise MTMError("--ease", f"unknown ease {name!r} in {item!r} (one of {', '.join(EASE_NAMES)}, or none)")
        try:
            mm = float(value)
        except ValueError:
            mm = float("nan")
        if not np.isfinite(mm) or mm < 0.0:
            raise MTMError("--ease", f"{item!r}: the ease must be a number of mm, 0 or more")
        ease[name] = mm
    return ease


def section_normals(points, heights, sections):
    """Outward horizontal unit normals of the section stack at ``points``.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
    heights : ndarray, shape (N,)
        Section levels, increasing, mm.
    sections : ndarray, shape (N, M, 3)
        Closed convex section outlines, counter-clockwise seen from above.

    Returns
    -------
    ndarray, shape (n, 3)
        z = 0; the outline normal at the nearest outline sample of the two sections
        bracketing each point's height, blended by height.
    """
    points = np.asarray(points, dtype=float)
    sections = np.asarray(sections, dtype=float)
    tangents = np.roll(sections, -1, axis=1) - np.roll(sections, 1, axis=1)
    normals = np.stack([tangents[..., 1], -tangents[..., 0]], axis=-1)  # counter-clockwise: outward
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    z = np.clip(points[:, 2], heights[0], heights[-1])
    upper = np.clip(np.searchsorted(heights, z), 1, len(heights) - 1)
    lower = upper - 1
    weight = (z - heights[lower]) / np.maximum(heights[upper] - heights[lower], 1e-9)
    result = np.zeros((len(points), 2))
    for index, w in ((lower, 1.0 - weight), (upper, weight)):
        for k in np.unique(index):
            rows = np.flatnonzero(index == k)
            result[rows] += w[rows, None] * _outline_normal(points[rows, :2], sections[k, :, :2], normals[k])
    result /= np.maximum(np.linalg.norm(result, axis=1, keepdims=True), 1e-12)
    return np.c_[result, np.zeros(len(points))]


def _outline_normal(points, outline, normals):
    """The outline's normal at each point's nearest outline point, blended along the outline
    between the samples' normals (a nearest-sample normal would step from sample to sample,
    and two close vertices stepping apart would tear the mesh between them)."""
    m = len(outline)
    nearest = np.argmin(np.linalg.norm(points[:, None, :] - outline[None, :, :], axis=-1), axis=1)
    best_t, best_d, best_a = np.zeros(len(points)), np.full(len(points), np.inf), nearest.copy()
    for a in ((nearest - 1) % m, nearest):
        b = (a + 1) % m
        seg = outline[b] - outline[a]
        along = np.einsum("ij,ij->i", points - outline[a], seg)
        t = np.clip(along / np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12), 0.0, 1.0)
        d = np.linalg.norm(outline[a] + t[:, None] * seg - points, axis=1)
        better = d < best_d
        best_t[better], best_d[better], best_a[better] = t[better], d[better], a[better]
    blended = (1.0 - best_t)[:, None] * normals[best_a] + best_t[:, None] * normals[(best_a + 1) % m]
    return blended / np.maximum(np.linalg.norm(blended, axis=1, keepdims=True), 1e-12)


def girth_offset(z, levels, ease):
    """Stand-off for the girth eases at heights ``z``, mm (see the module docstring).

    ``levels``: heights (mm) of ``hip``, ``waist``, ``bust``, ``armpit`` and ``neck``.
    """
    knots = [(levels["hip"], ease["hip"]), (levels["waist"], ease["waist"]), (levels["bust"], ease["bust"]),
             (levels["armpit"], ease["bust"]), (levels["neck"], ease["neck"])]
    heights, values = zip(*sorted(knots))
    return np.interp(z, heights, values) / (2.0 * np.pi)


def _tent(z, low, peak, high):
    """1 at ``peak``, falling linearly to 0 at ``low`` and ``high``."""
    up = np.clip((z - low) / max(peak - low, 1e-9), 0.0, 1.0)
    down = np.clip((high - z) / max(high - peak, 1e-9), 0.0, 1.0)
    return np.where(z <= peak, up, down)


def ease_displacement(points, heights, sections, levels, landmarks, ease):
    """Where each body point goes on the eased garment surface: a displacement, mm.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Body-frame points on the torso surface (a piece's mesh vertices), mm.
    heights, sections : the section stack (see :func:`section_normals`).
    levels : dict
        Heights of ``hip``, ``waist``, ``bust``, ``armpit`` and ``neck``, mm.
    landmarks : dict name -> ndarray (3,)
        ``SXP`` and ``SWP`` (the side seam), ``BAP`` (the across-back level), ``SNP``.
    ease : dict name -> mm
        As :func:`parse_ease` returns.

    Returns
    -------
    ndarray, shape (n, 3)
    """
    points = np.asarray(points, dtype=float)
    z = points[:, 2]
    normals = section_normals(points, heights, sections)
    offset = girth_offset(z, levels, ease)
    if ease["across_back"] > 0.0:
        sxp, swp = np.asarray(landmarks["SXP"]), np.asarray(landmarks["SWP"])
        side_y = np.interp(z, [swp[2], sxp[2]], [swp[1], sxp[1]])
        behind = np.clip((side_y - points[:, 1]) / SIDE_BLEND_MM + 0.5, 0.0, 1.0)
        level = _tent(z, levels["armpit"], float(landmarks["BAP"][2]), float(landmarks["SNP"][2]))
        offset = offset + behind * level * ease["across_back"] / np.pi
    if ease["armhole_depth"] > 0.0:
        sxp = np.asarray(landmarks["SXP"], dtype=float)
        # Lowering the underarm tilts the levels round it, which lengthens them: the girth
        # stand-off gives that back (a convex outline offset by d gains 2 pi d).
        offset = offset - np.interp(z, heights, _lowering_excess(sections, sxp, ease["armhole_depth"])) / (2.0 * np.pi)
        displacement = normals * offset[:, None]
        displacement[:, 2] -= _lowering(points, sxp, ease["armhole_depth"])
        return displacement
    return normals * offset[:, None]


def _lowering(points, sxp, depth):
    """How far the underarm's lowering moves each point down, mm: ``depth`` at SXP, falling
    as (1 - (r / reach)^2)^2 with the distance r from it."""
    r = np.linalg.norm(np.asarray(points, dtype=float) - sxp, axis=-1) / ARMHOLE_REACH_MM
    return depth * np.clip(1.0 - r ** 2, 0.0, None) ** 2


def _lowering_excess(sections, sxp, depth):
    """The length each section outline (N, M, 3) gains where the lowering tilts it, mm (N,)."""
    sections = np.asarray(sections, dtype=float)
    drop = _lowering(sections, sxp, depth)
    step = np.linalg.norm(np.roll(sections[..., :2], -1, axis=1) - sections[..., :2], axis=-1)
    rise = np.roll(drop, -1, axis=1) - drop
    return (np.sqrt(step ** 2 + rise ** 2) - step).sum(axis=1)
