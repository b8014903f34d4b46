"""Macro run by tests/test_gui_scheme.py in the FreeCAD GUI under Xvfb.

Imports the sample, builds the torso model, runs "Apply cutting scheme" answering its
scheme chooser (a task panel) with B (as a user would, after reading its description; OK on
"Scheme file..." with no file keeps the panel open), checks the coloured pieces, changes
them to A by double-clicking, saves a screenshot.
Settings come from the environment: MTM_SCAN, MTM_SHOT, MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import (activate_workbench, finish, last_command_error, later,  # noqa: E402
                         screenshot, start, state)

SCAN = os.environ["MTM_SCAN"]


def answer_chooser():
    """The chooser is a task panel: read it, pick B as a user would, press OK."""
    from MTMWorkbench.commands import options_panel

    panel = options_panel.active_panel
    form = panel.form
    schemes = form.findChild(QtGui.QListWidget, "MTM_Schemes")
    about = form.findChild(QtGui.QLabel, "MTM_SchemeAbout")
    state["panel"] = {"title": panel.title, "in_combo_view": bool(Gui.Control.activeDialog())}
    state["choices"] = [schemes.item(i).text() for i in range(schemes.count())]
    state["first"] = schemes.currentItem().text()
    preview = panel.preview
    graph = Gui.ActiveDocument.ActiveView.getSceneGraph()
    state["preview"] = {"first": len(preview.shown), "problem": preview.problem}
    schemes.setCurrentRow(state["choices"].index("Scheme file..."))
    state["preview"]["no_file"] = len(preview.shown)
    state["file_without_path"] = {"accepted": panel.accept(), "still_open": bool(Gui.Control.activeDialog()),
                                  "says": about.text()}
    schemes.setCurrentRow(state["choices"].index("B"))
    state["about_b"] = about.text()
    node = preview.node
    box = next(o for o in FreeCAD.ActiveDocument.Objects if o.Name.startswith("TorsoSurface"))
    from MTMWorkbench.cad.body_container import to_world, world_box

    world = world_box(box)
    world.enlarge(1.0)
    drawn = [to_world(preview.landmarks_obj, FreeCAD.Vector(*p)) for line in preview.shown for p in line]
    state["preview"].update(b=len(preview.shown), in_view=graph.findChild(node) >= 0,
                            on_torso=all(world.isInside(p) for p in drawn))
    state["picture"] = any(label.pixmap() is not None and not label.pixmap().isNull()
                           for label in form.findChildren(QtGui.QLabel))
    panel.accept()
    state["closed"] = not Gui.Control.activeDialog()
    state["preview"]["gone"] = preview.node is None and graph.findChild(node) < 0


def run():
    activate_workbench()
    from MTMWorkbench.commands.import_scan import import_scan_into_active_document

    FreeCAD.newDocument("Scheme")
    import_scan_into_active_document(SCAN)
    Gui.runCommand("MTM_TorsoModel")
    Gui.runCommand("MTM_ApplyScheme")
    answer_chooser()
    doc = FreeCAD.ActiveDocument
    pieces = [o for o in doc.Objects if hasattr(o, "PieceName")]
    state["pieces"] = {o.Label: o.SurfaceArea.Value for o in pieces}
    state["colours"] = sorted({tuple(round(c, 2) for c in o.ViewObject.ShapeColor[:3]) for o in pieces})
    state["undo"] = list(doc.UndoNames)
    state["command_error"] = last_command_error()
    state["visible"] = {o.Name: bool(o.ViewObject.Visibility) for o in doc.Objects
                        if o.Name.startswith(("TorsoSections", "TorsoSurface")) or hasattr(o, "PieceName")}
    change_to_a(doc)
    for o in doc.Objects:
        if o.Name.startswith(("ScanPoints", "TorsoSections", "TorsoSurface")):
            o.ViewObject.Visibility = False
    view = Gui.ActiveDocument.ActiveView
    view.viewFront()  # the Body container turns the subject to face FreeCAD's Front view
    Gui.SendMsgToActiveView("ViewFit")
    later(600, shoot)


def change_to_a(doc):
    """Double-click the Pattern pieces: the chooser starts at B; choosing A re-cuts them."""
    from MTMWorkbench.cad.pattern_pieces import PatternPieces

    parent = next(o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), PatternPieces))
    from MTMWorkbench.commands import options_panel

    seen = {}
    clicked = parent.ViewObject.Proxy.doubleClicked(parent.ViewObject)
    panel = options_panel.active_panel
    schemes = panel.form.findChild(QtGui.QListWidget, "MTM_Schemes")
    seen["first"] = schemes.currentItem().text()
    panel.choose("A")
    panel.accept()
    pieces = [o for o in doc.Objects if hasattr(o, "PieceName")]
    state["changed"] = dict(seen, clicked=clicked, scheme=parent.Scheme, pieces=sorted(p.PieceName for p in pieces),
                            invalid=[o.Label for o in doc.Objects if "Invalid" in o.State],
                            error=last_command_error(), undo=doc.UndoNames[0])


def shoot():
    screenshot("White")  # the rear view fitted in run
    finish(0)


start(run)
