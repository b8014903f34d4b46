"""Corner struts: the angle between two structure lines where they meet, held by a strut.

Where pieces are sewn together their corners must add up to what the body has there: 360
degrees round a point where four pieces meet (scheme B's and C's P1), 180 where two meet
on the garment's edge. The struts of eq. 1 hold lengths, not angles, so a piece's corner
opens or closes as the surface's curvature asks: round a saddle-shaped shoulder the four
flattened corners at P1 added up to about 396 degrees, and no truing of the seams
afterwards brings four such corners back to two straight seams. A strut across the
corner, from the first node along one line to the first along the other, with the rest
length the 3D chord between them, holds the corner's angle while the two lines hold their
lengths (a triangle with three sides held); the curvature goes into the lines' bending
near the corner instead, as a pattern maker eases it.

A chord cannot tell an angle from its reflex (2 sin(theta / 2) is the same for theta and
360 - theta) and does not hold an angle near 180 degrees (its length barely changes), so
only corners under :data:`MAX_HELD_ANGLE_DEG` get a strut.
"""

import numpy as np

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.flattening.common import STAGE

#: Largest 3D corner angle a strut holds (degrees). At 150 degrees a chord changes by
#: 0.26 of a leg per radian of the angle, a quarter of its rate at 60 degrees.
MAX_HELD_ANGLE_DEG = 150.0


def corner_struts(corners, paths, vertices):
    """The struts that hold the corners where structure lines meet.

    Parameters
    ----------
    corners : sequence of int
        Vertex indices of the corners to hold: each the end of exactly two of ``paths``
        (the start or the end of each).
    paths : sequence of array_like of int
        The structure lines, each a path of vertex indices of two nodes or more.
    vertices : ndarray, shape (n, 3)
        Positions (mm).

    Returns
    -------
    pairs : ndarray, shape (q, 2), int64
        The two nodes each strut joins: the neighbour of the corner along each line.
    rest : ndarray, shape (q,)
        Their 3D distance (mm), the strut's rest length.
    angles : ndarray, shape (q,)
        The corner's 3D angle (degrees) between the lines' first edges. Corners of
        :data:`MAX_HELD_ANGLE_DEG` or more get no strut and are not in the result.

    Raises
    ------
    GeometryError
        A corner that is not the end of exactly two paths.
    """
    ends = {}
    for path in paths:
        path = np.asarray(path, dtype=np.int64)
        if len(path) < 2:
            continue
        ends.setdefault(int(path[0]), []).append(int(path[1]))
        ends.setdefault(int(path[-1]), []).append(int(path[-2]))
    pairs, rest, angles = [], [], []
    for corner in corners:
        corner = int(corner)
        neighbours = ends.get(corner, [])
        if len(neighbours) != 2:
            raise GeometryError(STAGE, f"corner node {corner} is the end of {len(neighbours)} "
                                "structure lines, not two")
        a, b = neighbours
        leg_a, leg_b = vertices[a] - vertices[corner], vertices[b] - vertices[corner]
        cos = np.dot(leg_a, leg_b) / (np.linalg.norm(leg_a) * np.linalg.norm(leg_b))
        angle = float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
        if angle >= MAX_HELD_ANGLE_DEG:
            continue
        pairs.append((min(a, b), max(a, b)))
        rest.append(float(np.linalg.norm(vertices[b] - vertices[a])))
        angles.append(angle)
    return (np.asarray(pairs, dtype=np.int64).reshape(-1, 2), np.asarray(rest, dtype=np.float64),
            np.asarray(angles, dtype=np.float64))
