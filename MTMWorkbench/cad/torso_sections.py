"""The parametric "Torso sections" document object.

Properties a user edits (spacing, samples per section, the symmetrise and convex-hull
switches, the lowest and highest level) drive :func:`MTMWorkbench.core.sections.torso_sections`,
the torso chain's first stage (see :mod:`MTMWorkbench.cad.torso_model`); recompute redraws
the sections as closed B-spline wires and refreshes the measurements.
"""

import json

import numpy as np

from MTMWorkbench.cad import precomputed
from MTMWorkbench.cad.proxies import StatelessProxy, property_adder
from MTMWorkbench.cad.scan_points import body_of
from MTMWorkbench.core.measurements import measure
from MTMWorkbench.core.sections import SectionStack, torso_sections
from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM
from MTMWorkbench.errors import MTMError

MEASUREMENT_PROPERTIES = (
    ("BustGirth", "bust_girth"),
    ("WaistGirth", "waist_girth"),
    ("HipGirth", "hip_girth"),
    ("NeckGirth", "neck_girth"),
    ("BustHeight", "bust_height"),
    ("WaistHeight", "waist_height"),
    ("HipHeight", "hip_height"),
    ("Stature", "stature"),
)


def section_wires(stack):
    """Closed periodic B-spline wires through each section's samples, as a Part compound."""
    import FreeCAD
    import Part

    samples = stack.samples_per_section
    parameters = [i / samples for i in range(samples + 1)]  # shared: fast, exact lofting later
    wires = []
    for section in stack.points:
        curve = Part.BSplineCurve()
        curve.interpolate(Points=[FreeCAD.Vector(*p) for p in section.tolist()], PeriodicFlag=True,
                          Parameters=parameters)
        wires.append(Part.Wire([curve.toShape()]))
    return Part.makeCompound(wires)


class TorsoSections(StatelessProxy):
    """Proxy of the Part::FeaturePython "Torso sections"."""

    EDIT_COMMAND = "MTM_EditObject"  # a double-click edits its options in a task panel

    ICON = "TorsoSections.svg"

    def view_style(self, obj):
        return {"LineColor": (0.1, 0.35, 0.8), "LineWidth": 2.0}

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)

        add("App::PropertyLink", "Scan", "Sections", "Scan points object the sections are cut from")
        add("App::PropertyLength", "Spacing", "Sections", "Distance between sections", 10.0)
        add("App::PropertyIntegerConstraint", "Samples", "Sections", "Samples per section (even)", (128, 8, 1024, 2))
        add("App::PropertyBool", "Symmetrise", "Sections", "Mirror-average each section about the sagittal plane", True)
        add("App::PropertyBool", "ConvexHull", "Sections",
            "Replace each section by its convex hull (tape measure)", True)
        add("App::PropertyLength", "Bottom", "Sections", "Lowest section level (0: the hip level)", 0.0)
        add("App::PropertyLength", "Top", "Sections", "Highest section level (0: the neck base)", 0.0)
        add("App::PropertyInteger", "SectionCount", "Result", "Sections in the stack", 0, read_only=True)
        add("App::PropertyString", "StackJson", "Result",
            "The section stack (MTMWorkbench.SectionStack JSON)", read_only=True)
        for name, _ in MEASUREMENT_PROPERTIES:
            add("App::PropertyLength", name, "Measurements", f"{name} of the scanned body", read_only=True)
        obj.setEditorMode("StackJson", 2)  # hidden: large, for scripts

    def execute(self, obj):
        if obj.Scan is None:
            raise MTMError(obj.Label, "no Scan points object linked")
        body = body_of(obj.Scan)
        measured, stack = (precomputed.call(f, *args, **kwargs)
                           for f, args, kwargs in section_calls(body, sections_options(obj)))
        obj.Shape = section_wires(stack)
        obj.SectionCount = stack.n_sections
        obj.StackJson = json.dumps(stack.to_dict())
        for name, key in MEASUREMENT_PROPERTIES:
            setattr(obj, name, float(getattr(measured, key)))


def sections_options(obj):
    """The sections' options as :func:`torso_sections` takes them, from the object."""
    return dict(spacing=float(obj.Spacing), samples=int(obj.Samples), symmetrise=bool(obj.Symmetrise),
                convex_hull=bool(obj.ConvexHull), bottom=float(obj.Bottom) or None, top=float(obj.Top) or None)


def section_calls(body, options):
    """The two pure calls a Torso sections object makes, its measurements and its stack, each
    ``(function, args, kwargs)`` as :func:`precomputed.call` takes it (a worker may make them
    first, see :func:`MTMWorkbench.cad.import_scan.prepare_import`)."""
    return (measure, (body,), {}), (torso_sections, (body,), dict(options))


def stack_of(obj):
    """The :class:`SectionStack` last computed by a Torso sections object."""
    return SectionStack.from_dict(json.loads(obj.StackJson), source=obj.Label)


def make_torso_sections(doc, scan_obj, spacing=SECTION_SPACING_MM, samples=SECTION_SAMPLES, symmetrise=True,
                        convex_hull=True, name="TorsoSections"):
    """Add a parametric Torso sections object cut from a Scan points object, and compute it."""
    from MTMWorkbench.cad.body_container import place_like

    obj = place_like(doc.addObject("Part::FeaturePython", name), scan_obj)
    TorsoSections(obj)
    obj.Label = "Torso sections"
    obj.Scan = scan_obj
    obj.Spacing = spacing
    obj.Samples = samples
    obj.Symmetrise = symmetrise
    obj.ConvexHull = convex_hull
    obj.Proxy.attach_view(obj)
    doc.recompute()
    return obj


def torso_girth_check(obj):
    """Perimeters of the drawn wires, shape (N,), mm: what a user can measure in FreeCAD."""
    return np.array([w.Length for w in obj.Shape.Wires])
