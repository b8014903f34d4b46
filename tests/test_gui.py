"""The workbench in the real FreeCAD GUI under Xvfb: activate, import the sample, screenshot."""

import json
import os
import shutil
import subprocess

import pytest

from conftest import ROOT, SAMPLE

pytestmark = [
    pytest.mark.gui,
    pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which("freecad") is None,
                       reason="needs xvfb-run and freecad"),
]


def test_import_command_in_the_gui(tmp_path):
    shot = tmp_path / "import.png"
    result = tmp_path / "result.json"
    env = dict(os.environ, HOME=str(tmp_path), QTWEBENGINE_DISABLE_SANDBOX="1", MTM_SCAN=str(SAMPLE),
               MTM_SHOT=str(shot), MTM_RESULT=str(result))
    env.pop("QT_QPA_PLATFORM", None)
    run = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", str(ROOT / "tests" / "gui_macro.py"),
         "-M", str(ROOT), "-u", str(tmp_path / "user.cfg")],
        capture_output=True, text=True, timeout=240, env=env,
    )
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    assert state["workbench"] == "MTMWorkbenchGui"
    assert state["steps"] == ["event loop running", "file dialog answered"]
    assert state["command_error"] is None
    assert {"ScanPoints", "TorsoSections"} <= set(state["objects"])
    assert state["sections"] > 40
    assert state["undo"] == ["Import body scan"]  # one undoable transaction
    assert shot.stat().st_size > 10000
    keep = os.environ.get("MTM_KEEP_SCREENSHOTS")
    if keep:
        os.makedirs(keep, exist_ok=True)
        shutil.copy(shot, keep)
        shutil.copy(str(shot).replace(".png", "-window.png"), keep)
