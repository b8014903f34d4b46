"""A pattern printed tiled on A4 or Letter at exactly 1:1, as a multi-page PDF.

Every page is one tile of the laid-out pattern: a figure the size of the paper whose axes
cover the printable area (paper less ``margin_mm`` on each side) with data limits equal to
the tile's extent in mm, so 1 mm of pattern is 1 mm on paper. Neighbouring tiles overlap by
``overlap_mm``; each tile owns the part of its printable area inset by half the overlap (its
*region*), and the regions of neighbours abut exactly. Registration crosses at the region
corners therefore fall on the same pattern point on every page that shows them: lay the
crosses of two pages on top of each other (or trim along the dotted line) and tape.

The first page also carries a 10 cm x 10 cm and a 4 in x 4 in test square, so the user
checks the printer's scale before cutting: on the first tile where no piece is, if it has
the room, else on a page of their own before the tiles. A square never covers a piece.
"""

import io
import math
from dataclasses import dataclass

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Rectangle
from matplotlib.text import Text
from shapely.geometry import Polygon, box
from shapely.ops import unary_union
from shapely.prepared import prep

from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.errors import MTMError
from MTMWorkbench.pattern.notches import drawn_notches, notch_segment

MM_PER_INCH = 25.4
PAPER_SIZES_MM = {"A4": (210.0, 297.0), "Letter": (215.9, 279.4)}  # portrait (width, height)
TEST_SQUARES_MM = ((100.0, "10 cm x 10 cm"), (4 * MM_PER_INCH, "4 in x 4 in"))
TEST_SQUARE_COLOUR = "tab:blue"
TITLE_BLOCK_MM = (95.0, 16.0)  # width, height of page 1's title block (pattern, paper, pieces)
MARK_ARM_MM = 5.0  # half length of a registration cross
MARK_RADIUS_MM = 2.5
# Room the page furniture takes inside the region: tile label on top, page line at the bottom.
FURNITURE_TOP_MM = 12.0
FURNITURE_BOTTOM_MM = 10.0
PLACEMENT_STEP_MM = 5.0  # grid on which a free spot for a test square is searched
PIECE_CLEARANCE_MM = 3.0
FAR_EDGE_GAP_MM = 15.0  # pattern to the right and bottom paper edges, when there is spare paper
DRILL_RADIUS_MM = 1.5  # a drill hole's circle, where a dart's stitching ends
NOTCH_DEPTH_MM = 5.0  # notch cut into the piece when there is no seam allowance to cross
TEXT_ROOM_MM = 3.0  # round a text's box measured with Agg's metrics: the PDF's differ a little


def paper_size_mm(paper):
    """(width, height) in mm of a paper name (``"A4"``, ``"Letter"``, any case), portrait."""
    for name, size in PAPER_SIZES_MM.items():
        if str(paper).lower() == name.lower():
            return size
    raise MTMError("paper", f"unknown paper {paper!r}; use one of {', '.join(PAPER_SIZES_MM)}")


@dataclass(frozen=True)
class Tile:
    """One page of the tiled pattern.

    Attributes
    ----------
    row, column : int
        1-based; row 1 is the top row of the pattern, column 1 the left column.
    x0, y0 : float
        Lower left corner of the printable area, in pattern mm.
    width, height : float
        Printable area, mm (the paper less the margins).
    overlap : float
        mm shared with each neighbour.
    """

    row: int
    column: int
    x0: float
    y0: float
    width: float
    height: float
    overlap: float

    @property
    def label(self):
        return f"R{self.row} C{self.column}"

    def region(self):
        """(xmin, ymin, xmax, ymax), mm: the printable area inset by half the overlap."""
        half = self.overlap / 2
        return (self.x0 + half, self.y0 + half, self.x0 + self.width - half, self.y0 + self.height - half)


