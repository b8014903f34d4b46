"""Macro run by tests/test_gui.py inside the real FreeCAD GUI under Xvfb.

Activates the workbench, imports a broken file (no document open), then runs "Import body
scan" as a user would (the file dialog is answered by a timer), checks the document, saves a
screenshot and exits with a status.
Settings come from the environment: MTM_SCAN, MTM_SHOT, MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import (activate_workbench, answer_modal, finish, last_command_error, later, note,  # noqa: E402
                         screenshot, start, state)

SCAN = os.environ["MTM_SCAN"]


def answer_file_dialog(dialog):
    note("file dialog answered")
    dialog.setDirectory(os.path.dirname(SCAN))
    dialog.selectFile(os.path.basename(SCAN))
    line_edit = dialog.findChild(QtGui.QLineEdit)
    if line_edit is not None:
        line_edit.setText(os.path.basename(SCAN))
    later(300, dialog.accept)


def import_a_broken_file():
    """With no document open: the failure is a message box and a report view line, and the
    document the import made for the scan is closed again."""
    from MTMWorkbench.commands import common
    from MTMWorkbench.commands.import_scan import import_scan_into_active_document

    broken = os.path.join(os.environ["HOME"], "broken_scan_points.wrl")
    with open(broken, "w") as handle:
        handle.write("#VRML V2.0 utf8\nShape { geometry PointSet { coord Coordinate { point [ 1 2 ] } } }\n")
    import_scan_into_active_document(broken)
    box = common.last_message_box
    state["broken"] = {"documents": sorted(FreeCAD.listDocuments()), "error": last_command_error(),
                       "box": box.text() if box is not None else None,
                       "box_visible": box is not None and box.isVisible(),
                       "box_modal": box is not None and box.isModal()}
    if box is not None:
        box.close()


def run():
    note("event loop running")
    activate_workbench()
    import_a_broken_file()
    FreeCAD.newDocument("GuiTest")
    answer_modal(QtGui.QFileDialog, answer_file_dialog)
    Gui.runCommand("MTM_ImportScan")  # blocks in the dialog until the timer answers it
    later(100, wait_for_the_detection)


def wait_for_the_detection():
    """The import's task panel reads the file in a thread; OK once it says what it found."""
    from MTMWorkbench.commands import options_panel

    panel = options_panel.active_panel
    if panel is not None and panel.intro.text().endswith("reading..."):
        state["waited"] = state.get("waited", 0) + 1
        later(200, wait_for_the_detection)
        return
    state["detected"] = panel.intro.text() if panel else None
    panel.accept()
    doc = FreeCAD.ActiveDocument
    sections = doc.getObject("TorsoSections")
    state["objects"] = [o.Name for o in doc.Objects]
    state["sections"] = sections.SectionCount if sections else 0
    state["undo"] = list(doc.UndoNames)
    state["command_error"] = last_command_error()
    later(500, shoot)


def shoot():
    screenshot("White", "Front")
    finish(0)


start(run)
