"""Energy-model flattening: exact on developable pieces, bounded area error and no flips
on curved ones, material options acting as intended, deterministic, and the CLI."""

import json

import numpy as np
import pytest

from MTMWorkbench.cli import main
from MTMWorkbench.core.flattening import (_AreaBand, _LaplacianSolver, _Objective,
                                          _relax_nodes, _Springs, _topology, _untangle,
                                          flatten, mesh_edges)
from MTMWorkbench.core.readers import read_scan, write_obj
from MTMWorkbench.errors import GeometryError

from meshes import (cone_patch, cylinder_patch, grid_triangles, plane_patch, sphere_cap,
                    triangle_areas)


def edge_lengths(vertices, edges):
    return np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)


def flat_lengths(piece):
    return np.linalg.norm(piece.uv[piece.edges[:, 1]] - piece.uv[piece.edges[:, 0]], axis=1)


def flat_areas_of(uv, triangles):
    p = uv[triangles]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


def flat_areas(piece):
    return flat_areas_of(piece.uv, piece.triangles)


@pytest.mark.parametrize("make", [cylinder_patch, cone_patch], ids=["cylinder", "cone"])
@pytest.mark.parametrize("method", ["newton", "relax"])
def test_developable_patch_keeps_every_edge_length(make, method):
    vertices, triangles = make()
    piece = flatten(vertices, triangles, method=method)
    rest = edge_lengths(vertices, piece.edges)
    assert np.allclose(piece.rest_lengths, rest, rtol=0, atol=0)
    assert np.max(np.abs(flat_lengths(piece) - rest) / rest) < 1e-6
    assert abs(piece.area_2d - triangle_areas(vertices, triangles).sum()) < 1e-6 * piece.area_3d
    assert piece.flips == 0 and np.all(flat_areas(piece) > 0)


def test_cylinder_unrolls_to_its_rectangle_with_the_grain_upright():
    radius, angle, height, n_around, n_up = 150.0, np.pi, 300.0, 40, 30
    vertices, triangles = cylinder_patch(radius, angle, height, n_around, n_up)
    piece = flatten(vertices, triangles, grain=(0.0, 0.0, 1.0))
    chord = 2 * radius * np.sin(angle / (n_around - 1) / 2)
    width, tall = np.ptp(piece.uv, axis=0)
    assert width == pytest.approx((n_around - 1) * chord, rel=1e-9)
    assert tall == pytest.approx(height, rel=1e-9)
    # The rulings (one column of the grid) become vertical lines, the circles horizontal.
    grid = piece.uv.reshape(n_up, n_around, 2)
    assert np.ptp(grid[:, :, 0], axis=0).max() < 1e-6
    assert np.ptp(grid[:, :, 1], axis=1).max() < 1e-6
    assert piece.uv.min(axis=0) == pytest.approx([0.0, 0.0], abs=1e-12)


def test_planar_mesh_flattens_to_an_isometric_copy():
    vertices, triangles = plane_patch()
    piece = flatten(vertices, triangles)
    # Best rigid motion from the plane to the result: a rotation (no mirror), exact.
    source = vertices[:, :2] - vertices[:, :2].mean(axis=0)
    target = piece.uv - piece.uv.mean(axis=0)
    u, _, vt = np.linalg.svd(source.T @ target)
    rotation = u @ vt
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    assert np.abs(source @ rotation - target).max() < 1e-8
    assert piece.energy_unit < 1e-16 and piece.flips == 0


def test_sphere_cap_has_no_flips_and_area_within_the_bound():
    vertices, triangles = sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=20)
    for tolerance in (1e-3, 1e-4):
        piece = flatten(vertices, triangles, area_tolerance=tolerance)
        assert piece.flips == 0 and np.all(flat_areas(piece) > 0)
        assert abs(piece.area_error_pct) <= 100 * tolerance * (1 + 1e-9)
        assert piece.area_3d == pytest.approx(triangle_areas(vertices, triangles).sum())
        assert piece.area_2d == pytest.approx(flat_areas(piece).sum())
        # A 60 degree cap cannot be flattened without a few per cent of strain.
        assert 2.0 < piece.rms_strain_pct < 8.0
        assert piece.energy_unit == pytest.approx(
            0.5 * np.sum(piece.rest_lengths * piece.edge_strain ** 2))


