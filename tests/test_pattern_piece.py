"""Pattern pieces from flat meshes, and their layout (real geometry, mm)."""

import itertools

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from MTMWorkbench.core.flattening import flatten
from MTMWorkbench.errors import GeometryError
from MTMWorkbench.pattern.layout import layout
from MTMWorkbench.pattern.piece import MITRE_LIMIT, pattern_piece
from tests.meshes import cylinder_patch, grid_triangles, plane_patch, subdivide_midpoint

GRID_CORNERS = ["A", "B", "C", "D"]
#: Grain of the meshes laid in z = 0 (the body's vertical +z is normal to them).
FLAT_GRAIN = (0.0, 1.0, 0.0)


def grid_paths(rows, cols):
    """Stretches of a (rows x cols) vertex grid: A (0, 0), B (w, 0), C (w, h), D (0, h).

    Two of them are given against the A -> B -> C -> D direction, as a mesher may.
    """
    return {"A-B": np.arange(cols),
            "B-C": np.arange(rows) * cols + cols - 1,
            "C-D": (rows - 1) * cols + np.arange(cols),  # D -> C
            "A-D": np.arange(rows) * cols}  # A -> D


def rectangle(width=100.0, height=50.0, cols=11, rows=6):
    """Flat grid mesh: uv (n, 2), triangles CCW, the same mesh in z = 0, stretches."""
    u, v = np.meshgrid(np.linspace(0, width, cols), np.linspace(0, height, rows))
    uv = np.stack([u.ravel(), v.ravel()], axis=1)
    vertices = np.column_stack([uv, np.zeros(len(uv))])
    return uv, grid_triangles(rows, cols), vertices, grid_paths(rows, cols)


def rectangle_piece(name="rect", **kwargs):
    uv, triangles, vertices, paths = rectangle()
    return pattern_piece(name, uv, triangles, paths, GRID_CORNERS, vertices_3d=vertices,
                         grain_3d=FLAT_GRAIN, **kwargs)


def triangle_mesh(corners_2d, levels=2):
    """A triangle split ``levels`` times at edge midpoints; stretches between its corners."""
    vertices = np.column_stack([np.asarray(corners_2d, float), np.zeros(3)])
    triangles = np.array([[0, 1, 2]])
    for _ in range(levels):
        vertices, triangles = subdivide_midpoint(vertices, triangles)
    uv = vertices[:, :2]
    paths = {}
    for (i, a), (j, b) in itertools.combinations(enumerate("PQR"), 2):
        p, q = uv[i], uv[j]
        side = q - p
        cross = side[0] * (uv[:, 1] - p[1]) - side[1] * (uv[:, 0] - p[0])
        on = np.flatnonzero(np.abs(cross) < 1e-9 * side @ side)
        paths[f"{a}-{b}"] = on[np.argsort((uv[on] - p) @ side)]
    return uv, triangles, vertices, paths


def polygon_area(points):
    return Polygon(points).area


def signed_area(points):
    x, y = np.asarray(points).T
    return 0.5 * (x @ np.roll(y, -1) - np.roll(x, -1) @ y)


def grain_direction(piece):
    along = piece.grain[1] - piece.grain[0]
    return along / np.linalg.norm(along)


# ------------------------------------------------------------------------- net line


@pytest.mark.parametrize("corners", [GRID_CORNERS, ["A", "D", "C", "B"], ["C", "D", "A", "B"]])
def test_net_of_a_rectangle_is_its_boundary_counter_clockwise(corners):
    uv, triangles, vertices, paths = rectangle()
    piece = pattern_piece("rect", uv, triangles, paths, corners, vertices_3d=vertices,
                          grain_3d=FLAT_GRAIN, seam_allowance=0.0)
    assert signed_area(piece.net) == pytest.approx(100.0 * 50.0, rel=1e-12)
    assert len(piece.net) == 2 * 10 + 2 * 5  # every boundary vertex once
    assert not np.allclose(piece.net[0], piece.net[-1])
    expected = {"A": (0, 0), "B": (100, 0), "C": (100, 50), "D": (0, 50)}
    assert set(piece.landmarks) == set(expected)
    for name, position in expected.items():
        np.testing.assert_allclose(piece.landmarks[name], position, atol=1e-12)
    np.testing.assert_array_equal(piece.net[0], expected[corners[0]])
    # Every stretch runs between its two corners along the net line.
    assert set(piece.stretches) == set(paths)
    for name, line in piece.stretches.items():
        ends = {tuple(line[0]), tuple(line[-1])}
        assert ends == {tuple(map(float, expected[c])) for c in name.split("-")}
    np.testing.assert_array_equal(piece.cut, piece.net)