def tile_grid(bounds, paper="A4", margin_mm=10.0, overlap_mm=10.0):
    """The tiles, row by row from the top, that cover ``bounds`` on ``paper``.

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
        Extent of the pattern, mm.
    paper : str
        A key of :data:`PAPER_SIZES_MM`.
    margin_mm : float
        Unprinted border on each side of the sheet.
    overlap_mm : float
        How much neighbouring tiles share, mm.

    Returns
    -------
    list of Tile
        ``rows * columns`` tiles with ``columns = 1 + ceil((extent - printable) / (printable
        - overlap))`` (at least 1), and the same for rows. Of the spare paper, the pattern
        keeps ``min(spare / 2, FAR_EDGE_GAP_MM)`` from the right and bottom edges; the rest
        goes to the top left, page 1, where the test squares want room.
    """
    paper_width, paper_height = paper_size_mm(paper)
    width, height = paper_width - 2 * margin_mm, paper_height - 2 * margin_mm
    if margin_mm < 0 or min(width, height) <= 0:
        raise MTMError("paper", f"margin {margin_mm} mm does not fit on {paper}")
    if not 0 <= overlap_mm < min(width, height) / 2:
        raise MTMError("paper", f"overlap {overlap_mm} mm must be at least 0 and under half a page")
    xmin, ymin, xmax, ymax = (float(v) for v in bounds)

    def tiles_needed(extent, size):
        # The tolerance keeps float noise from adding a page when the extent fits exactly.
        return 1 + max(0, math.ceil((extent - size) / (size - overlap_mm) - 1e-9))

    columns, rows = tiles_needed(xmax - xmin, width), tiles_needed(ymax - ymin, height)
    step_x, step_y = width - overlap_mm, height - overlap_mm
    spare_x = width + (columns - 1) * step_x - (xmax - xmin)
    spare_y = height + (rows - 1) * step_y - (ymax - ymin)
    left = xmin - spare_x + min(spare_x / 2, FAR_EDGE_GAP_MM)
    top = ymax + spare_y - min(spare_y / 2, FAR_EDGE_GAP_MM)
    return [Tile(row + 1, column + 1, left + column * step_x, top - row * step_y - height,
                 width, height, float(overlap_mm))
            for row in range(rows) for column in range(columns)]


def _closed(points):
    points = np.asarray(points, dtype=float)
    return np.vstack([points, points[:1]])


def _label_anchor(net):
    polygon = Polygon(net)
    centre = polygon.centroid
    if not polygon.contains(centre):  # L-shaped or crescent pieces
        centre = polygon.representative_point()
    return centre.x, centre.y


def _text_angle(polyline):
    """Reading angle in degrees of a polyline's middle segment, kept upright."""
    polyline = np.asarray(polyline, dtype=float)
    middle = len(polyline) // 2
    a, b = polyline[max(middle - 1, 0)], polyline[min(middle, len(polyline) - 1)]
    angle = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))
    return angle - 180 if angle > 90 else angle + 180 if angle < -90 else angle


def _polylines(polylines):
    """The ``polylines`` (each array_like (k, 2)) as one (n, 2) array, NaN rows between them:
    one Line2D draws them all as separate strokes, far cheaper than one artist each."""
    parts = []
    for polyline in polylines:
        parts += [np.asarray(polyline, dtype=float).reshape(-1, 2), np.full((1, 2), np.nan)]
    return np.vstack(parts[:-1]) if parts else np.empty((0, 2))


