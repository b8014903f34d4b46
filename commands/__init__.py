"""GUI commands of MTM Workbench. Each one calls the same function a script would."""

import FreeCADGui as Gui

from commands.import_scan import ImportScanCommand
from commands.triangulate import TriangulatePiecesCommand

COMMAND_NAMES = ["MTM_ImportScan", "MTM_TriangulatePieces"]

Gui.addCommand("MTM_ImportScan", ImportScanCommand())
Gui.addCommand("MTM_TriangulatePieces", TriangulatePiecesCommand())