def test_net_area_of_an_irregular_flat_mesh_is_exact():
    vertices, triangles = plane_patch(width=180.0, height=120.0, n=13, jitter=0.3)
    rows, cols = 9, 13
    assert len(vertices) == rows * cols
    piece = pattern_piece("patch", vertices[:, :2], triangles, grid_paths(rows, cols),
                          GRID_CORNERS, vertices_3d=vertices, grain_3d=FLAT_GRAIN,
                          seam_allowance=0.0)
    # The jitter keeps the outer rows and columns straight: the patch is a 180 x 120 box.
    assert signed_area(piece.net) == pytest.approx(180.0 * 120.0, rel=1e-12)


# --------------------------------------------------------------------- seam allowance


def test_mitred_seam_allowance_of_a_rectangle():
    piece = rectangle_piece(seam_allowance=10.0)
    assert piece.seam_allowance == 10.0
    assert polygon_area(piece.cut) == pytest.approx(120.0 * 70.0, rel=1e-12)
    assert signed_area(piece.cut) > 0
    np.testing.assert_allclose(piece.bounds(), (-10, -10, 110, 60), atol=1e-12)


def test_seam_allowance_of_an_acute_triangle_is_at_least_the_allowance_everywhere():
    corners = [(0.0, 0.0), (100.0, 0.0), (10.0, 30.0)]  # about 18 degrees at Q
    uv, triangles, vertices, paths = triangle_mesh(corners)
    piece = pattern_piece("tri", uv, triangles, paths, ["P", "Q", "R"], vertices_3d=vertices,
                          grain_3d=FLAT_GRAIN, seam_allowance=10.0)
    net, cut = Polygon(piece.net), Polygon(piece.cut)
    assert cut.is_valid and signed_area(piece.cut) > 0
    assert net.area == pytest.approx(100.0 * 30.0 / 2, rel=1e-12)
    assert cut.contains(net)
    assert net.exterior.distance(cut.exterior) >= 10.0 - 1e-9
    # The sharp corner Q is bevelled at the mitre limit along its bisector (a full mitre
    # at 18 degrees would reach 10 / sin 9 deg = 64 mm); the right angle at R is mitred.
    q, p, r = (np.array(c) for c in (corners[1], corners[0], corners[2]))
    bisector = -((p - q) / np.linalg.norm(p - q) + (r - q) / np.linalg.norm(r - q))
    bisector /= np.linalg.norm(bisector)
    assert np.max((piece.cut - q) @ bisector) == pytest.approx(MITRE_LIMIT * 10.0, rel=1e-9)
    half_angle = np.arccos((p - q) @ (r - q) / np.linalg.norm(p - q) / np.linalg.norm(r - q)) / 2
    assert not cut.contains(Point(q + bisector * 10.0 / np.sin(half_angle)))
    assert (r - p) @ (q - r) == 0.0
    mitre = r + 10.0 * (np.array([1, 3]) + np.array([-3, 1])) / np.sqrt(10)  # sides' normals
    assert np.linalg.norm(piece.cut - mitre, axis=1).min() < 1e-9


# -------------------------------------------------------------------------- grain


