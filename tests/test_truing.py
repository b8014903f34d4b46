"""Trued seams (pattern/truing.py) on two hand-drawn pieces of scheme A."""

import numpy as np
import pytest
from shapely.geometry import Polygon

from MTMWorkbench.core.schemes import load_scheme, stretch_name
from MTMWorkbench.pattern.fit import outline_angle
from MTMWorkbench.pattern.piece import cut_line
from MTMWorkbench.pattern.truing import true_pattern, turned
from MTMWorkbench.pattern.types import Notch, PatternPiece

FRONT = {"FNP": (0, 500), "FWP": (0, 0), "SWP": (220, 0), "SXP": (225, 250), "FAP": (180, 330), "SP": (200, 430),
         "SNP": (70, 480)}
BACK = {"BNP": (0, 480), "SNP": (-70, 490), "SP": (-200, 440), "BAP": (-190, 330), "SXP": (-225, 250),
        "SWP": (-220, 0), "BWP": (0, 0)}


def drawn_piece(name, corners, fold, allowance=10.0):
    """A piece with straight stretches sampled every 2 mm, counter-clockwise in the given order."""
    names = list(corners)
    stretches, net = {}, []
    for a, b in zip(names, names[1:] + names[:1]):
        p, q = np.array(corners[a], float), np.array(corners[b], float)
        n = max(2, int(np.linalg.norm(q - p) / 2.0))
        points = p + np.linspace(0.0, 1.0, n + 1)[:, None] * (q - p)
        stretches[stretch_name(a, b)] = points
        net.extend(points[:-1])
    net = np.array(net)
    assert Polygon(net).exterior.is_ccw
    fold_name = stretch_name(*fold)
    cut = cut_line(name, Polygon(net), allowance, stretches[fold_name])
    landmarks = {k: np.array(v, float) for k, v in corners.items()}
    notches = [Notch(landmarks["SP"], np.array([0.0, 1.0]), "SP")] if "SP" in landmarks else []
    return PatternPiece(name=name, net=net, cut=cut, seam_allowance=allowance, stretches=stretches,
                        landmarks=landmarks, notches=notches, fold=fold_name, cut_count=1)


def sewn(pieces, corner, names):
    by = {p.name: p for p in pieces}
    angles = [outline_angle(by[n].net, by[n].landmarks[corner]) for n in names]
    return 2 * angles[0] if len(names) == 1 else sum(angles)


@pytest.fixture
def pieces():
    return [drawn_piece("front", FRONT, ("FNP", "FWP")), drawn_piece("back", BACK, ("BNP", "BWP"))]


def test_every_seam_and_fold_end_runs_on_at_180_degrees(pieces):
    before = {at: sewn(pieces, at, names) for at, names in (("SNP", ["front", "back"]), ("SP", ["front", "back"]),
                                                            ("SXP", ["front", "back"]), ("FNP", ["front"]),
                                                            ("BWP", ["back"]))}
    assert max(abs(a - 180) for a in before.values()) > 20  # drawn far off
    trued, truings = true_pattern(pieces, load_scheme("A"))
    for at, names in (("SNP", ["front", "back"]), ("SP", ["front", "back"]), ("SXP", ["front", "back"]),
                      ("SWP", ["front", "back"]), ("FNP", ["front"]), ("FWP", ["front"]), ("BNP", ["back"]),
                      ("BWP", ["back"])):
        assert sewn(trued, at, names) == pytest.approx(180.0, abs=1.0), at
    assert {(t.piece, t.at) for t in truings} >= {("front", "SNP"), ("back", "SNP"), ("front", "FNP")}


def test_seams_folds_and_corners_do_not_move_and_the_cut_line_follows(pieces):
    scheme = load_scheme("A")
    trued, _ = true_pattern(pieces, scheme)
    fixed = {"SNP-SP", "SWP-SXP", "FNP-FWP", "BNP-BWP"}
    for old, new in zip(pieces, trued):
        for name, points in old.stretches.items():
            if name in fixed:
                assert np.array_equal(new.stretches[name], points), (old.name, name)
            else:  # a free line keeps its ends and its far middle
                assert np.array_equal(new.stretches[name][[0, -1]], points[[0, -1]])
        for k, v in old.landmarks.items():
            assert np.array_equal(new.landmarks[k], v)
        net = Polygon(new.net)
        assert net.is_valid and net.exterior.is_ccw
        grown = Polygon(new.cut)
        assert grown.contains(net) and grown.area > net.area
        assert new.notches[0].point == pytest.approx(old.notches[0].point)
        # a corner's notch stays square to the seam it marks, not the corner's bisector
        assert new.notches[0].direction == pytest.approx(old.notches[0].direction)


