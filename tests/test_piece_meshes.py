"""Issue 5's quality bounds on the pieces of schemes A, B and C of every shared body."""

import numpy as np
import pytest

from conftest import BODY_IDS, body_scan_path, freecad_available, prepared_body

pytestmark = [pytest.mark.freecad, pytest.mark.slow,
              pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


@pytest.fixture(scope="module", params=BODY_IDS)
def model(request):
    from MTMWorkbench.cad.torso_model import build_torso_model

    return build_torso_model(prepared_body(body_scan_path(request.param)))


@pytest.mark.parametrize("scheme", ["A", "B", "C"])
def test_scheme_pieces_mesh_within_the_quality_bounds(model, scheme):
    from MTMWorkbench.cad.face_mesher import mesh_faces
    from MTMWorkbench.cad.pieces import build_pieces
    from MTMWorkbench.core.schemes import scheme_data as load_scheme  # the checked scheme as JSON data (a dict)
    from MTMWorkbench.core.meshing.quality import min_angles

    pieces = build_pieces(model, load_scheme(scheme))
    meshes = mesh_faces([p["face"] for p in pieces.values()], h=10.0, names=list(pieces),
                        size_function="curvature")
    seam_nodes = {}
    for name, mesh in meshes.items():
        angles = min_angles(mesh.vertices, mesh.triangles)
        assert angles.min() >= 20.0, f"{name}: {angles.min():.1f} deg"
        assert (angles >= 30.0).mean() >= 0.95, name
        assert abs(mesh.stats["area_error"]) < 5e-4, name  # within 0.05 % of the surface
        for edge, nodes in mesh.boundary_nodes.items():
            seam_nodes.setdefault(edge, []).append(mesh.vertices[np.asarray(nodes)])
    shared = [v for v in seam_nodes.values() if len(v) == 2]
    assert len(shared) >= len(load_scheme(scheme)["seams"])
    for a, b in shared:  # conforming seams: the same nodes on both sides
        assert a.shape == b.shape
        assert min(np.abs(a - b).max(), np.abs(a - b[::-1]).max()) < 1e-9