def strip(angle_deg=0.0, width=100.0, height=300.0):
    """A vertical 3D strip in the plane y = 0 (x across, z up), flat copy turned by angle."""
    uv, triangles, _, paths = rectangle(width, height, cols=6, rows=16)
    vertices = np.column_stack([uv[:, 0], np.zeros(len(uv)), uv[:, 1]])
    a = np.radians(angle_deg)
    turn = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return uv @ turn.T, triangles, vertices, paths


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, -75.0, 160.0])
def test_grain_follows_the_flat_copy_of_a_vertical_strip(angle_deg):
    uv, triangles, vertices, paths = strip(angle_deg)
    piece = pattern_piece("strip", uv, triangles, paths, GRID_CORNERS, vertices_3d=vertices,
                          grain_3d=(0, 0, 1))
    a = np.radians(angle_deg)
    np.testing.assert_allclose(grain_direction(piece), (-np.sin(a), np.cos(a)), atol=1e-12)
    # Through the centroid, 60 % of the 300 mm extent, inside the net.
    centre = np.array([50.0, 150.0]) @ np.array([[np.cos(a), np.sin(a)],
                                                 [-np.sin(a), np.cos(a)]])
    np.testing.assert_allclose(piece.grain.mean(axis=0), centre, atol=1e-9)
    assert np.linalg.norm(piece.grain[1] - piece.grain[0]) == pytest.approx(180.0, rel=1e-12)
    assert Polygon(piece.net).buffer(1e-9).contains(Point(piece.grain[0]))


def test_grain_of_a_rotated_strip_and_of_a_slanted_grain():
    uv, triangles, vertices, paths = strip()
    axis = np.array([1.0, 2.0, 2.0]) / 3.0  # any 3D rotation of the strip
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rotation = np.eye(3) + np.sin(0.7) * k + (1 - np.cos(0.7)) * k @ k
    turned = vertices @ rotation.T
    up = rotation @ np.array([0.0, 0.0, 1.0])
    piece = pattern_piece("strip", uv, triangles, paths, GRID_CORNERS, vertices_3d=turned,
                          grain_3d=up)
    np.testing.assert_allclose(grain_direction(piece), (0, 1), atol=1e-12)
    # 45 degrees in the strip's plane, plus a component normal to it (dropped).
    slanted = rotation @ np.array([1.0, 5.0, 1.0])
    piece = pattern_piece("strip", uv, triangles, paths, GRID_CORNERS, vertices_3d=turned,
                          grain_3d=slanted)
    np.testing.assert_allclose(grain_direction(piece), np.array([1, 1]) / np.sqrt(2), atol=1e-12)
    with pytest.raises(GeometryError, match="normal to the piece"):
        pattern_piece("strip", uv, triangles, paths, GRID_CORNERS, vertices_3d=turned,
                      grain_3d=rotation @ np.array([0.0, 1.0, 0.0]))


def test_without_3d_the_grain_is_plus_v():
    uv, triangles, _, paths = rectangle()
    piece = pattern_piece("rect", uv, triangles, paths, GRID_CORNERS)
    np.testing.assert_allclose(grain_direction(piece), (0, 1), atol=1e-15)
    np.testing.assert_allclose(piece.grain, [[50, 10], [50, 40]], atol=1e-9)


# ------------------------------------------------------------- internal lines, notches


def test_internal_line_on_a_flat_mesh_is_recovered_exactly():
    vertices, triangles = plane_patch(width=200.0, height=150.0, n=15, jitter=0.3, seed=3)
    rows, cols = 11, 15
    rng = np.random.default_rng(1)
    line_2d = np.column_stack([rng.uniform(0, 200, 40), rng.uniform(0, 150, 40)])
    line_3d = np.column_stack([line_2d, np.zeros(40)])
    lifted = line_3d + [0.0, 0.0, 3.0]  # off the mesh by 3 mm: the closest point is below
    piece = pattern_piece("patch", vertices[:, :2], triangles, grid_paths(rows, cols),
                          GRID_CORNERS, vertices_3d=vertices, grain_3d=FLAT_GRAIN,
                          internal_lines={"waist": line_3d, "lifted": lifted})
    np.testing.assert_allclose(piece.internal_lines["waist"], line_2d, atol=1e-9)
    np.testing.assert_allclose(piece.internal_lines["lifted"], line_2d, atol=1e-9)
    with pytest.raises(GeometryError, match="off the piece"):
        pattern_piece("patch", vertices[:, :2], triangles, grid_paths(rows, cols),
                      GRID_CORNERS, vertices_3d=vertices, grain_3d=FLAT_GRAIN,
                      internal_lines={"far": line_3d + [0.0, 0.0, 20.0]})


