"""Command "Import body scan": file dialog, then Scan points + Torso sections objects."""

import os

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import Progress, run_in_transaction
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon

SCAN_FILTER = "Body scans (*.wrl *.wrl.gz *.vrml *.ply *.obj *.stl *.xyz *.asc *.txt);;All files (*)"


def import_scan_into_active_document(path):
    """What the command does once a file is chosen; returns the two new objects or None."""
    from MTMWorkbench.cad.import_scan import import_scan

    doc = FreeCAD.ActiveDocument
    own = doc is None  # a document of its own, closed again if the scan cannot be read
    doc = doc or FreeCAD.newDocument("BodyScan")
    with Progress(f"Importing {os.path.basename(path)}", 2):
        result = run_in_transaction(doc, "Import body scan", lambda: import_scan(path, doc=doc))
    if result is None and own and doc.Name in FreeCAD.listDocuments():
        FreeCAD.closeDocument(doc.Name)
    if result is not None:
        points, sections = result
        FreeCAD.Console.PrintMessage(
            f"Imported {path}: {len(points.Points.Points)} points, {sections.SectionCount} sections, "
            f"bust {sections.BustGirth.Value:.1f} mm, waist {sections.WaistGirth.Value:.1f} mm, "
            f"hip {sections.HipGirth.Value:.1f} mm\n"
        )
        if Gui.ActiveDocument is not None:
            Gui.ActiveDocument.ActiveView.viewIsometric()
            Gui.SendMsgToActiveView("ViewFit")
    return result


class ImportScanCommand:
    def GetResources(self):
        return {
            "Pixmap": icon("ImportScan.svg"),
            "MenuText": QT_TRANSLATE_NOOP("MTM_ImportScan", "Import body scan"),
            "ToolTip": QT_TRANSLATE_NOOP(
                "MTM_ImportScan",
                "Read a body scan (VRML, PLY, OBJ, STL, XYZ) and cut its torso sections"),
            "WhatsThis": QT_TRANSLATE_NOOP(
                "MTM_ImportScan",
                "Reads a body scan, detects its unit and up axis, removes outliers, head, arms and legs, and cuts the"
                " torso into horizontal sections (a new document: Scan points, Torso sections)"),
        }

    def IsActive(self):
        return True

    def Activated(self):
        from PySide import QtGui

        path, _ = QtGui.QFileDialog.getOpenFileName(Gui.getMainWindow(), "Import body scan", "", SCAN_FILTER)
        if path:
            common.run_recorded(__name__, f"import_scan_into_active_document({path!r})")
