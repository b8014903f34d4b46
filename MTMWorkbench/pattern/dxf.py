"""AAMA / ASTM D6673-style DXF of a laid-out pattern: one BLOCK per piece, numbered layers.

The file is what a cutting-room or pattern-making program (AccuMark, Optitex, Seamly2D,
FreeCAD) imports: every piece is a block named after the piece, defined in the piece's
own frame (its cut line's lower-left corner is the block's origin) and inserted in
ENTITIES at that corner, so the inserted geometry lands exactly where the layout put it.

Layers follow the AAMA numbering (:data:`AAMA_LAYERS`, the one table to change when a
vendor reads the standard differently): 1 cut line and the keyed piece text, 4 notches,
6 fold (mirror) line, 7 grain line, 8 internal lines, 14 sew (net) line, 15 annotation
text. Units are millimetres (``$INSUNITS`` 4, ``$MEASUREMENT`` 1, and the style text
``Units: METRIC``).

The helpers :func:`validate_pattern`, :func:`notch_segment` and :func:`label_anchor` are
shared with :mod:`MTMWorkbench.pattern.svg` so both files draw the same notches and text.
"""

import datetime

import ezdxf
import numpy as np
from ezdxf.lldxf.validator import is_valid_block_name
from shapely.geometry import Polygon

from MTMWorkbench import __version__
from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.defaults import DXF_VERSION
from MTMWorkbench.errors import GeometryError
from MTMWorkbench.pattern.notches import NOTCH_DEPTH, cross as _cross, drawn_notches, notch_segment  # noqa: F401

#: Role -> AAMA layer name. Keyed piece text goes on layer 1 with the cut line, as the
#: standard and Seamly2D's AAMA export do; free label lines are annotation text (15).
AAMA_LAYERS = {
    "cut": "1",
    "turn": "2",
    "curve": "3",
    "piece_text": "1",
    "style_text": "1",
    "notch": "4",
    "fold": "6",
    "grain": "7",
    "internal": "8",
    "drill": "13",
    "sew": "14",
    "annotation": "15",
}

#: ACI colours only so the layers are told apart on screen; readers go by layer name.
LAYER_COLOURS = {"1": 7, "2": 7, "3": 7, "4": 1, "6": 6, "7": 3, "8": 8, "13": 4, "14": 5, "15": 2}

#: A cut-line vertex where the line turns by more than this is a turn point (layer 2);
#: the others are curve points (layer 3), degrees.
TURN_POINT_DEG = 20.0

#: Text height, mm.
TEXT_HEIGHT = 5.0

#: The versions ``write_dxf`` writes and their ``$ACADVER``. The standard names R13, which
#: ezdxf cannot write; R12 carries no ``$INSUNITS`` / ``$MEASUREMENT`` (the header text's
#: ``Units: METRIC`` says it, as AAMA files do).
DXF_VERSIONS = {"R12": "AC1009", "R2000": "AC1015"}


def _finite(where, what, points, shape_tail):
    array = np.asarray(points, dtype=float)
    if array.ndim != len(shape_tail) + 1 or array.shape[1:] != shape_tail:
        raise GeometryError(where, f"{what} has shape {array.shape}, expected (n, {', '.join(map(str, shape_tail))})")
    if not np.isfinite(array).all():
        raise GeometryError(where, f"{what} has NaN or infinite coordinates")
    return array


def validate_pattern(pattern, where):
    """Refuse what no pattern file can hold: no pieces, clashing names, NaN coordinates.

    Parameters
    ----------
    pattern : Pattern
    where : str or path
        Names the output in the error message.

    Raises
    ------
    GeometryError
        With a one-line message naming the piece and the problem.
    """
    if not pattern.pieces:
        raise GeometryError(where, "the pattern has no pieces")
    seen = set()
    for piece in pattern.pieces:
        label = f"piece {piece.name!r}"
        if not piece.name or piece.name.lower() in seen:
            raise GeometryError(where, f"{label}: piece names must be non-empty and unique (case-insensitive)")
        seen.add(piece.name.lower())
        for what, points in (("net line", piece.net), ("cut line", piece.cut)):
            if len(_finite(where, f"{label} {what}", points, (2,))) < 3:
                raise GeometryError(where, f"{label} {what} has fewer than 3 points")
        _finite(where, f"{label} grain line", piece.grain, (2,))
        for line_name, line in piece.internal_lines.items():
            _finite(where, f"{label} internal line {line_name!r}", line, (2,))
        for notch in piece.notches:
            _finite(where, f"{label} notch {notch.name!r}", [notch.point, notch.direction], (2,))
            if np.linalg.norm(notch.direction) == 0:
                raise GeometryError(where, f"{label} notch {notch.name!r} has no direction")


