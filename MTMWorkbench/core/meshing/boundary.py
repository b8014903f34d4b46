"""Trim loops of a piece, discretised with a 3D spacing h; seams shared by name.

A piece's domain is given in its surface's parameter plane by closed loops: the outer loop
counterclockwise, holes clockwise, so that the piece is always on the left. Each loop is a
sequence of named edges (:class:`TrimEdge`); each edge is a curve in (u, v), either a
callable ``t -> uv`` on t in [0, 1] (an OCC pcurve from ``face.curveOnSurface(edge)``
rescaled to [0, 1]) or a dense uv polyline.

Edges are discretised so that consecutive nodes are about h apart in 3D (h a constant or a
size function of the point). An edge used by two pieces (a seam) must be discretised once:
an :class:`EdgeBook` keeps the node parameters and 3D points by edge name, and every later
piece using that name takes the same nodes (reversed if it runs the other way), so the
meshes conform along the seam.
"""

from dataclasses import dataclass, field

from scipy.spatial import cKDTree
from typing import Callable, Dict, List, Union

import numpy as np

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.meshing.surfaces import as_uv, points, polygon_area
from MTMWorkbench.defaults import MESH_SIZE_MM

#: A target edge length: a constant (mm) or a vectorised function xyz (k, 3) -> (k,) mm.
Size = Union[float, Callable[[np.ndarray], np.ndarray]]


def target_size(h, xyz):
    """The target edge length (mm) at points ``xyz`` (k, 3), shape (k,), all positive."""
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    if callable(h):
        sizes = np.asarray(h(xyz), dtype=np.float64).reshape(-1)
        sizes = np.broadcast_to(sizes, (len(xyz),)).copy()
    else:
        sizes = np.full(len(xyz), float(h))
    if not np.all(np.isfinite(sizes) & (sizes > 0)):
        raise GeometryError("mesh size", "the target edge length h must be positive and finite")
    return sizes


@dataclass(frozen=True)
class TrimEdge:
    """One edge of a trim loop as one piece sees it.

    Attributes
    ----------
    name : str
        Unique per edge of the whole garment; two pieces naming the same edge share its nodes.
    curve : callable or array_like
        ``curve(t) -> uv`` with t of shape (k,) in [0, 1] and uv of shape (k, 2), or a
        polyline of shape (k, 2), k >= 2, in this piece's parameter plane. For a seam the two
        pieces' curves must be parametrised alike (OCC pcurves of one edge are); polylines are
        parametrised by the fraction of their 3D length.
    reversed : bool
        True when the loop runs the edge from its end (t = 1) to its start (t = 0).
    """

    name: str
    curve: object
    reversed: bool = False

    def parametrised(self, surface):
        """The edge as a function t (k,) in [0, 1] -> uv (k, 2), in its own direction."""
        if callable(self.curve):
            return lambda t: as_uv(self.curve(np.asarray(t, dtype=np.float64)))
        polyline = as_uv(self.curve)
        if len(polyline) < 2:
            raise GeometryError(f"edge {self.name}", "a polyline edge needs at least 2 points")
        chords = np.linalg.norm(np.diff(points(surface, polyline), axis=0), axis=1)
        fraction = np.concatenate([[0.0], np.cumsum(chords)])
        if fraction[-1] <= 0:
            raise GeometryError(f"edge {self.name}", "the polyline has zero length in 3D")
        fraction /= fraction[-1]

        def curve(t):
            t = np.asarray(t, dtype=np.float64).reshape(-1)
            return np.column_stack([np.interp(t, fraction, polyline[:, 0]),
                                    np.interp(t, fraction, polyline[:, 1])])

        return curve


@dataclass
class EdgeNodes:
    """The nodes of one discretised edge, in the edge's own direction (t increasing).

    Attributes
    ----------
    t : ndarray, shape (k,)
        Edge parameters of the nodes, 0 first and 1 last.
    xyz : ndarray, shape (k, 3)
        Their 3D points (mm), as computed by the piece that discretised the edge first.
    """

    t: np.ndarray
    xyz: np.ndarray