def test_notches_at_seam_ends_and_on_the_net_line_and_landmarks_inside():
    piece = rectangle_piece(notch_points={"side:A": "A", "C": "C", "BP": (40.0, 20.0, 0.0),
                                          "mark": (30.0, -2.0, 0.0)})
    by_name = {n.name: n for n in piece.notches}
    assert set(by_name) == {"side:A", "C", "mark"}
    np.testing.assert_allclose(by_name["side:A"].point, (0, 0), atol=1e-12)
    np.testing.assert_allclose(by_name["side:A"].direction, np.array([-1, -1]) / np.sqrt(2),
                               atol=1e-12)
    np.testing.assert_allclose(by_name["C"].direction, np.array([1, 1]) / np.sqrt(2), atol=1e-12)
    # 2 mm outside the mesh: lands on the bottom stretch, normal points down.
    np.testing.assert_allclose(by_name["mark"].point, (30, 0), atol=1e-12)
    np.testing.assert_allclose(by_name["mark"].direction, (0, -1), atol=1e-12)
    np.testing.assert_allclose(piece.landmarks["BP"], (40, 20), atol=1e-12)
    assert "BP" not in by_name
    listed = rectangle_piece(notch_points=["B", "D"])
    assert [n.name for n in listed.notches] == ["B", "D"]
    np.testing.assert_allclose(listed.notches[0].direction, np.array([1, -1]) / np.sqrt(2),
                               atol=1e-12)


def test_fold_cut_count_and_label():
    piece = rectangle_piece(fold=("D", "A"), cut_count=1, label=["front", "A"])
    assert (piece.fold, piece.cut_count, piece.label) == ("A-D", 1, ["front", "A"])
    with pytest.raises(GeometryError, match="fold"):
        rectangle_piece(fold="A-C")


# ------------------------------------------------------------------- on the fold


def folded_rectangle(left_side, seam_allowance=10.0, turn_deg=0.0, rows=11):
    """The 100 x 50 grid with its left side (A-D, on the fold) moved to x = left_side(y).

    The shift fades linearly to 0 at the right side, so only the left side changes; the
    whole piece is then turned by ``turn_deg`` about the origin.
    """
    uv, triangles, _, paths = rectangle(rows=rows)
    uv[:, 0] += (1.0 - uv[:, 0] / 100.0) * left_side(uv[:, 1])
    a = np.radians(turn_deg)
    uv = uv @ np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]).T
    return pattern_piece("front", uv, triangles, paths, GRID_CORNERS, fold="A-D",
                         seam_allowance=seam_allowance, cut_count=1)


def chord_frame(piece):
    """Fold stretch (k, 2), its start, unit direction and the unit normal into the piece."""
    fold = piece.stretches[piece.fold]
    along = (fold[-1] - fold[0]) / np.linalg.norm(fold[-1] - fold[0])
    return fold, fold[0], along, np.array([-along[1], along[0]])


def assert_cut_on_the_fold(piece):
    """The invariants of a fold piece's cut line, checked vertex by vertex."""
    net, cut = Polygon(piece.net), Polygon(piece.cut)
    assert cut.is_valid and signed_area(piece.cut) > 0 and not cut.interiors
    # Never inside the net.
    assert net.difference(cut).area <= 1e-9
    fold, start, along, inward = chord_frame(piece)
    np.testing.assert_array_equal(piece.cut[0], fold[0])
    assert np.linalg.norm(piece.cut - fold[-1], axis=1).min() < 1e-9
    # Signed distance from the fold line (the chord), + on the piece's side.
    side = (piece.cut - start) @ inward
    on_chord, beyond, inside = np.abs(side) <= 1e-9, side < -1e-9, side > 1e-9
    assert on_chord.sum() >= 2
    # Beyond the chord the cut line is the net line; on the piece's side it is a full
    # allowance away from the net.
    net_ring = net.exterior
    assert all(net_ring.distance(Point(p)) <= 1e-9 for p in piece.cut[beyond])
    assert all(net.distance(Point(p)) >= piece.seam_allowance - 1e-9 for p in piece.cut[inside])
    # Fold points bulging out lie on the cut line; those bulging in are the chord's
    # distance inside it.
    fold_side = (fold - start) @ inward
    for point, depth in zip(fold, fold_side):
        distance = cut.exterior.distance(Point(point))
        if depth <= 0:
            assert distance <= 1e-6
        else:
            assert distance == pytest.approx(depth, abs=1e-9)
    return fold_side


