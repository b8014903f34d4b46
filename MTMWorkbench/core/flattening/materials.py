"""Materials: EA per edge, orthotropic fabric (warp / weft along a grain) and the stiffer
structure lines."""

import numpy as np

from MTMWorkbench.core.flattening.topology import path_edges


def base_stiffness(edge_stiffness, edges, vertices):
    """EA per edge from None (1), a number, an array (k,) or a callable(edges, vertices)."""
    k = len(edges)
    if edge_stiffness is None:
        return np.ones(k)
    if callable(edge_stiffness):
        edge_stiffness = edge_stiffness(edges, vertices)
    values = np.asarray(edge_stiffness, dtype=np.float64)
    if values.ndim == 0:
        values = np.full(k, float(values))
    if values.shape != (k,):
        raise ValueError(f"edge_stiffness must be a number or have shape ({k},) in the order "
                         f"of mesh_edges(triangles), got shape {values.shape}")
    if not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise ValueError("edge_stiffness must be finite and positive")
    return values


def tangent_grain(grain, vertices, triangles):
    """Unit grain direction in the plane of every triangle, (m, 3); rows of zeros where
    the grain is normal to the triangle."""
    grain = np.asarray(grain, dtype=np.float64)
    m = len(triangles)
    if grain.shape == (3,):
        grain = np.broadcast_to(grain, (m, 3))
    if grain.shape != (m, 3) or not np.all(np.isfinite(grain)):
        raise ValueError(f"grain must be a 3D direction or have shape ({m}, 3)")
    p = vertices[triangles]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    tangent = grain - np.einsum("ij,ij->i", grain, normal)[:, None] * normal
    size = np.linalg.norm(tangent, axis=1)
    ok = size > 1e-9 * np.maximum(np.linalg.norm(grain, axis=1), 1e-300)
    tangent[ok] /= size[ok][:, None]
    tangent[~ok] = 0.0
    return tangent


def orthotropic_factor(tangent_grain, vertices, triangles, triangle_edges, edges, warp_weft):
    """Stiffness factor of every edge of an orthotropic fabric.

    After McCartney, Hinds & Chong (2005) the tensile stiffness of a woven fabric
    depends on the direction: ``warp`` along the grain, ``weft`` across it. An edge at
    angle theta to the grain (in each of its triangles' planes) gets
    ``warp cos^2 theta + weft sin^2 theta``, the mean over its triangles. The shear
    (bias) stiffness of real fabric is lower still; the strut model has no shear term.
    """
    warp, weft = (float(v) for v in warp_weft)
    if not (warp > 0 and weft > 0):
        raise ValueError("warp_weft stiffnesses must be positive")
    k = len(edges)
    p = vertices[triangles]
    side = np.roll(p, -1, axis=1) - p  # side s: corner s -> s+1, shape (m, 3, 3)
    cos = np.einsum("msj,mj->ms", side, tangent_grain) / np.linalg.norm(side, axis=2)
    # Where the grain is undefined (normal to the triangle) count the side as bias.
    cos2 = np.where((tangent_grain == 0).all(axis=1)[:, None], 0.5, cos ** 2)
    side_edge = triangle_edges.ravel()
    mean_cos2 = np.bincount(side_edge, cos2.ravel(), k) / np.bincount(side_edge, minlength=k)
    return warp * mean_cos2 + weft * (1.0 - mean_cos2)


def structure_mask(structure_edges, edges, n):
    """Edges along the structure lines: each item a path of vertex indices (an edge
    list is a list of two-vertex paths). Returns a boolean mask (k,)."""
    mask = np.zeros(len(edges), dtype=bool)
    for number, path in enumerate(structure_edges):
        mask[path_edges(path, f"structure line {number}", edges, n)[1]] = True
    return mask
