"""Command "Run the whole pipeline": scan -> pattern files, report and model of each scheme.

The command asks for four things in one small dialog (the scan, the schemes, the output
folder, the seam allowance; the rest come from Edit > Preferences > MTM), then runs the
command line's ``run`` in a process of its own (:class:`BackgroundRun`): FreeCAD's window
stays live, a progress dialog follows the stages and its Cancel stops the run, leaving no
half-written folder. The run writes ``out/<scheme>/``; the active document is not modified
(so there is no transaction to open or undo). When it is done, the first scheme's
``model.FCStd`` is opened.

Scripts call :func:`run_pipeline_command`, the same run in this process (it waits for the
run); the dialog is opened with ``QDialog.open()`` (modal, but without a nested event
loop), so a macro can also fill in :data:`active_dialog` and accept it, then follow
:data:`active_run`.
"""

import os
import time

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import Progress
from .import_scan import SCAN_FILTER
from MTMWorkbench.cad import preferences
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon

TITLE = "Run the whole pipeline"
#: Stages ``run_pipeline`` reports per scheme (pieces, mesh+flatten, pattern, files, model);
#: scan and torso come before them, the comparison after. More stages only fill the bar early.
STAGES_PER_SCHEME = 5
SCHEME_CHOICES = ("A", "B", "C", "all")

#: What the dialog shows first, after this session's last accepted values (the active
#: document's Scan points file comes before "scan"); the rest from the preferences.
defaults = {"scan": None, "schemes": None, "out": None, "seam_allowance": None}
#: The seam allowance box's lowest value, shown as "by seam class" (None: each stretch by
#: its class, MTMWorkbench.defaults.SEAM_ALLOWANCE_BY_CLASS_MM).
BY_CLASS = preferences.BY_CLASS
#: The open dialog, for macros and tests.
active_dialog = None
#: The last run's :class:`~MTMWorkbench.cad.pipeline.PipelineRun` (None if it failed).
last_run = None


def active_scan_file():
    """The scan file of the active document's Scan points object, if it still exists."""
    doc = FreeCAD.ActiveDocument
    for obj in doc.Objects if doc is not None else ():
        source = getattr(obj, "SourceFile", "") if obj.TypeId == "Points::Feature" else ""
        if source and os.path.isfile(source):
            return source
    return None


def default_out_folder(scan):
    """``<the OutputFolder preference, ~/MTM>/<scan name without its extensions>``: a folder
    of its own for each body."""
    root = os.path.expanduser(preferences.value("OutputFolder") or "~/MTM")
    return os.path.join(root, os.path.basename(scan).split(".")[0] or "body")


def _say(text):
    """One line in the report view and the status bar (repainted: the run blocks the GUI)."""
    FreeCAD.Console.PrintMessage(text + "\n")
    window = Gui.getMainWindow()
    if window is not None:
        window.statusBar().showMessage(text)
        Gui.updateGui()


def open_model(path):
    """Open ``path`` in the GUI; a clean copy already open (an older run's) is reopened."""
    target = os.path.realpath(path)
    for doc in list(FreeCAD.listDocuments().values()):
        if doc.FileName and os.path.realpath(doc.FileName) == target:
            gui_doc = Gui.getDocument(doc.Name)
            if gui_doc is not None and gui_doc.Modified:
                FreeCAD.Console.PrintWarning(f"{doc.Label} has unsaved changes: not reopened from {path}\n")
                return doc
            FreeCAD.closeDocument(doc.Name)
    doc = FreeCAD.openDocument(path)
    if Gui.ActiveDocument is not None:
        Gui.ActiveDocument.ActiveView.viewIsometric()
        Gui.SendMsgToActiveView("ViewFit")
    return doc


#: An argument of :func:`run_pipeline_command` left to the preferences.
FROM_PREFERENCES = "from the preferences"


