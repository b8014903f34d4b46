"""Meshing OCC faces: exact areas, quality bounds, trim curves, reversed faces, seams."""

import math

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available, prepared_body

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

if freecad_available():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    import Part
    from BOPTools.SplitAPI import slice as split_by

    from MTMWorkbench.cad.face_mesher import (OTHER_SIDE, OccEdgeBook, OccSurface, boundary_offsets,
                                              mesh_face, mesh_faces, surface_offset)
    from MTMWorkbench.core.meshing import quality
    from MTMWorkbench.defaults import MESH_MAX_AREA_ERROR
    from MTMWorkbench.errors import GeometryError

    V = FreeCAD.Vector


def plane_cutter(origin, normal):
    return Part.Plane(V(*origin), V(*normal)).toShape(-4000, 4000, -4000, 4000)


def assert_valid(face, mesh, book=None, min_angle=20.0, fraction_30=0.95, on_edge=1e-6):
    """The issue's quality bounds, a valid uv triangulation, and nodes on surface and edges."""
    triangles = mesh.triangles[:, ::-1] if mesh.stats["reversed"] else mesh.triangles
    loops = [loop[::-1] for loop in mesh.boundary_loops] if mesh.stats["reversed"] else mesh.boundary_loops
    segments = np.concatenate([np.column_stack([loop, np.roll(loop, -1)]) for loop in loops])
    assert quality.check_triangulation(mesh.uv, triangles, segments) == []
    angles = quality.min_angles(mesh.vertices, mesh.triangles)
    assert angles.min() >= min_angle
    assert np.mean(angles >= 30.0) >= fraction_30
    # triangles face the way the face does
    p = mesh.vertices[mesh.triangles]
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    centroids = mesh.uv[mesh.triangles].mean(axis=1)
    for k in np.linspace(0, len(centroids) - 1, 40).astype(int):
        n = face.normalAt(*centroids[k])
        assert np.dot(normals[k], (n.x, n.y, n.z)) > 0
    assert surface_offset(face.Surface, mesh) < 1e-9
    if book is not None:
        offsets = boundary_offsets(mesh, book)
        assert set(offsets) == set(mesh.boundary_nodes)
        assert max(offsets.values()) < on_edge


# --- the surface adapter -----------------------------------------------------------------------

def placed(surface, rotation_axis=(1.0, 2.0, 3.0), angle=37.0, move=(10.0, -20.0, 30.0)):
    surface = surface.copy()
    surface.rotate(FreeCAD.Placement(V(*move), FreeCAD.Rotation(V(*rotation_axis), angle)))
    return surface


def elementary_surfaces():
    cylinder, sphere, cone, torus = Part.Cylinder(), Part.Sphere(), Part.Cone(), Part.Toroid()
    cylinder.Radius, sphere.Radius = 80.0, 120.0
    torus.MajorRadius, torus.MinorRadius = 300.0, 90.0
    return [Part.Plane(V(1, 2, 3), V(0.2, -0.5, 1.0)), cylinder, sphere, cone, torus]


@pytest.mark.parametrize("index", range(5))
def test_elementary_surfaces_evaluate_like_occ(index):
    surface = placed(elementary_surfaces()[index])
    adapter = OccSurface(surface, (-2.0, 2.0, -1.0, 1.0))
    assert adapter.method == "frame"
    uv = np.random.default_rng(index).uniform(-2.0, 2.0, (50, 2)) * [1.0, 0.5]
    xyz, du, dv = adapter.evaluate(uv)
    for (u, v), p, a, b in zip(uv.tolist(), xyz, du, dv):
        for mine, theirs in ((p, surface.value(u, v)), (a, surface.getDN(u, v, 1, 0)),
                             (b, surface.getDN(u, v, 0, 1))):
            assert np.allclose(mine, (theirs.x, theirs.y, theirs.z), rtol=1e-10, atol=1e-9)


