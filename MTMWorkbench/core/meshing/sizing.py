"""Size functions from curvature: finer triangles where flat ones lose area.

A near-equilateral flat triangle of edge a inscribed in a surface has a relative area
deficit of about a^2 (H^2 / 8 + K / 12), H the mean and K the Gaussian curvature: 5 a^2 /
(24 R^2) on a sphere of radius R, a^2 / (32 R^2) on a cylinder (both checked exactly against
the radial projection of the triangle; by the triangle's 3-fold symmetry the deficit is an
isotropic quadratic in the principal curvatures, so those two cases fix it). On a saddle the
flat triangles are slightly larger than the surface. A trim curve of geodesic curvature
kappa_g loses another kappa_g a^2 / 12 per unit length to its chords.

At h = 10 mm that is 0.014 % on a cylinder of radius 150 mm and 0.09 % (0.21 %) on a sphere
of radius 150 mm (100 mm): :func:`curvature_size` returns a size function keeping the
interior deficit under a given fraction.
"""

import numpy as np
from scipy.spatial import cKDTree

from MTMWorkbench.core.meshing.surfaces import first_fundamental_form
from MTMWorkbench.defaults import MESH_SIZE_MM


def curvatures(surface, u, v):
    """Mean and Gaussian curvature on a grid of parameters, by differences of the normal.

    Parameters
    ----------
    surface : Surface
    u : ndarray, shape (nu,)
        Increasing parameters, at least 3.
    v : ndarray, shape (nv,)
        Increasing parameters, at least 3.

    Returns
    -------
    xyz : ndarray, shape (nu, nv, 3)
        The grid's points, mm.
    mean : ndarray, shape (nu, nv)
        H, 1/mm; its sign follows the normal du x dv (negative on a sphere whose du x dv
        points outwards).
    gaussian : ndarray, shape (nu, nv)
        K, 1/mm^2.
    """
    uu, vv = np.meshgrid(u, v, indexing="ij")
    shape = uu.shape
    xyz, du, dv = surface.evaluate(np.column_stack([uu.ravel(), vv.ravel()]))
    normal = np.cross(du, dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    normal = normal.reshape(shape + (3,))
    # second-order differences along each grid axis (one-sided at the edges)
    normal_u = np.gradient(normal, u, axis=0).reshape(-1, 3)
    normal_v = np.gradient(normal, v, axis=1).reshape(-1, 3)
    second_l = -np.einsum("ij,ij->i", du, normal_u)
    second_m = -0.5 * (np.einsum("ij,ij->i", du, normal_v) + np.einsum("ij,ij->i", dv, normal_u))
    second_n = -np.einsum("ij,ij->i", dv, normal_v)
    e, f, g = first_fundamental_form(du, dv)
    det = e * g - f * f
    gaussian = (second_l * second_n - second_m ** 2) / det
    mean = (e * second_n - 2 * f * second_m + g * second_l) / (2 * det)
    return xyz.reshape(shape + (3,)), mean.reshape(shape), gaussian.reshape(shape)


def chordal_deficit_density(mean, gaussian):
    """Relative area deficit per squared edge length, H^2 / 8 + K / 12 (1/mm^2)."""
    return mean ** 2 / 8.0 + gaussian / 12.0


def curvature_size(surface, uv_min, uv_max, h=MESH_SIZE_MM, max_area_error=5e-4, samples=65):
    """A size function keeping flat triangles' relative area deficit under a bound.

    Parameters
    ----------
    surface : Surface
    uv_min, uv_max : array_like, shape (2,)
        Parameter box of the piece (e.g. the box of its trim loops).
    h : float
        Largest edge length, mm (the size where the surface is flat enough).
    max_area_error : float
        Bound on the interior's relative chordal deficit |a^2 (H^2 / 8 + K / 12)|; the
        trim curves' chords add kappa_g a^2 / 12 per unit length on top.
    samples : int
        Curvature samples per axis.

    Returns
    -------
    callable
        xyz (k, 3) -> (k,) mm, the edge length at the nearest sample; pass it as ``h`` to
        :func:`~MTMWorkbench.core.meshing.advancing_front.mesh_piece`.
    """
    u = np.linspace(uv_min[0], uv_max[0], samples)
    v = np.linspace(uv_min[1], uv_max[1], samples)
    xyz, mean, gaussian = curvatures(surface, u, v)
    density = np.abs(chordal_deficit_density(mean, gaussian)).ravel()
    with np.errstate(divide="ignore"):
        sizes = np.minimum(float(h), np.sqrt(max_area_error / density))
    tree = cKDTree(xyz.reshape(-1, 3))

    def size(points):
        return sizes[tree.query(np.asarray(points, dtype=np.float64).reshape(-1, 3))[1]]

    return size
