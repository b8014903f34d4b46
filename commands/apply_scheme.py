"""Command "Apply cutting scheme": choose a scheme, cut the torso into coloured pieces."""

import os

import FreeCAD
import FreeCADGui as Gui

from . import common, options_panel
from .common import QT_TRANSLATE_NOOP, Progress, run_in_transaction
from MTMWorkbench.cad.view_providers import icon

OTHER = "Scheme file..."
#: The picture of every built-in scheme's pieces (docs/figures/schemes.py draws it).
FIGURE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs", "figures", "schemes.png")


def scheme_summary(name):
    """What the chooser says of a built-in scheme: its own description, its pieces and darts."""
    import json

    from MTMWorkbench.core.schemes import scheme_path

    with open(scheme_path(name)) as handle:
        data = json.load(handle)
    pieces = list(data.get("pieces", {}))
    darts = [d.get("name", "") for d in data.get("darts", [])]
    text = f"{data.get('about', '')}\n\nPieces ({len(pieces)} on the half torso): {', '.join(pieces)}."
    return text + (f"\nDarts: {', '.join(darts)}." if darts else "")


class OutlinePreview:
    """A scheme's piece outlines drawn over the torso in the 3D view while its chooser is
    open: each piece's boundary along its feature lines, where the cut would run. Nothing in
    the document changes (the lines are a scene-graph overlay, gone when the panel closes)."""

    COLOUR = (1.0, 0.8, 0.0)
    WIDTH = 4.0

    def __init__(self, landmarks_obj, view=None):
        self.landmarks_obj = landmarks_obj
        self.view = view
        self.model = None
        self.node = None
        #: The polylines shown (body-frame mm), or the one-line reason none are.
        self.shown, self.problem = [], None

    def _model(self):
        from MTMWorkbench.cad.feature_line_objects import FeatureLine
        from MTMWorkbench.cad.torso_model import document_torso_model

        if self.model is None:
            lines = [o for o in self.landmarks_obj.Document.Objects
                     if isinstance(getattr(o, "Proxy", None), FeatureLine) and o.Landmarks == self.landmarks_obj]
            self.model = document_torso_model(self.landmarks_obj, lines or None)
        return self.model

    def show(self, scheme):
        """Draw ``scheme``'s outlines (a built-in name or a scheme file's path; None: nothing)."""
        from MTMWorkbench.cad.pieces import scheme_outlines
        from MTMWorkbench.errors import MTMError

        self.clear()
        if scheme is None:
            return
        try:
            outlines = scheme_outlines(self._model(), scheme)
        except (MTMError, OSError, ValueError) as exc:
            self.problem = str(exc)
            return
        self.shown = [polyline for polylines in outlines.values() for polyline in polylines]
        self._draw(self.shown)

    def _draw(self, polylines):
        from pivy import coin

        from MTMWorkbench.cad.body_container import to_world

        view = self.view or (Gui.ActiveDocument.ActiveView if Gui.ActiveDocument else None)
        if view is None or not hasattr(view, "getSceneGraph"):
            return
        node = coin.SoSeparator()
        style = coin.SoDrawStyle()
        style.lineWidth = self.WIDTH
        colour = coin.SoBaseColor()
        colour.rgb = self.COLOUR
        # drawn over the torso, not hidden inside it where the surface bulges past a chord
        light = coin.SoLightModel()
        light.model = coin.SoLightModel.BASE_COLOR
        coordinates = coin.SoCoordinate3()
        points = [to_world(self.landmarks_obj, FreeCAD.Vector(*p)) for line in polylines for p in line]
        coordinates.point.setValues(0, len(points), [(p.x, p.y, p.z) for p in points])
        lines = coin.SoLineSet()
        lines.numVertices.setValues(0, len(polylines), [len(line) for line in polylines])
        for child in (style, light, colour, coordinates, lines):
            node.addChild(child)
        view.getSceneGraph().addChild(node)
        self.view, self.node = view, node

    def clear(self):
        if self.node is not None:
            self.view.getSceneGraph().removeChild(self.node)
        self.node, self.shown, self.problem = None, [], None


