"""The "Scan points" document object: the cleaned body scan in the body frame."""

import json

import numpy as np

from MTMWorkbench.cad.view_providers import attach_icon
from MTMWorkbench.core.body import body_from_points
from MTMWorkbench.core.frame import BodyFrame
from MTMWorkbench.errors import GeometryError

_BODY_CACHE = {}


def make_scan_points(doc, body, name="ScanPoints"):
    """Add a Points::Feature holding ``body``'s cleaned points, with its frame and source.

    Parameters
    ----------
    doc : FreeCAD.Document
    body : MTMWorkbench.core.body.ScanPoints

    Returns
    -------
    The new document object.
    """
    import Points

    from MTMWorkbench.cad.body_container import add_to_body

    obj = add_to_body(doc.addObject("Points::Feature", name))
    cloud = Points.Points()
    cloud.addPoints([tuple(p) for p in body.points.tolist()])
    obj.Points = cloud
    obj.addProperty("App::PropertyFile", "SourceFile", "Scan", "The scan file the points were read from")
    obj.addProperty("App::PropertyString", "FrameJson", "Scan",
                    "Body frame: unit, axes and the map to the file's coordinates")
    obj.addProperty("App::PropertyInteger", "RawPoints", "Scan", "Points in the file")
    obj.addProperty("App::PropertyInteger", "OutliersRemoved", "Scan", "Points removed as outliers")
    obj.addProperty("App::PropertyStringList", "Warnings", "Scan", "What the reader had to repair")
    obj.addProperty("App::PropertyMap", "GivenLevels", "Scan",
                    "Landmarks that gave the body's levels by hand (CROTCH, SXP, SP, SNP): name -> 'x y z' "
                    "(mm, body frame)")
    obj.SourceFile = body.source
    obj.FrameJson = json.dumps(body.frame.to_dict())
    obj.RawPoints = body.n_raw
    obj.OutliersRemoved = body.n_outliers
    obj.Warnings = list(body.warnings)
    obj.GivenLevels = {name: " ".join(repr(float(c)) for c in p) for name, p in getattr(body, "given", {}).items()}
    for prop in ("FrameJson", "RawPoints", "OutliersRemoved", "Warnings", "GivenLevels"):
        obj.setEditorMode(prop, 1)  # read-only
    attach_icon(obj, "ScanPoints.svg", PointSize=1.0, ShapeColor=(0.75, 0.75, 0.78), Transparency=60)
    _BODY_CACHE[_key(obj)] = body
    return obj


def _key(obj):
    return (obj.Document.Name, obj.Name, obj.FrameJson, len(obj.Points.Points), tuple(sorted(_given(obj).items())))


def _given(obj):
    """The Scan points' given levels, name -> 'x y z' (documents made before they were kept have none)."""
    return dict(getattr(obj, "GivenLevels", None) or {})


def body_of(obj):
    """The prepared body (levels found) of a Scan points object, computed once per content."""
    key = _key(obj)
    if key not in _BODY_CACHE:
        points = np.array([(p.x, p.y, p.z) for p in obj.Points.Points], dtype=float)
        if len(points) == 0:
            raise GeometryError(obj.Label, "the scan points object holds no points")
        frame = BodyFrame.from_dict(json.loads(obj.FrameJson))
        given = {name: np.array([float(c) for c in text.split()]) for name, text in _given(obj).items()}
        _BODY_CACHE[key] = body_from_points(points, frame, obj.SourceFile or obj.Label,
                                            n_raw=obj.RawPoints, warnings=list(obj.Warnings), given=given)
    return _BODY_CACHE[key]
