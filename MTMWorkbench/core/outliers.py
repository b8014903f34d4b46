"""Scanner outliers: isolated flying points and small detached clusters.

Works on the occupied cells of a voxel grid rather than on a k-nearest-neighbour graph,
so that a million points clean in a fraction of a second. Unit-free: the voxel size is a
fixed fraction of the body's height, and the density threshold is relative to the scan's
own median density.
"""

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

#: Voxel edge as a fraction of the body height (about 5-6 mm on an adult).
VOXEL_FRACTION = 1.0 / 300.0

_OFFSETS = np.array(
    [(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)], dtype=np.int64
)


def outlier_mask(points, voxel=None, min_density=0.08, largest_component=True):
    """Which points belong to the body surface.

    A point is kept when its voxel neighbourhood (3x3x3 voxels) holds at least
    ``min_density`` times the median neighbourhood count of the scan, and when its voxel
    belongs to the largest 26-connected group of such dense voxels (the body).

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Scan points, any unit.
    voxel : float, optional
        Voxel edge in the points' unit; default height / 300.
    min_density : float
        Relative density below which a neighbourhood counts as empty space.
    largest_component : bool
        Keep only the largest connected group of dense voxels (else every dense voxel).

    Returns
    -------
    ndarray, shape (n,), bool
        True for body points.
    """
    points = np.asarray(points, dtype=float)
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    if voxel is None:
        low, high = np.percentile(points, [0.2, 99.8], axis=0)
        voxel = max(float((high - low).max()) * VOXEL_FRACTION, np.finfo(float).tiny)
    cells = np.floor((points - points.min(axis=0)) / voxel).astype(np.int64) + 1
    # One integer key per cell (21 bits per axis) so that neighbours are found by lookup.
    keys = (cells[:, 0] << 42) | (cells[:, 1] << 21) | cells[:, 2]
    unique_keys, point_cell, counts = np.unique(keys, return_inverse=True, return_counts=True)
    unique_cells = np.stack(
        [unique_keys >> 42, (unique_keys >> 21) & 0x1FFFFF, unique_keys & 0x1FFFFF], axis=1
    )
    n_cells = len(unique_keys)
    neighbour_count = np.zeros(n_cells, dtype=np.int64)
    rows, cols = [], []
    for offset in _OFFSETS:
        shifted = unique_cells + offset
        shifted_keys = (shifted[:, 0] << 42) | (shifted[:, 1] << 21) | shifted[:, 2]
        where = np.searchsorted(unique_keys, shifted_keys)
        where = np.minimum(where, n_cells - 1)
        found = unique_keys[where] == shifted_keys
        neighbour_count[found] += counts[where[found]]
        if offset.any():
            rows.append(np.flatnonzero(found))
            cols.append(where[found])
    dense = neighbour_count >= min_density * np.median(neighbour_count)
    if not largest_component:
        return dense[point_cell]
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    link = dense[rows] & dense[cols]
    graph = coo_matrix((np.ones(int(link.sum()), dtype=np.int8), (rows[link], cols[link])), shape=(n_cells, n_cells))
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels, weights=counts * dense)
    body_cells = dense & (labels == int(np.argmax(sizes)))
    return body_cells[point_cell]
