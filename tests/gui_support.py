"""Both sides of the GUI tests: pytest starts FreeCAD with a macro, the macro answers in JSON.

pytest side (tests/test_gui*.py): :func:`run_gui_macro` starts ``freecad`` under Xvfb with
one of the macros and returns the state it wrote; :func:`white_pixels` and
:func:`keep_screenshots` look at and keep its screenshots.

Macro side (tests/gui_*macro.py, inside FreeCAD's GUI process): :data:`state` is what the
test checks, written to MTM_RESULT by :func:`note` and :func:`finish`; :func:`start`,
:func:`later`, :func:`answer_modal`, :func:`activate_workbench`, :func:`screenshot` and
:func:`last_command_error` are the steps every macro takes. FreeCAD puts the repository on
sys.path (``-M``) and appends the macro's own folder last; a macro puts that folder first,
``sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))``, so that
``import gui_support`` (and ``meshes``) cannot be shadowed. FreeCAD and Qt are imported in
the macro-side functions only: pytest imports this module without them.
"""

import faulthandler
import json
import os
import pathlib
import shutil
import subprocess
import traceback

from MTMWorkbench.commands_package import load as load_commands

ROOT = pathlib.Path(__file__).resolve().parents[1]
load_commands()  # the workbench's commands as MTMWorkbench.commands, before any workbench is active
WORKBENCH = "MTMWorkbenchGui"

#: True where the GUI tests can run: Xvfb's wrapper and the FreeCAD GUI are installed.
CAN_RUN_GUI = shutil.which("xvfb-run") is not None and shutil.which("freecad") is not None


def window_shot(shot):
    """Path of the whole-window screenshot saved next to the 3D-view screenshot ``shot``."""
    return str(shot).replace(".png", "-window.png")


# --- pytest side ------------------------------------------------------------------------

