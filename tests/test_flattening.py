"""Energy-model flattening: exact on developable pieces, bounded area error and no flips
on curved ones, material options acting as intended, deterministic, and the CLI."""

import json

import numpy as np
import pytest

from MTMWorkbench.cli import main
from MTMWorkbench.core.flattening import flatten, mesh_edges
from MTMWorkbench.core.flattening.energy import LaplacianSolver, Springs
from MTMWorkbench.core.flattening.held_lines import LineStruts
from MTMWorkbench.core.level_lines import level_line
from MTMWorkbench.core.flattening.relaxation import relax_nodes
from MTMWorkbench.core.flattening.solver import AreaBand, Objective, untangle
from MTMWorkbench.core.flattening.topology import default_seed, topology, validate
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
    springs = Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices))
    boundary = topology(vertices, start.triangles, triangle_areas(vertices, triangles),
                        None)[0].boundary_halfedges
    band = AreaBand(start.area_3d, 1e-3)
    uv, sweeps, _ = relax_nodes(start.uv.copy(), springs, start.triangles, boundary, band,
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
    # The same line given as an edge list: the same edges held, but no node between two of
    # them whose turn a bend strut holds (core/flattening/bends.py).
    as_edges = flatten(vertices, triangles, structure_edges=pairs.tolist(),
                       structure_stiffness=50.0)
    hinged = flatten(vertices, triangles, structure_edges=[meridian], structure_stiffness=50.0,
                     bend_stiffness=0.0)
    assert np.array_equal(as_edges.uv, hinged.uv) and not np.array_equal(as_edges.uv, stiff.uv)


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
    springs = Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices))
    _, triangle_edges = mesh_edges(start.triangles)
    # Squeeze the map a little so that the barrier (or the untangling penalty) holds part
    # of the triangles.
    x = start.uv * np.array([1.0, 0.97])
    rng = np.random.default_rng(1)
    for strength in (0.0, 10.0):
        objective = Objective(springs, start.triangles, triangle_edges,
                              triangle_areas(vertices, start.triangles), threshold=0.999,
                              untangle=strength)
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
    topo = topology(vertices, start.triangles, triangle_areas(vertices, start.triangles),
                    None)[0]
    springs = Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices))
    uv = start.uv.copy()
    # Throw vertex 1 (first ring) across the apex: its fan folds over.
    uv[1] = 2 * uv[0] - uv[1]
    assert np.sum(flat_areas_of(uv, start.triangles) <= 0) >= 2
    solver = LaplacianSolver(springs.laplacian())
    band = AreaBand(start.area_3d, 1e-3)
    opened, ok = untangle(uv, springs, topo, triangle_areas(vertices, start.triangles),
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


def test_a_given_start_relaxes_to_the_same_piece_in_few_steps_in_any_placement():
    # A 60 degree cap strains a few per cent: the relaxed piece given back as the start
    # (turned, shifted or mirrored) is already at the minimum.
    vertices, triangles = sphere_cap(radius=100.0, half_angle_deg=60.0, n_rings=14)
    lines = [np.arange(5)]
    first = flatten(vertices, triangles, structure_edges=lines)
    c, s = np.cos(0.7), np.sin(0.7)
    placed = first.uv @ np.array([[c, s], [-s, c]]) + (300.0, -40.0)
    for start in (first.uv, placed, placed * (-1.0, 1.0)):
        again = flatten(vertices, triangles, structure_edges=lines, initial=start)
        assert again.energy == pytest.approx(first.energy, rel=1e-3)
        assert again.iterations < first.iterations / 3
        assert again.flips == 0 and np.all(flat_areas(again) > 0)
    with pytest.raises(ValueError, match="finite"):
        flatten(vertices, triangles, initial=first.uv[:-1])
    with pytest.raises(ValueError, match="finite"):
        flatten(vertices, triangles, initial=np.where(first.uv > 10, np.nan, first.uv))


def chord_angle_deg(uv, chord, path):
    a = uv[chord[1]] - uv[chord[0]]
    b = uv[path[-1]] - uv[path[0]]
    return float(np.degrees(np.arccos(abs(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b)))))


