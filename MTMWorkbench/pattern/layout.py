"""Pattern pieces -> a :class:`~MTMWorkbench.pattern.types.Pattern` laid out in the plane.

Every piece is turned so that its grain line points along +y (on the fabric all grain
lines run along the warp), then the pieces are put side by side, left to right, into rows
(shelf packing) with a clear gap between their cut lines' bounding boxes.
"""

import numpy as np

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.pattern.types import Pattern


def grain_up_rotation(piece):
    """Rotation (2, 2) turning the piece's grain line (first -> second point) to +y."""
    along = np.asarray(piece.grain[1], dtype=float) - np.asarray(piece.grain[0], dtype=float)
    if not np.linalg.norm(along) > 0:
        raise GeometryError(f"pattern piece {piece.name}", "the grain line has no length")
    turn = np.pi / 2 - np.arctan2(along[1], along[0])
    c, s = np.cos(turn), np.sin(turn)
    return np.array([[c, -s], [s, c]])


def layout(pieces, gap=20.0, max_width=None, scheme="", body=""):
    """Lay pattern pieces out without overlap, grain lines along +y.

    Parameters
    ----------
    pieces : sequence of PatternPiece
        Placed in this order, left to right.
    gap : float
        Least clearance between the cut lines of neighbouring pieces (mm): their cut
        lines' bounding boxes are at least this far apart.
    max_width : float, optional
        Width of the fabric (mm): a piece that would reach past it starts a new row
        below (a piece wider than the fabric gets a row of its own). Default: one row.
    scheme, body : str
        Recorded in the Pattern.

    Returns
    -------
    Pattern
        Copies of the pieces, moved by :meth:`PatternPiece.transformed`; within a row the
        pieces stand on a common base line; the pattern's bounds start at (0, 0).
    """
    if not gap >= 0:
        raise ValueError(f"gap must be >= 0 mm, got {gap!r}")
    if max_width is not None and not max_width > 0:
        raise ValueError(f"max_width must be > 0 mm, got {max_width!r}")
    if not len(pieces):
        raise ValueError("layout needs at least one piece")
    rotations = [grain_up_rotation(p) for p in pieces]
    boxes = []
    for piece, rotation in zip(pieces, rotations):
        cut = np.asarray(piece.cut, dtype=float) @ rotation.T
        boxes.append(np.concatenate([cut.min(axis=0), cut.max(axis=0)]))

    rows, x = [[]], 0.0
    for i, box in enumerate(boxes):
        width = box[2] - box[0]
        if max_width is not None and rows[-1] and x + width > max_width:
            rows.append([])
            x = 0.0
        rows[-1].append((i, x))
        x += width + gap

    offsets = [None] * len(pieces)
    top = 0.0
    for row in rows:
        height = max(boxes[i][3] - boxes[i][1] for i, _ in row)
        base = top - height
        for i, left in row:
            offsets[i] = np.array([left - boxes[i][0], base - boxes[i][1]])
        top = base - gap
    # Rows go down from y = 0; lift them so that the lowest row stands on y = 0.
    lift = np.array([0.0, -(top + gap)])
    placed = [p.transformed(r, o + lift) for p, r, o in zip(pieces, rotations, offsets)]
    return Pattern(pieces=placed, scheme=scheme, body=body)
