"""Macro run by tests/test_gui_flatten.py inside the real FreeCAD GUI under Xvfb.

Adds a sphere-cap and a cylinder-patch Mesh::Feature, selects them, runs "Flatten
pieces" as a user would, records the document and the view state, and saves a screenshot
of the strain colours from the top. Settings come from the environment: MTM_SHOT,
MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support and meshes (see gui_support)
from gui_support import (activate_workbench, finish, last_command_error, later, note, screenshot,  # noqa: E402
                         start, state)


def run():
    note("event loop running")
    from meshes import cylinder_patch, sphere_cap
    from MTMWorkbench.cad.piece_mesh import mesh_of

    activate_workbench()
    from MTMWorkbench.commands.flatten import FlattenPiecesCommand, flatten_pieces

    doc = FreeCAD.newDocument("FlattenGuiTest")
    state["active_without_selection"] = FlattenPiecesCommand().IsActive()  # greyed out
    flatten_pieces([])  # a script's call with nothing to flatten: one line in the report view
    state["empty_selection_error"] = last_command_error()
    for name, (vertices, triangles) in (("Cap", sphere_cap(100.0, 60.0, 16)),
                                        ("Cylinder", cylinder_patch(n_around=20, n_up=12))):
        doc.addObject("Mesh::Feature", name).Mesh = mesh_of(vertices, triangles)
    doc.recompute()
    doc.clearUndos()
    Gui.Selection.clearSelection()
    for name in ("Cap", "Cylinder"):
        Gui.Selection.addSelection(doc.getObject(name))
    state["active_with_selection"] = FlattenPiecesCommand().IsActive()
    Gui.runCommand("MTM_FlattenPieces")  # opens its task panel: OK as it comes
    from MTMWorkbench.commands import options_panel

    state["panel"] = options_panel.active_panel.title if options_panel.active_panel else None
    options_panel.active_panel.accept()
    state["command_error"] = last_command_error()
    state["undo"] = list(doc.UndoNames)
    from MTMWorkbench.cad.flat_piece import FlatPiece
    from MTMWorkbench.cad.strain_legend import StrainLegend

    pieces = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), FlatPiece)]
    scales = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), StrainLegend)]
    state["scales"] = [{"range": s.StrainRange, "x_min": s.Mesh.BoundBox.XMin,
                        "labels": [t.LabelText[0] for t in s.Labels], "colors": len(s.StrainColors)} for s in scales]
    state["pieces_x_max"] = max(p.Mesh.BoundBox.XMax for p in pieces)
    state["piece_range"] = max(p.StrainRange for p in pieces)
    state["pieces"] = [{"label": p.Label, "state": list(p.State), "flips": p.Flips,
                        "colors": len(p.StrainColors), "points": p.Mesh.CountPoints,
                        "coloring": p.ViewObject.Coloring,
                        "view_proxy": type(p.ViewObject.Proxy).__name__,
                        "display_mode": p.ViewObject.DisplayMode} for p in pieces]
    for name in ("Cap", "Cylinder"):
        doc.getObject(name).ViewObject.Visibility = False  # the shot shows the flat pieces
    for scale in scales:  # and their colours only
        scale.ViewObject.Visibility = False
        for text in scale.Labels:
            text.ViewObject.Visibility = False
    later(500, shoot)


def shoot():
    screenshot("Current", "Top")  # the white piece shows on the gradient
    finish(0)


start(run)
