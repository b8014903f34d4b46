"""Macro run by tests/test_gui_panels.py in the FreeCAD GUI under Xvfb.

The commands' task panels as a user meets them: Triangulate pieces and Flatten pieces open
their options first (Cancel leaves the document as it was, OK runs with what was set), a
double-click on a Piece mesh or a Flat piece opens its own options again, one panel at a
time, and the import's panel cancelled imports nothing. Settings: MTM_SCAN, MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import activate_workbench, finish, last_command_error, later, start, state  # noqa: E402

SCAN = os.environ["MTM_SCAN"]


def panel():
    from MTMWorkbench.commands import options_panel

    return options_panel.active_panel


def objects_of(doc, kind):
    return [o for o in doc.Objects if type(getattr(o, "Proxy", None)).__name__ == kind]


def double_click(obj):
    """What FreeCAD calls when the object is double-clicked in the tree."""
    return obj.ViewObject.Proxy.doubleClicked(obj.ViewObject)


def run():
    activate_workbench()
    import Part

    doc = FreeCAD.newDocument("Panels")
    patch = doc.addObject("Part::Feature", "Patch")
    patch.Shape = Part.makeCylinder(100.0, 150.0, FreeCAD.Vector(), FreeCAD.Vector(0, 0, 1), 90).Faces[0]
    doc.recompute()
    doc.clearUndos()
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(patch)

    Gui.runCommand("MTM_TriangulatePieces")
    state["triangulate_panel"] = {"title": panel().title, "fields": sorted(panel().fields)}
    panel().reject()  # Cancel
    state["after_cancel"] = {"meshes": len(objects_of(doc, "PieceMesh")), "undo": list(doc.UndoNames),
                             "panel": panel() is not None}

    Gui.runCommand("MTM_TriangulatePieces")
    panel().set("TargetEdgeLength", 20.0)
    panel().set("Sizing", "uniform")
    panel().accept()
    mesh = objects_of(doc, "PieceMesh")[0]
    state["mesh"] = {"edge": mesh.TargetEdgeLength.Value, "sizing": mesh.Sizing, "triangles": mesh.Triangles,
                     "error": last_command_error()}

    state["double_click"] = double_click(mesh)
    state["edit_panel"] = {"title": panel().title, "shown": panel().values()}
    Gui.runCommand("MTM_FlattenPieces")  # a second panel while one is open: refused, and said so
    state["second_panel"] = last_command_error()
    panel().reject()
    state["edit_cancelled"] = {"edge": mesh.TargetEdgeLength.Value, "triangles": mesh.Triangles}
    double_click(mesh)
    panel().set("TargetEdgeLength", 10.0)
    panel().accept()
    state["edited"] = {"edge": mesh.TargetEdgeLength.Value, "triangles": mesh.Triangles,
                       "undo": list(doc.UndoNames), "error": last_command_error()}

    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(mesh)
    Gui.runCommand("MTM_FlattenPieces")
    state["flatten_start"] = panel().values()
    panel().set("Method", "relax")
    panel().accept()
    flat = objects_of(doc, "FlatPiece")[0]
    state["flat"] = {"method": flat.Method, "flips": flat.Flips, "area_error": flat.AreaErrorPercent,
                     "error": last_command_error()}
    double_click(flat)
    panel().set("StrainRange", 5.0)
    panel().accept()
    state["flat_edited"] = {"range": flat.StrainRange, "undo": list(doc.UndoNames)}
    later(100, flatten_in_the_background)


def flatten_in_the_background():
    """Two large caps flattened in the worker: the window answers meanwhile (a timer fires
    during the work), Cancel undoes everything; run again to the end, the same pieces as a
    script's."""
    from MTMWorkbench.cad.flat_piece import make_flat_pieces
    from MTMWorkbench.cad.piece_mesh import mesh_of
    from MTMWorkbench.commands.flatten import flatten_pieces
    from meshes import sphere_cap

    doc = FreeCAD.ActiveDocument
    caps = []
    for name in ("BigCap", "OtherCap"):
        cap = doc.addObject("Mesh::Feature", name)
        cap.Mesh = mesh_of(*sphere_cap(100.0, 60.0, 90))
        caps.append(cap)
    doc.recompute()
    undo, flats = list(doc.UndoNames), len(objects_of(doc, "FlatPiece"))
    seen = cancel_progress_after(700)
    flatten_pieces(caps)
    state["background_cancel"] = dict(seen, error=last_command_error(), undo=list(doc.UndoNames) == undo,
                                      flats=len(objects_of(doc, "FlatPiece")) == flats)
    ticks = []
    timer = later_every(100, lambda: ticks.append(1))
    pieces = flatten_pieces(caps)
    timer.stop()
    script = make_flat_pieces(doc, caps[:1])[0]  # the same flattening on the GUI thread
    state["background_done"] = {"pieces": len(pieces or []), "ticks": len(ticks), "error": last_command_error(),
                                "undo": doc.UndoNames[0], "same": list(pieces[0].FlatPoints) == list(script.FlatPoints)}
    later(100, triangulate_in_the_background)


