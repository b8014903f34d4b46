"""Advancing-front triangulation of a piece in its parameter plane, in the surface metric.

The method's steps (George & Seveno 1994; Lee 1999 for the metric): the front starts as
the discretised boundary; the smallest front edge is taken (a heap); the ideal point of an
equilateral triangle on it is placed in the local metric (the first fundamental form), so
that the triangle is near-equilateral in 3D with edge length h; an existing front node
near that point is taken instead when there is one; a candidate whose triangle crosses the
front or holds a front node is rejected and the next candidate tried; the triangle is added,
the front updated, and so on until the front is empty. Validity tests are done in (u, v)
(straight segments there); lengths and shapes in the metric.

Speed: the loop is plain Python on lists and dicts, no numpy per candidate. The metric and
the size function are sampled once, vectorised, on a grid over the piece and looked up
bilinearly; front nodes and front edges sit in uniform-grid hashes so each step only looks
at its neighbourhood (near n log n overall, the log from the heap).

Working coordinates: (u, v) is scaled per axis so that the metric is about the identity on
average (x = (u - u0) sqrt(E_median), y = (v - v0) sqrt(G_median)); a cylinder's angle and
height then both read in mm and one grid cell size suits both axes.
"""

import heapq
import math
import time
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np
from scipy.spatial import cKDTree

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.meshing.boundary import discretise_boundary, target_size
from MTMWorkbench.core.meshing.surfaces import first_fundamental_form
from MTMWorkbench.core.meshing import quality
from MTMWorkbench.defaults import MESH_SIZE_MM

_EDGE_KEY = 1 << 32  # a directed front edge (a, b) is the int a * _EDGE_KEY + b
_CELL_KEY = 1 << 20  # a grid cell (i, j) is the int i * _CELL_KEY + j

# Candidate rules, as fractions of the local target length d (metric).
_SNAP = 0.7          # existing front nodes this near the ideal point are tried before it
_NODE_CLEARANCE = 0.55  # the ideal point is not placed this near another front node
_EDGE_CLEARANCE = 0.3   # ... nor this near a front edge
_WIDE_SEARCH = 2.5   # radius of the last-resort search among existing nodes


@dataclass
class PieceMeshResult:
    """A triangulated piece.

    Attributes
    ----------
    vertices : ndarray, shape (n, 3)
        mm. The first ``n_boundary`` are the boundary nodes, exactly as discretised (for a
        seam: the 3D points shared with the neighbouring piece).
    uv : ndarray, shape (n, 2)
        Parameters of the vertices.
    triangles : ndarray, shape (m, 3), int64
        Counterclockwise in (u, v), so each triangle's normal agrees with du x dv.
    boundary_nodes : dict of str to ndarray of int
        Vertex indices along each named trim edge, in the edge's own direction.
    boundary_loops : list of ndarray of int
        Vertex indices of each trim loop (outer first), in loop order.
    n_boundary : int
    stats : dict
        Counts, angles, areas and timings (see :func:`mesh_piece`).
    """

    vertices: np.ndarray
    uv: np.ndarray
    triangles: np.ndarray
    boundary_nodes: Dict[str, np.ndarray]
    boundary_loops: List[np.ndarray]
    n_boundary: int
    stats: dict = field(default_factory=dict)