class SchemePanel:
    """The scheme chooser, a task panel: the schemes in a list, the chosen one's description
    beside it and the picture of every scheme's pieces below; "Scheme file..." takes a path
    (typed, or through Browse). With a ``preview`` (:class:`OutlinePreview`) the chosen
    scheme's outlines show on the torso as the choice changes. OK closes it and calls
    ``on_accept(scheme)`` with a built-in name or the file's path; Cancel leaves everything
    as it was."""

    def __init__(self, title, on_accept, first=None, preview=None):
        from PySide import QtCore, QtGui

        from MTMWorkbench.core.schemes import list_schemes

        self.title = title
        self.on_accept = on_accept
        self.preview = preview
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(title)
        self.form.setWindowIcon(QtGui.QIcon(icon("ApplyScheme.svg")))
        layout = QtGui.QVBoxLayout(self.form)
        self.schemes = QtGui.QListWidget()
        self.schemes.setObjectName("MTM_Schemes")
        self.schemes.addItems(list_schemes() + [OTHER])
        self.schemes.setMaximumHeight(110)
        layout.addWidget(self.schemes)
        file_row = QtGui.QHBoxLayout()
        self.path = QtGui.QLineEdit()
        self.path.setObjectName("MTM_SchemeFile")
        self.path.setPlaceholderText("a scheme file (.json)")
        browse = QtGui.QPushButton("Browse...")
        browse.clicked.connect(self.browse)
        file_row.addWidget(self.path, 1)
        file_row.addWidget(browse)
        self.file_row = QtGui.QWidget()
        self.file_row.setLayout(file_row)
        layout.addWidget(self.file_row)
        self.about = QtGui.QLabel()
        self.about.setObjectName("MTM_SchemeAbout")
        self.about.setWordWrap(True)
        self.about.setAlignment(QtCore.Qt.AlignTop | QtCore.Qt.AlignLeft)
        layout.addWidget(self.about)
        if os.path.isfile(FIGURE):
            picture = QtGui.QLabel()
            picture.setObjectName("MTM_SchemeFigure")
            picture.setPixmap(QtGui.QPixmap(FIGURE).scaledToWidth(320, QtCore.Qt.SmoothTransformation))
            picture.setToolTip("Every built-in scheme's pieces on the sample body, the half torso unrolled")
            layout.addWidget(picture)
        layout.addStretch(1)
        self.schemes.currentTextChanged.connect(self.describe)
        self.path.editingFinished.connect(self.show_outlines)
        self.schemes.itemDoubleClicked.connect(lambda _: self.accept())
        names = [self.schemes.item(i).text() for i in range(self.schemes.count())]
        if first and first not in names and first.lower().endswith(".json"):
            # a scheme file: the list's last entry, its path filled in ("all", the
            # preferences' every scheme, is no single one: the first is chosen)
            self.path.setText(first)
            first = OTHER
        self.schemes.setCurrentRow(names.index(first) if first in names else 0)
        self.describe(self.schemes.currentItem().text())

    def describe(self, name):
        self.file_row.setVisible(name == OTHER)
        self.about.setText("A scheme of your own: a JSON file as docs/schemes.md describes (pieces as cycles of "
                           "landmarks, seams, darts)." if name == OTHER else scheme_summary(name))
        self.show_outlines()

    def show_outlines(self):
        if self.preview is None:
            return
        scheme = self.choice()
        if self.schemes.currentItem() is not None and self.schemes.currentItem().text() == OTHER \
                and not (scheme and os.path.isfile(scheme)):
            scheme = None
        self.preview.show(scheme)

    def browse(self):
        from PySide import QtGui

        path, _ = QtGui.QFileDialog.getOpenFileName(self.form, "Cutting scheme", self.path.text(), "Schemes (*.json)")
        if path:
            self.path.setText(path)

    def choice(self):
        """The chosen scheme: a built-in name, a scheme file's path, or None (no file given)."""
        item = self.schemes.currentItem()
        if item is None:
            return None
        if item.text() != OTHER:
            return item.text()
        return self.path.text().strip() or None

    def choose(self, name):
        """Pick a scheme (a built-in name or a file's path) as a user would (macros and tests)."""
        names = [self.schemes.item(i).text() for i in range(self.schemes.count())]
        if name not in names:
            self.path.setText(name)
            name = OTHER
        self.schemes.setCurrentRow(names.index(name))

    # --- task dialog ------------------------------------------------------------------
    def getStandardButtons(self):  # noqa: N802 (FreeCAD's name)
        from PySide import QtGui

        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        scheme = self.choice()
        if scheme is None or (self.schemes.currentItem().text() == OTHER and not os.path.isfile(scheme)):
            # the panel stays open: nothing was chosen yet
            self.about.setText(f"No scheme file {scheme!r}: type its path or Browse to it." if scheme
                               else "Type the scheme file's path or Browse to it.")
            return False
        self._end_preview()
        options_panel.close_panel()
        self.on_accept(scheme)
        return True

    def reject(self):
        self._end_preview()
        options_panel.close_panel()
        return True

    def _end_preview(self):
        if self.preview is not None:
            self.preview.clear()


def open_scheme_panel(title, on_accept, first=None, landmarks_obj=None):
    """Show the scheme chooser (``first`` chosen at the start, else the preferences' scheme),
    previewing the chosen scheme's outlines on ``landmarks_obj``'s torso; False when another
    task panel is open."""
    from MTMWorkbench.cad import preferences

    preview = OutlinePreview(landmarks_obj) if landmarks_obj is not None else None
    shown = options_panel.show_panel(SchemePanel(title, on_accept, first=first or preferences.value("Scheme"),
                                                 preview=preview))
    if not shown and preview is not None:
        preview.clear()
    return shown


