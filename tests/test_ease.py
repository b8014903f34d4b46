"""Wearing ease on the surface (core/ease.py): exact on shapes whose offsets are known."""

import numpy as np
import pytest

from MTMWorkbench.core.ease import EASE_NAMES, ease_displacement, girth_offset, parse_ease, section_normals
from MTMWorkbench.errors import MTMError

LEVELS = {"hip": 800.0, "waist": 1000.0, "bust": 1200.0, "armpit": 1250.0, "neck": 1400.0}


def ellipse_stack(a=150.0, b=100.0, m=256, heights=np.arange(700.0, 1501.0, 10.0)):
    """Elliptic sections, sample 0 at the back centre (-Y), counter-clockwise from above."""
    t = -0.5 * np.pi + np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    ring = np.c_[a * np.cos(t), b * np.sin(t)]
    return heights, np.array([np.c_[ring, np.full(m, z)] for z in heights])


def perimeter(xy):
    return float(np.linalg.norm(xy - np.roll(xy, -1, axis=0), axis=1).sum())


def test_an_offset_section_gains_exactly_its_girth_ease():
    heights, sections = ellipse_stack()
    ease = dict.fromkeys(EASE_NAMES, 0.0) | {"bust": 80.0, "waist": 30.0, "hip": 50.0, "neck": 10.0}
    for z, meant in ((1200.0, 80.0), (1000.0, 30.0), (800.0, 50.0), (1100.0, 55.0), (1230.0, 80.0)):
        ring = sections[np.searchsorted(heights, z)].copy()
        moved = ring + ease_displacement(ring, heights, sections, LEVELS, {}, ease)
        assert perimeter(moved[:, :2]) - perimeter(ring[:, :2]) == pytest.approx(meant, abs=0.05), z
        assert np.allclose(moved[:, 2], z)


def test_normals_are_outward_and_vary_smoothly_along_the_outline():
    heights, sections = ellipse_stack()
    t = np.linspace(0.0, 2 * np.pi, 2000, endpoint=False)
    points = np.c_[150.0 * np.cos(t), 100.0 * np.sin(t), np.full(len(t), 1003.0)]
    n = section_normals(points, heights, sections)
    exact = np.c_[np.cos(t) / 150.0, np.sin(t) / 100.0]
    exact /= np.linalg.norm(exact, axis=1, keepdims=True)
    assert np.abs(n[:, :2] - exact).max() < 2e-3
    # neighbours 0.3 mm apart turn by no more than the ellipse itself does over 0.3 mm
    assert np.abs(np.diff(n[:, :2], axis=0)).max() < 2e-2


def test_across_back_stands_the_back_off_and_armhole_depth_lowers_the_underarm():
    heights, sections = ellipse_stack()
    landmarks = {"SXP": np.array([150.0, 0.0, 1250.0]), "SWP": np.array([150.0, 0.0, 1000.0]),
                 "BAP": np.array([140.0, -40.0, 1300.0]), "SNP": np.array([60.0, -20.0, 1400.0])}
    ease = dict.fromkeys(EASE_NAMES, 0.0) | {"across_back": 10.0}
    back, front = np.array([[0.0, -100.0, 1300.0]]), np.array([[0.0, 100.0, 1300.0]])
    assert ease_displacement(back, heights, sections, LEVELS, landmarks, ease)[0] == pytest.approx(
        [0.0, -10.0 / np.pi, 0.0], abs=1e-6)
    assert ease_displacement(front, heights, sections, LEVELS, landmarks, ease)[0] == pytest.approx([0, 0, 0])
    ease["armhole_depth"] = 20.0
    at_armpit = ease_displacement(landmarks["SXP"][None], heights, sections, LEVELS, landmarks, ease)[0]
    assert at_armpit[2] == pytest.approx(-20.0)
    far = ease_displacement(np.array([[0.0, 100.0, 1000.0]]), heights, sections, LEVELS, landmarks, ease)[0]
    assert np.abs(far).max() < 1e-6


def test_girth_offset_holds_the_bust_up_to_the_armpit_and_the_ends():
    ease = {"bust": 80.0, "waist": 30.0, "hip": 50.0, "neck": 10.0}
    assert girth_offset(np.array([1240.0, 1325.0, 1500.0, 600.0]), LEVELS, ease) == pytest.approx(
        np.array([80.0, 45.0, 10.0, 50.0]) / (2 * np.pi))


def test_ease_options():
    default = {"bust": 80.0, "waist": 30.0}
    assert parse_ease(None, default)["bust"] == 80.0 and parse_ease(None, default)["hip"] == 0.0
    assert parse_ease(["bust=60", "across-back=12"], default) | {} == dict.fromkeys(EASE_NAMES, 0.0) | {
        "bust": 60.0, "waist": 30.0, "across_back": 12.0}
    assert set(parse_ease(["none"], default).values()) == {0.0}
    assert parse_ease(["none", "waist=5"], default)["waist"] == 5.0
    for bad, why in (("chest=50", "unknown ease 'chest'"), ("bust=-5", "0 or more"), ("bust=abc", "number"),
                     ("bust=nan", "number")):
        with pytest.raises(MTMError, match=why):
            parse_ease([bad], default)


def test_lowering_the_underarm_leaves_the_girths_as_they_were():
    # The lowering tilts each level round the armpit (20 mm at SXP, gone 100 mm away),
    # which would lengthen it by 2-3 mm; the girth stand-off takes that back.
    heights, sections = ellipse_stack()
    landmarks = {"SXP": np.array([150.0, 0.0, 1250.0])}
    ease = dict.fromkeys(EASE_NAMES, 0.0) | {"armhole_depth": 20.0}
    for z in (1200.0, 1230.0, 1250.0, 1280.0):
        ring = sections[np.searchsorted(heights, z)].copy()
        moved = ring + ease_displacement(ring, heights, sections, LEVELS, landmarks, ease)
        tilted = ring.copy()
        tilted[:, 2] = moved[:, 2]
        assert perimeter(tilted) - perimeter(ring) > 1.0, z  # what the lowering alone adds
        assert perimeter(moved) == pytest.approx(perimeter(ring), abs=0.1), z
