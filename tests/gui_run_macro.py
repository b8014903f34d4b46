"""Macro run by tests/test_gui_run.py in the FreeCAD GUI under Xvfb.

Imports the sample into a document of its own, runs "Run the whole pipeline" as a user
would (the command's dialog is opened without a nested event loop, so the macro fills it
in and presses OK), records the files, the opened model and the untouched scan document,
and saves a screenshot of the model. A failing run (a missing scan) is tried first.
Settings come from the environment: MTM_SCAN, MTM_OUT, MTM_SHOT, MTM_RESULT.
"""

import os
import sys
import time

import FreeCAD
import FreeCADGui as Gui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import (activate_workbench, finish, last_command_error, later, note, screenshot,  # noqa: E402
                         start, state)

SCAN = os.environ["MTM_SCAN"]
run_pipeline = None  # MTMWorkbench.commands.run_pipeline, once the workbench is active
OUT = os.environ["MTM_OUT"]


def document_state(doc):
    return {"objects": [o.Name for o in doc.Objects], "undo": list(doc.UndoNames),
            "modified": Gui.getDocument(doc.Name).Modified}


def ok_button(dialog):
    box = dialog.form.findChild(QtGui.QDialogButtonBox)
    return box.button(QtGui.QDialogButtonBox.Ok)


def run():
    note("event loop running")
    from MTMWorkbench.commands.import_scan import import_scan_into_active_document

    activate_workbench()
    toolbar = Gui.getMainWindow().findChild(QtGui.QToolBar, "MTM")
    state["toolbar"] = [a.text() for a in toolbar.actions()] if toolbar else []
    global run_pipeline
    import MTMWorkbench.commands.run_pipeline as run_pipeline

    scan_doc = FreeCAD.newDocument("ScanDoc")
    import_scan_into_active_document(SCAN)
    state["scan_doc_before"] = document_state(scan_doc)

    # A failing run: one line in the report view, nothing written, and the document active
    # before it active after it (with another document open that could take its place).
    FreeCAD.newDocument("OtherDoc")
    FreeCAD.setActiveDocument(scan_doc.Name)
    bad_out = os.path.join(OUT, "bad")
    run_pipeline.run_pipeline_command(os.path.join(OUT, "no-such-scan.wrl"), bad_out, "A", 10.0)
    state["missing_scan_error"] = last_command_error()
    state["bad_out"] = sorted(os.listdir(bad_out)) if os.path.isdir(bad_out) else None
    state["active_after_failure"] = [FreeCAD.ActiveDocument.Name, Gui.ActiveDocument.Document.Name]
    note("failing run done")
    cancelled_out = os.path.join(OUT, "cancelled")
    doomed = run_pipeline.start_background_run(SCAN, cancelled_out, schemes="A")
    cancel_when_writing(doomed, lambda: wait_for(doomed, lambda: after_the_cancel(doomed, cancelled_out)))


def cancel_when_writing(background, then, limit_s=200.0):
    """Press Cancel once the run is writing its files (its half-written folder exists), as a
    user changing their mind late; then ``then()``."""
    deadline = time.perf_counter() + limit_s

    def poll():
        writing = any("DXF, SVG" in line for line in background.lines)
        if writing or background.finished or time.perf_counter() > deadline:
            state["cancel_while_writing"] = writing
            state["partial_before_cancel"] = sorted(n for n in os.listdir(background.out) if n.startswith(".")) \
                if os.path.isdir(background.out) else []
            background.dialog.findChild(QtGui.QPushButton).click()  # the progress dialog's Cancel button
            then()
        else:
            later(200, poll)

    later(200, poll)


