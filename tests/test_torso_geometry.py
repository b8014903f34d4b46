"""Queries of the torso surface evaluated from its poles: the projection onto it agrees with
OCC's own, on a surface skinned through elliptic sections as the torso's is."""

import numpy as np
import pytest

from conftest import freecad_available

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


def elliptic_stack(n_sections=12, m=64):
    """Sections from the back centre counter-clockwise: ellipses whose half-axes change with
    the height, mm."""
    heights = np.linspace(1000.0, 1300.0, n_sections)
    t = -np.pi / 2 + np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    points = np.empty((n_sections, m, 3))
    for k, z in enumerate(heights):
        a, b = 150.0 + 20.0 * np.sin(z / 90.0), 100.0 + 10.0 * np.cos(z / 70.0)
        points[k] = np.column_stack([a * np.cos(t), b * np.sin(t), np.full(m, z)])
    return points, heights


def test_projection_from_the_poles_lands_where_occs_does():
    import FreeCAD

    from MTMWorkbench.cad.feature_lines import TorsoGeometry
    from MTMWorkbench.cad.torso_surface import sample_surface, skin_sections

    surface = skin_sections(*elliptic_stack())
    geometry = TorsoGeometry(surface)
    rng = np.random.default_rng(5)
    on = np.array([tuple(surface.value(u, v)) for u, v in rng.uniform([0, 0.05], [1, 0.95], (20, 2))])
    normals = np.array([tuple(surface.normal(u, v)) for u, v in
                        [surface.parameter(FreeCAD.Vector(*p)) for p in on]])
    for point in on + rng.uniform(-8.0, 8.0, (20, 1)) * normals:  # up to 8 mm off, either side
        ours, (u, v) = geometry.project(point)
        occ_u, occ_v = surface.parameter(FreeCAD.Vector(*point))
        occ = np.array(tuple(surface.value(occ_u, occ_v)))
        assert np.linalg.norm(ours - occ) < 1e-4  # mm
        assert np.linalg.norm(ours - np.array(tuple(surface.value(u, v)))) < 1e-6  # its (u, v) is its point
    # the grid of points and normals evaluated at once is OCC's, point for point
    points, unit_normals, us, vs = sample_surface(surface, nu=12, nv=9)
    for k, (u, v) in enumerate([(u, v) for u in us for v in vs]):
        assert np.linalg.norm(points[k] - np.array(tuple(surface.value(u, v)))) < 1e-8
        assert abs(abs(unit_normals[k] @ np.array(tuple(surface.normal(u, v)))) - 1.0) < 1e-9