def test_relaxation_lowers_the_energy_of_the_initial_flattening():
    vertices, triangles = sphere_cap(n_rings=12)
    start = flatten(vertices, triangles, max_iterations=0)
    relaxed = flatten(vertices, triangles, method="relax", max_iterations=200)
    newton = flatten(vertices, triangles, method="newton")
    assert relaxed.energy < start.energy
    assert newton.energy <= relaxed.energy * (1 + 1e-3)
    for piece in (start, relaxed, newton):
        assert piece.flips == 0 and abs(piece.area_error_pct) <= 0.1 * (1 + 1e-9)


def test_relax_keeps_nodes_within_the_move_bound_per_sweep():
    vertices, triangles = sphere_cap(n_rings=10)
    start = flatten(vertices, triangles, max_iterations=0)
    springs = _Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices))
    boundary = _topology(vertices, start.triangles, triangle_areas(vertices, triangles),
                         None)[0].boundary_halfedges
    band = _AreaBand(start.area_3d, 1e-3)
    uv, sweeps, _ = _relax_nodes(start.uv.copy(), springs, start.triangles, boundary, band,
                                 max_sweeps=1, tol=0.0, move_bound=0.01)
    moved = np.linalg.norm(uv - start.uv, axis=1)
    assert sweeps == 1
    assert moved.max() <= 0.01 * (1 + 1e-9) and np.count_nonzero(moved) > len(moved) // 2
    assert springs.energy(uv) < springs.energy(start.uv)


def test_same_input_gives_bit_identical_output():
    vertices, triangles = sphere_cap(n_rings=15)
    for method in ("newton", "relax"):
        a = flatten(vertices, triangles, method=method, max_iterations=50)
        b = flatten(vertices, triangles, method=method, max_iterations=50)
        assert np.array_equal(a.uv, b.uv) and a.energy == b.energy
        assert a.iterations == b.iterations


def test_inconsistent_input_orientation_is_repaired():
    vertices, triangles = sphere_cap(n_rings=10)
    mixed = triangles.copy()
    mixed[1::2] = mixed[1::2][:, ::-1]
    reference = flatten(vertices, triangles)
    piece = flatten(vertices, mixed)
    assert piece.flips == 0

    def canonical(tris):  # the same cycle whichever corner comes first
        return np.array([np.roll(t, -int(np.argmin(t))) for t in tris])

    assert np.array_equal(canonical(piece.triangles), canonical(triangles))
    assert piece.energy == pytest.approx(reference.energy, rel=1e-9)


def test_structure_line_stiffness_keeps_its_edges_nearer_their_length():
    n_rings = 16
    vertices, triangles = sphere_cap(n_rings=n_rings)
    # A meridian from the apex to the rim: the first vertex of every ring.
    meridian = np.array([0] + [1 + 3 * i * (i - 1) for i in range(1, n_rings + 1)])
    uniform = flatten(vertices, triangles)
    stiff = flatten(vertices, triangles, structure_edges=[meridian], structure_stiffness=50.0)
    edges, _ = mesh_edges(triangles)
    pairs = np.sort(np.stack([meridian[:-1], meridian[1:]], 1), axis=1)
    on_line = (edges[:, None, :] == pairs[None]).all(axis=2).any(axis=1)
    assert on_line.sum() == n_rings
    assert np.all(stiff.stiffness[on_line] == 50.0) and np.all(stiff.stiffness[~on_line] == 1.0)
    before = np.abs(uniform.edge_strain[on_line]).max()
    after = np.abs(stiff.edge_strain[on_line]).max()
    assert after < 0.5 * before
    length_3d = edge_lengths(vertices, edges[on_line]).sum()
    assert abs(flat_lengths(stiff)[on_line].sum() - length_3d) < 0.5 * abs(
        flat_lengths(uniform)[on_line].sum() - length_3d)
    # The same line given as an edge list.
    as_edges = flatten(vertices, triangles, structure_edges=pairs.tolist(),
                       structure_stiffness=50.0)
    assert np.array_equal(as_edges.uv, stiff.uv)