def _line(ax, points, **style):
    """One Line2D through ``points`` (n, 2) on ``ax`` (nothing for no points)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    return ax.plot(points[:, 0], points[:, 1], **style) if len(points) else []


def _patch(ax, patch):
    # add_artist, not add_patch: the limits are always set explicitly, and add_patch's
    # update of the data limits from a curved patch's path costs milliseconds each.
    ax.add_artist(patch)
    return [patch]


def draw_pattern(ax, pattern, font_size=8.0, line_width=0.8):
    """Draw every piece of ``pattern`` on ``ax`` in its data coordinates (mm).

    Cut line solid, net (sew) line dashed, internal lines thin, grain line with an arrow
    head at both ends, notches as short strokes across the seam allowance, landmarks as
    small crosses, and the piece label (its text lines, how many to cut, the fold). Every
    artist is clipped to the axes, so a tile shows only its own part. ``font_size`` and
    ``line_width`` are points; the axes must have an equal aspect (text angles assume it).
    Lines of one kind are one artist per piece. The patches (grain arrows, drill holes) do
    not move the data limits: set the limits explicitly (the cut lines enclose them anyway).

    Returns
    -------
    list of list of Artist
        Per piece of ``pattern.pieces``, the artists drawn for it (to show or hide it).
    """
    text = dict(fontsize=font_size, clip_on=True, zorder=4)
    drawn = []
    for piece in pattern.pieces:
        artists = _line(ax, _closed(piece.cut), color="black", lw=line_width, solid_joinstyle="miter", zorder=3)
        if piece.seam_allowance > 0:
            artists += _line(ax, _closed(piece.net), color="black", lw=0.6 * line_width, ls=(0, (6, 3)), zorder=3)
        artists += _line(ax, _polylines(piece.internal_lines.values()), color="0.3", lw=0.4 * line_width, zorder=2)
        if piece.fold and piece.fold in piece.stretches:
            fold = np.asarray(piece.stretches[piece.fold], dtype=float)
            artists += _line(ax, fold, color="black", lw=0.6 * line_width, ls="-.", zorder=3)
            x, y = fold[len(fold) // 2]
            artists.append(ax.text(x, y, "place on fold", rotation=_text_angle(fold), rotation_mode="anchor",
                                   ha="center", va="bottom", **text))
        grain = np.asarray(piece.grain, dtype=float)
        if np.linalg.norm(grain[1] - grain[0]) > 0:
            artists += _patch(ax, FancyArrowPatch(grain[0], grain[1], arrowstyle="<|-|>",
                                                  mutation_scale=1.5 * font_size, lw=0.8 * line_width,
                                                  color="black", shrinkA=0, shrinkB=0, zorder=3))
        strokes = []
        for notch in drawn_notches(piece):
            # across the allowance, from the seam line to the cut line (as far as the
            # allowance reaches there), or a short stroke inwards where there is none
            point, direction = np.asarray(notch.point, float), np.asarray(notch.direction, float)
            start = notch_segment(piece, notch)[0]
            end = start if np.linalg.norm(start - point) > 1e-6 else point - NOTCH_DEPTH_MM * direction
            strokes.append([point, end])
        artists += _line(ax, _polylines(strokes), color="black", lw=line_width, zorder=3)
        for hole in np.asarray(piece.drill_holes, dtype=float).reshape(-1, 2):
            artists += _patch(ax, Circle(hole, DRILL_RADIUS_MM, fill=False, color="black", lw=0.6 * line_width,
                                         zorder=3))
        landmarks = np.asarray(list(piece.landmarks.values()), dtype=float).reshape(-1, 2)
        artists += _line(ax, landmarks, ls="none", marker="+", color="0.3", ms=0.6 * font_size,
                         mew=0.4 * line_width, zorder=3)
        for name, (x, y) in zip(piece.landmarks, landmarks):
            artists.append(ax.text(x, y, f" {name}", ha="left", va="bottom", color="0.3",
                                   **{**text, "fontsize": 0.75 * font_size}))
        lines = list(piece.label) or [piece.name]
        lines.append(f"cut {piece.cut_count}" + (" on the fold" if piece.fold else ""))
        artists.append(ax.text(*_label_anchor(piece.net), "\n".join(lines), ha="center", va="center",
                               multialignment="center", **text))
        drawn.append(artists)
    return drawn


def _registration_marks(ax, corners):
    """Crosses in circles at ``corners`` [(x, y)], mm: one line for the crosses; the artists."""
    arm, style = MARK_ARM_MM, dict(color="black", lw=0.3, zorder=5)
    strokes = [s for x, y in corners for s in ([(x - arm, y), (x + arm, y)], [(x, y - arm), (x, y + arm)])]
    artists = _line(ax, _polylines(strokes), **style)
    for x, y in corners:
        artists += _patch(ax, Circle((x, y), MARK_RADIUS_MM, fill=False, **style))
    return artists


def _draw_furniture(ax, tile, page, pages, title):
    """The region's dotted outline, the registration marks and the page's labels; the artists."""
    xmin, ymin, xmax, ymax = tile.region()
    artists = _patch(ax, Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, fill=False, color="0.5", lw=0.3,
                                   ls=":", zorder=1))
    artists += _registration_marks(ax, [(x, y) for x in (xmin, xmax) for y in (ymin, ymax)])
    inset = MARK_ARM_MM + 1
    artists.append(ax.text(xmin + inset, ymax - 2, tile.label, ha="left", va="top", fontsize=14, weight="bold",
                           zorder=6))
    artists.append(ax.text(xmin + inset, ymin + 2, f"page {page} of {pages}", ha="left", va="bottom", fontsize=8,
                           zorder=6))
    artists.append(ax.text(xmax - inset, ymin + 2, title, ha="right", va="bottom", fontsize=7, zorder=6))
    return artists


def _test_square_area(tile):
    """(xmin, ymin, xmax, ymax), mm: where test squares may go on ``tile``, clear of the marks."""
    xmin, ymin, xmax, ymax = tile.region()
    return (xmin + MARK_ARM_MM + 1, ymin + FURNITURE_BOTTOM_MM, xmax - MARK_ARM_MM - 1, ymax - FURNITURE_TOP_MM)


def _stacked_spots(area):
    """The squares and the title block one above the other at the top left of ``area`` (it
    always has the room)."""
    left, top, spots = area[0], area[3], {}
    for index, (_, height) in enumerate(_page_one_boxes()):
        spots[index] = (left, top - height)
        top -= height + PIECE_CLEARANCE_MM
    return spots


def _least_covered_spot(size, pieces, placed, area):
    """Lower left corner of a box of ``size`` (width, height), mm, in ``area`` covering the
    least of ``pieces``.

    Scans from the top left on a :data:`PLACEMENT_STEP_MM` grid; the first spot clear of
    every piece wins. The box never overlaps a ``placed`` one; None if it cannot avoid it.
    """
    left, bottom, right, top = area
    width, height = size
    pieces_prepared, placed_prepared = prep(pieces), prep(placed)
    best, best_cover = None, math.inf
    for y in np.arange(top - height, bottom - 1e-9, -PLACEMENT_STEP_MM):
        for x in np.arange(left, right - width + 1e-9, PLACEMENT_STEP_MM):
            square = box(x, y, x + width, y + height)
            if placed_prepared.intersects(square):
                continue
            if not pieces_prepared.intersects(square):
                return (float(x), float(y))
            cover = pieces.intersection(square).area
            if cover < best_cover:
                best, best_cover = (float(x), float(y)), cover
    return best


def _page_one_boxes():
    """(width, height) of what page 1 places clear of the pieces: the test squares in
    :data:`TEST_SQUARES_MM` order, then the title block."""
    return [(side, side) for side, _ in TEST_SQUARES_MM] + [TITLE_BLOCK_MM]


def _test_square_spots(tile, pattern):
    """Lower left corners (mm) on ``tile`` of the test squares, in :data:`TEST_SQUARES_MM`
    order, and of the title block after them, each clear of every piece (the largest placed
    first, it is the hardest to fit); None when the tile has no room for all three."""
    area = _test_square_area(tile)
    pieces = unary_union([Polygon(p.cut).buffer(PIECE_CLEARANCE_MM) for p in pattern.pieces])
    sizes = _page_one_boxes()
    placed, spots = Polygon(), {}
    for index in sorted(range(len(sizes)), key=lambda i: -sizes[i][0] * sizes[i][1]):
        width, height = sizes[index]
        spot = _least_covered_spot(sizes[index], pieces, placed, area)
        if spot is None or pieces.intersects(box(spot[0], spot[1], spot[0] + width, spot[1] + height)):
            return None
        spots[index] = spot
        placed = placed.union(box(spot[0], spot[1], spot[0] + width, spot[1] + height).buffer(PIECE_CLEARANCE_MM))
    return [spots[index] for index in range(len(sizes))]


def _draw_title_block(ax, spot, pattern, paper, pages):
    """The pattern's title block: what it is, for whom, how to print it and what to cut; the artists."""
    x, y = spot
    width, height = TITLE_BLOCK_MM
    artists = _patch(ax, Rectangle((x, y), width, height, fill=False, color="black", lw=0.4, zorder=6))
    cut = sum(int(p.cut_count) for p in pattern.pieces)
    lines = [pattern_title(pattern),
             f"{paper}, {pages} page{'s' if pages != 1 else ''}, print at 100 % (1:1)",
             f"{len(pattern.pieces)} pieces, {cut} to cut; units mm; MTM Workbench"]
    artists.append(ax.text(x + 2, y + height - 2, lines[0], ha="left", va="top", fontsize=8, weight="bold",
                           zorder=6, wrap=False, clip_on=True))
    artists.append(ax.text(x + 2, y + 2, "\n".join(lines[1:]), ha="left", va="bottom", fontsize=7, zorder=6,
                           linespacing=1.4))
    return artists