def label_anchor(piece):
    """A point well inside the net line where the text block starts, mm, shape (2,).

    shapely's representative point is always inside, also for L-shaped or concave pieces.
    """
    point = Polygon(np.asarray(piece.net, dtype=float)).representative_point()
    return np.array([point.x, point.y])


#: Width of a text line per character, in text heights (a generous sans-serif average).
CHAR_WIDTH = 0.7
#: The text block keeps this clear of the piece's outline, mm.
TEXT_CLEARANCE_MM = 2.0


#: Text is made smaller, down to this height, to fit a narrow piece, mm.
MIN_TEXT_HEIGHT = 2.0


def _block_corners(lines, height, rotation):
    """The corners (4, 2) of :func:`text_block_box`'s rectangle, relative to its anchor."""
    length = CHAR_WIDTH * height * max(len(line) for line in lines)
    spread = 1.6 * height * (len(lines) - 1)
    corners = np.array([[0.0, height], [length, height], [length, -spread], [0.0, -spread]])
    turn = np.radians(rotation)
    c, s = np.cos(turn), np.sin(turn)
    return corners @ np.array([[c, s], [-s, c]])


def text_block_box(anchor, lines, height, rotation):
    """The rectangle (shapely) a left-aligned block of ``lines`` covers from its first line's
    baseline start ``anchor``, the lines reading at ``rotation`` degrees (counter-clockwise)
    and stacking to their right-hand side."""
    return Polygon(np.asarray(anchor, dtype=float) + _block_corners(lines, height, rotation))


def _rooms(anchors, corners, boundary, chunk=256):
    """The clearance, mm, between the closed ``boundary`` (n + 1, 2; first point repeated) and
    the rectangle ``corners`` (4, 2) placed at each of ``anchors`` (m, 2), shape (m,); -1
    where the rectangle is not inside. A rectangle is inside when its corners are and no
    boundary vertex is (the caller confirms the one it takes with shapely)."""
    from matplotlib.path import Path

    rooms = np.full(len(anchors), -1.0)
    placed = anchors[:, None, :] + corners[None]
    inside = Path(boundary).contains_points(placed.reshape(-1, 2)).reshape(-1, 4).all(axis=1)
    todo = np.flatnonzero(inside)
    start, ab = boundary[:-1], np.diff(boundary, axis=0)
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    u = corners[1] - corners[0]
    v = corners[3] - corners[0]
    half = 0.5 * np.array([np.linalg.norm(u), np.linalg.norm(v)])
    axes = np.stack([u / (2 * half[0]), v / (2 * half[1])])  # (2, 2): the rectangle's frame
    for at in range(0, len(todo), chunk):
        k = todo[at:at + chunk]
        centres = anchors[k] + corners.mean(axis=0)
        # boundary vertices to each rectangle, in its own frame
        local = np.abs(np.einsum("nd,ad->na", start, axes)[None] - (centres @ axes.T)[:, None, :]) - half
        outside = np.hypot(np.maximum(local[..., 0], 0.0), np.maximum(local[..., 1], 0.0))
        hit = (local < 0).all(axis=2).any(axis=1)
        # each rectangle corner to the boundary's segments
        q = placed[k].reshape(-1, 1, 2)
        t = np.clip(np.einsum("cnd,nd->cn", q - start[None], ab) / length2, 0.0, 1.0)
        to_segments = np.linalg.norm(q - start[None] - t[..., None] * ab[None], axis=2).min(axis=1)
        room = np.minimum(outside.min(axis=1), to_segments.reshape(-1, 4).min(axis=1))
        rooms[k] = np.where(hit, -1.0, room)
    return rooms


