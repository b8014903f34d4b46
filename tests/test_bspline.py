"""B-spline surface evaluation from arrays (core/meshing/bspline.py) on exact cases."""

import numpy as np
import pytest

from MTMWorkbench.core.meshing.bspline import BSplineSurface, full_knots

CLAMPED_QUADRATIC = full_knots([0.0, 1.0], [3, 3])


def bezier_patch():
    rng = np.random.default_rng(7)
    return rng.normal(0.0, 50.0, (3, 3, 3))


def bernstein2(t):
    return np.stack([(1 - t) ** 2, 2 * t * (1 - t), t ** 2], axis=1)


def test_a_bilinear_patch_is_exact():
    poles = np.array([[[0, 0, 0], [0, 100, 0]], [[200, 0, 0], [200, 100, 50]]], dtype=float)
    knots = full_knots([0.0, 1.0], [2, 2])
    surface = BSplineSurface(poles, (knots, knots), (1, 1))
    xyz, du, dv = surface.evaluate(np.array([[0.25, 0.5], [1.0, 1.0]]))
    assert xyz == pytest.approx(np.array([[50.0, 50.0, 6.25], [200.0, 100.0, 50.0]]))
    assert du[0] == pytest.approx([200.0, 0.0, 25.0]) and dv[0] == pytest.approx([0.0, 100.0, 12.5])


def test_a_quadratic_bezier_patch_matches_bernstein_and_its_derivatives_the_differences():
    poles = bezier_patch()
    surface = BSplineSurface(poles, (CLAMPED_QUADRATIC, CLAMPED_QUADRATIC), (2, 2))
    uv = np.random.default_rng(3).uniform(0.0, 1.0, (50, 2))
    xyz, du, dv = surface.evaluate(uv)
    expected = np.einsum("ka,kb,abd->kd", bernstein2(uv[:, 0]), bernstein2(uv[:, 1]), poles)
    assert np.abs(xyz - expected).max() < 1e-9
    step = 1e-6
    ahead_u, _, _ = surface.evaluate(uv + [step, 0.0])
    ahead_v, _, _ = surface.evaluate(uv + [0.0, step])
    assert np.abs((ahead_u - xyz) / step - du).max() < 1e-3
    assert np.abs((ahead_v - xyz) / step - dv).max() < 1e-3


def test_unit_weights_give_the_polynomial_surface_and_a_period_wraps():
    poles = bezier_patch()
    plain = BSplineSurface(poles, (CLAMPED_QUADRATIC, CLAMPED_QUADRATIC), (2, 2))
    rational = BSplineSurface(poles, (CLAMPED_QUADRATIC, CLAMPED_QUADRATIC), (2, 2), weights=np.ones((3, 3)))
    uv = np.array([[0.1, 0.7], [0.9, 0.2]])
    for a, b in zip(plain.evaluate(uv), rational.evaluate(uv)):
        assert np.abs(a - b).max() < 1e-9
    wrapped = BSplineSurface(poles, (CLAMPED_QUADRATIC, CLAMPED_QUADRATIC), (2, 2), periods=(1.0, None))
    assert np.abs(wrapped.evaluate(uv + [3.0, 0.0])[0] - plain.evaluate(uv)[0]).max() < 1e-9


@pytest.mark.parametrize("weights", [None, "random"])
def test_a_grid_of_points_is_the_points_of_its_pairs(weights):
    rng = np.random.default_rng(11)
    knots = full_knots([0.0, 0.3, 0.55, 1.0], [4, 1, 2, 4])  # cubic, a double knot inside
    poles = rng.normal(0.0, 40.0, (7, 7, 3))
    w = rng.uniform(0.5, 2.0, (7, 7)) if weights else None
    surface = BSplineSurface(poles, (knots, knots), (3, 3), weights=w, periods=(1.0, None))
    us, vs = np.linspace(0.0, 1.5, 13), np.linspace(0.0, 1.0, 9)  # u past its period wraps
    grid = surface.grid_points(us, vs)
    pairs = np.column_stack([np.repeat(us, len(vs)), np.tile(vs, len(us))])
    assert grid.shape == (13, 9, 3)
    assert np.abs(grid.reshape(-1, 3) - surface.evaluate(pairs)[0]).max() < 1e-10
