"""What every GUI command does alike: one undoable transaction, errors to the report view."""

import traceback

import FreeCAD

from MTMWorkbench.errors import MTMError

#: The last failure a command reported, for macros and tests (None after a success).
last_error = None


def run_in_transaction(doc, title, work):
    """Run ``work()`` as one undoable step of ``doc``; on failure undo it and report.

    Returns the result of ``work`` or None if it failed. Failures a user can fix
    (:class:`MTMError`) print one line in FreeCAD's report view; anything else prints its
    traceback there too, since it is a bug.
    """
    global last_error
    doc.openTransaction(title)
    try:
        result = work()
    except MTMError as exc:
        doc.abortTransaction()
        last_error = f"{title}: {exc}"
        FreeCAD.Console.PrintError(last_error + "\n")
        return None
    except Exception as exc:  # a bug: undo, and show everything
        doc.abortTransaction()
        last_error = f"{title} failed: {exc}\n{traceback.format_exc()}"
        FreeCAD.Console.PrintError(last_error)
        return None
    doc.commitTransaction()
    last_error = None
    return result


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