def text_block_anchor(piece, lines, height=TEXT_HEIGHT, step=4.0):
    """Where, how tall and which way a left-aligned block of ``lines`` fits inside the net
    line clear of the outline: (first line's baseline start (2,), text height, rotation
    in degrees). Of the places on a ``step`` grid, the one deepest inside, at the
    largest height from ``height`` down to :data:`MIN_TEXT_HEIGHT` that fits, horizontal
    first (a narrow piece reads along its length); :func:`label_anchor` when none does."""
    net = Polygon(np.asarray(piece.net, dtype=float)).buffer(-TEXT_CLEARANCE_MM)
    if net.is_empty:
        return label_anchor(piece), height, 0
    if net.geom_type != "Polygon":  # a waist pinched off by the clearance: the larger part
        net = max(net.geoms, key=lambda g: g.area)
    xmin, ymin, xmax, ymax = net.bounds
    # horizontal first, then along the piece's length (its smallest bounding rectangle's long side)
    frame = np.asarray(net.minimum_rotated_rectangle.exterior.coords)[:3]
    sides = np.diff(frame, axis=0)
    longest = sides[int(np.argmax(np.linalg.norm(sides, axis=1)))]
    along = float(np.degrees(np.arctan2(longest[1], longest[0]))) % 180.0
    rotations = [0.0] + [r for r in (along if along <= 90.0 else along - 180.0, 90.0) if abs(r) > 1.0]
    xs, ys = np.meshgrid(np.arange(xmin, xmax, step), np.arange(ymin, ymax, step))
    anchors = np.stack([xs.ravel(), ys.ravel()], axis=1)  # row by row, as the grid is read
    boundary = np.asarray(net.exterior.coords, dtype=float)
    size = height
    while size >= MIN_TEXT_HEIGHT - 1e-9:
        for rotation in rotations:
            rooms = _rooms(anchors, _block_corners(lines, size, rotation), boundary)
            # deepest first; a tie (to a micrometre) goes to the first place on the grid
            for k in np.lexsort((np.arange(len(rooms)), -np.round(rooms, 3))):
                if rooms[k] < 0:
                    break
                if net.contains(text_block_box(anchors[k], lines, size, rotation)):
                    return anchors[k], size, rotation
        size -= 0.5
    return label_anchor(piece), height, 0


def default_style_name(pattern):
    """``"<body> scheme <scheme>"``, or what of it is known."""
    parts = [pattern.body, f"scheme {pattern.scheme}" if pattern.scheme else ""]
    return " ".join(p for p in parts if p) or "MTM pattern"


def piece_text(piece, pattern):
    """The keyed AAMA piece text lines (``Piece Name:``, ``Size:``, ``Quantity:``,
    ``Category:``, ``Material:``)."""
    return [f"Piece Name: {piece.name}", f"Size: {pattern.size_name}",
            f"Quantity: {int(piece.cut_count)}", "Category: BODICE", "Material: SHELL"]


def style_text(pattern, style_name):
    """The keyed AAMA style text lines, written once in ENTITIES (the file's header text)."""
    now = datetime.datetime.now()
    lines = ["ANSI/AAMA VERSION: 1.0.0",
             f"Product: {style_name}",
             f"Style Name: {style_name}",
             f"Creation Date: {now.date().isoformat()}",
             f"Creation Time: {now.strftime('%H:%M:%S')}",
             f"Author: MTM Workbench {__version__}",
             f"Sample Size: {pattern.size_name}",
             "Grade Rule Table: none (made to measure)",
             "Units: METRIC"]
    if pattern.customer:
        lines.insert(lines.index(f"Sample Size: {pattern.size_name}"), f"Customer: {pattern.customer}")
    return lines


def turn_and_curve_points(cut):
    """The cut line's vertices split into turn points (corners) and curve points, (k, 2) each."""
    cut = np.asarray(cut, dtype=float)
    ahead = np.roll(cut, -1, axis=0) - cut
    behind = cut - np.roll(cut, 1, axis=0)
    turn = np.degrees(np.abs(np.arctan2(_cross(behind, ahead), np.einsum("ij,ij->i", behind, ahead))))
    corner = turn > TURN_POINT_DEG
    return cut[corner], cut[~corner]


def _points(points, base):
    return [(float(x), float(y)) for x, y in np.asarray(points, dtype=float) - base]


def _line_step(height, rotation):
    """From one text line's baseline start to the next one's (to the lines' right side)."""
    turn = np.radians(rotation)
    return 1.6 * height * np.array([np.sin(turn), -np.cos(turn)])


def _add_text_lines(layout, lines, first, layer, height=TEXT_HEIGHT, rotation=0):
    step = _line_step(height, rotation)
    for row, line in enumerate(lines):
        x, y = np.asarray(first, dtype=float) + row * step
        layout.add_text(line, dxfattribs={"layer": layer, "height": float(height), "insert": (float(x), float(y)),
                                          "rotation": float(rotation)})


