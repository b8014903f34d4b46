"""Advancing-front meshing of pieces: validity, quality, exact areas, seams, size functions."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from MTMWorkbench.core.meshing import EdgeBook, TrimEdge, discretise_boundary, mesh_piece
from MTMWorkbench.core.meshing import quality
from MTMWorkbench.core.meshing.sizing import curvature_size, curvatures
from MTMWorkbench.core.meshing.surfaces import (CallableSurface, Cylinder, Plane, Sphere, Torus,
                                                polygon_area)
from MTMWorkbench.errors import GeometryError


def rectangle(u0, v0, u1, v1, names=("bottom", "right", "top", "left")):
    """A counterclockwise uv rectangle as four straight named edges."""
    corners = [(u0, v0), (u1, v0), (u1, v1), (u0, v1)]
    return [TrimEdge(name, np.array([corners[i], corners[(i + 1) % 4]], dtype=float))
            for i, name in enumerate(names)]


def circle_edge(name, center, radius, clockwise=False):
    """A closed circular trim edge in uv (t in [0, 1])."""
    sign = -1.0 if clockwise else 1.0

    def curve(t):
        angle = sign * 2.0 * np.pi * np.asarray(t)
        return np.column_stack([center[0] + radius * np.cos(angle),
                                center[1] + radius * np.sin(angle)])

    return TrimEdge(name, curve)


def boundary_segments(mesh):
    return np.concatenate([np.column_stack([loop, np.roll(loop, -1)])
                           for loop in mesh.boundary_loops])


def assert_valid(mesh, surface, min_angle=20.0, fraction_30=0.95):
    """A valid planar triangulation of the piece in uv, within the issue's quality bounds."""
    assert quality.check_triangulation(mesh.uv, mesh.triangles, boundary_segments(mesh)) == []
    angles = quality.min_angles(mesh.vertices, mesh.triangles)
    assert angles.min() >= min_angle
    assert np.mean(angles >= 30.0) >= fraction_30
    # orientation: each triangle's normal agrees with du x dv at its centroid
    p = mesh.vertices[mesh.triangles]
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    _, du, dv = surface.evaluate(mesh.uv[mesh.triangles].mean(axis=1))
    assert np.all(np.einsum("ij,ij->i", normals, np.cross(du, dv)) > 0)
    # every vertex is on the surface
    assert np.allclose(surface.evaluate(mesh.uv)[0], mesh.vertices, atol=1e-9)


def edge_lengths(mesh):
    t = mesh.triangles
    pairs = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    return np.linalg.norm(mesh.vertices[pairs[:, 0]] - mesh.vertices[pairs[:, 1]], axis=1)


# --- surfaces ---------------------------------------------------------------------------

@pytest.mark.parametrize("surface", [Plane(u_axis=(1.0, 0.5, 0.0), v_axis=(0.0, 1.0, 2.0)),
                                     Cylinder(80.0), Sphere(120.0), Torus(400.0, 150.0)])
def test_derivatives_match_finite_differences(surface):
    uv = np.random.default_rng(0).uniform(-1, 1, (20, 2))
    xyz, du, dv = surface.evaluate(uv)
    step = 1e-6
    assert np.allclose((surface.evaluate(uv + [step, 0])[0] - surface.evaluate(uv - [step, 0])[0])
                       / (2 * step), du, atol=1e-5)
    assert np.allclose((surface.evaluate(uv + [0, step])[0] - surface.evaluate(uv - [0, step])[0])
                       / (2 * step), dv, atol=1e-5)


def test_exact_areas_over_uv_rectangles():
    square = np.array([[-0.5, -0.4], [0.7, -0.4], [0.7, 0.9], [-0.5, 0.9]])
    du, sin_span = 1.2, np.sin(0.9) - np.sin(-0.4)
    assert Sphere(100.0).area_inside(square) == pytest.approx(1e4 * du * sin_span, rel=1e-12)
    assert Torus(400.0, 150.0).area_inside(square) == pytest.approx(
        150.0 * du * (400.0 * 1.3 + 150.0 * sin_span), rel=1e-12)
    assert Cylinder(50.0).area_inside(square) == pytest.approx(50.0 * du * 1.3, rel=1e-12)
    skew = Plane(u_axis=(2.0, 0.0, 0.0), v_axis=(1.0, 3.0, 0.0))
    assert skew.area_inside(square) == pytest.approx(6.0 * du * 1.3, rel=1e-12)
    # Green's theorem on a curved polygon converges to the cap's area
    sphere = Sphere(150.0)
    rim = sphere.cap_boundary((1.0, 0.0, 0.0), 0.8)(np.linspace(0, 1, 4001)[:-1])
    assert polygon_area(rim) > 0
    assert sphere.area_inside(rim) == pytest.approx(sphere.cap_area(0.8), rel=1e-6)


