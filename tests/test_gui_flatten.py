"""The "Flatten pieces" command in the real FreeCAD GUI under Xvfb: strain colours on screen."""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import ROOT

pytestmark = [
    pytest.mark.gui,
    pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which("freecad") is None,
                       reason="needs xvfb-run and freecad"),
]


def test_flatten_command_shows_strain_colours(tmp_path):
    import matplotlib.image

    shot = tmp_path / "flatten.png"
    result = tmp_path / "result.json"
    env = dict(os.environ, HOME=str(tmp_path), QTWEBENGINE_DISABLE_SANDBOX="1", MTM_TESTS=str(ROOT / "tests"),
               MTM_SHOT=str(shot), MTM_RESULT=str(result))
    env.pop("QT_QPA_PLATFORM", None)
    run = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", str(ROOT / "tests" / "gui_flatten_macro.py"),
         "-M", str(ROOT), "-u", str(tmp_path / "user.cfg")],
        capture_output=True, text=True, timeout=240, env=env,
    )
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    assert state["workbench"] == "MTMWorkbenchGui"
    assert "select one or more mesh objects" in state["empty_selection_error"]
    assert state["command_error"] is None
    assert state["undo"] == ["Flatten pieces"]  # one undoable transaction
    labels = [p["label"] for p in state["pieces"]]
    assert labels == ["Cap flat", "Cylinder flat"]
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
    keep = os.environ.get("MTM_KEEP_SCREENSHOTS")
    if keep:
        os.makedirs(keep, exist_ok=True)
        shutil.copy(shot, keep)
        shutil.copy(str(shot).replace(".png", "-window.png"), keep)
