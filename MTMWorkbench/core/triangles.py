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


def boundary_loops(triangles):
    """The boundary loops of a triangle mesh, longest first, each as the triangles run it
    (the mesh on its left where they are counter-clockwise).

    Parameters
    ----------
    triangles : array_like, shape (m, 3)
        Vertex indices; the mesh must be manifold at its boundary (one boundary edge out of
        every boundary vertex), as a piece's mesh is.

    Returns
    -------
    list of ndarray of int
    """
    t = np.asarray(triangles, dtype=np.int64)
    halfedges = t[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    inner = {(int(a), int(b)) for a, b in halfedges}
    following = {int(a): int(b) for a, b in halfedges if (int(b), int(a)) not in inner}
    loops = []
    while following:
        start = min(following)  # the same loop start on every machine
        loop, node = [start], following.pop(start)
        while node != start:
            loop.append(node)
            node = following.pop(node)
        loops.append(np.array(loop, dtype=np.int64))
    return sorted(loops, key=len, reverse=True)
