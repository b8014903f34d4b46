"""Measurements of every shared body against its ground truth (ISO 20685-1 bounds)."""

import numpy as np
import pytest

from MTMWorkbench.core.measurements import measure
from MTMWorkbench.errors import GeometryError

from conftest import BODY_IDS, body_meta, body_scan_path, prepared_body

#: ISO 20685-1 maximum allowable error for large girths, mm.
LARGE_GIRTH_MM = 9.0


@pytest.fixture(scope="module", params=BODY_IDS)
def body_id(request):
    return request.param


@pytest.mark.parametrize("girth", ["bust", "waist", "hip"])
def test_girths_within_iso_20685(body_id, girth):
    body = prepared_body(body_scan_path(body_id))
    truth = body_meta(body_id)["ground_truth"]["measurements"][girth]["girth_mm"]
    measured = getattr(measure(body), f"{girth}_girth")
    assert abs(measured - truth) <= LARGE_GIRTH_MM, f"{body_id} {girth}: {measured:.1f} vs {truth:.1f} mm"


def test_stature_and_levels(body_id):
    body = prepared_body(body_scan_path(body_id))
    truth = body_meta(body_id)["ground_truth"]["measurements"]
    m = measure(body)
    assert abs(m.stature - truth["stature"]["value_mm"]) < 10.0
    assert abs(m.crotch_height - truth["crotch_height"]["value_mm"]) < 20.0
    assert abs(m.armpit_height - truth["armpit_height_right"]["value_mm"]) < 15.0
    # Levels in anatomical order.
    assert m.crotch_height < m.hip_height < m.waist_height < m.bust_height < m.armpit_height < m.neck_height < m.stature
    shoulder = body.levels.shoulder
    assert m.armpit_height < shoulder["right"][2] < m.neck_height
    assert shoulder["right"][0] > 0 > shoulder["left"][0]  # +X is the subject's right
    assert 250.0 < m.neck_girth < 500.0 and 300.0 < m.shoulder_width < 500.0


def test_a_girth_rising_again_just_under_the_armpit_is_left_out_of_the_bust_search():
    from MTMWorkbench.core.measurements import ARMPIT_RISE_MM, _below_armpit_rise

    def bust_then_folds(z):  # fullest at 1200 mm, then 5 mm of girth in the last 4 mm below 1230
        return 900.0 - 0.01 * (z - 1200.0) ** 2 + max(0.0, z - 1226.0) * 1.25

    assert _below_armpit_rise(bust_then_folds, 1100.0, 1230.0, reach=14.0) == pytest.approx(1226.0)

    def fullest_under_the_arms(z):  # a chest: the girth falls all the way down from the armpit
        return 1000.0 + 0.5 * (z - 1230.0)

    assert _below_armpit_rise(fullest_under_the_arms, 1100.0, 1230.0, reach=14.0) == 1230.0

    def fullest_under_the_arms_with_a_bust_below(z):  # a small high bust: 5 mm more at the armpit
        return 900.0 - 0.01 * (z - 1200.0) ** 2 + max(0.0, z - 1220.0) * 1.4

    assert _below_armpit_rise(fullest_under_the_arms_with_a_bust_below, 1100.0, 1230.0, reach=14.0) == 1230.0

    def falling_with_a_ripple(z):  # a chest: a millimetre's flat step in its fall is no armpit fold
        return 1000.0 + 0.5 * (z - 1230.0) + (0.5 if 1220.0 <= z <= 1222.0 else 0.0)

    assert _below_armpit_rise(falling_with_a_ripple, 1100.0, 1230.0, reach=14.0) == 1230.0

    def a_ripple(z):  # less than ARMPIT_RISE_MM: noise, not folds
        return 900.0 - 0.01 * (z - 1200.0) ** 2 + max(0.0, z - 1228.0) * 0.4 * ARMPIT_RISE_MM

    assert _below_armpit_rise(a_ripple, 1100.0, 1230.0, reach=14.0) == 1230.0


def test_the_waist_is_the_middle_of_its_valley_not_a_narrow_dip_or_the_noisiest_sample():
    from MTMWorkbench.core.measurements import VALLEY_FILTER_HALF_MM, _valley

    def valley(z):  # least girth at 1040 mm
        return 740.0 + 0.004 * (z - 1040.0) ** 2

    assert _valley(valley, 950.0, 1150.0) == pytest.approx(1040.0, abs=1.0)

    def valley_and_a_hole(z):  # the fit cuts 5 mm in over 8 mm of height, 30 mm below the waist
        return valley(z) - (5.0 if abs(z - 1010.0) < 0.5 * VALLEY_FILTER_HALF_MM else 0.0)

    assert valley_and_a_hole(1010.0) < valley(1040.0)  # the sample minimum is the hole's
    assert _valley(valley_and_a_hole, 950.0, 1150.0) == pytest.approx(1040.0, abs=1.0)

    def flat_floor(z):  # 40 mm of height within 0.3 mm: the noise picks any sample; the middle it is
        return 740.0 + 0.3 * np.sin(z) ** 2 + max(0.0, abs(z - 1040.0) - 20.0) ** 2 * 0.01

    assert _valley(flat_floor, 950.0, 1150.0) == pytest.approx(1040.0, abs=2.0)

    def elbows_join(z):  # falling up to 1060 mm, where an elbow joins the section: 40 mm more
        return 740.0 + 0.8 * (1060.0 - z) if z < 1060.0 else 780.0 + 0.5 * (z - 1060.0)

    assert _valley(elbows_join, 950.0, 1150.0) == pytest.approx(1059.0, abs=1.5)  # the median stops at the step

    def a_deep_hole(z):  # 30 mm less over 6 mm: too short a stretch between its steps to be a valley
        return valley(z) - (30.0 if 1000.0 <= z <= 1006.0 else 0.0)

    assert _valley(a_deep_hole, 950.0, 1150.0) == pytest.approx(1040.0, abs=1.0)
    with pytest.raises(GeometryError, match="no torso section"):
        _valley(lambda z: np.nan, 950.0, 1150.0)


def test_a_hole_over_the_centre_back_leaves_the_hip_level_where_it_was():
    """The hip is the back's prominence the scan saw: across a hole the section's fit
    carries the buttocks' curve on and stands proud of the body (the level moved 8 mm)."""
    import numpy as np

    from MTMWorkbench.core.body import body_from_points

    from conftest import SAMPLE

    body = prepared_body(SAMPLE)
    whole = measure(body)
    p = body.points
    hole = (np.abs(p[:, 0]) < 60.0) & (p[:, 1] < -60.0) & (np.abs(p[:, 2] - whole.hip_height) < 40.0)
    assert hole.sum() > 1000
    holed = measure(body_from_points(p[~hole], body.frame, "holed"))
    assert holed.hip_height == pytest.approx(whole.hip_height, abs=3.0)
    assert holed.hip_girth == pytest.approx(whole.hip_girth, abs=2.0)
