"""The workbench in the real FreeCAD GUI under Xvfb: activate, import the sample, screenshot."""

import pytest

from conftest import SAMPLE
from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro, window_shot

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")]


def test_import_command_in_the_gui(tmp_path):
    shot = tmp_path / "import.png"
    state = run_gui_macro("gui_macro.py", tmp_path, timeout=240, scan=SAMPLE, shot=shot)
    assert state["workbench"] == "MTMWorkbenchGui"
    broken = state["broken"]
    assert broken["documents"] == []  # the document made for the broken scan is closed again
    assert "broken_scan_points.wrl" in broken["error"] and "\n" not in broken["error"]
    assert broken["box"] and broken["box"] in broken["error"]  # the same line, in a box
    assert broken["box_visible"] and not broken["box_modal"]
    assert state["steps"] == ["event loop running", "file dialog answered"]
    # the import's task panel said what it found in the file before OK
    assert "detected: unit mm, up +Z, front +Y" in state["detected"], state["detected"]
    assert state["command_error"] is None
    assert {"ScanPoints", "TorsoSections"} <= set(state["objects"])
    assert state["sections"] > 40
    assert state["undo"] == ["Import body scan"]  # one undoable transaction
    assert shot.stat().st_size > 10000
    keep_screenshots(shot, window_shot(shot))