# --- boundary -----------------------------------------------------------------------------

def test_boundary_spacing_follows_h_in_3d():
    cylinder = Cylinder(150.0)
    boundary = discretise_boundary(cylinder, [rectangle(-1.0, 0.0, 1.0, 400.0)], h=10.0)
    bottom = boundary.xyz[boundary.edge_nodes["bottom"]]
    steps = np.linalg.norm(np.diff(bottom, axis=0), axis=1)
    arc = 300.0  # 2 rad at 150 mm
    assert len(steps) == 30
    chord = 2 * 150.0 * np.sin(arc / 150.0 / 30 / 2)
    assert np.allclose(steps, chord, rtol=1e-6)
    left = boundary.xyz[boundary.edge_nodes["left"]]
    assert np.allclose(np.linalg.norm(np.diff(left, axis=0), axis=1), 10.0, rtol=1e-9)
    # corners are shared: four edges, each node once
    assert len(boundary.uv) == 2 * 30 + 2 * 40
    assert boundary.edge_nodes["bottom"][-1] == boundary.edge_nodes["right"][0]
    assert boundary.edge_nodes["left"][-1] == boundary.edge_nodes["bottom"][0]


def test_boundary_nodes_are_on_their_trim_curves_and_kept_by_the_mesh():
    loops = [[circle_edge("outer", (0.0, 0.0), 150.0)],
             [circle_edge("hole-1", (-60.0, 0.0), 30.0, clockwise=True)],
             [circle_edge("hole-2", (70.0, 20.0), 40.0, clockwise=True)]]
    boundary = discretise_boundary(Plane(), loops, h=10.0)
    mesh = mesh_piece(Plane(), loops, h=10.0)
    assert mesh.n_boundary == len(boundary.uv)
    assert np.array_equal(mesh.uv[:mesh.n_boundary], boundary.uv)
    assert np.array_equal(mesh.vertices[:mesh.n_boundary], boundary.xyz)
    for name, center, radius in (("outer", (0, 0), 150), ("hole-1", (-60, 0), 30),
                                 ("hole-2", (70, 20), 40)):
        nodes = mesh.boundary_nodes[name]
        assert nodes[0] == nodes[-1]  # a closed edge ends where it starts
        distance = np.linalg.norm(mesh.uv[nodes] - center, axis=1)
        assert np.allclose(distance, radius, atol=1e-9)
    # interior nodes are strictly inside the outer circle and outside the holes
    inner = mesh.uv[mesh.n_boundary:]
    assert np.all(np.linalg.norm(inner, axis=1) < 150.0 - 1.0)
    assert np.all(np.linalg.norm(inner - (-60.0, 0.0), axis=1) > 31.0)


def test_disc_with_holes_area_is_its_polygons_area():
    loops = [[circle_edge("outer", (0.0, 0.0), 150.0)],
             [circle_edge("hole-1", (-60.0, 0.0), 30.0, clockwise=True)],
             [circle_edge("hole-2", (70.0, 20.0), 40.0, clockwise=True)]]
    mesh = mesh_piece(Plane(), loops, h=10.0)
    assert_valid(mesh, Plane())
    # an inscribed regular N-gon of radius r has area N r^2 sin(2 pi / N) / 2
    expected = 0.0
    for name, radius, sign in (("outer", 150.0, 1), ("hole-1", 30.0, -1), ("hole-2", 40.0, -1)):
        sides = len(mesh.boundary_nodes[name]) - 1
        expected += sign * 0.5 * sides * radius ** 2 * np.sin(2 * np.pi / sides)
    assert mesh.stats["area"] == pytest.approx(expected, rel=1e-10)
    # inscribed polygons lose area on the outer circle and give some back at the holes
    exact = np.pi * (150.0 ** 2 - 30.0 ** 2 - 40.0 ** 2)
    assert abs(exact - expected) / exact < 3e-3