def _add_piece_block(doc, piece, pattern):
    """Define the piece's block in its own frame; return the base point (insert point)."""
    base = np.asarray(piece.cut, dtype=float).min(axis=0)
    block = doc.blocks.new(piece.name, base_point=(0.0, 0.0))
    block.add_polyline2d(_points(piece.cut, base), close=True, dxfattribs={"layer": AAMA_LAYERS["cut"]})
    block.add_polyline2d(_points(piece.net, base), close=True, dxfattribs={"layer": AAMA_LAYERS["sew"]})
    grain = np.asarray(piece.grain, dtype=float)
    if np.linalg.norm(grain[1] - grain[0]) > 0:
        start, end = _points(grain, base)
        block.add_line(start, end, dxfattribs={"layer": AAMA_LAYERS["grain"]})
    turns, curves = turn_and_curve_points(piece.cut)
    for points, layer in ((turns, AAMA_LAYERS["turn"]), (curves, AAMA_LAYERS["curve"])):
        for point in _points(points, base):
            block.add_point(point, dxfattribs={"layer": layer})
    if piece.fold and piece.fold in piece.stretches:
        # the mirror line: the fold's two corners (the fold of the fabric is straight)
        start, end = _points(np.asarray(piece.stretches[piece.fold], dtype=float)[[0, -1]], base)
        block.add_line(start, end, dxfattribs={"layer": AAMA_LAYERS["fold"]})
    for line in piece.internal_lines.values():
        block.add_polyline2d(_points(line, base), dxfattribs={"layer": AAMA_LAYERS["internal"]})
    for notch in drawn_notches(piece):
        start, end = _points(notch_segment(piece, notch), base)
        block.add_line(start, end, dxfattribs={"layer": AAMA_LAYERS["notch"]})
    for hole in np.asarray(piece.drill_holes, dtype=float).reshape(-1, 2):
        block.add_point(tuple(hole - base), dxfattribs={"layer": AAMA_LAYERS["drill"]})
    keyed = piece_text(piece, pattern)
    anchor, height, rotation = text_block_anchor(piece, keyed + list(piece.label))
    anchor = anchor - base
    _add_text_lines(block, keyed, anchor, AAMA_LAYERS["piece_text"], height, rotation)
    _add_text_lines(block, piece.label, anchor + len(keyed) * _line_step(height, rotation), AAMA_LAYERS["annotation"],
                    height, rotation)
    return base


def write_dxf(pattern, path, style_name=None, version=DXF_VERSION):
    """Write the laid-out pattern as an AAMA / ASTM D6673-style DXF, atomically.

    Lines are classic POLYLINE entities (not LWPOLYLINE) in either version, which every
    AAMA reader knows. R12 (AC1009, the default) is what cutting-room software and
    Seamly2D read; R2000 (AC1015) adds ``$INSUNITS`` and is what FreeCAD 0.20's importer
    needs (it reads no block geometry from R12).

    Parameters
    ----------
    pattern : Pattern
        Pieces already laid out (mm); each becomes a block named after the piece.
    path : str or path
        The .dxf file; replaced only once the whole file is written.
    style_name : str, optional
        The ``Style Name:`` text; default ``"<body> scheme <scheme>"``.
    version : str
        ``"R12"`` or ``"R2000"`` (:data:`DXF_VERSIONS`).

    Raises
    ------
    GeometryError
        No pieces, clashing or invalid piece names, NaN coordinates, an unknown version.
    """
    if version not in DXF_VERSIONS:
        raise GeometryError(path, f"DXF version {version!r} is not one of {', '.join(DXF_VERSIONS)}")
    validate_pattern(pattern, path)
    for piece in pattern.pieces:
        if not is_valid_block_name(piece.name) or piece.name.startswith("*"):
            raise GeometryError(path, f"piece name {piece.name!r} cannot be a DXF block name")
    doc = ezdxf.new(version)
    if version != "R12":
        doc.units = ezdxf.units.MM  # $INSUNITS = 4
        doc.header["$MEASUREMENT"] = 1  # metric
    for layer in dict.fromkeys(AAMA_LAYERS.values()):
        doc.layers.add(layer, color=LAYER_COLOURS.get(layer, 7))
    model = doc.modelspace()
    for piece in pattern.pieces:
        base = _add_piece_block(doc, piece, pattern)
        model.add_blockref(piece.name, (float(base[0]), float(base[1])), dxfattribs={"layer": AAMA_LAYERS["cut"]})
    # The style text sits above the pattern, its last line one line clear of the pieces.
    style_lines = style_text(pattern, style_name or default_style_name(pattern))
    xmin, _, _, ymax = pattern.bounds()
    style_start = (xmin, ymax + 1.6 * TEXT_HEIGHT * len(style_lines))
    _add_text_lines(model, style_lines, style_start, AAMA_LAYERS["style_text"])
    # the extents: readers that scale to fit (Inkscape) use them
    xmax, ymin = pattern.bounds()[2], pattern.bounds()[1]
    text_right = xmin + 0.7 * TEXT_HEIGHT * max(len(line) for line in style_lines)
    extmin = (float(xmin), float(ymin), 0.0)
    extmax = (float(max(xmax, text_right)), float(style_start[1] + TEXT_HEIGHT), 0.0)
    doc.header["$EXTMIN"], doc.header["$EXTMAX"] = extmin, extmax
    # ezdxf writes the header's extents from the modelspace layout's on saving
    model.dxf_layout.dxf.extmin, model.dxf_layout.dxf.extmax = extmin, extmax
    with atomic_write(path, "wt", encoding=doc.output_encoding, errors="dxfreplace") as stream:
        doc.write(stream)
