"""Slits: a dart's cut from a piece's edge to its apex, made part of the piece's boundary.

A dart is a slit the flattening may open: its two sides are two boundary paths of the mesh
with the same 3D points, free to part in the plane. :func:`slit_boundary` inserts one into
a discretised :class:`~MTMWorkbench.core.meshing.boundary.Boundary` before the advancing
front meshes it: the outer loop runs from the mouth (a node of an edge) along the dart to
the apex and back along its other side to a twin of the mouth, and goes on along the edge.
The two sides lie :data:`SLIT_GAP` apart in the parameter plane (nodes must not coincide
for the mesher), a gap of about a micrometre on the body.

The slit runs in the plane through the mouth and the apex that holds the surface's normal
(a normal section, as the feature lines are), found point by point from a straight line
in (u, v) by Newton steps across it.

Pure numpy; mm.
"""

from dataclasses import replace

import numpy as np

from MTMWorkbench.errors import GeometryError

#: The slit's two sides lie this far apart in (u, v), relative to the boundary's extent.
SLIT_GAP = 1e-7
#: Newton steps putting each slit node on the dart's plane.
NEWTON_STEPS = 8
#: Dense nodes per final node along which the slit's 3D length is measured.
SLIT_OVERSAMPLING = 8


def mouth_node(boundary, edge_name, point):
    """The node of edge ``edge_name`` (not one of its ends) nearest the 3D ``point``."""
    nodes = boundary.edge_nodes.get(edge_name)
    if nodes is None or len(nodes) < 3:
        raise GeometryError(edge_name, "the dart's edge is missing or has no inner node to start from")
    inner = np.asarray(nodes[1:-1])
    return int(inner[np.argmin(np.linalg.norm(boundary.xyz[inner] - np.asarray(point, float), axis=1))])


def project_uv(surface, point, uv_start, steps=20):
    """(u, v) of the surface point nearest ``point``, by Gauss-Newton from ``uv_start``."""
    uv = np.asarray(uv_start, dtype=float).copy()
    point = np.asarray(point, dtype=float)
    for _ in range(steps):
        xyz, du, dv = surface.evaluate(uv[None])
        jacobian = np.column_stack([du[0], dv[0]])
        step, *_ = np.linalg.lstsq(jacobian, point - xyz[0], rcond=None)
        uv += step
        if np.linalg.norm(jacobian @ step) < 1e-9:
            break
    return uv


def slit_path(surface, mouth_uv, apex_uv, spacing):
    """The slit's nodes from the mouth to the apex in (u, v), shape (k + 1, 2), on the
    plane through both that holds the surface normal at its middle, about ``spacing`` mm
    apart along the slit on the body.

    Equal steps in (u, v) are not equal on the body where the surface's parameters stretch
    (a shoulder's top, nearly level, lies between few sections): there they left edges of
    three times the spacing, and slivers beside them that the flattening folds. The nodes
    are spaced by the slit's own 3D length instead.
    """
    mouth_uv, apex_uv = np.asarray(mouth_uv, float), np.asarray(apex_uv, float)
    ends, du, dv = surface.evaluate(np.vstack([mouth_uv, apex_uv, 0.5 * (mouth_uv + apex_uv)]))
    chord = ends[1] - ends[0]
    length = float(np.linalg.norm(chord))
    if not length > 0:
        raise GeometryError("dart", "its mouth and apex are the same point")
    normal = np.cross(du[2], dv[2])
    plane = np.cross(chord, normal)
    plane /= np.linalg.norm(plane)
    across = np.array([-(apex_uv - mouth_uv)[1], (apex_uv - mouth_uv)[0]])

    def onto_plane(t):
        """Nodes at line parameters ``t`` (0 < t < 1), slid across the line onto the plane."""
        uv = mouth_uv + t[:, None] * (apex_uv - mouth_uv)
        for _ in range(NEWTON_STEPS):
            xyz, du, dv = surface.evaluate(uv)
            off = (xyz - ends[0]) @ plane
            slope = (du * across[0] + dv * across[1]) @ plane
            uv = uv - (off / np.where(np.abs(slope) > 1e-12, slope, 1e-12))[:, None] * across
        return uv

    k = max(2, int(np.ceil(length / spacing)))
    # The slit's 3D length along a dense run of nodes, then k steps of equal length on it.
    dense_t = np.linspace(0.0, 1.0, SLIT_OVERSAMPLING * k + 1)
    dense = np.vstack([mouth_uv, onto_plane(dense_t[1:-1]), apex_uv])
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(surface.evaluate(dense)[0], axis=0), axis=1))])
    k = max(2, int(np.ceil(along[-1] / spacing)))
    t = np.interp(np.linspace(0.0, along[-1], k + 1), along, dense_t)
    return np.vstack([mouth_uv, onto_plane(t[1:-1]), apex_uv])


