"""Stature from a scan whose crown is unsampled (core/body.py: estimate_stature)."""

import numpy as np
import pytest

from MTMWorkbench.core.body import estimate_stature


def head_scan(top=1700.0, radii=(75.0, 95.0, 110.0), unseen_mm=12.0, spacing=3.0):
    """Points on an ellipsoidal head (half-axes x, y, z, mm) on a column of a neck, the top
    ``unseen_mm`` of it left unsampled as a scanner leaves it; floor at z = 0."""
    a, b, c = radii
    centre = top - c
    points = []
    for z in np.arange(top - 2.0 * c, top - unseen_mm, spacing):
        r = np.sqrt(max(0.0, 1.0 - ((z - centre) / c) ** 2))
        n = max(8, int(2 * np.pi * max(a, b) * r / spacing))
        t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
        points.append(np.column_stack([a * r * np.cos(t), b * r * np.sin(t), np.full(n, z)]))
    body = np.column_stack([np.zeros(200), np.zeros(200), np.linspace(0.0, top - 2.0 * c, 200)])
    return np.vstack(points + [body])


@pytest.mark.parametrize("unseen_mm", [5.0, 12.0, 20.0])
def test_a_round_crown_is_found_above_the_highest_points(unseen_mm):
    points = head_scan(radii=(90.0, 90.0, 90.0), unseen_mm=unseen_mm)
    assert points[:, 2].max() < 1700.0 - unseen_mm + 1e-9
    assert estimate_stature(points) == pytest.approx(1700.0, abs=1.0)


def test_an_oval_head_keeps_its_crown():
    """A head that is no sphere (longer front to back than across, taller than long): the
    sphere over the top 20 mm of the points follows the crown within 2 mm. One over the top
    60 mm is pulled off it by the head's sides (4 mm low on this head; on the scans the
    forehead and the back of the head put it 3.6 mm high on average)."""
    points = head_scan(radii=(75.0, 100.0, 115.0), unseen_mm=12.0)
    assert 1698.0 <= estimate_stature(points) <= 1702.0


def test_no_head_falls_back_to_the_highest_points():
    column = np.column_stack([np.zeros(500), np.zeros(500), np.linspace(0.0, 1500.0, 500)])
    assert estimate_stature(column) == pytest.approx(column[-20:, 2].mean())
