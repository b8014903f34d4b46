"""Torso surface: an OCC B-spline surface skinned exactly through the section stack.

Skinning recipe (exact and fast): every section is interpolated by a periodic cubic
B-spline with the same parameters u_i = i / M, so all sections share one knot vector;
then each column of poles is interpolated along the height with shared parameters. Since
interpolation with fixed parameters is linear in the data, the iso-curve v = v_k of the
surface *is* the B-spline of section k. Sample 0 of each section is the back centre, so
u = 0 is the centre back line, u = 0.5 the centre front and u in [0, 0.5] the subject's
right half (+X): the half torso is a plain parameter-range face, no boolean needed.

The top of the surface: the sections run up the neck column above the side neck points
(see :func:`MTMWorkbench.core.torso.find_levels`), so the shoulder slope between SP and SNP
is spanned by horizontal sections every ``spacing`` mm (about 6 sections on an adult) and
the neckline lies on the surface. The distance report below measures how well that holds.
"""

import numpy as np
from scipy.spatial import cKDTree

from MTMWorkbench.cad.proxies import StatelessProxy, property_adder
from MTMWorkbench.errors import MTMError


def skin_sections(points, heights):
    """B-spline surface through every section of a stack.

    Parameters
    ----------
    points : ndarray, shape (N, M, 3)
        Section samples, mm; M even, sample 0 at the back centre, counter-clockwise.
    heights : ndarray, shape (N,)
        Section levels, increasing (used as the v parameters, normalised to [0, 1]).

    Returns
    -------
    Part.BSplineSurface
        u periodic in [0, 1] around the torso, v in [0, 1] from the lowest section up.
    """
    import FreeCAD
    import Part

    n_sections, samples, _ = points.shape
    u_parameters = [i / samples for i in range(samples + 1)]
    v_parameters = ((heights - heights[0]) / (heights[-1] - heights[0])).tolist()
    section_poles = []
    for section in points:
        curve = Part.BSplineCurve()
        curve.interpolate(Points=[FreeCAD.Vector(*p) for p in section.tolist()], PeriodicFlag=True,
                          Parameters=u_parameters)
        section_poles.append([(p.x, p.y, p.z) for p in curve.getPoles()])
    u_knots, u_mults = curve.getKnots(), curve.getMultiplicities()
    section_poles = np.asarray(section_poles)  # (N, P, 3)
    columns = []
    for j in range(section_poles.shape[1]):
        column = Part.BSplineCurve()
        column.interpolate(Points=[FreeCAD.Vector(*p) for p in section_poles[:, j].tolist()],
                           Parameters=v_parameters)
        columns.append(column.getPoles())
    v_knots, v_mults = column.getKnots(), column.getMultiplicities()
    surface = Part.BSplineSurface()
    surface.buildFromPolesMultsKnots(columns, u_mults, v_mults, u_knots, v_knots, True, False, 3, 3)
    return surface


def half_torso_face(surface, side="right"):
    """The half torso on one side of the sagittal plane, as a trimmed-by-parameters face."""
    u0, u1 = (0.0, 0.5) if side == "right" else (0.5, 1.0)
    return surface.toShape(u0, u1, 0.0, 1.0)


def sample_surface(surface, nu=360, nv=240, u_range=(0.0, 1.0)):
    """Points and unit normals of a regular (u, v) grid, shapes (nu*nv, 3) each (u major),
    evaluated from the surface's poles at once (:class:`~MTMWorkbench.cad.face_mesher.OccSurface`)."""
    from MTMWorkbench.cad.face_mesher import OccSurface

    us = np.linspace(u_range[0], u_range[1], nu, endpoint=(u_range != (0.0, 1.0)))
    vs = np.linspace(0.0, 1.0, nv)
    uv = np.column_stack([np.repeat(us, nv), np.tile(vs, nu)])
    points, du, dv = OccSurface(surface).evaluate(uv)
    normals = np.cross(du, dv)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    return points, normals, us, vs


def outward_normals(points, normals, axis_points):
    """Flip normals so that they point away from the torso's vertical axis."""
    radial = points[:, :2] - axis_points[:, :2]
    flip = (normals[:, :2] * radial).sum(axis=1) < 0
    normals[flip] *= -1.0
    return normals


def signed_distances(surface, stack, query):
    """Signed distance of points to the torso surface, mm (+ outside, - inside).

    Nearest dense surface sample (KD-tree) plus projection on its tangent plane: the
    error is second order in the sample spacing (~2 mm), far below a millimetre.
    """
    points, normals, us, vs = sample_surface(surface)
    # The torso's axis at each sample's height: the section centres, interpolated in v.
    section_v = (stack.heights - stack.heights[0]) / (stack.heights[-1] - stack.heights[0])
    sample_v = np.tile(vs, len(us))
    axis = np.zeros_like(points)
    axis[:, 0] = np.interp(sample_v, section_v, stack.centres[:, 0])
    axis[:, 1] = np.interp(sample_v, section_v, stack.centres[:, 1])
    normals = outward_normals(points, normals, axis)
    _, nearest = cKDTree(points).query(query)
    return ((query - points[nearest]) * normals[nearest]).sum(axis=1)


