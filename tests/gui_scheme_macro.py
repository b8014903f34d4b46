"""Macro run by tests/test_gui_scheme.py in the FreeCAD GUI under Xvfb.

Imports the sample, builds the torso model, runs "Apply cutting scheme" answering its
scheme chooser with B (as a user would), checks the coloured pieces, saves a screenshot.
"""

import json
import os
import traceback

import FreeCAD
import FreeCADGui as Gui
from PySide import QtCore, QtGui

SCAN = os.environ["MTM_SCAN"]
SHOT = os.environ["MTM_SHOT"]
RESULT = os.environ["MTM_RESULT"]
state = {"steps": []}


def finish(code):
    with open(RESULT, "w") as handle:
        json.dump(state, handle)
    os._exit(code)


def answer_chooser():
    dialog = QtGui.QApplication.activeModalWidget()
    if isinstance(dialog, QtGui.QInputDialog):
        state["choices"] = [dialog.comboBoxItems()[i] for i in range(len(dialog.comboBoxItems()))]
        dialog.setTextValue("B")
        dialog.accept()
    else:
        QtCore.QTimer.singleShot(200, answer_chooser)


def run():
    try:
        Gui.activateWorkbench("MTMWorkbenchGui")
        from commands.import_scan import import_scan_into_active_document

        FreeCAD.newDocument("Scheme")
        import_scan_into_active_document(SCAN)
        Gui.runCommand("MTM_TorsoModel")
        QtCore.QTimer.singleShot(300, answer_chooser)
        Gui.runCommand("MTM_ApplyScheme")
        doc = FreeCAD.ActiveDocument
        pieces = [o for o in doc.Objects if hasattr(o, "PieceName")]
        state["pieces"] = {o.Label: o.SurfaceArea.Value for o in pieces}
        state["colours"] = sorted({tuple(round(c, 2) for c in o.ViewObject.ShapeColor[:3]) for o in pieces})
        state["undo"] = list(doc.UndoNames)
        import commands.common

        state["command_error"] = commands.common.last_error
        for o in doc.Objects:
            if o.Name.startswith(("ScanPoints", "TorsoSections", "TorsoSurface")):
                o.ViewObject.Visibility = False
        view = Gui.ActiveDocument.ActiveView
        view.viewRear()  # the subject faces +Y: the rear view shows the front
        Gui.SendMsgToActiveView("ViewFit")
        QtCore.QTimer.singleShot(600, shoot)
    except Exception:
        state["error"] = traceback.format_exc()
        finish(1)


def shoot():
    Gui.ActiveDocument.ActiveView.saveImage(SHOT, 1000, 800, "White")
    QtGui.QGuiApplication.primaryScreen().grabWindow(0).save(SHOT.replace(".png", "-window.png"))
    finish(0)


QtCore.QTimer.singleShot(0, run)
