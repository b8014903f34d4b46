"""Macro run by tests/test_gui.py inside the real FreeCAD GUI under Xvfb.

Activates the workbench, runs "Import body scan" as a user would (the file dialog is
answered by a timer), checks the document, saves a screenshot and exits with a status.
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


def run():
    note("event loop running")
    activate_workbench()
    FreeCAD.newDocument("GuiTest")
    answer_modal(QtGui.QFileDialog, answer_file_dialog)
    Gui.runCommand("MTM_ImportScan")  # blocks in the dialog until the timer answers it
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
