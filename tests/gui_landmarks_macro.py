"""Macro run by tests/test_gui_landmarks.py inside the FreeCAD GUI under Xvfb.

Imports the sample, runs "Torso surface and landmarks", opens "Edit landmarks", picks a
new place for BP on the torso through the 3D view (the same path a mouse click takes),
checks that the princess line moved, saves a screenshot and exits with a status.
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


def fail():
    state["error"] = traceback.format_exc()
    finish(1)


def run():
    try:
        Gui.activateWorkbench("MTMWorkbenchGui")
        from commands.import_scan import import_scan_into_active_document

        FreeCAD.newDocument("Landmarks")
        import_scan_into_active_document(SCAN)
        Gui.runCommand("MTM_TorsoModel")
        doc = FreeCAD.ActiveDocument
        lines = {o.LineName: o for o in doc.Objects if hasattr(o, "LineName")}
        state["lines"] = len(lines)
        state["before"] = lines["P1-P2"].Length.Value
        state["shoulder_before"] = lines["SNP-SP"].Length.Value
        state["undo"] = list(doc.UndoNames)
        view = Gui.ActiveDocument.ActiveView
        view.viewFront()
        Gui.SendMsgToActiveView("ViewFit")
        QtCore.QTimer.singleShot(800, pick)
    except Exception:
        fail()


def pick():
    try:
        import commands.landmarks_panel as panel_module

        Gui.runCommand("MTM_EditLandmarks")
        panel = panel_module.active_panel
        doc = FreeCAD.ActiveDocument
        landmarks = panel.landmarks
        points = dict(zip(landmarks.Names, landmarks.Points))
        target = points["BP"] + FreeCAD.Vector(0, 0, 30)  # 3 cm up the bust, seen from the front
        view = Gui.ActiveDocument.ActiveView
        position = view.getPointOnScreen(target)
        panel.select("BP")
        panel.pick_button.setChecked(True)
        state["picked"] = panel.pick_at(position)
        state["status"] = panel.status.text()
        lines = {o.LineName: o for o in doc.Objects if hasattr(o, "LineName")}
        state["after"] = lines["P1-P2"].Length.Value
        state["shoulder_after"] = lines["SNP-SP"].Length.Value
        moved = dict(zip(landmarks.Names, landmarks.Points))["BP"]
        state["bp_rise"] = moved.z - points["BP"].z
        state["given"] = sorted(dict(landmarks.Given))
        state["undo"] = list(doc.UndoNames)
        QtGui.QApplication.processEvents()
        view.saveImage(SHOT, 1000, 800, "White")
        QtGui.QGuiApplication.primaryScreen().grabWindow(0).save(SHOT.replace(".png", "-window.png"))
        finish(0)
    except Exception:
        fail()


QtCore.QTimer.singleShot(0, run)