def test_plane_rectangle_exact_area_and_target_size():
    mesh = mesh_piece(Plane(), [rectangle(0.0, 0.0, 300.0, 400.0)], h=10.0)
    assert_valid(mesh, Plane())
    assert mesh.stats["area"] == pytest.approx(120000.0, rel=1e-12)
    lengths = edge_lengths(mesh)
    assert abs(np.median(lengths) - 10.0) < 0.5
    equilateral = np.sqrt(3) / 4 * 10.0 ** 2
    assert 0.85 < 120000.0 / equilateral / len(mesh.triangles) < 1.15


# --- curved surfaces: area convergence ------------------------------------------------------

def test_cylinder_patch_area_converges_and_meets_the_bound_at_10mm():
    cylinder = Cylinder(150.0)
    loops = [rectangle(-1.0, 0.0, 1.0, 400.0)]  # 300 x 400 mm, like a torso panel
    exact = 150.0 * 2.0 * 400.0
    errors = []
    for h in (20.0, 10.0, 5.0):
        mesh = mesh_piece(cylinder, loops, h=h)
        assert_valid(mesh, cylinder)
        errors.append((mesh.stats["area"] - exact) / exact)
    errors = np.array(errors)
    assert np.all(errors < 0)  # flat triangles inscribed in a convex surface
    assert abs(errors[1]) < 5e-4  # the 0.05 % at h = 10 mm
    assert np.all((errors[:-1] / errors[1:] > 3.0) & (errors[:-1] / errors[1:] < 5.5))


def mean_squared_edges(mesh):
    """Mean squared edge length of each triangle, mm^2, shape (m,)."""
    p = mesh.vertices[mesh.triangles]
    return sum(np.einsum("ij,ij->i", d, d) for d in
               (p[:, 1] - p[:, 0], p[:, 2] - p[:, 1], p[:, 0] - p[:, 2])) / 3.0


def predicted_cap_deficit(mesh, sphere, angle):
    """Chordal theory: the rim's segments, L h^2 kappa_g / 12, and 5 a^2 / (24 R^2) per triangle."""
    rim = mesh.vertices[mesh.boundary_loops[0]]
    chords = np.linalg.norm(rim - np.roll(rim, -1, axis=0), axis=1)
    geodesic_curvature = 1.0 / (sphere.radius * np.tan(angle))
    boundary = np.sum(chords ** 3) * geodesic_curvature / 12.0
    areas = quality.triangle_areas(mesh.vertices, mesh.triangles)
    interior = np.sum(areas * 5.0 * mean_squared_edges(mesh) / (24.0 * sphere.radius ** 2))
    return boundary + interior


def test_sphere_cap_area_converges_as_chordal_theory_predicts():
    sphere = Sphere(150.0)
    angle = 1.0
    loops = [[TrimEdge("rim", sphere.cap_boundary((1.0, 0.0, 0.0), angle))]]
    exact = sphere.cap_area(angle)
    errors = []
    for h in (20.0, 10.0, 5.0):
        mesh = mesh_piece(sphere, loops, h=h)
        assert_valid(mesh, sphere)
        rim = mesh.vertices[mesh.boundary_nodes["rim"]] / sphere.radius
        assert np.allclose(rim[:, 0], np.cos(angle), atol=1e-12)  # on the trim curve
        deficit = exact - mesh.stats["area"]
        assert deficit == pytest.approx(predicted_cap_deficit(mesh, sphere, angle), rel=0.05)
        errors.append(-deficit / exact)
    errors = np.array(errors)
    assert np.all((errors[:-1] / errors[1:] > 3.0) & (errors[:-1] / errors[1:] < 5.5))
    # the mesh covers the uv polygon exactly: the quadrature of the curved patches agrees
    assert quality.surface_area(sphere, mesh.uv, mesh.triangles) == pytest.approx(
        sphere.area_inside(mesh.uv[mesh.boundary_loops[0]]), rel=1e-9)


