"""GUI commands of MTM Workbench. Each one calls the same function a script would."""

import FreeCADGui as Gui

from commands.import_scan import ImportScanCommand

COMMAND_NAMES = ["MTM_ImportScan"]

Gui.addCommand("MTM_ImportScan", ImportScanCommand())
