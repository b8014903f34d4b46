"""Landmark editing in the real FreeCAD GUI: pick a landmark on the torso, lines follow."""

import pytest

from conftest import SAMPLE
from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro, window_shot

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")]


def test_pick_a_landmark_and_the_lines_move(tmp_path):
    shot = tmp_path / "landmarks.png"
    state = run_gui_macro("gui_landmarks_macro.py", tmp_path, scan=SAMPLE, shot=shot)
    from MTMWorkbench.cad.feature_lines import load_line_rules

    assert state["lines"] == len(load_line_rules()["lines"])  # one object per rule
    assert not state["edit_active_before"] and state["edit_active_after"]  # greyed out until there are landmarks
    assert state["double_click"] is True and state["panel_open"]  # double-click opens Edit landmarks
    assert state["picked"] is True
    assert state["body_turned"]  # the Body container turns the subject to face the Front view
    assert state["given"] == ["BP"]
    assert state["bp_rise"] > 15.0  # BP went up the bust, onto the surface
    assert abs(state["bp_forward"]) < 20.0  # on the front of the bust, not through to the back
    assert state["highlighted"] == [[state["landmarks_name"], [state["bp_vertex"]]]]  # its row picked: its point
    assert state["labels"] == state["names"] and "BP" in state["labels"]  # every point named in the 3D view
    assert state["bp_label_off"] < 1e-3 and state["labels_hidden"]  # the name moved with BP; it can be hidden
    # the table follows an undo without a recompute
    assert state["table_z_after_undo"] == pytest.approx(state["bp_z_before"], abs=0.06)
    assert state["set_by_after_undo"] == "detected"
    assert state["row_of_picked_point"] == "SNP"  # and a point picked in 3D selects its row
    assert abs(state["after"] - state["before"]) > 1.0  # the princess line through BP moved
    assert state["shoulder_after"] == pytest.approx(state["shoulder_before"], abs=1e-6)
    assert state["undo"][:2] == ["Move landmark BP", "Torso surface and landmarks"]
    # a click beside the torso, and a move its lines cannot follow: said so, nothing changed
    assert state["miss"] == {"picked": False, "status": "That is not the torso surface: click on the torso."}
    broken = state["broken_move"]
    assert broken["status"].startswith("Move landmark SXP failed: "), broken["status"]
    assert broken["undo"] and broken["sxp_kept"] and "SXP" not in broken["given"] and not broken["invalid"]
    assert shot.stat().st_size > 10000
    keep_screenshots(window_shot(shot))
