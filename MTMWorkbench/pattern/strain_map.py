"""PNG pictures of a flattening: the flat mesh coloured by strain, and the laid-out pattern.

Drawn with :class:`matplotlib.figure.Figure` on an Agg canvas: no pyplot, no global backend,
so it is safe inside FreeCAD or a test run. The figures are built by :func:`strain_figure`
and :func:`layout_figure` (a GUI can show them) and written by the ``write_*`` functions.
"""

import io
import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.tri import Triangulation

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.pattern.pdf import MM_PER_INCH, draw_pattern, pattern_title, write_bytes

STRAIN_COLOURMAP = "RdBu_r"  # diverging: blue compressed, near-white unstrained, red stretched
STRAIN_FIGSIZE_IN = (8.0, 6.0)
STRAIN_DPI = 100
STRAIN_AXES_RECT = (0.1, 0.1, 0.72, 0.8)  # figure fraction: left, bottom, width, height
COLOURBAR_RECT = (0.86, 0.1, 0.03, 0.8)
MIN_STRAIN_RANGE_PCT = 0.5  # colour scale never narrower than +-0.5 %, so noise stays pale
LAYOUT_SCALE = 0.2  # image mm per pattern mm (1:5)
LAYOUT_FRAME_MM = 50.0  # pattern mm of paper round the pieces (room for the title)
STAGE = "strain map"


def triangle_strain_pct(triangles, edges, edge_strain):
    """Per-triangle strain: the mean of its three edges' signed strains, in %.

    Parameters
    ----------
    triangles : array_like, shape (m, 3), int
    edges : array_like, shape (k, 2), int
        Mesh edges (either vertex order).
    edge_strain : array_like, shape (k,)
        Signed strain ``(l2d - l3d) / l3d`` of each edge (a fraction, not %).

    Returns
    -------
    ndarray, shape (m,)
        %, positive where the flat piece is stretched.

    Raises
    ------
    GeometryError
        A triangle side is not among ``edges``, or the lengths do not match.
    """
    triangles = np.asarray(triangles, dtype=np.int64)
    edges = np.sort(np.asarray(edges, dtype=np.int64), axis=1)
    edge_strain = np.asarray(edge_strain, dtype=float)
    if edges.ndim != 2 or edges.shape[1] != 2 or edge_strain.shape != (len(edges),) or not len(edges):
        raise GeometryError(STAGE, f"{edge_strain.size} strains for {len(edges)} edges")
    if triangles.ndim != 2 or triangles.shape[1] != 3 or not len(triangles):
        raise GeometryError(STAGE, f"triangles must be (m, 3), m > 0, got shape {triangles.shape}")
    n = int(max(triangles.max(), edges.max())) + 1
    # Each undirected edge as one integer key, so the sides are found by a sorted search.
    edge_keys = edges[:, 0] * n + edges[:, 1]
    order = np.argsort(edge_keys)
    sides = np.sort(triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    side_keys = sides[:, 0] * n + sides[:, 1]
    where = np.minimum(np.searchsorted(edge_keys, side_keys, sorter=order), len(order) - 1)
    found = edge_keys[order[where]] == side_keys
    if not found.all():
        a, b = sides[~found][0]
        raise GeometryError(STAGE, f"triangle side {a}-{b} is not one of the mesh edges")
    return 100.0 * edge_strain[order[where]].reshape(-1, 3).mean(axis=1)


def strain_figure(uv, triangles, edges, edge_strain, title=""):
    """The flat mesh coloured by strain %: a Figure on an Agg canvas.

    Parameters
    ----------
    uv : array_like, shape (n, 2)
        Flat vertex positions, mm.
    triangles : array_like, shape (m, 3), int
    edges : array_like, shape (k, 2), int
    edge_strain : array_like, shape (k,)
        Signed edge strains (fractions), e.g. ``FlatPieceResult.edge_strain``.
    title : str

    Returns
    -------
    Figure
        :data:`STRAIN_FIGSIZE_IN` at :data:`STRAIN_DPI`. Each triangle is one flat colour,
        :func:`triangle_strain_pct` on the diverging :data:`STRAIN_COLOURMAP` centred on 0
        and symmetric (``+-max(|strain|)``, at least :data:`MIN_STRAIN_RANGE_PCT`); colour bar
        in %, equal aspect, axes in mm. The mesh's bounding box is centred in the axes box
        :data:`STRAIN_AXES_RECT`.
    """
    uv = np.asarray(uv, dtype=float)
    values = triangle_strain_pct(triangles, edges, edge_strain)
    limit = max(float(np.abs(values).max(initial=0.0)), MIN_STRAIN_RANGE_PCT)
    figure = Figure(figsize=STRAIN_FIGSIZE_IN, dpi=STRAIN_DPI)
    FigureCanvasAgg(figure)
    ax = figure.add_axes(STRAIN_AXES_RECT)
    mesh = ax.tripcolor(Triangulation(uv[:, 0], uv[:, 1], np.asarray(triangles)), facecolors=values,
                        cmap=STRAIN_COLOURMAP, norm=Normalize(-limit, limit), edgecolors="none")
    low, high = uv.min(axis=0), uv.max(axis=0)
    pad = 0.03 * float((high - low).max())
    ax.set_xlim(low[0] - pad, high[0] + pad)
    ax.set_ylim(low[1] - pad, high[1] + pad)
    # 'datalim' keeps the axes box fixed and widens the limits about their centre.
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("mm")
    ax.set_ylabel("mm")
    ax.set_title(title or "strain of the flat piece")
    colourbar = figure.colorbar(mesh, cax=figure.add_axes(COLOURBAR_RECT))
    colourbar.set_label("strain (%), + stretched, - compressed")
    return figure


def _png_bytes(figure):
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=figure.dpi)
    return buffer.getvalue()