def change_scheme(parent, scheme):
    """What OK in a Pattern pieces object's scheme chooser does: point it at ``scheme`` (a
    built-in name or a scheme file) and recompute, one undoable step; a scheme its landmarks
    cannot cut undoes it and says why. Returns True when done."""
    from MTMWorkbench.cad.pattern_pieces import set_scheme

    doc = parent.Document

    def work():
        set_scheme(parent, scheme)
        common.recompute(doc)
        return True

    with Progress(f"Cutting scheme {scheme}", 1):
        done = common.run_in_transaction(doc, f"Change scheme to {scheme}", work)
    if not done:
        doc.recompute()  # the undone change leaves the pieces as they were
    return bool(done)


def apply_scheme_in_active_document(scheme):
    from .landmarks_panel import landmarks_object
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces
    from MTMWorkbench.errors import MTMError

    doc = FreeCAD.ActiveDocument

    def work():
        parent, children = make_pattern_pieces(doc, landmarks_object(doc), scheme)
        if not children:
            # the Pattern pieces' own error says which piece and why (FreeCAD keeps it as
            # the object's status); the report view has only the recompute's traceback
            why = parent.getStatusString()
            raise MTMError(f"scheme {scheme}", f"the pieces could not be cut: {why}" if why and why != "Valid"
                           else "the pieces could not be cut (see the report view)")
        return parent, children

    with Progress(f"Cutting scheme {scheme}", 1):
        result = run_in_transaction(doc, "Apply cutting scheme", work)
    if result is not None:
        parent, children = result
        common.hide(parent.Landmarks.Surface)  # the pieces cover it
        areas = ", ".join(f"{c.Label} {c.SurfaceArea.Value / 100.0:.1f} cm2" for c in children)
        FreeCAD.Console.PrintMessage(f"{parent.Label}: {areas}\n")
    return result


class ChangeSchemeCommand:
    """Double-click on a Pattern pieces object (or Edit options): the scheme chooser again,
    starting at its scheme; OK re-cuts the pieces."""

    def GetResources(self):
        return {"Pixmap": icon("ApplyScheme.svg"),
                "MenuText": QT_TRANSLATE_NOOP("MTM_ChangeScheme", "Change cutting scheme"),
                "ToolTip": QT_TRANSLATE_NOOP("MTM_ChangeScheme",
                                             "Cut the selected Pattern pieces by another scheme"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_ChangeScheme",
                    "Opens the scheme chooser for the selected Pattern pieces; OK cuts the torso into the chosen "
                    "scheme's pieces (pieces both schemes have keep their objects)")}

    def IsActive(self):
        return bool(selected_pattern_pieces())

    def Activated(self):
        from MTMWorkbench.cad.pattern_pieces import scheme_source

        parent = selected_pattern_pieces()[0]
        current = scheme_source(parent)
        ref = common.object_ref(parent)

        def on_accept(scheme):
            if scheme != current:
                common.run_recorded(__name__, f"change_scheme({ref}, {scheme!r})")

        open_scheme_panel(f"Change the cutting scheme of {parent.Label}", on_accept, first=current,
                          landmarks_obj=parent.Landmarks)


def selected_pattern_pieces():
    from MTMWorkbench.cad.pattern_pieces import PatternPieces

    return [o for o in Gui.Selection.getSelection() if isinstance(getattr(o, "Proxy", None), PatternPieces)]


class ApplySchemeCommand:
    def GetResources(self):
        return {"Pixmap": icon("ApplyScheme.svg"),
                "MenuText": QT_TRANSLATE_NOOP("MTM_ApplyScheme", "Apply cutting scheme"),
                "ToolTip": QT_TRANSLATE_NOOP(
                    "MTM_ApplyScheme",
                    "Cut the half torso into the pattern pieces of a scheme (A, B, C or a scheme file)"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_ApplyScheme",
                    "Cuts the torso surface along the feature lines into the pieces of scheme A (front, back), B "
                    "(princess lines), C (11 pieces) or your own scheme file")}

    def IsActive(self):
        # greyed out until the document has landmarks to cut along
        from .landmarks_panel import landmarks_objects

        doc = FreeCAD.ActiveDocument
        control = getattr(Gui, "Control", None)  # no task panels without the GUI (FreeCADCmd)
        return doc is not None and bool(landmarks_objects(doc)) and not (control and control.activeDialog())

    def Activated(self):
        from .landmarks_panel import landmarks_object

        open_scheme_panel("Apply cutting scheme",
                          lambda scheme: common.run_recorded(__name__, f"apply_scheme_in_active_document({scheme!r})"),
                          landmarks_obj=landmarks_object(FreeCAD.ActiveDocument))