def test_bspline_surfaces_evaluate_like_occ(torso_face):
    periodic = torso_face.Surface
    rational = placed(Part.Sphere()).toBSpline()  # a rational B-spline surface
    rational.scale(V(0, 0, 0), 100.0)
    for surface, box in ((periodic, (-0.5, 1.5, -0.1, 1.1)), (rational, None)):
        adapter = OccSurface(surface)
        assert adapter.method == "bspline"
        u0, u1, v0, v1 = box or surface.bounds()
        rng = np.random.default_rng(4)
        # beyond the period (wrapped) and a little past the ends in v (extrapolated)
        uv = np.column_stack([rng.uniform(u0, u1, 300), rng.uniform(v0, v1, 300)])
        xyz, du, dv = adapter.evaluate(uv)
        for (u, v), p, a, b in zip(uv.tolist(), xyz, du, dv):
            for mine, theirs in ((p, surface.value(u, v)), (a, surface.getDN(u, v, 1, 0)),
                                 (b, surface.getDN(u, v, 0, 1))):
                assert np.allclose(mine, (theirs.x, theirs.y, theirs.z), rtol=1e-9, atol=1e-8)


def test_other_surfaces_are_evaluated_point_by_point():
    extrusion = Part.SurfaceOfExtrusion(Part.Circle(V(0, 0, 0), V(0, 0, 1), 50.0), V(0.2, 0, 1))
    adapter = OccSurface(extrusion, (0.0, 6.0, 0.0, 100.0))
    assert adapter.method == "pointwise"
    xyz, du, _ = adapter.evaluate([[1.0, 20.0]])
    p = extrusion.value(1.0, 20.0)
    assert np.allclose(xyz[0], (p.x, p.y, p.z))


# --- faces with exact areas ----------------------------------------------------------------------

def plate_with_hole():
    """A 300 x 200 mm plate with a 40 mm hole, tilted in space."""
    plate = Part.makePlane(300.0, 200.0)
    hole = Part.Face(Part.Wire(Part.makeCircle(40.0, V(100.0, 100.0, 0.0))))
    face = plate.cut(hole).Faces[0]
    face.rotate(V(0, 0, 0), V(1, 1, 0), 30.0)
    return face, 300.0 * 200.0 - math.pi * 40.0 ** 2


def test_planar_face_with_hole():
    face, exact = plate_with_hole()
    book = OccEdgeBook(10.0)
    mesh = mesh_face(face, h=10.0, book=book)
    assert_valid(face, mesh, book)
    assert len(mesh.boundary_loops) == 2
    assert mesh.stats["face_area"] == pytest.approx(exact, rel=1e-8)
    # the mesh is the plate minus the regular polygon inscribed in the hole
    hole = [name for name, edge in book.named_edges.items() if edge.Curve.TypeId == "Part::GeomCircle"]
    sides = len(mesh.boundary_nodes[hole[0]]) - 1
    inscribed = 0.5 * sides * 40.0 ** 2 * math.sin(2 * math.pi / sides)
    assert mesh.stats["area"] == pytest.approx(300.0 * 200.0 - inscribed, rel=1e-10)
    # the hole's chords keep 0.1 % too much; refining along curved edges meets the bound
    assert mesh.stats["area_error"] > 5e-4
    fine = mesh_face(face, h=10.0, size_function="curvature")
    assert_valid(face, fine)
    assert 0 < fine.stats["area_error"] < 5e-4


def cylinder_patch(reverse=False):
    """A 120-degree patch of a cylinder of radius 150 mm, 400 mm high."""
    solid = Part.makeCylinder(150.0, 400.0, V(0, 0, 0), V(0, 0, 1), 120.0)
    face = [f for f in solid.Faces if f.Surface.TypeId == "Part::GeomCylinder"][0]
    return (face.reversed() if reverse else face), 150.0 * math.radians(120.0) * 400.0