def slit_boundary(boundary, surface, edge_name, mouth, apex_uv, spacing, name):
    """The boundary with a slit from node ``mouth`` of edge ``edge_name`` to ``apex_uv``.

    Parameters
    ----------
    boundary : Boundary
        Discretised; ``mouth`` must be an inner node of ``edge_name`` on the outer loop.
    surface : Surface
    edge_name : str
    mouth : int
        Node index (see :func:`mouth_node`).
    apex_uv : array_like, shape (2,)
        The slit's end inside the piece.
    spacing : float
        Target node spacing along the slit, mm.
    name : str
        The dart's name: its sides become edges ``name + ":a"`` (mouth to apex) and
        ``name + ":b"`` (apex to the mouth's twin); ``edge_name`` becomes ``edge_name + ":1"``
        (its start to the mouth) and ``edge_name + ":2"`` (the twin to its end), each in
        the edge's own direction.

    Returns
    -------
    Boundary
    """
    edge = np.asarray(boundary.edge_nodes[edge_name])
    at = np.flatnonzero(edge == mouth)
    if len(at) != 1 or at[0] in (0, len(edge) - 1):
        raise GeometryError(edge_name, f"dart {name}: its mouth is not an inner node of the edge")
    outer = list(boundary.loops[0])
    if mouth not in outer:
        raise GeometryError(edge_name, f"dart {name}: only the outer loop can hold a dart")
    position = outer.index(mouth)
    next_node = outer[(position + 1) % len(outer)]
    path = slit_path(surface, boundary.uv[mouth], apex_uv, spacing)
    extent = float(np.ptp(boundary.uv, axis=0).max())
    gap = SLIT_GAP * extent
    # The piece lies left of the loop: side a (out to the apex) has the piece on its left,
    # side b (back) on its right, so side b lies a gap to the right of side a.
    tangent = np.gradient(path, axis=0)
    right = np.column_stack([tangent[:, 1], -tangent[:, 0]])
    right /= np.linalg.norm(right, axis=1, keepdims=True)
    side_a = path[1:]
    side_b = path[1:-1][::-1] + gap * right[1:-1][::-1]
    along_edge = boundary.uv[next_node] - boundary.uv[mouth]
    twin = boundary.uv[mouth] + gap * along_edge / np.linalg.norm(along_edge)
    new_uv = np.vstack([side_a, side_b, twin[None]])
    new_xyz = surface.evaluate(new_uv)[0]
    n = len(boundary.uv)
    ids_a = n + np.arange(len(side_a))
    ids_b = n + len(side_a) + np.arange(len(side_b))
    twin_id = n + len(side_a) + len(side_b)
    apex_id = int(ids_a[-1])
    loop = np.array(outer[:position + 1] + ids_a.tolist() + ids_b.tolist() + [twin_id] + outer[position + 1:],
                    dtype=np.int64)
    edge_nodes = dict(boundary.edge_nodes)
    del edge_nodes[edge_name]
    forward = edge[at[0] + 1] == next_node  # does the loop run the edge in its own direction?
    first, second = edge[:at[0] + 1], edge[at[0]:].copy()
    if forward:
        second[0] = twin_id
    else:  # the loop meets the edge's end first: the twin starts the edge's first part
        first = first.copy()
        first[-1] = twin_id
    edge_nodes[edge_name + ":1"], edge_nodes[edge_name + ":2"] = first, second
    edge_nodes[name + ":a"] = np.concatenate([[mouth], ids_a])
    edge_nodes[name + ":b"] = np.concatenate([[apex_id], ids_b, [twin_id]])
    return replace(boundary, uv=np.vstack([boundary.uv, new_uv]), xyz=np.vstack([boundary.xyz, new_xyz]),
                   loops=[loop] + list(boundary.loops[1:]), edge_nodes=edge_nodes)


