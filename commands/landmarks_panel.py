"""Task panel "Edit landmarks": list the landmarks, pick one's new place on the torso.

Select a landmark in the list, press "Pick on surface" and click the torso: the point
under the cursor (on the surface) becomes the landmark, everything that depends on it
recomputes, and each move is one undoable step. "Reset" gives the detected point back.
"""

import FreeCAD
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from . import common
from .common import recompute, report_failure, run_in_transaction
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon
from MTMWorkbench.errors import MTMError

#: The open panel, for macros and tests.
active_panel = None


def landmarks_objects(doc):
    return [o for o in doc.Objects if getattr(o, "Proxy", None).__class__.__name__ == "Landmarks"]


def landmarks_object(doc):
    found = landmarks_objects(doc)
    if not found:
        raise MTMError(doc.Label, "no Landmarks object: run 'Torso surface and landmarks' first")
    return found[0]


def surface_points_under(view, position, surface_obj):
    """Every point of ``surface_obj``'s faces on the line of sight through a view position
    (pixels), FreeCAD Vectors: where the line crosses the faces, and the points FreeCAD's
    picking reports on the object (they hold for a perspective camera too)."""
    import Part

    from MTMWorkbench.cad.body_container import to_body

    # the view works in the document's frame, the surface's shape in the body frame (its
    # Body container is turned to face the Front view)
    points = [to_body(surface_obj, FreeCAD.Vector(h["x"], h["y"], h["z"]))
              for h in (view.getObjectsInfo(tuple(position)) or [])
              if h.get("Object") == surface_obj.Name or f"{surface_obj.Name}." in (h.get("SubName") or "")]
    shape = surface_obj.Shape
    if view.getCameraType() == "Orthographic" and not shape.isNull():
        through = to_body(surface_obj, view.getPoint(*[int(c) for c in position]))
        reach = 10.0 * shape.BoundBox.DiagonalLength + (through - shape.BoundBox.Center).Length
        direction = to_body(surface_obj, view.getViewDirection(), direction=True)
        sight = Part.LineSegment(through - direction * reach, through + direction * reach).toShape()
        points += [v.Point for v in shape.section(sight).Vertexes]
    return points


class LandmarkPanel:
    def __init__(self, landmarks):
        self.landmarks = landmarks
        self.doc = landmarks.Document
        self.callback = None
        self.form = QtGui.QWidget()
        self.form.setWindowTitle("Edit landmarks")
        layout = QtGui.QVBoxLayout(self.form)
        self.table = QtGui.QTableWidget(0, 5)
        self.table.setHorizontalHeaderLabels(["Landmark", "x", "y", "z", "set by"])
        self.table.setSelectionBehavior(QtGui.QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QtGui.QAbstractItemView.SingleSelection)
        layout.addWidget(self.table)
        buttons = QtGui.QHBoxLayout()
        self.pick_button = QtGui.QPushButton("Pick on surface")
        self.pick_button.setCheckable(True)
        self.reset_button = QtGui.QPushButton("Reset")
        buttons.addWidget(self.pick_button)
        buttons.addWidget(self.reset_button)
        layout.addLayout(buttons)
        self.status = QtGui.QLabel("Select a landmark, then pick its place on the torso.")
        self.status.setWordWrap(True)
        layout.addWidget(self.status)
        self.pick_button.toggled.connect(self.toggle_picking)
        self.reset_button.clicked.connect(self.reset_selected)
        self.table.itemSelectionChanged.connect(self.highlight_selected)
        self.refresh()
        # an undo or redo (Ctrl+Z in the window, Edit > Undo) changes the landmarks under the table
        self.observer = _RefreshOnUndo(self)
        FreeCAD.addDocumentObserver(self.observer)
        # a landmark picked in the 3D view (or the tree) selects its row
        self.selection = _RowFollowsSelection(self)
        Gui.Selection.addObserver(self.selection)

    # --- table -------------------------------------------------------------------------
    def refresh(self):
        given = dict(self.landmarks.Given)
        names = list(self.landmarks.Names)
        self.table.setRowCount(len(names))
        for row, (name, point) in enumerate(zip(names, self.landmarks.Points)):
            cells = [name, f"{point.x:.1f}", f"{point.y:.1f}", f"{point.z:.1f}",
                     "user" if name in given else "detected"]
            for column, text in enumerate(cells):
                item = QtGui.QTableWidgetItem(text)
                item.setFlags(item.flags() & ~QtCore.Qt.ItemIsEditable)
                self.table.setItem(row, column, item)

    def refresh_keeping_selection(self):
        name = self.selected_name()
        self.refresh()
        if name is not None:
            self.select(name)

    def highlight_selected(self):
        """Select the chosen row's landmark in the 3D view too (its vertex of the Landmarks shape)."""
        name = self.selected_name()
        names = list(self.landmarks.Names)
        if name not in names:
            return
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(self.doc.Name, self.landmarks.Name, f"Vertex{names.index(name) + 1}")

    def selected_name(self):
        rows = self.table.selectionModel().selectedRows()
        return self.table.item(rows[0].row(), 0).text() if rows else None

    def select(self, name):
        for row in range(self.table.rowCount()):
            if self.table.item(row, 0).text() == name:
                self.table.selectRow(row)
                return True
        return False

    # --- picking -----------------------------------------------------------------------
    def toggle_picking(self, on):
        view = Gui.ActiveDocument.ActiveView
        if on and self.callback is None:
            self.callback = view.addEventCallback("SoMouseButtonEvent", self.on_mouse)
            self.status.setText("Click the torso where the landmark belongs.")
        elif not on and self.callback is not None:
            view.removeEventCallback("SoMouseButtonEvent", self.callback)
            self.callback = None

    def on_mouse(self, event):
        if event.get("State") == "DOWN" and event.get("Button") == "BUTTON1":
            self.pick_at(event["Position"])

    def pick_at(self, position):
        """Place the selected landmark at the surface point under a view position (pixels).

        The line of sight crosses the half torso twice (its front and its back, whichever
        way the view looks): of the points where it meets the surface, the one nearest the
        landmark's present place is meant.
        """
        name = self.selected_name()
        if name is None:
            self.status.setText("Select a landmark in the list first.")
            return False
        view = Gui.ActiveDocument.ActiveView
        candidates = surface_points_under(view, position, self.landmarks.Surface)
        if not candidates:
            self.status.setText("That is not the torso surface: click on the torso.")
            return False
        here = dict(zip(self.landmarks.Names, self.landmarks.Points))[name]
        self.move(name, tuple(min(candidates, key=lambda p: (p - here).Length)))
        return True

    def move(self, name, point):
        xyz = ", ".join(repr(float(c)) for c in point)

        def work():  # recorded, as FreeCAD's panels record their steps
            common.run_recorded("MTMWorkbench.cad.landmark_objects",
                                f"set_landmark({common.object_ref(self.landmarks)}, {name!r}, ({xyz}))")
            self._place_ahead(f"Move landmark {name}")
            recompute(self.doc, recorded=True)
            return True

        self._change(f"Move landmark {name}", work, name, f"{name} moved; lines recomputed.")

    def _place_ahead(self, title):
        """The landmarks placed in the worker, the window live meanwhile (Cancel undoes)."""
        from MTMWorkbench.cad import precomputed
        from MTMWorkbench.cad.landmark_objects import landmarks_ahead

        from .background import run_jobs

        try:
            landmarks_ahead([self.landmarks], lambda jobs: run_jobs(title, jobs))
        except BaseException:
            precomputed.discard()
            raise

    def reset_selected(self):
        name = self.selected_name()
        given = dict(self.landmarks.Given)
        if name not in given:
            return
        del given[name]

        def work():
            common.run_recorded(None, f"{common.object_ref(self.landmarks)}.Given = {given!r}")
            self._place_ahead(f"Reset landmark {name}")
            recompute(self.doc, recorded=True)
            return True

        self._change(f"Reset landmark {name}", work, name, f"{name} found again; lines recomputed.")

    def _change(self, title, work, name, done):
        """One undoable landmark change: the table and the status line say how it went."""
        ok = run_in_transaction(self.doc, title, work)
        if ok is None:
            self.doc.recompute()  # the undone change leaves the objects as they were
            self.status.setText(f"{title} failed: {common.last_error.splitlines()[0]}")
        else:
            self.status.setText(done)
        self.refresh()
        self.select(name)
        return ok is not None

    # --- task dialog ------------------------------------------------------------------
    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Close)

    def reject(self):
        global active_panel
        self.toggle_picking(False)
        FreeCAD.removeDocumentObserver(self.observer)
        Gui.Selection.removeObserver(self.selection)
        Gui.Control.closeDialog()
        active_panel = None
        return True


