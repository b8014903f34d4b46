"""The torso model: sections, surface, landmarks and feature lines of one body, by script.

The torso chain is four stage functions: prepared body -> section stack
(:func:`MTMWorkbench.core.sections.torso_sections`) -> torso surface
(:func:`MTMWorkbench.cad.torso_surface.skin_sections`) -> landmarks
(:func:`MTMWorkbench.cad.feature_lines.place_landmarks`) -> feature lines
(:func:`MTMWorkbench.cad.feature_lines.feature_line`, one per rule). :func:`build_torso_model`
calls them in a row (the CLI, the benchmarks, FreeCADCmd scripts); the document objects
(Torso sections, Torso surface, Landmarks, Feature line: the GUI and ``run``) each call one,
so both give the same torso (``tests/test_torso_document.py`` holds them to it).
"""

from dataclasses import dataclass, field
from typing import Dict

import numpy as np

from MTMWorkbench.cad.freecad_env import ensure_freecad

ensure_freecad()  # Part must be importable before the geometry modules use it

from MTMWorkbench.cad.feature_lines import (  # noqa: E402
    TorsoGeometry, all_feature_lines, load_line_rules, place_landmarks)
from MTMWorkbench.cad.torso_surface import half_torso_face, skin_sections  # noqa: E402
from MTMWorkbench.core.landmarks import LANDMARKS, read_landmarks  # noqa: E402
from MTMWorkbench.core.measurements import measure  # noqa: E402
from MTMWorkbench.core.sections import torso_sections  # noqa: E402
from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM  # noqa: E402


@dataclass
class TorsoModel:
    """Everything known about one torso, body-frame mm.

    Attributes
    ----------
    body : ScanPoints
    measurements : Measurements
    stack : SectionStack
    surface : Part.BSplineSurface
        The whole torso; ``half_face`` is its right half (+X).
    landmarks : dict name -> ndarray (3,)
        On the surface; ``SNP_L`` is the mirror of SNP.
    lines : dict name -> Part.Edge or Part.Wire
    given : dict
        The landmarks the user set (they override detection).
    missing : dict
        With ``build_torso_model(partial=True)``: name -> one-line reason for each
        landmark that could not be placed and ``"line <name>"`` for each line that could
        not be built; empty when everything was.
    """

    body: object
    measurements: object
    stack: object
    surface: object
    half_face: object
    geometry: TorsoGeometry
    landmarks: Dict[str, np.ndarray]
    lines: Dict[str, object]
    given: Dict[str, np.ndarray] = field(default_factory=dict)
    missing: Dict[str, str] = field(default_factory=dict)

    def line_lengths(self):
        return {name: float(shape.Length) for name, shape in self.lines.items()}

    def landmarks_in_file_axes(self):
        """Landmarks in the scan's own axes and origin, in mm (what users read off their scan)."""
        frame = self.body.frame
        return {name: frame.points_to_file_axes_mm(p[None])[0] for name, p in self.landmarks.items()
                if name in LANDMARKS}


def document_torso_model(landmarks_obj, line_objs=None):
    """The torso model a document's computed objects hold (Scan points, Torso sections,
    Torso surface, Landmarks and, if given, Feature line objects; without them the lines
    are built from the Landmarks' rules).

    The same stages as :func:`build_torso_model`, read off the document: what the run and
    the Pattern pieces object cut and flatten the pieces of.
    """
    from MTMWorkbench.cad.landmark_objects import geometry_of, landmark_points, parse_point
    from MTMWorkbench.cad.scan_points import body_of
    from MTMWorkbench.cad.torso_sections import stack_of
    from MTMWorkbench.core.schemes import LINES_FILE

    surface_obj = landmarks_obj.Surface
    body = body_of(surface_obj.Sections.Scan)
    geometry = geometry_of(surface_obj)  # given landmarks off the surface: refused by the Landmarks object
    points = landmark_points(landmarks_obj)
    if line_objs is None:
        lines = all_feature_lines(geometry, points, load_line_rules(landmarks_obj.RulesFile or LINES_FILE))
    else:
        lines = {obj.LineName: obj.Shape for obj in line_objs}
    return TorsoModel(body=body, measurements=measure(body), stack=stack_of(surface_obj.Sections),
                      surface=geometry.surface, half_face=surface_obj.Shape, geometry=geometry, landmarks=points,
                      lines=lines,
                      given={name: parse_point(text, name) for name, text in dict(landmarks_obj.Given).items()})


def build_torso_model(body, spacing=SECTION_SPACING_MM, samples=SECTION_SAMPLES, landmarks=None, landmarks_file=None,
                      rules=None, partial=False):
    """Sections, surface, landmarks and lines of a prepared body.

    Parameters
    ----------
    body : MTMWorkbench.core.body.ScanPoints
    spacing, samples : section spacing (mm) and samples per section
    landmarks : dict name -> (3,), optional
        User landmarks in the body frame (override detection).
    landmarks_file : str, optional
        JSON landmarks in the scan's axes (mm); merged under ``landmarks``.
    rules : dict, optional
        Feature-line rules (default ``schemes/feature_lines.json``).
    partial : bool
        Carry on past landmarks and lines that cannot be made: they are left out and
        listed in the model's ``missing`` (see `place_landmarks`).

    Returns
    -------
    TorsoModel

    Raises
    ------
    GeometryError
        A landmark given off the surface; (without ``partial``) a landmark or line that
        cannot be made, naming it and how to give it by hand.
    """
    given = {}
    if landmarks_file:
        given.update(read_landmarks(landmarks_file, body.frame))
    given.update({k: np.asarray(v, dtype=float) for k, v in (landmarks or {}).items()})
    measured = measure(body)
    stack = torso_sections(body, spacing=spacing, samples=samples)
    surface = skin_sections(stack.points, stack.heights)
    geometry = TorsoGeometry(surface)
    rules = rules or load_line_rules()
    where = landmarks_file or "landmarks"
    missing = {}
    if partial:
        points, missing = place_landmarks(geometry, body, measured, rules=rules, given=given, partial=True,
                                          source=where)
        lines, missing_lines = all_feature_lines(geometry, points, rules=rules, partial=True)
        missing.update(missing_lines)
    else:
        points = place_landmarks(geometry, body, measured, rules=rules, given=given, source=where)
        lines = all_feature_lines(geometry, points, rules=rules)
    return TorsoModel(body=body, measurements=measured, stack=stack, surface=surface,
                      half_face=half_torso_face(surface), geometry=geometry, landmarks=points,
                      lines=lines, given=given, missing=missing)
