"""Bend struts (core/flattening/bends.py): a held line keeps its shape, not only its length."""

import numpy as np
import pytest

from meshes import cylinder_patch, plane_patch
from MTMWorkbench.core.flattening import flatten
from MTMWorkbench.core.flattening.bends import bend_struts, excess_turns
from MTMWorkbench.core.triangles import boundary_loops


def _edge_lengths(vertices, path):
    return np.linalg.norm(np.diff(vertices[path], axis=0), axis=1)


def _two_edges(vertices, path):
    """Each inside node's two edges end to end, mm."""
    edges = _edge_lengths(vertices, path)
    return edges[:-1] + edges[1:]


def test_on_a_plane_the_rest_is_the_chord():
    vertices, triangles = plane_patch(200.0, 150.0, 25, 0.3, 0)
    loop = np.asarray(boundary_loops(triangles)[0])
    path = np.r_[loop, loop[0]]
    pairs, rest = bend_struts([path], vertices, triangles)
    assert pairs.tolist() == np.stack([path[:-2], path[2:]], axis=1).tolist()
    np.testing.assert_allclose(rest, np.linalg.norm(vertices[path[2:]] - vertices[path[:-2]], axis=1), atol=1e-9)


def test_round_a_cylinder_a_ring_is_straight_and_a_line_along_it_too():
    # A ring round the axis bends only with the surface (its curvature is normal to it):
    # on the pattern it is straight, so its struts' rest is the two edges end to end, longer
    # than the 3D chord across the bend.
    vertices, triangles = cylinder_patch(150.0, np.pi, 300.0, 40, 30)
    ring = 15 * 40 + np.arange(40)
    along = np.arange(30) * 40 + 20
    for path in (ring, along):
        _, rest = bend_struts([path], vertices, triangles)
        np.testing.assert_allclose(rest, _two_edges(vertices, path), rtol=1e-12)
    chord = np.linalg.norm(vertices[ring[2:]] - vertices[ring[:-2]], axis=1)
    assert np.all(_two_edges(vertices, ring) - chord > 0.019)


def test_short_paths_have_no_struts():
    vertices, triangles = plane_patch(200.0, 150.0, 5, 0.0, 0)
    pairs, rest = bend_struts([[0, 1], [2]], vertices, triangles)
    assert pairs.shape == (0, 2) and rest.shape == (0,)


def test_a_held_rim_on_a_saddle_keeps_its_shape():
    # A saddle's rim is too long for the flat piece inside it: held at its length, a rim of
    # free hinges buckles into teeth (46 degrees past its own turn at one node); with the
    # bend struts it turns within 15 degrees of it and the piece strains less.
    vertices, triangles = plane_patch(200.0, 150.0, 25, 0.3, 0)
    vertices = vertices.copy()
    vertices[:, 2] = (vertices[:, 0] ** 2 - vertices[:, 1] ** 2) / 300.0
    loop = np.asarray(boundary_loops(triangles)[0])
    rim = np.r_[loop, loop[0]]
    free = flatten(vertices, triangles, structure_edges=[rim], bend_stiffness=0.0)
    held = flatten(vertices, triangles, structure_edges=[rim])
    assert np.abs(excess_turns(np.r_[loop, loop[:2]], vertices, triangles, free.uv)).max() > 30.0
    assert np.abs(excess_turns(np.r_[loop, loop[:2]], vertices, triangles, held.uv)).max() < 15.0
    assert np.abs(held.edge_strain).max() < np.abs(free.edge_strain).max()
    for result in (free, held):  # the rim keeps its length either way
        np.testing.assert_allclose(_edge_lengths(result.uv, rim), _edge_lengths(vertices, rim), rtol=1e-3)
        assert result.flips == 0


def test_a_negative_bend_stiffness_is_refused():
    vertices, triangles = plane_patch(100.0, 100.0, 6, 0.0, 0)
    with pytest.raises(ValueError, match="bend_stiffness"):
        flatten(vertices, triangles, bend_stiffness=-1.0)


def test_a_line_laid_flat_as_on_the_surface_has_no_excess_turn():
    # a ring round a cylinder laid out straight, and the same ring with one node pushed
    # 2 mm sideways: a tooth of two edges 12 mm long turns 19 degrees there
    vertices, triangles = cylinder_patch(150.0, np.pi, 300.0, 40, 30)
    ring = 15 * 40 + np.arange(40)
    edges = np.linalg.norm(np.diff(vertices[ring], axis=0), axis=1)
    uv = np.zeros((len(vertices), 2))
    uv[ring, 0] = np.r_[0.0, np.cumsum(edges)]
    np.testing.assert_allclose(excess_turns(ring, vertices, triangles, uv), 0.0, atol=1e-4)
    uv[ring[20], 1] = 2.0
    turns = excess_turns(ring, vertices, triangles, uv)
    assert np.argmax(turns) == 19 and turns.max() == pytest.approx(2 * np.degrees(np.arctan(2.0 / edges[19])), rel=1e-3)
    assert excess_turns(ring[:2], vertices, triangles, uv).shape == (0,)
