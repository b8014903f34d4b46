"""The "Piece mesh" document object: quality properties, remesh on recompute, save and reopen."""

import json
import math
import textwrap

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available, reopen_in_freecadcmd

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

if freecad_available():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    import Part
    from BOPTools.SplitAPI import slice as split_by

    from MTMWorkbench.cad.piece_mesh import make_piece_mesh, make_piece_meshes
    from MTMWorkbench.errors import GeometryError

    V = FreeCAD.Vector

PATCH_AREA = 150.0 * math.radians(120.0) * 400.0


def cylinder_patch():
    solid = Part.makeCylinder(150.0, 400.0, V(0, 0, 0), V(0, 0, 1), 120.0)
    return [f for f in solid.Faces if f.Surface.TypeId == "Part::GeomCylinder"][0]


@pytest.fixture
def doc():
    document = FreeCAD.newDocument("PieceMeshTest")
    yield document
    FreeCAD.closeDocument(document.Name)


def add_part(doc, name, shape):
    obj = doc.addObject("Part::Feature", name)
    obj.Shape = shape
    return obj


def mesh_arrays(obj):
    points, facets = obj.Mesh.Topology
    return np.array([(p.x, p.y, p.z) for p in points]), np.array(facets, dtype=np.int64)


def open_edge_count(triangles):
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() <= 2
    return int(np.sum(counts == 1))


def test_piece_mesh_holds_the_mesh_and_its_quality(doc):
    patch = add_part(doc, "Patch", cylinder_patch())
    (piece,) = make_piece_meshes(doc, [patch], h=10.0)
    assert piece.TypeId == "Mesh::FeaturePython" and "Invalid" not in piece.State
    points, facets = mesh_arrays(piece)
    assert len(facets) == piece.Triangles and len(points) == piece.Vertices
    assert piece.MinAngle.Value >= 20.0 and piece.PercentAbove30 >= 95.0
    assert piece.FaceArea.Value == pytest.approx(PATCH_AREA, rel=1e-10)
    assert piece.AreaError == pytest.approx(100.0 * (piece.MeshArea.Value / PATCH_AREA - 1), rel=1e-9)
    assert -0.05 < piece.AreaError < 0
    # the mesh lies on the cylinder (FreeCAD keeps its points in single precision)
    assert np.allclose(np.hypot(points[:, 0], points[:, 1]), 150.0, atol=1e-4)
    boundary = json.loads(piece.BoundaryJson)
    assert len(boundary) == 4
    assert open_edge_count(facets) == sum(len(nodes) - 1 for nodes in boundary.values())
    for prop in ("Triangles", "MinAngle", "AreaError", "FaceArea"):
        assert piece.getEditorMode(prop) == ["ReadOnly"]


def test_changing_h_remeshes(doc):
    patch = add_part(doc, "Patch", cylinder_patch())
    (piece,) = make_piece_meshes(doc, [patch], h=10.0, sizing="uniform")
    fine = piece.Triangles
    piece.TargetEdgeLength = 20.0
    doc.recompute()
    assert "Invalid" not in piece.State
    assert 3.0 < fine / piece.Triangles < 5.0 and piece.Mesh.CountFacets == piece.Triangles
    assert piece.MinAngle.Value >= 20.0
    # the error of flat triangles grows as h^2: about four times at twice the size
    coarse_error = piece.AreaError
    piece.TargetEdgeLength = 10.0
    doc.recompute()
    assert piece.Triangles == fine
    assert 3.0 < coarse_error / piece.AreaError < 5.5


def test_faces_of_one_object_join_without_cracks(doc):
    halves = split_by(cylinder_patch(), [Part.Plane(V(0, 0, 150), V(0, 0.2, 1)).toShape(-4000, 4000, -4000, 4000)],
                      "Split")
    assert len(halves.Faces) == 2
    split = add_part(doc, "Split", halves)
    (piece,) = make_piece_meshes(doc, [split], h=10.0)
    points, facets = mesh_arrays(piece)
    boundary = json.loads(piece.BoundaryJson)
    assert len(boundary) == 7  # three edges a side and the cut
    cut = [name for name, nodes in boundary.items()
           if np.allclose(points[nodes] @ [0, 0.2, 1] / math.hypot(0.2, 1), 150 / math.hypot(0.2, 1), atol=1e-3)]
    assert len(cut) == 1
    outline = sum(len(nodes) - 1 for name, nodes in boundary.items() if name != cut[0])
    assert open_edge_count(facets) == outline  # the cut is inside the joined mesh
    assert piece.FaceArea.Value == pytest.approx(PATCH_AREA, rel=1e-8)
    one_face = make_piece_mesh(doc, split, h=10.0, faces=["Face2"])
    doc.recompute()
    assert one_face.FaceArea.Value == pytest.approx(halves.Faces[1].Area, rel=1e-6)


