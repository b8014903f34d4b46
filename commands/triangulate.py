"""Command "Triangulate pieces": one Piece mesh per selected Part object."""

import FreeCAD
import FreeCADGui as Gui

from . import common
from .common import Progress, recompute, run_in_transaction
from MTMWorkbench.cad import preferences
from .common import QT_TRANSLATE_NOOP
from MTMWorkbench.cad.view_providers import icon
from MTMWorkbench.errors import GeometryError

TITLE = "Triangulate pieces"


def selected_part_objects():
    """The selected objects that have a shape with faces (pieces, the torso surface, ...)."""
    objects = []
    for obj in Gui.Selection.getSelection():
        shape = getattr(obj, "Shape", None)
        if shape is not None and not shape.isNull() and shape.Faces:
            objects.append(obj)
    return objects


def triangulate(doc, part_objects, h=None, max_area_error=None, sizing="curvature", cut_darts=True):
    """What the command does: one Piece mesh per object, in one undoable transaction; ``h``
    (mm) and ``max_area_error`` default to the preferences' MeshSize and MeshAreaError,
    ``sizing`` is "curvature" (finer where the body curves) or "uniform"; ``cut_darts``:
    a Pattern piece's mesh has its scheme's darts cut, as a scheme's run has.

    Returns the new Piece mesh objects, or None if meshing failed (nothing is left behind).
    """
    from MTMWorkbench.cad import precomputed
    from MTMWorkbench.cad.piece_mesh import make_piece_mesh, mesh_ahead

    from .background import run_jobs

    h = preferences.value("MeshSize") if h is None else h
    max_area_error = preferences.value("MeshAreaError") if max_area_error is None else max_area_error

    def work():
        pieces = [make_piece_mesh(doc, part, h=h, sizing=sizing, max_area_error=max_area_error, cut_darts=cut_darts)
                  for part in part_objects]
        try:
            # the advancing fronts in a worker, with its progress and Cancel; the meshes are
            # stored here, on the GUI thread, by each object's recompute
            mesh_ahead(pieces, lambda jobs: run_jobs(TITLE, jobs))
        except Exception:
            precomputed.discard()
            raise
        with Progress("Storing the piece meshes", len(part_objects)) as progress:
            for piece, part in zip(pieces, part_objects):
                piece.recompute()
                if "Invalid" in piece.State:
                    raise GeometryError(part.Label, "could not be triangulated (see the report view)")
                progress.step()
        recompute(doc)
        return pieces

    pieces = run_in_transaction(doc, TITLE, work)
    if pieces:
        common.hide(*part_objects)  # each mesh lies on its piece
    for piece in pieces or ():
        FreeCAD.Console.PrintMessage(
            f"{piece.Label}: {piece.Triangles} triangles, min angle {piece.MinAngle.Value:.1f} deg, "
            f"{piece.PercentAbove30:.2f} % at 30 deg or more, area error {piece.AreaError:+.4f} %, "
            f"{piece.Seconds:.2f} s\n")
    return pieces


class TriangulatePiecesCommand:
    def GetResources(self):
        return {
            "Pixmap": icon("TriangulatePieces.svg"),
            "MenuText": QT_TRANSLATE_NOOP("MTM_TriangulatePieces", "Triangulate pieces"),
            "ToolTip": QT_TRANSLATE_NOOP(
                "MTM_TriangulatePieces",
                "Mesh the selected pieces (Part objects) with near-equilateral triangles, one Piece mesh each; seams "
                "shared by faces of one object conform"),
            "WhatsThis": QT_TRANSLATE_NOOP(
                "MTM_TriangulatePieces",
                "Meshes each selected piece with the advancing front on its surface, finer where the body curves "
                "(Edit > Preferences > MTM: the largest edge and the area bound); pieces that share a seam get the "
                "same nodes on it"),
        }

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None and bool(selected_part_objects())

    def Activated(self):
        from .options_panel import EDIT_OPTIONS, OptionsPanel, show_panel

        doc, objects = FreeCAD.ActiveDocument, selected_part_objects()
        parts = ", ".join(common.object_ref(p) for p in objects)

        def run(values):
            # the panel's values written out, so that the recorded line repeats this mesh
            common.run_recorded(__name__, f"triangulate({common.document_ref(doc)}, [{parts}], "
                                          f"h={values['TargetEdgeLength']!r}, "
                                          f"max_area_error={values['MaxAreaError']!r}, sizing={values['Sizing']!r}, "
                                          f"cut_darts={values['CutDarts']!r})")

        start = {"TargetEdgeLength": preferences.value("MeshSize"), "MaxAreaError": preferences.value("MeshAreaError"),
                 "CutDarts": True}
        names = ", ".join(p.Label for p in objects)
        show_panel(OptionsPanel("Triangulate pieces", EDIT_OPTIONS["PieceMesh"], start, run,
                                intro=f"One Piece mesh each for: {names}. Starting values: Edit > Preferences > MTM.",
                                icon_path=icon("TriangulatePieces.svg")))