def run_gui_macro(macro, tmp_path, timeout=300, module_path=ROOT, **settings):
    """Run ``tests/<macro>`` in the FreeCAD GUI under Xvfb; the state it wrote, as a dict.

    Parameters
    ----------
    macro : str
        File name of the macro in tests/, e.g. ``"gui_macro.py"``.
    tmp_path : pathlib.Path
        HOME of the run (FreeCAD's user files, the commands' default output folders) and
        the folder of the result file.
    module_path : path or None
        Where FreeCAD loads the workbench from (``-M``): the repository; None for nowhere
        but FreeCAD's own folders and the user's Mod folder under HOME (an installed addon).
    timeout : float
        Seconds before the run is killed. The macro's hang guard (MTM_HANG_AFTER, unless
        the environment sets it) dumps FreeCAD's stacks and exits 60 s before.
    **settings
        Become MTM_<NAME> environment variables of the macro (``str(value)``), e.g.
        ``scan=SAMPLE, shot=tmp_path / "import.png"``. MTM_RESULT is set here.

    Returns
    -------
    dict
        The macro's :data:`state`, read from its JSON result file.

    Raises
    ------
    AssertionError
        The macro wrote no result (FreeCAD's output and the hang guard's stacks are in the
        message), recorded an error (its traceback) or was stopped by the hang guard.
    """
    result = tmp_path / "result.json"
    env = dict(os.environ, HOME=str(tmp_path), QTWEBENGINE_DISABLE_SANDBOX="1", MTM_RESULT=str(result),
               **{f"MTM_{name.upper()}": str(value) for name, value in settings.items()})
    env.setdefault("MTM_HANG_AFTER", str(timeout - 60))
    env.pop("QT_QPA_PLATFORM", None)  # offscreen Qt crashes on any 3D-view call
    modules = ["-M", str(module_path)] if module_path is not None else []
    run = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", str(ROOT / "tests" / macro),
         *modules, "-u", str(tmp_path / "user.cfg")],
        capture_output=True, text=True, timeout=timeout, env=env, cwd=str(tmp_path),
    )
    hang_file = pathlib.Path(f"{result}.hang")
    hang = hang_file.read_text() if hang_file.exists() else ""
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:] + hang[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    assert not hang, f"the macro hung after the steps {state.get('steps')}:\n{hang[-4000:]}"
    return state


def white_pixels(png):
    """Pixels of a screenshot that are (nearly) pure white: FreeCAD's background gradient has none."""
    import matplotlib.image
    import numpy as np

    image = matplotlib.image.imread(str(png))[:, :, :3]
    return int(np.sum(np.all(image > 0.95, axis=-1)))


def keep_screenshots(*shots):
    """Copy ``shots`` into the folder MTM_KEEP_SCREENSHOTS names, if it names one."""
    keep = os.environ.get("MTM_KEEP_SCREENSHOTS")
    if keep:
        os.makedirs(keep, exist_ok=True)
        for shot in shots:
            shutil.copy(shot, keep)


# --- macro side (inside FreeCAD's GUI process) ------------------------------------------

#: What the macro found: the test's checks read it back from MTM_RESULT.
state = {"steps": []}


def save_state():
    with open(os.environ["MTM_RESULT"], "w") as handle:
        json.dump(state, handle)


def note(step):
    """Record that the macro got to ``step``; the result file then shows how far a hang got."""
    state["steps"].append(step)
    save_state()


def finish(code):
    """Write the result and leave FreeCAD with exit status ``code`` (QApplication.exit(n) gives 0)."""
    save_state()
    os._exit(code)


def fail():
    """Finish with status 1 and the exception being handled in ``state["error"]``."""
    state["error"] = traceback.format_exc()
    finish(1)


def later(milliseconds, step):
    """Run ``step()`` from Qt's event loop after ``milliseconds``.

    An exception in it fails the run: uncaught, it would leave the GUI hanging.
    """
    from PySide import QtCore

    def guarded():
        try:
            step()
        except Exception:
            fail()

    QtCore.QTimer.singleShot(milliseconds, guarded)


def start(run):
    """Start the macro: the hang guard now, ``run()`` once FreeCAD's event loop runs.

    The guard dumps every thread's stack to MTM_RESULT.hang and exits after MTM_HANG_AFTER
    seconds (a dialog nobody answers blocks the macro), before the test's timeout kills
    xvfb-run and its output with it.
    """
    hang_log = open(os.environ["MTM_RESULT"] + ".hang", "w")
    faulthandler.dump_traceback_later(float(os.environ.get("MTM_HANG_AFTER", "240")), exit=True, file=hang_log)
    later(0, run)


def activate_workbench():
    """Activate the MTM workbench; ``state["workbench"]`` is then the name FreeCAD reports."""
    import FreeCADGui as Gui

    Gui.activateWorkbench(WORKBENCH)
    state["workbench"] = Gui.activeWorkbench().name()


def last_command_error():
    """The last error line a command wrote to the report view (None if there was none)."""
    import MTMWorkbench.commands.common

    return MTMWorkbench.commands.common.last_error


def answer_modal(dialog_class, answer, after=300):
    """Call ``answer(dialog)`` once a modal ``dialog_class`` is open, polling every 200 ms.

    Schedule it (first look after ``after`` ms) before running the command that opens the
    dialog: the poll runs in the dialog's own event loop. ``state["waited"]`` counts the polls
    that found no dialog.
    """
    from PySide import QtGui

    def poll():
        dialog = QtGui.QApplication.activeModalWidget()
        if isinstance(dialog, dialog_class):
            answer(dialog)
        else:
            state["waited"] = state.get("waited", 0) + 1
            later(200, poll)

    later(after, poll)


def screenshot(background, direction=None):
    """Save the 3D view to MTM_SHOT (1000 x 800 px) and the whole window to :func:`window_shot`.

    Parameters
    ----------
    background : str
        ``"White"``, or ``"Current"`` for FreeCAD's blue-grey gradient.
    direction : str, optional
        Turn the view first and fit it: ``"Front"``, ``"Top"``, ``"Isometric"`` (the view's
        ``view<direction>()`` method). None keeps the view as the macro left it.
    """
    import FreeCADGui as Gui
    from PySide import QtGui

    shot = os.environ["MTM_SHOT"]
    view = Gui.ActiveDocument.ActiveView
    if direction is not None:
        getattr(view, "view" + direction)()
        Gui.SendMsgToActiveView("ViewFit")
    QtGui.QApplication.processEvents()
    view.saveImage(shot, 1000, 800, background)
    # the main window's own grab() leaves the 3D view blank: grab the screen
    QtGui.QGuiApplication.primaryScreen().grabWindow(0).save(window_shot(shot))
    state["shot"] = os.path.exists(shot)
