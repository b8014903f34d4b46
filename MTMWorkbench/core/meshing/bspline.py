"""Tensor-product B-spline surfaces evaluated from poles, weights and knots (vectorised).

The surface protocol of :mod:`MTMWorkbench.core.meshing.surfaces`
(``evaluate(uv) -> (xyz, du, dv)``) for a B-spline surface given as plain arrays, so the
mesher evaluates OCC's torso and piece surfaces without calling OCC point by point
(:mod:`MTMWorkbench.cad.face_mesher` reads the arrays from OCC). scipy's B-spline design
matrices give the basis functions; one sparse product sums them with the poles.
"""

import numpy as np
from scipy.interpolate import BSpline
from scipy.sparse import csr_matrix

from MTMWorkbench.core.meshing.surfaces import as_uv


def full_knots(knots, multiplicities):
    """The knot vector with each knot repeated its multiplicity times."""
    return np.repeat(np.asarray(knots, dtype=np.float64), multiplicities)


def derivative_poles(poles, knots, degree, axis):
    """Poles of the derivative B-spline along ``axis`` (one fewer along it), degree - 1."""
    p = np.moveaxis(poles, axis, 0)
    span = knots[degree + 1:degree + len(p)] - knots[1:len(p)]
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(span > 0, degree / span, 0.0)  # a C-1 knot adds nothing
    derivative = (p[1:] - p[:-1]) * factor.reshape((-1,) + (1,) * (p.ndim - 1))
    return np.moveaxis(derivative, 0, axis)


def basis(x, knots, degree):
    """Indices and values of the degree + 1 non-zero B-spline basis functions at each x.

    Returns
    -------
    index, value : ndarray, shape (k, degree + 1)
    """
    matrix = BSpline.design_matrix(x, knots, degree, extrapolate=True)
    n = len(x)
    return matrix.indices.reshape(n, degree + 1), matrix.data.reshape(n, degree + 1)


def tensor_sum(iu, bu, iv, bv, poles):
    """sum_ab bu[k, a] bv[k, b] poles[iu[k, a], iv[k, b]] for every k, shape (k, d).

    One sparse (k, nu * nv) matrix product: much faster than gathering (k, a, b, d) blocks.
    """
    k = len(iu)
    n_u, n_v, d = poles.shape
    columns = (iu[:, :, None] * n_v + iv[:, None, :]).reshape(k, -1)
    weights = (bu[:, :, None] * bv[:, None, :]).reshape(k, -1)
    per_row = columns.shape[1]
    matrix = csr_matrix((weights.ravel(), columns.ravel(), np.arange(0, k * per_row + 1, per_row)),
                        shape=(k, n_u * n_v))
    return matrix @ poles.reshape(n_u * n_v, d)


class BSplineSurface:
    """A clamped (non-periodic) tensor-product B-spline surface, optionally rational.

    Parameters
    ----------
    poles : ndarray, shape (nu, nv, 3)
        Control points, mm.
    knots : pair of ndarray
        Full (repeated) knot vectors in u and v.
    degrees : pair of int
    weights : ndarray, shape (nu, nv), optional
        Rational weights; None for a polynomial surface.
    periods, starts : pairs, optional
        A direction with a period (not None) wraps its parameters into
        ``[start, start + period)`` first: a periodic surface unrolled onto clamped knots
        over the same range. A direction without one extrapolates its end spans.
    """

    def __init__(self, poles, knots, degrees, weights=None, periods=(None, None), starts=(0.0, 0.0)):
        poles = np.asarray(poles, dtype=np.float64)
        self.degrees = tuple(int(d) for d in degrees)
        self.knots = tuple(np.asarray(k, dtype=np.float64) for k in knots)
        self.periods = tuple(periods)
        self.starts = tuple(float(s) for s in starts)
        self.rational = weights is not None
        if self.rational:  # homogeneous coordinates (w x, w y, w z, w)
            w = np.asarray(weights, dtype=np.float64)[..., None]
            poles = np.concatenate([poles * w, w], axis=-1)
        self.poles = poles
        self.poles_du = derivative_poles(poles, self.knots[0], self.degrees[0], 0)
        self.poles_dv = derivative_poles(poles, self.knots[1], self.degrees[1], 1)

    def content_key(self):
        """A digest of the surface's data: equal for the same surface (a computation on it
        made ahead is found again by it)."""
        import hashlib

        sha = hashlib.sha256(repr((self.degrees, self.periods, self.starts, self.rational)).encode())
        for array in (self.poles,) + self.knots:
            sha.update(np.ascontiguousarray(array).tobytes())
        return sha.hexdigest()

    def _wrapped(self, x, axis):
        period = self.periods[axis]
        if period is None:
            return x
        return self.starts[axis] + np.mod(x - self.starts[axis], period)

    def grid_points(self, us, vs):
        """Points at every (u, v) of ``us`` x ``vs``, shape (len(us), len(vs), 3): two basis
        matrices and two products, far faster than :meth:`evaluate` on the grid's pairs."""
        us = self._wrapped(np.asarray(us, dtype=np.float64), 0)
        vs = self._wrapped(np.asarray(vs, dtype=np.float64), 1)
        bu = BSpline.design_matrix(us, self.knots[0], self.degrees[0], extrapolate=True)
        bv = BSpline.design_matrix(vs, self.knots[1], self.degrees[1], extrapolate=True)
        n_u, n_v, d = self.poles.shape
        along_u = (bu @ self.poles.reshape(n_u, n_v * d)).reshape(len(us), n_v, d)
        point = np.einsum("vj,ujd->uvd", bv.toarray(), along_u)
        if not self.rational:
            return point
        return point[..., :3] / point[..., 3:]

    def evaluate(self, uv):
        """Points and first derivatives at parameters ``uv`` (k, 2): three (k, 3) arrays."""
        uv = as_uv(uv)
        u, v = self._wrapped(uv[:, 0], 0), self._wrapped(uv[:, 1], 1)
        (pu, pv), (tu, tv) = self.degrees, self.knots
        iu, bu = basis(u, tu, pu)
        iv, bv = basis(v, tv, pv)
        point = tensor_sum(iu, bu, iv, bv, self.poles)
        # derivative B-splines: degree - 1 on the knots without their end ones
        if pu > 0:
            d_u = tensor_sum(*basis(u, tu[1:-1], pu - 1), iv, bv, self.poles_du)
        else:
            d_u = np.zeros_like(point)
        if pv > 0:
            d_v = tensor_sum(iu, bu, *basis(v, tv[1:-1], pv - 1), self.poles_dv)
        else:
            d_v = np.zeros_like(point)
        if not self.rational:
            return point, d_u, d_v
        w = point[:, 3:]
        xyz = point[:, :3] / w
        return xyz, (d_u[:, :3] - xyz * d_u[:, 3:]) / w, (d_v[:, :3] - xyz * d_v[:, 3:]) / w