def _scale_page(pattern, paper, paper_mm, margin_mm, page, pages, title):
    """A page of its own for the test squares (the first tile had no room clear of the pieces)."""
    paper_width, paper_height = paper_mm
    width, height = paper_width - 2 * margin_mm, paper_height - 2 * margin_mm
    figure = Figure(figsize=(paper_width / MM_PER_INCH, paper_height / MM_PER_INCH))
    ax = figure.add_axes([margin_mm / paper_width, margin_mm / paper_height, width / paper_width,
                          height / paper_height])
    ax.set_axis_off()
    area = _test_square_area(Tile(0, 0, 0.0, 0.0, width, height, 0.0))
    spots = [(sx, sy) for sx, sy in _stacked_spots(area).values()]
    _draw_test_squares(ax, spots)
    _draw_title_block(ax, spots[-1], pattern, paper, pages)
    ax.text(area[2], area[3], "Scale check:\nmeasure both squares,\nthen print the\npattern pages\nat the same scale",
            ha="right", va="top", fontsize=10, zorder=6)
    ax.text(area[0], 2, f"page {page} of {pages}", ha="left", va="bottom", fontsize=8, zorder=6)
    ax.text(area[2], 2, title, ha="right", va="bottom", fontsize=7, zorder=6)
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    return figure


