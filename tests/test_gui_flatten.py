"""The "Flatten pieces" command in the real FreeCAD GUI under Xvfb: strain colours on screen."""

import numpy as np
import pytest

from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro, window_shot

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")]


def test_flatten_command_shows_strain_colours(tmp_path):
    import matplotlib.image

    shot = tmp_path / "flatten.png"
    state = run_gui_macro("gui_flatten_macro.py", tmp_path, timeout=240, shot=shot)
    assert state["workbench"] == "MTMWorkbenchGui"
    assert not state["active_without_selection"] and state["active_with_selection"]
    assert "select one or more mesh objects" in state["empty_selection_error"]
    assert state["panel"] == "Flatten pieces"  # its options first, in a task panel
    assert state["command_error"] is None
    assert state["undo"] == ["Flatten pieces"]  # one undoable transaction
    labels = [p["label"] for p in state["pieces"]]
    assert labels == ["Cap flat", "Cylinder flat"]
    (scale,) = state["scales"]  # what the colours mean, after the row, on the pieces' scale
    assert scale["range"] == state["piece_range"] and scale["x_min"] > state["pieces_x_max"]
    assert scale["labels"][0].startswith(f"+{state['piece_range']:g} %") and scale["colors"] > 0
    for piece in state["pieces"]:
        assert "Invalid" not in piece["state"] and piece["flips"] == 0
        assert piece["colors"] == piece["points"] > 0
        assert piece["coloring"] and piece["view_proxy"] == "FlatPieceViewProvider"
    # The cap is stretched at its rim (red) and squeezed at its centre (blue); the
    # developable cylinder is white. Count strongly coloured pixels of the 3D view.
    image = matplotlib.image.imread(str(shot))[:, :, :3]
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    red = np.sum((r > 0.6) & (g < 0.35) & (b < 0.35))
    blue = np.sum((b > 0.6) & (r < 0.35) & (g < 0.35))
    white = np.sum((r > 0.95) & (g > 0.95) & (b > 0.95))  # the background is a blue-grey gradient
    assert red > 2000 and blue > 500 and white > 20000, (red, blue, white)
    keep_screenshots(shot, window_shot(shot))