def test_no_allowance_along_a_straight_fold():
    piece = folded_rectangle(lambda y: 0.0 * y)
    assert (piece.fold, piece.cut_count) == ("A-D", 1)
    assert signed_area(piece.cut) == pytest.approx(110.0 * 70.0, rel=1e-12)
    # The cut's left edge is the fold, x = 0, from the bottom band to the top one.
    np.testing.assert_allclose(piece.bounds(), (0, -10, 110, 60), atol=1e-12)
    left = piece.cut[piece.cut[:, 0] < 50.0]
    assert {tuple(p) for p in left[left[:, 0] == 0.0]} >= {(0.0, -10.0), (0.0, 60.0)}
    np.testing.assert_array_equal(piece.cut[0], (0.0, 50.0))  # D, the fold's start
    assert_cut_on_the_fold(piece)
    # Elsewhere the allowance is the mitred one of the piece without the fold.
    plain = rectangle_piece(seam_allowance=10.0)
    right = Polygon([(50, -100), (200, -100), (200, 200), (50, 200)])
    assert Polygon(piece.cut).symmetric_difference(Polygon(plain.cut)).intersection(right).area == 0.0


def test_fold_on_a_slanted_side_clips_the_neighbours_at_the_fold_line():
    # D moves to (-20, 50): the fold line is x = -0.4 y; the bottom band (y = -10) meets it
    # at (4, -10), past A along the fold line, and the top band (y = 60) at (-24, 60).
    piece = folded_rectangle(lambda y: -0.4 * y)
    np.testing.assert_array_equal(piece.landmarks["D"], (-20.0, 50.0))
    assert signed_area(piece.cut) == pytest.approx(70.0 * (106.0 + 134.0) / 2, rel=1e-12)
    for corner in ((4.0, -10.0), (110.0, -10.0), (110.0, 60.0), (-24.0, 60.0)):
        assert np.linalg.norm(piece.cut - corner, axis=1).min() < 1e-9
    assert_cut_on_the_fold(piece)


@pytest.mark.parametrize("turn_deg", [0.0, 37.0])
def test_fold_bulging_out_keeps_the_net_as_the_cut_line(turn_deg):
    bulge = 0.8  # mm past the chord, the flattened centre front's order of magnitude
    piece = folded_rectangle(lambda y: -bulge * np.sin(np.pi * y / 50.0), turn_deg=turn_deg)
    fold_side = assert_cut_on_the_fold(piece)
    assert fold_side.min() == pytest.approx(-bulge, rel=1e-12) and fold_side.max() <= 1e-12
    fold = piece.stretches["A-D"]
    beyond_chord = Polygon(fold).area  # the fold stretch closed by its chord
    assert beyond_chord > 0
    assert signed_area(piece.cut) == pytest.approx(110.0 * 70.0 + beyond_chord, rel=1e-12)


@pytest.mark.parametrize("bulge", [0.8, 15.0])  # 15: deeper than the allowance
def test_fold_bulging_in_cuts_along_the_chord(bulge):
    piece = folded_rectangle(lambda y: bulge * np.sin(np.pi * y / 50.0))
    fold_side = assert_cut_on_the_fold(piece)
    assert fold_side.max() == pytest.approx(bulge, rel=1e-12)
    # The pocket between stretch and chord is cut with the piece: the cut is the box.
    assert signed_area(piece.cut) == pytest.approx(110.0 * 70.0, rel=1e-12)
    np.testing.assert_allclose(piece.bounds(), (0, -10, 110, 60), atol=1e-12)
    assert signed_area(piece.net) == pytest.approx(5000.0 - Polygon(piece.stretches["A-D"]).area,
                                                   rel=1e-12)


def test_s_shaped_fold_and_a_fold_with_no_allowance():
    wave = lambda y: 0.5 * np.sin(2 * np.pi * y / 50.0)  # noqa: E731
    piece = folded_rectangle(wave, rows=21)
    fold_side = assert_cut_on_the_fold(piece)
    assert fold_side.min() < -0.4 and fold_side.max() > 0.4
    # Only the net's part past the chord (x < 0, the upper half) adds to the box.
    past_chord = Polygon(piece.net).intersection(Polygon([(-50, -50), (0, -50), (0, 100), (-50, 100)]))
    assert 0 < past_chord.area < 50.0
    assert signed_area(piece.cut) == pytest.approx(7700.0 + past_chord.area, rel=1e-12)
    flat = folded_rectangle(wave, seam_allowance=0.0)
    np.testing.assert_array_equal(flat.cut, flat.net)


