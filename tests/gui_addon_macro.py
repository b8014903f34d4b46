"""Macro run by tests/test_addon_install.py in the FreeCAD GUI under Xvfb, with the
workbench installed in the user's Mod folder only (no -M): it loads from there, its
commands are there, and a scan imports through its task panel. Settings: MTM_SCAN,
MTM_RESULT."""

import os
import sys

import FreeCAD
import FreeCADGui as Gui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import activate_workbench, finish, last_command_error, later, start, state  # noqa: E402


def run():
    import MTMWorkbench

    state["package"] = os.path.dirname(os.path.abspath(MTMWorkbench.__file__))
    activate_workbench()
    state["commands"] = sorted(c for c in Gui.listCommands() if c.startswith("MTM_"))
    from MTMWorkbench.commands.import_scan import open_import_panel

    FreeCAD.newDocument("Installed")
    open_import_panel(os.environ["MTM_SCAN"])
    later(200, wait_for_the_detection)


def wait_for_the_detection():
    from MTMWorkbench.commands import options_panel

    panel = options_panel.active_panel
    if panel.intro.text().endswith("reading..."):
        later(200, wait_for_the_detection)
        return
    panel.accept()
    sections = FreeCAD.ActiveDocument.getObject("TorsoSections")
    state["sections"] = sections.SectionCount if sections else 0
    state["command_error"] = last_command_error()
    finish(0)


start(run)
