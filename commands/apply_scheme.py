"""Command "Apply cutting scheme": choose a scheme, cut the torso into coloured pieces."""

import os

import FreeCAD
import FreeCADGui as Gui

from . import common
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


class SchemeChooser:
    """The scheme chooser: the schemes in a list, the chosen one's description beside it and
    the picture of every scheme's pieces below; ``form`` is the QDialog."""

    def __init__(self, parent=None, first=None):
        from PySide import QtCore, QtGui

        from MTMWorkbench.core.schemes import list_schemes

        self.form = QtGui.QDialog(parent)
        self.form.setWindowTitle("Apply cutting scheme")
        layout = QtGui.QVBoxLayout(self.form)
        row = QtGui.QHBoxLayout()
        self.schemes = QtGui.QListWidget()
        self.schemes.setObjectName("MTM_Schemes")
        self.schemes.addItems(list_schemes() + [OTHER])
        self.schemes.setMaximumWidth(140)
        row.addWidget(self.schemes)
        self.about = QtGui.QLabel()
        self.about.setObjectName("MTM_SchemeAbout")
        self.about.setWordWrap(True)
        self.about.setAlignment(QtCore.Qt.AlignTop | QtCore.Qt.AlignLeft)
        self.about.setMinimumWidth(420)
        row.addWidget(self.about, 1)
        layout.addLayout(row)
        if os.path.isfile(FIGURE):
            picture = QtGui.QLabel()
            picture.setPixmap(QtGui.QPixmap(FIGURE).scaledToWidth(560, QtCore.Qt.SmoothTransformation))
            picture.setToolTip("Every built-in scheme's pieces on the sample body, the half torso unrolled")
            layout.addWidget(picture)
        buttons = QtGui.QDialogButtonBox(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.form.accept)
        buttons.rejected.connect(self.form.reject)
        layout.addWidget(buttons)
        self.schemes.currentTextChanged.connect(self.describe)
        self.schemes.itemDoubleClicked.connect(lambda _: self.form.accept())
        names = [self.schemes.item(i).text() for i in range(self.schemes.count())]
        self.schemes.setCurrentRow(names.index(first) if first in names else 0)

    def describe(self, name):
        self.about.setText("A scheme of your own: a JSON file as docs/schemes.md describes (pieces as cycles of "
                           "landmarks, seams, darts)." if name == OTHER else scheme_summary(name))

    def choice(self):
        item = self.schemes.currentItem()
        return item.text() if item is not None else None


def choose_scheme(first=None):
    """Ask for a built-in scheme or a user scheme file (``first`` chosen at the start, else
    the preferences' scheme); None if cancelled."""
    from PySide import QtGui

    from MTMWorkbench.cad import preferences

    chooser = SchemeChooser(Gui.getMainWindow(), first=first or preferences.value("Scheme"))
    if not chooser.form.exec_():
        return None
    choice = chooser.choice()
    if choice == OTHER:
        path, _ = QtGui.QFileDialog.getOpenFileName(Gui.getMainWindow(), "Cutting scheme", "", "Schemes (*.json)")
        return path or None
    return choice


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
        scheme = choose_scheme(first=scheme_source(parent))
        if scheme and scheme != scheme_source(parent):
            common.run_recorded(__name__, f"change_scheme({common.object_ref(parent)}, {scheme!r})")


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
        return doc is not None and bool(landmarks_objects(doc))

    def Activated(self):
        scheme = choose_scheme()
        if scheme:
            common.run_recorded(__name__, f"apply_scheme_in_active_document({scheme!r})")
