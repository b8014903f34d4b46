"""Notches: square to the seam they mark, doubled on a back piece (mm, exact)."""

import numpy as np
import pytest

from MTMWorkbench.pattern.notches import DOUBLE_NOTCH_GAP, NOTCH_DEPTH, drawn_notches, notch_segment
from tests.test_pattern_piece import rectangle_piece

# The 100 x 50 rectangle of test_pattern_piece: A (0, 0), B (100, 0), C (100, 50), D (0, 50).


def test_a_corner_notch_is_square_to_the_seam_from_the_end_of_its_allowance():
    piece = rectangle_piece(notch_points=["B"], seams={"A-B"}, seam_allowance=10.0)
    (notch,) = piece.notches
    np.testing.assert_allclose(notch.direction, [0.0, -1.0], atol=1e-12)
    # not from the mitre's point (110, -10): from where the seam's allowance edge ends
    np.testing.assert_allclose(notch_segment(piece, notch), [(100.0, -10.0), (100.0, -10.0 + NOTCH_DEPTH)],
                               atol=1e-9)


def test_where_two_seams_end_at_a_corner_each_gets_its_notch():
    piece = rectangle_piece(notch_points=["B"], seams={"A-B", "B-C"}, allowances={"A-B": 15.0, "B-C": 6.0})
    segments = sorted(np.round(notch_segment(piece, n), 9).tolist() for n in piece.notches)
    assert segments == [[[100.0, -15.0], [100.0, -15.0 + NOTCH_DEPTH]], [[106.0, 0.0], [106.0 - NOTCH_DEPTH, 0.0]]]


def test_without_seams_a_corner_notch_bisects_the_corner():
    piece = rectangle_piece(notch_points=["B"])
    (notch,) = piece.notches
    np.testing.assert_allclose(notch.direction, np.array([1.0, -1.0]) / np.sqrt(2.0), atol=1e-12)


def test_a_back_pieces_notches_are_double():
    single = rectangle_piece(notch_points=[("mid", np.array([50.0, 0.0, 0.0]))])
    double = rectangle_piece(notch_points=[("mid", np.array([50.0, 0.0, 0.0]))], double_notches=True)
    (one,) = single.notches
    assert len(double.notches) == 1 and double.double_notches  # one mark, drawn as two
    first, second = drawn_notches(double)
    assert first.name == second.name == "mid"
    np.testing.assert_allclose([first.point, second.point], [(50.0 - DOUBLE_NOTCH_GAP / 2, 0.0),
                                                             (50.0 + DOUBLE_NOTCH_GAP / 2, 0.0)], atol=1e-9)
    for notch in (first, second):
        np.testing.assert_allclose(notch.direction, one.direction, atol=1e-12)
    assert np.linalg.norm(second.point - first.point) == pytest.approx(DOUBLE_NOTCH_GAP)


def test_a_seam_ends_double_notch_stays_on_its_seams_line():
    # at corner B the net line turns: the pair straddles the seam end along the seam A-B,
    # both square to it, and neither bends round the corner onto B-C
    piece = rectangle_piece(notch_points=["B"], seams={"A-B"}, seam_allowance=10.0, double_notches=True)
    first, second = drawn_notches(piece)
    np.testing.assert_allclose(sorted(n.point[0] for n in (first, second)),
                               [100.0 - DOUBLE_NOTCH_GAP / 2, 100.0 + DOUBLE_NOTCH_GAP / 2], atol=1e-9)
    segments = sorted(np.round(notch_segment(piece, n), 9).tolist() for n in (first, second))
    assert segments == [[[100.0 - DOUBLE_NOTCH_GAP / 2, -10.0], [100.0 - DOUBLE_NOTCH_GAP / 2, -10.0 + NOTCH_DEPTH]],
                        [[100.0 + DOUBLE_NOTCH_GAP / 2, -10.0], [100.0 + DOUBLE_NOTCH_GAP / 2, -10.0 + NOTCH_DEPTH]]]


def test_the_bust_point_inside_a_piece_is_drilled_and_on_its_seam_notched():
    inside = rectangle_piece(notch_points=[("BP", np.array([40.0, 20.0, 0.0])), ("X", np.array([60.0, 30.0, 0.0]))])
    np.testing.assert_allclose(inside.drill_holes, [(40.0, 20.0)], atol=1e-9)  # X is no drilled landmark
    assert inside.notches == []
    on_seam = rectangle_piece(notch_points=[("BP", np.array([40.0, 0.0, 0.0]))])
    assert len(on_seam.drill_holes) == 0 and [n.name for n in on_seam.notches] == ["BP"]


def test_a_dart_ending_on_the_bust_point_shares_its_drill_hole():
    from MTMWorkbench.pattern.piece import DRILL_MERGE_MM, _distinct

    holes = _distinct([np.array([40.0, 20.0]), np.array([40.0 + 0.5 * DRILL_MERGE_MM, 20.0]), np.array([45.0, 20.0])])
    np.testing.assert_allclose(holes, [(40.0, 20.0), (45.0, 20.0)])
    assert _distinct([]).shape == (0, 2)
