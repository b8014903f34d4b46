"""The chain in the real FreeCAD GUI under Xvfb: import -> torso -> scheme B -> Triangulate -> Flatten."""

import matplotlib.image
import numpy as np
import pytest

from conftest import SAMPLE
from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro, white_pixels, window_shot

pytestmark = [
    pytest.mark.gui,
    pytest.mark.slow,
    pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad"),
]

#: Bound on the flat area against the exact area of the piece's face, %.
AREA_BOUND_PCT = 0.5


def test_scheme_b_triangulated_and_flattened_in_the_gui(tmp_path):
    shot = tmp_path / "chain.png"
    state = run_gui_macro("gui_chain_macro.py", tmp_path, scan=SAMPLE, shot=shot)
    assert state["steps"] == ["import", "torso", "scheme", "triangulate", "flatten"]
    assert all(error is None for error in state["errors"].values()), state["errors"]
    assert state["triangulate_active"]
    # one undoable step per command, newest first
    assert state["undo"] == ["Flatten pieces", "Triangulate pieces", "Apply cutting scheme",
                             "Torso surface and landmarks", "Import body scan"]

    pieces = state["pieces"]
    assert sorted(pieces) == ["back-centre", "back-side", "front-centre", "front-side"]
    meshes = state["meshes"]
    assert sorted(m["source"] for m in meshes.values()) == sorted(pieces)
    flats = state["flats"]
    assert sorted(f["source"] for f in flats.values()) == sorted(meshes)
    for label, flat in flats.items():
        piece = meshes[flat["source"]]["source"]
        assert "Invalid" not in flat["state"], label
        # no flips: every triangle keeps the orientation of the others (counted in the macro)
        assert flat["flips"] == 0 and flat["negative"] == 0 and flat["positive"] == meshes[flat["source"]]["triangles"]
        assert flat["z_range"] == [0.0, 0.0]
        assert flat["signed_area"] == pytest.approx(flat["area_2d"], rel=1e-6)
        # the pattern's area against the surface it flattened: the piece stood off the body by the
        # Pattern pieces' default ease (docs/ease.md), so larger than the piece's own surface
        assert abs(flat["area_2d"] / flat["area_3d"] - 1.0) * 100.0 <= AREA_BOUND_PCT, (label, flat["area_2d"])
        assert 1.01 < flat["area_3d"] / pieces[piece] < 1.2, (label, flat["area_3d"], pieces[piece])
        assert abs(flat["area_error_pct"]) <= AREA_BOUND_PCT
        assert flat["coloring"] and flat["colors"] == flat["points"] > 0

    # Strain colours on screen: near-white pieces, stretched (red) and compressed (blue) spots
    # (how much of a piece stays white depends on the structure stiffness: 14,500 px at 1e4).
    image = matplotlib.image.imread(str(shot))[:, :, :3]
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    red = int(np.sum((r > 0.6) & (g < 0.35) & (b < 0.35)))
    blue = int(np.sum((b > 0.6) & (r < 0.35) & (g < 0.35)))
    assert white_pixels(shot) > 5000 and red > 1000 and blue > 500, (red, blue)
    keep_screenshots(shot, window_shot(shot))