@pytest.mark.parametrize("reverse", [False, True])
def test_cylinder_patch_area_converges(reverse):
    face, exact = cylinder_patch(reverse)
    assert face.Orientation == ("Reversed" if reverse else "Forward")
    errors = []
    for h in (20.0, 10.0, 5.0):
        book = OccEdgeBook(h)
        mesh = mesh_face(face, h=h, book=book)
        assert_valid(face, mesh, book)
        assert mesh.stats["reversed"] == reverse
        assert mesh.stats["face_area"] == pytest.approx(exact, rel=1e-10)
        errors.append(mesh.stats["area_error"])
    errors = np.array(errors)
    assert np.all(errors < 0) and abs(errors[1]) < 5e-4  # the bound at h = 10 mm
    assert np.all((errors[:-1] / errors[1:] > 3.0) & (errors[:-1] / errors[1:] < 5.5))


def sphere_cap(construction):
    """A cap of angular radius 1 rad on a sphere of radius 150 mm, centred on +y (off the poles)."""
    radius, angle = 150.0, 1.0
    sphere = Part.Sphere()
    sphere.Radius = radius
    if construction == "slice":
        pieces = split_by(sphere.toShape(), [plane_cutter((0, radius * math.cos(angle), 0), (0, 1, 0))],
                          "Split")
        face = min(pieces.Faces, key=lambda f: f.Area)
    else:  # the surface trimmed by a wire of an edge made from a curve on the surface
        # (Part.Face(sphere, wire of the 3D circle) + validate() makes a pcurve 0.09 mm off)
        theta = np.linspace(0.0, 2.0 * np.pi, 201)[:-1, None]
        rim = np.cos(angle) * np.array([0.0, 1.0, 0.0]) + np.sin(angle) * (
            np.cos(theta) * np.array([-1.0, 0.0, 0.0]) + np.sin(theta) * np.array([0.0, 0.0, 1.0]))
        curve = Part.Geom2d.BSplineCurve2d()
        curve.interpolate([FreeCAD.Base.Vector2d(math.atan2(y, x), math.asin(z)) for x, y, z in rim.tolist()],
                          PeriodicFlag=True)
        face = Part.Face(sphere, Part.Wire([curve.toShape(sphere)]))
    return face, radius, angle, 2 * math.pi * radius ** 2 * (1 - math.cos(angle))


@pytest.mark.parametrize("construction", ["slice", "trimmed"])
def test_sphere_cap(construction):
    face, radius, angle, exact = sphere_cap(construction)
    errors = []
    for h in (20.0, 10.0, 5.0):
        book = OccEdgeBook(h)
        mesh = mesh_face(face, h=h, book=book)
        assert_valid(face, mesh, book, on_edge=2 * max(e.Tolerance for e in face.Edges))
        assert mesh.stats["face_area"] == pytest.approx(exact, rel=1e-8)
        rim = mesh.vertices[:mesh.n_boundary]
        assert np.allclose(np.linalg.norm(rim, axis=1), radius, atol=1e-9)
        assert np.allclose(rim[:, 1], radius * math.cos(angle), atol=1e-4)
        errors.append(mesh.stats["area_error"])
    errors = np.array(errors)
    assert np.all(errors < 0)
    assert np.all((errors[:-1] / errors[1:] > 3.0) & (errors[:-1] / errors[1:] < 5.5))
    # at h = 10 flat triangles lose 5 h^2 / (24 R^2) = 0.09 % and the rim's chords 0.04 %;
    # the curvature size function (largest size still 10 mm) keeps each of its two bounds
    # (inside, along the edges), so the whole loss stays within twice its bound
    assert errors[1] < -1e-3
    for bound in (2e-4, MESH_MAX_AREA_ERROR):
        fine = mesh_face(face, h=10.0, size_function="curvature", max_area_error=bound)
        assert_valid(face, fine)
        assert -2.0 * bound < fine.stats["area_error"] < 0
    assert len(mesh_face(face, h=10.0, size_function="curvature", max_area_error=2e-4).triangles) > len(fine.triangles)