def after_the_cancel(doomed, cancelled_out):
    state["cancelled"] = {"finished": doomed.finished, "error": last_command_error(),
                          "left": sorted(os.listdir(cancelled_out)) if os.path.isdir(cancelled_out) else None,
                          "process_running": int(doomed.process.state()) != 0,
                          "was_cancelled": doomed.cancelled, "last_lines": doomed.lines[-3:]}
    note("cancelled run done")
    scan_doc = FreeCAD.getDocument("ScanDoc")
    FreeCAD.setActiveDocument(scan_doc.Name)
    the_dialog(scan_doc)


def the_dialog(scan_doc):

    Gui.runCommand("MTM_RunPipeline")
    dialog = run_pipeline.active_dialog
    state["dialog"] = {"visible": dialog.form.isVisible(), "modal": dialog.form.isModal(),
                       "values": dialog.values(), "command_active": Gui.isCommandActive("MTM_RunPipeline")}
    dialog.scan.setText("")
    ok_button(dialog).click()  # refused in the dialog: no scan
    state["empty_scan"] = {"problem": dialog.problem.text(), "visible": dialog.form.isVisible()}
    dialog.scan.setText(SCAN)
    dialog.schemes.setCurrentIndex(dialog.schemes.findText("A"))
    dialog.out.setText(os.path.join(OUT, "run"))
    dialog.seam_allowance.setValue(12.5)
    note("dialog filled")
    started = time.perf_counter()
    ok_button(dialog).click()  # starts the run in a process of its own; the window stays live
    background = run_pipeline.active_run
    state["dialog_gone"] = run_pipeline.active_dialog is None and not dialog.form.isVisible()
    state["while_running"] = {"command_active": Gui.isCommandActive("MTM_RunPipeline"),
                              "progress_visible": background is not None and background.dialog.isVisible(),
                              "progress_modal": background is not None and background.dialog.isModal()}
    note("run started")
    wait_for(background, lambda: after_the_run(background, started, scan_doc))


def wait_for(background, then, limit_s=240.0):
    """Poll until the background run has finished (the event loop runs meanwhile), then ``then()``."""
    deadline = time.perf_counter() + limit_s

    def poll():
        if background.finished or time.perf_counter() > deadline:
            then()
        else:
            later(250, poll)

    later(250, poll)


def after_the_run(background, started, scan_doc):
    state["seconds"] = time.perf_counter() - started
    note("run done")
    state["command_error"] = last_command_error()
    state["progress_lines"] = len([line for line in background.lines if line.startswith("[")])
    summary = background.summary or {}
    state["stages"] = list(summary.get("seconds", {}))
    state["folders"] = {name: r["folder"] for name, r in summary.get("schemes", {}).items()}
    allowances = summary.get("schemes", {}).get("A", {}).get("seam_allowances", {})
    state["seam_allowances"] = list(allowances.values())
    state["defaults"] = dict(run_pipeline.defaults)
    state["documents"] = sorted(FreeCAD.listDocuments())
    state["scan_doc_after"] = document_state(scan_doc)
    model_file = state["model_file"] = FreeCAD.ActiveDocument.FileName
    state["model_modified"] = Gui.ActiveDocument.Modified
    # Opening it again (as a second run into the same folder does) reopens the clean copy...
    run_pipeline.open_model(model_file)
    model = FreeCAD.ActiveDocument
    state["open_copies"] = [d.Name for d in FreeCAD.listDocuments().values() if d.FileName == model_file]
    state["sketches"] = {o.Label: o.GeometryCount for o in model.Objects if o.TypeId == "Sketcher::SketchObject"}
    for o in model.Objects:
        if o.TypeId == "Points::Feature" or o.Name.startswith(("TorsoSections", "TorsoSurface", "PieceMesh")):
            o.ViewObject.Visibility = False  # the shot shows the pieces, flat pieces and sketches
    # ... but keeps a copy with changes (hiding objects is one).
    state["kept_modified"] = run_pipeline.open_model(model_file).Name == model.Name and Gui.ActiveDocument.Modified
    later(500, shoot)


def shoot():
    screenshot("Current", "Isometric")  # the sketches are white
    finish(0)


start(run)