@pytest.mark.parametrize("method", ["newton", "relax"])
def test_a_chord_turns_to_within_its_bound_of_a_straight_path(method):
    # A cylinder unrolls to a rectangle: the chord from a bottom corner to three columns in
    # at the top leans 13.9 degrees off the ruling (the fold); turned to within 5 of it.
    vertices, triangles = cylinder_patch(n_around=20, n_up=10)
    ruling, chord = np.arange(0, 200, 20), (19, 9 * 20 + 16)
    free = flatten(vertices, triangles, method=method, straight_paths=[ruling])
    assert chord_angle_deg(free.uv, chord, ruling) == pytest.approx(13.9, abs=0.1)
    turned = flatten(vertices, triangles, method=method, straight_paths=[ruling],
                     parallel_chords=[(*chord, 0)], parallel_within_deg=5.0)
    assert chord_angle_deg(turned.uv, chord, ruling) == pytest.approx(5.0, abs=1e-6)
    assert distance_to_chord(turned.uv, ruling) < 1e-9 * np.ptp(turned.uv, axis=0).max()
    assert turned.energy > free.energy and turned.flips == 0
    assert abs(turned.area_error_pct) <= 100 * 1e-4 * (1 + 1e-9)
    # within its bound already: nothing to do, the same piece to the bit
    left = flatten(vertices, triangles, method=method, straight_paths=[ruling],
                   parallel_chords=[(*chord, 0)], parallel_within_deg=20.0)
    assert np.array_equal(left.uv, free.uv)
    with pytest.raises(ValueError, match="not a straight path"):
        flatten(vertices, triangles, straight_paths=[ruling], parallel_chords=[(*chord, 1)])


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


# ------------------------------------------- outcomes that must not hang on rounding

PERTURBATIONS = ("vertex order", "triangle order", "corner order", "rotated and moved",
                 "noise 1e-12")
ROUNDING_ONLY = ("corner order", "rotated and moved", "noise 1e-12")


def perturbed(vertices, triangles, kind, seed=0):
    """The same mesh renumbered, moved or shaken: ``(vertices, triangles, vertex_of,
    triangle_of)``, where ``vertex_of[i]`` / ``triangle_of[t]`` is the original index of
    the new vertex i / triangle t. Corner order is rotated, never reversed."""
    rng = np.random.default_rng(seed)
    n, m = len(vertices), len(triangles)
    vertex_of, triangle_of = np.arange(n), np.arange(m)
    if kind == "vertex order":
        vertex_of = rng.permutation(n)
        new_index = np.argsort(vertex_of)
        return vertices[vertex_of], new_index[triangles], vertex_of, triangle_of
    if kind == "triangle order":
        triangle_of = rng.permutation(m)
        return vertices, triangles[triangle_of], vertex_of, triangle_of
    if kind == "corner order":
        shift = (np.arange(3) + rng.integers(0, 3, m)[:, None]) % 3
        return vertices, np.take_along_axis(triangles, shift, axis=1), vertex_of, triangle_of
    if kind == "rotated and moved":
        rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        rotation *= np.sign(np.linalg.det(rotation))
        moved = vertices @ rotation.T + rng.normal(size=3) * 1000.0
        return moved, triangles, vertex_of, triangle_of
    assert kind == "noise 1e-12"
    size = np.ptp(vertices, axis=0).max()
    shaken = vertices + 1e-12 * size * rng.normal(size=vertices.shape)
    return shaken, triangles, vertex_of, triangle_of


def cycles(triangles):
    """Each triangle as its cycle starting at its smallest vertex (orientation kept)."""
    triangles = np.asarray(triangles)
    start = np.argmin(triangles, axis=1)
    return np.take_along_axis(triangles, (start[:, None] + np.arange(3)) % 3, axis=1)


def strain_by_edge(piece, vertex_of):
    """Edge strains in the order of the original mesh's edges."""
    ends = np.sort(vertex_of[piece.edges], axis=1)
    return piece.edge_strain[np.lexsort((ends[:, 1], ends[:, 0]))]


