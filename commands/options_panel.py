"""Task panels of options: a command's options before it runs, and an object's own options
when it is double-clicked (edited again), each with OK and Cancel in FreeCAD's combo view.

OK runs the same recorded call a script would make (the Python console shows it, a macro
repeats it); Cancel closes the panel and leaves the document as it was.
"""

import FreeCADGui as Gui

from MTMWorkbench.cad.preferences import Preference
from MTMWorkbench.defaults import MESH_MAX_AREA_ERROR

from . import common, fields
from .common import QT_TRANSLATE_NOOP

#: The panel on screen (for macros and tests), None when none is.
active_panel = None

#: What double-clicking an object offers to edit, by its proxy's class: its properties of
#: these names (a recompute follows), each shown as this option.
EDIT_OPTIONS = {
    "TorsoSections": (
        Preference("Spacing", "float", 10.0, "Section spacing", "Distance between the horizontal sections",
                   unit="mm", range=(2.0, 50.0), decimals=1),
        Preference("Samples", "int", 128, "Samples per section",
                   "Points each section is re-sampled at, at a uniform angle (even)", range=(8, 1024)),
        Preference("Symmetrise", "bool", True, "Symmetrise",
                   "Mirror-average each section about the sagittal plane"),
        Preference("ConvexHull", "bool", True, "Tape-measure body",
                   "Replace each section by its convex hull, as a tape measure bridges the hollows"),
    ),
    "PieceMesh": (
        Preference("TargetEdgeLength", "float", 10.0, "Largest triangle edge",
                   "With curvature sizing the longest edge; uniform: every edge", unit="mm", range=(1.0, 100.0)),
        Preference("Sizing", "choice", "curvature", "Sizing",
                   "curvature: finer where flat triangles would lose area; uniform: h everywhere",
                   choices=("curvature", "uniform")),
        Preference("MaxAreaError", "float", MESH_MAX_AREA_ERROR, "Curvature sizing's area bound",
                   "The share of the area flat triangles may lose where the surface curves (smaller: finer)",
                   range=(1e-5, 1e-1), decimals=5),
        Preference("CutDarts", "bool", True, "Cut darts",
                   "Cut the scheme's darts of a Pattern piece into its mesh (its flattening opens them)"),
    ),
    "FlatPiece": (
        Preference("Method", "choice", "newton", "Method",
                   "newton: global quasi-Newton minimiser of the spring energy; relax: the method's node-by-node "
                   "relaxation", choices=("newton", "relax")),
        Preference("AreaTolerance", "float", 0.01, "Area error bound",
                   "Bound on |A2d - A3d| / A3d", unit="%", range=(1e-4, 100.0), decimals=4),
        Preference("MaxIterations", "int", 0, "Iterations",
                   "Solver steps (newton) or sweeps (relax); 0: the method's default", range=(0, 1000000)),
        Preference("StructureStiffness", "float", 10.0, "Structure line stiffness",
                   "Stiffness multiplier of the structure-line edges (their lengths are kept)",
                   range=(1e-3, 1e6), decimals=3),
        Preference("WarpStiffness", "float", 1.0, "Warp stiffness", "Relative stiffness EA along the grain",
                   range=(1e-3, 1e6), decimals=3),
        Preference("WeftStiffness", "float", 1.0, "Weft stiffness", "Relative stiffness EA across the grain",
                   range=(1e-3, 1e6), decimals=3),
        Preference("StrainRange", "float", 2.0, "Strain colour range",
                   "Strain shown full blue (-) or full red (+)", unit="%", range=(1e-3, 1000.0), decimals=2),
    ),
}