def test_structure_line_must_follow_mesh_edges():
    vertices, triangles = sphere_cap(n_rings=5)
    with pytest.raises(GeometryError, match="not joined by a mesh edge"):
        flatten(vertices, triangles, structure_edges=[[0, len(vertices) - 1]])


def test_orthotropic_fabric_strains_less_along_its_stiff_direction():
    vertices, triangles = sphere_cap(n_rings=16)
    grain = np.array([1.0, 0.0, 0.0])
    edges, _ = mesh_edges(triangles)
    direction = vertices[edges[:, 1]] - vertices[edges[:, 0]]
    cos = np.abs(direction @ grain) / np.linalg.norm(direction, axis=1)
    along, across = cos > 0.9, cos < 0.3
    warp_stiff = flatten(vertices, triangles, grain=grain, warp_weft=(10.0, 1.0))
    weft_stiff = flatten(vertices, triangles, grain=grain, warp_weft=(1.0, 10.0))
    strain_w, strain_f = np.abs(warp_stiff.edge_strain), np.abs(weft_stiff.edge_strain)
    assert strain_w[along].mean() < 0.7 * strain_f[along].mean()
    assert strain_f[across].mean() < 0.7 * strain_w[across].mean()
    # Stiffness follows cos^2 (in the triangles' planes): 10 along the grain, 1 across.
    assert np.all((warp_stiff.stiffness >= 1.0 - 1e-12) & (warp_stiff.stiffness <= 10.0 + 1e-12))
    assert warp_stiff.stiffness[along].mean() > 9.0 and warp_stiff.stiffness[across].mean() < 2.5


def test_edge_stiffness_scale_changes_energy_not_shape():
    vertices, triangles = sphere_cap(n_rings=10)
    edges, _ = mesh_edges(triangles)
    unit = flatten(vertices, triangles)
    doubled = flatten(vertices, triangles, edge_stiffness=np.full(len(edges), 2.0))
    called = flatten(vertices, triangles, edge_stiffness=lambda e, v: np.full(len(e), 2.0))
    assert np.allclose(doubled.uv, unit.uv, atol=1e-6)
    assert np.array_equal(doubled.uv, called.uv)
    assert doubled.energy == pytest.approx(2 * doubled.energy_unit)
    assert np.array_equal(doubled.edges, edges)
    with pytest.raises(ValueError):
        flatten(vertices, triangles, edge_stiffness=np.ones(3))


def test_method_bfs_initial_flattening_is_exact_on_developable_patches():
    vertices, triangles = cone_patch()
    piece = flatten(vertices, triangles, initial="bfs", max_iterations=0)
    assert np.abs(piece.edge_strain).max() < 1e-10
    assert not any("folded" in warning for warning in piece.warnings)


def mobius_strip(n=30):
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    points = []
    for t in (-1.0, 1.0):
        r = 100 + 20 * t * np.cos(angle / 2)
        points.append(np.stack([r * np.cos(angle), r * np.sin(angle),
                                20 * t * np.sin(angle / 2)], 1))
    vertices = np.concatenate(points)
    triangles = []
    for k in range(n):
        a, b, c, d = k, (k + 1) % n, n + k, n + (k + 1) % n
        if k == n - 1:  # the half twist joins each side to the other
            b, d = n, 0
        triangles += [(a, b, d), (a, d, c)]
    return vertices, np.array(triangles)


def test_bad_meshes_raise_one_line_geometry_errors():
    vertices, triangles = plane_patch(n=6)
    edges, triangle_edges = mesh_edges(triangles)
    inner = edges[np.argmax(np.bincount(triangle_edges.ravel()) == 2)]
    cases = {
        "no triangles": (vertices, np.zeros((0, 3), int)),
        "NaN": (np.where(np.arange(len(vertices))[:, None] == 3, np.nan, vertices), triangles),
        "degenerate": (vertices, np.vstack([triangles, [[0, 1, 2]]])),
        "separate parts": (np.vstack([vertices, vertices + 1000]),
                           np.vstack([triangles, triangles + len(vertices)])),
        "non-manifold": (np.vstack([vertices, [[0, 0, 50]]]),
                         np.vstack([triangles, [[inner[0], inner[1], len(vertices)]]])),
        "closed": (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]]),
                   np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])),
        "orientable": mobius_strip(),
        "no triangle": (np.vstack([vertices, [[5, 5, 5]]]), triangles),
    }
    for expected, (v, t) in cases.items():
        with pytest.raises(GeometryError, match=expected) as error:
            flatten(v, t)
        assert "\n" not in str(error.value) and str(error.value).startswith("flatten: ")


