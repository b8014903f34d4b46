"""Landmark rules on exact shapes (pure numpy, no FreeCAD)."""

import numpy as np
import pytest

from MTMWorkbench.core.landmarks import (
    CERVICALE_MARGIN_MM,
    CERVICALE_OFFSET_MM,
    CERVICALE_PER_STATURE,
    _inner_middle,
    back_neck_level,
)
from MTMWorkbench.core.torso import BodyLevels


def levels_with(stature, side_neck_z):
    point = np.array([60.0, -20.0, side_neck_z])
    return BodyLevels(stature=stature, crotch_z=800.0, armpit={"right": point, "left": point},
                      shoulder={"right": point, "left": point},
                      side_neck={"right": point, "left": point * np.array([-1.0, 1.0, 1.0])},
                      neck_top_z=side_neck_z + 15.0)


def test_back_neck_level_is_the_side_neck_level_on_a_slim_neck():
    expected = CERVICALE_PER_STATURE * 1700.0 + CERVICALE_OFFSET_MM
    assert back_neck_level(levels_with(1700.0, expected - 12.0)) == pytest.approx(expected - 12.0)


def test_back_neck_level_stays_near_the_cervicale_below_a_high_neck_corner():
    expected = CERVICALE_PER_STATURE * 1700.0 + CERVICALE_OFFSET_MM
    assert back_neck_level(levels_with(1700.0, expected + 40.0)) == pytest.approx(expected + CERVICALE_MARGIN_MM)


def test_inner_middle_of_an_ellipse_and_of_one_with_its_inner_side_unseen():
    t = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)
    # An arm section: an ellipse 60 mm across (x) and 100 mm front to back (y), centred
    # at y = -30; the inner quarter (x within 15 mm of the least x) spans y = -30 +- 33.1.
    arm = np.column_stack([200.0 + 30.0 * np.cos(t), -30.0 + 50.0 * np.sin(t)])
    assert _inner_middle(arm, 0.25) == pytest.approx(-30.0, abs=1e-6)
    # A tilted ellipse: the inner quarter's middle moves with the side that faces x's least.
    tilted = np.column_stack([200.0 + 30.0 * np.cos(t) + 10.0 * np.sin(t), -30.0 + 50.0 * np.sin(t)])
    assert _inner_middle(tilted, 0.25) < -30.0
    # The scanner leaves the side facing the torso unseen: the hull bridges it.
    seen = arm[np.cos(t) > -0.3]
    assert _inner_middle(seen, 0.25) == pytest.approx(-30.0, abs=1e-6)


def test_an_armpit_a_little_outside_a_sloping_shoulder_point_is_accepted_one_far_outside_is_not():
    from MTMWorkbench.core.torso import check_order
    from MTMWorkbench.errors import GeometryError

    shoulder, side_neck = np.array([150.0, 0.0, 1300.0]), np.array([60.0, 0.0, 1350.0])
    # 100 mm below the shoulder point: up to 25 mm outside it is a lean a slim sloping
    # shoulder can give, 26 mm is not.
    check_order("right", np.array([175.0, 0.0, 1200.0]), shoulder, side_neck)
    check_order("left", np.array([-175.0, 0.0, 1200.0]), shoulder * [-1, 1, 1], side_neck * [-1, 1, 1])
    for side, sign in (("right", 1.0), ("left", -1.0)):
        with pytest.raises(GeometryError, match=f"the {side} armpit .* lies outside the {side} shoulder point"):
            check_order(side, np.array([sign * 176.0, 0.0, 1200.0]), shoulder * [sign, 1, 1],
                        side_neck * [sign, 1, 1])


def test_a_hole_behind_one_side_of_the_neck_leaves_the_side_neck_point_where_it_was(sample_body):
    from MTMWorkbench.core.torso import BodySlicer, find_shoulder_and_neck

    body = sample_body
    levels = body.levels
    slicer = body.slicer
    whole = {side: find_shoulder_and_neck(slicer, side, levels.armpit[side], levels.stature)[1]
             for side in ("right", "left")}
    # a scanner's hole 60 mm across, centred 25 mm behind the right side neck point
    centre = whole["right"] + np.array([0.0, -25.0, 0.0])
    points = slicer.points[np.linalg.norm(slicer.points - centre, axis=1) > 30.0]
    assert len(points) < len(slicer.points) - 50
    holed = BodySlicer(points, slicer.sampling)
    for side in ("right", "left"):
        snp = find_shoulder_and_neck(holed, side, levels.armpit[side], levels.stature)[1]
        assert np.linalg.norm(snp - whole[side]) < 5.0, side


@pytest.mark.parametrize("band", [(-26.0, -18.0, -8.0), (-24.0, -14.0, -4.0), (-28.0, -20.0, -10.0)])
def test_holes_narrowing_both_shoulders_below_the_neck_leave_the_side_neck_point_where_it_was(sample_body, band):
    """Holes on both shoulders at once (a slim woman's scanner mesh) narrow the outline
    early over 8-10 mm below the neck: a short steep stretch there is no neck's side."""
    from MTMWorkbench.core.torso import BodySlicer, _outline_extent, find_shoulder_and_neck

    levels, slicer = sample_body.levels, sample_body.slicer
    whole = find_shoulder_and_neck(slicer, "right", levels.armpit["right"], levels.stature)[1]
    low, high, clamp = (whole[2] + d for d in band)
    width = _outline_extent(slicer, np.array([clamp]))[0]  # the outline's width higher up
    points = slicer.points
    hole = (points[:, 2] > low) & (points[:, 2] < high) & (np.abs(points[:, 0]) > width)
    assert hole.sum() > 300
    snp = find_shoulder_and_neck(BodySlicer(points[~hole], slicer.sampling), "right", levels.armpit["right"],
                                 levels.stature)[1]
    assert np.linalg.norm(snp - whole) < 5.0  # 20-39 mm low and out, taking the first steep level


def test_the_outlines_percentile_is_numpys_to_the_bit():
    from MTMWorkbench.core.torso import percentile_99

    rng = np.random.default_rng(3)
    for n in [1, 2, 5, 99, 100, 101, 1000, 4321]:
        for scale in (1e-3, 1.0, 1e3):
            x = rng.normal(150.0, 40.0, n) * scale
            for values in (x, np.round(x, 1), np.sort(x)[::-1]):  # ties and order too
                assert percentile_99(values) == np.percentile(values, 99.0)