def test_periodic_face_seam_sides_share_nodes():
    face = Part.makeCylinder(100.0, 200.0).Faces[0]  # the whole lateral face: a seam edge
    book = OccEdgeBook(10.0)
    mesh = mesh_face(face, h=10.0, book=book)
    assert_valid(face, mesh, book)
    seams = [name for name in mesh.boundary_nodes if name.endswith(OTHER_SIDE)]
    assert len(seams) == 1
    one_side = mesh.boundary_nodes[seams[0][:-len(OTHER_SIDE)]]
    other_side = mesh.boundary_nodes[seams[0]]
    assert np.array_equal(mesh.vertices[one_side], mesh.vertices[other_side])
    assert not np.array_equal(mesh.uv[one_side], mesh.uv[other_side])  # u = 0 and u = 2 pi
    # glued along the seam the mesh is a closed tube: every edge twice but the two rims
    glue = np.arange(len(mesh.vertices))
    glue[other_side] = one_side
    triangles = glue[mesh.triangles]
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    rims = sum(len(nodes) - 1 for name, nodes in mesh.boundary_nodes.items()
               if book.named_edges[name.split(":")[0]].Curve.TypeId == "Part::GeomCircle")
    assert np.sum(counts == 1) == rims and np.all(counts <= 2)
    assert mesh.stats["face_area"] == pytest.approx(2 * math.pi * 100.0 * 200.0, rel=1e-10)


# --- edge names -----------------------------------------------------------------------------------

def test_edge_names_are_given_stable_and_shared():
    box = Part.makeBox(100.0, 80.0, 60.0)
    top, side = box.Faces[5], box.Faces[1]
    shared = [e for e in top.Edges if any(e.isSame(g) for g in side.Edges)][0]
    names = {shared.hashCode(): "hem"}
    meshes = mesh_faces([top, side], h=10.0, names=["top", "side"], edge_names=names)
    assert "hem" in meshes["top"].boundary_nodes and "hem" in meshes["side"].boundary_nodes
    assert set(meshes["top"].boundary_nodes) & set(meshes["side"].boundary_nodes) == {"hem"}
    others = (set(meshes["top"].boundary_nodes) | set(meshes["side"].boundary_nodes)) - {"hem"}
    assert len(others) == 6 and all(name.startswith("edge") for name in others)
    assert np.array_equal(meshes["top"].vertices[meshes["top"].boundary_nodes["hem"]],
                          meshes["side"].vertices[meshes["side"].boundary_nodes["hem"]])
    alone = mesh_face(top, h=10.0)
    assert sorted(alone.boundary_nodes) == [f"edge{i}" for i in range(4)]


def test_faces_the_mesher_cannot_take_raise_geometry_errors():
    with pytest.raises(GeometryError, match="pole"):
        mesh_face(Part.makeSphere(100.0).Faces[0], h=10.0)
    sphere = Part.Sphere()
    sphere.Radius = 100.0
    rim = Part.Circle(V(0, 50.0, 0), V(0, 1, 0), math.sqrt(100.0 ** 2 - 50.0 ** 2))
    with pytest.raises(GeometryError, match="no curve on its surface"):
        mesh_face(Part.Face(sphere, Part.Wire([rim.toShape()])), h=10.0)
    # validate() projects a curve onto the surface and widens the edge's tolerance to match;
    # with the tolerance tightened again, the curve is off the edge and the nodes would be too
    face = Part.Face(sphere, Part.Wire([rim.toShape()]))
    face.validate()
    assert mesh_face(face, h=10.0).stats["min_angle"] >= 20.0
    face.fixTolerance(1e-7)
    with pytest.raises(GeometryError, match="off the edge"):
        mesh_face(face, h=10.0)


# --- the half torso of the sample scan --------------------------------------------------------------

@pytest.fixture(scope="module")
def torso_face():
    from MTMWorkbench.cad.torso_surface import half_torso_face, skin_sections
    from MTMWorkbench.core.sections import torso_sections

    stack = torso_sections(prepared_body(SAMPLE))
    return half_torso_face(skin_sections(stack.points, stack.heights))


def area_by_simpson(surface, n=1201):
    """The area of the half torso [0, 0.5] x [0, 1] by Simpson's rule on the area element."""
    from scipy.integrate import simpson

    u, v = np.linspace(0.0, 0.5, n), np.linspace(0.0, 1.0, n)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    _, du, dv = OccSurface(surface).evaluate(np.column_stack([uu.ravel(), vv.ravel()]))
    density = np.linalg.norm(np.cross(du, dv), axis=1).reshape(n, n)
    return simpson(simpson(density, x=v, axis=1), x=u)


