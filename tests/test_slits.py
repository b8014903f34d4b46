"""Dart slits in a piece's boundary (core/meshing/slits.py), flattened: exact on a cone.

A cone minus a ray from its apex is isometric to a plane sector: the slit must open by
exactly the cone's angle deficit, 360 (1 - 1 / sqrt(1 + k^2)) degrees for z = -k r, with
both legs as long as the slit is on the body. On a plane it must not open at all.
"""

import numpy as np
import pytest

from MTMWorkbench.core.flattening import flatten
from MTMWorkbench.core.meshing.advancing_front import mesh_boundary
from MTMWorkbench.core.meshing.boundary import TrimEdge, discretise_boundary
from MTMWorkbench.core.meshing.slits import mouth_node, project_uv, slit_boundary, slit_path
from MTMWorkbench.core.meshing.surfaces import CallableSurface
from MTMWorkbench.errors import GeometryError

R = 100.0


def cone(k, eps=1e-3):
    """z = -k sqrt(x^2 + y^2) over (x, y), its tip rounded by ``eps`` mm."""
    def point(u, v):
        return np.c_[u, v, -k * np.sqrt(u * u + v * v + eps * eps)]

    def derivatives(u, v):
        r = np.sqrt(u * u + v * v + eps * eps)
        one, zero = np.ones_like(u), np.zeros_like(u)
        return np.c_[one, zero, -k * u / r], np.c_[zero, one, -k * v / r]

    return CallableSurface(point, derivatives)


def square_boundary(surface, h=5.0):
    corners = [(-R, -R), (R, -R), (R, R), (-R, R)]
    edges = [TrimEdge(name, np.array([corners[i], corners[(i + 1) % 4]]))
             for i, name in enumerate(["bottom", "right", "top", "left"])]
    return discretise_boundary(surface, [edges], h=h)


def flattened_dart(k, mouth=(R, 0.0)):
    surface = cone(k)
    boundary = square_boundary(surface)
    at = mouth_node(boundary, "right", surface.evaluate(np.array([mouth]))[0][0])
    slit = slit_boundary(boundary, surface, "right", at, project_uv(surface, [0.0, 0.0, 0.0], [1.0, 1.0]), 5.0,
                         "dart")
    mesh = mesh_boundary(surface, slit, h=5.0)
    legs = [np.asarray(slit.edge_nodes["dart:a"]), np.asarray(slit.edge_nodes["dart:b"])]
    flat = flatten(mesh.vertices, mesh.triangles, structure_edges=legs, structure_stiffness=1e4)
    return slit, mesh, flat, legs


def opening_deg(uv, legs):
    apex, mouth, twin = legs[0][-1], legs[0][0], legs[1][-1]
    a, b = uv[mouth] - uv[apex], uv[twin] - uv[apex]
    return float(np.degrees(np.arccos(a @ b / (np.linalg.norm(a) * np.linalg.norm(b))))), a, b


@pytest.mark.parametrize("k", [0.3, 0.5, 0.8])
def test_a_dart_on_a_cone_opens_by_exactly_its_angle_deficit(k):
    slit, mesh, flat, legs = flattened_dart(k)
    opening, a, b = opening_deg(flat.uv, legs)
    # within 0.3 % (0.1 degree at k = 0.8): the mesh is 5 mm round a tip the surface rounds by 1 um
    assert opening == pytest.approx(360.0 * (1.0 - 1.0 / np.sqrt(1.0 + k * k)), rel=3e-3)
    on_body = np.linalg.norm(mesh.vertices[legs[0][0]] - mesh.vertices[legs[0][-1]])
    assert np.linalg.norm(a) == pytest.approx(on_body, abs=0.01) and np.linalg.norm(b) == pytest.approx(
        on_body, abs=0.01)
    assert flat.flips == 0 and flat.rms_strain_pct < 0.1 and abs(flat.area_error_pct) <= 0.0101
    # the two sides are one cut on the body: the same points, a micrometre apart
    side_a, side_b = mesh.vertices[legs[0]], mesh.vertices[legs[1][::-1]]
    assert np.abs(side_a - side_b).max() < 1e-3
    assert mesh.stats["n_inverted"] == 0 and mesh.stats["min_angle"] > 20.0


def test_a_dart_on_a_plane_stays_shut():
    _, _, flat, legs = flattened_dart(0.0)
    assert opening_deg(flat.uv, legs)[0] < 0.05


