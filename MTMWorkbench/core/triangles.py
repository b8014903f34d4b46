"""Triangle measures shared by the mesher, the flattener and the pattern (pure numpy)."""

import numpy as np


def triangle_areas(vertices, triangles):
    """Area of each triangle of a mesh in 3D, mm^2.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        mm.
    triangles : array_like, shape (m, 3)
        Vertex indices.

    Returns
    -------
    ndarray, shape (m,)
    """
    p = np.asarray(vertices, dtype=np.float64)[np.asarray(triangles)]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