class MetricField:
    """Scaled working coordinates, metric and target size over a piece's parameter box.

    Parameters
    ----------
    surface : Surface
    uv_min, uv_max : array_like, shape (2,)
        The parameter box to cover (the boundary's bounding box).
    h : float or callable
        Target edge length, mm (see :func:`~MTMWorkbench.core.meshing.boundary.target_size`).
    max_samples : int
        Most grid samples per axis.
    boundary_xyz : ndarray, shape (k, 3), optional
        Boundary nodes (mm). With ``boundary_spacing``, the target size is graded away from
        them: within distance r of a node of spacing b it is kept in [b - g r, b + g r]
        (g = ``grading``), so a boundary finer or coarser than h blends into the interior
        instead of forcing badly shaped triangles.
    boundary_spacing : ndarray, shape (k,), optional
        Mean length (mm) of the boundary segments at each node.
    grading : float
        Largest change of target size per mm of distance; a size function changing faster
        (a jump from fine to coarse) is made finer next to its fine part.

    Attributes
    ----------
    scale : ndarray, shape (2,)
        Working coordinates are ``(uv - uv_min) * scale``.
    extent : ndarray, shape (2,)
        The box in working coordinates is [0, extent[0]] x [0, extent[1]].
    cell : float
        The grid-hash cell (working units): about the 5th percentile of the target size,
        at least a tenth of the median one.
    """

    def __init__(self, surface, uv_min, uv_max, h, max_samples=160, boundary_xyz=None,
                 boundary_spacing=None, grading=0.4):
        self.uv_min = np.asarray(uv_min, dtype=np.float64)
        uv_max = np.asarray(uv_max, dtype=np.float64)
        span = np.maximum(uv_max - self.uv_min, 1e-12)
        coarse = self.uv_min + span * np.stack(np.meshgrid(
            np.linspace(0, 1, 9), np.linspace(0, 1, 9), indexing="ij"), -1).reshape(-1, 2)
        xyz, du, dv = surface.evaluate(coarse)
        e, _, g = first_fundamental_form(du, dv)
        if not (np.median(e) > 0 and np.median(g) > 0):
            raise GeometryError("mesh", "the surface is degenerate over the piece (du or dv is 0)")
        self.scale = np.sqrt([np.median(e), np.median(g)])
        extent = span * self.scale
        # full resolution whatever h: a size function may have features between coarse samples
        n = np.maximum(2, np.ceil(extent / (float(extent.max()) / (max_samples - 1))).astype(int) + 1)
        self.shape = (int(n[0]), int(n[1]))
        self.step = extent / (n - 1)
        self.extent = extent
        gx, gy = np.meshgrid(np.arange(n[0]) * self.step[0], np.arange(n[1]) * self.step[1],
                             indexing="ij")
        grid_uv = self.to_uv(np.column_stack([gx.ravel(), gy.ravel()]))
        xyz, du, dv = surface.evaluate(grid_uv)
        e, f, g = first_fundamental_form(du, dv)
        # the metric of working coordinates: d(uv) = d(xy) / scale
        e, f, g = e / self.scale[0] ** 2, f / (self.scale[0] * self.scale[1]), g / self.scale[1] ** 2
        det = e * g - f * f
        if not np.all(np.isfinite(det)):
            raise GeometryError("mesh", "the surface gives non-finite derivatives over the piece")
        self._e, self._f, self._g = e.tolist(), f.tolist(), g.tolist()
        sizes = target_size(h, xyz)
        if boundary_xyz is not None and boundary_spacing is not None:
            distance, nearest = cKDTree(boundary_xyz).query(xyz)
            spacing_near = np.asarray(boundary_spacing, dtype=np.float64)[nearest]
            sizes = np.clip(sizes, spacing_near - grading * distance,
                            spacing_near + grading * distance)
        sizes = _limit_gradient(sizes.reshape(self.shape), xyz.reshape(self.shape + (3,)), grading)
        self._h = sizes.ravel().tolist()
        self._inv_step = (1.0 / self.step).tolist()
        # hash cells about the small sizes in working units (a size s in mm spans at least
        # s / sqrt(largest eigenvalue of the metric) units), but not so small that coarse
        # parts of a piece with one tiny fine (or strongly stretched) spot visit hundreds of
        # cells per step: the 5th percentile, not the minimum (on a torso surface, stretched
        # 6:1 at the shoulders, this halves the front's time; the mesh does not change)
        largest = 0.5 * (e + g) + np.sqrt(0.25 * (e - g) ** 2 + f * f)
        units = sizes.ravel() / np.sqrt(np.maximum(largest, 1e-300))
        self.cell = max(float(np.percentile(units, 5)), float(np.median(units)) / 10.0)

    def to_xy(self, uv):
        """Working coordinates (k, 2) of parameters (k, 2)."""
        return (np.asarray(uv, dtype=np.float64) - self.uv_min) * self.scale

    def to_uv(self, xy):
        """Parameters (k, 2) of working coordinates (k, 2)."""
        return np.asarray(xy, dtype=np.float64) / self.scale + self.uv_min

    def at(self, x, y):
        """Metric (E, F, G) of working coordinates and target size (mm) at (x, y); floats."""
        nx, ny = self.shape
        fx = x * self._inv_step[0]
        fy = y * self._inv_step[1]
        i = int(fx) if fx > 0 else 0
        j = int(fy) if fy > 0 else 0
        if i > nx - 2:
            i = nx - 2
        if j > ny - 2:
            j = ny - 2
        tx = min(max(fx - i, 0.0), 1.0)
        ty = min(max(fy - j, 0.0), 1.0)
        k = i * ny + j
        w00 = (1 - tx) * (1 - ty)
        w01 = (1 - tx) * ty
        w10 = tx * (1 - ty)
        w11 = tx * ty
        e, f, g, h = self._e, self._f, self._g, self._h
        k1 = k + ny
        return (w00 * e[k] + w01 * e[k + 1] + w10 * e[k1] + w11 * e[k1 + 1],
                w00 * f[k] + w01 * f[k + 1] + w10 * f[k1] + w11 * f[k1 + 1],
                w00 * g[k] + w01 * g[k + 1] + w10 * g[k1] + w11 * g[k1 + 1],
                w00 * h[k] + w01 * h[k + 1] + w10 * h[k1] + w11 * h[k1 + 1])


