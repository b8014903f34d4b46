"""Command "Import body scan": file dialog, then Scan points + Torso sections objects."""

import os

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import run_in_transaction
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon

SCAN_FILTER = "Body scans (*.wrl *.wrl.gz *.vrml *.ply *.obj *.stl *.xyz *.asc *.txt);;All files (*)"


TITLE = "Import body scan"
#: What the import panel offers for the file's unit and axes besides the detected ones.
DETECTED = "detected"


def import_options():
    """The import panel's options: the file's unit, up and front axes (detected unless
    given) and the sections' spacing and samples."""
    from MTMWorkbench.cad.preferences import Preference
    from MTMWorkbench.core.frame import AXIS_NAMES, UNIT_SCALE
    from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM

    axes = (DETECTED,) + tuple(AXIS_NAMES)
    return (
        Preference("unit", "choice", DETECTED, "Unit", "The file's length unit; detected from the stature",
                   choices=(DETECTED,) + tuple(sorted(UNIT_SCALE))),
        Preference("up", "choice", DETECTED, "Up axis", "The file axis pointing up; detected from the body's "
                   "long axis", choices=axes),
        Preference("front", "choice", DETECTED, "Front axis", "The file axis the subject faces; detected from "
                   "the feet", choices=axes),
        Preference("spacing", "float", SECTION_SPACING_MM, "Section spacing",
                   "Distance between the torso's horizontal sections", unit="mm", range=(2.0, 50.0)),
        Preference("samples", "int", SECTION_SAMPLES, "Samples per section",
                   "Points each section is re-sampled at (even)", range=(8, 1024)),
    )


def import_scan_into_active_document(path, unit=None, up=None, front=None, spacing=None, samples=None):
    """What the command does once a file is chosen (``unit``, ``up``, ``front``: None or
    "detected" to detect them; spacing (mm) and samples: the defaults when None); returns
    the two new objects or None."""
    from MTMWorkbench.cad.import_scan import import_scan
    from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM

    given = {k: (None if v == DETECTED else v) for k, v in (("unit", unit), ("up", up), ("front", front))}
    spacing = SECTION_SPACING_MM if spacing is None else spacing
    samples = SECTION_SAMPLES if samples is None else samples
    from MTMWorkbench.cad.import_scan import prepare_import

    from .background import run_jobs

    doc = FreeCAD.ActiveDocument
    own = doc is None  # a document of its own, closed again if the scan cannot be read
    doc = doc or FreeCAD.newDocument("BodyScan")

    def work():
        # reading, cleaning and the sections in a worker (the window stays live, Cancel
        # works); the objects are made here, on the GUI thread, from what it prepared
        prepared, = run_jobs(TITLE, [(f"reading {os.path.basename(path)}",
                                      lambda: prepare_import(path, spacing=spacing, samples=samples, **given))])
        return import_scan(path, doc=doc, spacing=spacing, samples=samples, prepared=prepared, **given)

    result = run_in_transaction(doc, TITLE, work)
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
            open_import_panel(path)


def open_import_panel(path):
    """The import's task panel for ``path``: what was detected (read in a thread, so the
    window stays live) beside the overrides; OK imports."""
    from .options_panel import OptionsPanel, show_panel

    def run(values):
        common.run_recorded(__name__, f"import_scan_into_active_document({path!r}, " +
                            ", ".join(f"{k}={v!r}" for k, v in values.items()) + ")")

    panel = OptionsPanel("Import body scan", import_options(), {}, run, intro=f"{os.path.basename(path)}: reading...",
                         icon_path=icon("ImportScan.svg"))
    if show_panel(panel):
        panel.detection = Detection(panel, path)  # kept with the panel while it reads
        panel.detection.start()
    return panel


class Detection:
    """What ``info`` finds in a file (unit, axes, stature, points), read in a worker thread
    and written into the panel's introduction when done (the scan's objects are made on OK,
    on the GUI thread)."""

    def __init__(self, panel, path):
        self.panel, self.path = panel, path
        self.result = None

    def start(self):
        import threading

        from PySide import QtCore

        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()
        self.timer = QtCore.QTimer()
        self.timer.timeout.connect(self._poll)
        self.timer.start(100)

    def _read(self):
        from MTMWorkbench.cli.info import scan_info

        try:
            self.result = describe_detection(scan_info(self.path))
        except Exception as exc:  # shown in the panel: the import itself reports it on OK
            self.result = f"cannot read it: {exc}"

    def _poll(self):
        if self.thread.is_alive():
            return
        self.timer.stop()
        try:
            self.panel.intro.setText(f"{os.path.basename(self.path)}: {self.result}")
        except RuntimeError:  # the panel was closed meanwhile
            pass


def describe_detection(info):
    """One paragraph of what was detected in a scan (``scan_info``'s dict)."""
    text = f"{info['points']} points" + (f", {info['faces']} faces" if info["faces"] else "")
    if not info["body_found"]:
        return text + ". " + " ".join(info["warnings"])
    return (f"{text}; detected: unit {info['unit_detected']}, up {info['up_axis_detected']}, front "
            f"{info['front_axis_detected']}, stature {info['stature_mm']:.0f} mm"
            + (f"; {info['outliers']} outliers to remove" if info["outliers"] else "") + ".")