def test_fold_on_a_flattened_cylinder_ruling():
    rows, cols = 15, 20
    vertices, triangles = cylinder_patch(radius=150.0, angle=np.pi / 2, height=200.0,
                                         n_around=cols, n_up=rows)
    flat = flatten(vertices, triangles)
    piece = pattern_piece("cyl", flat.uv, flat.triangles, grid_paths(rows, cols), GRID_CORNERS,
                          vertices_3d=vertices, fold="A-D", seam_allowance=10.0)
    assert_cut_on_the_fold(piece)
    plain = pattern_piece("cyl", flat.uv, flat.triangles, grid_paths(rows, cols), GRID_CORNERS,
                          vertices_3d=vertices, seam_allowance=10.0)
    # A cylinder flattens to a rectangle: the fold's band and its two 10 x 10 mitred
    # corners are gone.
    fold = piece.stretches["A-D"]
    length = np.linalg.norm(np.diff(fold, axis=0), axis=1).sum()
    saved = signed_area(plain.cut) - signed_area(piece.cut)
    assert saved == pytest.approx(length * 10.0 + 2 * 10.0 * 10.0, rel=1e-9)


def test_fold_piece_goes_into_the_dxf_with_a_closed_cut_line(tmp_path):
    import ezdxf

    from MTMWorkbench.pattern.dxf import AAMA_LAYERS, write_dxf

    piece = folded_rectangle(lambda y: 0.6 * np.sin(2 * np.pi * y / 50.0), rows=21, turn_deg=20.0)
    pattern = layout([piece], scheme="A", body="t01")
    placed = pattern.pieces[0]
    write_dxf(pattern, tmp_path / "fold.dxf")
    block = ezdxf.readfile(tmp_path / "fold.dxf").blocks.get("front")
    lines = {e.dxf.layer: e for e in block if e.dxftype() == "POLYLINE"}
    cut = np.array([tuple(v.dxf.location)[:2] for v in lines[AAMA_LAYERS["cut"]].vertices])
    assert lines[AAMA_LAYERS["cut"]].is_closed and len(cut) == len(placed.cut)
    # The block is in the piece's frame: same polygon, moved.
    assert signed_area(cut) == pytest.approx(signed_area(placed.cut), rel=1e-12)
    # the fold is the mirror line through its two corners
    (fold,) = [e for e in block if e.dxftype() == "LINE" and e.dxf.layer == AAMA_LAYERS["fold"]]
    ends = np.array([tuple(fold.dxf.start)[:2], tuple(fold.dxf.end)[:2]])
    np.testing.assert_allclose(ends - cut[0], placed.stretches["A-D"][[0, -1]] - placed.cut[0], atol=1e-9)


# -------------------------------------------------------------------------- errors


def test_errors_name_the_piece_in_one_line():
    uv, triangles, vertices, paths = rectangle()
    broken = dict(paths, **{"B-C": paths["B-C"][1:]})  # no longer starts at B
    with pytest.raises(GeometryError, match="^pattern piece front: .*B-C") as error:
        pattern_piece("front", uv, triangles, broken, GRID_CORNERS)
    assert "\n" not in str(error.value)
    with pytest.raises(GeometryError, match="^pattern piece front: .*fewer than 2"):
        pattern_piece("front", uv, triangles, dict(paths, **{"A-B": [0]}), GRID_CORNERS)
    with pytest.raises(GeometryError, match="^pattern piece front: .*at least 3 corners"):
        pattern_piece("front", uv, triangles, {"A-B": paths["A-B"]}, ["A", "B"])
    with pytest.raises(GeometryError, match="^pattern piece front: .*C-D"):
        pattern_piece("front", uv, triangles, {k: v for k, v in paths.items() if k != "C-D"},
                      GRID_CORNERS)
    bad = uv.copy()
    bad[7, 1] = np.nan
    with pytest.raises(GeometryError, match="^pattern piece front: .*not finite"):
        pattern_piece("front", bad, triangles, paths, GRID_CORNERS)
    crossed = uv.copy()
    crossed[[0, 10]] = crossed[[10, 0]]  # A and B swapped: the net line crosses itself
    with pytest.raises(GeometryError, match="^pattern piece front: .*simple polygon"):
        pattern_piece("front", crossed, triangles, paths, GRID_CORNERS)


