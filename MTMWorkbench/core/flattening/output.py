"""The result of a flattening, :class:`FlatPieceResult`, and the turn that puts the
grain upright."""

from dataclasses import dataclass, field
from typing import List

import numpy as np

from MTMWorkbench.core.flattening.materials import tangent_grain


@dataclass
class FlatPieceResult:
    """A mesh piece laid flat.

    Attributes
    ----------
    uv : ndarray, shape (n, 2), float64
        Flat position of every input vertex, same order (mm).
    energy : float
        Spring energy W of eq. 1 with the stiffness EA actually used (EA x mm).
    energy_unit : float
        The same energy with EA = 1 on every edge (mm), comparable between flatteners.
    edge_strain : ndarray, shape (k,), float64
        Signed strain ``(l2d - l3d) / l3d`` of every edge of ``edges``.
    edges : ndarray, shape (k, 2), int64
        Mesh edges, vertex indices ``i < j``, sorted (see :func:`mesh_edges`).
    area_3d, area_2d : float
        Surface area of the mesh and of the flat piece (mm^2).
    area_error_pct : float
        ``100 (area_2d - area_3d) / area_3d``.
    flips : int
        Triangles whose orientation is reversed (or collapsed) in the plane.
    iterations : int
        Solver iterations (Newton-type steps, or relaxation sweeps).
    seconds : float
        Wall time of :func:`flatten`.
    method : str
        ``"newton"`` or ``"relax"``.
    triangles : ndarray, shape (m, 3), int64
        The input triangles, consistently oriented so that every one is counter-clockwise
        in ``uv`` (reorders a triangle's vertices only where the input orientation was
        inconsistent).
    rest_lengths : ndarray, shape (k,)
        3D edge lengths (mm).
    stiffness : ndarray, shape (k,)
        EA used on every edge.
    converged : bool
        The solver met ``tol`` before ``max_iterations``.
    warnings : list of str
    """

    uv: np.ndarray
    energy: float
    energy_unit: float
    edge_strain: np.ndarray
    edges: np.ndarray
    area_3d: float
    area_2d: float
    area_error_pct: float
    flips: int
    iterations: int
    seconds: float
    method: str
    triangles: np.ndarray = None
    rest_lengths: np.ndarray = None
    stiffness: np.ndarray = None
    converged: bool = True
    warnings: List[str] = field(default_factory=list)

    @property
    def rms_strain_pct(self):
        """Length-weighted RMS strain in %, ``sqrt(W_unit / (1/2 sum l3d))``."""
        return 100.0 * float(np.sqrt(2.0 * self.energy_unit / self.rest_lengths.sum()))

    @property
    def max_strain_pct(self):
        """Largest absolute edge strain in %."""
        return 100.0 * float(np.abs(self.edge_strain).max())

    @property
    def p99_strain_pct(self):
        """The absolute edge strain that 99 % of the piece's edge length stays within, %.

        The largest strain is one edge's: where a dart ends inside a piece with an opening,
        the plane has a cone point the body has not, and the strain round it grows as the
        mesh is refined; this one is the piece's."""
        strain = np.abs(self.edge_strain)
        order = np.argsort(strain, kind="stable")
        weight = np.cumsum(self.rest_lengths[order])
        return 100.0 * float(strain[order][np.searchsorted(weight, 0.99 * weight[-1])])


def turn_upright(uv, vertices, triangles, triangle_areas, up):
    """Rotate uv so that the 3D direction ``up`` (3,) or (m, 3) points along +v.

    Each triangle maps ``up`` (projected into its plane) by its own 3D -> 2D map; the
    area-weighted mean of the images gives the rotation. Left as is when ``up`` is
    normal to the piece on average. Then translated so that min(u) = min(v) = 0.
    """
    tangent = tangent_grain(up, vertices, triangles)
    p = vertices[triangles]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    q = uv[triangles]
    f1, f2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    # Coefficients of the tangent in the basis (e1, e2), by the 2x2 Gram system.
    g11, g12, g22 = (np.einsum("ij,ij->i", a, b) for a, b in ((e1, e1), (e1, e2), (e2, e2)))
    r1, r2 = np.einsum("ij,ij->i", e1, tangent), np.einsum("ij,ij->i", e2, tangent)
    det = g11 * g22 - g12 * g12
    alpha, beta = (g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det
    image = alpha[:, None] * f1 + beta[:, None] * f2
    mean = (image * triangle_areas[:, None]).sum(axis=0)
    spread = float((np.linalg.norm(image, axis=1) * triangle_areas).sum())
    if np.linalg.norm(mean) > 0.1 * spread:
        turn = np.pi / 2 - np.arctan2(mean[1], mean[0])
        c, s = np.cos(turn), np.sin(turn)
        uv = uv @ np.array([[c, s], [-s, c]])
    return uv - uv.min(axis=0)
