"""What every GUI command does alike: one undoable transaction, errors to the report view."""

import traceback

import FreeCAD

from MTMWorkbench.errors import MTMError


def run_in_transaction(doc, title, work):
    """Run ``work()`` as one undoable step of ``doc``; on failure undo it and report.

    Returns the result of ``work`` or None if it failed. Failures a user can fix
    (:class:`MTMError`) print one line in FreeCAD's report view; anything else prints its
    traceback there too, since it is a bug.
    """
    doc.openTransaction(title)
    try:
        result = work()
    except MTMError as exc:
        doc.abortTransaction()
        FreeCAD.Console.PrintError(f"{title}: {exc}\n")
        return None
    except Exception as exc:  # a bug: keep the document, show everything
        doc.abortTransaction()
        FreeCAD.Console.PrintError(f"{title} failed: {exc}\n{traceback.format_exc()}")
        return None
    doc.commitTransaction()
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
