"""A ``run``'s ``model.FCStd``: the chain's objects holding the results already computed, laid
out to be read when it is opened in the GUI.

What the model shows (its objects' ``Visibility``, which a document saved without a GUI
keeps): the scheme's pieces on the body in their colours, the Flat pieces in a row beside
the body in their strain colours with the :mod:`strain scale <MTMWorkbench.cad.
strain_legend>`, and the pattern sketches with their labels in a row behind them; the scan,
sections, surface, landmarks, feature lines and 3D meshes are there but hidden. Icons and
view styles come back when the GUI opens it (each proxy's ``onDocumentRestored``).
"""

import os

import numpy as np

from MTMWorkbench.cad.flat_piece import LAYOUT_GAP, FlatPiece
from MTMWorkbench.cad.pattern_pieces import TorsoPiece
from MTMWorkbench.cad.strain_legend import StrainLegend


def folder_name(scheme_name):
    """The scheme's name as a file name: its folder in a run's output, its objects' names."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in scheme_name)


def _box(objects):
    """Bounding box of the objects' meshes or shapes (a B-spline face's own box is loose:
    it holds the control points)."""
    import FreeCAD

    from MTMWorkbench.cad.body_container import world_box

    box = FreeCAD.BoundBox()
    for obj in objects:
        box.add(world_box(obj))  # in the document's frame: the body's objects are turned
    return box


def lay_out_flat_pieces(flats, x, y, z=0.0):
    """Place ``flats`` in a row along +X from (x, y) on the plane at height z, LAYOUT_GAP
    apart; the row's bounding box."""
    import FreeCAD

    for flat in flats:
        box = flat.Mesh.BoundBox
        base = flat.Placement.Base
        flat.Placement = FreeCAD.Placement(FreeCAD.Vector(x - (box.XMin - base.x), y - (box.YMin - base.y), z),
                                           FreeCAD.Rotation())
        x = flat.Mesh.BoundBox.XMax + LAYOUT_GAP
    return _box(flats)


def show_results_only(doc):
    """Hide every object but the results a reader looks at first: the pieces on the body,
    the Flat pieces and their strain scale, the pattern sketches and their texts."""
    shown = (TorsoPiece, FlatPiece, StrainLegend)
    for obj in doc.Objects:
        # groups and the Body container show what they hold (hidden, they would hide it all)
        if obj.TypeId in ("App::DocumentObjectGroup", "Spreadsheet::Sheet", "App::Part", "App::Origin",
                          "App::Line", "App::Plane"):
            continue
        keep = isinstance(getattr(obj, "Proxy", None), shown) or obj.TypeId in (
            "Sketcher::SketchObject", "App::Annotation")
        obj.Visibility = keep