def test_grid_triangles_cover_the_grid_counter_clockwise():
    triangles = grid_triangles(3, 4)
    assert len(triangles) == 2 * 2 * 3
    u, v = np.meshgrid(np.arange(4.0), np.arange(3.0))
    points = np.stack([u.ravel(), v.ravel(), np.zeros(12)], 1)
    assert triangle_areas(points, triangles).sum() == pytest.approx(6.0)
    e1 = points[triangles[:, 1]] - points[triangles[:, 0]]
    e2 = points[triangles[:, 2]] - points[triangles[:, 0]]
    assert np.all(np.cross(e1, e2)[:, 2] > 0)


def test_sphere_cap_mesh_is_the_cap():
    vertices, triangles = sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=40)
    assert np.allclose(np.linalg.norm(vertices, axis=1), 100.0)
    exact = 2 * np.pi * 100.0 ** 2 * (1 - np.cos(np.radians(60)))
    assert triangle_areas(vertices, triangles).sum() == pytest.approx(exact, rel=2e-3)
    edges, _ = mesh_edges(triangles)
    assert len(vertices) - len(edges) + len(triangles) == 1  # a disc


def test_cli_round_trip_keeps_vertex_order_with_z_zero(tmp_path, capsys):
    vertices, triangles = cylinder_patch(n_around=12, n_up=8)
    source, output = tmp_path / "piece.obj", tmp_path / "flat.obj"
    write_obj(source, vertices, triangles)
    assert main(["flatten", str(source), str(output), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    for key in ("area_error_pct", "max_strain_pct", "energy", "flips", "seconds"):
        assert key in report
    assert report["flips"] == 0 and report["max_strain_pct"] < 1e-4
    flat = read_scan(output)
    assert flat.points.shape == vertices.shape and np.all(flat.points[:, 2] == 0)
    expected = flatten(vertices, triangles).uv
    assert np.array_equal(flat.points[:, :2], expected)
    assert np.array_equal(flat.faces, triangles)
    assert main(["flatten", str(source), str(output)]) == 0
    text = capsys.readouterr().out
    assert "area error" in text and "max strain" in text and "seconds" in text


@pytest.mark.parametrize("content", [
    "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 1 1 0\nf 1 2 4\nf 1 4 3\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\n",
    "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
])
def test_cli_bad_mesh_exits_2_with_one_line(tmp_path, capsys, content):
    source = tmp_path / "bad.obj"
    source.write_text(content)
    output = tmp_path / "out.obj"
    assert main(["flatten", str(source), str(output)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {source}: ")
    assert not output.exists()


def test_objective_gradient_matches_finite_differences_with_the_barrier_acting():
    vertices, triangles = sphere_cap(n_rings=4)
    start = flatten(vertices, triangles, max_iterations=0)
    springs = _Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices))
    _, triangle_edges = mesh_edges(start.triangles)
    # Squeeze the map a little so that the barrier (or the untangling penalty) holds part
    # of the triangles.
    x = start.uv * np.array([1.0, 0.97])
    rng = np.random.default_rng(1)
    for untangle in (0.0, 10.0):
        objective = _Objective(springs, start.triangles, triangle_edges,
                               triangle_areas(vertices, start.triangles), threshold=0.999,
                               untangle=untangle)
        energy, cache = objective.value(x)
        assert 0 < len(cache[6]) < len(triangles)
        grad = objective.gradient(cache)
        for _ in range(5):
            direction = rng.normal(size=x.shape)
            h = 1e-6
            numeric = (objective.value(x + h * direction)[0]
                       - objective.value(x - h * direction)[0]) / (2 * h)
            assert np.vdot(grad, direction) == pytest.approx(numeric, rel=1e-6)


def test_seed_triangle_and_move_bound_options():
    vertices, triangles = cone_patch(n_around=20, n_along=10)
    for seed in (0, len(triangles) - 1):
        piece = flatten(vertices, triangles, seed_triangle=seed, move_bound=0.5)
        assert np.abs(piece.edge_strain).max() < 1e-6 and piece.flips == 0
    with pytest.raises(GeometryError, match="seed triangle"):
        flatten(vertices, triangles, seed_triangle=len(triangles))
    cap_vertices, cap_triangles = sphere_cap(n_rings=8)
    bounded = flatten(cap_vertices, cap_triangles, move_bound=0.05, max_iterations=400)
    free = flatten(cap_vertices, cap_triangles)
    assert bounded.flips == 0 and bounded.energy == pytest.approx(free.energy, rel=1e-2)


def test_untangling_opens_triangles_folded_in_a_start():
    vertices, triangles = sphere_cap(n_rings=8)
    start = flatten(vertices, triangles, max_iterations=0)
    topo = _topology(vertices, start.triangles, triangle_areas(vertices, start.triangles),
                     None)[0]
    springs = _Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices))
    uv = start.uv.copy()
    # Throw vertex 1 (first ring) across the apex: its fan folds over.
    uv[1] = 2 * uv[0] - uv[1]
    assert np.sum(flat_areas_of(uv, start.triangles) <= 0) >= 2
    solver = _LaplacianSolver(springs.laplacian())
    band = _AreaBand(start.area_3d, 1e-3)
    opened, ok = _untangle(uv, springs, topo, triangle_areas(vertices, start.triangles),
                           solver, band)
    assert ok and np.all(flat_areas_of(opened, start.triangles) > 0)