def test_a_turned_line_leaves_its_corner_at_the_turn_and_rejoins_itself():
    line = np.c_[np.linspace(0.0, 200.0, 401), np.zeros(401)]
    new = turned(line, 30.0)
    start = new[5] - new[0]  # 2.5 mm along: inside the rigid hold
    assert np.degrees(np.arctan2(start[1], start[0])) == pytest.approx(30.0, abs=1e-6)
    assert np.array_equal(new[200:], line[200:])  # 40 mm blend, then the line as it was
    assert np.all(np.linalg.norm(np.diff(new, axis=0), axis=1) > 0.0)


B_PIECES = {
    "front-centre": {"FNP": (0, 500), "FWP": (0, 0), "P2": (100, 0), "BP": (90, 250), "P1": (110, 470),
                     "SNP": (70, 480)},
    "front-side": {"P1": (110, 470), "BP": (90, 250), "P2": (100, 0), "SWP": (220, 0), "SXP": (225, 250),
                   "FAP": (180, 330), "SP": (200, 465)},
    "back-centre": {"BNP": (0, 480), "SNP": (-70, 490), "P1": (-110, 480), "SBP": (-105, 300), "P3": (-100, 0),
                    "BWP": (0, 0)},
    "back-side": {"P1": (-110, 480), "SP": (-200, 440), "BAP": (-190, 330), "SXP": (-225, 250),
                  "SWP": (-220, 0), "P3": (-100, 0), "SBP": (-105, 300)},
}
B_FOLDS = {"front-centre": ("FNP", "FWP"), "back-centre": ("BNP", "BWP")}


def b_piece(name):
    corners = B_PIECES[name]
    piece = drawn_piece(name, corners, B_FOLDS.get(name, tuple(corners)[:2]))
    if name not in B_FOLDS:  # a piece of its own, cut in pairs
        piece = PatternPiece(name=name, net=piece.net, cut=cut_line(name, Polygon(piece.net), 10.0),
                             seam_allowance=10.0, stretches=piece.stretches, landmarks=piece.landmarks, notches=[],
                             fold=None, cut_count=2)
    return piece


def test_where_four_pieces_meet_the_crossing_seams_turn_and_keep_their_sides_alike():
    """Scheme B's P1: the princess seams cross the shoulder seam. Every line there is a
    seam, so none is free: the seam across each junction turns, both its sides together.
    The four angles are drawn to add up to 360 degrees (a flat neighbourhood), the princess
    lines 20 degrees out of line across the shoulder, the shoulder line 10 degrees bent."""
    pieces = [b_piece(name) for name in B_PIECES]
    at_p1 = (["front-centre", "back-centre"], ["front-side", "back-side"], ["front-centre", "front-side"],
             ["back-centre", "back-side"])
    assert max(abs(sewn(pieces, "P1", names) - 180.0) for names in at_p1) > 10.0  # drawn off
    half = 0.5 * (sewn(pieces, "P1", at_p1[0]) + sewn(pieces, "P1", at_p1[1]))
    assert half == pytest.approx(180.0, abs=1.0)
    trued, truings = true_pattern(pieces, load_scheme("B"))
    for names in at_p1:  # each pair across from another shares what the four angles leave
        assert sewn(trued, "P1", names) == pytest.approx(half, abs=0.5), names
    by = {p.name: p for p in trued}
    old = {p.name: p for p in pieces}

    def length(piece, names):
        return sum(float(np.linalg.norm(np.diff(piece.stretches[s], axis=0), axis=1).sum()) for s in names)

    for seam in load_scheme("B").seams:  # both sides of a seam change alike, and little
        change = [length(by[side.piece], side.stretches) - length(old[side.piece], side.stretches)
                  for side in seam.sides]
        assert change[0] == pytest.approx(change[1], abs=0.02) and abs(change[0]) < 0.5, seam.name
        for side in seam.sides:  # every stretch keeps its two ends
            for s in side.stretches:
                assert np.array_equal(by[side.piece].stretches[s][[0, -1]], old[side.piece].stretches[s][[0, -1]])
    assert {(t.piece, t.line) for t in truings if t.at == "P1"} == {
        ("front-centre", stretch_name("BP", "P1")), ("front-side", stretch_name("BP", "P1")),
        ("back-centre", stretch_name("P1", "SBP")), ("back-side", stretch_name("P1", "SBP")),
        ("front-centre", stretch_name("P1", "SNP")), ("back-centre", stretch_name("P1", "SNP")),
        ("front-side", stretch_name("P1", "SP")), ("back-side", stretch_name("P1", "SP"))}
