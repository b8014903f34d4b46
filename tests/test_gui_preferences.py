"""Edit > Preferences > MTM in the real FreeCAD GUI: what the page keeps is what the commands use."""

import pytest

from gui_support import CAN_RUN_GUI, run_gui_macro

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")]


def test_the_preferences_page_sets_the_commands_starting_values(tmp_path):
    from MTMWorkbench.defaults import MESH_SIZE_MM

    state = run_gui_macro("gui_preferences_macro.py", tmp_path)
    assert state["page_fields"] == ["Ease", "MeshAreaError", "MeshSize", "Scheme", "SeamAllowance"]
    # a fresh user sees the workbench's defaults
    assert state["shown_first"] == {"MeshSize": MESH_SIZE_MM, "Scheme": "all", "SeamAllowance": "by seam class"}
    assert "longest edge" in state["tooltip"]
    assert state["stored"] == {"MeshSize": 15.0, "MeshAreaError": 0.002, "Scheme": "B", "SeamAllowance": 8.0}
    assert state["panel_start"] == {"TargetEdgeLength": 15.0, "Sizing": "curvature", "MaxAreaError": 0.002,
                                    "CutDarts": True}
    assert state["command_error"] is None
    assert state["mesh"]["edge"] == 15.0 and state["mesh"]["bound"] == 0.002
    assert state["mesh"]["triangles"] > 50
    # recorded in the Python console (and a macro being recorded) as FreeCAD's own commands are
    assert "from MTMWorkbench.commands.triangulate import triangulate" in state["console"]
    assert "triangulate(App.getDocument('Preferences'), [App.getDocument('Preferences').getObject('SpherePatch')], " \
           "h=15.0, max_area_error=0.002, sizing='curvature', cut_darts=True)" in state["console"]
    assert state["run_dialog"] == {"schemes": "B", "seam_allowance": 8.0}
    assert "MTM Workbench help" in state["help_menu"]
    named = ("Import body scan", "Triangulate pieces", "Flatten pieces", "Run the whole pipeline", "MTM Workbench help")
    assert all(state["whats_this"][name] for name in named), state["whats_this"]
    assert state["after_reset"] == MESH_SIZE_MM