def _draw_test_squares(ax, spots):
    """The test squares with their captions, lower left corners at ``spots``; the artists."""
    artists = []
    for (x, y), (side, name) in zip(spots[: len(TEST_SQUARES_MM)], TEST_SQUARES_MM):
        artists += _patch(ax, Rectangle((x, y), side, side, fill=False, color=TEST_SQUARE_COLOUR, lw=0.5, zorder=6))
        artists.append(ax.text(x + side / 2, y + side / 2, f"{name}\ntest square\nprint at 100 % (actual size)\n"
                               f"and measure it before cutting", ha="center", va="center", multialignment="center",
                               fontsize=8, color=TEST_SQUARE_COLOUR, zorder=6))
    return artists


def _pattern_figure(pattern, paper_mm, margin_mm, tile):
    """One page-sized figure with the whole pattern drawn once, for every tile of the PDF.

    Returns the figure, its axes (covering the printable area) and (extent, artist) pairs:
    each artist's extent in pattern mm (xmin, ymin, xmax, ymax), its piece's bounds, or for
    a text its own box (at 1:1 the box does not depend on the tile) with some room for the
    PDF's font metrics. A page shows only the artists whose extent reaches into its tile.
    """
    paper_width, paper_height = paper_mm
    figure = Figure(figsize=(paper_width / MM_PER_INCH, paper_height / MM_PER_INCH))
    renderer = FigureCanvasAgg(figure).get_renderer()
    ax = figure.add_axes([margin_mm / paper_width, margin_mm / paper_height,
                          tile.width / paper_width, tile.height / paper_height])
    ax.set_axis_off()
    drawn = draw_pattern(ax, pattern)
    _show_tile(ax, [], tile)  # the 1:1 limits, so that a text's box is in mm
    to_mm, extents = ax.transData.inverted(), []
    for piece, artists in zip(pattern.pieces, drawn):
        for artist in artists:
            extent = piece.bounds()
            if isinstance(artist, Text):
                (x0, y0), (x1, y1) = to_mm.transform(artist.get_window_extent(renderer).get_points())
                extent = (x0 - TEXT_ROOM_MM, y0 - TEXT_ROOM_MM, x1 + TEXT_ROOM_MM, y1 + TEXT_ROOM_MM)
            extents.append((extent, artist))
    return figure, ax, extents


