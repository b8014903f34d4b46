"""Command "Apply cutting scheme": choose a scheme, cut the torso into coloured pieces."""

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import Progress, run_in_transaction
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon

OTHER = "Scheme file..."


def choose_scheme():
    """Ask for a built-in scheme or a user scheme file; None if cancelled."""
    from PySide import QtGui

    from MTMWorkbench.cad import preferences
    from MTMWorkbench.core.schemes import list_schemes

    items = list_schemes() + [OTHER]
    preferred = preferences.value("Scheme")
    first = items.index(preferred) if preferred in items else 0
    choice, ok = QtGui.QInputDialog.getItem(Gui.getMainWindow(), "Apply cutting scheme", "Scheme:", items, first,
                                            False)
    if not ok:
        return None
    if choice == OTHER:
        path, _ = QtGui.QFileDialog.getOpenFileName(Gui.getMainWindow(), "Cutting scheme", "", "Schemes (*.json)")
        return path or None
    return choice


def apply_scheme_in_active_document(scheme):
    from .landmarks_panel import landmarks_object
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces
    from MTMWorkbench.errors import MTMError

    doc = FreeCAD.ActiveDocument

    def work():
        parent, children = make_pattern_pieces(doc, landmarks_object(doc), scheme)
        if not children:
            raise MTMError(f"scheme {scheme}", "the pieces could not be cut (see the report view)")
        return parent, children

    with Progress(f"Cutting scheme {scheme}", 1):
        result = run_in_transaction(doc, "Apply cutting scheme", work)
    if result is not None:
        parent, children = result
        common.hide(parent.Landmarks.Surface)  # the pieces cover it
        areas = ", ".join(f"{c.Label} {c.SurfaceArea.Value / 100.0:.1f} cm2" for c in children)
        FreeCAD.Console.PrintMessage(f"{parent.Label}: {areas}\n")
    return result


class ApplySchemeCommand:
    def GetResources(self):
        return {"Pixmap": icon("ApplyScheme.svg"), "MenuText": QT_TRANSLATE_NOOP(
                                                       "MTM_ApplyScheme",
                                                       "Apply cutting scheme"),
                "ToolTip": QT_TRANSLATE_NOOP(
                    "MTM_ApplyScheme",
                    "Cut the half torso into the pattern pieces of a scheme (A, B, C or a scheme file)"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_ApplyScheme",
                    "Cuts the torso surface along the feature lines into the pieces of scheme A (front, back), B "
                    "(princess lines), C (11 pieces) or your own scheme file")}

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None

    def Activated(self):
        scheme = choose_scheme()
        if scheme:
            common.run_recorded(__name__, f"apply_scheme_in_active_document({scheme!r})")
