"""The body's front-view silhouette as an occupancy image, and gaps tracked through it.

Seen from the front (points projected on the coronal x-z plane), the space between an arm
and the torso, or between the legs, is an empty wedge whose apex is the armpit, or the
crotch. The projection is robust where thin slabs are not: a hole in the scan empties the
projection only where the front and the back of the body are both missing, and a sparse
scanner fills it as well as a dense one once the image's cells are as large as the
scan's point spacing. A gap is followed by continuity, row by row from where it is
widest, so holes elsewhere in the torso or the arm never pass for it.
"""

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

#: Grid phases (fractions of a cell) over which a level is measured and the median
#: taken: the answer then does not depend on where the cell boundaries happen to fall.
PHASES = (0.0, 0.25, 0.5, 0.75)


@dataclass
class CoronalImage:
    """Occupancy of the front view on a square grid.

    Attributes
    ----------
    occupied : ndarray of bool, shape (rows, cols)
        ``occupied[r, c]``: some point projects into cell (r, c), after closing the
        one-cell sampling gaps.
    cell : float
        Cell edge, mm.
    x0, z0 : float
        Lower-left corner of cell (0, 0), mm.
    """

    occupied: np.ndarray
    cell: float
    x0: float
    z0: float

    @classmethod
    def of(cls, points, cell, phase=0.0, margin=2):
        """The image of body-frame points (n, 3) with cells of ``cell`` mm, shifted by
        ``phase`` cells in both directions."""
        x0 = float(points[:, 0].min()) - (margin + phase) * cell
        z0 = float(points[:, 2].min()) - (margin + phase) * cell
        col = np.floor((points[:, 0] - x0) / cell).astype(np.int64)
        row = np.floor((points[:, 2] - z0) / cell).astype(np.int64)
        image = np.zeros((row.max() + margin + 1, col.max() + margin + 1), dtype=bool)
        image[row, col] = True
        closed = ndimage.binary_closing(image, structure=ndimage.generate_binary_structure(2, 1))
        return cls(occupied=image | closed, cell=float(cell), x0=x0, z0=z0)

    def row_of(self, z):
        return int(np.clip(np.floor((z - self.z0) / self.cell), 0, self.occupied.shape[0] - 1))

    def col_of(self, x):
        return int(np.clip(np.floor((x - self.x0) / self.cell), 0, self.occupied.shape[1] - 1))

    def x_of(self, col):
        """x of a column boundary (col may be fractional), mm."""
        return self.x0 + col * self.cell

    def z_top(self, row):
        """z of the top edge of a row, mm."""
        return self.z0 + (row + 1) * self.cell


def empty_runs(row):
    """Empty stretches of an occupancy row bounded by occupied cells on both sides.

    Returns
    -------
    list of (start, stop)
        Column ranges, ``stop`` exclusive.
    """
    flags = np.concatenate([[1], row.astype(np.int8), [1]])
    change = np.diff(flags)
    starts = np.flatnonzero(change == -1)
    stops = np.flatnonzero(change == 1)
    return [(int(a), int(b)) for a, b in zip(starts, stops) if a > 0 and b < len(row)]


def _overlapping(runs, start, stop):
    """The run with the largest overlap with [start, stop), ties to the lower column."""
    best, best_overlap = None, 0
    for a, b in runs:
        overlap = min(b, stop) - max(a, start)
        if overlap > best_overlap:
            best, best_overlap = (a, b), overlap
    return best


#: A gap this many cells wide or narrower is a slit at the apex of the arm gap.
SLIT_CELLS = 4
#: A slit that stops narrowing for this long, mm, right after the wedge narrowed steadily
#: into it, is the crease between arm and torso above their join, out of the sensors'
#: sight (on a heavy man's point scan it stayed open 3-5 cells wide for 15 mm above the
#: join and put the armpit that much high).
SLIT_STALL_MM = 10.0


def _crease_above(trail, first, stall, width_at):
    """The trail has reached the join at ``first``: the gap narrowed into a slit there at
    half a cell a row or faster and has not got narrower for ``stall`` rows since (a gap
    whose walls run parallel narrows slowly all along and is followed on)."""
    least = width_at(first)
    return (least <= SLIT_CELLS and len(trail) - 1 - first >= stall and first >= stall
            and width_at(first - stall) >= least + 0.5 * stall)


def track_gap(image, row, run, step, last_row, narrowing=False):
    """Follow an empty run row by row while it stays continuous.

    Parameters
    ----------
    image : CoronalImage
    row : int
        Row where the run is.
    run : (start, stop)
        Its columns.
    step : +1 or -1
        Up or down.
    last_row : int
        Stop here at the latest.
    narrowing : bool
        The gap is a wedge closing in this direction (arm and torso towards the
        armpit): where, near its apex (a quarter of its first width or less), it widens
        again by more than two cells (sampling noise at each edge), it has run into a
        hole of the scan, and the trail ends where it was narrowest; where it stalls as
        a slit right after narrowing steadily into it (`_crease_above`), it has reached
        the join and the trail ends where the slit began.

    Returns
    -------
    list of (row, start, stop)
        The run in every row it reaches, starting with ``row``.
    """
    trail = [(row, run[0], run[1])]
    narrowest = 0
    first = 0  # where the gap first became as narrow as it is at its narrowest
    widened = None  # where the gap first widened past its narrowest, near the apex
    stall = max(3, int(np.ceil(SLIT_STALL_MM / image.cell)))

    def width_at(i):
        return trail[i][2] - trail[i][1]

    while row != last_row:
        following = _overlapping(empty_runs(image.occupied[row + step]), *run)
        if following is None:
            break
        row, run = row + step, following
        trail.append((row, run[0], run[1]))
        width = run[1] - run[0]
        least = width_at(narrowest)
        if width < least:
            first = len(trail) - 1
        if narrowing and _crease_above(trail, first, stall, width_at):
            return trail[: first + 1]
        if width <= least:
            narrowest, widened = len(trail) - 1, None
        elif narrowing and width > least + 2 and least <= 0.25 * (trail[0][2] - trail[0][1]):
            # a hole in the arm's or the torso's wall widens the gap for a few rows and it
            # narrows on; one the gap runs into keeps it open: give it as many rows as
            # the gap is wide to come back
            if widened is None:
                widened = len(trail) - 1
            if len(trail) - 1 - widened > least:
                return trail[: narrowest + 1]
    if widened is not None:
        return trail[: narrowest + 1]
    return trail