def test_small_pieces_and_holes_flatten_exactly_and_a_tube_is_refused():
    one = flatten(np.array([[0, 0, 0], [3, 0, 0], [0, 4, 1.0]]), np.array([[0, 1, 2]]))
    assert np.abs(one.edge_strain).max() < 1e-12 and one.flips == 0
    # A planar annulus (a piece with a hole): exact, and the hole is not counted.
    angle = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    radii = np.array([50.0, 60.0, 70.0, 80.0])
    points = np.array([[r * np.cos(t), r * np.sin(t), 0.0] for r in radii for t in angle])
    ring = []
    for i in range(3):
        for j in range(40):
            a, b = i * 40 + j, i * 40 + (j + 1) % 40
            ring += [[a, b, b + 40], [a, b + 40, a + 40]]
    annulus = flatten(points, np.array(ring))
    assert np.abs(annulus.edge_strain).max() < 1e-9 and annulus.flips == 0
    assert annulus.area_3d == pytest.approx(annulus.area_2d, rel=1e-12)
    # A closed tube has no flat layout without a cut.
    tube = [[i * 40 + j, i * 40 + (j + 1) % 40, (i + 1) * 40 + (j + 1) % 40] for i in range(3)
            for j in range(40)]
    tube += [[i * 40 + j, (i + 1) * 40 + (j + 1) % 40, (i + 1) * 40 + j] for i in range(3)
             for j in range(40)]
    cylinder = np.array([[60 * np.cos(t), 60 * np.sin(t), 20.0 * i] for i in range(4)
                         for t in angle])
    with pytest.raises(GeometryError, match="cut open"):
        flatten(cylinder, np.array(tube))


def distance_to_chord(uv, path):
    """Largest distance (mm) of a path's flat nodes to the line through its two ends."""
    p = uv[path]
    chord = (p[-1] - p[0]) / np.linalg.norm(p[-1] - p[0])
    offset = p - p[0]
    return float(np.abs(offset[:, 0] * chord[1] - offset[:, 1] * chord[0]).max())


def cone_base_arc():
    """Cone patch (a quarter turn) and the nodes of its base circle, an arc when flat."""
    vertices, triangles = cone_patch(angle=np.pi / 2, n_around=20, n_along=12)
    return vertices, triangles, 11 * 20 + np.arange(20)


