"""Long numeric work in a worker thread while FreeCAD's window stays live: a progress dialog
with the step's text and a Cancel that leaves the document as it was.

Only pure computations (numpy, scipy: no FreeCAD objects, which belong to the GUI thread)
run in the worker; the command changes the document afterwards, on the GUI thread.
"""

import threading

import FreeCAD

from MTMWorkbench.errors import Cancelled

#: The progress dialog on screen (for macros and tests), None when none is.
active_dialog = None


def run_jobs(title, jobs, poll_ms=50):
    """Run ``jobs`` ((label, function of no arguments) each) one after another in a worker
    thread and return their results in order.

    With a GUI, a window-modal progress dialog shows each job's label and how many are done,
    and the window repaints and answers meanwhile; its Cancel raises :class:`Cancelled` at
    once (the job under way finishes in the background and its result is dropped). Without
    a GUI (FreeCADCmd, scripts) the jobs run here. An exception of a job is raised here.
    """
    jobs = list(jobs)
    if not FreeCAD.GuiUp or not jobs:
        return [function() for _, function in jobs]
    global active_dialog
    from PySide import QtCore, QtGui
    import FreeCADGui as Gui

    state = {"done": 0, "label": jobs[0][0], "error": None, "results": [], "stop": False}

    def work():
        for label, function in jobs:
            if state["stop"]:
                return
            state["label"] = label
            try:
                result = function()
            except BaseException as exc:  # raised again on the GUI thread
                state["error"] = exc
                return
            state["results"].append(result)
            state["done"] += 1

    dialog = QtGui.QProgressDialog(f"{title}: {jobs[0][0]}", "Cancel", 0, len(jobs), Gui.getMainWindow())
    dialog.setWindowTitle(title)
    dialog.setWindowModality(QtCore.Qt.WindowModal)  # the document stays as it is meanwhile
    dialog.setMinimumDuration(0)
    dialog.setValue(0)
    dialog.show()
    active_dialog = dialog
    worker = threading.Thread(target=work, name=f"MTM {title}", daemon=True)
    loop = QtCore.QEventLoop()
    timer = QtCore.QTimer()

    def poll():
        if dialog.wasCanceled():
            state["stop"] = True
            loop.quit()
        elif not worker.is_alive():
            loop.quit()
        else:
            dialog.setValue(state["done"])
            dialog.setLabelText(f"{title}: {state['label']} ({state['done'] + 1} of {len(jobs)})")

    timer.timeout.connect(poll)
    worker.start()
    timer.start(poll_ms)
    loop.exec_()
    timer.stop()
    cancelled = state["stop"]
    dialog.reset()
    dialog.close()
    active_dialog = None
    if cancelled:
        raise Cancelled(title, "cancelled; nothing was changed")
    if state["error"] is not None:
        raise state["error"]
    return state["results"]
