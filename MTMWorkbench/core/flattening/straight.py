"""Straight paths (a piece cut on the fold): their checks and the subspace of flat
positions where each path lies on one line, :class:`StraightLines`."""

import numpy as np
import scipy.sparse as sp

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.flattening.common import STAGE, TIE_TOLERANCE
from MTMWorkbench.core.flattening.energy import factor_definite
from MTMWorkbench.core.flattening.topology import path_edges


def chord_directions(paths, uv):
    """Unit direction of each path's chord in ``uv``, shape (k, 2)."""
    chords = np.array([uv[path[-1]] - uv[path[0]] for path in paths])
    return chords / np.linalg.norm(chords, axis=1, keepdims=True)


def turned_towards(directions, parallel, fraction, within_deg=0.0):
    """``directions`` (k, 2) with path i of each ``(i, j)`` in ``parallel`` turned by
    ``fraction`` of the angle from its direction to within ``within_deg`` of path j's (the
    sense nearest its own)."""
    turned = directions.copy()
    for i, j in parallel:
        target = directions[j] if directions[i] @ directions[j] >= 0.0 else -directions[j]
        angle = np.arctan2(directions[i, 0] * target[1] - directions[i, 1] * target[0], directions[i] @ target)
        angle = np.sign(angle) * max(0.0, abs(angle) - np.radians(within_deg))
        c, s = np.cos(fraction * angle), np.sin(fraction * angle)
        turned[i] = [c * directions[i, 0] - s * directions[i, 1], s * directions[i, 0] + c * directions[i, 1]]
    return turned


def check_straight_paths(straight_paths, edges, n):
    """Checked straight paths as vertex arrays; two-vertex paths (always straight) dropped."""
    paths = []
    for number, path in enumerate(straight_paths):
        label = f"straight path {number}"
        path = path_edges(path, label, edges, n)[0]
        if len(np.unique(path)) < len(path):
            raise GeometryError(STAGE, f"{label} visits a vertex twice")
        if len(path) > 2:
            paths.append(path)
    return paths


def check_parallel_chords(parallel_chords, straight_paths, paths, n):
    """``parallel_chords`` (a, b, j) as two-vertex lines to add to ``paths`` (the checked
    straight paths) and the (line, path) pairs to make parallel, indices into the lines."""
    kept = {}
    for number, path in enumerate(straight_paths or []):
        for index, checked in enumerate(paths):
            if len(checked) == len(path) and np.array_equal(checked, np.asarray(path)):
                kept[number] = index
    chords, pairs = [], []
    for a, b, j in parallel_chords:
        if not (0 <= a < n and 0 <= b < n) or a == b:
            raise ValueError(f"parallel chord ({a}, {b}) is not two vertices of the mesh")
        if j not in kept:
            raise ValueError(f"parallel chord ({a}, {b}): {j} is not a straight path of three or more vertices")
        pairs.append((len(paths) + len(chords), kept[j]))
        chords.append(np.array([a, b], dtype=np.int64))
    return chords, pairs


