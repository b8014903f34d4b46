"""The document objects (what the GUI commands make) give the pieces the run gives: named
boundary lines, the run's structure stiffness and the fold laid straight."""

import json

import numpy as np
import pytest

from conftest import freecad_available, torso_document

pytestmark = [pytest.mark.freecad, pytest.mark.slow,
              pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


def test_meshes_and_flat_pieces_of_pattern_pieces_follow_the_scheme():
    from MTMWorkbench.cad.flat_piece import make_flat_pieces
    from MTMWorkbench.cad.flat_scheme import DEFAULT_STRUCTURE_STIFFNESS
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces
    from MTMWorkbench.cad.piece_mesh import make_piece_meshes

    with torso_document("Chain") as (doc, landmarks):
        _, children = make_pattern_pieces(doc, landmarks, "A")
        meshes = make_piece_meshes(doc, children)
        front_mesh = meshes[[c.PieceName for c in children].index("front")]
        lines = json.loads(front_mesh.BoundaryJson)
        # the scheme's darts are cut, as in a scheme's run: the side seam and the waist each
        # in two parts at the dart's mouth, the dart's two sides between
        assert list(front_mesh.Darts) == ["bust", "front-waist"] and not front_mesh.DartsLeftOut
        assert set(lines) == {"FNP-FWP", "FWP-SWP:1", "FWP-SWP:2", "SWP-SXP:1", "SWP-SXP:2", "FAP-SXP", "FAP-SP",
                              "SNP-SP", "FNP-SNP", "bust:a", "bust:b", "front-waist:a", "front-waist:b"}
        assert len(front_mesh.Mesh.Points) == front_mesh.Vertices  # the slits' sides are not merged
        flats = make_flat_pieces(doc, meshes)
        front = flats[meshes.index(front_mesh)]
        back = flats[1]
        # the darts open, each sewn leg to leg (the two sides as long as each other)
        assert [d.split(":")[0] for d in front.Darts] == ["bust", "front-waist"]
        uv = np.array([tuple(p)[:2] for p in front.FlatPoints])
        for dart in ("bust", "front-waist"):
            intake = float(next(d for d in front.Darts if d.startswith(dart)).split("intake ")[1].split(" mm")[0])
            assert intake > 10.0
            a, b = (np.linalg.norm(np.diff(uv[lines[f"{dart}:{side}"]], axis=0), axis=1).sum() for side in "ab")
            assert a == pytest.approx(b, abs=0.2)
        # a dart that will not open (the sample's back shoulder) is sewn shut, as the run leaves it out
        assert [d.split(":")[0] for d in back.DartsLeftOut] == ["back-shoulder"]
        back_lines = json.loads(meshes[1].BoundaryJson)
        back_uv = np.array([tuple(p)[:2] for p in back.FlatPoints])
        sides = [back_uv[back_lines["back-shoulder:a"]], back_uv[back_lines["back-shoulder:b"]][::-1]]
        assert np.abs(sides[0] - sides[1]).max() < 1e-3
        assert front.StraightLines == ["FNP-FWP"] and front.StructureStiffness == DEFAULT_STRUCTURE_STIFFNESS
        assert tuple(front.GrainDirection) == (0.0, 0.0, 1.0)
        fold = uv[lines["FNP-FWP"]]
        chord = (fold[-1] - fold[0]) / np.linalg.norm(fold[-1] - fold[0])
        assert np.abs(np.cross(chord, fold - fold[0])).max() < 1e-6  # mm: straight
        assert front.Flips == 0 and abs(front.AreaErrorPercent) <= 0.0101
        # the back of scheme A is on the fold too; nothing else is
        assert [f.StraightLines for f in flats] == [["FNP-FWP"], ["BNP-BWP"]]
        # the body levels are held, as in a scheme's run: the front's bust line keeps the
        # length it has on the eased surface (it lay 5.8 % short when not held)
        from MTMWorkbench.cad.flat_piece import garment_of, held_levels_of, mesh_arrays

        vertices, triangles = mesh_arrays(front_mesh)
        held = held_levels_of(front_mesh, vertices, triangles)
        assert len(held) == 3
        garment = garment_of(front_mesh, vertices)
        for line in held:
            assert line.length(uv) == pytest.approx(line.length(garment), rel=0.002)


def test_the_pattern_pieces_ease_goes_into_their_flat_pieces_and_changing_it_reflattens():
    from MTMWorkbench.cad.flat_piece import make_flat_pieces
    from MTMWorkbench.cad.pattern_pieces import EASE_PROPERTIES, ease_of, make_pattern_pieces, set_ease
    from MTMWorkbench.cad.piece_mesh import make_piece_meshes
    from MTMWorkbench.defaults import EASE_MM

    with torso_document("Ease") as (doc, landmarks):
        parent, children = make_pattern_pieces(doc, landmarks, "B")
        assert ease_of(parent) == EASE_MM and set(EASE_PROPERTIES.values()) <= set(parent.PropertiesList)
        meshes = make_piece_meshes(doc, children)
        flats = make_flat_pieces(doc, meshes)
        body = [m.MeshArea.Value for m in meshes]
        eased = [f.Area3D.Value for f in flats]
        # every piece stands off the body: its garment surface is larger (5 % in the middle, 11-13 % at the
        # side, where the body turns most and the underarm is lowered)
        assert all(1.02 < e / b < 1.2 for e, b in zip(eased, body)), (eased, body)
        assert all(abs(f.AreaErrorPercent) <= 0.0101 and f.Flips == 0 for f in flats)
        set_ease(parent, {})
        assert all("Touched" in f.State for f in flats) and "Touched" not in parent.State
        doc.recompute()
        assert [f.Area3D.Value for f in flats] == pytest.approx(body, rel=1e-6)  # FreeCAD meshes are float32
        parent.EaseWaist = 40.0
        doc.recompute()
        assert all(f.Area3D.Value > b for f, b in zip(flats, body))