def save_run_model(doc, folder, landmarks_obj, scheme, pieces, results, pattern, report, ease):
    """Add the scheme's objects (holding the results already computed), save a copy as
    ``folder/model.FCStd``, take them out again; the file's path."""
    import FreeCAD

    from MTMWorkbench.cad.body_container import world_box_of_points
    from MTMWorkbench.cad.flat_piece import make_flat_piece
    from MTMWorkbench.cad.pattern_pieces import make_pattern_pieces, set_ease
    from MTMWorkbench.cad.pattern_sketch import make_pattern_sketches
    from MTMWorkbench.cad.piece_mesh import PieceMesh, make_piece_mesh
    from MTMWorkbench.cad.report_sheet import make_report_sheet
    from MTMWorkbench.cad.strain_legend import make_strain_legend

    before = {o.Name for o in doc.Objects}
    visible = {o.Name: o.Visibility for o in doc.Objects}
    try:
        areas = [results[name].mesh.stats["face_area"] for name in pieces]
        parent, children = make_pattern_pieces(doc, landmarks_obj, scheme.source, pieces=pieces, areas=areas)
        set_ease(parent, ease)  # a recompute of the model's Flat pieces keeps the run's ease
        parent.purgeTouched()
        flats = {}
        for child in children:
            r = results[child.PieceName]
            mesh_obj = make_piece_mesh(doc, child)
            PieceMesh.store(mesh_obj, [r.mesh])
            mesh_obj.purgeTouched()
            flat_obj = make_flat_piece(doc, mesh_obj)  # the run's settings: pattern_piece_defaults
            FlatPiece.store(flat_obj, r.flat, len(r.mesh.vertices))
            flat_obj.purgeTouched()
            flats[child.PieceName] = flat_obj
        # beside the body at the height of its lowest level: the Flat pieces in a row, their
        # strain scale after them, the sketches behind
        # the meshes' nodes lie on the pieces' faces: their box, not the faces' tight one (0.14 s)
        body = world_box_of_points(children[0], np.vstack([results[c.PieceName].mesh.vertices for c in children]))
        row = lay_out_flat_pieces(list(flats.values()), body.XMax + LAYOUT_GAP, body.YMin, body.ZMin)
        for flat in flats.values():
            flat.purgeTouched()  # moved, not changed
        strain_range = max((float(f.StrainRange) for f in flats.values()), default=2.0)
        make_strain_legend(doc, strain_range, FreeCAD.Placement(
            FreeCAD.Vector(row.XMax + LAYOUT_GAP, row.YMin, body.ZMin), FreeCAD.Rotation()), height=row.YLength)
        xmin, ymin = pattern.bounds()[:2]
        behind = FreeCAD.Placement(FreeCAD.Vector(row.XMin - xmin, row.YMax + LAYOUT_GAP - ymin, body.ZMin),
                                   FreeCAD.Rotation())
        make_pattern_sketches(doc, pattern, group_name=f"Pattern_{folder_name(scheme.name)}", sources=flats,
                              placement=behind)
        make_report_sheet(doc, report, name=f"Report_{folder_name(scheme.name)}")
        show_results_only(doc)
        doc.recompute()
        path = os.path.join(folder, "model.FCStd")
        doc.saveCopy(path)
        write_view_visibility(path, doc)
        return path
    finally:
        for obj in list(doc.Objects):
            if obj.Name not in before:
                doc.removeObject(obj.Name)
        for obj in doc.Objects:  # the run's document goes on to the next scheme as it was
            obj.Visibility = visible[obj.Name]


def write_view_visibility(path, doc):
    """Add to the saved ``path`` the GuiDocument.xml a GUI would write, holding only each
    object's Visibility: a document saved without a GUI has none, and FreeCAD 0.20's GUI then
    opens it with most objects hidden, whatever their own Visibility says. (FreeCAD reads
    it after the objects' data files, where it is appended; ``<Expand />`` must be there.)"""
    import zipfile
    from xml.sax.saxutils import quoteattr

    entries = "".join(
        f'        <ViewProvider name={quoteattr(obj.Name)} expanded="0">\n'
        '            <Properties Count="1" TransientCount="0">\n'
        '                <Property name="Visibility" type="App::PropertyBool" status="1">\n'
        f'                    <Bool value="{"true" if obj.Visibility else "false"}"/>\n'
        '                </Property>\n'
        '            </Properties>\n'
        '        </ViewProvider>\n' for obj in doc.Objects)
    xml = ("<?xml version='1.0' encoding='utf-8'?>\n"
           '<Document SchemaVersion="1" HasExpansion="1">\n'
           '    <Expand />\n'
           f'    <ViewProviderData Count="{len(doc.Objects)}">\n{entries}    </ViewProviderData>\n'
           '</Document>\n')
    with zipfile.ZipFile(path, "a", compression=zipfile.ZIP_DEFLATED) as archive:
        if "GuiDocument.xml" not in archive.namelist():  # saved from a GUI, it has its own
            archive.writestr("GuiDocument.xml", xml)