@pytest.mark.parametrize("kind", PERTURBATIONS)
def test_flattening_is_the_same_for_renumbered_moved_or_shaken_input(kind):
    vertices, triangles = sphere_cap(n_rings=12)
    v, t, vertex_of, triangle_of = perturbed(vertices, triangles, kind)
    for method in ("newton", "relax"):
        reference = flatten(vertices, triangles, method=method)
        piece = flatten(v, t, method=method)
        assert piece.flips == 0 and np.all(flat_areas(piece) > 0)
        assert abs(piece.area_error_pct) <= 100 * 1e-4 * (1 + 1e-9)
        assert np.array_equal(cycles(vertex_of[piece.triangles]), cycles(triangles[triangle_of]))
        assert piece.warnings == reference.warnings and piece.converged == reference.converged
        if method == "newton":
            assert piece.energy == pytest.approx(reference.energy, rel=1e-6)
            assert piece.area_error_pct == pytest.approx(reference.area_error_pct, abs=1e-9)
            assert np.abs(strain_by_edge(piece, vertex_of) - reference.edge_strain).max() < 1e-6
        else:  # node by node, colour by colour: the same minimum to its tolerance
            assert piece.energy == pytest.approx(reference.energy, rel=2e-3)


@pytest.mark.parametrize("kind", PERTURBATIONS)
def test_orientation_is_repaired_to_the_majority_for_any_numbering(kind):
    vertices, triangles = sphere_cap(n_rings=10)
    chosen = np.random.default_rng(5).permutation(len(triangles))[:int(0.4 * len(triangles))]
    for reversed_ in (chosen, np.setdiff1d(np.arange(len(triangles)), chosen)):
        mixed = triangles.copy()
        mixed[reversed_] = mixed[reversed_][:, ::-1]
        majority = triangles if len(reversed_) < len(triangles) / 2 else triangles[:, ::-1]
        v, t, vertex_of, triangle_of = perturbed(vertices, mixed, kind)
        piece = flatten(v, t)
        assert piece.flips == 0
        assert np.array_equal(cycles(vertex_of[piece.triangles]), cycles(majority[triangle_of]))


@pytest.mark.parametrize("kind", ROUNDING_ONLY)
def test_an_even_orientation_split_keeps_the_first_tied_seed(kind):
    # Every other triangle reversed: 300 against 300. The seed decides, the first of the
    # six triangles round the apex (equally near the centre), whatever rounding says.
    vertices, triangles = sphere_cap(n_rings=10)
    mixed = triangles.copy()
    mixed[1::2] = mixed[1::2][:, ::-1]
    v, t, vertex_of, _ = perturbed(vertices, mixed, kind)
    piece = flatten(v, t)
    assert piece.flips == 0
    assert np.array_equal(cycles(vertex_of[piece.triangles]), cycles(triangles))


@pytest.mark.parametrize("kind", PERTURBATIONS)
def test_default_seed_takes_the_first_of_equally_near_triangles(kind):
    vertices, triangles = sphere_cap(n_rings=10)  # triangles 0-5: the fan round the apex
    v, t, _, triangle_of = perturbed(vertices, triangles, kind)
    _, _, areas = validate(v, t)
    seed = default_seed(v, t, areas)
    assert triangle_of[seed] < 6
    assert seed == np.flatnonzero(triangle_of < 6)[0]


def annulus_and_tube():
    """A planar annulus (a piece with a hole) and a closed cylindrical band (a tube) of
    the same connectivity: 4 rings of 40 vertices, 240 triangles."""
    angle = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    annulus = np.array([[r * np.cos(a), r * np.sin(a), 0.0] for r in (50.0, 60.0, 70.0, 80.0)
                        for a in angle])
    tube = np.array([[60 * np.cos(a), 60 * np.sin(a), 20.0 * i] for i in range(4) for a in angle])
    triangles = []
    for i in range(3):
        for j in range(40):
            a, b = i * 40 + j, i * 40 + (j + 1) % 40
            triangles += [[a, b, b + 40], [a, b + 40, a + 40]]
    return annulus, tube, np.array(triangles)


