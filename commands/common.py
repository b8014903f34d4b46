"""What every GUI command does alike: one undoable transaction, errors to the report view."""

import traceback

import FreeCAD

from MTMWorkbench.errors import Cancelled, MTMError

try:  # marks the commands' texts for Qt's lupdate; FreeCAD translates them by command name
    from PySide.QtCore import QT_TRANSLATE_NOOP
except ImportError:  # no Qt (FreeCADCmd): the text as it is
    def QT_TRANSLATE_NOOP(context, text):  # noqa: N802 (Qt's name)
        return text

#: The last failure a command reported, for macros and tests (None after a success).
last_error = None
#: The message box of the last failure shown in the GUI, for macros and tests.
last_message_box = None


def tell_user(title, text):
    """Show ``text`` in a warning box over FreeCAD's window, not modal (the user and macros
    carry on; the report view keeps the details); nothing without a GUI."""
    global last_message_box
    if not FreeCAD.GuiUp:
        return
    import FreeCADGui as Gui
    from PySide import QtCore, QtGui

    box = QtGui.QMessageBox(QtGui.QMessageBox.Warning, title, text, QtGui.QMessageBox.Ok, Gui.getMainWindow())
    box.setModal(False)
    box.setAttribute(QtCore.Qt.WA_DeleteOnClose)
    box.show()
    last_message_box = box


def object_ref(obj):
    """Python naming a document object, for :func:`record`."""
    return f"App.getDocument({obj.Document.Name!r}).getObject({obj.Name!r})"


def document_ref(doc):
    return f"App.getDocument({doc.Name!r})"


def run_recorded(module, call):
    """Run ``call`` (Python text, after ``from module import`` its function; no import when
    ``module`` is None) through FreeCAD's
    command interpreter, as FreeCAD's own commands do: the Python console shows it and a macro
    being recorded keeps it, so the user can repeat the step from a script. Without a GUI it
    runs here. The call's own errors are its own business (the functions called report theirs)."""
    lines = call if module is None else f"from {module} import {call.split('(')[0].split('.')[0]}\n{call}"
    if FreeCAD.GuiUp:
        import FreeCADGui as Gui

        for line in lines.splitlines():
            Gui.doCommand(line)
    else:
        import __main__

        exec(lines, dict(__main__.__dict__, App=FreeCAD))


def report_failure(title, exc):
    """Show why command ``title`` failed in FreeCAD's report view, a message box (with a
    GUI) and :data:`last_error`.

    A failure a user can fix (:class:`MTMError`) is one line; anything else is a bug and
    shows its traceback too. Call it from an ``except`` block.
    """
    global last_error
    if isinstance(exc, MTMError):
        last_error = f"{title}: {exc}"
        FreeCAD.Console.PrintError(last_error + "\n")
        tell_user(title, str(exc))
    else:
        last_error = f"{title} failed: {exc}\n{traceback.format_exc()}"
        FreeCAD.Console.PrintError(last_error)
        tell_user(title, f"{title} failed: {exc}\n\nThis is a bug: the report view has the details.")


def report_problem(title, problem):
    """Show in the report view (and :data:`last_error`) why command ``title`` cannot run
    (nothing selected, no document)."""
    global last_error
    last_error = f"{title}: {problem}"
    FreeCAD.Console.PrintError(last_error + "\n")
    tell_user(title, problem)


def recompute(doc, recorded=False):
    """Recompute ``doc``; objects it leaves invalid (that were not before) are an
    MTMError naming them. ``recorded``: through FreeCAD's command interpreter (see
    :func:`run_recorded`), so that a macro being recorded keeps the recompute.

    FreeCAD's own recompute only marks a failing object and prints its error, so without
    this a command would report success over a broken result.
    """
    before = {obj.Name for obj in doc.Objects if "Invalid" in obj.State}
    if recorded and FreeCAD.GuiUp:
        import FreeCADGui as Gui

        Gui.doCommand(f"{document_ref(doc)}.recompute()")
    else:
        doc.recompute()
    broken = [obj for obj in doc.Objects if "Invalid" in obj.State and obj.Name not in before]
    if broken:
        why = broken[0].getStatusString()
        raise MTMError(doc.Label, f"could not recompute {', '.join(obj.Label for obj in broken)}"
                       + (f" ({broken[0].Label}: {why})" if why else ""))


def run_in_transaction(doc, title, work):
    """Run ``work()`` as one undoable step of ``doc``; on failure undo it and report.

    Returns the result of ``work`` or None if it failed (see :func:`report_failure`) or the
    user cancelled it (:class:`~MTMWorkbench.errors.Cancelled`: a line in the report view,
    no warning box; :data:`last_error` says so).
    """
    global last_error
    doc.openTransaction(title)
    try:
        result = work()
    except Cancelled as exc:
        doc.abortTransaction()
        last_error = str(exc)
        FreeCAD.Console.PrintMessage(f"{exc}\n")
        return None
    except Exception as exc:
        doc.abortTransaction()
        report_failure(title, exc)
        return None
    doc.commitTransaction()
    last_error = None
    return result


def hide(*objects):
    """Hide objects a command's result now covers (the next stage lies on them: a piece
    on the torso surface, a mesh on its piece, would speckle through); GUI only."""
    for obj in objects:
        view = getattr(obj, "ViewObject", None) if FreeCAD.GuiUp else None
        if view is not None:
            view.Visibility = False


class Progress:
    """FreeCAD's progress bar for a known number of steps (a no-op without a GUI)."""

    def __init__(self, text, steps):
        self.bar = FreeCAD.Base.ProgressIndicator()
        self.bar.start(text, steps)

    def step(self):
        self.bar.next()

    def close(self):
        self.bar.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
