"""How a scan samples the body: its point spacing and noise, measured from the scan itself.

Every length the torso extraction needs that is really a property of the scanner (slab
thickness, the smallest gap that means "no surface here", angular bin quotas, strip
widths) is derived from these two numbers, so one rule serves scanners whose rows are
2.5 mm apart and scanners whose rows are 5 mm apart, merged or left one shape per sensor.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

#: Points whose neighbourhoods are measured (evenly spread over the scan).
PROBES = 4000

#: Neighbours that define the local density: the spacing is the side of the square each
#: point of a neighbourhood of this many covers.
DENSITY_NEIGHBOURS = 8

#: Neighbours of a local plane fit (noise).
PLANE_NEIGHBOURS = 16


@dataclass(frozen=True)
class ScanSampling:
    """Point spacing and noise of one scan, mm.

    Attributes
    ----------
    spacing : float
        Typical distance between neighbouring surface points (the side of the square of
        surface each point stands for). About the scanner's row spacing for a merged scan;
        smaller where several sensors' points overlap.
    noise : float
        Typical distance of a point from the local surface (median plane-fit residual).
    """

    spacing: float
    noise: float

    @property
    def slab_half(self):
        """Half thickness of a slab that holds about one point per spacing along a section."""
        return max(1.5, 0.55 * self.spacing)

    @property
    def gap(self):
        """Shortest empty stretch that means the surface really ends there, not a sampling gap."""
        return max(6.0, 2.5 * self.spacing)

    @property
    def strip_half(self):
        """Half width of a vertical strip that always holds points of a wall it crosses."""
        return max(4.0, 2.0 * self.spacing)

    def to_dict(self):
        return {"spacing_mm": round(self.spacing, 3), "noise_mm": round(self.noise, 3)}

    @classmethod
    def from_dict(cls, data):
        return cls(spacing=float(data["spacing_mm"]), noise=float(data["noise_mm"]))


#: The sampling of the scanner set-up the first bodies came from; used where a stored
#: document predates measured sampling.
REFERENCE_SAMPLING = ScanSampling(spacing=2.9, noise=0.7)


def measure_sampling(points, probes=PROBES):
    """Measure the point spacing and noise of a cleaned scan.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Cleaned scan points, mm (any orientation).
    probes : int
        How many points' neighbourhoods are measured (spread evenly through the array).

    Returns
    -------
    ScanSampling
    """
    points = np.asarray(points, dtype=float)
    if len(points) < PLANE_NEIGHBOURS + 1:
        return REFERENCE_SAMPLING
    tree = cKDTree(points)
    # Probes picked in an order of the points themselves, so that the same cloud stored
    # in another order (a reopened document) measures the same.
    step = max(1, len(points) // probes)
    probe = points[np.lexsort(points.T[::-1])[::step]]
    distances, neighbours = tree.query(probe, k=PLANE_NEIGHBOURS + 1)
    radius = np.median(distances[:, DENSITY_NEIGHBOURS])
    # k points in a disc of radius r: each covers pi r^2 / k of the surface.
    spacing = float(np.sqrt(np.pi * radius**2 / DENSITY_NEIGHBOURS))
    near = points[neighbours]  # (p, k+1, 3)
    centred = near - near.mean(axis=1, keepdims=True)
    covariance = np.einsum("pki,pkj->pij", centred, centred) / near.shape[1]
    smallest = np.linalg.eigvalsh(covariance)[:, 0]
    noise = float(np.median(np.sqrt(np.maximum(smallest, 0.0))))
    return ScanSampling(spacing=spacing, noise=noise)