def _limit_gradient(sizes, xyz, grading, max_passes=500):
    """Lower grid sizes until neighbours differ by at most ``grading`` times their distance.

    Parameters
    ----------
    sizes : ndarray, shape (nx, ny)
    xyz : ndarray, shape (nx, ny, 3)
        The grid's 3D points (distances between neighbours, mm).
    """
    sizes = sizes.copy()
    limit_x = grading * np.linalg.norm(np.diff(xyz, axis=0), axis=-1)
    limit_y = grading * np.linalg.norm(np.diff(xyz, axis=1), axis=-1)
    for _ in range(max_passes):
        before = sizes.copy()
        np.minimum(sizes[1:], sizes[:-1] + limit_x, out=sizes[1:])
        np.minimum(sizes[:-1], sizes[1:] + limit_x, out=sizes[:-1])
        np.minimum(sizes[:, 1:], sizes[:, :-1] + limit_y, out=sizes[:, 1:])
        np.minimum(sizes[:, :-1], sizes[:, 1:] + limit_y, out=sizes[:, :-1])
        if np.array_equal(before, sizes):
            break
    return sizes


def _segments_cross(ax, ay, bx, by, cx, cy, dx, dy):
    """True when segments ab and cd cross (touching ends are left to the containment test)."""
    d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    if (d1 > 0) == (d2 > 0):
        return False
    d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    return (d3 > 0) != (d4 > 0)