def punctured_torus(n_u=24, n_v=12):
    u, v = np.meshgrid(2 * np.pi * np.arange(n_u) / n_u, 2 * np.pi * np.arange(n_v) / n_v,
                       indexing="ij")
    r = 100.0 + 40.0 * np.cos(v)
    vertices = np.stack([r * np.cos(u), r * np.sin(u), 40.0 * np.sin(v)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_u), np.arange(n_v), indexing="ij")
    a, b = i * n_v + j, ((i + 1) % n_u) * n_v + j
    c, d = i * n_v + (j + 1) % n_v, ((i + 1) % n_u) * n_v + (j + 1) % n_v
    triangles = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3),
                                np.stack([a, d, c], -1).reshape(-1, 3)])
    return vertices, triangles[1:]  # one triangle out: a boundary


@pytest.mark.parametrize("kind", PERTURBATIONS)
def test_tube_handle_and_twist_are_refused_by_topology_for_any_numbering(kind):
    annulus, tube, ring = annulus_and_tube()
    piece = flatten(*perturbed(annulus, ring, kind)[:2])
    assert np.abs(piece.edge_strain).max() < 1e-9 and piece.flips == 0
    assert piece.area_2d == pytest.approx(piece.area_3d, rel=1e-9)
    refused = {"cut open": (tube, ring), "handle": punctured_torus(),
               "not orientable": mobius_strip()}
    for expected, (v, t) in refused.items():
        with pytest.raises(GeometryError, match=expected) as error:
            flatten(*perturbed(v, t, kind)[:2])
        assert "\n" not in str(error.value)


def test_a_twist_is_found_whatever_the_seed_and_a_cap_with_a_hole_is_no_tube():
    # The BFS tree leaves one edge of the strip out; the twist may sit on it.
    vertices, triangles = mobius_strip()
    for seed in range(len(triangles)):
        with pytest.raises(GeometryError, match="not orientable"):
            flatten(vertices, triangles, seed_triangle=seed)
    # A cap with its apex fan cut out: two boundary loops, but the inner one is a hole.
    vertices, triangles = sphere_cap(n_rings=10)
    piece = flatten(vertices[1:], triangles[6:] - 1)
    assert piece.flips == 0 and abs(piece.area_error_pct) <= 0.01 * (1 + 1e-9)


def test_a_held_level_across_a_dome_keeps_its_length_where_the_rim_is_held():
    # A cap whose axis is horizontal (+y): the level z = 0 runs over its apex. With the
    # rim held (a piece's outline), the lines across the apex come out short; held, that
    # one keeps its length.
    vertices, triangles = sphere_cap(n_rings=14)
    vertices = vertices[:, [0, 2, 1]] * [1.0, 1.0, -1.0]
    rim = np.arange(1 + 3 * 13 * 14, len(vertices))
    rim = np.append(rim, rim[0])
    line = level_line(vertices, triangles, 0.0)
    arc = 100.0 * np.radians(120.0)
    assert line.length(vertices) == pytest.approx(arc, rel=0.01)
    free = flatten(vertices, triangles, structure_edges=[rim])
    held = flatten(vertices, triangles, structure_edges=[rim], held_lines=[line])
    assert line.length(free.uv) < 0.97 * line.length(vertices)  # 4.2 % short
    # against a rim ten times stiffer still: to a fifth of that
    short = 1 - line.length(free.uv) / line.length(vertices)
    assert abs(line.length(held.uv) / line.length(vertices) - 1) < 0.2 * short
    assert held.flips == 0 and abs(held.area_error_pct) <= 100 * 1e-3 + 1e-9
    # A line parallel to it, not held, stays short: the struts act on their line only.
    other = level_line(vertices, triangles, 40.0)
    assert other.length(held.uv) < 0.99 * other.length(vertices)
    with pytest.raises(ValueError, match="newton"):
        flatten(vertices, triangles, held_lines=[line], method="relax")