def test_cylinder_deficit_is_a_squared_over_32_r_squared():
    # the rectangle's sides are geodesics (rulings and circles): no boundary term
    cylinder = Cylinder(100.0)
    mesh = mesh_piece(cylinder, [rectangle(-1.0, 0.0, 1.0, 200.0)], h=8.0)
    areas = quality.triangle_areas(mesh.vertices, mesh.triangles)
    predicted = np.sum(areas * mean_squared_edges(mesh)) / (32.0 * 100.0 ** 2)
    assert 40000.0 - mesh.stats["area"] == pytest.approx(predicted, rel=0.05)


def test_curvatures_of_analytic_surfaces():
    u, v = np.linspace(-0.5, 0.5, 41), np.linspace(-0.8, 0.8, 61)
    _, mean, gaussian = curvatures(Sphere(100.0), u, v)
    assert np.allclose(mean, -0.01, rtol=1e-3) and np.allclose(gaussian, 1e-4, rtol=1e-3)
    _, mean, gaussian = curvatures(Cylinder(150.0), u, v)
    assert np.allclose(mean, -1 / 300.0, rtol=1e-3) and np.allclose(gaussian, 0.0, atol=1e-12)
    big, r = 400.0, 150.0
    _, mean, gaussian = curvatures(Torus(big, r), u, v)
    cos_v = np.cos(v)[None, :]
    assert np.allclose(gaussian, cos_v / (r * (big + r * cos_v)), rtol=2e-3)
    assert np.allclose(mean, -(big + 2 * r * cos_v) / (2 * r * (big + r * cos_v)), rtol=2e-3)
    _, mean, gaussian = curvatures(Plane(), u, v)
    assert np.allclose(mean, 0.0) and np.allclose(gaussian, 0.0)


def test_curvature_size_meets_the_area_bound_where_uniform_h_does_not():
    sphere = Sphere(100.0)
    angle = 1.2
    loops = [[TrimEdge("rim", sphere.cap_boundary((1.0, 0.0, 0.0), angle))]]
    exact = sphere.cap_area(angle)
    uniform = mesh_piece(sphere, loops, h=10.0)
    assert (exact - uniform.stats["area"]) / exact > 2e-3  # 5 h^2 / (24 R^2) = 0.21 %
    boundary = discretise_boundary(sphere, loops, h=10.0)
    size = curvature_size(sphere, boundary.uv.min(axis=0), boundary.uv.max(axis=0), h=10.0,
                          max_area_error=3.5e-4)
    expected = np.sqrt(3.5e-4 * 24 / 5) * 100.0  # 4.1 mm
    assert np.allclose(size(boundary.xyz), expected, rtol=2e-3)
    assert np.allclose(size(np.array([[0.0, 0.0, 0.0]])), expected, rtol=2e-3)  # nearest sample
    fine = mesh_piece(sphere, loops, h=size)
    assert_valid(fine, sphere)
    assert 0 < (exact - fine.stats["area"]) / exact < 5e-4
    # a flat piece gets the largest size everywhere
    flat = curvature_size(Plane(), (0.0, 0.0), (100.0, 100.0), h=10.0)
    assert np.all(flat(np.random.default_rng(3).uniform(0, 100, (20, 3))) == 10.0)


def test_torus_patch_with_hole_is_valid():
    torus = Torus(400.0, 150.0)
    loops = [rectangle(-0.4, -1.0, 0.4, 1.0),
             [circle_edge("hole", (0.0, 0.0), 0.25, clockwise=True)]]
    mesh = mesh_piece(torus, loops, h=10.0)
    assert_valid(mesh, torus)
    polygons = torus.area_inside(mesh.uv[mesh.boundary_loops[0]]) + torus.area_inside(
        mesh.uv[mesh.boundary_loops[1]])
    assert quality.surface_area(torus, mesh.uv, mesh.triangles) == pytest.approx(polygons, rel=1e-9)
    assert -1e-3 < mesh.stats["area"] / polygons - 1 < 0


