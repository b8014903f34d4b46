"""GUI commands of MTM Workbench. Each one calls the same function a script would.

Imported as ``MTMWorkbench.commands`` (:mod:`MTMWorkbench.commands_package`), never as a
top-level ``commands``, which another addon on FreeCAD's one sys.path could also be; the
modules here import each other relatively.

Importing the package needs no GUI (``commands.common``, the commands' shared error path,
is tested without one); :func:`register` adds the commands to FreeCAD's GUI.
"""

#: The workbench's commands in toolbar and menu order (None: a separator).
COMMAND_NAMES = ["MTM_ImportScan", "MTM_TorsoModel", "MTM_EditLandmarks", "MTM_ApplyScheme",
                 "MTM_TriangulatePieces", "MTM_FlattenPieces", None, "MTM_RunPipeline"]
#: Commands of the menus only (the MTM menu's end and FreeCAD's Help menu).
HELP_COMMAND = "MTM_Help"
#: The context menu's (and a double-click's) command that edits an object's own options.
EDIT_COMMAND = "MTM_EditObject"


def register():
    """Add every command and the preferences page to FreeCAD's GUI; returns the toolbar's
    names ("Separator" between)."""
    import FreeCADGui as Gui

    from .apply_scheme import ApplySchemeCommand, ChangeSchemeCommand
    from .flatten import FlattenPiecesCommand
    from .help import HelpCommand
    from .import_scan import ImportScanCommand
    from .landmarks_panel import EditLandmarksCommand
    from .options_panel import EditObjectCommand
    from .run_pipeline import RunPipelineCommand
    from .torso_model import TorsoModelCommand
    from .triangulate import TriangulatePiecesCommand

    for name, command in (("MTM_ImportScan", ImportScanCommand()), ("MTM_TorsoModel", TorsoModelCommand()),
                          ("MTM_EditLandmarks", EditLandmarksCommand()), ("MTM_ApplyScheme", ApplySchemeCommand()),
                          ("MTM_TriangulatePieces", TriangulatePiecesCommand()),
                          ("MTM_FlattenPieces", FlattenPiecesCommand()), ("MTM_RunPipeline", RunPipelineCommand()),
                          (HELP_COMMAND, HelpCommand()), (EDIT_COMMAND, EditObjectCommand()),
                          ("MTM_ChangeScheme", ChangeSchemeCommand())):
        Gui.addCommand(name, command)
    from .preferences_page import PreferencesPage

    Gui.addPreferencePage(PreferencesPage, "MTM")
    return [name or "Separator" for name in COMMAND_NAMES]
