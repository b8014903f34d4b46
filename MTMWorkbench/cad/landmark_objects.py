"""The parametric "Landmarks" document object.

Landmarks hang off a Torso surface object; every Feature line
(:mod:`MTMWorkbench.cad.feature_line_objects`) hangs off the Landmarks.
A user moves a landmark by setting it in ``Given`` (a map name -> "x y z", body frame,
mm), from a script or with the GUI's landmark panel; recompute places it on the surface
and every line that uses it follows.
"""

import numpy as np

from MTMWorkbench.cad.feature_lines import TorsoGeometry, load_line_rules, place_landmarks
from MTMWorkbench.cad.proxies import StatelessProxy, property_adder
from MTMWorkbench.core.landmarks import LANDMARKS
from MTMWorkbench.core.measurements import measure
from MTMWorkbench.core.schemes import LINES_FILE
from MTMWorkbench.errors import MTMError

_GEOMETRY_CACHE = {}


def geometry_of(surface_obj):
    """TorsoGeometry of a Torso surface object's (untrimmed) B-spline surface, cached."""
    face = surface_obj.Shape.Faces[0]
    key = (surface_obj.Document.Name, surface_obj.Name, round(face.Surface.toShape().Area, 6))
    if key not in _GEOMETRY_CACHE:
        _GEOMETRY_CACHE.clear()  # one surface at a time is plenty
        _GEOMETRY_CACHE[key] = TorsoGeometry(face.Surface)
    return _GEOMETRY_CACHE[key]


def format_point(point):
    return " ".join(f"{c:.4f}" for c in point)


def parse_point(text, name):
    from MTMWorkbench.errors import MTMError

    try:
        values = np.array([float(v) for v in text.replace(",", " ").split()])
    except ValueError:
        values = np.array([])
    if values.shape != (3,) or not np.isfinite(values).all():
        raise MTMError("landmarks", f"landmark {name} must be three numbers 'x y z' (mm), not {text!r}")
    return values


class Landmarks(StatelessProxy):
    """Proxy of the Part::FeaturePython "Landmarks"."""

    ICON = "Landmarks.svg"
    VIEW_PROVIDER = "LabelledPointsViewProvider"  # each point with its name
    #: Double-clicking the object in the tree opens this command (commands/landmarks_panel.py).
    EDIT_COMMAND = "MTM_EditLandmarks"

    def view_style(self, obj):
        return {"PointSize": 8.0, "PointColor": (0.85, 0.1, 0.1)}

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)
        add("App::PropertyLink", "Surface", "Landmarks", "Torso surface the landmarks lie on")
        add("App::PropertyMap", "Given", "Landmarks", "Landmarks set by the user: name -> 'x y z' (mm, body frame)")
        add("App::PropertyFile", "RulesFile", "Landmarks", "Feature-line rules (JSON)", LINES_FILE)
        add("App::PropertyStringList", "Names", "Result", "Landmark names", read_only=True)
        add("App::PropertyVectorList", "Points", "Result", "Landmark positions on the surface (mm)", read_only=True)

    def execute(self, obj):
        import FreeCAD
        import Part

        points = self.compute(obj)
        names = [n for n in LANDMARKS if n in points]
        obj.Names = names
        obj.Points = [FreeCAD.Vector(*points[n]) for n in names]
        obj.Shape = Part.makeCompound([Part.Vertex(*points[n]) for n in names])

    @staticmethod
    def compute(obj):
        """The landmarks (name -> ndarray (3,), mm) from the object's surface, body and
        given points, touching nothing; the placing itself is pure and may have been made
        ahead in a worker (:func:`landmarks_ahead`)."""
        from MTMWorkbench.cad import precomputed
        from MTMWorkbench.cad.scan_points import body_of

        if obj.Surface is None:
            raise MTMError(obj.Label, "no Torso surface linked")
        body = body_of(obj.Surface.Sections.Scan)
        given = {name: parse_point(text, name) for name, text in dict(obj.Given).items()}
        return precomputed.call(place_landmarks, geometry_of(obj.Surface), body, measure(body),
                                rules=load_line_rules(obj.RulesFile or LINES_FILE), given=given,
                                source="given landmarks")

    def point(self, obj, name):
        return np.array(tuple(obj.Points[list(obj.Names).index(name)]))


def landmarks_ahead(objects, run_jobs):
    """Place the landmarks of Landmarks objects in ``run_jobs`` (a worker, see
    ``commands.background``) before their recompute picks them up; their Torso surfaces
    must be computed (OCC, on the GUI thread) first."""
    from MTMWorkbench.cad import precomputed

    precomputed.run_ahead([(obj.Label, lambda obj=obj: Landmarks.compute(obj)) for obj in objects], run_jobs)


def landmark_points(obj):
    """name -> ndarray (3,) of a Landmarks object, with SNP_L for the neckline planes."""
    from MTMWorkbench.core.landmarks import mirror

    points = {n: np.array(tuple(p)) for n, p in zip(obj.Names, obj.Points)}
    if "SNP" in points:
        points["SNP_L"] = mirror(points["SNP"])
    return points


def set_landmark(obj, name, point):
    """Move one landmark (body-frame mm) of a Landmarks object; recompute to apply."""
    if name not in LANDMARKS:
        from MTMWorkbench.errors import MTMError

        raise MTMError("landmarks", f"unknown landmark {name!r}")
    given = dict(obj.Given)
    given[name] = format_point(point)
    obj.Given = given


def make_landmarks(doc, surface_obj, given=None, name="Landmarks"):
    from MTMWorkbench.cad.body_container import place_like

    obj = place_like(doc.addObject("Part::FeaturePython", name), surface_obj)
    Landmarks(obj)
    obj.Label = "Landmarks"
    obj.Surface = surface_obj
    if given:
        obj.Given = {k: format_point(v) for k, v in given.items()}
    obj.Proxy.attach_view(obj)
    return obj


def __getattr__(name):
    # Documents saved before the Feature line proxy had its own module name this one as its home.
    if name == "FeatureLine":
        from MTMWorkbench.cad.feature_line_objects import FeatureLine

        return FeatureLine
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