def advance_front(xy, segments, metric_field, max_stalls=None):
    """Triangulate the region bounded by directed segments with the advancing front.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        Boundary nodes in working coordinates (see :class:`MetricField`).
    segments : ndarray, shape (k, 2), int
        Directed boundary segments, the region on their left.
    metric_field : MetricField
    max_stalls : int, optional
        How many edges in a row may be put back unmeshed before giving up (default: twice the
        front's size then, plus 10).

    Returns
    -------
    xy : ndarray, shape (n + n_new, 2)
        The boundary nodes followed by the new interior nodes.
    triangles : ndarray, shape (m, 3), int64
        Counterclockwise.
    counters : dict
        ``"new_nodes_rejected"``, ``"fallbacks"``, ``"postponed"``: how often the front had to
        work around a candidate.

    Raises
    ------
    GeometryError
        When the front cannot be closed (crossing trim loops, a degenerate surface, ...).
    """
    X = [float(x) for x in xy[:, 0]]
    Y = [float(y) for y in xy[:, 1]]
    field_at = metric_field.at
    inv_cell = 1.0 / metric_field.cell
    sqrt = math.sqrt
    # a new node outside the boundary's box is outside the piece (and a front escaping
    # through crossing loops would otherwise never close)
    x_max, y_max = (float(v) * (1 + 1e-9) for v in metric_field.extent)
    heappush, heappop = heapq.heappush, heapq.heappop
    KEY = _EDGE_KEY
    CKEY = _CELL_KEY

    front = set()
    heap = []
    node_grid = {}  # cell -> set of front nodes
    edge_grid = {}  # cell -> set of front edges (every cell its bounding box touches)
    degree = [0] * len(X)  # front edges at each node
    triangles = []
    counters = {"new_nodes_rejected": 0, "fallbacks": 0, "postponed": 0}

    def edge_cells(a, b):
        xa, xb, ya, yb = X[a], X[b], Y[a], Y[b]
        if xa > xb:
            xa, xb = xb, xa
        if ya > yb:
            ya, yb = yb, ya
        j0, j1 = int(ya * inv_cell), int(yb * inv_cell) + 1
        return [i * CKEY + j for i in range(int(xa * inv_cell), int(xb * inv_cell) + 1)
                for j in range(j0, j1)]

    def add_edge(a, b, length):
        e = a * KEY + b
        front.add(e)
        heappush(heap, (length, e))
        for c in edge_cells(a, b):
            bucket = edge_grid.get(c)
            if bucket is None:
                edge_grid[c] = {e}
            else:
                bucket.add(e)
        for n in (a, b):
            if degree[n] == 0:
                c = int(X[n] * inv_cell) * CKEY + int(Y[n] * inv_cell)
                bucket = node_grid.get(c)
                if bucket is None:
                    node_grid[c] = {n}
                else:
                    bucket.add(n)
            degree[n] += 1

    def remove_edge(e):
        a, b = divmod(e, KEY)
        front.discard(e)
        for c in edge_cells(a, b):
            edge_grid[c].discard(e)
        for n in (a, b):
            degree[n] -= 1
            if degree[n] == 0:
                node_grid[int(X[n] * inv_cell) * CKEY + int(Y[n] * inv_cell)].discard(n)

    def gather(x, y, rx, ry):
        """Front nodes (list) and edges (set) in the cells of a box about (x, y)."""
        nodes, edges = [], set()
        j0, j1 = int((y - ry) * inv_cell), int((y + ry) * inv_cell) + 1
        for i in range(int((x - rx) * inv_cell), int((x + rx) * inv_cell) + 1):
            base = i * CKEY
            for j in range(j0, j1):
                bucket = node_grid.get(base + j)
                if bucket:
                    nodes.extend(bucket)
                bucket = edge_grid.get(base + j)
                if bucket:
                    edges.update(bucket)
        return nodes, edges

    def free_of_front(a, b, cx, cy, c, edges, nodes, new_bc, new_ca):
        """No front edge crosses the triangle's new sides and no front node is inside it."""
        ax, ay, bx, by = X[a], Y[a], X[b], Y[b]
        for f in edges:
            i, j = divmod(f, KEY)
            xi, yi, xj, yj = X[i], Y[i], X[j], Y[j]
            if new_bc and i != b and j != b and i != c and j != c and _segments_cross(
                    bx, by, cx, cy, xi, yi, xj, yj):
                return False
            if new_ca and i != a and j != a and i != c and j != c and _segments_cross(
                    cx, cy, ax, ay, xi, yi, xj, yj):
                return False
        # a node on a side counts as inside: the tolerance is relative to the triangle's size
        area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        tolerance = -1e-9 * area2
        for n in nodes:
            if n == a or n == b or n == c:
                continue
            nx, ny = X[n], Y[n]
            if ((bx - ax) * (ny - ay) - (by - ay) * (nx - ax) > tolerance
                    and (cx - bx) * (ny - by) - (cy - by) * (nx - bx) > tolerance
                    and (ax - cx) * (ny - cy) - (ay - cy) * (nx - cx) > tolerance):
                return False
        return True

    def existing_ok(a, b, c, edges, nodes):
        # a front edge a->c or c->b would put the triangle on the meshed side
        if a * KEY + c in front or c * KEY + b in front:
            return False
        return free_of_front(a, b, X[c], Y[c], c, edges, nodes,
                             b * KEY + c not in front, c * KEY + a not in front)

    def close_triangle(a, b, c, E, F, G):
        triangles.append((a, b, c))
        remove_edge(a * KEY + b)
        for s, t in ((b, c), (c, a)):
            e = s * KEY + t
            if e in front:
                remove_edge(e)
            else:
                dx, dy = X[s] - X[t], Y[s] - Y[t]
                add_edge(t, s, sqrt(E * dx * dx + 2 * F * dx * dy + G * dy * dy))

    for a, b in np.asarray(segments, dtype=np.int64).tolist():
        E, F, G, _ = field_at(0.5 * (X[a] + X[b]), 0.5 * (Y[a] + Y[b]))
        dx, dy = X[b] - X[a], Y[b] - Y[a]
        add_edge(a, b, sqrt(E * dx * dx + 2 * F * dx * dy + G * dy * dy))

    stalls = 0
    postpone_budget = 20 * len(X) + 1000  # a front that keeps cycling will not close
    while heap:
        length, e = heappop(heap)
        if e not in front:
            continue
        a, b = divmod(e, KEY)
        ax, ay, bx, by = X[a], Y[a], X[b], Y[b]
        mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
        E, F, G, size = field_at(mx, my)
        ex, ey = bx - ax, by - ay
        base = sqrt(E * ex * ex + 2 * F * ex * ey + G * ey * ey)
        root_det = sqrt(max(E * G - F * F, 1e-300))
        d = min(max(size, 0.7 * base), 1.5 * base)
        height = sqrt(d * d - 0.25 * base * base)
        # M e turned a quarter left is metric-orthogonal to e, pointing into the region;
        # its metric length is sqrt(det M) * |e|_M
        k = height / (root_det * base)
        px = mx - (F * ex + G * ey) * k
        py = my + (E * ex + F * ey) * k
        # a metric radius r spans at most r / sqrt(smallest eigenvalue) working units
        inv_root_lam = 1.0 / sqrt(max(0.5 * (E + G) - sqrt(0.25 * (E - G) ** 2 + F * F), 1e-300))
        reach = d * inv_root_lam
        nodes, edges = gather(px, py, reach, reach)

        snap2, clear2, reach2 = (_SNAP * d) ** 2, (_NODE_CLEARANCE * d) ** 2, d * d
        near, others = [], []
        blocked = False
        for n in nodes:
            if n == a or n == b:
                continue
            cx, cy = X[n], Y[n]
            qx, qy = cx - px, cy - py
            dist2 = E * qx * qx + 2 * F * qx * qy + G * qy * qy
            if dist2 < clear2:
                blocked = True
            if ex * (cy - ay) - ey * (cx - ax) <= 0:
                continue
            if dist2 < snap2:
                near.append((dist2, n))
            elif dist2 < reach2:
                others.append(n)

        chosen = None
        near.sort()
        for _, n in near:
            if existing_ok(a, b, n, edges, nodes):
                chosen = n
                break
        if chosen is None and not blocked and 0.0 <= px <= x_max and 0.0 <= py <= y_max:
            chosen = -1
            clear_e2 = (_EDGE_CLEARANCE * d) ** 2
            for f in edges:
                if f == e:
                    continue
                i, j = divmod(f, KEY)
                xi, yi = X[i], Y[i]
                sx, sy = X[j] - xi, Y[j] - yi
                wx, wy = px - xi, py - yi
                ss = E * sx * sx + 2 * F * sx * sy + G * sy * sy
                t = (E * wx * sx + F * (wx * sy + wy * sx) + G * wy * sy) / ss if ss > 0 else 0.0
                t = 0.0 if t < 0 else (1.0 if t > 1 else t)
                wx -= t * sx
                wy -= t * sy
                if E * wx * wx + 2 * F * wx * wy + G * wy * wy < clear_e2:
                    chosen = None
                    break
            if chosen == -1 and not free_of_front(a, b, px, py, -1, edges, nodes, True, True):
                chosen = None
            if chosen is None:
                counters["new_nodes_rejected"] += 1
        if chosen is None:
            chosen = _best_existing(a, b, others, E, F, G, base, existing_ok, edges, nodes, X, Y)
        if chosen is None:
            counters["fallbacks"] += 1
            wide = _WIDE_SEARCH * max(d, base) * inv_root_lam
            nodes, edges = gather(mx, my, wide, wide)
            candidates = [n for n in nodes if n != a and n != b
                          and ex * (Y[n] - ay) - ey * (X[n] - ax) > 0]
            chosen = _best_existing(a, b, candidates, E, F, G, base, existing_ok, edges, nodes,
                                    X, Y)
        if chosen is None:
            counters["postponed"] += 1
            stalls += 1
            if (stalls > (max_stalls if max_stalls is not None else 2 * len(front) + 10)
                    or counters["postponed"] > postpone_budget):
                raise GeometryError("mesh", f"the advancing front got stuck with {len(front)} "
                                    "front edges left (do trim loops cross, or is the surface "
                                    "degenerate?)")
            heappush(heap, (length * 1.5 + 1e-9, e))
            continue
        stalls = 0
        if chosen == -1:
            chosen = len(X)
            X.append(px)
            Y.append(py)
            degree.append(0)
        close_triangle(a, b, chosen, E, F, G)

    return (np.column_stack([X, Y]), np.array(triangles, dtype=np.int64).reshape(-1, 3),
            counters)