def test_callable_surface_meshes_like_the_analytic_one():
    radius = 150.0

    def point(u, v):
        return np.column_stack([radius * np.cos(u), radius * np.sin(u), v])

    surface = CallableSurface(point)
    reference = Cylinder(radius)
    uv = np.random.default_rng(1).uniform(-1, 1, (10, 2))
    for got, want in zip(surface.evaluate(uv), reference.evaluate(uv)):
        assert np.allclose(got, want, atol=1e-6)
    mesh = mesh_piece(surface, [rectangle(-1.0, 0.0, 1.0, 400.0)], h=10.0)
    assert_valid(mesh, reference)
    assert abs(mesh.stats["area"] / 120000.0 - 1) < 5e-4


# --- seams and size functions ------------------------------------------------------------------

def test_seam_shared_by_two_pieces_conforms():
    cylinder = Cylinder(150.0)
    seam = TrimEdge("side-seam", np.array([[0.0, 0.0], [0.0, 400.0]]))
    front = rectangle(-1.0, 0.0, 0.0, 400.0, ("f-bottom", "side-seam", "f-top", "f-left"))
    front[1] = seam
    back = rectangle(0.0, 0.0, 1.0, 400.0, ("b-bottom", "b-right", "b-top", "side-seam"))
    back[3] = TrimEdge("side-seam", seam.curve, reversed=True)
    # the back is meshed finer inside; the book still gives it the front's seam nodes
    book = EdgeBook(h=10.0)
    mesh_front = mesh_piece(cylinder, [front], book=book)
    mesh_back = mesh_piece(cylinder, [back], h=6.0, book=book)
    for mesh in (mesh_front, mesh_back):
        assert_valid(mesh, cylinder)
    seam_front = mesh_front.vertices[mesh_front.boundary_nodes["side-seam"]]
    seam_back = mesh_back.vertices[mesh_back.boundary_nodes["side-seam"]]
    assert len(seam_front) == 41
    assert np.array_equal(seam_front, seam_back)

    # glued along the seam, the two meshes are one valid triangulation of the whole rectangle
    n_front = len(mesh_front.uv)
    index = n_front + np.arange(len(mesh_back.uv))
    index[mesh_back.boundary_nodes["side-seam"]] = mesh_front.boundary_nodes["side-seam"]
    uv = np.concatenate([mesh_front.uv, mesh_back.uv])
    triangles = np.concatenate([mesh_front.triangles, index[mesh_back.triangles]])
    outline = np.concatenate([mesh_front.boundary_nodes[name][:-1] for name in ("f-bottom",)]
                             + [index[mesh_back.boundary_nodes[name][:-1]]
                                for name in ("b-bottom", "b-right", "b-top")]
                             + [mesh_front.boundary_nodes[name][:-1] for name in ("f-top", "f-left")])
    segments = np.column_stack([outline, np.roll(outline, -1)])
    assert quality.check_triangulation(uv, triangles, segments) == []

    # without the book the back's seam follows its own finer h: the meshes would not conform
    alone = mesh_piece(cylinder, [back], h=6.0)
    assert len(alone.boundary_nodes["side-seam"]) != len(seam_front)