def test_half_torso_face_meshes_within_the_bounds(torso_face):
    book = OccEdgeBook(10.0)
    mesh = mesh_face(torso_face, h=10.0, book=book, name="half-torso")
    assert_valid(torso_face, mesh, book)
    assert mesh.stats["evaluator"] == "bspline"
    exact = area_by_simpson(torso_face.Surface)
    assert mesh.stats["face_area"] == pytest.approx(exact, rel=3e-5)
    # OCC's face.Area (BRepGProp's default integration) was 0.07 % too large here
    assert abs(mesh.stats["occ_face_area"] / exact - 1) < 2e-3
    # the surface ripples (curvature radii down to ~6 mm): uniform 10 mm triangles lost 0.22 %
    assert -5e-3 < mesh.stats["area_error"] < 0
    fine = mesh_face(torso_face, h=10.0, size_function="curvature", name="half-torso")
    assert_valid(torso_face, fine)
    assert -5e-4 < fine.stats["area_error"] < 0  # the bound, against the exact area
    assert abs(fine.stats["area"] / torso_face.Area - 1) < 2e-3  # OCC's area: its own error


@pytest.mark.parametrize("origin, normal", [((0, 0, 1100), (0, 0, 1)), ((60, 0, 0), (1, 0, 0))])
def test_split_half_torso_meshes_conform_along_the_cut(torso_face, origin, normal):
    pieces = split_by(torso_face, [plane_cutter(origin, normal)], "Split").Faces
    assert len(pieces) == 2
    book = OccEdgeBook(10.0)
    meshes = mesh_faces(pieces, h=10.0, names=["a", "b"], book=book)
    for face, mesh in zip(pieces, meshes.values()):
        assert_valid(face, mesh, book, on_edge=2 * max(e.Tolerance for e in face.Edges))
    cut = set(meshes["a"].boundary_nodes) & set(meshes["b"].boundary_nodes)
    assert len(cut) == 1
    name = cut.pop()
    nodes_a = meshes["a"].vertices[meshes["a"].boundary_nodes[name]]
    nodes_b = meshes["b"].vertices[meshes["b"].boundary_nodes[name]]
    assert len(nodes_a) > 10 and np.array_equal(nodes_a, nodes_b)
    # the cut lies in the plane
    assert np.allclose((nodes_a - origin) @ (np.array(normal) / np.linalg.norm(normal)), 0.0, atol=1e-3)
    # glued, the two meshes have each edge once or twice, never more, and cover the whole face
    both = np.concatenate([meshes["a"].vertices, meshes["b"].vertices])
    _, glue = np.unique(both, axis=0, return_inverse=True)
    triangles = glue.ravel()[np.concatenate([meshes["a"].triangles,
                                             meshes["b"].triangles + len(meshes["a"].vertices)])]
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() == 2
    # the two pieces' areas add up to the exact area, to the quadrature's 1e-5 on this rippled
    # surface (as for the whole face above; one 10 mm triangle missing would be 2e-4)
    whole = sum(m.stats["face_area"] for m in meshes.values())
    assert whole == pytest.approx(area_by_simpson(torso_face.Surface), rel=3e-5)


def test_graded_sizes_equal_the_brute_force_lower_envelope():
    from scipy.spatial import cKDTree

    from MTMWorkbench.cad.face_mesher import _graded

    rng = np.random.default_rng(7)
    points = rng.uniform(0.0, 80.0, (600, 3))
    sizes = np.minimum(10.0, rng.uniform(0.2, 14.0, 600))
    distances = np.linalg.norm(points[:, None] - points[None], axis=2)
    expected = np.min(sizes[None, :] + 0.3 * distances, axis=1)
    assert np.allclose(_graded(cKDTree(points), sizes, 10.0, 0.3), expected, rtol=0, atol=1e-12)