class OptionsPanel:
    """A task panel of ``options`` (:class:`Preference` each) starting at ``values`` (name ->
    value); OK calls ``on_accept(values)`` with what the fields hold, after closing."""

    def __init__(self, title, options, values, on_accept, intro=None, icon_path=None):
        from PySide import QtGui

        self.title = title
        self.options = tuple(options)
        self.on_accept = on_accept
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(title)
        if icon_path:
            self.form.setWindowIcon(QtGui.QIcon(icon_path))
        layout = QtGui.QVBoxLayout(self.form)
        self.intro = QtGui.QLabel(intro or "")
        self.intro.setObjectName("MTM_PanelIntro")
        self.intro.setWordWrap(True)
        self.intro.setVisible(bool(intro))
        layout.addWidget(self.intro)
        rows = QtGui.QFormLayout()
        self.fields = {}
        for option in self.options:
            field = fields.make_field(option)
            fields.show(field, option, values.get(option.name, option.default))
            self.fields[option.name] = field
            rows.addRow(option.label + ":", field)
        layout.addLayout(rows)
        layout.addStretch(1)

    def values(self):
        return {o.name: fields.read(self.fields[o.name], o) for o in self.options}

    def set(self, name, value):
        """Set a field as a user would (macros and tests)."""
        option = next(o for o in self.options if o.name == name)
        fields.show(self.fields[name], option, value)

    # --- task dialog ------------------------------------------------------------------
    def getStandardButtons(self):  # noqa: N802 (FreeCAD's name)
        from PySide import QtGui

        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        values = self.values()
        close_panel()
        self.on_accept(values)
        return True

    def reject(self):
        close_panel()
        return True


def close_panel():
    """Close the panel on screen (OK or Cancel)."""
    global active_panel
    Gui.Control.closeDialog()
    active_panel = None


def show_panel(panel):
    """Show ``panel`` in the combo view; False (and why, in the report view) while another
    task panel is open, as FreeCAD allows one at a time."""
    global active_panel
    if Gui.Control.activeDialog():
        common.report_problem(panel.title, "another task panel is open: close it first")
        return False
    Gui.Control.showDialog(panel)
    active_panel = panel
    return True


def edit_options(obj):
    """The options double-clicking ``obj`` edits, or None."""
    return EDIT_OPTIONS.get(type(getattr(obj, "Proxy", None)).__name__)


def _property_value(obj, name):
    value = getattr(obj, name)
    return getattr(value, "Value", value)  # a Quantity's number (mm)


def set_properties(obj, values):
    """What OK on an object's panel does: set its properties (name -> value), recompute, all
    in one undoable step; a recompute that fails undoes it and says why (True: done)."""
    doc = obj.Document
    changed = {name: value for name, value in values.items() if _property_value(obj, name) != value}
    if not changed:
        return True

    def work():
        for name, value in changed.items():
            setattr(obj, name, value)
        common.recompute(doc)
        return True

    return bool(common.run_in_transaction(doc, f"Edit {obj.Label}", work))


def open_edit_panel(obj):
    """Open the task panel of ``obj``'s own options (see :data:`EDIT_OPTIONS`); False when it
    has none or another panel is open."""
    options = edit_options(obj)
    if not options:
        return False
    values = {o.name: _property_value(obj, o.name) for o in options}
    ref = common.object_ref(obj)

    def on_accept(new):
        common.run_recorded(__name__, f"set_properties({ref}, {new!r})")

    from MTMWorkbench.cad.view_providers import icon

    proxy_icon = getattr(getattr(obj, "ViewObject", None), "Proxy", None)
    icon_path = proxy_icon.getIcon() if hasattr(proxy_icon, "getIcon") else icon("MTMWorkbench.svg")
    return show_panel(OptionsPanel(f"Edit {obj.Label}", options, values, on_accept,
                                   intro=f"{obj.Label}: OK recomputes it and what is built on it; Cancel "
                                         "leaves it as it is.", icon_path=icon_path))


class EditObjectCommand:
    """Double-click (or the context menu's Edit) on a Torso sections, Piece mesh or Flat piece
    object: its own options in a task panel."""

    def GetResources(self):  # noqa: N802 (FreeCAD's name)
        from MTMWorkbench.cad.view_providers import icon

        return {"Pixmap": icon("MTMWorkbench.svg"),
                "MenuText": QT_TRANSLATE_NOOP("MTM_EditObject", "Edit options"),
                "ToolTip": QT_TRANSLATE_NOOP("MTM_EditObject",
                                             "Change the selected object's options and recompute it"),
                "WhatsThis": QT_TRANSLATE_NOOP(
                    "MTM_EditObject",
                    "Opens a task panel with the selected object's options (sections' spacing, a mesh's size, a flat "
                    "piece's method and bounds); OK recomputes it and what is built on it")}

    def IsActive(self):  # noqa: N802 (FreeCAD's name)
        selection = Gui.Selection.getSelection()
        return (len(selection) == 1 and edit_options(selection[0]) is not None
                and not Gui.Control.activeDialog())

    def Activated(self):  # noqa: N802 (FreeCAD's name)
        selection = Gui.Selection.getSelection()
        if len(selection) == 1:
            open_edit_panel(selection[0])