def test_seam_between_two_parametrisations_of_one_plane():
    # piece A on z = 0 with (u, v) = (x, y); piece B on the same plane with v along -x, u along y
    plane_a = Plane()
    plane_b = Plane(origin=(0.0, 0.0, 0.0), u_axis=(0.0, 1.0, 0.0), v_axis=(-1.0, 0.0, 0.0))

    def seam_on_a(t):  # x = 0, y from 0 to 200
        return np.column_stack([np.zeros_like(t), 200.0 * np.asarray(t)])

    def seam_on_b(t):  # the same 3D points in B's parameters
        return np.column_stack([200.0 * np.asarray(t), np.zeros_like(t)])

    corners_a = [(-100.0, 0.0), (0.0, 0.0), (0.0, 200.0), (-100.0, 200.0)]
    piece_a = [TrimEdge("a1", np.array([corners_a[0], corners_a[1]])), TrimEdge("seam", seam_on_a),
               TrimEdge("a2", np.array([corners_a[2], corners_a[3]])),
               TrimEdge("a3", np.array([corners_a[3], corners_a[0]]))]
    # B is x in [0, 100]: (u, v) = (y, -x) in [0, 200] x [-100, 0]; counterclockwise there,
    # the loop runs the seam (v = 0) from u = 200 back to u = 0
    piece_b = [TrimEdge("b1", np.array([(0.0, -100.0), (200.0, -100.0)])),
               TrimEdge("b2", np.array([(200.0, -100.0), (200.0, 0.0)])),
               TrimEdge("seam", seam_on_b, reversed=True),
               TrimEdge("b3", np.array([(0.0, 0.0), (0.0, -100.0)]))]
    book = EdgeBook(h=7.0)
    mesh_a = mesh_piece(plane_a, [piece_a], book=book, h=7.0)
    mesh_b = mesh_piece(plane_b, [piece_b], book=book, h=7.0)
    assert_valid(mesh_a, plane_a)
    assert_valid(mesh_b, plane_b)
    nodes_a = mesh_a.vertices[mesh_a.boundary_nodes["seam"]]
    nodes_b = mesh_b.vertices[mesh_b.boundary_nodes["seam"]]
    assert np.array_equal(nodes_a, nodes_b)
    assert np.allclose(plane_b.evaluate(mesh_b.uv[mesh_b.boundary_nodes["seam"]])[0], nodes_a,
                       atol=1e-12)

    # a curve that is not the same 3D edge is refused
    def shifted(t):
        return seam_on_b(t) + [0.0, 0.5]

    wrong = [piece_b[0], piece_b[1], TrimEdge("seam", shifted, reversed=True), piece_b[3]]
    with pytest.raises(GeometryError, match="seam"):
        mesh_piece(plane_b, [wrong], book=book)


def test_size_function_refines_where_asked():
    def size(xyz):
        return np.where(xyz[:, 0] < 100.0, 4.0, 12.0)

    mesh = mesh_piece(Plane(), [rectangle(0.0, 0.0, 200.0, 120.0)], h=size)
    assert_valid(mesh, Plane())
    t = mesh.triangles
    x = mesh.vertices[t].mean(axis=1)[:, 0]
    p = mesh.vertices[t]
    mean_edge = sum(np.linalg.norm(p[:, i] - p[:, (i + 1) % 3], axis=1) for i in range(3)) / 3
    assert np.median(mean_edge[x < 80.0]) == pytest.approx(4.0, rel=0.15)
    assert np.median(mean_edge[x > 130.0]) == pytest.approx(12.0, rel=0.15)
    bottom = mesh.vertices[mesh.boundary_nodes["bottom"]]
    steps = np.diff(bottom[:, 0])
    assert np.all(steps[bottom[1:, 0] < 90.0] < 4.5) and np.all(steps[bottom[:-1, 0] > 110.0] > 10.0)


@pytest.mark.parametrize("seam_h, inside_h", [(20.0, 5.0), (3.0, 12.0)])
def test_boundary_coarser_or_finer_than_inside_blends_in(seam_h, inside_h):
    book = EdgeBook(h=seam_h)
    mesh = mesh_piece(Plane(), [rectangle(0.0, 0.0, 300.0, 200.0)], h=inside_h, book=book)
    assert_valid(mesh, Plane())
    steps = np.diff(mesh.vertices[mesh.boundary_nodes["bottom"]][:, 0])
    assert np.allclose(steps, 300.0 / round(300.0 / seam_h))  # the seam keeps its nodes
    centre = np.linalg.norm(mesh.vertices[mesh.triangles].mean(axis=1)[:, :2] - (150.0, 100.0),
                            axis=1) < 30.0
    lengths = np.linalg.norm(np.diff(mesh.vertices[mesh.triangles[centre]], axis=1), axis=-1)
    assert np.median(lengths) == pytest.approx(inside_h, rel=0.2)


# --- quality tools -----------------------------------------------------------------------------

def test_checker_finds_broken_meshes():
    mesh = mesh_piece(Plane(), [rectangle(0.0, 0.0, 60.0, 40.0)], h=10.0)
    segments = boundary_segments(mesh)
    assert quality.check_triangulation(mesh.uv, mesh.triangles, segments) == []
    missing = mesh.triangles[1:]
    assert any("open edges" in p for p in quality.check_triangulation(mesh.uv, missing, segments))
    flipped = mesh.triangles.copy()
    flipped[0] = flipped[0, ::-1]
    assert any("inverted" in p for p in quality.check_triangulation(mesh.uv, flipped, segments))
    doubled = np.concatenate([mesh.triangles, mesh.triangles[:1]])
    assert any("two triangles" in p for p in quality.check_triangulation(mesh.uv, doubled, segments))


