"""Surfaces the mesher works on: a vectorised evaluator of points and first derivatives.

Any object with a method ``evaluate(uv) -> (xyz, du, dv)`` is a surface here (see
:class:`Surface`). The mesher only ever calls ``evaluate`` on batches of parameters, so an
adapter for an OCC face (``surface.value(u, v)`` and first derivatives per point) is a loop
filling three arrays. The analytic surfaces below carry exact areas for tests and benchmarks:
``area_inside(polygon)`` is the exact area of the surface over a region of the parameter
plane bounded by a polygon (straight segments in (u, v)), found with Green's theorem.

All lengths are millimetres; angles are radians.

Adapting an OCC face (in ``MTMWorkbench/cad``, not here) takes three small pieces:

- ``evaluate``: for each (u, v), ``surface.value(u, v)`` and the first derivatives
  (``surface.getDN(u, v, 1, 0)`` and ``getDN(u, v, 0, 1)``), filled into three arrays.
- Trim edges: for each edge of ``face.OuterWire.OrderedEdges`` (then the inner wires),
  ``curve2d, first, last = face.curveOnSurface(edge)`` and
  ``TrimEdge(name, lambda t: [[p.x, p.y] for p in (curve2d.value(first + s * (last - first))
  for s in t)], reversed=edge.Orientation == "Reversed")``; name the edge after the seam
  it is so that both pieces find it in the shared ``EdgeBook``.
- Orientation: the mesher wants the outer loop counterclockwise in (u, v). A face with
  ``Orientation == "Reversed"`` has its wires the other way round: reverse the loops (edge
  order and each edge's ``reversed``) and flip the output triangles for the face's normal.
"""

from typing import Protocol

import numpy as np


class Surface(Protocol):
    """What the mesher needs of a surface."""

    def evaluate(self, uv):
        """Points and first derivatives at parameters.

        Parameters
        ----------
        uv : array_like, shape (k, 2)
            Parameters (u, v).

        Returns
        -------
        xyz : ndarray, shape (k, 3)
            Points, mm.
        du, dv : ndarray, shape (k, 3)
            Partial derivatives of the point by u and by v, mm per parameter unit.
        """


def as_uv(uv):
    """``uv`` as a float64 array of shape (k, 2)."""
    return np.asarray(uv, dtype=np.float64).reshape(-1, 2)


def points(surface, uv):
    """Points of ``surface`` at ``uv`` (k, 2), shape (k, 3)."""
    return surface.evaluate(as_uv(uv))[0]


def first_fundamental_form(du, dv):
    """Coefficients E, F, G of the metric from first derivatives.

    Parameters
    ----------
    du, dv : ndarray, shape (k, 3)

    Returns
    -------
    E, F, G : ndarray, shape (k,)
        The metric is [[E, F], [F, G]]: the squared length of a step (du_, dv_) in the
        parameter plane is E du_^2 + 2 F du_ dv_ + G dv_^2 (mm^2).
    """
    return (np.einsum("ij,ij->i", du, du), np.einsum("ij,ij->i", du, dv),
            np.einsum("ij,ij->i", dv, dv))


def polygon_area(polygon):
    """Signed area of a closed polygon (k, 2) in its own plane: positive when counterclockwise."""
    p = as_uv(polygon)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _segments(polygon):
    """Start and end points of the closed polygon's segments, each shape (k, 2)."""
    p = as_uv(polygon)
    return p, np.roll(p, -1, axis=0)


def _mean_cos_over_segments(v0, v1):
    """Mean of cos(v) along straight segments from v0 to v1 (exact, stable for v1 ~ v0)."""
    half = 0.5 * (v1 - v0)
    # (sin v1 - sin v0) / (v1 - v0) = cos(mid) * sinc(half); np.sinc is sin(pi x)/(pi x)
    return np.cos(0.5 * (v0 + v1)) * np.sinc(half / np.pi)


def _mean_sin_over_segments(v0, v1):
    """Mean of sin(v) along straight segments from v0 to v1 (exact, stable for v1 ~ v0)."""
    half = 0.5 * (v1 - v0)
    return np.sin(0.5 * (v0 + v1)) * np.sinc(half / np.pi)