def test_the_edge_is_split_at_the_mouth_and_its_twin():
    slit, _, _, legs = flattened_dart(0.5)
    first, second = slit.edge_nodes["right:1"], slit.edge_nodes["right:2"]
    assert "right" not in slit.edge_nodes
    assert first[-1] == legs[0][0] and second[0] == legs[1][-1]  # the loop runs the edge forward here
    assert slit.uv[first[0]] == pytest.approx([R, -R]) and slit.uv[second[-1]] == pytest.approx([R, R])
    outer = list(slit.loops[0])
    assert len(outer) == len(set(outer)) == len(slit.uv)


def test_slit_nodes_are_evenly_spaced_on_the_body_where_the_parameters_stretch():
    # A plane whose x = u + u^3 / R^2 runs four times faster at u = R than at u = 0 (as a
    # torso surface does across a shoulder's level top): equal steps in u were 2-8 mm here.
    def point(u, v):
        return np.c_[u + u ** 3 / R ** 2, v, np.zeros_like(u)]

    def derivatives(u, v):
        one, zero = np.ones_like(u), np.zeros_like(u)
        return np.c_[1.0 + 3.0 * u * u / R ** 2, zero, zero], np.c_[zero, one, zero]

    surface = CallableSurface(point, derivatives)
    path = slit_path(surface, [R, 10.0], [0.0, 10.0], 5.0)
    steps = np.linalg.norm(np.diff(surface.evaluate(path)[0], axis=0), axis=1)
    assert steps.sum() == pytest.approx(2.0 * R, rel=1e-6)  # the slit is the straight line y = 10
    assert len(steps) == 40 and steps.min() > 0.97 * 5.0 and steps.max() < 1.03 * 5.0


def test_a_mouth_must_be_an_inner_node_of_its_edge():
    surface = cone(0.5)
    boundary = square_boundary(surface)
    corner = int(boundary.edge_nodes["right"][0])
    with pytest.raises(GeometryError, match="inner node"):
        slit_boundary(boundary, surface, "right", corner, [0.0, 0.0], 5.0, "dart")
    with pytest.raises(GeometryError, match="missing"):
        mouth_node(boundary, "nowhere", [0.0, 0.0, 0.0])


def test_a_dart_whose_slit_its_piece_cannot_be_meshed_with_is_left_out(monkeypatch):
    """The policy, with a mesher that gets stuck on one slit: that dart alone is named."""
    from types import SimpleNamespace

    import MTMWorkbench.cad.flat_scheme as flat_scheme
    from MTMWorkbench.errors import GeometryError

    def mesher(faces, slits=None, **options):
        if any(s.name == "shoulder" for cut in (slits or {}).values() for s in cut):
            raise GeometryError("mesh", "the advancing front got stuck with 31 front edges left")
        return {}

    monkeypatch.setattr(flat_scheme, "mesh_faces", mesher)
    monkeypatch.setattr(flat_scheme, "stretch_names", lambda pieces: {})
    dart = SimpleNamespace(piece="back", edge=("SNP", "SP"), edge_name="SNP-SP", apex="SBP", mouth=0.5, short_mm=40.0)
    darts = [SimpleNamespace(**{**vars(dart), "name": "shoulder"}),
             SimpleNamespace(**{**vars(dart), "name": "waist", "edge": ("BWP", "SWP"), "edge_name": "BWP-SWP"})]
    landmarks = {k: (0.0, 0.0, 0.0) for k in ("SNP", "SP", "SBP", "BWP", "SWP")}
    uncut = flat_scheme.uncuttable_darts({"back": {"face": None}}, darts, landmarks, h=10.0)
    assert list(uncut) == ["shoulder"] and "could not be meshed with its slit" in uncut["shoulder"]


def test_a_turn_onto_the_grain_that_cannot_be_flattened_leaves_the_pieces_as_they_lie(monkeypatch):
    """The policy, with a flattening that fails once the side seams turn: the run goes on
    with the pieces as they lie, and each says why its side seam is off the grain."""
    from types import SimpleNamespace

    import MTMWorkbench.cad.flat_scheme as flat_scheme
    from MTMWorkbench.core.schemes import load_scheme
    from MTMWorkbench.errors import GeometryError

    scheme = load_scheme("A")
    lying = SimpleNamespace(off_grain="", dropped={}, darts={})

    def flatten_opening(*args, on_grain):
        if on_grain:
            raise GeometryError("flatten", "could not unfold 3 triangles of the initial flattening")
        return lying

    monkeypatch.setattr(flat_scheme, "_flatten_opening", flatten_opening)
    front = {"spec": scheme.piece("front"), "name": "front"}
    darts = [d for d in scheme.darts if d.piece == "front"]
    result = flat_scheme.flatten_piece(SimpleNamespace(vertices=np.zeros((3, 3))), front, darts, {})
    assert result is lying
    assert "could not be flattened (could not unfold 3 triangles" in result.off_grain


