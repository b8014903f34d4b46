"""Macro run by tests/test_gui_flatten.py inside the real FreeCAD GUI under Xvfb.

Adds a sphere-cap and a cylinder-patch Mesh::Feature, selects them, runs "Flatten
pieces" as a user would, records the document and the view state, and saves a screenshot
of the strain colours from the top. Settings come from the environment: MTM_TESTS (this
folder), MTM_SHOT, MTM_RESULT.
"""

import faulthandler
import json
import os
import sys
import traceback

import FreeCAD
import FreeCADGui as Gui
from PySide import QtCore, QtGui

sys.path.insert(0, os.environ["MTM_TESTS"])
SHOT = os.environ["MTM_SHOT"]
RESULT = os.environ["MTM_RESULT"]
state = {"steps": []}
_hang_log = open(RESULT + ".hang", "w")
faulthandler.dump_traceback_later(float(os.environ.get("MTM_HANG_AFTER", "150")), exit=True, file=_hang_log)


def finish(code):
    with open(RESULT, "w") as handle:
        json.dump(state, handle)
    os._exit(code)


def run():
    state["steps"].append("event loop running")
    try:
        import commands.common
        from meshes import cylinder_patch, sphere_cap
        from MTMWorkbench.cad.piece_mesh import mesh_of

        Gui.activateWorkbench("MTMWorkbenchGui")
        state["workbench"] = Gui.activeWorkbench().name()
        doc = FreeCAD.newDocument("FlattenGuiTest")
        Gui.runCommand("MTM_FlattenPieces")  # nothing selected: one line in the report view
        state["empty_selection_error"] = commands.common.last_error
        for name, (vertices, triangles) in (("Cap", sphere_cap(100.0, 60.0, 16)),
                                            ("Cylinder", cylinder_patch(n_around=20, n_up=12))):
            doc.addObject("Mesh::Feature", name).Mesh = mesh_of(vertices, triangles)
        doc.recompute()
        doc.clearUndos()
        Gui.Selection.clearSelection()
        for name in ("Cap", "Cylinder"):
            Gui.Selection.addSelection(doc.getObject(name))
        Gui.runCommand("MTM_FlattenPieces")
        state["command_error"] = commands.common.last_error
        state["undo"] = list(doc.UndoNames)
        pieces = [o for o in doc.Objects if o.TypeId == "Mesh::FeaturePython"]
        state["pieces"] = [{"label": p.Label, "state": list(p.State), "flips": p.Flips,
                            "colors": len(p.StrainColors), "points": p.Mesh.CountPoints,
                            "coloring": p.ViewObject.Coloring,
                            "view_proxy": type(p.ViewObject.Proxy).__name__,
                            "display_mode": p.ViewObject.DisplayMode} for p in pieces]
        for name in ("Cap", "Cylinder"):
            doc.getObject(name).ViewObject.Visibility = False  # the shot shows the flat pieces
        QtCore.QTimer.singleShot(500, shoot)
    except Exception:
        state["error"] = traceback.format_exc()
        finish(1)


def shoot():
    try:
        view = Gui.ActiveDocument.ActiveView
        view.viewTop()
        Gui.SendMsgToActiveView("ViewFit")
        QtGui.QApplication.processEvents()
        view.saveImage(SHOT, 1000, 800, "Current")  # the white piece shows on it
        QtGui.QGuiApplication.primaryScreen().grabWindow(0).save(SHOT.replace(".png", "-window.png"))
        state["shot"] = os.path.exists(SHOT)
        finish(0)
    except Exception:
        state["error"] = traceback.format_exc()
        finish(1)


QtCore.QTimer.singleShot(0, run)
