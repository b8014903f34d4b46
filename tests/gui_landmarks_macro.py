"""Macro run by tests/test_gui_landmarks.py inside the FreeCAD GUI under Xvfb.

Imports the sample, runs "Torso surface and landmarks", opens "Edit landmarks", picks a
new place for BP on the torso through the 3D view (the same path a mouse click takes),
checks that the princess line moved, saves a screenshot and exits with a status.
Settings come from the environment: MTM_SCAN, MTM_SHOT, MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import activate_workbench, finish, later, screenshot, start, state  # noqa: E402

SCAN = os.environ["MTM_SCAN"]


def run():
    activate_workbench()
    from MTMWorkbench.commands.import_scan import import_scan_into_active_document

    from MTMWorkbench.commands.landmarks_panel import EditLandmarksCommand

    FreeCAD.newDocument("Landmarks")
    import_scan_into_active_document(SCAN)
    state["edit_active_before"] = EditLandmarksCommand().IsActive()  # no landmarks yet: greyed out
    Gui.runCommand("MTM_TorsoModel")
    state["edit_active_after"] = EditLandmarksCommand().IsActive()
    doc = FreeCAD.ActiveDocument
    lines = {o.LineName: o for o in doc.Objects if hasattr(o, "LineName")}
    state["lines"] = len(lines)
    state["before"] = lines["P1-P2"].Length.Value
    state["shoulder_before"] = lines["SNP-SP"].Length.Value
    state["undo"] = list(doc.UndoNames)
    view = Gui.ActiveDocument.ActiveView
    view.viewFront()
    Gui.SendMsgToActiveView("ViewFit")
    later(800, pick)


def pick():
    import MTMWorkbench.commands.landmarks_panel as panel_module

    doc = FreeCAD.ActiveDocument
    (landmarks,) = [o for o in doc.Objects if o.Label == "Landmarks"]
    # double-clicking Landmarks in the tree opens Edit landmarks (not the Transform panel)
    state["double_click"] = landmarks.ViewObject.Proxy.doubleClicked(landmarks.ViewObject)
    panel = panel_module.active_panel
    state["panel_open"] = panel is not None and Gui.Control.activeDialog() and panel.landmarks == landmarks
    points = dict(zip(landmarks.Names, landmarks.Points))
    from MTMWorkbench.cad.body_container import to_world

    target = points["BP"] + FreeCAD.Vector(0, 0, 30)  # 3 cm up the bust, seen from the front
    # the landmarks are body-frame points; the view shows them turned with their Body container
    state["body_turned"] = (to_world(landmarks, FreeCAD.Vector(1, 0, 0)) - FreeCAD.Vector(-1, 0, 0)).Length < 1e-9
    position = Gui.ActiveDocument.ActiveView.getPointOnScreen(to_world(landmarks, target))
    panel.select("BP")
    panel.pick_button.setChecked(True)
    state["picked"] = panel.pick_at(position)
    state["status"] = panel.status.text()
    lines = {o.LineName: o for o in doc.Objects if hasattr(o, "LineName")}
    state["after"] = lines["P1-P2"].Length.Value
    state["shoulder_after"] = lines["SNP-SP"].Length.Value
    moved = dict(zip(landmarks.Names, landmarks.Points))["BP"]
    state["bp_rise"] = moved.z - points["BP"].z
    state["bp_forward"] = moved.y - points["BP"].y  # the front of the bust, which the Front view shows
    state["given"] = sorted(dict(landmarks.Given))
    state["undo"] = list(doc.UndoNames)
    selected = Gui.Selection.getSelectionEx()
    state["highlighted"] = [(s.ObjectName, list(s.SubElementNames)) for s in selected]
    state["bp_vertex"] = f"Vertex{list(landmarks.Names).index('BP') + 1}"
    state["landmarks_name"] = landmarks.Name
    provider = landmarks.ViewObject.Proxy
    state["labels"] = provider.label_texts()
    state["names"] = list(landmarks.Names)
    bp_label = provider.labels.getChild(2 + list(landmarks.Names).index("BP")).getChild(0)
    state["bp_label_off"] = (FreeCAD.Vector(*bp_label.translation.getValue().getValue()) - moved).Length
    landmarks.ViewObject.ShowLabels = False
    state["labels_hidden"] = provider.switch.whichChild.getValue() == -1
    landmarks.ViewObject.ShowLabels = True
    screenshot("White")  # the front view fitted before the pick
    doc.undo()
    later(300, lambda: after_undo(panel, points["BP"]))


def after_undo(panel, bp_before):
    row = next(r for r in range(panel.table.rowCount()) if panel.table.item(r, 0).text() == "BP")
    state["table_z_after_undo"] = float(panel.table.item(row, 3).text())
    state["bp_z_before"] = bp_before.z
    state["set_by_after_undo"] = panel.table.item(row, 4).text()
    # a point picked in the 3D view selects its row
    names = list(panel.landmarks.Names)
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(panel.doc.Name, panel.landmarks.Name, f"Vertex{names.index('SNP') + 1}")
    QtGui.QApplication.processEvents()
    state["row_of_picked_point"] = panel.selected_name()
    failing_picks(panel)
    finish(0)


def failing_picks(panel):
    """A click beside the torso, and a move the lines cannot follow (SXP above the
    shoulder point): each says why in the panel, and the landmarks stay as they were."""
    doc, landmarks = panel.doc, panel.landmarks
    panel.select("SXP")
    state["miss"] = {"picked": panel.pick_at((3, 3)), "status": panel.status.text()}  # the window's corner
    points = dict(zip(landmarks.Names, landmarks.Points))
    undo = list(doc.UndoNames)
    sp = points["SP"]
    panel.move("SXP", (sp.x, sp.y, sp.z + 80.0))
    after = dict(zip(landmarks.Names, landmarks.Points))
    state["broken_move"] = {"status": panel.status.text(), "undo": list(doc.UndoNames) == undo,
                            "sxp_kept": (after["SXP"] - points["SXP"]).Length < 1e-9,
                            "given": sorted(dict(landmarks.Given)),
                            "invalid": [o.Label for o in doc.Objects if "Invalid" in o.State]}


start(run)
