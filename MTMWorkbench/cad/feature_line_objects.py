"""The parametric "Feature line" document objects.

Each one is the intersection of the torso surface with the local plane its rule names
(:func:`MTMWorkbench.cad.feature_lines.feature_line`), built from the points of the
Landmarks object it links, so moving a landmark moves every line through it.
"""

from MTMWorkbench.cad.feature_lines import feature_line, load_line_rules
from MTMWorkbench.cad.landmark_objects import geometry_of, landmark_points
from MTMWorkbench.cad.proxies import StatelessProxy, property_adder
from MTMWorkbench.core.schemes import LINES_FILE
from MTMWorkbench.errors import MTMError


class FeatureLine(StatelessProxy):
    """Proxy of a Part::FeaturePython "Feature line"."""

    ICON = "FeatureLine.svg"

    def view_style(self, obj):
        return {"LineColor": (0.8, 0.2, 0.1), "LineWidth": 3.0}

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)
        add("App::PropertyLink", "Landmarks", "Line", "Landmarks object the line is built from")
        add("App::PropertyString", "LineName", "Line", "Name of the line in the rules, e.g. SNP-SP")
        add("App::PropertyLength", "Length", "Result", "Length of the line on the surface", read_only=True)

    def execute(self, obj):
        landmarks = obj.Landmarks
        if landmarks is None:
            raise MTMError(obj.Label, "no Landmarks linked")
        rules = load_line_rules(landmarks.RulesFile or LINES_FILE)
        rule = next((r for r in rules["lines"] if r["name"] == obj.LineName), None)
        if rule is None:
            raise MTMError(obj.Label, f"no feature-line rule named {obj.LineName!r}")
        shape = feature_line(geometry_of(landmarks.Surface), rule, landmark_points(landmarks))
        obj.Shape = shape
        obj.Length = shape.Length


def make_feature_lines(doc, landmarks_obj, names=None):
    """One Feature line object per rule (or per name in ``names``); returns them in order."""
    rules = load_line_rules(landmarks_obj.RulesFile or LINES_FILE)
    objects = []
    group = doc.addObject("App::DocumentObjectGroup", "FeatureLines")
    group.Label = "Feature lines"
    for rule in rules["lines"]:
        if names and rule["name"] not in names:
            continue
        obj = doc.addObject("Part::FeaturePython", "Line")
        FeatureLine(obj)
        obj.Label = rule["name"]
        obj.LineName = rule["name"]
        obj.Landmarks = landmarks_obj
        obj.Proxy.attach_view(obj)
        group.addObject(obj)
        objects.append(obj)
    return objects