def discretise_edge(curve, surface, h, min_segments=1, samples_per_segment=16):
    """Node parameters along an edge, about h apart in 3D.

    The edge is sampled densely, its length is integrated in units of the local h, and nodes
    are put at equal steps of that integral, so spacing follows a size function smoothly.

    Parameters
    ----------
    curve : callable
        t (k,) in [0, 1] -> uv (k, 2), as from :meth:`TrimEdge.parametrised`.
    surface : Surface
    h : float or callable
        Target spacing, mm (see :func:`target_size`).
    min_segments : int
        Fewest segments to cut the edge into.

    Returns
    -------
    EdgeNodes
    """
    coarse = np.linspace(0.0, 1.0, 65)
    xyz = points(surface, curve(coarse))
    length = float(np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum())
    n_dense = int(np.clip(samples_per_segment * length / target_size(h, xyz).min(), 64, 100000))
    dense = np.linspace(0.0, 1.0, n_dense + 1)
    xyz = points(surface, curve(dense))
    sizes = target_size(h, xyz)
    steps = np.linalg.norm(np.diff(xyz, axis=0), axis=1) * 2.0 / (sizes[:-1] + sizes[1:])
    walked = np.concatenate([[0.0], np.cumsum(steps)])
    n_segments = max(int(min_segments), int(round(walked[-1])))
    t = np.interp(np.linspace(0.0, walked[-1], n_segments + 1), walked, dense)
    t[0], t[-1] = 0.0, 1.0
    return EdgeNodes(t=t, xyz=points(surface, curve(t)))


class EdgeBook:
    """Discretised edges by name, so that an edge shared by pieces is discretised once.

    Parameters
    ----------
    h : float or callable
        Target spacing (mm) used for every edge the book discretises.
    seam_tolerance : float
        Largest distance (mm) allowed between a later piece's own point of a shared node and
        the node's stored 3D point (the two pieces' curves must be the same 3D curve).
    """

    def __init__(self, h=MESH_SIZE_MM, seam_tolerance=1e-3):
        self.h = h
        self.seam_tolerance = float(seam_tolerance)
        self.edges: Dict[str, EdgeNodes] = {}

    def nodes(self, edge, surface, min_segments=1):
        """Parameters, uv and 3D points of an edge's nodes in its own direction.

        Returns
        -------
        t : ndarray, shape (k,)
        uv : ndarray, shape (k, 2)
            On this piece's curve, at the stored parameters.
        xyz : ndarray, shape (k, 3)
            The stored points: identical for every piece sharing the edge.
        """
        curve = edge.parametrised(surface)
        stored = self.edges.get(edge.name)
        if stored is None:
            stored = discretise_edge(curve, surface, self.h, min_segments)
            self.edges[edge.name] = stored
            return stored.t, curve(stored.t), stored.xyz
        uv = curve(stored.t)
        gap = float(np.linalg.norm(points(surface, uv) - stored.xyz, axis=1).max())
        if gap > self.seam_tolerance:
            raise GeometryError(f"edge {edge.name}", f"this piece's curve lies {gap:.3g} mm off "
                                "the nodes of the piece that discretised it first")
        return stored.t, uv, stored.xyz


@dataclass
class Boundary:
    """A piece's discretised trim loops.

    Attributes
    ----------
    uv : ndarray, shape (n, 2)
        Boundary nodes in the parameter plane.
    xyz : ndarray, shape (n, 3)
        The same nodes in 3D, mm (for a seam: the points shared with the other piece).
    loops : list of ndarray of int
        Node indices of each closed loop in loop order (the last node joins the first); loop
        0 is the outer loop, counterclockwise in (u, v); the rest are holes, clockwise.
    edge_nodes : dict of str to ndarray of int
        Node indices along each named edge in the edge's own direction, both ends included.
    """

    uv: np.ndarray
    xyz: np.ndarray
    loops: List[np.ndarray]
    edge_nodes: Dict[str, np.ndarray] = field(default_factory=dict)

    def segments(self):
        """Directed boundary segments (k, 2) of node indices, the piece on their left."""
        return np.concatenate([np.column_stack([loop, np.roll(loop, -1)]) for loop in self.loops])


