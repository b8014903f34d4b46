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
    notches = [Notch(landmarks["SP"], np.array([0.0, 1.0]), "SP")]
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
