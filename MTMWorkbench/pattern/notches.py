"""Notches (balance marks): where they go on a piece and the line each is drawn as.

A notch marks a point of the seam line to match when sewing: a landmark on a seam, a seam's
end, a dart's legs. It is drawn as a short line from the cut line inwards, square to the
seam it marks (:func:`notch_segment`); by convention a back piece's notches are double
(:func:`doubled`), so that front and back are never sewn the wrong way round. A piece keeps
one notch per mark; the files draw :func:`drawn_notches`.
"""

import numpy as np
from MTMWorkbench.pattern.types import Notch

#: How far a notch cuts into the piece from the cut line, mm (AAMA draws a notch as a line
#: starting on the boundary and pointing inwards; 5 mm stays inside a 6 mm allowance).
NOTCH_DEPTH = 5.0

#: The two lines of a double notch are this far apart along the seam, mm.
DOUBLE_NOTCH_GAP = 4.0


def cross(a, b):
    """z of the cross products of 2-D vectors (..., 2)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def notch_segment(piece, notch, depth=NOTCH_DEPTH):
    """The notch as a line from the cut line inwards, towards the net-line point.

    The ray from ``notch.point`` along ``notch.direction`` leaves the cut polygon at the
    notch's start (the point itself when the allowance is 0); the line runs ``depth``
    back along the ray, so its extension passes through the net-line point.

    Parameters
    ----------
    piece : PatternPiece
    notch : Notch
    depth : float
        mm.

    Returns
    -------
    ndarray, shape (2, 2)
        Start (on the cut line) and end (inside the piece), mm.
    """
    origin = np.asarray(notch.point, dtype=float)
    direction = np.asarray(notch.direction, dtype=float)
    direction = direction / np.linalg.norm(direction)
    corners = np.asarray(piece.cut, dtype=float)
    edges = np.roll(corners, -1, axis=0) - corners
    to_corner = corners - origin
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = cross(direction, edges)
        along_ray = cross(to_corner, edges) / denominator
        along_edge = cross(to_corner, direction) / denominator
    scale = max(1.0, float(np.abs(corners).max()))
    hits = (np.abs(denominator) > 1e-12) & (along_edge >= -1e-12) & (along_edge <= 1 + 1e-12) \
        & (along_ray >= -1e-9 * scale)
    start = origin + max(0.0, float(along_ray[hits].min())) * direction if hits.any() else origin
    return np.array([start, start - depth * direction])


def doubled(notches, gap=DOUBLE_NOTCH_GAP):
    """Each notch as two parallel lines ``gap`` apart, one either side of it across its
    direction (along the seam it is square to), same name and direction: the double notch
    of a back piece. Stepping across the direction, not along the net line, keeps a
    seam end's pair on its own seam's line instead of bending one round the corner."""
    result = []
    for notch in notches:
        direction = np.asarray(notch.direction, dtype=float)
        across = np.array([-direction[1], direction[0]]) / np.linalg.norm(direction)
        for offset in (-0.5 * gap, 0.5 * gap):
            result.append(Notch(np.asarray(notch.point, dtype=float) + offset * across, direction, notch.name))
    return result


def drawn_notches(piece):
    """The notches as the files draw them: doubled on a piece with ``double_notches``."""
    return doubled(piece.notches) if piece.double_notches else list(piece.notches)
