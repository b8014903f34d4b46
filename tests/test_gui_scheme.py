"""Apply cutting scheme B in the real FreeCAD GUI under Xvfb and take a screenshot."""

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


def test_apply_scheme_b_in_the_gui(tmp_path):
    shot = tmp_path / "scheme.png"
    result = tmp_path / "result.json"
    env = dict(os.environ, HOME=str(tmp_path), QTWEBENGINE_DISABLE_SANDBOX="1", MTM_SCAN=str(SAMPLE),
               MTM_SHOT=str(shot), MTM_RESULT=str(result))
    env.pop("QT_QPA_PLATFORM", None)
    run = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", str(ROOT / "tests" / "gui_scheme_macro.py"),
         "-M", str(ROOT), "-u", str(tmp_path / "user.cfg")],
        capture_output=True, text=True, timeout=300, env=env,
    )
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    assert state["command_error"] is None
    assert {"A", "B"} <= set(state["choices"])
    assert sorted(state["pieces"]) == ["back-centre", "back-side", "front-centre", "front-side"]
    assert all(area > 10000.0 for area in state["pieces"].values())
    assert len(state["colours"]) == 4  # one colour per piece
    assert state["undo"][0] == "Apply cutting scheme"
    assert shot.stat().st_size > 10000
    keep = os.environ.get("MTM_KEEP_SCREENSHOTS")
    if keep:
        os.makedirs(keep, exist_ok=True)
        shutil.copy(str(shot).replace(".png", "-window.png"), keep)
