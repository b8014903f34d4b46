"""Seam allowance per stretch: cut lines known in closed form (mm)."""

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from MTMWorkbench.pattern.allowance import MITRE_LIMIT, edge_allowances, grow_by_edges
from MTMWorkbench.pattern.piece import cut_line
from tests.test_pattern_piece import FLAT_GRAIN, GRID_CORNERS, rectangle, rectangle_piece

RECTANGLE = Polygon([(0, 0), (200, 0), (200, 100), (0, 100)])  # counter-clockwise


def test_a_rectangle_grows_by_each_sides_own_allowance_with_mitred_corners():
    bottom, right, top, left = 15.0, 6.0, 20.0, 12.0
    grown = grow_by_edges(RECTANGLE, [bottom, right, top, left])
    # unequal allowances at a right angle mitre into the grown rectangle's corner
    assert grown.equals(Polygon([(-left, -bottom), (200 + right, -bottom), (200 + right, 100 + top),
                                 (-left, 100 + top)]))


def test_where_the_allowance_steps_on_a_straight_line_it_is_squared_off():
    net = Polygon([(0, 0), (100, 0), (200, 0), (200, 100), (0, 100)])  # (100, 0) splits the bottom
    grown = grow_by_edges(net, [6.0, 15.0, 0.0, 0.0, 0.0])
    assert grown.area == pytest.approx(200 * 100 + 100 * 6 + 100 * 15, rel=1e-12)
    assert grown.contains(Point(150, -14.9)) and not grown.contains(Point(50, -6.1))


def test_where_a_narrow_allowance_meets_a_wide_one_at_a_shallow_corner_it_steps_down_the_cap():
    # a 40 degree turn at (100, 0): 12 mm along the bottom, 6 mm up the slope (an armhole
    # meeting a panel seam). The 6 mm line crosses the 12 mm line behind the corner, so the
    # gap is filled up to the 6 mm line and the 12 mm strip ends in a step, never at the net.
    turn = np.radians(40.0)
    corner, along = np.array([100.0, 0.0]), np.array([np.cos(turn), np.sin(turn)])
    top = corner + 80 * along  # the net then turns square there and at (0, 0): no mitre at either
    net = Polygon([(0, 0), tuple(corner), tuple(top), (0, top[1] + top[0] / np.tan(turn))])
    grown = grow_by_edges(net, [12.0, 6.0, 0.0, 0.0])
    assert grown.geom_type == "Polygon" and not grown.interiors
    assert grown.exterior.distance(Point(corner)) == pytest.approx(6.0, rel=1e-9)
    normal_out = np.array([along[1], -along[0]])
    # the step: down the bottom strip's end cap (x = 100) from -12 to where the 6 mm line meets it
    step = 6.0 / np.cos(turn)
    assert grown.contains(Point(100.0 - 1e-6, -12.0 + 1e-6)) and grown.contains(Point(100.0 + 1e-6, -step + 1e-3))
    assert not grown.contains(Point(*(corner + 6.0001 * normal_out)))
    assert grown.area == pytest.approx(net.area + 100 * 12 + 80 * 6 + 0.5 * 6.0 * 6.0 * np.tan(turn), rel=1e-9)


def test_a_sharp_corner_is_squared_off_within_the_mitre_limit():
    net = Polygon([(0, 0), (200, 0), (0, 30)])  # about 8.5 degrees at (200, 0)
    grown = grow_by_edges(net, [10.0, 10.0, 10.0])
    tip = np.array([200.0, 0.0])
    bisector = sum((tip - q) / np.linalg.norm(tip - q) for q in (np.zeros(2), np.array([0.0, 30.0])))
    bisector /= np.linalg.norm(bisector)
    reach = max((np.array(p) - tip) @ bisector for p in grown.exterior.coords)
    assert reach == pytest.approx(MITRE_LIMIT * 10.0, rel=1e-9)  # the tip is cut square at the limit
    # equal allowances: the same outline as shapely's mitred buffer with that mitre limit
    uniform = net.buffer(10.0, join_style=2, mitre_limit=MITRE_LIMIT)
    assert grown.symmetric_difference(uniform).area < 1e-6 * uniform.area


def test_equal_allowances_give_the_uniform_cut_line():
    uniform = cut_line("test", RECTANGLE, 10.0)
    per_edge = cut_line("test", RECTANGLE, 0.0, edge_allowance=[10.0] * 4)
    assert Polygon(per_edge).equals(Polygon(uniform))


def test_each_edge_takes_the_allowance_of_the_stretch_nearest_it():
    net = np.array([(0, 0), (100, 0), (200, 0), (200, 100), (0, 100)], float)
    stretches = {"A-B": net[[0, 1]], "B-C": net[[1, 2, 3]], "C-D": net[[3, 4]], "A-D": net[[4, 0]]}
    got = edge_allowances(net, stretches, {"A-B": 6.0, "B-C": 15.0, "C-D": 20.0, "A-D": 0.0})
    assert got.tolist() == [6.0, 15.0, 15.0, 20.0, 0.0]