def test_a_source_without_faces_is_an_error(doc):
    wire = add_part(doc, "Line", Part.makeLine(V(0, 0, 0), V(100, 0, 0)))
    with pytest.raises(GeometryError, match="Line mesh"):
        make_piece_meshes(doc, [wire], h=10.0)
    assert "Invalid" in doc.getObject("PieceMesh").State


def test_torso_surface_piece_mesh_follows_the_surface(doc):
    from MTMWorkbench.cad.import_scan import import_scan
    from MTMWorkbench.cad.torso_surface import make_torso_surface

    _, sections = import_scan(str(SAMPLE), doc=doc)
    surface = make_torso_surface(doc, sections)
    surface.ReportDistances = False
    doc.recompute()
    (piece,) = make_piece_meshes(doc, [surface], h=10.0, sizing="uniform")
    assert piece.MinAngle.Value >= 20.0 and piece.PercentAbove30 >= 95.0
    assert piece.FaceArea.Value == pytest.approx(surface.HalfArea.Value, rel=2e-3)  # OCC's area errs
    before = piece.Triangles
    sections.Top = sections.Top.Value or 1300.0  # a shorter torso: fewer triangles
    doc.recompute()
    assert "Invalid" not in piece.State and piece.Triangles < before


REOPEN_SCRIPT = textwrap.dedent(
    """
    import json, FreeCAD
    doc = FreeCAD.openDocument({path!r})
    piece = doc.getObject("PieceMesh")
    result = {{"proxy": piece.Proxy is not None, "saved": piece.Triangles, "facets": piece.Mesh.CountFacets,
               "source": piece.Source[0].Name, "state": list(piece.State)}}
    piece.TargetEdgeLength = 20.0
    doc.recompute()
    result.update(after=piece.Triangles, facets_after=piece.Mesh.CountFacets, state_after=list(piece.State),
                  min_angle=piece.MinAngle.Value)
    with open({out!r}, "w") as f:
        json.dump(result, f)
    """
)


def test_saved_piece_mesh_reopens_and_remeshes_in_a_fresh_freecadcmd(doc, tmp_path):
    patch = add_part(doc, "Patch", cylinder_patch())
    (piece,) = make_piece_meshes(doc, [patch], h=10.0, sizing="uniform")
    result = reopen_in_freecadcmd(doc, tmp_path, REOPEN_SCRIPT, "piece.FCStd")
    assert result["proxy"] and result["source"] == "Patch"
    assert result["saved"] == result["facets"] == piece.Triangles  # the mesh itself was saved
    assert "Invalid" not in result["state_after"] and "Touched" not in result["state_after"]
    assert result["facets_after"] == result["after"] and 3.0 < piece.Triangles / result["after"] < 5.0
    assert result["min_angle"] >= 20.0


def test_the_advancing_front_made_ahead_in_a_worker_gives_the_recompute_its_mesh(doc, monkeypatch):
    from MTMWorkbench.cad import precomputed
    from MTMWorkbench.cad.piece_mesh import mesh_ahead
    from MTMWorkbench.core.meshing import advancing_front

    patch = add_part(doc, "Patch", cylinder_patch())
    (reference,) = make_piece_meshes(doc, [patch], h=12.0)
    ahead = make_piece_mesh(doc, patch, h=12.0)
    precomputed.discard()
    jobs = []
    mesh_ahead([ahead], lambda given: jobs.extend(given) or [job() for _, job in given])
    assert [label for label, _ in jobs] == [ahead.Label] and precomputed.pending() == 1
    fronts = []
    monkeypatch.setattr(advancing_front, "advance_front", lambda *a, **k: fronts.append(1) or 1 / 0)
    ahead.recompute()  # the front is not run again: its answer was kept
    assert fronts == [] and precomputed.pending() == 0 and "Invalid" not in ahead.State
    assert ahead.Mesh.Topology == reference.Mesh.Topology and ahead.BoundaryJson == reference.BoundaryJson
