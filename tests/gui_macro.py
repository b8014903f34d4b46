"""Macro run by tests/test_gui.py inside the real FreeCAD GUI under Xvfb.

Activates the workbench, runs "Import body scan" as a user would (the file dialog is
answered by a timer), checks the document, saves a screenshot and exits with a status.
Settings come from the environment: MTM_SCAN, MTM_SHOT, MTM_RESULT.
"""

import json
import os
import traceback

import FreeCAD
import FreeCADGui as Gui
from PySide import QtCore, QtGui

import faulthandler

SCAN = os.environ["MTM_SCAN"]
SHOT = os.environ["MTM_SHOT"]
RESULT = os.environ["MTM_RESULT"]
state = {"steps": []}
_hang_log = open(RESULT + ".hang", "w")
faulthandler.dump_traceback_later(float(os.environ.get("MTM_HANG_AFTER", "150")), exit=True, file=_hang_log)


def finish(code):
    with open(RESULT, "w") as handle:
        json.dump(state, handle)
    os._exit(code)


def note(step):
    state["steps"].append(step)
    with open(RESULT, "w") as handle:
        json.dump(state, handle)


def answer_file_dialog():
    dialog = QtGui.QApplication.activeModalWidget()
    if isinstance(dialog, QtGui.QFileDialog):
        note("file dialog answered")
        dialog.setDirectory(os.path.dirname(SCAN))
        dialog.selectFile(os.path.basename(SCAN))
        line_edit = dialog.findChild(QtGui.QLineEdit)
        if line_edit is not None:
            line_edit.setText(os.path.basename(SCAN))
        QtCore.QTimer.singleShot(300, dialog.accept)
    else:
        state["waited"] = state.get("waited", 0) + 1
        QtCore.QTimer.singleShot(200, answer_file_dialog)


def run():
    note("event loop running")
    try:
        Gui.activateWorkbench("MTMWorkbenchGui")
        state["workbench"] = Gui.activeWorkbench().name()
        FreeCAD.newDocument("GuiTest")
        QtCore.QTimer.singleShot(300, answer_file_dialog)
        Gui.runCommand("MTM_ImportScan")  # blocks in the dialog until the timer answers it
        doc = FreeCAD.ActiveDocument
        sections = doc.getObject("TorsoSections")
        state["objects"] = [o.Name for o in doc.Objects]
        state["sections"] = sections.SectionCount if sections else 0
        state["undo"] = list(doc.UndoNames)
        import commands.common

        state["command_error"] = commands.common.last_error
        QtCore.QTimer.singleShot(500, shoot)
    except Exception:
        state["error"] = traceback.format_exc()
        finish(1)


def shoot():
    try:
        view = Gui.ActiveDocument.ActiveView
        view.viewFront()
        Gui.SendMsgToActiveView("ViewFit")
        QtGui.QApplication.processEvents()
        view.saveImage(SHOT, 1000, 800, "White")
        window = QtGui.QGuiApplication.primaryScreen().grabWindow(0)
        window.save(SHOT.replace(".png", "-window.png"))
        state["shot"] = os.path.exists(SHOT)
        finish(0)
    except Exception:
        state["error"] = traceback.format_exc()
        finish(1)


QtCore.QTimer.singleShot(0, run)