def distance_report(surface, stack, scan_points):
    """How far the torso scan points lie from the surface, outward and inward, mm.

    Only points between the lowest and highest section and inside the torso (arms cut as
    for the sections) are counted. The convex hull bridges hollows (between the breasts,
    along the spine), so inward distances are expected there and reported apart.
    """
    from MTMWorkbench.core.sections import torso_slab

    heights = np.arange(stack.heights[0] + 1.0, stack.heights[-1] - 1.0, 4.0)
    torso = np.vstack([torso_slab(scan_points.slicer, stack.levels, h, half=2.0) for h in heights])
    distance = signed_distances(surface, stack, torso)
    outward, inward = distance[distance >= 0], -distance[distance < 0]

    def stats(values):
        if len(values) == 0:
            return {"count": 0, "median_mm": 0.0, "p95_mm": 0.0}
        return {"count": int(len(values)), "median_mm": float(np.median(values)),
                "p95_mm": float(np.percentile(values, 95))}

    return {"all": stats(np.abs(distance)), "outward": stats(outward), "inward": stats(inward)}


class TorsoSurface(StatelessProxy):
    """Proxy of the Part::FeaturePython "Torso surface" built from a Torso sections object.

    Its Shape is the half torso face (``Side``); the whole surface's area and the
    distance of the scan to it are properties.
    """

    ICON = "TorsoSurface.svg"

    def view_style(self, obj):
        return {"ShapeColor": (0.95, 0.8, 0.68)}

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)

        add("App::PropertyLink", "Sections", "Surface", "Torso sections object the surface is skinned through")
        add("App::PropertyEnumeration", "Side", "Surface", "Half of the torso kept as the pattern surface")
        if not obj.Side:
            obj.Side = ["right", "left"]
            obj.Side = "right"
        add("App::PropertyArea", "HalfArea", "Result", "Area of the half torso face", read_only=True)
        add("App::PropertyArea", "FullArea", "Result", "Area of the whole torso surface", read_only=True)
        add("App::PropertyBool", "ReportDistances", "Surface", "Measure how far the scan lies from the surface", True)
        add("App::PropertyLength", "MedianOutward", "Fit",
            "Median distance of scan points outside the surface", read_only=True)
        add("App::PropertyLength", "P95Outward", "Fit", "95th percentile, outside", read_only=True)
        add("App::PropertyLength", "MedianInward", "Fit",
            "Median distance of scan points inside (hollows bridged)", read_only=True)
        add("App::PropertyLength", "P95Inward", "Fit", "95th percentile, inside", read_only=True)
        add("App::PropertyLength", "MedianDistance", "Fit",
            "Median |distance| of all torso scan points", read_only=True)

    def execute(self, obj):
        from MTMWorkbench.cad.scan_points import body_of
        from MTMWorkbench.cad.torso_sections import stack_of

        if obj.Sections is None:
            raise MTMError(obj.Label, "no Torso sections object linked")
        stack = stack_of(obj.Sections)
        surface = skin_sections(stack.points, stack.heights)
        face = half_torso_face(surface, obj.Side)
        obj.Shape = face
        obj.HalfArea = face.Area
        obj.FullArea = surface.toShape().Area
        if obj.ReportDistances and obj.Sections.Scan is not None:
            report = distance_report(surface, stack, body_of(obj.Sections.Scan))
            obj.MedianOutward = report["outward"]["median_mm"]
            obj.P95Outward = report["outward"]["p95_mm"]
            obj.MedianInward = report["inward"]["median_mm"]
            obj.P95Inward = report["inward"]["p95_mm"]
            obj.MedianDistance = report["all"]["median_mm"]


def make_torso_surface(doc, sections_obj, side="right", name="TorsoSurface"):
    """Add a parametric Torso surface object skinned through a Torso sections object."""
    from MTMWorkbench.cad.body_container import place_like

    obj = place_like(doc.addObject("Part::FeaturePython", name), sections_obj)
    TorsoSurface(obj)
    obj.Label = "Torso surface"
    obj.Sections = sections_obj
    obj.Side = side
    obj.Proxy.attach_view(obj)
    doc.recompute()
    return obj


def export_step(shapes, path, names=None, product=None):
    """Write shapes as one STEP file, atomically (no half-written file on failure), with the
    usual file permissions.

    With ``names`` (one per shape) each shape is its own named product under one assembly
    named ``product``, so a STEP reader lists the pieces by name; without, one compound.
    """
    import Part

    from MTMWorkbench.core.atomic import atomic_path

    shapes = list(shapes)
    if names is None:
        compound = Part.makeCompound(shapes)
        with atomic_path(path) as tmp:
            compound.exportStep(tmp)
        return path
    import FreeCAD
    import Import

    if len(names) != len(shapes):
        raise ValueError("export_step: one name per shape")
    doc = FreeCAD.newDocument("MTMStep", hidden=True)
    try:
        assembly = doc.addObject("App::Part", "Pieces")
        assembly.Label = product or "pieces"
        for shape, name in zip(shapes, names):
            obj = doc.addObject("Part::Feature", "Piece")
            obj.Label = name
            obj.Shape = shape
            assembly.addObject(obj)
        doc.recompute()
        with atomic_path(path) as tmp:
            Import.export([assembly], tmp)
    finally:
        FreeCAD.closeDocument(doc.Name)
    return path
