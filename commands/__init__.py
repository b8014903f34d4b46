"""GUI commands of MTM Workbench. Each one calls the same function a script would."""

import FreeCADGui as Gui

from commands.apply_scheme import ApplySchemeCommand
from commands.flatten import FlattenPiecesCommand
from commands.import_scan import ImportScanCommand
from commands.landmarks_panel import EditLandmarksCommand
from commands.torso_model import TorsoModelCommand
from commands.triangulate import TriangulatePiecesCommand

COMMAND_NAMES = ["MTM_ImportScan", "MTM_TorsoModel", "MTM_EditLandmarks", "MTM_ApplyScheme",
                 "MTM_TriangulatePieces", "MTM_FlattenPieces"]

Gui.addCommand("MTM_ImportScan", ImportScanCommand())
Gui.addCommand("MTM_TorsoModel", TorsoModelCommand())
Gui.addCommand("MTM_EditLandmarks", EditLandmarksCommand())
Gui.addCommand("MTM_ApplyScheme", ApplySchemeCommand())
Gui.addCommand("MTM_TriangulatePieces", TriangulatePiecesCommand())
Gui.addCommand("MTM_FlattenPieces", FlattenPiecesCommand())
