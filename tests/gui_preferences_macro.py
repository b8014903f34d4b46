"""Macro run by tests/test_gui_preferences.py in the FreeCAD GUI under Xvfb.

Opens Edit > Preferences at the MTM page, sets the largest triangle edge, the area bound,
the scheme and the seam allowance there as a user would and presses OK; then triangulates
a patch of a sphere with "Triangulate pieces", opens the Run dialog, and reads the Help menu
and the commands' What's This texts. Settings: MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import activate_workbench, answer_modal, finish, last_command_error, later, start, state  # noqa: E402

CHOSEN = {"MeshSize": 15.0, "MeshAreaError": 0.002, "Scheme": "B", "SeamAllowance": 8.0}


def fill_in_the_page(dialog):
    fields = {name: dialog.findChild(QtGui.QWidget, f"MTM_{name}") for name in ("MeshSize", "MeshAreaError",
                                                                                "Scheme", "SeamAllowance", "Ease")}
    state["page_fields"] = sorted(name for name, field in fields.items() if field is not None)
    state["shown_first"] = {"MeshSize": fields["MeshSize"].value(), "Scheme": fields["Scheme"].currentText(),
                            "SeamAllowance": fields["SeamAllowance"].text()}
    fields["MeshSize"].setValue(CHOSEN["MeshSize"])
    fields["MeshAreaError"].setValue(CHOSEN["MeshAreaError"])
    fields["Scheme"].setCurrentIndex(fields["Scheme"].findText(CHOSEN["Scheme"]))
    fields["SeamAllowance"].setValue(CHOSEN["SeamAllowance"])
    state["tooltip"] = fields["MeshSize"].toolTip()
    dialog.accept()  # OK: FreeCAD calls every page's saveSettings


def run():
    activate_workbench()
    answer_modal(QtGui.QDialog, fill_in_the_page)
    Gui.showPreferences("MTM", 0)
    later(100, after_the_dialog)


def after_the_dialog():
    from MTMWorkbench.cad import preferences
    from MTMWorkbench.commands import run_pipeline

    state["stored"] = {name: preferences.value(name) for name in CHOSEN}
    doc = FreeCAD.newDocument("Preferences")
    import Part

    surface = Part.Sphere()
    surface.Radius = 60.0
    sphere = doc.addObject("Part::Feature", "SpherePatch")
    sphere.Shape = surface.toShape(0.0, 1.5, -0.5, 0.8)  # longitudes, latitudes (rad): no pole
    doc.recompute()
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(sphere)
    Gui.runCommand("MTM_TriangulatePieces")  # its task panel starts from the preferences: OK as it comes
    from MTMWorkbench.commands import options_panel

    panel = options_panel.active_panel
    state["panel_start"] = panel.values() if panel else None
    panel.accept()
    meshes = [o for o in doc.Objects if hasattr(o, "TargetEdgeLength")]
    state["mesh"] = {"edge": meshes[0].TargetEdgeLength.Value, "bound": meshes[0].MaxAreaError,
                     "triangles": meshes[0].Triangles} if meshes else None
    state["command_error"] = last_command_error()
    QtGui.QApplication.processEvents()
    state["console"] = "\n".join(w.toPlainText() for w in Gui.getMainWindow().findChildren(QtGui.QPlainTextEdit))
    Gui.runCommand("MTM_RunPipeline")
    dialog = run_pipeline.active_dialog
    state["run_dialog"] = {"schemes": dialog.schemes.currentText(), "seam_allowance": dialog.seam_allowance.value()}
    dialog.form.reject()
    QtGui.QApplication.processEvents()  # FreeCAD rebuilds its menus after a command
    menus = {}
    for action in Gui.getMainWindow().menuBar().actions():
        menu = action.menu()
        if menu is not None:  # read at once: a menu's C++ object goes with the next rebuild
            menus[action.text()] = {a.text(): a.whatsThis() for a in menu.actions() if a.text()}
    state["menus"] = sorted(menus)
    state["help_menu"] = sorted(menus.get("&Help", {}))
    state["whats_this"] = menus.get("&MTM", {})
    preferences.reset()
    state["after_reset"] = preferences.value("MeshSize")
    finish(0)


start(run)
