"""Macro run by tests/test_gui_chain.py in the FreeCAD GUI under Xvfb: the whole chain by hand.

Import body scan -> Torso surface and landmarks -> Apply cutting scheme B -> Triangulate
pieces -> Flatten pieces, each through the function its command calls (the scheme is
given, so Apply cutting scheme's chooser, the only modal dialog on the way, never opens).
Triangulate and Flatten get their objects from the commands' own selection helpers after
the pieces, then the meshes, are selected. Records every flat piece (with its triangles'
signed areas counted here, not by the flattener) and saves a screenshot from the top.
Settings come from the environment: MTM_SCAN, MTM_SHOT, MTM_RESULT.
"""

import os
import sys
import time

import FreeCAD
import FreeCADGui as Gui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import (activate_workbench, finish, last_command_error, later, note, screenshot,  # noqa: E402
                         start, state)

SCAN = os.environ["MTM_SCAN"]
state["seconds"] = {}


def step(name, work):
    """Run one stage of the chain; note it (the result file shows how far a hang got)."""
    started = time.perf_counter()
    result = work()
    state["seconds"][name] = time.perf_counter() - started
    state.setdefault("errors", {})[name] = last_command_error()
    note(name)
    return result


def select(objects):
    Gui.Selection.clearSelection()
    for obj in objects:
        Gui.Selection.addSelection(obj)


def flat_triangle_areas(flat):
    """Signed areas of a flat piece's triangles, mm2 (its mesh lies in z = 0)."""
    points, facets = flat.Mesh.Topology
    areas = []
    for a, b, c in facets:
        p, q, r = points[a], points[b], points[c]
        areas.append(0.5 * ((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x)))
    return areas


def run():
    from MTMWorkbench.commands.apply_scheme import apply_scheme_in_active_document
    from MTMWorkbench.commands.flatten import flatten_pieces, selected_meshes
    from MTMWorkbench.commands.import_scan import import_scan_into_active_document
    from MTMWorkbench.commands.torso_model import build_torso_model_in_active_document
    from MTMWorkbench.commands.triangulate import selected_part_objects, triangulate

    activate_workbench()
    doc = FreeCAD.newDocument("Chain")
    step("import", lambda: import_scan_into_active_document(SCAN))
    step("torso", build_torso_model_in_active_document)
    _parent, pieces = step("scheme", lambda: apply_scheme_in_active_document("B"))
    select(pieces)
    state["triangulate_active"] = Gui.isCommandActive("MTM_TriangulatePieces")
    meshes = step("triangulate", lambda: triangulate(doc, selected_part_objects()))
    select(meshes)
    flats = step("flatten", lambda: flatten_pieces(selected_meshes()))
    state["undo"] = list(doc.UndoNames)
    state["pieces"] = {p.Label: p.SurfaceArea.Value for p in pieces}
    state["meshes"] = {m.Label: {"triangles": m.Triangles, "min_angle": m.MinAngle.Value,
                                 "area_error": m.AreaError, "source": m.Source[0].Label} for m in meshes}
    state["flats"] = {}
    for flat in flats:
        areas = flat_triangle_areas(flat)
        z = [p.z for p in flat.Mesh.Points]
        state["flats"][flat.Label] = {
            "source": flat.Source.Label, "state": list(flat.State), "flips": flat.Flips,
            "area_error_pct": flat.AreaErrorPercent, "area_2d": flat.Area2D.Value, "area_3d": flat.Area3D.Value,
            "positive": sum(a > 0 for a in areas), "negative": sum(a < 0 for a in areas),
            "signed_area": sum(areas), "z_range": [min(z), max(z)], "colors": len(flat.StrainColors),
            "points": flat.Mesh.CountPoints, "coloring": flat.ViewObject.Coloring}
    for obj in doc.Objects:
        obj.ViewObject.Visibility = obj in flats  # the shot shows the flat pieces' strain colours
    later(500, shoot)


def shoot():
    screenshot("Current", "Top")  # near-white pieces on the blue-grey gradient
    finish(0)


start(run)
