"""Command "MTM Workbench help": the user guide (README.md, then docs/) in the desktop's viewer."""

import os

import FreeCAD

from . import common
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon

TITLE = "MTM Workbench help"


def guide_path():
    """The workbench's README.md (the user guide; docs/ holds the details it links to)."""
    import MTMWorkbench

    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(MTMWorkbench.__file__))), "README.md")


def open_guide():
    """Open the guide with the desktop's viewer for Markdown files; True if one took it."""
    from PySide import QtCore, QtGui

    path = guide_path()
    if not os.path.isfile(path):
        common.report_problem(TITLE, f"the guide {path} is missing (a broken install?)")
        return False
    if not QtGui.QDesktopServices.openUrl(QtCore.QUrl.fromLocalFile(path)):
        common.report_problem(TITLE, f"no program on this desktop opens {path}: open it in a text editor")
        return False
    FreeCAD.Console.PrintMessage(f"{TITLE}: {path}\n")
    return True


class HelpCommand:
    def GetResources(self):
        return {"Pixmap": icon("MTMWorkbench.svg"), "MenuText": QT_TRANSLATE_NOOP("MTM_Help", "MTM Workbench help"),
                "ToolTip": QT_TRANSLATE_NOOP("MTM_Help", "Open the MTM Workbench user guide (README.md)"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_Help",
                    "Opens the user guide: the pipeline from scan to pattern, every command, the command line, the "
                    "files written, and where each default comes from")}

    def IsActive(self):
        return True

    def Activated(self):
        open_guide()
