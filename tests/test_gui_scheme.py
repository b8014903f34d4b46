"""Apply cutting scheme B in the real FreeCAD GUI under Xvfb (its task panel), change it to A, take a
screenshot."""

import pytest

from conftest import SAMPLE
from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro, window_shot

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")]


def test_apply_scheme_b_in_the_gui(tmp_path):
    shot = tmp_path / "scheme.png"
    state = run_gui_macro("gui_scheme_macro.py", tmp_path, scan=SAMPLE, shot=shot)
    assert state["command_error"] is None
    # the chooser is a task panel in the combo view, which OK on "Scheme file..." with no
    # file keeps open (saying what is missing) and OK on B closes
    assert state["panel"] == {"title": "Apply cutting scheme", "in_combo_view": True}
    assert state["file_without_path"]["accepted"] is False and state["file_without_path"]["still_open"]
    assert "Browse" in state["file_without_path"]["says"]
    assert state["closed"]
    assert {"A", "B"} <= set(state["choices"]) and state["choices"][-1] == "Scheme file..."
    assert state["first"] == "A"  # the preferences' "all" is no single scheme: the first
    assert "princess lines" in state["about_b"] and "front-centre" in state["about_b"]  # what B is, and its pieces
    assert state["picture"]
    # the chosen scheme's outlines show on the torso (one line a stretch) until the panel closes
    from MTMWorkbench.core.schemes import as_scheme

    stretches = {name: sum(len(p.stretches) for p in as_scheme(name).pieces) for name in "AB"}
    preview = state["preview"]
    assert preview["problem"] is None and preview["first"] == stretches["A"] and preview["no_file"] == 0
    assert preview["b"] == stretches["B"] and preview["in_view"] and preview["on_torso"]
    assert preview["gone"]
    assert sorted(state["pieces"]) == ["back-centre", "back-side", "front-centre", "front-side"]
    assert all(area > 10000.0 for area in state["pieces"].values())
    assert len(state["colours"]) == 4  # one colour per piece
    # each stage hides what the next one covers: the sections under the surface, the surface under the pieces
    visible = state["visible"]
    assert not visible["TorsoSections"] and not visible["TorsoSurface"]
    assert all(shown for name, shown in visible.items() if name.startswith("Piece"))
    assert state["undo"][0] == "Apply cutting scheme"
    # a double-click on the Pattern pieces opens the chooser at B again; A re-cuts them, no errors
    changed = state["changed"]
    assert changed["first"] == "B" and changed["clicked"] is True
    assert changed["scheme"] == "A" and changed["pieces"] == ["back", "front"]
    assert changed["invalid"] == [] and changed["error"] is None and changed["undo"] == "Change scheme to A"
    assert shot.stat().st_size > 10000
    keep_screenshots(window_shot(shot))
