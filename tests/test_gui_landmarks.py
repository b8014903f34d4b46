"""Landmark editing in the real FreeCAD GUI: pick a landmark on the torso, lines follow."""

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


def test_pick_a_landmark_and_the_lines_move(tmp_path):
    shot = tmp_path / "landmarks.png"
    result = tmp_path / "result.json"
    env = dict(os.environ, HOME=str(tmp_path), QTWEBENGINE_DISABLE_SANDBOX="1", MTM_SCAN=str(SAMPLE),
               MTM_SHOT=str(shot), MTM_RESULT=str(result))
    env.pop("QT_QPA_PLATFORM", None)
    run = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", str(ROOT / "tests" / "gui_landmarks_macro.py"),
         "-M", str(ROOT), "-u", str(tmp_path / "user.cfg")],
        capture_output=True, text=True, timeout=300, env=env,
    )
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    from MTMWorkbench.cad.feature_lines import load_line_rules

    assert state["lines"] == len(load_line_rules()["lines"])  # one object per rule
    assert state["picked"] is True
    assert state["given"] == ["BP"]
    assert state["bp_rise"] > 15.0  # BP went up the bust, onto the surface
    assert abs(state["after"] - state["before"]) > 1.0  # the princess line through BP moved
    assert state["shoulder_after"] == pytest.approx(state["shoulder_before"], abs=1e-6)
    assert state["undo"][:2] == ["Move landmark BP", "Torso surface and landmarks"]
    assert shot.stat().st_size > 10000
    keep = os.environ.get("MTM_KEEP_SCREENSHOTS")
    if keep:
        os.makedirs(keep, exist_ok=True)
        shutil.copy(str(shot).replace(".png", "-window.png"), keep)
