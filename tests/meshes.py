"""Analytic test meshes (millimetres), reusable by any test.

Each generator returns ``(vertices (n, 3) float64, triangles (m, 3) int64)`` with
counter-clockwise triangles seen from outside (normals point away from the axis or
centre). Cylinder and cone patches are split along their rulings, so every quad is planar
and the polyhedral surface is exactly developable: a flattening can keep every edge.
"""

import numpy as np


def grid_triangles(rows, cols, alternate=True):
    """Triangles of a (rows x cols) vertex grid, index ``r * cols + c``.

    Every quad is split along one diagonal (alternating by quad when ``alternate``), both
    triangles counter-clockwise in the (c, r) parameter plane.
    """
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    v00 = (r * cols + c).ravel()
    v01, v10, v11 = v00 + 1, v00 + cols, v00 + cols + 1
    flip = ((r + c) % 2 == 1).ravel() if alternate else np.zeros(v00.shape, bool)
    first = np.where(flip[:, None], np.stack([v00, v01, v10], 1), np.stack([v00, v01, v11], 1))
    second = np.where(flip[:, None], np.stack([v01, v11, v10], 1), np.stack([v00, v11, v10], 1))
    return np.concatenate([first, second]).astype(np.int64)


def plane_patch(width=200.0, height=150.0, n=25, jitter=0.3, seed=0):
    """Irregular planar triangulation in z = 0 (a jittered grid, Delaunay-free)."""
    cols = n
    rows = max(2, int(round(n * height / width)))
    u, v = np.meshgrid(np.linspace(0, width, cols), np.linspace(0, height, rows))
    rng = np.random.default_rng(seed)
    du = (width / (cols - 1)) * jitter * rng.uniform(-1, 1, u.shape)
    dv = (height / (rows - 1)) * jitter * rng.uniform(-1, 1, v.shape)
    du[:, [0, -1]] = 0.0
    dv[[0, -1], :] = 0.0
    vertices = np.stack([(u + du).ravel(), (v + dv).ravel(), np.zeros(u.size)], axis=1)
    return vertices, grid_triangles(rows, cols)


def cylinder_patch(radius=150.0, angle=np.pi, height=300.0, n_around=40, n_up=30):
    """Part of a cylinder of axis z: ``angle`` radians around, ``height`` tall.

    Flat length: ``radius * angle`` (chord-polygon length in the mesh) by ``height``.
    """
    theta = np.linspace(-angle / 2, angle / 2, n_around)
    z = np.linspace(0.0, height, n_up)
    t, zz = np.meshgrid(theta, z)
    vertices = np.stack([-radius * np.sin(t).ravel(), radius * np.cos(t).ravel(), zz.ravel()], 1)
    return vertices, grid_triangles(n_up, n_around)


def cone_patch(apex_height=400.0, base_radius=200.0, angle=np.pi, s_range=(0.3, 1.0),
               n_around=40, n_along=25):
    """Part of a cone of axis z, apex at z = ``apex_height``, radius ``base_radius`` at z = 0.

    ``s_range`` is the part of every ruling kept (0 = apex, 1 = base), ``angle`` the
    sweep around the axis. The quads between two rulings are planar trapezoids.
    """
    theta = np.linspace(-angle / 2, angle / 2, n_around)
    s = np.linspace(s_range[0], s_range[1], n_along)
    t, ss = np.meshgrid(theta, s)
    r = base_radius * ss
    vertices = np.stack([(r * np.sin(t)).ravel(), (r * np.cos(t)).ravel(),
                         (apex_height * (1.0 - ss)).ravel()], 1)
    return vertices, grid_triangles(n_along, n_around)


def sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=20):
    """Cap of a sphere centred at the origin, around +z, of the given half-angle.

    Concentric rings of points, ring ``i`` with ``6 i`` points, at equal polar-angle steps
    (an almost regular triangulation), triangulated ring to ring.
    """
    alpha = np.radians(half_angle_deg)
    points = [np.array([[0.0, 0.0, radius]])]
    ring_start = [0]
    count = 1
    for i in range(1, n_rings + 1):
        polar = alpha * i / n_rings
        phi = 2 * np.pi * np.arange(6 * i) / (6 * i)
        ring = radius * np.stack([np.sin(polar) * np.cos(phi), np.sin(polar) * np.sin(phi),
                                  np.full(phi.shape, np.cos(polar))], 1)
        points.append(ring)
        ring_start.append(count)
        count += len(ring)
    triangles = [(0, 1 + b, 1 + (b + 1) % 6) for b in range(6)]
    for i in range(2, n_rings + 1):
        inner_n = 6 * (i - 1)
        outer_n = 6 * i
        inner0, outer0 = ring_start[i - 1], ring_start[i]
        # Walk both rings by angle: each step advances the ring whose next point is nearer.
        a = b = 0
        while a < inner_n or b < outer_n:
            ia, ib = inner0 + a % inner_n, outer0 + b % outer_n
            next_inner = (a + 1) / inner_n
            next_outer = (b + 1) / outer_n
            if b < outer_n and (next_outer <= next_inner or a >= inner_n):
                triangles.append((ia, ib, outer0 + (b + 1) % outer_n))
                b += 1
            else:
                triangles.append((ia, ib, inner0 + (a + 1) % inner_n))
                a += 1
    return np.concatenate(points), np.array(triangles, dtype=np.int64)


def triangle_areas(vertices, triangles):
    """Areas of the triangles, shape (m,)."""
    p = vertices[triangles]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)


def subdivide_midpoint(vertices, triangles):
    """Split every triangle into four at its edge midpoints (no smoothing, no projection).

    Returns ``(vertices (n + k, 3), triangles (4 m, 3))``; the original vertices keep
    their indices and each edge's midpoint is shared by its triangles.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    n = len(vertices)
    sides = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    keys = sides.min(axis=1) * n + sides.max(axis=1)
    unique_keys, inverse = np.unique(keys, return_inverse=True)
    a, b = unique_keys // n, unique_keys % n
    midpoints = 0.5 * (vertices[a] + vertices[b])
    mid = (n + inverse).reshape(-1, 3)  # midpoint of side s: corners s, s+1
    c0, c1, c2 = triangles.T
    m01, m12, m20 = mid.T
    new = np.concatenate([np.stack([c0, m01, m20], 1), np.stack([m01, c1, m12], 1),
                          np.stack([m20, m12, c2], 1), np.stack([m01, m12, m20], 1)])
    return np.concatenate([vertices, midpoints]), new