def run_pipeline_command(scan, out, schemes=None, seam_allowance=FROM_PREFERENCES, ease=FROM_PREFERENCES,
                         dxf_version=None):
    """What the command does once the four values are known (the others from the preferences).

    Runs :func:`MTMWorkbench.cad.pipeline.run_pipeline` with FreeCAD's progress bar (one
    step per stage, the stage's text in the status bar and the report view), then opens
    the first scheme's ``model.FCStd`` and lists the folders written. The active document
    is not modified (the run uses a document of its own), so no transaction is opened.

    Parameters
    ----------
    scan : str
        Scan file.
    out : str
        Output folder; gets ``<scheme>/`` per scheme and ``report.md``.
    schemes : str, optional
        ``"A"``, ``"B"``, ``"C"``, ``"all"`` or a comma list; default: the Scheme preference.
    seam_allowance : float or None
        mm around the net line everywhere; None: by seam class; default: the SeamAllowance
        preference.
    ease : dict or None, optional
        As ``run_pipeline``'s; default: the Ease preference (the default ease, or none).
    dxf_version : str, optional
        Default: the DxfVersion preference.

    Returns
    -------
    PipelineRun or None
        None if the run failed: the reason is one line in the report view and in
        :data:`commands.common.last_error`.
    """
    global last_run
    from MTMWorkbench.cad.pipeline import run_pipeline
    from MTMWorkbench.core.schemes import scheme_names

    last_run = None
    schemes = schemes or preferences.value("Scheme")
    seam_allowance = preferences.seam_allowance() if seam_allowance == FROM_PREFERENCES else seam_allowance
    ease = preferences.ease() if ease == FROM_PREFERENCES else ease
    dxf_version = dxf_version or preferences.value("DxfVersion")
    total = 2 + STAGES_PER_SCHEME * len(scheme_names(schemes)) + 1
    started = time.perf_counter()
    stages_seen = []
    active = FreeCAD.ActiveDocument.Name if FreeCAD.ActiveDocument else None

    def progress(stage, text):
        if stages_seen and len(stages_seen) < total:
            bar.step()  # the stage before this one is done
        stages_seen.append(stage)
        _say(f"[{time.perf_counter() - started:5.1f} s] {text}")

    try:
        with Progress(f"{TITLE}: {os.path.basename(scan)}", total) as bar:
            result = run_pipeline(scan, out, schemes=schemes, seam_allowance=seam_allowance, progress=progress,
                                  ease=ease, dxf_version=dxf_version)
    except Exception as exc:
        common.report_failure(TITLE, exc)
        return None
    finally:
        # the run's own document was the active one while it lasted
        if active in FreeCAD.listDocuments():
            FreeCAD.setActiveDocument(active)
    common.last_error = None
    last_run = result
    first = next(iter(result.schemes.values()))
    open_model(os.path.join(first.folder, "model.FCStd"))
    for run in result.schemes.values():
        FreeCAD.Console.PrintMessage(f"Scheme {run.scheme}: {len(run.files)} files in {run.folder}\n")
    _say(f"{TITLE}: done in {time.perf_counter() - started:.0f} s; schemes compared in "
         f"{os.path.join(out, 'report.md')}")
    return result


#: The run going on in the background (:class:`BackgroundRun`), for macros and tests.
active_run = None


def python_executable():
    """Debian's /usr/bin/python3 that FreeCAD itself runs on (``sys.executable`` is FreeCAD)."""
    import sys

    return os.path.join(sys.base_exec_prefix, "bin", "python3")


def cli_arguments(scan, out, schemes, seam_allowance, ease, dxf_version):
    """``python3 -m MTMWorkbench run ...`` arguments for these values (``ease`` None: the
    default table; {}: none)."""
    arguments = ["-m", "MTMWorkbench", "run", scan, "--scheme", schemes, "--out", out, "--json",
                 "--dxf-version", dxf_version]
    if seam_allowance is not None:
        arguments += ["--seam-allowance", repr(float(seam_allowance))]
    if ease is not None:
        arguments += ["--ease", "none"] if not ease else [a for k, v in ease.items() for a in ("--ease", f"{k}={v}")]
    return arguments