def test_a_turn_that_crosses_the_outline_is_given_up_not_flattened_without_its_darts(monkeypatch):
    """Where the turned outline crosses itself the turn is given up at once: sewing the
    darts shut would leave nothing to take up the turn. As the piece lies, the darts are
    sewn shut and the piece flattened again."""
    from types import SimpleNamespace

    import MTMWorkbench.cad.flat_scheme as flat_scheme
    from MTMWorkbench.core.schemes import load_scheme
    from MTMWorkbench.errors import GeometryError

    scheme = load_scheme("A")
    darts = [d for d in scheme.darts if d.piece == "front"]
    rounds = []

    def flatten_once(mesh, piece, cut, open_darts, *args):
        rounds.append([d.name for d in open_darts])
        return SimpleNamespace(darts={d.name: (30.0, 50.0) for d in open_darts}, dropped={})

    monkeypatch.setattr(flat_scheme, "_flatten_once", flatten_once)
    monkeypatch.setattr(flat_scheme, "_simple_outline", lambda result: False)
    front = {"spec": scheme.piece("front"), "name": "front"}
    args = (None, front, darts, {}, None, (), frozenset(), 1.0, {})
    with pytest.raises(GeometryError, match=flat_scheme.TURN_CROSSES):
        flat_scheme._flatten_opening(*args, on_grain=True)
    assert rounds == [[d.name for d in darts]]
    rounds.clear()
    lying = flat_scheme._flatten_opening(*args, on_grain=False)
    assert rounds == [[d.name for d in darts], []] and set(lying.dropped) == {d.name for d in darts}
    assert all("cross itself" in why for why in lying.dropped.values())


def _areas(vertices, triangles):
    v = vertices[triangles]
    return 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)


@pytest.mark.parametrize("k", [0.0, 0.5])
def test_a_slit_sewn_shut_is_the_piece_uncut(k):
    from MTMWorkbench.core.meshing.slits import close_slit

    slit, mesh, _, legs = flattened_dart(k)
    shut, renumber = close_slit(mesh, "dart", "right")
    assert np.abs(shut.vertices[renumber] - mesh.vertices).max() < 1e-3  # each node onto its partner
    gone = len(legs[1]) - 1  # side b but the apex
    assert len(shut.vertices) == len(mesh.vertices) - gone and len(shut.triangles) == len(mesh.triangles)
    # a disc again: one boundary loop, no slit in it, every edge used once or twice
    edges = np.sort(shut.triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert uses.max() == 2 and len(shut.vertices) - len(uses) + len(shut.triangles) == 1
    assert len(shut.boundary_loops) == 1 and (uses == 1).sum() == len(shut.boundary_loops[0])
    assert len(shut.boundary_loops[0]) == len(mesh.boundary_loops[0]) - len(legs[0]) - gone + 1
    # the edge is whole again and runs corner to corner; the boundary nodes come first
    right = shut.boundary_nodes["right"]
    assert set(shut.boundary_nodes) == {"bottom", "right", "top", "left"}
    assert shut.uv[right[0]] == pytest.approx([R, -R]) and shut.uv[right[-1]] == pytest.approx([R, R])
    assert set(np.concatenate(list(shut.boundary_nodes.values()))) == set(range(shut.n_boundary))
    # triangles keep their shapes (the sides lay a micrometre apart), and on the plane the piece flattens exactly
    assert _areas(shut.vertices, shut.triangles) == pytest.approx(_areas(mesh.vertices, mesh.triangles), abs=1e-3)
    flat = flatten(shut.vertices, shut.triangles)
    assert flat.flips == 0
    if k == 0.0:
        assert flat.max_strain_pct < 1e-3
    else:  # a cone uncut does not flatten: the closed dart's excess strains it
        assert flat.max_strain_pct > 1.0


def test_a_mesh_without_the_dart_cannot_have_it_sewn_shut():
    from MTMWorkbench.core.meshing.slits import close_slit

    _, mesh, _, _ = flattened_dart(0.5)
    with pytest.raises(GeometryError, match="no slit of this dart"):
        close_slit(mesh, "waist", "right")