# -------------------------------------------------------------------------- layout


def assorted_pieces():
    uv, triangles, vertices, paths = strip(30.0)
    slanted = pattern_piece("strip", uv, triangles, paths, GRID_CORNERS, vertices_3d=vertices)
    uv, triangles, vertices, paths = triangle_mesh([(0, 0), (100, 0), (10, 30)])
    tri = pattern_piece("tri", uv, triangles, paths, ["P", "Q", "R"], vertices_3d=vertices,
                        grain_3d=(1.0, 1.0, 0.0), notch_points=["Q"])
    return [rectangle_piece(notch_points=["A"]), slanted, tri, rectangle_piece("rect2")]


def assert_laid_out(pieces, pattern, gap):
    placed = pattern.pieces
    assert [p.name for p in placed] == [p.name for p in pieces]
    for before, after in zip(pieces, placed):
        np.testing.assert_allclose(grain_direction(after), (0, 1), atol=1e-12)
        for attr in ("net", "cut"):
            assert signed_area(getattr(after, attr)) == pytest.approx(
                signed_area(getattr(before, attr)), rel=1e-12)
        # A rigid motion: distances between the landmarks are kept.
        names = sorted(before.landmarks)
        for a, b in itertools.combinations(names, 2):
            assert np.linalg.norm(after.landmarks[a] - after.landmarks[b]) == pytest.approx(
                np.linalg.norm(before.landmarks[a] - before.landmarks[b]), rel=1e-12, abs=1e-9)
        for notch in after.notches:
            assert Polygon(after.net).exterior.distance(Point(notch.point)) < 1e-9
    for a, b in itertools.combinations(placed, 2):
        first, second = Polygon(a.cut), Polygon(b.cut)
        assert first.intersection(second).area == 0.0
        assert first.distance(second) >= gap - 1e-9
    np.testing.assert_allclose(pattern.bounds()[:2], (0, 0), atol=1e-9)


def test_layout_in_one_row_left_to_right():
    pieces = assorted_pieces()
    pattern = layout(pieces, gap=20.0, scheme="A", body="alice")
    assert (pattern.scheme, pattern.body) == ("A", "alice")
    assert_laid_out(pieces, pattern, 20.0)
    boxes = np.array([p.bounds() for p in pattern.pieces])
    np.testing.assert_allclose(boxes[1:, 0] - boxes[:-1, 2], 20.0, atol=1e-9)
    np.testing.assert_allclose(boxes[:, 1], 0.0, atol=1e-9)  # one base line
    # The slanted strip stands upright: 120 x 320 mm cut box.
    np.testing.assert_allclose(boxes[1, 2:] - boxes[1, :2], (120, 320), atol=1e-9)


def test_layout_in_rows_within_the_fabric_width():
    pieces = assorted_pieces()
    pattern = layout(pieces, gap=15.0, max_width=300.0)
    assert_laid_out(pieces, pattern, 15.0)
    boxes = np.array([p.bounds() for p in pattern.pieces])
    assert boxes[:, 2].max() <= 300.0 + 1e-9
    # rect (120) + strip (120) fill the first row; tri and rect2 go to the one below.
    assert boxes[2, 3] < boxes[0, 1] and boxes[3, 3] < boxes[1, 1]
    np.testing.assert_allclose(boxes[2, 1], boxes[3, 1], atol=1e-9)
    np.testing.assert_allclose(boxes[0, 1] - boxes[[2, 3], 3].max(), 15.0, atol=1e-9)


# ------------------------------------------------------- a real flattened piece


