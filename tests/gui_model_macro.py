"""Macro run by tests/test_gui_model.py inside the real FreeCAD GUI under Xvfb.

Opens a ``run``'s model.FCStd (MTM_MODEL) as a user would (File > Open), records what the
document holds and shows (objects, view providers, visibility, placements, strain colours,
the modified flag) and screenshots it; then saves it from the GUI (MTM_SAVED), closes it,
opens that copy and records the same again with a second screenshot. Settings come from the
environment: MTM_MODEL, MTM_SAVED, MTM_SHOT, MTM_RESULT.
"""

import os
import sys

import FreeCAD
import FreeCADGui as Gui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see gui_support)
from gui_support import activate_workbench, finish, later, note, screenshot, start, state  # noqa: E402


def box(obj):
    """In the document's frame (the body's objects are turned with their Body container)."""
    from MTMWorkbench.cad.body_container import world_box

    if not (obj.isDerivedFrom("Mesh::Feature") or obj.isDerivedFrom("Points::Feature") or (
            obj.TypeId != "App::Part" and getattr(obj, "Shape", None) is not None and not obj.Shape.isNull())):
        return None
    b = world_box(obj)  # a B-spline face's own BoundBox holds its control points: its tight one
    return [b.XMin, b.YMin, b.ZMin, b.XMax, b.YMax, b.ZMax]


def record(doc):
    """What a reader of the opened model meets, as plain values."""
    objects = []
    for obj in doc.Objects:
        view = obj.ViewObject
        objects.append({
            "name": obj.Name, "label": obj.Label, "type": obj.TypeId,
            "proxy": type(getattr(obj, "Proxy", None)).__name__,
            "view_proxy": type(getattr(view, "Proxy", None)).__name__,
            "icon": getattr(getattr(view, "Proxy", None), "getIcon", lambda: "")(),
            "visible": bool(view.Visibility),
            "coloring": bool(getattr(view, "Coloring", False)),
            "colors": len(getattr(obj, "StrainColors", [])),
            "points": obj.Mesh.CountPoints if hasattr(obj, "Mesh") else 0,
            "box": box(obj),
            "invalid": "Invalid" in obj.State,
        })
    return {"objects": objects, "modified": Gui.getDocument(doc.Name).Modified, "label": doc.Label}


def run():
    note("event loop running")
    activate_workbench()
    doc = FreeCAD.openDocument(os.environ["MTM_MODEL"])
    Gui.SendMsgToActiveView("ViewFit")
    later(500, lambda: first(doc))


def first(doc):
    state["run_model"] = record(doc)
    screenshot("Current", "Top")
    note("run model recorded")
    doc.saveAs(os.environ["MTM_SAVED"])
    FreeCAD.closeDocument(doc.Name)
    saved = FreeCAD.openDocument(os.environ["MTM_SAVED"])
    Gui.SendMsgToActiveView("ViewFit")
    later(500, lambda: second(saved))


def second(doc):
    state["saved_model"] = record(doc)
    shot = os.environ["MTM_SHOT"]
    os.environ["MTM_SHOT"] = shot.replace(".png", "-saved.png")
    screenshot("Current", "Top")
    os.environ["MTM_SHOT"] = shot
    finish(0)


start(run)
