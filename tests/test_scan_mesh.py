"""Scanner meshes: faces sampled into points (core/surface_sampling.py) before the body is
cleaned, so that a coarse mesh reads like a point scan of the same surface."""

import json
import time

import numpy as np
import pytest
from scipy.spatial import cKDTree

from MTMWorkbench.core.body import prepare_body, surface_points
from MTMWorkbench.core.scan import RawScan
from MTMWorkbench.core.surface_sampling import sample_faces

from conftest import BODIES_DIR, run_cli

SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
SQUARE_FACES = np.array([[0, 1, 2], [0, 2, 3]])
F01 = BODIES_DIR / "f01_avg_young_female"
F01_MESH = F01 / "f01_avg_young_female_scan_mesh.wrl"


def grid_queries(step=0.005):
    """A fine grid over the unit square (z = 0)."""
    u = np.arange(0.0, 1.0 + step / 2, step)
    x, y = np.meshgrid(u, u)
    return np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])


def sampled_square(spacing):
    return np.concatenate([SQUARE, sample_faces(SQUARE, SQUARE_FACES, spacing)])


def test_square_exact_small_cases():
    # spacing 0.5: one point inside each side, two on the diagonal (length 1.41), no room inside
    np.testing.assert_allclose(sorted(map(tuple, sample_faces(SQUARE, SQUARE_FACES, 0.5))),
                               sorted([(0.5, 0, 0), (1, 0.5, 0), (0.5, 1, 0), (0, 0.5, 0),
                                       (1 / 3, 1 / 3, 0), (2 / 3, 2 / 3, 0)]), atol=1e-15)
    # spacing 1: only the diagonal's midpoint; more than the diagonal: the vertices are enough
    np.testing.assert_array_equal(sample_faces(SQUARE, SQUARE_FACES, 1.0), [[0.5, 0.5, 0.0]])
    assert sample_faces(SQUARE, SQUARE_FACES, 1.5).shape == (0, 3)
    # spacing 0.25: 4 sides x 3 + the diagonal's 5 (6 segments) + 2 triangles x 3 inside
    # (a lattice of 4 subdivisions: legs cut at the pitch)
    assert sample_faces(SQUARE, SQUARE_FACES, 0.25).shape == (4 * 3 + 5 + 2 * 3, 3)


@pytest.mark.parametrize("spacing", [0.3, 0.1, 0.037, 0.02])
def test_square_is_covered_on_its_plane_without_repeats(spacing):
    points = sampled_square(spacing)
    assert (points[:, 2] == 0.0).all()
    assert points[:, :2].min() >= 0.0 and points[:, :2].max() <= 1.0
    gaps, _ = cKDTree(points).query(grid_queries())
    # a square grid of pitch `spacing` leaves 0.71 spacing; the diagonal's own cut a little more
    assert gaps.max() <= 0.8 * spacing
    nearest, _ = cKDTree(points).query(points, k=2)
    assert nearest[:, 1].min() > 0.1 * spacing  # no point repeated where the triangles meet


def test_density_is_uniform_over_the_area():
    spacing = 0.002
    points = sample_faces(SQUARE, SQUARE_FACES, spacing)
    bins = 7  # not a divisor of the lattice, so that no bin edge runs along a row of points
    counts, _, _ = np.histogram2d(points[:, 0], points[:, 1], bins=bins, range=[[0, 1], [0, 1]])
    inner = counts[1:-1, 1:-1]  # the outer ring also holds the square's own edges
    assert inner.std() / inner.mean() < 0.02
    assert inner.min() > 0.97 * inner.mean() and inner.max() < 1.03 * inner.mean()
    # one point per spacing**2 on right isosceles triangles (their legs cut at the pitch)
    assert inner.mean() * bins ** 2 == pytest.approx(1.0 / spacing ** 2, rel=0.02)
    # the two triangles (below and above the diagonal) get the same number of points
    below = points[:, 1] < points[:, 0] - 1e-9
    above = points[:, 1] > points[:, 0] + 1e-9
    assert below.sum() == above.sum()


def test_count_follows_the_area():
    """A square four times larger gets four times the points at the same pitch."""
    small = sample_faces(SQUARE, SQUARE_FACES, 0.005)
    large = sample_faces(SQUARE * 2.0, SQUARE_FACES, 0.005)
    assert len(large) / len(small) == pytest.approx(4.0, rel=0.02)


def test_same_points_whatever_the_face_order_and_orientation():
    rng = np.random.default_rng(7)
    points = rng.uniform(0, 10, (30, 3))
    faces = np.array([rng.choice(30, 3, replace=False) for _ in range(40)])
    first = sample_faces(points, faces, 0.7)
    shuffled = faces[rng.permutation(len(faces))][:, [2, 0, 1]][:, ::-1]
    second = sample_faces(points, shuffled, 0.7)
    assert len(first) == len(second)
    distance, _ = cKDTree(first).query(second)
    assert distance.max() < 1e-9
    np.testing.assert_array_equal(first, sample_faces(points, faces, 0.7))  # bit for bit again


