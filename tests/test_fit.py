"""Fit measures of a pattern (pattern/fit.py) on exact shapes."""

import numpy as np
import pytest

from MTMWorkbench.pattern.fit import grain_angle, junction_angle, level_lengths, outline_angle


def cylinder_strip(radius=100.0, height=200.0, columns=40, rows=10, turns=0.5):
    """A half cylinder (axis z) meshed on a grid, and its exact development (u = arc, v = z)."""
    angles = np.linspace(0.0, turns * 2.0 * np.pi, columns + 1)
    heights = np.linspace(0.0, height, rows + 1)
    a, z = np.meshgrid(angles, heights, indexing="ij")
    vertices = np.column_stack([radius * np.cos(a).ravel(), radius * np.sin(a).ravel(), z.ravel()])
    uv = np.column_stack([(radius * a).ravel(), z.ravel()])
    index = np.arange(len(vertices)).reshape(columns + 1, rows + 1)
    triangles = []
    for i in range(columns):
        for j in range(rows):
            p, q, r, s = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
            triangles += [(p, q, r), (p, r, s)]
    return vertices, np.array(triangles), uv


def test_a_level_across_a_developed_half_cylinder_has_the_chord_length_in_3d_and_2d():
    vertices, triangles, uv = cylinder_strip()
    columns = 40
    chord_sum = 2 * 100.0 * np.sin(np.pi / columns / 2) * columns  # the mesh's polygon: 40 chords
    for height in (37.3, 100.0, 200.0):  # between rows, on a row of vertices, along the top edge
        length_3d, length_2d = level_lengths(vertices, triangles, uv, height)
        assert length_3d == pytest.approx(chord_sum, rel=1e-12)
        assert length_2d == pytest.approx(np.pi * 100.0, rel=1e-12)  # the development: arc lengths
    assert level_lengths(vertices, triangles, uv, 250.0) == (0.0, 0.0)
    # Along the bottom edge no triangle lies below the level: a level there is taken inside.
    assert level_lengths(vertices, triangles, uv, 0.0) == (0.0, 0.0)


def test_a_stretched_pattern_shows_in_the_2d_length_only():
    vertices, triangles, uv = cylinder_strip()
    length_3d, length_2d = level_lengths(vertices, triangles, uv * [1.01, 1.0], 50.0)
    assert length_2d == pytest.approx(1.01 * np.pi * 100.0, rel=1e-12)
    assert length_3d == pytest.approx(level_lengths(vertices, triangles, uv, 50.0)[0], rel=1e-12)


def square(side=100.0, n=50):
    t = np.linspace(0.0, side, n, endpoint=False)
    return np.vstack([np.column_stack([t, 0 * t]), np.column_stack([side + 0 * t, t]),
                      np.column_stack([side - t, side + 0 * t]), np.column_stack([0 * t, side - t])])


def test_outline_angles_of_a_square_a_straight_run_and_a_notch():
    outline = square()
    assert outline_angle(outline, (0.0, 0.0)) == pytest.approx(90.0)
    assert outline_angle(outline, (50.0, 0.0)) == pytest.approx(180.0)
    # An L shape: its inner corner at (50, 50) is a reflex angle of 270 degrees.
    ell = np.array([(0, 0), (100, 0), (100, 50), (50, 50), (50, 100), (0, 100)], dtype=float)
    assert outline_angle(ell, (50.0, 50.0), reach=10.0) == pytest.approx(270.0)
    assert outline_angle(ell, (100.0, 50.0), reach=10.0) == pytest.approx(90.0)


def test_two_squares_sewn_side_by_side_run_on_at_180_degrees():
    assert junction_angle(90.0, 90.0) == 180.0
    assert junction_angle(88.0) == 176.0  # a piece cut on the fold meets its mirror twin


def test_grain_angle_of_a_seam():
    assert grain_angle([[0, 0], [0, 100]], [[10, 0], [10, 50], [10, 200]]) == pytest.approx(0.0)
    assert grain_angle([[0, 0], [0, 100]], [[0, 0], [100, 100]]) == pytest.approx(45.0)
    assert grain_angle([0.0, 1.0], [[0, 100], [0, 0]]) == pytest.approx(0.0)  # either way along
    assert grain_angle([0.0, 1.0], [[0, 0], [100, 0]]) == pytest.approx(90.0)


def test_a_side_seam_split_by_an_open_dart_is_checked_on_its_longer_part():
    """A front whose side seam runs on the grain below an open side bust dart and turns
    with the dart above it: on the grain, not the chord across the dart's mouth."""
    from types import SimpleNamespace

    from MTMWorkbench.core.schemes import load_scheme, stretch_name
    from MTMWorkbench.pattern.fit import seam_chord

    scheme = load_scheme("A")
    seam = next(s for s in scheme.seams if set((s.start, s.end)) == {"SXP", "SWP"})
    dart = next(d for d in scheme.darts if d.name == "bust")
    m1, _, m2 = dart.corners
    turn = np.radians(40.0)  # the part above the mouth turned by the dart's opening
    below = np.array([[200.0, 0.0], [200.0, 100.0]])  # SWP up to the mouth, on the grain
    above = np.array([[195.0, 105.0], [195.0 + 80.0 * np.sin(turn), 105.0 + 80.0 * np.cos(turn)]])
    front = SimpleNamespace(name="front", grain=np.array([[0.0, 0.0], [0.0, 1.0]]),
                            landmarks={"SWP": below[0], "SXP": above[-1], m1: below[-1], m2: above[0]},
                            stretches={stretch_name("SWP", m1): below, stretch_name(m2, "SXP"): above})
    assert grain_angle(front.grain, seam_chord(scheme, front, seam)) == pytest.approx(0.0, abs=1e-9)
    across = np.array([front.landmarks[seam.start], front.landmarks[seam.end]])
    assert grain_angle(front.grain, across) > 10.0  # what the chord across the open dart said
    # without the dart's parts the seam is one stretch: its own chord
    whole = SimpleNamespace(name="front", grain=front.grain, landmarks={"SWP": below[0], "SXP": above[-1]},
                            stretches={stretch_name("SWP", "SXP"): np.vstack([below, above])})
    assert np.array_equal(seam_chord(scheme, whole, seam), across)
