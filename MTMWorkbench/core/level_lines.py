"""A horizontal body level across a triangle mesh: one straight segment in each triangle
the plane ``z = height`` crosses, its two ends on two of the triangle's edges.

The segment's ends are fixed fractions along mesh edges, so the same line can be read on
any positions of the mesh's vertices: its length on the body, on the eased garment
surface, on the flat pattern (the flattening is linear on each triangle). The fit report
measures the levels this way, and the flattening holds them at their length.

Pure numpy; mm.
"""

import hashlib
from dataclasses import dataclass

import numpy as np


@dataclass
class LevelLine:
    """Segments of a level across a mesh, each from ``(1 - t0) v[start[:, 0]] + t0
    v[start[:, 1]]`` to the same with ``end`` and ``t1``.

    Attributes
    ----------
    start, end : ndarray, shape (q, 2), int
        The mesh edge (two vertex indices) each segment starts and ends on.
    t0, t1 : ndarray, shape (q,)
        Fractions along those edges.
    """

    start: np.ndarray
    t0: np.ndarray
    end: np.ndarray
    t1: np.ndarray

    def ends(self, positions):
        """The segments' two end points on ``positions`` (n, d): two arrays (q, d)."""
        p = np.asarray(positions, dtype=np.float64)
        first = (1.0 - self.t0)[:, None] * p[self.start[:, 0]] + self.t0[:, None] * p[self.start[:, 1]]
        second = (1.0 - self.t1)[:, None] * p[self.end[:, 0]] + self.t1[:, None] * p[self.end[:, 1]]
        return first, second

    def segment_lengths(self, positions):
        """Each segment's length on ``positions`` (n, d), shape (q,)."""
        first, second = self.ends(positions)
        return np.linalg.norm(second - first, axis=1)

    def length(self, positions):
        """The whole line's length on ``positions`` (n, d), mm."""
        return float(self.segment_lengths(positions).sum())

    def __len__(self):
        return len(self.t0)

    def content_key(self):
        """A digest of the segments (a flattening made ahead in a worker is found by it)."""
        sha = hashlib.sha256()
        for array in (self.start, self.t0, self.end, self.t1):
            sha.update(np.ascontiguousarray(array).tobytes())
        return sha.hexdigest()


def level_line(vertices, triangles, height):
    """The level ``z = height`` across a mesh.

    A vertex exactly on the level counts as above it, so no segment is counted twice: a
    level along the mesh's top edge is found (in the triangles below it) and one along its
    bottom edge is not; take such a level a little inside.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        mm, z up.
    triangles : array_like, shape (m, 3), int
    height : float
        mm.

    Returns
    -------
    LevelLine
        Empty (no segment) where the level misses the mesh.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    above = vertices[:, 2] >= height
    corners = above[triangles]
    crossed = triangles[corners.any(axis=1) & ~corners.all(axis=1)]
    cuts = []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        i, j = crossed[:, a], crossed[:, b]
        cut = above[i] != above[j]
        zi, zj = vertices[i, 2], vertices[j, 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(cut, (height - zi) / (zj - zi), np.nan)
        cuts.append((np.stack([i, j], axis=1), t))
    # Exactly two of a crossed triangle's three edges are cut: the first and the last.
    t_all = np.stack([t for _, t in cuts], axis=1)
    edges_all = np.stack([e for e, _ in cuts], axis=1)
    cut = np.isfinite(t_all)
    first = np.argmax(cut, axis=1)
    second = 2 - np.argmax(cut[:, ::-1], axis=1)
    rows = np.arange(len(crossed))
    return LevelLine(start=edges_all[rows, first].reshape(-1, 2), t0=t_all[rows, first],
                     end=edges_all[rows, second].reshape(-1, 2), t1=t_all[rows, second])