def test_spacing_at_a_whole_ratio_is_not_decided_by_rounding():
    """An edge of exactly 3 pitches is cut in 3, also when the ratio's float is a hair above 3."""
    for spacing in (1.0 / 3.0, 0.1, 0.7):
        length = 3 * spacing
        segment = np.array([[0.0, 0.0, 0.0], [length, 0.0, 0.0], [0.0, 1e-9, 0.0]])
        on_edge = sample_faces(segment, [[0, 1, 2]], spacing)
        on_edge = on_edge[np.abs(on_edge[:, 1]) == 0.0]
        assert len(on_edge) == 2, spacing


def test_degenerate_and_empty_input():
    line = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    samples = sample_faces(line, [[0, 1, 2]], 0.1)
    assert np.isfinite(samples).all() and (samples[:, 1:] == 0).all()
    assert sample_faces(SQUARE, np.empty((0, 3), dtype=np.int64), 0.1).shape == (0, 3)
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ValueError):
            sample_faces(SQUARE, SQUARE_FACES, bad)
    with pytest.raises(ValueError):
        sample_faces(SQUARE, [[0, 1, 4]], 0.1)


def test_max_points_widens_the_pitch():
    samples = sample_faces(SQUARE, SQUARE_FACES, 0.001, max_points=1000)
    assert 200 < len(samples) <= 1000


def uv_sphere(radius, rings, segments):
    """A closed sphere mesh: rings x segments quads split in two, and the poles' fans."""
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    points = np.column_stack([np.sin(t).ravel() * np.cos(p).ravel(), np.sin(t).ravel() * np.sin(p).ravel(),
                              np.cos(t).ravel()])
    points = np.vstack([[0, 0, 1], points, [0, 0, -1]]) * radius
    ring = lambda r, s: 1 + r * segments + s % segments  # noqa: E731
    faces = [(0, ring(0, s), ring(0, s + 1)) for s in range(segments)]
    for r in range(rings - 2):
        for s in range(segments):
            faces += [(ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)),
                      (ring(r, s), ring(r + 1, s + 1), ring(r, s + 1))]
    last = len(points) - 1
    faces += [(ring(rings - 2, s + 1), ring(rings - 2, s), last) for s in range(segments)]
    return points, np.array(faces)


def test_a_scanner_sized_mesh_samples_fast():
    points, faces = uv_sphere(radius=400.0, rings=90, segments=140)  # ~25k faces, edges ~14-18 mm
    assert 24_000 <= len(faces) <= 26_000
    start = time.perf_counter()
    samples = sample_faces(points, faces, 2.5)
    seconds = time.perf_counter() - start
    assert seconds < 1.0, seconds
    radii = np.linalg.norm(samples, axis=1)
    assert radii.max() <= 400.0 + 1e-9 and radii.min() > 399.0  # on the faces (chords of the sphere)
    area = 4 * np.pi * 400.0 ** 2
    assert 1.0 / 2.5 ** 2 <= len(samples) / area <= 2.0 / 2.5 ** 2


def test_prepare_body_samples_a_mesh_and_says_so():
    points, faces = uv_sphere(radius=400.0, rings=40, segments=60)
    scan = RawScan(points=points, faces=faces, source="sphere.ply", format="ply")
    notes = []
    sampled = surface_points(scan, notes)
    assert len(sampled) > 20 * len(points)
    np.testing.assert_array_equal(sampled[:len(points)], points)  # the vertices come first, kept
    assert len(notes) == 1
    assert notes[0].startswith(f"sampled {len(sampled) - len(points)} point(s) from the {len(faces)} face(s), ")
    point_set = surface_points(RawScan(points=points, faces=None, source="s.xyz", format="xyz"))
    np.testing.assert_array_equal(point_set, points)
    no_faces = surface_points(RawScan(points=points, faces=np.empty((0, 3), dtype=np.int64), source="s",
                                      format="ply"))
    np.testing.assert_array_equal(no_faces, points)