def triangulate_in_the_background():
    """A fine mesh of a large patch made in the worker: Cancel undoes everything; run again
    to the end, the window answers meanwhile and the mesh is a script's."""
    import Part

    from MTMWorkbench.cad.piece_mesh import make_piece_mesh
    from MTMWorkbench.commands.triangulate import triangulate

    doc = FreeCAD.ActiveDocument
    wide = doc.addObject("Part::Feature", "WidePatch")
    wide.Shape = Part.makeCylinder(150.0, 200.0, FreeCAD.Vector(), FreeCAD.Vector(0, 0, 1), 120).Faces[0]
    doc.recompute()
    undo, meshes = list(doc.UndoNames), len(objects_of(doc, "PieceMesh"))
    seen = cancel_progress_after(300)
    triangulate(doc, [wide], h=2.0, sizing="uniform")
    state["triangulate_cancel"] = dict(seen, error=last_command_error(), undo=list(doc.UndoNames) == undo,
                                       meshes=len(objects_of(doc, "PieceMesh")) == meshes)
    ticks = []
    timer = later_every(100, lambda: ticks.append(1))
    made = triangulate(doc, [wide], h=2.0, sizing="uniform")
    timer.stop()
    script = make_piece_mesh(doc, wide, h=2.0, sizing="uniform")  # the same mesh on the GUI thread
    script.recompute()
    state["triangulate_done"] = {
        "meshes": len(made or []), "ticks": len(ticks), "error": last_command_error(), "undo": doc.UndoNames[0],
        "triangles": made[0].Triangles if made else 0,
        "same": bool(made) and made[0].Mesh.Topology == script.Mesh.Topology}
    later(100, import_and_cancel)


def cancel_progress_after(milliseconds):
    """Press the worker's progress dialog's Cancel after ``milliseconds``; what it showed
    goes into the dict returned (``dialog``: it was on screen, ``text``: its label)."""
    from MTMWorkbench.commands import background

    seen = {}

    def look_then_cancel():
        dialog = background.active_dialog
        seen["dialog"] = dialog is not None and dialog.isVisible()
        seen["text"] = dialog.labelText() if dialog else None
        if dialog is not None:
            dialog.cancel()

    later(milliseconds, look_then_cancel)
    return seen


def later_every(milliseconds, step):
    from PySide import QtCore

    timer = QtCore.QTimer()
    timer.timeout.connect(step)
    timer.start(milliseconds)
    return timer


def import_and_cancel():
    from MTMWorkbench.commands.import_scan import open_import_panel

    documents, objects = sorted(FreeCAD.listDocuments()), len(FreeCAD.ActiveDocument.Objects)
    open_import_panel(SCAN)
    state["import_fields"] = sorted(panel().fields)
    panel().reject()
    QtGui_process()
    state["import_cancelled"] = {"documents": sorted(FreeCAD.listDocuments()) == documents,
                                 "objects": len(FreeCAD.ActiveDocument.Objects) == objects}
    # OK, then Cancel while the worker reads the scan: nothing is added
    from MTMWorkbench.commands import background

    seen = {}

    def cancel_the_reading():
        dialog = background.active_dialog
        seen["text"] = dialog.labelText() if dialog else None
        if dialog is not None:
            dialog.cancel()

    open_import_panel(SCAN)
    later(1500, cancel_the_reading)
    panel().accept()
    state["import_stopped"] = dict(seen, error=last_command_error(),
                                   objects=len(FreeCAD.ActiveDocument.Objects) == objects)
    finish(0)


def QtGui_process():  # noqa: N802 (reads as the Qt call it makes)
    from PySide import QtGui

    QtGui.QApplication.processEvents()


start(run)
