"""Tape measures on shapes whose lengths are known exactly (core/tape.py)."""

import numpy as np
import pytest

from MTMWorkbench.core.tape import arc_beyond, plane_crossing, underbust_level, vertical_tape


def circle(radius, n=720, centre=(0.0, 0.0)):
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.c_[centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)]


def test_arcs_of_a_rectangle_split_by_a_side_line():
    rectangle = np.array([[-100.0, -40.0], [100.0, -40.0], [100.0, 60.0], [-100.0, 60.0]])
    assert arc_beyond(rectangle, 10.0, front=True) == pytest.approx(200 + 2 * 50)
    assert arc_beyond(rectangle, 10.0, front=False) == pytest.approx(200 + 2 * 50)
    assert arc_beyond(rectangle, 0.0, front=False) == pytest.approx(200 + 2 * 40)
    assert arc_beyond(rectangle, 80.0, front=True) == 0.0
    assert arc_beyond(rectangle[::-1], 0.0, front=True) == pytest.approx(200 + 2 * 60)  # either winding


def test_half_a_circle_in_front_of_its_centre():
    assert arc_beyond(circle(150.0), 0.0) == pytest.approx(np.pi * 150.0, rel=1e-5)


def test_plane_crossing_takes_the_far_side_and_misses_outside():
    c = circle(100.0)
    assert plane_crossing(c, np.array([30.0, 0.0]), np.array([0.0, 1.0])) == pytest.approx(
        [30.0, np.sqrt(100.0 ** 2 - 30.0 ** 2)], abs=0.02)
    assert plane_crossing(c, np.array([30.0, 0.0]), np.array([0.0, -1.0]))[1] < -90.0
    assert plane_crossing(c, np.array([130.0, 0.0]), np.array([0.0, 1.0])) is None


def test_a_tape_down_a_cylinder_is_the_drop_and_down_a_cone_its_slant():
    heights = np.arange(0.0, 401.0, 10.0)
    cylinder = [circle(120.0) for _ in heights]
    start = np.array([0.0, 120.0, 400.0])
    assert vertical_tape(heights, cylinder, start, np.array([0.0, 1.0]), [100.0, 0.0]) == pytest.approx(
        [300.0, 400.0], abs=0.01)
    # radius 60 at the top growing to 160 at z = 0: the front line is straight, slant sqrt(100^2 + 400^2)
    cone = [circle(160.0 - 100.0 * z / 400.0) for z in heights]
    down, = vertical_tape(heights, cone, np.array([0.0, 60.0, 400.0]), np.array([0.0, 1.0]), [0.0])
    assert down == pytest.approx(np.hypot(100.0, 400.0), abs=0.05)
    assert np.isnan(vertical_tape(heights, cone, np.array([0.0, 60.0, 400.0]), np.array([0.0, 1.0]), [-50.0])[0])


def test_underbust_is_the_crease_under_the_chord_and_none_on_a_straight_front():
    z = np.arange(200.0, 99.0, -2.0)
    straight = 100.0 - 0.2 * (200.0 - z)
    assert underbust_level(z, straight) is None
    creased = straight - 15.0 * np.exp(-((z - 150.0) / 10.0) ** 2)
    assert underbust_level(z, creased) == pytest.approx(150.0, abs=2.0)
    bulging = straight + 10.0 * np.exp(-((z - 150.0) / 20.0) ** 2)
    assert underbust_level(z, bulging) is None
