"""The "Flat piece" document object: exact on a developable mesh, bounded on a sphere cap,
parameters that re-flatten, error state, layout, strain colours, save and reopen."""

import json
import textwrap

import numpy as np
import pytest

from conftest import freecad_available, reopen_in_freecadcmd
from meshes import cylinder_patch, sphere_cap

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

RADIUS, ANGLE, HEIGHT, AROUND, UP = 150.0, np.pi, 300.0, 40, 30


@pytest.fixture
def doc():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    document = FreeCAD.newDocument("FlatPieceTest")
    yield document
    FreeCAD.closeDocument(document.Name)


def mesh_feature(doc, name, vertices, triangles):
    from MTMWorkbench.cad.piece_mesh import mesh_of

    obj = doc.addObject("Mesh::Feature", name)
    obj.Mesh = mesh_of(vertices, triangles)
    return obj


def flat_points(piece):
    return np.array([(p.x, p.y, p.z) for p in piece.FlatPoints])


def lengths(points, edges):
    return np.linalg.norm(points[edges[:, 1]] - points[edges[:, 0]], axis=1)


def test_cylinder_patch_flattens_isometrically_beside_its_source(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces, mesh_arrays
    from MTMWorkbench.core.flattening import mesh_edges

    source = mesh_feature(doc, "Cylinder", *cylinder_patch(RADIUS, ANGLE, HEIGHT, AROUND, UP))
    (piece,) = make_flat_pieces(doc, [source])
    assert "Invalid" not in piece.State and piece.Flips == 0
    vertices, triangles = mesh_arrays(source)  # what FreeCAD holds: float32-rounded
    edges, _ = mesh_edges(triangles)
    flat = flat_points(piece)
    rest = lengths(vertices, edges)
    assert np.max(np.abs(lengths(flat, edges) - rest) / rest) < 1e-6
    assert piece.MaxStrainPercent < 1e-4 and piece.RmsStrainPercent < 1e-4
    chord_polygon = (AROUND - 1) * 2 * RADIUS * np.sin(ANGLE / (AROUND - 1) / 2) * HEIGHT
    assert piece.Area2D.Value == pytest.approx(piece.Area3D.Value, rel=1e-9)
    assert piece.Area2D.Value == pytest.approx(chord_polygon, rel=1e-6)
    assert abs(piece.AreaErrorPercent) < 1e-7
    # Flat, in the piece's own frame from (0, 0); the grain (+z) along +Y: a width x height box
    # (to the float32 rounding of the source mesh).
    assert np.all(flat[:, 2] == 0.0) and flat[:, :2].min() == 0.0
    assert np.ptp(flat[:, 0]) == pytest.approx(chord_polygon / HEIGHT, rel=1e-7)
    assert np.ptp(flat[:, 1]) == pytest.approx(HEIGHT, rel=1e-7)
    # The Mesh is the same points (float32) moved by the Placement, right of the source.
    points, facets = piece.Mesh.Topology
    drawn = np.array([(p.x, p.y, p.z) for p in points]) - np.array(tuple(piece.Placement.Base))
    assert len(facets) == len(triangles) and np.abs(drawn - flat).max() < 1e-4
    assert piece.Mesh.BoundBox.XMin > source.Mesh.BoundBox.XMax
    assert len(piece.StrainColors) == len(piece.VertexStrain) == len(vertices)


def test_sphere_cap_has_no_flips_and_area_error_within_the_bound(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    source = mesh_feature(doc, "Cap", *sphere_cap(100.0, 60.0, 20))
    (piece,) = make_flat_pieces(doc, [source], AreaTolerance=0.01)
    assert "Invalid" not in piece.State
    assert piece.Flips == 0
    assert abs(piece.AreaErrorPercent) <= 0.01 * (1 + 1e-6)
    assert piece.AreaErrorPercent == pytest.approx(100 * (piece.Area2D.Value / piece.Area3D.Value - 1))
    # A cap cannot lie flat unstrained; the spring energy matches the reported RMS strain.
    assert piece.RmsStrainPercent > 1.0 and piece.MaxStrainPercent >= piece.RmsStrainPercent
    # Every flat triangle keeps its orientation (counter-clockwise seen from +z).
    flat = flat_points(piece)
    facets = np.array(piece.Mesh.Topology[1])
    p = flat[facets]
    cross = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
             - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))
    assert np.all(cross > 0)