def test_objective_gradient_with_held_lines_matches_finite_differences():
    vertices, triangles = sphere_cap(n_rings=4)
    start = flatten(vertices, triangles, max_iterations=0)
    lines = LineStruts([level_line(vertices, triangles, 95.0)], vertices, 50.0, 1e-6)
    assert len(lines) == 1 and len(lines.owner) > 6  # one line of many segments
    springs = Springs(start.edges, start.rest_lengths, start.stiffness, len(vertices), lines=lines)
    _, triangle_edges = mesh_edges(start.triangles)
    objective = Objective(springs, start.triangles, triangle_edges, triangle_areas(vertices, start.triangles))
    x = start.uv * np.array([1.0, 0.97])
    energy, cache = objective.value(x)
    grad = objective.gradient(cache)
    rng = np.random.default_rng(2)
    for _ in range(5):
        direction = rng.normal(size=x.shape)
        h = 1e-6
        numeric = (objective.value(x + h * direction)[0] - objective.value(x - h * direction)[0]) / (2 * h)
        assert np.vdot(grad, direction) == pytest.approx(numeric, rel=1e-6)


def test_the_p99_strain_is_the_one_99_percent_of_the_edge_length_stays_within():
    from MTMWorkbench.core.flattening.output import FlatPieceResult

    # 99 edges of 1 mm at 1 % and one of 0.5 mm at 30 % (a dart's point): the piece's
    # strain is 1 %, its largest one edge's
    strain = np.r_[np.full(99, 0.01), 0.30]
    lengths = np.r_[np.ones(99), 0.5]
    flat = FlatPieceResult(uv=np.zeros((3, 2)), energy=0.0, energy_unit=0.0, edge_strain=strain,
                           edges=np.zeros((100, 2), np.int64), area_3d=1.0, area_2d=1.0, area_error_pct=0.0, flips=0,
                           iterations=0, seconds=0.0, method="newton", rest_lengths=lengths)
    assert flat.p99_strain_pct == pytest.approx(1.0) and flat.max_strain_pct == pytest.approx(30.0)
    # a tenth of the length at 30 %: past the last 1 %, the 99th percentile is 30
    flat.rest_lengths = np.r_[np.ones(99), 11.0]
    assert flat.p99_strain_pct == pytest.approx(30.0)


def test_the_soft_stage_caps_only_the_stiff_struts_and_keeps_the_straight_lines():
    from MTMWorkbench.core.flattening.entry import SOFT_STAGE_STIFFNESS, _softened
    from MTMWorkbench.core.flattening.straight import StraightLines

    vertices, triangles = plane_patch(n=5)
    edges, _ = mesh_edges(triangles)
    rest = edge_lengths(vertices, edges)
    k = np.ones(len(edges))
    uv = vertices[:, :2].copy()
    plain = Springs(edges, rest, k, len(vertices))
    assert _softened(plain, LaplacianSolver(plain.laplacian()), uv) is None
    k[:3] = 1e4  # a structure line's struts
    stiff = Springs(edges, rest, k, len(vertices))
    soft, precondition = _softened(stiff, LaplacianSolver(stiff.laplacian()), uv)
    assert isinstance(precondition, LaplacianSolver)
    assert np.array_equal(soft.k, np.r_[[SOFT_STAGE_STIFFNESS] * 3, k[3:]])
    assert np.array_equal(soft.rest, rest) and np.array_equal(soft.i, stiff.i) and np.array_equal(soft.j, stiff.j)
    # a straight path keeps its line in the soft stage
    path = np.arange(5)  # the first row of the grid
    lines = StraightLines([path], uv, stiff.laplacian(), np.array([[np.cos(0.1), np.sin(0.1)]]))
    _, soft_lines = _softened(stiff, lines, uv)
    assert isinstance(soft_lines, StraightLines) and np.allclose(soft_lines.direction, lines.direction)
    step = soft_lines(np.random.default_rng(0).normal(size=uv.shape))
    along = step[path] - step[path[0]]
    assert np.allclose(along[:, 0] * lines.direction[0, 1] - along[:, 1] * lines.direction[0, 0], 0.0, atol=1e-9)
