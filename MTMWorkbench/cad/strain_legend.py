"""The strain colour scale shown beside the Flat pieces: a bar from -StrainRange % (blue,
compressed) through 0 (white) to +StrainRange % (red, stretched), with its numbers.

A Mesh::FeaturePython in the XY plane like the Flat pieces, coloured per vertex by the
same :func:`MTMWorkbench.cad.flat_piece.strain_colors`, so the bar and the pieces read on
one scale; three ``App::Annotation`` texts (linked in ``Labels``) give the scale's ends,
its middle and a title. Millimetres; strains in %.
"""

import numpy as np

from MTMWorkbench.cad.flat_piece import ICON, attach_view_provider, strain_colors
from MTMWorkbench.cad.piece_mesh import mesh_of
from MTMWorkbench.cad.proxies import StatelessProxy, property_adder

#: Bands the bar is drawn in (the colours blend linearly within each).
BANDS = 20
#: Gap between the bar and its numbers, mm.
TEXT_GAP = 5.0


def legend_mesh(width, height, strain_range, bands=BANDS):
    """The bar's vertices (2 (bands + 1), 3), triangles and per-vertex strains, %.

    Vertex rows run from the bottom (-strain_range) to the top (+strain_range).
    """
    levels = np.linspace(-strain_range, strain_range, bands + 1)
    y = np.linspace(0.0, height, bands + 1)
    vertices = np.zeros((2 * (bands + 1), 3))
    vertices[0::2, 1] = vertices[1::2, 1] = y
    vertices[1::2, 0] = width
    rows = 2 * np.arange(bands)[:, None]
    triangles = np.concatenate([rows + [0, 1, 3], rows + [0, 3, 2]])
    return vertices, triangles, np.repeat(levels, 2)


class StrainLegend(StatelessProxy):
    """Proxy of the Mesh::FeaturePython "Strain scale"."""

    ICON = ICON

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)
        add("App::PropertyFloatConstraint", "StrainRange", "Strain colours",
            "Strain, %, of full red (stretched) and full blue (compressed): the Flat pieces' StrainRange",
            (2.0, 0.01, 1000.0, 0.5))
        add("App::PropertyLength", "Width", "Strain colours", "Width of the bar", 20.0)
        add("App::PropertyLength", "Height", "Strain colours", "Height of the bar", 200.0)
        add("App::PropertyLinkList", "Labels", "Strain colours", "The scale's texts: top, middle, bottom, title")
        add("App::PropertyColorList", "StrainColors", "Strain colours", "One colour per vertex")
        obj.setEditorMode("StrainColors", 2)

    def attach_view(self, obj):
        attach_view_provider(obj)

    def execute(self, obj):
        width, height, strain_range = float(obj.Width), float(obj.Height), float(obj.StrainRange)
        vertices, triangles, strains = legend_mesh(width, height, strain_range)
        mesh = mesh_of(vertices, triangles)
        mesh.Placement = obj.Placement
        obj.Mesh = mesh
        obj.StrainColors = [tuple(c) for c in strain_colors(strains, strain_range).tolist()]
        texts = [f"+{strain_range:g} % stretched", "0 %", f"-{strain_range:g} % compressed", "edge strain"]
        spots = [(width + TEXT_GAP, height), (width + TEXT_GAP, 0.5 * height), (width + TEXT_GAP, 0.0),
                 (0.0, height + 2 * TEXT_GAP)]
        for label, text, (x, y) in zip(obj.Labels, texts, spots):
            import FreeCAD

            label.LabelText = [text]
            label.Position = obj.Placement.multVec(FreeCAD.Vector(x, y, 0.0))


def make_strain_legend(doc, strain_range, placement=None, height=None, name="StrainScale"):
    """Add the strain scale (``strain_range`` %, red and blue ends) with its texts; computed.
    ``height`` (mm) of the bar, e.g. the row of pieces it stands beside; 200 by default."""
    obj = doc.addObject("Mesh::FeaturePython", name)
    StrainLegend(obj)
    obj.Label = "Strain scale"
    obj.StrainRange = float(strain_range)
    if placement is not None:
        obj.Placement = placement
    if height is not None:
        obj.Height, obj.Width = float(height), max(20.0, 0.1 * float(height))
    labels = []
    for i in range(4):
        text = doc.addObject("App::Annotation", f"{obj.Name}_text")
        text.Label = f"Strain scale text {i + 1}"
        labels.append(text)
    obj.Labels = labels
    obj.Proxy.attach_view(obj)
    doc.recompute([obj])
    return obj


def place_strain_scale(doc, flat_pieces):
    """The document's strain scale (made if it has none) after the row of ``flat_pieces``, as
    tall as the row, on the largest StrainRange of the document's Flat pieces; returns it."""
    import FreeCAD

    from MTMWorkbench.cad.flat_piece import LAYOUT_GAP, FlatPiece

    flat_pieces = list(flat_pieces)
    row = flat_pieces[0].Mesh.BoundBox
    for piece in flat_pieces[1:]:
        row.add(piece.Mesh.BoundBox)
    every = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), FlatPiece)]
    strain_range = max(float(o.StrainRange) for o in every)
    placement = FreeCAD.Placement(FreeCAD.Vector(row.XMax + LAYOUT_GAP, row.YMin, row.ZMin), FreeCAD.Rotation())
    scales = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), StrainLegend)]
    if not scales:
        return make_strain_legend(doc, strain_range, placement, height=row.YLength)
    scale = scales[0]
    scale.StrainRange, scale.Placement = strain_range, placement
    scale.Height, scale.Width = row.YLength, max(20.0, 0.1 * row.YLength)
    doc.recompute([scale])
    return scale