def test_changing_parameters_and_recomputing_reflattens(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    source = mesh_feature(doc, "Cap", *sphere_cap(100.0, 60.0, 20))
    (piece,) = make_flat_pieces(doc, [source])
    tight = (piece.AreaErrorPercent, piece.Energy, piece.Iterations)
    piece.AreaTolerance = 1.0  # %: the springs may shrink the piece more
    doc.recompute()
    assert "Invalid" not in piece.State
    assert abs(piece.AreaErrorPercent) > abs(tight[0]) + 0.1
    assert abs(piece.AreaErrorPercent) <= 1.0 * (1 + 1e-6)
    assert piece.Energy < tight[1]
    loose_newton = piece.Energy
    piece.Method = "relax"
    doc.recompute()
    assert "Invalid" not in piece.State and piece.Flips == 0
    assert abs(piece.AreaErrorPercent) <= 1.0 * (1 + 1e-6)
    assert piece.Energy != loose_newton
    # A moved piece stays where the user put it.
    import FreeCAD

    piece.Placement = FreeCAD.Placement(FreeCAD.Vector(-500.0, 40.0, 0.0), FreeCAD.Rotation())
    piece.MaxIterations = 20
    doc.recompute()
    assert piece.Iterations <= 20
    assert tuple(piece.Placement.Base) == (-500.0, 40.0, 0.0)
    assert piece.Mesh.BoundBox.XMin == pytest.approx(-500.0, abs=1e-3)


def test_grain_and_fabric_stiffness_change_the_result(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    source = mesh_feature(doc, "Cap", *sphere_cap(100.0, 60.0, 12))
    (piece,) = make_flat_pieces(doc, [source])
    iso = np.ptp(flat_points(piece)[:, :2], axis=0)
    piece.WarpStiffness = 20.0  # a stiff warp along the grain (+z -> +Y) keeps its lengths
    doc.recompute()
    stiff = np.ptp(flat_points(piece)[:, :2], axis=0)
    assert "Invalid" not in piece.State and piece.Flips == 0
    assert not np.allclose(stiff, iso)
    piece.GrainDirection = (1.0, 0.0, 0.0)  # grain across the cap: +x now points along +Y
    doc.recompute()
    assert "Invalid" not in piece.State and piece.Flips == 0
    assert not np.allclose(np.ptp(flat_points(piece)[:, :2], axis=0), stiff)


def test_structure_lines_of_the_source_keep_their_length(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    rings = 12
    vertices, triangles = sphere_cap(100.0, 60.0, rings)
    # Ring i starts at vertex 1 + 3 i (i - 1), at angle 0: a meridian from the pole to the rim.
    meridian = [0] + [1 + 3 * i * (i - 1) for i in range(1, rings + 1)]
    source = mesh_feature(doc, "Cap", vertices, triangles)
    source.addProperty("App::PropertyString", "BoundaryJson", "Piece", "as a Piece mesh stores it")
    source.BoundaryJson = json.dumps({"meridian": meridian})
    path_edges = np.array([meridian[:-1], meridian[1:]]).T

    def length_error(piece):
        flat = flat_points(piece)
        return abs(lengths(flat, path_edges).sum() / lengths(vertices, path_edges).sum() - 1)

    (piece,) = make_flat_pieces(doc, [source], StructureStiffness=1.0)
    soft = length_error(piece)
    piece.StructureStiffness = 100.0
    doc.recompute()
    assert soft > 0.01 and length_error(piece) < 0.1 * soft
    piece.StructureLines = []  # no structure lines: the stiffness has no effect
    doc.recompute()
    free = length_error(piece)
    piece.StructureStiffness = 1.0
    doc.recompute()
    assert length_error(piece) == free
    # as stiff as the fabric, the line is nearly free (its bend struts hold its turns a little)
    assert free == pytest.approx(soft, rel=0.1)
    piece.StructureLines = ["neck"]
    doc.recompute()
    assert "Invalid" in piece.State
    assert "no boundary line named 'neck'" in piece.getStatusString()


def test_piece_mesh_of_a_part_face_flattens_with_its_seams_kept(doc):
    import FreeCAD
    import Part

    from MTMWorkbench.cad.flat_piece import make_flat_pieces, mesh_arrays
    from MTMWorkbench.cad.piece_mesh import make_piece_meshes

    cylinder = Part.makeCylinder(100.0, 200.0, FreeCAD.Vector(), FreeCAD.Vector(0, 0, 1), 120.0)
    panel = doc.addObject("Part::Feature", "Panel")
    panel.Shape = next(f for f in cylinder.Faces if isinstance(f.Surface, Part.Cylinder))
    (piece_mesh,) = make_piece_meshes(doc, [panel], h=15.0)
    (piece,) = make_flat_pieces(doc, [piece_mesh])
    assert "Invalid" not in piece.State and piece.Flips == 0
    vertices, _ = mesh_arrays(piece_mesh)
    flat = flat_points(piece)
    seams = json.loads(piece_mesh.BoundaryJson)
    assert len(seams) == 4  # the panel's four edges, held by StructureLines = ["*"]

    def seam_errors():
        errors = []
        for path in seams.values():
            edges = np.array([path[:-1], path[1:]]).T
            errors.append(abs(lengths(flat_points(piece), edges).sum() / lengths(vertices, edges).sum() - 1))
        return np.array(errors)

    # A triangulated cylinder is nearly developable: small strain, seams kept closer still.
    assert piece.MaxStrainPercent < 0.1 and abs(piece.AreaErrorPercent) <= 0.01 * (1 + 1e-6)
    assert seam_errors().max() < 1e-4
    piece.StructureStiffness = 1.0
    doc.recompute()
    soft = seam_errors().max()
    piece.StructureStiffness = 100.0
    doc.recompute()
    assert seam_errors().max() < 0.5 * soft
    assert flat.shape == (len(vertices), 3)
    # Remeshing the source re-flattens the piece.
    piece_mesh.Sizing = "uniform"
    piece_mesh.TargetEdgeLength = 25.0
    doc.recompute()
    assert "Invalid" not in piece.State and len(piece.FlatPoints) == piece_mesh.Vertices < len(vertices)


def test_degenerate_mesh_gives_one_line_error_and_an_error_state(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces
    from MTMWorkbench.cad.piece_mesh import mesh_of
    from MTMWorkbench.errors import GeometryError, MTMError

    # The second triangle's corners lie on one line.
    source = mesh_feature(doc, "Bad", np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [20, 0, 0.0]]),
                          np.array([[0, 1, 2], [0, 3, 1]]))
    with pytest.raises(GeometryError) as raised:
        make_flat_pieces(doc, [source])
    message = str(raised.value)
    assert isinstance(raised.value, MTMError) and "\n" not in message
    assert message.startswith("Bad flat: ") and "degenerate" in message
    piece = doc.getObject("FlatPiece")
    assert "Invalid" in piece.State and "degenerate" in piece.getStatusString()
    assert piece.Mesh.CountPoints == 0 and piece.Area2D.Value == 0.0 and len(piece.Warnings) == 1
    # Repair the source: the same object recomputes cleanly.
    source.Mesh = mesh_of(*cylinder_patch(n_around=8, n_up=5))
    doc.recompute()
    assert "Invalid" not in piece.State and piece.Mesh.CountPoints == 40 and piece.Warnings == []
    # Objects without a mesh are refused before anything is added.
    box = doc.addObject("Part::Box", "Box")
    count = len(doc.Objects)
    with pytest.raises(GeometryError, match="Box: is not a mesh object"):
        make_flat_pieces(doc, [box])
    with pytest.raises(ValueError, match="no property 'Stiffness'"):
        make_flat_pieces(doc, [source], Stiffness=2.0)
    assert len(doc.Objects) == count


def test_pieces_are_laid_out_in_a_row_without_overlap(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    sources = [mesh_feature(doc, "Cylinder", *cylinder_patch(n_around=10, n_up=6)),
               mesh_feature(doc, "Cap", *sphere_cap(100.0, 60.0, 8))]
    first = make_flat_pieces(doc, sources)
    (again,) = make_flat_pieces(doc, sources[1:])  # a second run goes right of the first
    boxes = [p.Mesh.BoundBox for p in first + [again]]
    right_of_sources = max(s.Mesh.BoundBox.XMax for s in sources)
    assert boxes[0].XMin > right_of_sources
    assert boxes[0].XMax < boxes[1].XMin and boxes[1].XMax < boxes[2].XMin
    assert all(b.ZMin == b.ZMax == 0.0 for b in boxes)


def test_strain_colours_follow_the_scale_without_reflattening(doc):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces, strain_colors

    assert np.allclose(strain_colors([-4.0, -1.0, 0.0, 1.0, 4.0], 2.0),
                       [[0, 0, 1], [0.5, 0.5, 1], [1, 1, 1], [1, 0.5, 0.5], [1, 0, 0]])
    source = mesh_feature(doc, "Cap", *sphere_cap(100.0, 60.0, 12))
    (piece,) = make_flat_pieces(doc, [source], StrainRange=1.0)
    strain = np.array(piece.VertexStrain)
    assert strain.min() < -1.0 and strain.max() > 1.0  # the rim is stretched, the centre squeezed
    seconds = piece.Seconds
    piece.StrainRange = 50.0
    assert "Touched" not in piece.State and piece.Seconds == seconds
    colors = np.array([c[:3] for c in piece.StrainColors])
    assert np.allclose(colors, strain_colors(strain, 50.0), atol=1e-6)


REOPEN_SCRIPT = textwrap.dedent(
    """
    import json, FreeCAD
    doc = FreeCAD.openDocument({path!r})
    piece = doc.getObject("FlatPiece")
    result = {{"proxy": piece.Proxy is not None, "saved_area_error": piece.AreaErrorPercent,
               "saved_points": len(piece.FlatPoints), "saved_colors": len(piece.StrainColors),
               "placement": list(piece.Placement.Base), "state_opened": list(piece.State)}}
    piece.AreaTolerance = 0.5
    doc.recompute()
    result["state"] = list(piece.State)
    result["area_error"] = piece.AreaErrorPercent
    result["flips"] = piece.Flips
    result["mesh_points"] = piece.Mesh.CountPoints
    result["colors"] = len(piece.StrainColors)
    result["placement_after"] = list(piece.Placement.Base)
    with open({out!r}, "w") as f:
        json.dump(result, f)
    """
)


def test_saved_document_reopens_and_recomputes_in_a_fresh_freecadcmd(doc, tmp_path):
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    source = mesh_feature(doc, "Cap", *sphere_cap(100.0, 60.0, 12))
    (piece,) = make_flat_pieces(doc, [source])
    result = reopen_in_freecadcmd(doc, tmp_path, REOPEN_SCRIPT, "flat.FCStd")
    assert result["proxy"], result
    assert result["saved_area_error"] == pytest.approx(piece.AreaErrorPercent, rel=1e-12)
    assert result["saved_points"] == result["saved_colors"] == len(piece.FlatPoints)
    assert result["placement"] == result["placement_after"] == list(piece.Placement.Base)
    assert "Touched" not in result["state_opened"] and "Invalid" not in result["state_opened"]
    assert "Invalid" not in result["state"] and "Touched" not in result["state"]
    assert result["flips"] == 0 and abs(result["area_error"]) <= 0.5 * (1 + 1e-6)
    assert abs(result["area_error"]) > abs(piece.AreaErrorPercent)  # it did re-flatten
    assert result["mesh_points"] == result["colors"] == len(piece.FlatPoints)