class BackgroundRun:
    """A run in a process of its own (the command line's run, ``--json``): FreeCAD's window
    stays live, a progress dialog shows each stage as the run reports it, and Cancel stops
    the run (and the scheme processes it forked) and removes its unfinished folders: the
    run writes each scheme's folder whole or not at all. When it ends the first scheme's
    model opens; a failure is one line in the report view and a message box."""

    def __init__(self, scan, out, schemes, seam_allowance, ease, dxf_version):
        from PySide import QtCore, QtGui

        from MTMWorkbench.core.schemes import scheme_names

        self.scan, self.out = scan, out
        self.summary, self.error, self.cancelled, self.finished = None, None, False, False
        self.lines, self.stdout, self.started = [], b"", time.perf_counter()
        self.total = 2 + STAGES_PER_SCHEME * len(scheme_names(schemes)) + 1
        self.before = set(os.listdir(out)) if os.path.isdir(out) else set()
        self.dialog = QtGui.QProgressDialog(f"{TITLE}: {os.path.basename(scan)}", "Cancel", 0, self.total,
                                            Gui.getMainWindow())
        self.dialog.setWindowTitle(TITLE)
        self.dialog.setWindowModality(QtCore.Qt.NonModal)  # FreeCAD stays usable while it runs
        self.dialog.setMinimumDuration(0)
        self.dialog.setMinimumWidth(480)
        self.dialog.canceled.connect(self.cancel)
        self.process = QtCore.QProcess()
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        environment = QtCore.QProcessEnvironment.systemEnvironment()
        environment.insert("PYTHONPATH", root)
        self.process.setProcessEnvironment(environment)
        self.process.setWorkingDirectory(root)
        self.process.readyReadStandardError.connect(self.read_progress)
        self.process.readyReadStandardOutput.connect(self.read_summary)
        self.process.finished.connect(self.done)
        # setsid: the run leads a process group of its own, so Cancel stops its forked scheme runs too
        self.process.start("setsid", [python_executable()] + cli_arguments(scan, out, schemes, seam_allowance,
                                                                           ease, dxf_version))
        self.dialog.show()

    def read_progress(self):
        text = bytes(self.process.readAllStandardError()).decode("utf-8", errors="replace")
        for line in (line.strip() for line in text.splitlines()):
            if not line:
                continue
            self.lines.append(line)
            if line.startswith("["):  # "[ 12.3 s] scheme A: ..." a stage begins
                self.dialog.setValue(min(self.dialog.value() + 1, self.total - 1))
                self.dialog.setLabelText(f"{os.path.basename(self.scan)}\n{line}")
                FreeCAD.Console.PrintMessage(line + "\n")

    def read_summary(self):
        self.stdout += bytes(self.process.readAllStandardOutput())

    def cancel(self):
        import signal

        if self.finished or self.cancelled:
            return
        self.cancelled = True
        pid = int(self.process.processId())
        if pid > 0:
            try:
                os.killpg(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

    def done(self, exit_code=0, exit_status=None):
        self.read_progress()
        self.read_summary()
        self.dialog.reset()
        self.dialog.hide()
        try:
            self._conclude(exit_code)
        finally:
            # last: opening the model runs the event loop, and whoever waits must find it open
            global active_run
            active_run = None
            self.finished = True

    def _conclude(self, exit_code):
        import json
        import shutil

        if self.cancelled:
            # the unfinished scheme folders the run was writing (".A-..."): never a partial result
            for name in set(os.listdir(self.out) if os.path.isdir(self.out) else ()) - self.before:
                if name.startswith("."):
                    shutil.rmtree(os.path.join(self.out, name), ignore_errors=True)
            if os.path.isdir(self.out) and not self.before and not os.listdir(self.out):
                os.rmdir(self.out)
            common.last_error = f"{TITLE}: cancelled; nothing written"
            FreeCAD.Console.PrintWarning(common.last_error + "\n")
            return
        if exit_code != 0:
            last = next((line for line in reversed(self.lines) if not line.startswith("[")), f"exit code {exit_code}")
            self.error = last[len("error: "):] if last.startswith("error: ") else last
            common.report_problem(TITLE, self.error)
            return
        self.summary = json.loads(self.stdout.decode("utf-8"))
        common.last_error = None
        first = next(iter(self.summary["schemes"].values()))
        open_model(os.path.join(first["folder"], "model.FCStd"))
        for name, scheme in self.summary["schemes"].items():
            FreeCAD.Console.PrintMessage(f"Scheme {name}: {len(scheme['files'])} files in {scheme['folder']}\n")
        _say(f"{TITLE}: done in {time.perf_counter() - self.started:.0f} s; schemes compared in "
             f"{os.path.join(self.out, 'report.md')}")


def start_background_run(scan, out, schemes=None, seam_allowance=FROM_PREFERENCES, ease=FROM_PREFERENCES,
                         dxf_version=None):
    """What the dialog's OK does: :class:`BackgroundRun` with these values (the rest from the
    preferences, as :func:`run_pipeline_command` takes them); returns it."""
    global active_run
    schemes = schemes or preferences.value("Scheme")
    seam_allowance = preferences.seam_allowance() if seam_allowance == FROM_PREFERENCES else seam_allowance
    ease = preferences.ease() if ease == FROM_PREFERENCES else ease
    active_run = BackgroundRun(scan, out, schemes, seam_allowance, ease, dxf_version or preferences.value("DxfVersion"))
    return active_run


class RunPipelineDialog:
    """The four fields of a run; ``form`` is the QDialog, ``values()`` what it holds."""

    def __init__(self, parent=None):
        from PySide import QtGui

        scan = active_scan_file() or defaults["scan"] or ""
        self.form = dialog = QtGui.QDialog(parent)
        dialog.setWindowTitle(TITLE)
        layout = QtGui.QFormLayout(dialog)
        self.scan = QtGui.QLineEdit(scan)
        layout.addRow("Scan file:", self._with_browse(self.scan, self.browse_scan))
        self.schemes = QtGui.QComboBox()
        self.schemes.addItems(list(SCHEME_CHOICES))
        self.schemes.setCurrentIndex(SCHEME_CHOICES.index(defaults["schemes"] or preferences.value("Scheme")))
        layout.addRow("Schemes:", self.schemes)
        same_scan = defaults["out"] and scan == defaults["scan"]
        self.out = QtGui.QLineEdit(defaults["out"] if same_scan else default_out_folder(scan) if scan else "")
        layout.addRow("Output folder:", self._with_browse(self.out, self.browse_out))
        self.seam_allowance = QtGui.QDoubleSpinBox()
        self.seam_allowance.setRange(BY_CLASS, 100.0)
        self.seam_allowance.setDecimals(1)
        self.seam_allowance.setSuffix(" mm")
        self.seam_allowance.setSpecialValueText("by seam class")  # shown at BY_CLASS
        self.seam_allowance.setToolTip("One allowance for every seam, or (the lowest value) each seam by its "
                                       "class: neck and armhole 6 mm, side 15, shoulder and panels 12, waist 20")
        allowance = defaults["seam_allowance"] if defaults["scan"] else preferences.seam_allowance()
        self.seam_allowance.setValue(BY_CLASS if allowance is None else float(allowance))
        layout.addRow("Seam allowance:", self.seam_allowance)
        self.problem = QtGui.QLabel("")
        self.problem.setStyleSheet("color: #b00020")
        layout.addRow(self.problem)
        buttons = QtGui.QDialogButtonBox(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.check_and_accept)
        buttons.rejected.connect(dialog.reject)
        layout.addRow(buttons)

    @staticmethod
    def _with_browse(line_edit, browse):
        from PySide import QtGui

        row = QtGui.QWidget()
        box = QtGui.QHBoxLayout(row)
        box.setContentsMargins(0, 0, 0, 0)
        line_edit.setMinimumWidth(360)
        box.addWidget(line_edit)
        button = QtGui.QPushButton("...")
        button.clicked.connect(browse)
        box.addWidget(button)
        return row

    def browse_scan(self):
        from PySide import QtGui

        path, _ = QtGui.QFileDialog.getOpenFileName(self.form, "Body scan", os.path.dirname(self.scan.text()),
                                                    SCAN_FILTER)
        if path:
            if self.out.text() in ("", default_out_folder(self.scan.text())):
                self.out.setText(default_out_folder(path))  # the folder follows the body
            self.scan.setText(path)

    def browse_out(self):
        from PySide import QtGui

        path = QtGui.QFileDialog.getExistingDirectory(self.form, "Output folder", self.out.text())
        if path:
            self.out.setText(path)

    def values(self):
        """The arguments of :func:`run_pipeline_command`."""
        return {"scan": self.scan.text().strip(), "out": self.out.text().strip(),
                "schemes": self.schemes.currentText(),
                "seam_allowance": None if self.seam_allowance.value() <= BY_CLASS else self.seam_allowance.value()}

    def check_and_accept(self):
        """Accept only a scan that exists and an output folder; say what is wrong in the dialog."""
        values = self.values()
        if not os.path.isfile(values["scan"]):
            self.problem.setText("Choose a scan file that exists.")
        elif not values["out"]:
            self.problem.setText("Choose an output folder.")
        else:
            self.form.accept()


def _forget_dialog():
    global active_dialog
    active_dialog = None


def _run_accepted(dialog):
    _forget_dialog()
    values = dialog.values()
    defaults.update(values)
    # the preferences' values written out, so that the recorded line repeats this run
    common.run_recorded(__name__, f"start_background_run({values['scan']!r}, {values['out']!r}, "
                                  f"schemes={values['schemes']!r}, seam_allowance={values['seam_allowance']!r}, "
                                  f"ease={preferences.ease()!r}, dxf_version={preferences.value('DxfVersion')!r})")


class RunPipelineCommand:
    def GetResources(self):
        return {"Pixmap": icon("RunPipeline.svg"),
                "MenuText": QT_TRANSLATE_NOOP("MTM_RunPipeline", "Run the whole pipeline"),
                "ToolTip": QT_TRANSLATE_NOOP(
                    "MTM_RunPipeline",
                    "From a scan file to the pattern files (DXF, SVG, PDF), STEP, report and FreeCAD model of each "
                    "cutting scheme, written to a folder"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_RunPipeline",
                    "Runs every stage on a scan file, as the command line's run does, and writes each scheme's "
                    "pattern (DXF, SVG, PDF), STEP, report and FreeCAD model to a folder of its own; the starting "
                    "values come from Edit > Preferences > MTM")}

    def IsActive(self):
        return active_dialog is None and active_run is None  # one run at a time

    def Activated(self):
        global active_dialog
        dialog = RunPipelineDialog(Gui.getMainWindow())
        active_dialog = dialog
        dialog.form.accepted.connect(lambda: _run_accepted(dialog))
        dialog.form.rejected.connect(_forget_dialog)
        dialog.form.finished.connect(dialog.form.deleteLater)
        dialog.form.open()  # modal without a nested event loop: macros can fill it in