def test_a_piece_gets_each_stretchs_own_allowance_and_none_on_the_fold():
    allowances = {"A-B": 20.0, "B-C": 15.0, "C-D": 6.0}  # hem, side, neck; A-D on the fold
    piece = rectangle_piece(fold="A-D", allowances=allowances, seam_allowance=10.0)
    assert piece.allowances == {**allowances, "A-D": 0.0}
    # the 100 x 50 net grows right by 15, down by 20, up by 6; the fold side stays on x = 0
    np.testing.assert_allclose(piece.cut.min(axis=0), [0.0, -20.0], atol=1e-9)
    np.testing.assert_allclose(piece.cut.max(axis=0), [115.0, 56.0], atol=1e-9)
    assert Polygon(piece.cut).area == pytest.approx(115.0 * 76.0, rel=1e-12)
    # a copy moved by the layout keeps them
    assert piece.transformed(np.eye(2), (5.0, 5.0)).allowances == piece.allowances


def test_a_stretch_the_allowances_do_not_name_gets_the_pieces_allowance():
    piece = rectangle_piece(allowances={"A-B": 20.0}, seam_allowance=10.0)
    np.testing.assert_allclose(piece.cut.min(axis=0), [-10.0, -20.0], atol=1e-9)
    np.testing.assert_allclose(piece.cut.max(axis=0), [110.0, 60.0], atol=1e-9)


def test_a_negative_allowance_is_refused():
    uv, triangles, vertices, paths = rectangle()
    from MTMWorkbench.pattern.piece import pattern_piece

    with pytest.raises(ValueError, match="A-B"):
        pattern_piece("rect", uv, triangles, paths, GRID_CORNERS, vertices_3d=vertices, grain_3d=FLAT_GRAIN,
                      allowances={"A-B": -1.0})


def test_the_command_lines_seam_allowance():
    from MTMWorkbench.cli.run import parse_seam_allowance
    from MTMWorkbench.core.schemes import SEAM_CLASSES
    from MTMWorkbench.errors import MTMError

    assert parse_seam_allowance(None) is None  # by class
    assert parse_seam_allowance(["0"]) == 0.0  # the net prototype
    assert parse_seam_allowance(["neck=5", "side=18"]) == {"neck": 5.0, "side": 18.0}
    assert parse_seam_allowance(["8", "hem=30"]) == {**{c: 8.0 for c in SEAM_CLASSES}, "hem": 30.0}
    # a pattern maker's names for two classes: a princess line is a panel seam, a waist seam the hem
    assert parse_seam_allowance(["princess=10", "Waist=25"]) == {"panel": 10.0, "hem": 25.0}
    for bad, message in ((["nek=6"], "unknown seam class 'nek'"), (["-5"], "0 or more"), (["neck=x"], "CLASS=MM")):
        with pytest.raises(MTMError, match=message):
            parse_seam_allowance(bad)


@pytest.mark.parametrize("tilt", [0.0, 1e-3, -1e-3])
def test_a_fold_corner_on_a_straight_run_of_the_cut_line_is_one_of_its_vertices(tilt):
    """The neck meets the centre-back fold square (p13's scheme B back, flattened): the neck's
    allowance strip ends along the fold line, the union of the strips runs straight on through
    the fold's corner and drops it; the cut line must still start there, exactly."""
    fold = np.array([[0.0, 100.0], [0.0, 50.0], [0.0, 0.0]])  # the fold, counter-clockwise: downwards
    net = Polygon([(0, 100), (0, 50), (0, 0), (80, 0), (80, 100), (40, 100.0), (6.45, 100.0 - tilt)])
    allowances = [0.0, 0.0, 20.0, 12.0, 6.0, 6.0, 6.0]  # per edge, from each vertex on
    cut = cut_line("back-centre", net, 0.0, fold, allowances)
    assert np.array_equal(cut[0], fold[0])
    assert any(np.array_equal(p, fold[-1]) for p in cut)
    assert Polygon(cut).contains(net.buffer(-1e-6)) and Polygon(cut).is_valid
    # the neck's allowance reaches 6 mm above the fold's top, the hem's 20 mm below it
    assert np.isclose(cut[:, 1].max(), 106.0, atol=0.01) and np.isclose(cut[:, 1].min(), -20.0)


def test_a_flattened_back_whose_cut_line_ran_straight_through_its_fold_corner():
    """The piece that stopped p13's scheme B: its cut line passed through the fold's top corner
    between two vertices; it must start there, and hold the fold's bottom corner too."""
    import json
    import pathlib

    data = json.loads((pathlib.Path(__file__).parent / "data" / "fold_corner_on_a_straight_cut.json").read_text())
    net, fold = Polygon(data["net"]), np.array(data["fold"])
    cut = cut_line("back-centre", net, 0.0, fold, data["edge_allowances"])
    assert np.array_equal(cut[0], fold[0])
    assert any(np.array_equal(p, fold[-1]) for p in cut)
    assert Polygon(cut).is_valid and Polygon(cut).buffer(1e-6).contains(net)
    assert (np.linalg.norm(np.diff(np.vstack([cut, cut[:1]]), axis=0), axis=1) > 0).all()  # no vertex twice
