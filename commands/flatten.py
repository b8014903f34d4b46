"""Command "Flatten pieces": one Flat piece per selected mesh object and the strain scale
beside them, in one transaction."""

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import run_in_transaction
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon

TITLE = "Flatten pieces"


def selected_meshes():
    """The selected objects a Flat piece can be made of (anything with a Mesh)."""
    from MTMWorkbench.cad.flat_piece import is_mesh_source

    return [obj for obj in Gui.Selection.getSelection() if is_mesh_source(obj)]


def flatten_pieces(mesh_objects, **params):
    """What the command does with its selection; returns the new Flat pieces or None."""
    from MTMWorkbench.cad.flat_piece import make_flat_pieces

    if not mesh_objects:
        common.report_problem(TITLE, "select one or more mesh objects (piece meshes) first")
        return None
    doc = mesh_objects[0].Document
    from MTMWorkbench.cad.strain_legend import place_strain_scale

    from .background import run_jobs

    def work():
        # the flattening itself runs in a worker with its progress and Cancel; the pieces
        # are added and stored here, on the GUI thread
        pieces = make_flat_pieces(doc, mesh_objects, run_jobs=lambda jobs: run_jobs(TITLE, jobs), **params)
        place_strain_scale(doc, pieces)  # what the colours mean, beside them
        return pieces

    pieces = run_in_transaction(doc, TITLE, work)
    for piece in pieces or []:
        FreeCAD.Console.PrintMessage(
            f"{piece.Label}: area error {piece.AreaErrorPercent:+.4f} %, RMS strain "
            f"{piece.RmsStrainPercent:.3f} %, max strain {piece.MaxStrainPercent:.3f} %, "
            f"{piece.Flips} flips, {piece.Seconds:.2f} s\n")
    if pieces and Gui.ActiveDocument is not None:
        Gui.ActiveDocument.ActiveView.viewTop()  # the pieces lie in the XY plane
        Gui.SendMsgToActiveView("ViewFit")
    return pieces


class FlattenPiecesCommand:
    def GetResources(self):
        return {
            "Pixmap": icon("FlattenPieces.svg"),
            "MenuText": QT_TRANSLATE_NOOP("MTM_FlattenPieces", "Flatten pieces"),
            "ToolTip": QT_TRANSLATE_NOOP(
                "MTM_FlattenPieces",
                "Flatten the selected piece meshes by the energy model; the flat pieces show their strain (blue: "
                "compressed, red: stretched)"),
            "WhatsThis": QT_TRANSLATE_NOOP(
                "MTM_FlattenPieces",
                "Flattens each selected piece mesh by the energy model (edges as elastic struts, structure lines kept"
                " at their length) and colours it by strain: blue compressed, red stretched"),
        }

    def IsActive(self):
        # greyed out until there is a mesh to flatten in the selection
        return FreeCAD.ActiveDocument is not None and bool(selected_meshes())

    def Activated(self):
        from .options_panel import EDIT_OPTIONS, OptionsPanel, show_panel
        from MTMWorkbench.cad.flat_piece import pattern_piece_defaults

        objects = selected_meshes()
        meshes = ", ".join(common.object_ref(m) for m in objects)

        def run(values):
            common.run_recorded(__name__, f"flatten_pieces([{meshes}], **{values!r})")

        # a scheme's piece starts from what the run uses for it (its structure stiffness)
        start = {k: v for k, v in pattern_piece_defaults(objects[0]).items() if k == "StructureStiffness"}
        names = ", ".join(m.Label for m in objects)
        show_panel(OptionsPanel(TITLE, EDIT_OPTIONS["FlatPiece"], start, run,
                                intro=f"One Flat piece each for: {names}.", icon_path=icon("FlattenPieces.svg")))
