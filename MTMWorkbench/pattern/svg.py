"""SVG of a laid-out pattern at exactly 1:1 in millimetres, for printing and viewing.

The root's ``width``/``height`` are in mm and equal the ``viewBox`` size, so one user unit
is one millimetre on paper. The pattern's y axis points up and SVG's down: every point is
mapped by ``(x, y) -> (x - xmin + margin, ymax + margin - y)``, a flip plus a shift, so the
drawing is the pattern seen from the front (not mirrored) and text stays upright.

Each piece is a ``<g id="piece-<name>">`` holding its cut line (solid), net line (dashed),
fold line, grain line (with an arrow), notches, internal lines (thin) and label text; the
notches and the text position are the same as in the DXF (:mod:`MTMWorkbench.pattern.dxf`).
"""

import re
import xml.etree.ElementTree as ET

import numpy as np

from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.pattern.dxf import TEXT_HEIGHT, label_anchor, notch_segment, validate_pattern
from MTMWorkbench.pattern.notches import drawn_notches

SVG_NAMESPACE = "http://www.w3.org/2000/svg"

#: Blank border around the pattern, mm.
MARGIN = 10.0

#: A drill hole's mark: a circle this big, mm.
DRILL_RADIUS_MM = 1.5

#: Line styles (stroke widths and dashes in mm).
STYLES = {
    "cut": {"stroke": "black", "stroke-width": "0.5"},
    "net": {"stroke": "black", "stroke-width": "0.3", "stroke-dasharray": "3 1.5"},
    "fold": {"stroke": "black", "stroke-width": "0.3", "stroke-dasharray": "6 1.5 1 1.5"},
    "grain": {"stroke": "black", "stroke-width": "0.3", "marker-start": "url(#grain-arrow-start)",
              "marker-end": "url(#grain-arrow)"},
    "notch": {"stroke": "black", "stroke-width": "0.3"},
    "internal": {"stroke": "gray", "stroke-width": "0.15"},
}


def _number(value):
    """Fixed point to 1e-6 mm without trailing zeros (never "-0")."""
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


class _PageMap:
    """Pattern mm (y up) -> SVG user units (mm, y down)."""

    def __init__(self, xmin, ymax):
        self.xmin, self.ymax = xmin, ymax

    def __call__(self, points):
        points = np.asarray(points, dtype=float)
        return np.column_stack([points[:, 0] - self.xmin + MARGIN, self.ymax + MARGIN - points[:, 1]])

    def path(self, points, closed):
        page = self(points)
        corners = " L ".join(f"{_number(x)} {_number(y)}" for x, y in page)
        return f"M {corners}{' Z' if closed else ''}"


def _extent(pattern):
    """(xmin, ymin, xmax, ymax) over every drawn line, mm (grain and internal lines may
    reach past the cut line)."""
    parts = [np.asarray(p.cut, dtype=float) for p in pattern.pieces]
    parts += [np.asarray(p.grain, dtype=float) for p in pattern.pieces]
    parts += [np.asarray(line, dtype=float) for p in pattern.pieces for line in p.internal_lines.values()]
    points = np.vstack(parts)
    return (*points.min(axis=0), *points.max(axis=0))


def _xml_id(name, used):
    """``piece-<name>`` with characters an XML id cannot hold replaced; unique in ``used``."""
    base = "piece-" + re.sub(r"[^A-Za-z0-9_.-]", "_", name)
    candidate, number = base, 1
    while candidate in used:
        number += 1
        candidate = f"{base}-{number}"
    used.add(candidate)
    return candidate


def _line(parent, kind, page, points, closed=False):
    return ET.SubElement(parent, "path", {"class": kind, "d": page.path(points, closed), "fill": "none",
                                          **STYLES[kind]})