class _RefreshOnUndo:
    """Document observer: the panel's table follows an undo or redo of its document."""

    def __init__(self, panel):
        self.panel = panel

    def slotUndoDocument(self, doc):  # noqa: N802 (FreeCAD's name)
        self._later(doc)

    def slotRedoDocument(self, doc):  # noqa: N802 (FreeCAD's name)
        self._later(doc)

    def _later(self, doc):
        if doc is self.panel.doc or getattr(doc, "Name", None) == self.panel.doc.Name:
            QtCore.QTimer.singleShot(0, self.panel.refresh_keeping_selection)


class _RowFollowsSelection:
    """Selection observer: a landmark's vertex selected in the 3D view selects its row."""

    def __init__(self, panel):
        self.panel = panel

    def addSelection(self, doc, obj, sub, pnt):  # noqa: N802 (FreeCAD's name)
        panel = self.panel
        # picked in the 3D view, the object may come as its container with a path to it
        *path, element = (sub or "").split(".")
        owner = path[-1] if path else obj
        if doc != panel.doc.Name or owner != panel.landmarks.Name or not element.startswith("Vertex"):
            return
        index = int(element[len("Vertex"):]) - 1
        names = list(panel.landmarks.Names)
        if 0 <= index < len(names) and panel.selected_name() != names[index]:
            panel.select(names[index])


class EditLandmarksCommand:
    def GetResources(self):
        return {"Pixmap": icon("Landmarks.svg"), "MenuText": QT_TRANSLATE_NOOP("MTM_EditLandmarks", "Edit landmarks"),
                "ToolTip": QT_TRANSLATE_NOOP(
                    "MTM_EditLandmarks",
                    "List the landmarks and pick new places for them on the torso surface"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_EditLandmarks",
                    "Opens a panel listing every landmark; pick a row, then a point on the torso surface, to move it;"
                    " the feature lines and the pieces follow")}

    def IsActive(self):
        # greyed out until the document has landmarks to edit
        doc = FreeCAD.ActiveDocument
        return doc is not None and not Gui.Control.activeDialog() and bool(landmarks_objects(doc))

    def Activated(self):
        global active_panel
        try:
            landmarks = landmarks_object(FreeCAD.ActiveDocument)
        except MTMError as exc:
            report_failure("Edit landmarks", exc)
            return
        active_panel = LandmarkPanel(landmarks)
        Gui.Control.showDialog(active_panel)
