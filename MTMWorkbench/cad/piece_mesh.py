"""The "Piece mesh" document object: a pattern piece's face triangulated by the advancing front.

A ``Mesh::FeaturePython`` linked to a Part object (optionally to some of its faces): on
recompute it meshes the faces with :func:`MTMWorkbench.cad.face_mesher.mesh_faces` (one
shared edge book, so faces of one object join without cracks), stores the triangles in
its ``Mesh`` and the quality figures in read-only properties. Changing the target edge
length or the sizing remeshes; so does a change of the linked object.
"""

import json

import numpy as np

from MTMWorkbench.cad.proxies import StatelessProxy, property_adder
from MTMWorkbench.defaults import MESH_MAX_AREA_ERROR, MESH_SIZE_MM
from MTMWorkbench.errors import GeometryError

SIZING = ["curvature", "uniform"]


def source_faces(link):
    """The faces a Piece mesh meshes: the sub-elements named in its link, else all faces.

    Parameters
    ----------
    link : tuple (obj, [sub-element names]) or None
        An ``App::PropertyLinkSub`` value.

    Returns
    -------
    list of Part.Face
    """
    if not link or link[0] is None:
        raise GeometryError("Piece mesh", "no Part object linked (Source)")
    obj, subs = link[0], [s for s in (link[1] or []) if s]
    shape = getattr(obj, "Shape", None)
    if shape is None or shape.isNull():
        raise GeometryError(obj.Label, "the linked object has no shape")
    faces = [shape.getElement(s) for s in subs if s.startswith("Face")] if subs else list(shape.Faces)
    if not faces:
        raise GeometryError(obj.Label, "the linked object has no faces to mesh")
    return faces


def pattern_piece_spec(obj):
    """(piece dict for :mod:`pieces`, its scheme) of a Pattern piece object, else (None, None)."""
    parent = getattr(obj, "Pieces", None)
    if parent is None or not getattr(obj, "PieceName", "") or getattr(parent, "Landmarks", None) is None:
        return None, None
    from MTMWorkbench.cad.landmark_objects import landmark_points
    from MTMWorkbench.cad.pattern_pieces import scheme_of

    scheme = scheme_of(parent)
    if obj.PieceName not in scheme.piece_names:
        return None, None
    spec = scheme.piece(obj.PieceName)
    return {"name": obj.PieceName, "boundary": list(spec.boundary), "spec": spec,
            "points": landmark_points(parent.Landmarks)}, scheme


def pattern_piece_edge_names(obj, faces):
    """Edge hash -> stretch name ("SNP-SP") when ``obj`` is one Pattern piece, so that the
    mesh's boundary lines carry the scheme's names (structure and fold lines by name)."""
    piece, _ = pattern_piece_spec(obj)
    if piece is None or len(faces) != 1:
        return None
    from MTMWorkbench.cad.flat_scheme import stretch_names

    return stretch_names({piece["name"]: dict(piece, face=faces[0])})


def mesh_of(vertices, triangles):
    """A FreeCAD Mesh with these vertices (n, 3) mm, in order, and triangles (m, 3)."""
    import FreeCAD
    import Mesh

    return Mesh.Mesh(([FreeCAD.Vector(*p) for p in np.asarray(vertices).tolist()],
                      [tuple(t) for t in np.asarray(triangles).tolist()]))