def _piece_group(root, piece, page, xml_id):
    group = ET.SubElement(root, "g", {"id": xml_id, "class": "piece", "data-name": piece.name})
    _line(group, "cut", page, piece.cut, closed=True)
    _line(group, "net", page, piece.net, closed=True)
    if piece.fold and piece.fold in piece.stretches:
        fold = np.asarray(piece.stretches[piece.fold], dtype=float)
        _line(group, "fold", page, fold)
        (x0, y0), (x1, y1) = page(fold[[0, -1]])
        angle = float(np.degrees(np.arctan2(y1 - y0, x1 - x0)))
        angle = angle - 180.0 if angle > 90.0 else angle + 180.0 if angle < -90.0 else angle  # upright
        mx, my = page(fold[len(fold) // 2][None, :])[0]
        element = ET.SubElement(group, "text", {"class": "fold-text", "x": _number(mx), "y": _number(my - 1.0),
                                                "font-size": _number(0.8 * TEXT_HEIGHT), "font-family": "sans-serif",
                                                "text-anchor": "middle",
                                                "transform": f"rotate({_number(angle)} {_number(mx)} {_number(my)})"})
        element.text = "place on fold"
    grain = np.asarray(piece.grain, dtype=float)
    if np.linalg.norm(grain[1] - grain[0]) > 0:
        _line(group, "grain", page, grain)
    for notch in drawn_notches(piece):
        _line(group, "notch", page, notch_segment(piece, notch))
    for line in piece.internal_lines.values():
        _line(group, "internal", page, line)
    for hole in np.asarray(piece.drill_holes, dtype=float).reshape(-1, 2):
        cx, cy = page(hole[None, :])[0]
        ET.SubElement(group, "circle", {"class": "drill", "cx": _number(cx), "cy": _number(cy),
                                        "r": _number(DRILL_RADIUS_MM), "fill": "none", "stroke": "black",
                                        "stroke-width": "0.3"})
    for name, point in piece.landmarks.items():
        lx, ly = page(np.asarray(point, dtype=float)[None, :])[0]
        ET.SubElement(group, "path", {"class": "landmark", "d": f"M {_number(lx - 1)} {_number(ly)} h 2 "
                                      f"M {_number(lx)} {_number(ly - 1)} v 2", "stroke": "gray",
                                      "stroke-width": "0.2", "fill": "none"})
        element = ET.SubElement(group, "text", {"class": "landmark-name", "x": _number(lx + 1.2),
                                                "y": _number(ly - 1.2), "font-size": _number(0.5 * TEXT_HEIGHT),
                                                "font-family": "sans-serif", "fill": "gray"})
        element.text = name
    x, y = page(label_anchor(piece)[None, :])[0]
    for row, text in enumerate(_label_lines(piece)):
        element = ET.SubElement(group, "text", {"class": "label", "x": _number(x),
                                                "y": _number(y + 1.6 * TEXT_HEIGHT * row),
                                                "font-size": _number(TEXT_HEIGHT), "font-family": "sans-serif",
                                                "text-anchor": "middle"})
        element.text = text


def _label_lines(piece):
    """Piece name, the piece's label lines, then how many to cut."""
    count = f"Cut {int(piece.cut_count)}" + (" on fold" if piece.fold else "")
    return [piece.name, *(line for line in piece.label if line != piece.name), count]


def pattern_svg(pattern, where="SVG"):
    """The SVG root element of the pattern (1 user unit = 1 mm); see :func:`write_svg`."""
    validate_pattern(pattern, where)
    xmin, ymin, xmax, ymax = _extent(pattern)
    width, height = xmax - xmin + 2 * MARGIN, ymax - ymin + 2 * MARGIN
    size = {"width": f"{_number(width)}mm", "height": f"{_number(height)}mm",
            "viewBox": f"0 0 {_number(width)} {_number(height)}"}
    root = ET.Element("svg", {"xmlns": SVG_NAMESPACE, "version": "1.1", **size})
    ET.SubElement(root, "title").text = pattern.title()
    defs = ET.SubElement(root, "defs")
    # a head at each end, as the PDF draws it (orient="auto-start-reverse" would do with
    # one marker, but not every reader knows it)
    for marker_id, ref, head in (("grain-arrow", "10", "M 0 0 L 10 5 L 0 10 Z"),
                                 ("grain-arrow-start", "0", "M 10 0 L 0 5 L 10 10 Z")):
        marker = ET.SubElement(defs, "marker", {
            "id": marker_id, "viewBox": "0 0 10 10", "refX": ref, "refY": "5", "markerUnits": "userSpaceOnUse",
            "markerWidth": "6", "markerHeight": "6", "orient": "auto"})
        ET.SubElement(marker, "path", {"d": head, "fill": "black"})
    page, used_ids = _PageMap(xmin, ymax), set()
    for piece in pattern.pieces:
        _piece_group(root, piece, page, _xml_id(piece.name, used_ids))
    return root


def write_svg(pattern, path):
    """Write the laid-out pattern as a 1:1 SVG in mm, atomically.

    Parameters
    ----------
    pattern : Pattern
        Pieces already laid out (mm).
    path : str or path
        The .svg file; replaced only once the whole file is written.

    Raises
    ------
    GeometryError
        No pieces, clashing piece names, NaN coordinates.
    """
    root = pattern_svg(pattern, where=path)
    ET.indent(root)
    with atomic_write(path, "w", encoding="utf-8") as handle:
        handle.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        handle.write(ET.tostring(root, encoding="unicode"))
        handle.write("\n")
