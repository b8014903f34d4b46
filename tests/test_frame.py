"""Body frame: unit, up axis, facing direction and sagittal plane are found from the body."""

import numpy as np
import pytest

from MTMWorkbench.core.frame import UNIT_SCALE, detect_frame, detect_unit
from MTMWorkbench.errors import ScanError

from conftest import prepared_body, SAMPLE


@pytest.fixture(scope="module")
def body_points():
    body = prepared_body(SAMPLE)
    return body.points[::7]  # the cleaned body, in its own frame


def rotation_z(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


# (file axes as rows of a signed permutation) -> (expected up, expected front)
AXES = {
    "z-up y-front": (np.eye(3), "+Z", "+Y"),
    "y-up z-back": (np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]]), "+Y", "-Z"),  # [TC]2 style
    "x-up y-back": (np.array([[0, 0, 1], [0, -1, 0], [1, 0, 0]]), "+X", "-Y"),
    "minus-z-up": (np.array([[-1, 0, 0], [0, 1, 0], [0, 0, -1]]), "-Z", "+Y"),
}


@pytest.mark.parametrize("axes", sorted(AXES))
@pytest.mark.parametrize("unit", ["mm", "cm", "m", "inch"])
def test_any_unit_and_axes_give_the_same_body_frame(body_points, axes, unit):
    permutation, up, front = AXES[axes]
    yawed = body_points @ rotation_z(17.0).T
    file_points = (yawed @ permutation.T + np.array([250.0, -80.0, 40.0])) / UNIT_SCALE[unit]
    frame = detect_frame(file_points)
    assert frame.unit == unit
    assert frame.up_axis == up
    assert frame.front_axis == front
    # Same body frame whatever the file frame (the mirror-plane fit converges to ~1e-6 rad).
    recovered = frame.points_to_body(file_points)
    reference = detect_frame(body_points).points_to_body(body_points)
    assert np.abs(recovered - reference).max() < 0.02
    # And back to the file's own coordinates exactly.
    assert np.allclose(frame.points_to_file(recovered), file_points, atol=1e-9)


def test_sagittal_plane_is_found_not_assumed(body_points):
    shifted = body_points + np.array([63.0, 0.0, 0.0])
    frame = detect_frame(shifted @ rotation_z(-8.0).T)
    point, normal = frame.sagittal_plane_in_file()
    expected_normal = rotation_z(-8.0) @ np.array([1.0, 0.0, 0.0])
    assert abs(abs(normal @ expected_normal) - 1.0) < 1e-6
    # The plane passes 63 mm (rotated) off the original sagittal plane.
    original = detect_frame(body_points)
    offset = (point - rotation_z(-8.0) @ original.points_to_file(np.zeros((1, 3)))[0]) @ expected_normal
    assert offset == pytest.approx(63.0, abs=1e-6)


def test_overrides_win(body_points):
    frame = detect_frame(body_points / 10.0, unit="mm", up="+Z", front="+Y")
    assert (frame.unit, frame.up_axis, frame.front_axis) == ("mm", "+Z", "+Y")
    assert not frame.unit_detected and not frame.up_detected and not frame.front_detected


def test_unit_from_stature():
    assert detect_unit(1630.0) == "mm"
    assert detect_unit(163.0) == "cm"
    assert detect_unit(1.63) == "m"
    assert detect_unit(64.2) == "inch"
    assert detect_unit(16300.0) is None


def test_unreadable_unit_is_a_clear_error(body_points):
    with pytest.raises(ScanError, match="cannot tell the unit"):
        detect_frame(body_points * 20.0, source="giant.xyz")