def _show_tile(ax, extents, tile):
    """Limit ``ax`` to ``tile`` and show only the artists (from :func:`_pattern_figure`) that
    reach into it: drawing (and clipping) the others is most of the time of a many-page PDF,
    and their text would land, clipped away, in the page's content."""
    x0, y0, x1, y1 = tile.x0, tile.y0, tile.x0 + tile.width, tile.y0 + tile.height
    for (bx0, by0, bx1, by1), artist in extents:
        artist.set_visible(not (bx0 > x1 or bx1 < x0 or by0 > y1 or by1 < y0))
    # Explicit limits: autoscaling must not move them, they are what makes it 1:1.
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)


def pattern_title(pattern):
    """One line naming the pattern (`Pattern.title`)."""
    return pattern.title()


def write_bytes(path, data):
    """Write ``data`` to ``path`` atomically; an unwritable path is an :class:`MTMError`."""
    try:
        with atomic_write(path, "wb") as handle:
            handle.write(data)
    except OSError as error:
        raise MTMError(path, f"cannot write: {error.strerror or error}") from None


def write_tiled_pdf(pattern, path, paper="A4", margin_mm=10.0, overlap_mm=10.0, compress=True):
    """Write ``pattern`` as a multi-page PDF tiled at exactly 1:1.

    Parameters
    ----------
    pattern : Pattern
        Laid-out pieces, mm.
    path : str or os.PathLike
        The PDF; written atomically (a failure leaves any earlier file untouched).
    paper : str
        ``"A4"`` (210 x 297 mm) or ``"Letter"`` (215.9 x 279.4 mm), portrait.
    margin_mm : float
        Unprinted border on each side of the sheet.
    overlap_mm : float
        How much neighbouring tiles share.
    compress : bool
        Deflate the page streams (``False`` leaves them readable, for checks and debugging).

    Returns
    -------
    list of Tile
        The pattern's pages in order (row by row from the top); see :func:`tile_grid`.
        When the first has no room for the test squares clear of the pieces, the PDF has
        one page more, before them, holding only the squares.

    Raises
    ------
    MTMError
        No pieces, an unknown paper, margins or overlap that leave no room, or a path that
        cannot be written.
    """
    if not pattern.pieces:
        raise MTMError(path, "the pattern has no pieces to print")
    paper_mm = paper_size_mm(paper)
    tiles = tile_grid(pattern.bounds(), paper, margin_mm, overlap_mm)
    left, bottom, right, top = _test_square_area(tiles[0])
    sizes = _page_one_boxes()
    if right - left < max(w for w, _ in sizes) or \
            top - bottom < sum(h for _, h in sizes) + (len(sizes) - 1) * PIECE_CLEARANCE_MM:
        raise MTMError("paper", f"margin {margin_mm} mm and overlap {overlap_mm} mm on {paper} leave no room "
                       "for the test squares")
    title = f"{pattern_title(pattern)} - {paper} at 1:1"
    buffer = io.BytesIO()
    metadata = {"Title": pattern_title(pattern), "Creator": "MTM Workbench", "CreationDate": None}
    # Inside the context only: the caller's rcParams stay as they were.
    spots = _test_square_spots(tiles[0], pattern)
    pages = len(tiles) + (spots is None)
    with matplotlib.rc_context({"pdf.compression": 6 if compress else 0}):
        with PdfPages(buffer, metadata=metadata) as pdf:
            if spots is None:
                pdf.savefig(_scale_page(pattern, paper, paper_mm, margin_mm, 1, pages, title))
            # The pattern is drawn once; each page moves the limits to its tile and adds
            # its own furniture, removed again after the page is written.
            figure, ax, extents = _pattern_figure(pattern, paper_mm, margin_mm, tiles[0])
            for page, tile in enumerate(tiles, start=pages - len(tiles) + 1):
                _show_tile(ax, extents, tile)
                furniture = _draw_furniture(ax, tile, page, pages, title)
                if page == 1:
                    furniture += _draw_test_squares(ax, spots)
                    furniture += _draw_title_block(ax, spots[-1], pattern, paper, pages)
                pdf.savefig(figure)
                for artist in furniture:
                    artist.remove()
    write_bytes(path, buffer.getvalue())
    return tiles