class Plane:
    """The plane ``origin + u * u_axis + v * v_axis``.

    Parameters
    ----------
    origin, u_axis, v_axis : array_like, shape (3,)
        ``u_axis`` and ``v_axis`` are the point's derivatives (mm per parameter unit); they
        need be neither unit nor orthogonal, only independent.
    """

    def __init__(self, origin=(0.0, 0.0, 0.0), u_axis=(1.0, 0.0, 0.0), v_axis=(0.0, 1.0, 0.0)):
        self.origin = np.asarray(origin, dtype=np.float64)
        self.u_axis = np.asarray(u_axis, dtype=np.float64)
        self.v_axis = np.asarray(v_axis, dtype=np.float64)

    def evaluate(self, uv):
        uv = as_uv(uv)
        xyz = self.origin + uv[:, :1] * self.u_axis + uv[:, 1:] * self.v_axis
        k = len(uv)
        return xyz, np.broadcast_to(self.u_axis, (k, 3)).copy(), np.broadcast_to(
            self.v_axis, (k, 3)).copy()

    def area_inside(self, polygon):
        """Exact area (mm^2) of the plane over a counterclockwise uv polygon (k, 2)."""
        return float(np.linalg.norm(np.cross(self.u_axis, self.v_axis))) * polygon_area(polygon)


class _RoundSurface:
    """A surface of one radius about a centre, u an angle about the z axis."""

    def __init__(self, radius, center=(0.0, 0.0, 0.0)):
        self.radius = float(radius)
        self.center = np.asarray(center, dtype=np.float64)

    def _angles(self, uv):
        """uv (k, 2), cos u and sin u, each (k,)."""
        uv = as_uv(uv)
        return uv, np.cos(uv[:, 0]), np.sin(uv[:, 0])


class Cylinder(_RoundSurface):
    """Circular cylinder about the z axis: u is the angle (rad) from +x, v the height (mm).

    ``du x dv`` points outwards.
    """

    def evaluate(self, uv):
        uv, cos_u, sin_u = self._angles(uv)
        r = self.radius
        xyz = self.center + np.column_stack([r * cos_u, r * sin_u, uv[:, 1]])
        du = np.column_stack([-r * sin_u, r * cos_u, np.zeros(len(uv))])
        dv = np.zeros_like(du)
        dv[:, 2] = 1.0
        return xyz, du, dv

    def area_inside(self, polygon):
        """Exact area (mm^2) over a counterclockwise uv polygon: the metric is constant."""
        return self.radius * polygon_area(polygon)


class Sphere(_RoundSurface):
    """Sphere, u the longitude (rad) and v the latitude (rad, in (-pi/2, pi/2)).

    The poles are singular (E = 0 there): a piece must keep away from them. ``du x dv``
    points outwards.
    """

    def evaluate(self, uv):
        uv, cos_u, sin_u = self._angles(uv)
        r = self.radius
        cos_v, sin_v = np.cos(uv[:, 1]), np.sin(uv[:, 1])
        xyz = self.center + r * np.column_stack([cos_v * cos_u, cos_v * sin_u, sin_v])
        du = r * np.column_stack([-cos_v * sin_u, cos_v * cos_u, np.zeros(len(uv))])
        dv = r * np.column_stack([-sin_v * cos_u, -sin_v * sin_u, cos_v])
        return xyz, du, dv

    def area_inside(self, polygon):
        """Exact area (mm^2) over a counterclockwise uv polygon.

        dA = R^2 cos v du dv, and by Green's theorem the area is the boundary integral of
        -R^2 sin v du, exact on straight uv segments.
        """
        p0, p1 = _segments(polygon)
        du = p1[:, 0] - p0[:, 0]
        return float(-self.radius ** 2 * np.sum(du * _mean_sin_over_segments(p0[:, 1], p1[:, 1])))

    def cap_area(self, angle):
        """Area (mm^2) of a spherical cap of angular radius ``angle`` (rad)."""
        return 2.0 * np.pi * self.radius ** 2 * (1.0 - np.cos(angle))

    def cap_boundary(self, axis, angle):
        """The rim of a cap as a trim curve: t in [0, 1] -> uv (k, 2), counterclockwise.

        Parameters
        ----------
        axis : array_like, shape (3,)
            Direction of the cap's centre from the sphere's centre; must keep the cap off the
            poles (a unit vector near the equator plane, e.g. (1, 0, 0)).
        angle : float
            Angular radius of the cap, rad.
        """
        axis = np.asarray(axis, dtype=np.float64)
        axis = axis / np.linalg.norm(axis)
        helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        e1 = np.cross(helper, axis)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)

        def curve(t):
            theta = 2.0 * np.pi * np.asarray(t, dtype=np.float64).reshape(-1, 1)
            # e1 -> e2 turns from +longitude to +latitude: counterclockwise in (u, v)
            d = np.cos(angle) * axis + np.sin(angle) * (np.cos(theta) * e1 + np.sin(theta) * e2)
            return np.column_stack([np.arctan2(d[:, 1], d[:, 0]), np.arcsin(np.clip(d[:, 2], -1, 1))])

        return curve