def _best_existing(a, b, candidates, E, F, G, base, existing_ok, edges, nodes, X, Y):
    """The valid candidate node making the best triangle on edge ab (metric shape), or None."""
    if not candidates:
        return None
    ax, ay, bx, by = X[a], Y[a], X[b], Y[b]
    base2 = base * base
    ranked = []
    for n in candidates:
        cx, cy = X[n], Y[n]
        ux, uy = cx - bx, cy - by
        wx, wy = cx - ax, cy - ay
        cross = (bx - ax) * wy - (by - ay) * wx
        total = (base2 + E * ux * ux + 2 * F * ux * uy + G * uy * uy
                 + E * wx * wx + 2 * F * wx * wy + G * wy * wy)
        ranked.append((-cross / total, n))  # proportional to the shape quality
    ranked.sort()
    for _, n in ranked:
        if existing_ok(a, b, n, edges, nodes):
            return n
    return None


def mesh_boundary(surface, boundary, h=MESH_SIZE_MM, improve=True):
    """Mesh a piece whose boundary is already discretised.

    Parameters
    ----------
    surface : Surface
    boundary : Boundary
        From :func:`~MTMWorkbench.core.meshing.boundary.discretise_boundary`.
    h : float or callable
        Target edge length inside the piece, mm (the boundary keeps its own spacing).
    improve : bool
        Run the edge-swap and smoothing passes (:func:`quality.improve`).

    Returns
    -------
    PieceMeshResult
    """
    started = time.perf_counter()
    uv_min, uv_max = boundary.uv.min(axis=0), boundary.uv.max(axis=0)
    lengths = [np.linalg.norm(boundary.xyz[loop] - boundary.xyz[np.roll(loop, -1)], axis=1)
               for loop in boundary.loops]
    spacing = np.empty(len(boundary.uv))
    for loop, length in zip(boundary.loops, lengths):
        spacing[loop] = 0.5 * (length + np.roll(length, 1))  # mean of the two segments
    metric_field = MetricField(surface, uv_min, uv_max, h, boundary_xyz=boundary.xyz,
                               boundary_spacing=spacing)
    xy, triangles, counters = advance_front(metric_field.to_xy(boundary.uv), boundary.segments(),
                                            metric_field)
    uv = metric_field.to_uv(xy)
    n_boundary = len(boundary.uv)
    uv[:n_boundary] = boundary.uv  # exactly, not through the scaling round trip
    front_done = time.perf_counter()
    if improve:
        uv, triangles = quality.improve(surface, uv, triangles, n_boundary)
    vertices = surface.evaluate(uv)[0]
    vertices[:n_boundary] = boundary.xyz
    finished = time.perf_counter()
    stats = quality.mesh_stats(vertices, uv, triangles)
    stats.update(counters)
    stats.update(n_boundary=n_boundary, seconds_front=front_done - started,
                 seconds_improve=finished - front_done, seconds=finished - started)
    return PieceMeshResult(vertices=vertices, uv=uv, triangles=triangles,
                           boundary_nodes=dict(boundary.edge_nodes),
                           boundary_loops=list(boundary.loops), n_boundary=n_boundary,
                           stats=stats)


def mesh_piece(surface, loops, h=MESH_SIZE_MM, book=None, improve=True, piece="piece"):
    """Discretise a piece's trim loops and mesh it with the advancing front.

    Parameters
    ----------
    surface : Surface
        Anything with ``evaluate(uv) -> (xyz, du, dv)``.
    loops : sequence of sequence of TrimEdge
        Outer loop counterclockwise in (u, v) first, then holes clockwise.
    h : float or callable
        Target edge length, mm: a constant or a size function xyz (k, 3) -> (k,). With a
        ``book``, the boundary takes the book's spacing and ``h`` is used inside.
    book : EdgeBook, optional
        Shared by the pieces of a garment so their seams conform.
    improve : bool
        Run the edge-swap and smoothing passes.
    piece : str
        Name for error messages.

    Returns
    -------
    PieceMeshResult
        ``stats`` holds ``n_vertices``, ``n_triangles``, ``min_angle`` (deg),
        ``fraction_min_angle_30``, ``angle_histogram``, ``area`` (flat triangles, mm^2),
        ``n_inverted``, the front's counters and timings in seconds.
    """
    boundary = discretise_boundary(surface, loops, h=h, book=book, piece=piece)
    return mesh_boundary(surface, boundary, h=h, improve=improve)
