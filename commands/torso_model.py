"""Command "Torso surface and landmarks": surface, landmarks and feature lines of a scan."""

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import Progress, report_problem, run_in_transaction
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon
from MTMWorkbench.cad import precomputed
from MTMWorkbench.errors import MTMError

TITLE = "Torso surface and landmarks"


def sections_object(doc):
    """The Torso sections object to build on: the selected one, else the document's only one."""
    selected = [o for o in Gui.Selection.getSelection()
                if getattr(o, "Proxy", None).__class__.__name__ == "TorsoSections"]
    candidates = selected or [o for o in doc.Objects if getattr(o, "Proxy", None).__class__.__name__ == "TorsoSections"]
    if len(candidates) != 1:
        raise MTMError(doc.Label, "select one Torso sections object (import a body scan first)")
    return candidates[0]


def build_torso_model_in_active_document():
    from MTMWorkbench.cad.import_scan import add_torso_model

    doc = FreeCAD.ActiveDocument
    if doc is None:
        report_problem(TITLE, "no document open")
        return None
    from .background import run_jobs

    def work():
        try:
            return add_torso_model(doc, sections_object(doc), run_jobs=lambda jobs: run_jobs(TITLE, jobs))
        except BaseException:
            precomputed.discard()
            raise

    with Progress("Torso surface, landmarks and feature lines", 3):
        result = run_in_transaction(doc, TITLE, work)
    if result is not None:
        surface, landmarks, lines = result
        common.hide(surface.Sections)  # the surface runs through them
        FreeCAD.Console.PrintMessage(
            f"Torso surface {surface.HalfArea.Value / 100.0:.1f} cm2 (half), {len(landmarks.Names)} landmarks, "
            f"{len(lines)} feature lines; scan median distance {surface.MedianDistance.Value:.2f} mm\n")
    return result


class TorsoModelCommand:
    def GetResources(self):
        return {"Pixmap": icon("TorsoSurface.svg"),
                "MenuText": QT_TRANSLATE_NOOP("MTM_TorsoModel", "Torso surface and landmarks"),
                "ToolTip": QT_TRANSLATE_NOOP(
                    "MTM_TorsoModel",
                    "Skin the torso sections, find the landmarks and cut the feature lines"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_TorsoModel",
                    "Fits one B-spline surface through the torso sections (the half torso), finds SNP, SP, FNP, BNP, "
                    "SXP, the waist and bust points and cuts the feature lines between them")}

    def IsActive(self):
        # greyed out until there are sections to skin
        doc = FreeCAD.ActiveDocument
        return doc is not None and any(getattr(o, "Proxy", None).__class__.__name__ == "TorsoSections"
                                       for o in doc.Objects)

    def Activated(self):
        common.run_recorded(__name__, "build_torso_model_in_active_document()")
