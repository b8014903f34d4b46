"""The commands' task panels in the real FreeCAD GUI under Xvfb: options first, OK and
Cancel, a double-click edits an object's options again."""

import pytest

from conftest import SAMPLE
from gui_support import CAN_RUN_GUI, run_gui_macro

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")]


def test_task_panels_run_with_what_was_set_and_cancel_leaves_the_document(tmp_path):
    state = run_gui_macro("gui_panels_macro.py", tmp_path, timeout=240, scan=SAMPLE)
    assert state["triangulate_panel"] == {"title": "Triangulate pieces",
                                          "fields": ["CutDarts", "MaxAreaError", "Sizing", "TargetEdgeLength"]}
    assert state["after_cancel"] == {"meshes": 0, "undo": [], "panel": False}
    mesh = state["mesh"]
    assert mesh["edge"] == 20.0 and mesh["sizing"] == "uniform" and mesh["error"] is None
    assert mesh["triangles"] > 20
    assert state["double_click"] is True
    assert state["edit_panel"]["title"] == "Edit Patch mesh"
    assert state["edit_panel"]["shown"]["TargetEdgeLength"] == 20.0  # the object's own values
    assert "another task panel is open" in state["second_panel"]
    assert state["edit_cancelled"] == {"edge": 20.0, "triangles": mesh["triangles"]}
    edited = state["edited"]
    assert edited["edge"] == 10.0 and edited["triangles"] > 2 * mesh["triangles"] and edited["error"] is None
    assert edited["undo"][0] == "Edit Patch mesh"  # one undoable step, the latest
    assert state["flatten_start"]["Method"] == "newton"
    flat = state["flat"]
    assert flat["method"] == "relax" and flat["flips"] == 0 and flat["error"] is None
    assert abs(flat["area_error"]) <= 0.01 + 1e-9  # the cylinder develops: within the bound
    assert state["flat_edited"]["range"] == 5.0 and state["flat_edited"]["undo"][0] == "Edit Patch flat"
    cancelled = state["background_cancel"]
    assert cancelled["dialog"] and "BigCap" in cancelled["text"]  # the progress says what it works on
    assert "cancelled" in cancelled["error"] and cancelled["undo"] and cancelled["flats"]
    done = state["background_done"]
    assert done["pieces"] == 2 and done["error"] is None and done["undo"] == "Flatten pieces"
    assert done["ticks"] >= 5  # the window's event loop ran while the worker flattened
    assert done["same"]  # the worker's flattening is the one the GUI thread would make
    # Triangulate pieces meshes in the worker too: Cancel leaves the document, the window
    # answers meanwhile, and the mesh is the one the GUI thread would make
    cancelled = state["triangulate_cancel"]
    assert cancelled["dialog"] and "WidePatch" in cancelled["text"]
    assert "cancelled" in cancelled["error"] and cancelled["undo"] and cancelled["meshes"]
    done = state["triangulate_done"]
    assert done["meshes"] == 1 and done["error"] is None and done["undo"] == "Triangulate pieces"
    assert done["triangles"] > 10000 and done["ticks"] >= 5 and done["same"]
    assert state["import_fields"] == ["front", "samples", "spacing", "unit", "up"]
    assert state["import_cancelled"] == {"documents": True, "objects": True}
    stopped = state["import_stopped"]
    assert "reading f01_avg_young_female_scan_points.wrl.gz" in stopped["text"]
    assert "Import body scan: cancelled" in stopped["error"] and stopped["objects"]
