"""The springs of eq. 1 and the area of a flat piece: factorised graph Laplacians, the
spring energy, signed and enclosed areas, folded triangles and the exact flip bound of a
step."""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.flattening.common import STAGE, TIE_TOLERANCE


class LaplacianSolver:
    """Factorised spring Laplacian, solving for a (n, 2) right side with the mean of the
    solution removed (translations cost nothing)."""

    def __init__(self, laplacian):
        self.lu = factor_pinned(laplacian)

    def __call__(self, rhs):
        x = solve_pinned(self.lu, rhs)
        return x - x.mean(axis=0)


def factor_pinned(laplacian):
    """Sparse LU of a connected graph Laplacian with its first node pinned (the rest is
    positive definite, so the solve is exact, with no regularising shift)."""
    return factor_definite(laplacian.tocsc()[1:, 1:])


def factor_definite(matrix):
    """Sparse LU of a symmetric positive definite matrix, in symmetric mode."""
    return splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                options=dict(SymmetricMode=True))


def solve_pinned(lu, rhs):
    """Solution of L x = rhs (rhs summing to zero) with x[0] = 0."""
    x = np.zeros(rhs.shape)
    x[1:] = lu.solve(np.ascontiguousarray(rhs[1:]))
    return x


class Springs:
    """The struts of eq. 1: edges, rest lengths l3d and stiffness EA; ``lines`` (optional,
    :class:`~.held_lines.LineStruts`): lines across the piece held at their length, which
    only the global solver's objective sees (one strut per line: the Laplacian
    preconditioner has no use for it)."""

    def __init__(self, edges, rest_lengths, stiffness, n, lines=None):
        self.i, self.j = edges[:, 0], edges[:, 1]
        self.rest = rest_lengths
        self.k = stiffness
        self.k_over_rest = stiffness / rest_lengths
        self.n = n
        self.lines = lines

    def lengths(self, uv):
        d = uv[self.j] - uv[self.i]
        return d, np.sqrt(np.einsum("ij,ij->i", d, d))

    def energy(self, uv):
        stretch = self.lengths(uv)[1] - self.rest
        return 0.5 * float(np.dot(self.k_over_rest, stretch * stretch))

    def laplacian(self):
        """Weighted graph Laplacian sum k/l (e_i - e_j)(e_i - e_j)^T, shape (n, n).

        It bounds the spring Hessian from above on each axis, hence a safe preconditioner.
        """
        w = self.k_over_rest
        i, j = self.i, self.j
        return sp.coo_matrix((np.concatenate([w, w, -w, -w]),
                              (np.concatenate([i, j, i, j]), np.concatenate([i, j, j, i]))),
                             shape=(self.n, self.n)).tocsc()


def signed_double_areas(uv, triangles):
    p0, p1, p2 = uv[triangles[:, 0]], uv[triangles[:, 1]], uv[triangles[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    return e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]


def enclosed_area(uv, boundary):
    """Signed area enclosed by the directed boundary edges (shoelace), mm^2."""
    pa, pb = uv[boundary[:, 0]], uv[boundary[:, 1]]
    return 0.5 * float(np.sum(pa[:, 0] * pb[:, 1] - pb[:, 0] * pa[:, 1]))


def start_area(uv, boundary, band):
    """Area enclosed by a start of the solvers; GeometryError where it is none.

    A layout collapsed onto a line has an area of zero whose sign rounding decides (and
    scaling it into the band would blow it up): below ``TIE_TOLERANCE`` of the 3D area it
    counts as none.
    """
    area = enclosed_area(uv, boundary)
    if not area > TIE_TOLERANCE * band.area_3d:
        raise GeometryError(STAGE, "the flattening encloses no area: a closed band (a tube "
                            "round the body) must be cut open first")
    return area


def count_folded(uv, triangles, areas_3d):
    """Triangles reversed or collapsed in uv: flat area at most ``TIE_TOLERANCE`` of the
    3D area (a zero area's sign is rounding's)."""
    return int(np.sum(0.5 * signed_double_areas(uv, triangles) <= TIE_TOLERANCE * areas_3d))


def area_gradient(uv, boundary, n):
    a, b = boundary[:, 0], boundary[:, 1]
    pa, pb = uv[a], uv[b]
    grad = np.empty((n, 2))
    grad[:, 0] = 0.5 * (np.bincount(a, pb[:, 1], n) - np.bincount(b, pa[:, 1], n))
    grad[:, 1] = 0.5 * (np.bincount(b, pa[:, 0], n) - np.bincount(a, pb[:, 0], n))
    return grad


def flip_roots(side1, side2, direction1, direction2):
    """Step t at which each triangle would first collapse, (m,) (inf: never, or already
    collapsed).

    ``side1``, ``side2`` (m, 2) are the sides corner0->1 and corner0->2 of every
    triangle, ``direction1``, ``direction2`` their change per unit step. The doubled
    signed area along the step is c0 + c1 t + c2 t^2; the first positive root is the
    bound (Smith & Schaefer 2015).
    """
    def cross(x, y):
        return x[:, 0] * y[:, 1] - x[:, 1] * y[:, 0]

    c0 = cross(side1, side2)
    c1 = cross(side1, direction2) + cross(direction1, side2)
    c2 = cross(direction1, direction2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        linear = np.abs(c2) <= 1e-12 * (np.abs(c0) + np.abs(c1))
        lin_root = np.where(c1 < 0, -c0 / c1, np.inf)
        disc = c1 * c1 - 4.0 * c2 * c0
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (c1 + np.where(c1 >= 0, sq, -sq))  # numerically stable pair of roots
        r1 = np.where(q / c2 > 0, q / c2, np.inf)
        r2 = np.where(c0 / q > 0, c0 / q, np.inf)
        quad_root = np.where(disc >= 0, np.minimum(r1, r2), np.inf)
        roots = np.where(linear, lin_root, quad_root)
    return np.where(c0 > 0, roots, np.inf)
