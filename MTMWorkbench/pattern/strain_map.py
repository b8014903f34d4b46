"""PNG pictures of a flattening: the flat mesh coloured by strain, and the laid-out pattern.

Drawn with :class:`matplotlib.figure.Figure` on an Agg canvas: no pyplot, no global backend,
so it is safe inside FreeCAD or a test run. The figures are built by :func:`strain_figure`
and :func:`layout_figure` (a GUI can show them) and written by the ``write_*`` functions.
"""

import io
import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.image import AxesImage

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


def rasterise_triangles(corners, width, height):
    """Which triangle covers each pixel centre of a ``width`` x ``height`` pixel image.

    Parameters
    ----------
    corners : array_like, shape (m, 3, 2)
        Triangle corners in pixels: x to the right from the left edge, y down from the top
        edge; pixel (row i, column j) has its centre at (j + 0.5, i + 0.5). Either winding
        (a flipped triangle of a flattening is drawn too); zero-area triangles cover nothing.
    width, height : int
        Image size, pixels.

    Returns
    -------
    ndarray, shape (height, width), int
        Index of the covering triangle, -1 where none; a centre on the shared side of two
        triangles (or covered by overlapping ones) goes to the highest index.
    """
    corners = np.asarray(corners, dtype=float).reshape(-1, 3, 2)
    covering = np.full(height * width, -1, dtype=np.int64)
    # Candidate pixels: the centres inside each triangle's bounding box.
    j0 = np.maximum(np.ceil(corners[:, :, 0].min(axis=1) - 0.5), 0).astype(np.int64)
    j1 = np.minimum(np.floor(corners[:, :, 0].max(axis=1) - 0.5), width - 1).astype(np.int64)
    i0 = np.maximum(np.ceil(corners[:, :, 1].min(axis=1) - 0.5), 0).astype(np.int64)
    i1 = np.minimum(np.floor(corners[:, :, 1].max(axis=1) - 0.5), height - 1).astype(np.int64)
    # Each side p -> q as a line a x + b y + c, positive inside (the sign of the triangle's
    # area flips those of a clockwise one), so one gather per candidate tests all three.
    p, q = corners, corners[:, [1, 2, 0]]
    sign = np.sign(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))[:, None]
    line_a, line_b = sign * (p[:, :, 1] - q[:, :, 1]), sign * (q[:, :, 0] - p[:, :, 0])
    line_c = -(line_a * p[:, :, 0] + line_b * p[:, :, 1])
    columns, rows = np.maximum(j1 - j0 + 1, 0), np.maximum(i1 - i0 + 1, 0)
    counts = columns * rows * (sign[:, 0] != 0)
    if not counts.sum():
        return covering.reshape(height, width)
    triangle = np.repeat(np.arange(len(corners)), counts)
    offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    j = j0[triangle] + offset % columns[triangle]
    i = i0[triangle] + offset // columns[triangle]
    x, y = (j + 0.5)[:, None], (i + 0.5)[:, None]
    inside = ((line_a[triangle] * x + line_b[triangle] * y + line_c[triangle]) >= 0).all(axis=1)
    pixel, triangle = (i * width + j)[inside], triangle[inside]
    # The candidates run in triangle order: the last one of each pixel has the highest index.
    last = len(pixel) - 1 - np.unique(pixel[::-1], return_index=True)[1]
    covering[pixel[last]] = triangle[last]
    return covering.reshape(height, width)


class _StrainPlot:
    """The strain map's figure, kept for the next piece: its axes, colour bar and ticks are
    most of the cost of drawing one, so :func:`write_strain_pngs` makes them once."""

    def __init__(self):
        self.figure = Figure(figsize=STRAIN_FIGSIZE_IN, dpi=STRAIN_DPI)
        FigureCanvasAgg(self.figure)
        self.ax = self.figure.add_axes(STRAIN_AXES_RECT)
        self.ax.set_xlabel("mm")
        self.ax.set_ylabel("mm")
        self.image = AxesImage(self.ax, interpolation="nearest", origin="upper")
        self.ax.add_image(self.image)
        self.scale = ScalarMappable(norm=Normalize(-1.0, 1.0), cmap=STRAIN_COLOURMAP)
        colourbar = self.figure.colorbar(self.scale, cax=self.figure.add_axes(COLOURBAR_RECT))
        colourbar.set_label("strain (%), + stretched, - compressed")

    def show(self, uv, triangles, edges, edge_strain, title=""):
        uv = np.asarray(uv, dtype=float)
        triangles = np.asarray(triangles, dtype=np.int64)
        values = triangle_strain_pct(triangles, edges, edge_strain)
        limit = max(float(np.abs(values).max(initial=0.0)), MIN_STRAIN_RANGE_PCT)
        self.scale.set_norm(Normalize(-limit, limit))  # one update of the colour bar (set_clim makes two)
        low, high = uv.min(axis=0), uv.max(axis=0)
        pad = 0.03 * float((high - low).max())
        low, high = low - pad, high + pad
        # Equal aspect in the fixed axes box: widen the narrower extent about its centre (what
        # 'datalim' does), so the image's pixels are the axes' pixels.
        width, height = (int(round(v)) for v in self.ax.bbox.size)
        mm_per_px = max((high[0] - low[0]) / width, (high[1] - low[1]) / height)
        centre, half = (low + high) / 2, mm_per_px * np.array([width, height]) / 2
        low, high = centre - half, centre + half
        corners = (uv[triangles] - (low[0], high[1])) / (mm_per_px, -mm_per_px)  # pixels, y down
        covering = rasterise_triangles(corners, width, height)
        colours = np.vstack([self.scale.to_rgba(values, bytes=True), [255, 255, 255, 255]])
        rgba = colours[covering]  # -1, no triangle: the last row, opaque white as the axes (no alpha to resample)
        self.image.set_data(rgba)
        self.image.set_extent((low[0], high[0], low[1], high[1]))
        self.ax.set_xlim(low[0], high[0])
        self.ax.set_ylim(low[1], high[1])
        self.ax.set_aspect("equal", adjustable="datalim")
        self.ax.set_title(title or "strain of the flat piece")
        return self.figure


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
        :data:`STRAIN_AXES_RECT`. The triangles are an image of the axes' own pixels
        (:func:`rasterise_triangles`): thousands of them cost no more than two.
    """
    return _StrainPlot().show(uv, triangles, edges, edge_strain, title)


#: zlib level of the PNGs: 3 encodes the diagnosis picture in 0.29 s against 0.42 s at
#: PIL's default 6, for a file a quarter larger (a strain map's an eighth; a layout's smaller).
PNG_COMPRESS_LEVEL = 3


def png_bytes(figure):
    """The figure (on an Agg canvas) as PNG bytes at its own dpi."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=figure.dpi, pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    return buffer.getvalue()


def write_strain_png(uv, triangles, edges, edge_strain, path, title=""):
    """Write :func:`strain_figure` as a PNG (800 x 600 px), atomically."""
    write_bytes(path, png_bytes(strain_figure(uv, triangles, edges, edge_strain, title)))


def write_strain_pngs(maps):
    """Write several strain maps, each as :func:`write_strain_png` would, on one figure.

    Parameters
    ----------
    maps : iterable of (uv, triangles, edges, edge_strain, path, title)
        The arguments of :func:`write_strain_png`, one tuple per PNG.
    """
    plot = None
    for uv, triangles, edges, edge_strain, path, title in maps:
        plot = plot or _StrainPlot()
        write_bytes(path, png_bytes(plot.show(uv, triangles, edges, edge_strain, title)))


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
    write_bytes(path, png_bytes(layout_figure(pattern, dpi)))
