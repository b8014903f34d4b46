"""The parametric "Feature line" document objects.

Each one is the intersection of the torso surface with the local plane its rule names
(:func:`MTMWorkbench.cad.feature_lines.feature_line`), built from the points of the
Landmarks object it links, so moving a landmark moves every line through it.
"""

import hashlib
import json

import numpy as np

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
        add("App::PropertyString", "InputsKey", "Result",
            "Fingerprint of the surface, rule and landmarks the line was cut from")
        obj.setEditorMode("InputsKey", 2)
        obj.setPropertyStatus("InputsKey", "Output")

    def execute(self, obj):
        landmarks = obj.Landmarks
        if landmarks is None:
            raise MTMError(obj.Label, "no Landmarks linked")
        rules = load_line_rules(landmarks.RulesFile or LINES_FILE)
        rule = next((r for r in rules["lines"] if r["name"] == obj.LineName), None)
        if rule is None:
            raise MTMError(obj.Label, f"no feature-line rule named {obj.LineName!r}")
        points = landmark_points(landmarks)
        key = inputs_key(landmarks.Surface, rule, points)
        if key == obj.InputsKey and not obj.Shape.isNull():
            return  # a landmark moved that this line does not pass through: it stays as it is
        shape = feature_line(geometry_of(landmarks.Surface), rule, points)
        obj.Shape = shape
        obj.Length = shape.Length
        obj.InputsKey = key


def _names_in(value):
    """Every string anywhere in a rule (its landmark names among them)."""
    if isinstance(value, str):
        return {value}
    if isinstance(value, dict):
        return set().union(*map(_names_in, value.values())) if value else set()
    if isinstance(value, (list, tuple)):
        return set().union(*map(_names_in, value)) if value else set()
    return set()


def inputs_key(surface_obj, rule, points):
    """A fingerprint of what a line is cut from: the surface's poles and knots, the rule, and
    the landmarks the rule names (a line through BP is the same line while BP stays put)."""
    surface = surface_obj.Shape.Faces[0].Surface
    digest = hashlib.sha1(np.asarray(surface.getPoles(), dtype=float).tobytes())
    for knots in (surface.getUKnots(), surface.getVKnots()):
        digest.update(np.asarray(knots, dtype=float).tobytes())
    used = {n: [float(c) for c in points[n]] for n in sorted(_names_in(rule) & set(points))}
    return json.dumps({"surface": digest.hexdigest(), "rule": rule, "points": used}, sort_keys=True)


def make_feature_lines(doc, landmarks_obj, names=None):
    """One Feature line object per rule (or per name in ``names``); returns them in order."""
    rules = load_line_rules(landmarks_obj.RulesFile or LINES_FILE)
    objects = []
    from MTMWorkbench.cad.body_container import place_like

    group = place_like(doc.addObject("App::DocumentObjectGroup", "FeatureLines"), landmarks_obj)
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