def close_slit(mesh, name, edge_name):
    """The mesh with dart ``name``'s slit sewn shut, as if it had never been cut.

    The slit's two sides hold the same points (a micrometre apart), node for node: each
    node of side b is replaced by its partner on side a, so a dart that will not open is
    left out without meshing the piece again (the seams keep their nodes, and the
    triangles round the slit their shapes).

    Parameters
    ----------
    mesh : PieceMeshResult
        Meshed with the slit (:func:`slit_boundary`): its ``boundary_nodes`` hold
        ``name + ":a"``, ``name + ":b"``, ``edge_name + ":1"`` and ``edge_name + ":2"``.
    name, edge_name : str
        The dart's name and the name of the edge its mouth lies on.

    Returns
    -------
    mesh : PieceMeshResult
        A new mesh: side b's nodes gone (the others renumbered, in order, except that side
        a's, now inside the piece, follow the boundary nodes), ``edge_name`` one edge again,
        the outer loop without the slit. ``uv`` may be None (a mesh read back from a
        document has no parameters).
    renumber : ndarray of int, shape (n,)
        The new index of every node of ``mesh`` (side b's: their partners').
    """
    nodes = dict(mesh.boundary_nodes)
    try:
        side_a = np.asarray(nodes.pop(name + ":a"))  # mouth -> apex
        side_b = np.asarray(nodes.pop(name + ":b"))  # apex -> twin
        first, second = np.asarray(nodes.pop(edge_name + ":1")), np.asarray(nodes.pop(edge_name + ":2"))
    except KeyError as exc:
        raise GeometryError(name, f"the mesh has no slit of this dart (no boundary line {exc.args[0]})") from None
    partner = side_b[::-1]  # twin -> apex, node for node with side a
    if len(partner) != len(side_a) or partner[-1] != side_a[-1]:
        raise GeometryError(name, "the slit's two sides do not pair node for node")
    n = len(mesh.vertices)
    merged = np.arange(n)
    merged[partner[:-1]] = side_a[:-1]
    gone = np.zeros(n, bool)
    gone[partner[:-1]] = True
    inside = np.zeros(n, bool)
    inside[side_a[1:]] = True
    boundary = np.zeros(n, bool)
    boundary[:mesh.n_boundary] = True
    order = np.concatenate([np.flatnonzero(boundary & ~gone & ~inside), side_a[1:],
                            np.flatnonzero(~boundary & ~gone & ~inside)])
    renumber = np.full(n, -1, dtype=np.int64)
    renumber[order] = np.arange(len(order))
    renumber = renumber[merged]

    nodes = {key: renumber[np.asarray(path)] for key, path in nodes.items()}
    # the edge's two parts meet at the mouth and its twin, one and the same node now
    nodes[edge_name] = renumber[np.concatenate([first, second[1:]])]
    loops = []
    for loop in mesh.boundary_loops:
        loop = np.asarray(loop)
        keep = ~np.isin(loop, np.concatenate([side_a[1:], partner[:-1]]))
        loops.append(renumber[loop[keep]])
    stats = dict(mesh.stats, n_boundary=int((boundary & ~gone & ~inside).sum()))
    uv = None if mesh.uv is None else mesh.uv[order]
    return replace(mesh, vertices=mesh.vertices[order], uv=uv, triangles=renumber[mesh.triangles],
                   boundary_nodes=nodes, boundary_loops=loops, n_boundary=stats["n_boundary"],
                   stats=stats), renumber