def cap_rim_arc():
    """Spherical cap and a third of its rim."""
    vertices, triangles = sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=12)
    rim = len(vertices) - 6 * 12 + np.arange(6 * 12 // 3 + 1)
    return vertices, triangles, rim


@pytest.mark.parametrize("make", [cone_base_arc, cap_rim_arc], ids=["cone", "cap"])
@pytest.mark.parametrize("method", ["newton", "relax"])
def test_straight_path_comes_out_on_one_line(make, method):
    vertices, triangles, path = make()
    free = flatten(vertices, triangles, method=method)
    straight = flatten(vertices, triangles, method=method, straight_paths=[path])
    size = np.ptp(straight.uv, axis=0).max()
    assert distance_to_chord(free.uv, path) > 10.0
    assert distance_to_chord(straight.uv, path) < 1e-9 * size
    # In order along the line (no node folded back over another).
    along = (straight.uv[path] - straight.uv[path[0]]) @ (straight.uv[path[-1]]
                                                          - straight.uv[path[0]])
    assert np.all(np.diff(along) > 0)
    assert straight.energy > 1.5 * free.energy
    assert abs(straight.area_error_pct) <= 100 * 1e-4 * (1 + 1e-9)
    assert straight.flips == 0 and np.all(flat_areas(straight) > 0)


def test_straight_path_with_every_other_option():
    vertices, triangles, path = cap_rim_arc()
    options = dict(structure_stiffness=50.0, grain=(1.0, 0.0, 0.0), warp_weft=(2.0, 1.0),
                   area_tolerance=1e-3, initial="bfs")
    for method in ("newton", "relax"):
        soft = flatten(vertices, triangles, method=method, straight_paths=[path], **options)
        stiff = flatten(vertices, triangles, method=method, straight_paths=[path],
                        structure_edges=[path], **options)
        length_3d = edge_lengths(vertices, np.stack([path[:-1], path[1:]], 1)).sum()
        for piece in (soft, stiff):
            assert distance_to_chord(piece.uv, path) < 1e-9 * np.ptp(piece.uv, axis=0).max()
            assert abs(piece.area_error_pct) <= 0.1 * (1 + 1e-9)
            assert piece.flips == 0
        if method == "newton":  # (node by node, stiff lines relax too slowly to tell)
            # The line still stretches or shrinks as the energy asks: a structure line on
            # it keeps its length better.
            errors = [abs(np.linalg.norm(np.diff(p.uv[path], axis=0), axis=1).sum()
                          - length_3d) for p in (soft, stiff)]
            assert errors[1] < 0.5 * errors[0]


def test_straight_paths_already_straight_keep_a_developable_piece_exact():
    # The bottom circle and a ruling of a cylinder unroll straight: the constraint costs
    # nothing there, and two paths may share their corner.
    vertices, triangles = cylinder_patch(n_around=20, n_up=10)
    bottom, ruling = np.arange(20), np.arange(0, 200, 20)
    for method in ("newton", "relax"):
        piece = flatten(vertices, triangles, method=method, straight_paths=[bottom, ruling])
        assert np.abs(piece.edge_strain).max() < 1e-6 and piece.flips == 0
        for path in (bottom, ruling):
            assert distance_to_chord(piece.uv, path) < 1e-9 * np.ptp(piece.uv, axis=0).max()


def test_two_vertex_straight_paths_change_nothing_and_bad_paths_raise():
    vertices, triangles, path = cap_rim_arc()
    free = flatten(vertices, triangles)
    assert np.array_equal(flatten(vertices, triangles, straight_paths=[path[:2]]).uv, free.uv)
    bad = {"not joined by a mesh edge": [[path[0], path[2]]],
           "visits a vertex twice": [[path[0], path[1], path[0]]],
           "more than two straight paths": [path[:3], path[1:4], path[:4][::-1]],
           "share more than one vertex": [path[:4], path[2:6]]}
    for expected, paths in bad.items():
        with pytest.raises(GeometryError, match=expected) as error:
            flatten(vertices, triangles, straight_paths=paths)
        assert "\n" not in str(error.value)