def test_flattened_cylinder_patch_to_a_laid_out_pattern_piece():
    rows, cols = 15, 20
    vertices, triangles = cylinder_patch(radius=150.0, angle=np.pi / 2, height=200.0,
                                         n_around=cols, n_up=rows)
    flat = flatten(vertices, triangles)
    uv, flat_triangles = flat.uv, flat.triangles
    corners_3d = {"D": vertices[(rows - 1) * cols]}
    edge = np.array([[0, 1], [cols + 3, 2 * cols + 3], [5 * cols + 7, 5 * cols + 8]])
    midpoints = vertices[edge].mean(axis=1)
    piece = pattern_piece("cyl", uv, flat_triangles, grid_paths(rows, cols), GRID_CORNERS,
                          vertices_3d=vertices, internal_lines={"mid": midpoints},
                          notch_points={**corners_3d, "seam": "B"}, seam_allowance=10.0)
    q = uv[flat_triangles]
    flat_area = 0.5 * np.sum((q[:, 1, 0] - q[:, 0, 0]) * (q[:, 2, 1] - q[:, 0, 1])
                             - (q[:, 2, 0] - q[:, 0, 0]) * (q[:, 1, 1] - q[:, 0, 1]))
    assert signed_area(piece.net) == pytest.approx(flat_area, rel=1e-9)
    assert flat_area == pytest.approx(flat.area_2d, rel=1e-9)
    # Points on mesh edges land on the flat edges' midpoints.
    np.testing.assert_allclose(piece.internal_lines["mid"], uv[edge].mean(axis=1), atol=1e-6)
    np.testing.assert_allclose(piece.landmarks["D"], uv[(rows - 1) * cols], atol=1e-6)
    assert [n.name for n in piece.notches] == ["D", "seam"]
    # The grain (the cylinder's axis) follows the flat rulings (the grid's columns).
    rulings = uv[cols:] - uv[:-cols]
    rulings /= np.linalg.norm(rulings, axis=1)[:, None]
    mean_ruling = rulings.mean(axis=0) / np.linalg.norm(rulings.mean(axis=0))
    assert np.arccos(min(1.0, grain_direction(piece) @ mean_ruling)) < 1e-3
    other = rectangle_piece()
    pattern = layout([piece, other], gap=20.0)
    assert_laid_out([piece, other], pattern, 20.0)
    assert signed_area(pattern.pieces[0].net) == pytest.approx(flat_area, rel=1e-9)


@pytest.mark.parametrize("turn_deg, rows, waver", [(7.5, 21, 1e-7), (16.0, 51, 1e-9)])
def test_a_fold_wavering_across_its_chord_by_nanometres_still_gives_one_cut_line(turn_deg, rows, waver):
    # Flattened fold stretches are straight to within floating-point noise: the pockets
    # between them and their chord have zero area and touch the piece at single points.
    row = 50.0 / (rows - 1)
    piece = folded_rectangle(lambda y: waver * (-1.0) ** np.round(y / row), rows=rows, turn_deg=turn_deg)
    assert_cut_on_the_fold(piece)
    assert signed_area(piece.cut) == pytest.approx(110.0 * 70.0, rel=1e-9)


@pytest.mark.parametrize("bow", [-3.0, 0.0, 3.0])
def test_a_darts_mouth_is_bridged_however_its_legs_bow(bow):
    # a square with a dart cut from its top edge: mouth (40, 100), apex (50, 60), twin (60, 100);
    # bow > 0 bows the legs out of the wedge, so its straight triangle touches the net at its
    # corners only; bow < 0 bows them into it
    from MTMWorkbench.pattern.piece import with_darts_closed
    net = Polygon([(0, 0), (100, 0), (100, 100), (60, 100), (55 + bow, 80), (50, 60), (45 - bow, 80),
                   (40, 100), (0, 100)])
    landmarks = {"d.m1": np.array([40.0, 100.0]), "d.apex": np.array([50.0, 60.0]), "d.m2": np.array([60.0, 100.0])}
    closed = with_darts_closed(net, landmarks, [("d.m1", "d.apex", "d.m2")])
    assert closed.is_valid and closed.area == pytest.approx(100.0 * 100.0, rel=1e-12)
    assert with_darts_closed(net, landmarks, []).area == pytest.approx(net.area)
    # a dart whose corners are not on the outline leaves it as it is
    assert with_darts_closed(net, {**landmarks, "d.apex": np.array([50.0, 50.0])},
                             [("d.m1", "d.apex", "d.m2")]).area == pytest.approx(net.area)