class StraightLines:
    """Flat positions with each straight path on one line: the subspace ``x = Z z``.

    A path keeps the direction d of its chord in the start ``uv`` (or its row of
    ``directions``, where that is finite); its nodes slide along
    the line (one coordinate each) and the line may shift across (one offset for the
    path), so that scaling and translating the piece stay in the subspace (the area bound
    scales). A vertex on two paths sits where their lines cross. Solves with
    ``Z (Z^T L Z)^-1 Z^T`` (L the spring Laplacian on both axes, two translation
    coordinates pinned): the preconditioner of the constrained minimisation, and with
    :meth:`project` the nearest start on the lines.

    Attributes
    ----------
    paths : sequence of ndarray
        The paths, as given.
    direction : ndarray, shape (k, 2)
        Each path's line direction.
    slide : ndarray, shape (n, 2)
        Direction a vertex may move along: its line's for a vertex on one path, zero
        elsewhere.
    paths_at : ndarray, shape (n,), int
        Number of straight paths through each vertex (0, 1 or 2).
    """

    def __init__(self, paths, uv, laplacian, directions=None):
        n = len(uv)
        chords = np.array([uv[path[-1]] - uv[path[0]] for path in paths])
        chord_lengths = np.linalg.norm(chords, axis=1)
        path_lengths = np.array([np.linalg.norm(np.diff(uv[path], axis=0), axis=1).sum()
                                 for path in paths])
        if not np.all(chord_lengths > TIE_TOLERANCE * path_lengths):
            raise GeometryError(STAGE, f"straight path {int(np.argmin(chord_lengths))} "
                                "starts and ends at one point")
        direction = chords / chord_lengths[:, None]
        if directions is not None:
            given = np.all(np.isfinite(directions), axis=1)
            direction[given] = directions[given] / np.linalg.norm(directions[given], axis=1, keepdims=True)
        self.direction = direction
        self.paths = paths
        normal = np.stack([-direction[:, 1], direction[:, 0]], axis=1)
        self.paths_at = np.zeros(n, dtype=np.int64)
        through = np.full((n, 2), -1)  # the (up to two) paths through each vertex
        for number, path in enumerate(paths):
            self.paths_at[path] += 1
            crowded = path[self.paths_at[path] > 2]
            if len(crowded):
                raise GeometryError(STAGE, f"vertex {crowded[0]} lies on more than two "
                                    "straight paths")
            through[path, self.paths_at[path] - 1] = number
        free = np.flatnonzero(self.paths_at == 0)
        single = np.flatnonzero(self.paths_at == 1)
        crossing = np.flatnonzero(self.paths_at == 2)
        p, q = through[crossing, 0], through[crossing, 1]
        if len(np.unique(p * len(paths) + q)) < len(crossing):
            raise GeometryError(STAGE, "two straight paths share more than one vertex")
        # Where lines p and q cross: the point x with n_p . x = c_p and n_q . x = c_q.
        rows = np.stack([normal[p], normal[q]], axis=1)  # (c, 2, 2)
        det = np.linalg.det(rows) if len(crossing) else np.zeros(0)
        if np.any(np.abs(det) < 1e-6):
            raise GeometryError(STAGE, f"straight paths {p[np.argmin(np.abs(det))]} and "
                                f"{q[np.argmin(np.abs(det))]} meet at a vertex but are parallel")
        crossing_map = np.linalg.inv(rows) if len(crossing) else np.zeros((0, 2, 2))
        # Columns of Z: (u, v) of every free vertex, the slide of every vertex on one
        # path, then one offset per path. Rows: uv.ravel() (u0, v0, u1, v1, ...).
        slide_col = 2 * len(free) + np.arange(len(single))
        offset_col = 2 * len(free) + len(single) + np.arange(len(paths))
        line = through[single, 0]
        entries = [
            (2 * free, 2 * np.arange(len(free)), np.ones(len(free))),
            (2 * free + 1, 2 * np.arange(len(free)) + 1, np.ones(len(free)))]
        for axis in (0, 1):
            entries += [(2 * single + axis, slide_col, direction[line, axis]),
                        (2 * single + axis, offset_col[line], normal[line, axis]),
                        (2 * crossing + axis, offset_col[p], crossing_map[:, axis, 0]),
                        (2 * crossing + axis, offset_col[q], crossing_map[:, axis, 1])]
        rows_z, cols_z, values = (np.concatenate(part) for part in zip(*entries))
        self.basis = sp.csr_matrix((values, (rows_z, cols_z)),
                                   shape=(2 * n, offset_col[-1] + 1))
        self.slide = np.zeros((n, 2))
        self.slide[single] = direction[line]
        # Translations are free: pin two coordinates they move independently.
        if len(free):
            pinned = [0, 1]
        elif len(single):
            pinned = [slide_col[0], offset_col[line[0]]]
        else:
            raise GeometryError(STAGE, "every vertex lies where two straight paths cross")
        both_axes = sp.kron(laplacian, sp.identity(2), format="csr")
        reduced = (self.basis.T @ both_axes @ self.basis).tocsc()
        self.keep = np.setdiff1d(np.arange(reduced.shape[0]), pinned)
        self.lu = factor_definite(reduced[self.keep][:, self.keep])
        self.laplacian = laplacian

    def __call__(self, rhs):
        """``Z (Z^T L Z)^-1 Z^T rhs`` for rhs (n, 2), mean removed: a point of the subspace."""
        reduced_rhs = self.basis.T @ rhs.ravel()
        z = np.zeros(len(reduced_rhs))
        z[self.keep] = self.lu.solve(np.ascontiguousarray(reduced_rhs[self.keep]))
        x = (self.basis @ z).reshape(-1, 2)
        return x - x.mean(axis=0)

    def project(self, uv):
        """The point of the subspace nearest uv (n, 2) in the spring Laplacian's norm: the
        smoothest correction that puts the paths on their lines."""
        return self(self.laplacian @ uv)