def test_a_point_file_with_a_few_stray_faces_is_read_as_points():
    """Faces joining a handful of a file's points are strays, not its surface: sampled, a
    face across the body would scatter points through the air."""
    points, faces = uv_sphere(radius=400.0, rings=40, segments=60)
    stray = np.array([[0, len(points) // 2, len(points) - 1], [1, 2, len(points) // 3]])
    notes = []
    read = surface_points(RawScan(points=points, faces=stray, source="cloud.ply", format="ply"), notes)
    np.testing.assert_array_equal(read, points)
    assert notes == [f"ignored the 2 face(s): they join only 6 of the {len(points)} points (a point file "
                     "with stray faces, not a mesh)"]
    half = faces[: len(faces) // 2]  # a mesh with half its vertices joined: still a mesh
    assert len(surface_points(RawScan(points=points, faces=half, source="half.ply", format="ply"))) > 5 * len(points)


@pytest.mark.skipif(not F01_MESH.exists(), reason=f"{F01_MESH} not found")
def test_shared_scan_mesh_is_a_body_in_mm_with_its_stature():
    result = run_cli("info", F01_MESH, "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    meta = json.loads((F01 / "f01_avg_young_female_meta.json").read_text())
    assert info["faces"] == meta["files"]["scan_mesh_wrl"]["faces"]
    assert info["unit_detected"] == "mm" and info["up_axis_detected"] == "+Z" and info["front_axis_detected"] == "+Y"
    assert abs(info["stature_mm"] - meta["ground_truth"]["measurements"]["stature"]["value_mm"]) <= 15.0
    assert any(note.startswith("sampled ") and f"from the {info['faces']} face(s)" in note for note in info["notes"])
    assert info["outliers"] < 0.01 * info["points"]


@pytest.mark.skipif(not F01_MESH.exists(), reason=f"{F01_MESH} not found")
def test_shared_scan_mesh_prepares_like_its_point_scan():
    from MTMWorkbench.core.readers import read_scan

    body = prepare_body(read_scan(F01_MESH))
    assert body.frame.unit == "mm"
    assert any(w.startswith("sampled ") for w in body.warnings)
    assert body.n_outliers >= 0 and body.n_raw == len(body.points) + body.n_outliers


def row_cylinder(row_height, rows=40, segments=90, radius=60.0, bottom=0.0, closed=False):
    """A vertical tube meshed in rows of ``row_height`` from ``bottom`` up, optionally with a
    flat fan closing its bottom (a filled sole)."""
    angles = np.arange(segments) * 2.0 * np.pi / segments
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    points = np.vstack([np.column_stack([ring, np.full(segments, bottom + k * row_height)]) for k in range(rows)])
    faces = []
    for k in range(rows - 1):
        for j in range(segments):
            a, b = k * segments + j, k * segments + (j + 1) % segments
            faces += [[a, b, b + segments], [a, b + segments, a + segments]]
    if closed:
        points = np.vstack([points, [[0.0, 0.0, bottom]]])
        centre = len(points) - 1
        faces += [[centre, (j + 1) % segments, j] for j in range(segments)]
    return points, np.array(faces)


@pytest.mark.parametrize("row_height", [3.0, 9.0, 14.0])
def test_the_floor_lies_half_a_row_below_a_meshes_open_bottom(row_height):
    from MTMWorkbench.core.surface_sampling import floor_below_mesh

    points, faces = row_cylinder(row_height, bottom=25.0)
    assert floor_below_mesh(points, faces) == pytest.approx(0.5 * row_height, abs=1e-9)
    # The rule reads the bottom rows only: finer rows higher up change nothing.
    upper, upper_faces = row_cylinder(1.0, bottom=25.0 + 39 * row_height)
    both = np.vstack([points, upper]), np.vstack([faces, upper_faces + len(points)])
    assert floor_below_mesh(*both) == pytest.approx(0.5 * row_height, abs=1e-9)


def test_a_mesh_closed_flat_at_the_bottom_stands_on_it():
    from MTMWorkbench.core.surface_sampling import floor_below_mesh

    points, faces = row_cylinder(9.0, segments=200, closed=True)
    assert floor_below_mesh(points, faces) == 0.0
    assert floor_below_mesh(points, np.empty((0, 3), dtype=np.int64)) == 0.0


def test_points_with_a_stray_face_stand_on_their_lowest_point():
    """One face among a point file's points (790 mm tall here) is no scanner's bottom row:
    half its height would have lowered the floor by 395 mm."""
    from MTMWorkbench.core.surface_sampling import floor_below_mesh

    rng = np.random.default_rng(5)
    points = np.column_stack([rng.uniform(-150.0, 150.0, (2000, 2)), rng.uniform(0.0, 1700.0, 2000)])
    lowest, highest = int(np.argmin(points[:, 2])), int(np.argmin(np.abs(points[:, 2] - 790.0)))
    faces = np.array([[lowest, highest, (lowest + 1) % 2000]])
    assert floor_below_mesh(points, faces) == 0.0
    ring, ring_faces = row_cylinder(9.0)  # a real mesh's rows: still read
    assert floor_below_mesh(ring, ring_faces) == pytest.approx(4.5, abs=1e-9)


@pytest.mark.skipif(not F01_MESH.exists(), reason=f"{F01_MESH} not found")
def test_a_scanner_meshes_floor_is_lowered_to_the_true_floor():
    """The meta's floor is exact: the mesh's lowest vertex lies 2-11 mm above it on the shared
    and population meshes, and the lowered floor within 5 mm of it."""
    from MTMWorkbench.core.readers import read_scan

    meta = json.loads((F01 / "f01_avg_young_female_meta.json").read_text())
    body = prepare_body(read_scan(F01_MESH))
    notes = [n for n in body.frame.notes if n.startswith("floor ")]
    assert len(notes) == 1 and "below the lowest point" in notes[0]
    to_truth = np.array(meta["scan_frame"]["file_to_truth_4x4"])
    floor_in_file = np.linalg.solve(to_truth, [0.0, 0.0, 0.0, 1.0])[:3]
    true_floor = body.frame.points_to_body(floor_in_file[None])[0, 2]
    lowest = body.points[:, 2].min()
    assert lowest > 2.0  # the mesh stops above its floor, ...
    assert abs(true_floor) <= 5.0, true_floor  # ... which now lies at z = 0
