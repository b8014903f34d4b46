"""Held corners: a strut across a corner keeps its 3D angle, so four pieces flattened round
a saddle point still add up to 360 degrees there."""

import numpy as np
import pytest

from MTMWorkbench.core.flattening import DEFAULT_AREA_TOLERANCE, flatten
from MTMWorkbench.core.flattening.corners import MAX_HELD_ANGLE_DEG, corner_struts
from MTMWorkbench.errors import GeometryError

from meshes import grid_triangles


def test_a_right_corner_gets_the_strut_of_its_hypotenuse():
    vertices = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [6.0, 0.0, 0.0], [0.0, 4.0, 0.0]])
    pairs, rest, angles = corner_struts([0], [[0, 1, 2], [3, 0]], vertices)
    assert pairs.tolist() == [[1, 3]]
    assert rest.tolist() == [5.0]
    assert angles[0] == pytest.approx(90.0, abs=1e-12)


def test_an_open_corner_is_left_free_and_a_corner_must_end_two_lines():
    wide = np.radians(MAX_HELD_ANGLE_DEG + 1.0)
    vertices = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [np.cos(wide), np.sin(wide), 0.0]])
    pairs, rest, angles = corner_struts([0], [[0, 1], [2, 0]], vertices)
    assert pairs.shape == (0, 2) and len(rest) == 0 and len(angles) == 0
    with pytest.raises(GeometryError, match="corner node 1 is the end of 1 structure lines"):
        corner_struts([1], [[0, 1], [2, 0]], vertices)
    with pytest.raises(ValueError, match="need the structure_edges"):
        flatten(vertices, np.array([[0, 1, 2]]), held_corners=[0])


def saddle_quadrant(sx, sy, size=120.0, n=25, bend=0.004):
    """One quadrant (signs sx, sy) of the saddle z = bend (x^2 - y^2), corner at the origin:
    vertices, triangles, its four sides as paths (the first two leave the origin)."""
    t = np.linspace(0.0, size, n)
    x, y = np.meshgrid(sx * t, sy * t)
    vertices = np.stack([x.ravel(), y.ravel(), bend * (x ** 2 - y ** 2).ravel()], axis=1)
    triangles = grid_triangles(n, n)
    if sx * sy < 0:
        triangles = triangles[:, ::-1]  # counter-clockwise seen from +z
    index = np.arange(n * n).reshape(n, n)  # [row (y), column (x)]
    sides = [index[0, :], index[:, 0], index[-1, :], index[:, -1]]
    return vertices, triangles, sides


def corner_angle(uv, corner, a, b):
    u, v = uv[a] - uv[corner], uv[b] - uv[corner]
    return float(np.degrees(np.arccos(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v)))))


def test_four_pieces_round_a_saddle_point_add_up_to_360_degrees_when_held():
    sums = {False: 0.0, True: 0.0}
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        vertices, triangles, sides = saddle_quadrant(sx, sy)
        along_x, along_y = sides[0], sides[1]
        body = corner_angle(vertices, 0, along_x[1], along_y[1])  # 3D, a hair over 90
        for held in (False, True):
            piece = flatten(vertices, triangles, structure_edges=sides,
                            held_corners=[0] if held else None)
            angle = corner_angle(piece.uv, 0, along_x[1], along_y[1])
            sums[held] += angle
            if held:
                assert angle == pytest.approx(body, abs=0.2)
                assert piece.flips == 0 and abs(piece.area_error_pct) <= 100 * DEFAULT_AREA_TOLERANCE * (1 + 1e-9)
                assert len(piece.edge_strain) == len(piece.edges)  # the strut is no edge
    # The saddle's curvature moves each free corner (with the sides held in length it
    # closes them): no seam truing afterwards makes four such corners two straight seams.
    assert abs(sums[False] - 360.0) > 8.0
    assert sums[True] == pytest.approx(360.0, abs=0.5)
