"""Gaps tracked through the front view's occupancy image (core/silhouette.py), exact images."""

import numpy as np
import pytest

from MTMWorkbench.core.silhouette import CoronalImage, track_gap


def wedge(rows=60, cols=80, top=50, bulge=None):
    """An image with an empty wedge closing upward to an apex at row ``top``; ``bulge``:
    (first row, last row, extra cells) where the gap is wider, as a hole in its wall makes it."""
    occupied = np.ones((rows, cols), dtype=bool)
    for r in range(top):
        half = (top - r) // 2
        extra = bulge[2] if bulge and bulge[0] <= r <= bulge[1] else 0
        occupied[r, 40 - half: 40 + half + 1 + extra] = False
    return CoronalImage(occupied=occupied, cell=1.0, x0=0.0, z0=0.0)


def test_a_wedge_is_followed_to_its_apex():
    image = wedge()
    trail = track_gap(image, 0, (15, 66), +1, 58, narrowing=True)
    assert trail[-1][0] == 49


def test_a_hole_in_a_wall_that_the_gap_narrows_past_does_not_end_it():
    image = wedge(bulge=(40, 43, 6))  # four rows six cells wider, near the apex
    trail = track_gap(image, 0, (15, 66), +1, 58, narrowing=True)
    assert trail[-1][0] == 49


def test_a_gap_that_stays_open_past_its_narrowest_ends_there():
    image = wedge(bulge=(40, 49, 12))
    image.occupied[50:58, 38:55] = False  # and runs on into a hole of the torso above
    trail = track_gap(image, 0, (15, 66), +1, 58, narrowing=True)
    assert trail[-1][0] < 40


def test_a_slit_that_stalls_right_after_the_wedge_narrowed_into_it_ends_where_it_began():
    # The wedge narrows a cell a row to three cells at row 47, then an unseen crease keeps a
    # three-cell slit open for 12 rows (10 mm of stall at 1 mm cells ends it).
    image = wedge(rows=75, top=50)
    image.occupied[48:61, 39:42] = False
    trail = track_gap(image, 0, (15, 66), +1, 73, narrowing=True)
    assert trail[-1][0] == 47 and trail[-1][2] - trail[-1][1] == 3


def test_a_gap_with_parallel_walls_is_followed_to_its_end():
    # Three cells wide from the start: no narrowing into it, so no stall ends it.
    occupied = np.ones((60, 80), dtype=bool)
    occupied[0:41, 39:42] = False
    trail = track_gap(CoronalImage(occupied=occupied, cell=1.0, x0=0.0, z0=0.0), 0, (39, 42), +1, 58,
                      narrowing=True)
    assert trail[-1][0] == 40


def test_the_arm_gap_is_the_one_that_runs_up_to_the_armpit_not_the_widest():
    from MTMWorkbench.core.torso import _arm_gap

    # The front view on a 2 mm grid: a torso (|x| < 150), an arm beside it (x 170-230)
    # joining it at z = 1250, and a blob past the hand (x 330-340, z 900-950) whose gap to
    # the arm is 100 mm wide against the arm gap's 20.
    x, z = np.meshgrid(np.arange(-400.0, 401.0, 2.0), np.arange(800.0, 1501.0, 2.0))
    x, z = x.ravel(), z.ravel()
    body = (np.abs(x) < 150) | ((np.abs(x) >= 170) & (np.abs(x) <= 230) & (z >= 900)) | (
        (np.abs(x) < 230) & (z >= 1250))
    blob = (x >= 330) & (x <= 340) & (z >= 900) & (z <= 950)
    keep = body | blob
    points = np.column_stack([x[keep], np.zeros(keep.sum()), z[keep]])
    trail, image = _arm_gap(points, +1, 2.0, 800.0, 1700.0, 0.0)
    row, a, b = trail[-1]
    assert image.z_top(row) == pytest.approx(1250.0, abs=2.5)
    assert image.x_of(a) == pytest.approx(150.0, abs=2.5) and image.x_of(b) == pytest.approx(170.0, abs=2.5)
