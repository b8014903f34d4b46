"""The Body container: the body-frame objects of a document, turned to face FreeCAD's Front view.

The body frame has the subject facing +Y (``core/frame.py``), and FreeCAD's Front view
looks along +Y, at the subject's back. The objects made in the body frame (scan points,
sections, surface, landmarks, feature lines, pattern pieces and their meshes) go into one
App::Part, "Body", turned half round the vertical: their shapes stay in body-frame
millimetres (what the core computes with and what files and scripts read), and the Front
view shows the subject's front. Flat pieces, pattern sketches and the strain scale lie in
the document's XY plane beside it, outside the container.

A document saved before the container existed has none: its objects keep working, and
:func:`to_body` / :func:`world_box` are the identity for them.
"""

import numpy as np

#: Turned half round the vertical (Z): the subject faces -Y in the document, the Front view.
BODY_TURN_DEG = 180.0

#: The property marking the container (and what a restored document is searched for).
MARKER = "MTMBody"


def body_container(doc, create=True):
    """The document's Body container, made (empty, turned) if it has none and ``create``."""
    import FreeCAD

    for obj in doc.Objects:
        if obj.TypeId == "App::Part" and MARKER in obj.PropertiesList:
            return obj
    if not create:
        return None
    part = doc.addObject("App::Part", "Body")
    part.Label = "Body"
    part.addProperty("App::PropertyBool", MARKER, "MTM", "the MTM Workbench's body-frame objects, turned to face "
                     "FreeCAD's Front view")
    setattr(part, MARKER, True)
    part.setEditorMode(MARKER, 2)  # hidden: nothing for the user to set
    part.Placement = FreeCAD.Placement(FreeCAD.Vector(), FreeCAD.Rotation(FreeCAD.Vector(0, 0, 1), BODY_TURN_DEG))
    return part


def add_to_body(obj):
    """Put a body-frame object into its document's Body container (made on first use)."""
    part = body_container(obj.Document)
    if obj not in part.Group:
        part.addObject(obj)
    return obj


def _container_placement(obj):
    import FreeCAD

    parent = obj.getParentGeoFeatureGroup() if hasattr(obj, "getParentGeoFeatureGroup") else None
    return parent.getGlobalPlacement() if parent is not None else FreeCAD.Placement()


def to_body(obj, point, direction=False):
    """A document (world) point or direction as ``obj``'s own coordinates (its container's)."""
    placement = _container_placement(obj).inverse()
    return placement.Rotation.multVec(point) if direction else placement.multVec(point)


def to_world(obj, point):
    """A point in ``obj``'s coordinates (its container's) in the document's (world) frame."""
    return _container_placement(obj).multVec(point)


def world_box(obj):
    """The bounding box of ``obj``'s geometry (its mesh, points or shape; for faces their tight
    box: a B-spline face's own holds its control points) in the document frame."""
    if obj.isDerivedFrom("Mesh::Feature"):
        box = obj.Mesh.BoundBox
    elif obj.isDerivedFrom("Points::Feature"):
        box = obj.Points.BoundBox
    elif obj.Shape.Faces:
        box = obj.Shape.optimalBoundingBox(False)
    else:  # lines (a sketch): their own box is exact, the optimal one grows by a tolerance
        box = obj.Shape.BoundBox
    return _in_world(obj, box)


def world_box_of_points(obj, points):
    """The bounding box of ``points`` (k, 3), given in ``obj``'s coordinates (a mesh of its
    faces, say: no B-spline face's tight box to compute), in the document frame."""
    import FreeCAD

    points = np.asarray(points, dtype=float).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    return _in_world(obj, FreeCAD.BoundBox(*low, *high))


def _in_world(obj, box):
    """``box`` in ``obj``'s coordinates as a box in the document frame."""
    import FreeCAD

    placement = _container_placement(obj)
    if placement.isIdentity():
        return box
    world = FreeCAD.BoundBox()
    for x in (box.XMin, box.XMax):
        for y in (box.YMin, box.YMax):
            for z in (box.ZMin, box.ZMax):
                world.add(placement.multVec(FreeCAD.Vector(x, y, z)))
    return world


def place_like(obj, source):
    """Put ``obj`` (made from ``source``) in the Body container ``source`` is in, if any:
    what is made in the body frame stays with it, and a document from before the container
    stays as it was."""
    parent = source.getParentGeoFeatureGroup() if hasattr(source, "getParentGeoFeatureGroup") else None
    if parent is not None and MARKER in parent.PropertiesList and obj not in parent.Group:
        parent.addObject(obj)
    return obj