def discretise_boundary(surface, loops, h=MESH_SIZE_MM, book=None, piece="piece", corner_tolerance=1e-3):
    """Discretise a piece's trim loops into a :class:`Boundary`.

    Parameters
    ----------
    surface : Surface
    loops : sequence of sequence of TrimEdge
        Loop 0 the outer loop (counterclockwise in uv), the others holes (clockwise). Each
        edge's end must meet the next edge's start (the last edge's end the first's start).
    h : float or callable
        Target spacing, mm; ignored when ``book`` is given (the book's own h is used).
    book : EdgeBook, optional
        Shared by all pieces of a garment so that seams are discretised once.
    piece : str
        Name used in error messages.
    corner_tolerance : float
        Largest 3D gap (mm) between consecutive edges of a loop.

    Returns
    -------
    Boundary
    """
    book = EdgeBook(h) if book is None else book
    uv_parts, xyz_parts, loop_indices, edge_nodes = [], [], [], {}
    n_nodes = 0
    for loop_number, loop in enumerate(loops):
        loop = list(loop)
        if not loop:
            raise GeometryError(piece, f"trim loop {loop_number} has no edges")
        loop_ids = []
        last_xyz = None  # set by each edge for the next one's corner check (the first edge has none)
        for edge_number, edge in enumerate(loop):
            if edge.name in edge_nodes:
                raise GeometryError(piece, f"edge {edge.name} appears twice in the piece")
            # a loop needs at least three nodes: a loop of one or two edges cuts them more
            _, uv, xyz = book.nodes(edge, surface, min_segments=max(1, 4 - len(loop)))
            if edge.reversed:
                uv, xyz = uv[::-1], xyz[::-1]
            ids = np.empty(len(uv), dtype=np.int64)
            start, stop = 0, len(uv)
            if edge_number > 0:  # the corner node is the previous edge's last node
                _check_corner(piece, loop[edge_number - 1], edge, last_xyz, xyz[0],
                              corner_tolerance)
                ids[0] = loop_ids[-1]
                start = 1
            else:
                first_xyz = xyz[0]
            closing = edge_number == len(loop) - 1
            if closing:  # the last node is the loop's first node
                _check_corner(piece, edge, loop[0], xyz[-1], first_xyz, corner_tolerance)
                stop -= 1
            ids[start:stop] = n_nodes + np.arange(stop - start)
            n_nodes += stop - start
            uv_parts.append(uv[start:stop])
            xyz_parts.append(xyz[start:stop])
            loop_ids.extend(ids[start:stop].tolist())
            if closing:
                ids[-1] = loop_ids[0]
            last_xyz = xyz[-1]
            edge_nodes[edge.name] = ids[::-1].copy() if edge.reversed else ids
        loop_indices.append(np.array(loop_ids, dtype=np.int64))
    boundary = Boundary(uv=np.concatenate(uv_parts), xyz=np.concatenate(xyz_parts),
                        loops=loop_indices, edge_nodes=edge_nodes)
    _check_orientation(piece, boundary)
    _check_no_crossings(piece, boundary)
    return boundary


def _check_corner(piece, edge, next_edge, end_xyz, start_xyz, tolerance):
    gap = float(np.linalg.norm(end_xyz - start_xyz))
    if gap > tolerance:
        raise GeometryError(piece, f"edge {edge.name} ends {gap:.3g} mm from where edge "
                            f"{next_edge.name} starts: the trim loop is not closed")


def _check_orientation(piece, boundary):
    for loop_number, loop in enumerate(boundary.loops):
        if len(loop) < 3:
            raise GeometryError(piece, f"trim loop {loop_number} has fewer than 3 nodes")
        area = polygon_area(boundary.uv[loop])
        if loop_number == 0 and area <= 0:
            raise GeometryError(piece, "the outer trim loop must run counterclockwise in (u, v)")
        if loop_number > 0 and area >= 0:
            raise GeometryError(piece, f"hole {loop_number} must run clockwise in (u, v)")


def _check_no_crossings(piece, boundary):
    """Raise if any two boundary segments cross or touch (other than neighbours at a node)."""
    segments = boundary.segments()
    start, end = boundary.uv[segments[:, 0]], boundary.uv[segments[:, 1]]
    lengths = np.linalg.norm(end - start, axis=1)
    # segments that meet are within a segment length of each other's midpoints
    pairs = cKDTree(0.5 * (start + end)).query_pairs(float(lengths.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    shared = ((segments[i, :, None] == segments[j, None, :]).any(axis=(1, 2)))
    i, j = i[~shared], j[~shared]
    a, b, c, d = start[i], end[i], start[j], end[j]

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    def on_segment(p, q, r):
        """r lies on segment pq (within a relative tolerance)."""
        pq, pr = q - p, r - p
        squared = np.einsum("ij,ij->i", pq, pq)
        t = np.einsum("ij,ij->i", pr, pq) / squared
        return (np.abs(orient(p, q, r)) <= 1e-9 * squared) & (t >= 0) & (t <= 1)

    d1, d2, d3, d4 = orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d)
    crossing = ((d1 * d2 < 0) & (d3 * d4 < 0)) | on_segment(a, b, c) | on_segment(a, b, d) \
        | on_segment(c, d, a) | on_segment(c, d, b)
    if np.any(crossing):
        k = int(np.flatnonzero(crossing)[0])
        where = 0.5 * (a[k] + b[k])
        raise GeometryError(piece, f"trim loops cross or touch near uv ({where[0]:.6g}, "
                            f"{where[1]:.6g})")