class Torus:
    """Torus: u about the z axis (rad), v about the tube (rad), v = 0 on the outer equator.

    Point ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)`` with R the major and r the
    minor radius. Near v = 0 it is torso-like: curvature 1/r one way and 1/(R + r) the other.
    ``du x dv`` points outwards.
    """

    def __init__(self, major_radius, minor_radius, center=(0.0, 0.0, 0.0)):
        self.major_radius = float(major_radius)
        self.minor_radius = float(minor_radius)
        self.center = np.asarray(center, dtype=np.float64)

    def evaluate(self, uv):
        uv = as_uv(uv)
        big, r = self.major_radius, self.minor_radius
        cos_u, sin_u = np.cos(uv[:, 0]), np.sin(uv[:, 0])
        cos_v, sin_v = np.cos(uv[:, 1]), np.sin(uv[:, 1])
        ring = big + r * cos_v
        xyz = self.center + np.column_stack([ring * cos_u, ring * sin_u, r * sin_v])
        du = np.column_stack([-ring * sin_u, ring * cos_u, np.zeros(len(uv))])
        dv = r * np.column_stack([-sin_v * cos_u, -sin_v * sin_u, cos_v])
        return xyz, du, dv

    def area_inside(self, polygon):
        """Exact area (mm^2) over a counterclockwise uv polygon.

        dA = r (R + r cos v) du dv; the boundary integral of -r (R v + r sin v) du.
        """
        p0, p1 = _segments(polygon)
        du = p1[:, 0] - p0[:, 0]
        v0, v1 = p0[:, 1], p1[:, 1]
        big, r = self.major_radius, self.minor_radius
        integrand = big * 0.5 * (v0 + v1) + r * _mean_sin_over_segments(v0, v1)
        return float(-r * np.sum(du * integrand))


class CallableSurface:
    """A surface from a vectorised point function, with optional derivatives.

    Parameters
    ----------
    point_function : callable
        ``point_function(u, v) -> xyz`` with u, v of shape (k,) and xyz of shape (k, 3), mm.
    derivative_function : callable, optional
        ``derivative_function(u, v) -> (du, dv)``, each (k, 3). Without it, central
        differences with ``step`` (parameter units) are used.
    step : float
        Finite-difference step.
    """

    def __init__(self, point_function, derivative_function=None, step=1e-6):
        self.point_function = point_function
        self.derivative_function = derivative_function
        self.step = float(step)

    def evaluate(self, uv):
        uv = as_uv(uv)
        u, v = uv[:, 0], uv[:, 1]
        xyz = np.asarray(self.point_function(u, v), dtype=np.float64).reshape(-1, 3)
        if self.derivative_function is not None:
            du, dv = self.derivative_function(u, v)
            return xyz, np.asarray(du, dtype=np.float64), np.asarray(dv, dtype=np.float64)
        s = self.step
        f = self.point_function
        du = (np.asarray(f(u + s, v)) - np.asarray(f(u - s, v))) / (2 * s)
        dv = (np.asarray(f(u, v + s)) - np.asarray(f(u, v - s))) / (2 * s)
        return xyz, du.reshape(-1, 3), dv.reshape(-1, 3)