class PieceMesh(StatelessProxy):
    """Proxy of the Mesh::FeaturePython "Piece mesh"."""

    EDIT_COMMAND = "MTM_EditObject"  # a double-click edits its options in a task panel

    ICON = "TriangulatePieces.svg"

    def view_style(self, obj):
        return {"DisplayMode": "Flat Lines"}

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)
        add("App::PropertyLinkSub", "Source", "Piece mesh", "Part object (or some of its faces) to triangulate")
        add("App::PropertyLength", "TargetEdgeLength", "Piece mesh",
            "Target edge length h (with curvature sizing: the largest)", 10.0)
        add("App::PropertyEnumeration", "Sizing", "Piece mesh",
            "curvature: finer where flat triangles would lose area; uniform: h everywhere")
        if not obj.Sizing:
            obj.Sizing = list(SIZING)
            obj.Sizing = SIZING[0]
        add("App::PropertyFloat", "MaxAreaError", "Piece mesh",
            "Curvature sizing: the share of the area flat triangles may lose where the surface curves "
            "(smaller: finer)", MESH_MAX_AREA_ERROR)
        add("App::PropertyBool", "CutDarts", "Piece mesh",
            "Cut the scheme's darts of a Pattern piece into the mesh (its flattening opens them)", True)
        add("App::PropertyStringList", "Darts", "Quality", "The scheme's darts cut into the mesh", read_only=True)
        add("App::PropertyStringList", "DartsLeftOut", "Quality",
            "The scheme's darts of the piece not cut, and why", read_only=True)
        add("App::PropertyInteger", "Triangles", "Quality", "Triangles in the mesh", read_only=True)
        add("App::PropertyInteger", "Vertices", "Quality", "Vertices in the mesh", read_only=True)
        add("App::PropertyAngle", "MinAngle", "Quality", "Smallest angle of any triangle", read_only=True)
        add("App::PropertyFloat", "PercentAbove30", "Quality",
            "Share of triangles whose smallest angle is 30 degrees or more, %", read_only=True)
        add("App::PropertyFloat", "AreaError", "Quality",
            "Mesh area against the exact area of the faces, %", read_only=True)
        add("App::PropertyArea", "FaceArea", "Quality", "Exact area of the faces (quadrature)", read_only=True)
        add("App::PropertyArea", "MeshArea", "Quality", "Area of the triangles", read_only=True)
        add("App::PropertyFloat", "Seconds", "Quality", "Time the last meshing took, s", read_only=True)
        add("App::PropertyString", "BoundaryJson", "Quality",
            "Mesh vertex indices along each named edge (JSON)", read_only=True)
        obj.setEditorMode("BoundaryJson", 2)  # hidden: for scripts

    def execute(self, obj):
        meshes, cut, uncut = self.compute(obj)
        self.store(obj, list(meshes.values()))
        obj.Darts = [d.name for d in cut]
        obj.DartsLeftOut = [f"{name}: {why}" for name, why in uncut.items()]

    @staticmethod
    def compute(obj):
        """The meshes of the object's faces from its source and properties, touching
        nothing: (name -> PieceMeshResult, darts cut, dart name -> why left out). Under
        :func:`MTMWorkbench.cad.precomputed.collecting` it stops at the first advancing
        front not yet made (see :func:`mesh_ahead`)."""
        from MTMWorkbench.cad.face_mesher import mesh_faces

        faces = source_faces(obj.Source)
        h, bound = float(obj.TargetEdgeLength), float(obj.MaxAreaError)
        if not h > 0:
            raise GeometryError(obj.Label, "the target edge length must be positive")
        if not 0 < bound < 1:
            raise GeometryError(obj.Label, f"the area bound MaxAreaError must lie between 0 and 1, not {bound:g}")
        options = dict(h=h, size_function="curvature" if obj.Sizing == "curvature" else None, max_area_error=bound,
                       edge_names=pattern_piece_edge_names(obj.Source[0], faces))
        piece, scheme = pattern_piece_spec(obj.Source[0])
        darts = [d for d in scheme.darts if d.piece == piece["name"]] \
            if piece is not None and len(faces) == 1 and obj.CutDarts else []
        if darts:  # as a scheme's run cuts them (a dart the mesher cannot take is left out)
            from MTMWorkbench.cad.flat_scheme import mesh_with_darts

            meshes, cut, uncut = mesh_with_darts({piece["name"]: dict(piece, face=faces[0])}, darts, piece["points"],
                                                 **options)
        else:
            meshes, cut, uncut = mesh_faces(faces, **options), [], {}
        return meshes, cut, uncut

    @staticmethod
    def store(obj, meshes):
        """Set the results from the PieceMeshResult objects already made (:func:`mesh_faces`)."""
        from MTMWorkbench.cad.face_mesher import join_meshes

        vertices, triangles, boundary = join_meshes(meshes)
        obj.Mesh = mesh_of(vertices, triangles)
        angles = np.concatenate([_min_angles(m) for m in meshes])
        face_area = sum(m.stats["face_area"] for m in meshes)
        mesh_area = sum(m.stats["area"] for m in meshes)
        obj.Triangles = int(len(triangles))
        obj.Vertices = int(len(vertices))
        obj.MinAngle = float(angles.min())
        obj.PercentAbove30 = 100.0 * float(np.mean(angles >= 30.0))
        obj.FaceArea = face_area
        obj.MeshArea = mesh_area
        obj.AreaError = 100.0 * (mesh_area / face_area - 1.0)
        obj.Seconds = float(sum(m.stats["seconds"] for m in meshes))
        obj.BoundaryJson = json.dumps({name: nodes.tolist() for name, nodes in boundary.items()})


def _min_angles(mesh):
    from MTMWorkbench.core.meshing.quality import min_angles

    return min_angles(mesh.vertices, mesh.triangles)


def make_piece_mesh(doc, source, h=MESH_SIZE_MM, sizing="curvature", faces=(), name="PieceMesh",
                    max_area_error=MESH_MAX_AREA_ERROR, cut_darts=True):
    """Add a Piece mesh of ``source`` (a Part object; ``faces`` e.g. ["Face2"], default all):
    ``h`` the largest edge, mm, ``max_area_error`` the curvature sizing's bound;
    ``cut_darts``: a Pattern piece's scheme darts are cut into it."""
    from MTMWorkbench.cad.body_container import place_like

    obj = place_like(doc.addObject("Mesh::FeaturePython", name), source)
    PieceMesh(obj)
    obj.Label = f"{source.Label} mesh"
    obj.Source = (source, list(faces))
    obj.TargetEdgeLength = h
    obj.Sizing = sizing
    obj.MaxAreaError = max_area_error
    obj.CutDarts = bool(cut_darts)
    obj.Proxy.attach_view(obj)
    return obj


def mesh_ahead(objects, run_jobs):
    """Run the advancing fronts of new Piece meshes in ``run_jobs`` (a worker, see
    ``commands.background``) before their recompute picks the meshes up
    (:func:`~MTMWorkbench.cad.precomputed.run_ahead`: each object's OCC work is done here,
    on the GUI thread, up to its first front; a second face's front, or a second try
    without a dart the mesher could not take, is made by the recompute)."""
    from MTMWorkbench.cad import precomputed

    precomputed.run_ahead([(obj.Label, lambda obj=obj: PieceMesh.compute(obj)) for obj in objects], run_jobs)


def make_piece_meshes(doc, part_objects, h=MESH_SIZE_MM, sizing="curvature", max_area_error=MESH_MAX_AREA_ERROR,
                      cut_darts=True):
    """One Piece mesh per Part object, then one recompute; the new objects in order.

    Raises
    ------
    GeometryError
        A piece could not be meshed (its object stays in the document, marked Invalid,
        unless the caller undoes the transaction).
    """
    objects = [make_piece_mesh(doc, part, h=h, sizing=sizing, max_area_error=max_area_error, cut_darts=cut_darts)
               for part in part_objects]
    doc.recompute()
    failed = [o for o in objects if "Invalid" in o.State]
    if failed:
        raise GeometryError(failed[0].Label, "the piece could not be meshed (see the report view)")
    return objects