def write_strain_png(uv, triangles, edges, edge_strain, path, title=""):
    """Write :func:`strain_figure` as a PNG (800 x 600 px), atomically."""
    write_bytes(path, _png_bytes(strain_figure(uv, triangles, edges, edge_strain, title)))


def layout_size_px(pattern, dpi=100):
    """(width, height) in pixels of :func:`layout_figure`: the bounds plus the frame at 1:5."""
    xmin, ymin, xmax, ymax = pattern.bounds()
    px_per_mm = LAYOUT_SCALE * dpi / MM_PER_INCH
    return (math.ceil((xmax - xmin + 2 * LAYOUT_FRAME_MM) * px_per_mm),
            math.ceil((ymax - ymin + 2 * LAYOUT_FRAME_MM) * px_per_mm))


def layout_figure(pattern, dpi=100):
    """The whole laid-out pattern at 1:5 on a white sheet: a Figure on an Agg canvas.

    The axes fill the figure, pattern mm to pixels at ``LAYOUT_SCALE * dpi / 25.4`` px/mm in
    both directions, the pieces centred; :func:`layout_size_px` pixels; the title (scheme,
    body, scale) at the top left of the frame.
    """
    if not pattern.pieces:
        raise GeometryError(STAGE, "the pattern has no pieces to draw")
    width_px, height_px = layout_size_px(pattern, dpi)
    # The small addition keeps Agg's int() of width * dpi from losing a pixel to rounding.
    figure = Figure(figsize=((width_px + 1e-6) / dpi, (height_px + 1e-6) / dpi), dpi=dpi)
    FigureCanvasAgg(figure)
    ax = figure.add_axes([0, 0, 1, 1])
    ax.set_axis_off()
    draw_pattern(ax, pattern, font_size=5.0, line_width=0.6)
    xmin, ymin, xmax, ymax = pattern.bounds()
    px_per_mm = LAYOUT_SCALE * dpi / MM_PER_INCH
    centre_x, centre_y = (xmin + xmax) / 2, (ymin + ymax) / 2
    half_width, half_height = width_px / px_per_mm / 2, height_px / px_per_mm / 2
    ax.set_xlim(centre_x - half_width, centre_x + half_width)
    ax.set_ylim(centre_y - half_height, centre_y + half_height)
    ax.text(0.01, 0.99, f"{pattern_title(pattern)} - 1:{round(1 / LAYOUT_SCALE)}", transform=ax.transAxes,
            ha="left", va="top", fontsize=8)
    return figure


def write_layout_png(pattern, path, dpi=100):
    """Write :func:`layout_figure` as a PNG of :func:`layout_size_px` pixels, atomically."""
    write_bytes(path, _png_bytes(layout_figure(pattern, dpi)))