def test_improvement_keeps_boundary_and_never_lowers_the_worst_angle():
    sphere = Sphere(150.0)
    loops = [[TrimEdge("rim", sphere.cap_boundary((1.0, 0.0, 0.0), 1.2))]]
    raw = mesh_piece(sphere, loops, h=10.0, improve=False)
    uv, triangles = quality.improve(sphere, raw.uv, raw.triangles, raw.n_boundary)
    assert np.array_equal(uv[:raw.n_boundary], raw.uv[:raw.n_boundary])
    assert quality.check_triangulation(uv, triangles, boundary_segments(raw)) == []
    before = quality.min_angles(raw.vertices, raw.triangles)
    after = quality.min_angles(sphere.evaluate(uv)[0], triangles)
    assert after.min() >= min(before.min(), 35.0) - 1e-9
    assert np.mean(after >= 30.0) >= np.mean(before >= 30.0)


def test_min_angles_agrees_with_all_angles():
    rng = np.random.default_rng(2)
    vertices = rng.normal(size=(50, 3))
    triangles = rng.integers(0, 50, (200, 3))
    triangles = triangles[(triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2])
                          & (triangles[:, 0] != triangles[:, 2])]
    angles = quality.triangle_angles(vertices, triangles)
    assert np.allclose(angles.sum(axis=1), 180.0)
    assert np.allclose(quality.min_angles(vertices, triangles), angles.min(axis=1), atol=1e-6)


# --- errors a user can cause ---------------------------------------------------------------------

def test_bad_trim_loops_raise_geometry_errors():
    plane = Plane()
    with pytest.raises(GeometryError, match="not closed"):
        mesh_piece(plane, [rectangle(0.0, 0.0, 100.0, 100.0)[:3]])
    with pytest.raises(GeometryError, match="counterclockwise"):
        mesh_piece(plane, [[circle_edge("o", (0.0, 0.0), 50.0, clockwise=True)]])
    with pytest.raises(GeometryError, match="clockwise"):
        mesh_piece(plane, [[circle_edge("o", (0.0, 0.0), 50.0)], [circle_edge("h", (0, 0), 10.0)]])
    with pytest.raises(GeometryError, match="cross"):
        mesh_piece(plane, [[circle_edge("o", (0.0, 0.0), 100.0)],
                           [circle_edge("h", (90.0, 0.0), 30.0, clockwise=True)]])
    with pytest.raises(GeometryError, match="twice"):
        edges = rectangle(0.0, 0.0, 100.0, 100.0, ("a", "b", "c", "a"))
        mesh_piece(plane, [edges])
    with pytest.raises(GeometryError, match="positive"):
        mesh_piece(plane, [rectangle(0.0, 0.0, 100.0, 100.0)], h=0.0)


# --- random domains -------------------------------------------------------------------------------

@settings(max_examples=15, deadline=None)
@given(coefficients=st.lists(st.floats(-0.25, 0.25), min_size=2, max_size=5),
       phase=st.floats(0.0, 6.28), h=st.floats(4.0, 14.0), n_edges=st.integers(1, 4))
def test_random_smooth_domains_mesh_validly(coefficients, phase, h, n_edges):
    angle = np.linspace(0.0, 2.0 * np.pi, 241)
    radius = 1.0 + sum(c / (k + 1) * np.cos((k + 1) * angle + phase * k)
                       for k, c in enumerate(coefficients))
    outline = 150.0 * np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    outline[-1] = outline[0]
    cuts = np.linspace(0, 240, n_edges + 1).astype(int)
    edges = [TrimEdge(f"edge-{i}", outline[cuts[i]:cuts[i + 1] + 1]) for i in range(n_edges)]
    mesh = mesh_piece(Plane(), [edges], h=h)
    assert_valid(mesh, Plane())
    assert mesh.stats["area"] == pytest.approx(polygon_area(mesh.uv[mesh.boundary_loops[0]]),
                                               rel=1e-10)
