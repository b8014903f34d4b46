"""Bend struts: a structure line keeps its shape on the pattern as well as its length.

Each edge of a structure line is a stiff strut (it keeps its 3D length), joined to the
next by a free hinge. Where the piece around the line has to give (a dome's rim is too long
for the flat piece inside it), a chain of stiff links with free hinges buckles rather than
shortening: the flattening folded a waistline into a 5 mm tooth at one node (a turn of 58
degrees where the body's waist runs smooth) and a dart's leg by 95 degrees on a heavy
woman's front, all its edges still their 3D length.

A strut across each inside node of a line, from the node before it to the node after, holds
the line's turn there. Its rest length is the chord the two edges make when laid flat at
the line's own turn on the surface (its geodesic turn: the two edges projected on the
surface's tangent plane at the node), what the line's shape is in an exact flattening of a
developable piece; the 3D chord would also count the line's bending with the surface
(round a cylinder a straight line on the pattern). Its stiffness is a tenth of the lines'
(:data:`MTMWorkbench.defaults.BEND_STIFFNESS` times theirs): where the piece is not
developable a line's turns must change (the rim of a spherical cap of 60 degrees turns twice
as much on the pattern as on the sphere), and they change spread along the line instead of
at one hinge.
"""

import numpy as np


def vertex_normals(vertices, triangles):
    """Area-weighted unit normals (n, 3) of consistently oriented ``triangles``."""
    corners = vertices[triangles]
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, triangles[:, k], face)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def bend_struts(paths, vertices, triangles):
    """The struts across the inside nodes of structure lines.

    Parameters
    ----------
    paths : sequence of array_like of int
        The structure lines, each a path of vertex indices; paths of fewer than three
        nodes have no inside node.
    vertices : ndarray, shape (n, 3)
        Positions (mm).
    triangles : ndarray, shape (m, 3), int
        The mesh, consistently oriented (its normals give the tangent planes).

    Returns
    -------
    pairs : ndarray, shape (q, 2), int64
        The nodes before and after each inside node.
    rest : ndarray, shape (q,)
        The chord (mm) of the node's two edges laid flat at the line's geodesic turn there;
        the 3D chord where an edge runs along the normal (no tangent direction).
    """
    normals = vertex_normals(vertices, triangles)
    pairs, rest = [], []
    for path in paths:
        path = np.asarray(path, dtype=np.int64)
        if len(path) < 3:
            continue
        before, node, after = path[:-2], path[1:-1], path[2:]
        n = normals[node]
        into, out = vertices[node] - vertices[before], vertices[after] - vertices[node]
        lengths = np.stack([np.linalg.norm(into, axis=1), np.linalg.norm(out, axis=1)], axis=1)
        flat = []
        for edge in (into, out):
            tangent = edge - np.einsum("ij,ij->i", edge, n)[:, None] * n
            flat.append(tangent / np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-300))
        chord = np.linalg.norm(lengths[:, :1] * flat[0] + lengths[:, 1:] * flat[1], axis=1)
        tangential = np.minimum(np.linalg.norm(flat[0], axis=1), np.linalg.norm(flat[1], axis=1)) > 0.5
        chord_3d = np.linalg.norm(vertices[after] - vertices[before], axis=1)
        pairs.append(np.stack([before, after], axis=1))
        rest.append(np.where(tangential, chord, chord_3d))
    if not pairs:
        return np.zeros((0, 2), dtype=np.int64), np.zeros(0)
    return np.concatenate(pairs), np.concatenate(rest)


def excess_turns(path, vertices, triangles, uv):
    """How far a line turns on the pattern past its own turn on the surface, at each inside
    node: a tooth's one node stands out (degrees, shape (len(path) - 2,); 0 for a shorter
    path).

    Parameters
    ----------
    path : array_like of int
        The line's vertex indices.
    vertices : ndarray, shape (n, 3)
        The surface mesh (mm); ``triangles`` (m, 3), consistently oriented.
    uv : ndarray, shape (n, 2)
        Its flattening (mm).
    """
    path = np.asarray(path, dtype=np.int64)
    if len(path) < 3:
        return np.zeros(0)
    _, rest = bend_struts([path], vertices, triangles)
    edges = np.linalg.norm(np.diff(vertices[path], axis=0), axis=1)
    a, b = edges[:-1], edges[1:]
    own = np.degrees(np.arccos(np.clip((rest ** 2 - a ** 2 - b ** 2) / np.maximum(2.0 * a * b, 1e-300), -1.0, 1.0)))
    heading = np.diff(uv[path], axis=0)
    angle = np.degrees(np.arctan2(heading[:, 1], heading[:, 0]))
    turn = np.abs((np.diff(angle) + 180.0) % 360.0 - 180.0)
    return turn - own
