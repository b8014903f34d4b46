"""Tiled 1:1 PDF, strain map and layout PNGs, checked from the files' own numbers.

The PDF checks read the written file with a small content-stream reader below (no PDF
library): page MediaBox, path coordinates in points, clip rectangles and shown text.
"""

import os
import pathlib
import re
import subprocess
import sys
import zlib

import matplotlib
import matplotlib.image
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from MTMWorkbench.errors import GeometryError, MTMError
from MTMWorkbench.pattern.pdf import TITLE_BLOCK_MM, tile_grid, write_tiled_pdf
from MTMWorkbench.pattern.strain_map import (
    STRAIN_COLOURMAP, layout_size_px, rasterise_triangles, strain_figure, triangle_strain_pct, write_layout_png,
    write_strain_png, write_strain_pngs)
from MTMWorkbench.pattern.types import Notch, Pattern, PatternPiece

PT_PER_MM = 72 / 25.4
A4_PT, LETTER_PT = (595.28, 841.89), (612.0, 792.0)


# ---------------------------------------------------------------- pattern built by hand

def rectangle(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)  # counter-clockwise


def rectangle_piece(width, height, allowance=10.0, name="front"):
    """A ``width`` x ``height`` mm net at the origin, cut line offset outwards by hand."""
    a = allowance
    return PatternPiece(
        name=name, net=rectangle(0, 0, width, height), cut=rectangle(-a, -a, width + a, height + a),
        seam_allowance=a, stretches={"CF": np.array([[0.0, 0.0], [0.0, height]])},
        internal_lines={"dart": np.array([[0.4 * width, 0.0], [0.45 * width, 0.4 * height], [0.5 * width, 0.0]])},
        landmarks={"BP": np.array([0.45 * width, 0.5 * height])},
        grain=np.array([[0.5 * width, 0.1 * height], [0.5 * width, 0.9 * height]]),
        notches=[Notch(np.array([width, 0.5 * height]), np.array([1.0, 0.0]), "side")],
        fold="CF", cut_count=1, label=[name, "scheme A"])


def pattern_of(*pieces):
    return Pattern(list(pieces), scheme="A", body="test-body")


# ---------------------------------------------------------------- a minimal PDF reader

TOKEN = re.compile(rb"""
    \((?:\\.|[^\\()])*\)              # literal string (matplotlib escapes inner parentheses)
  | <<|>>|\[|\]
  | <[0-9A-Fa-f\s]*>                  # hex string
  | /[^\s/\[\]()<>{}%]+               # name
  | [-+]?(?:\d+\.\d*|\.\d+|\d+)       # number
  | [A-Za-z'"*]+                      # operator
""", re.X | re.S)
PAINT = {b"S", b"s", b"f", b"F", b"f*", b"B", b"B*", b"b", b"b*", b"n"}


def literal(token):
    body = token[1:-1]
    body = re.sub(rb"\\([0-7]{1,3})", lambda m: bytes([int(m.group(1), 8)]), body)
    return re.sub(rb"\\(.)", rb"\1", body).decode("latin-1")


def read_pages(data):
    """[(mediabox (4,), content stream bytes, stream was deflated)] in page order."""
    def obj(number):
        return re.search(rb"(?<!\d)%d 0 obj\s*(.*?)endobj" % number, data, re.S).group(1)

    kids = re.search(rb"/Type /Pages /Kids \[([^\]]*)\]", data).group(1)
    pages = []
    for number in map(int, re.findall(rb"(\d+) 0 R", kids)):
        page = obj(number)
        mediabox = [float(v) for v in re.search(rb"/MediaBox \[([^\]]*)\]", page).group(1).split()]
        contents = int(re.search(rb"/Contents (\d+) 0 R", page).group(1))
        head = re.search(rb"(?<!\d)%d 0 obj\s*<<(.*?)>>\s*stream\r?\n" % contents, data, re.S)
        length = re.search(rb"/Length (\d+)( 0 R)?", head.group(1))
        size = int(obj(int(length.group(1))).strip()) if length.group(2) else int(length.group(1))
        stream = data[head.end():head.end() + size]
        deflated = b"/FlateDecode" in head.group(1)
        pages.append((mediabox, zlib.decompress(stream) if deflated else stream, deflated))
    return pages


def parse_content(stream):
    """Paths (page points, after the CTM), clip rectangles and text blocks of one page."""
    paths, clips, texts = [], [], []
    ctm, dash, stack = np.eye(3), [], []
    operands, subpaths, text, clip_next = [], [], None, False

    def to_page(x, y):
        return tuple((np.array([x, y, 1.0]) @ ctm)[:2])

    for token in TOKEN.findall(stream):
        if token[:1] == b"(":
            operands.append(literal(token))
        elif token in (b"[", b"<<"):
            operands.append(token)
        elif token in (b"]", b">>"):
            start = max(i for i, v in enumerate(operands) if v in (b"[", b"<<"))
            operands[start:] = [operands[start + 1:]]
        elif re.fullmatch(rb"[-+]?[\d.]+", token) or token[:1] in (b"/", b"<"):
            operands.append(float(token) if token[:1] not in (b"/", b"<") else token)
        else:  # an operator
            op, args = token, operands
            operands = []
            if op == b"q":
                stack.append((ctm, dash))
            elif op == b"Q":
                ctm, dash = stack.pop()
            elif op == b"cm":
                a, b, c, d, e, f = args
                ctm = np.array([[a, b, 0], [c, d, 0], [e, f, 1]]) @ ctm
            elif op == b"d":
                dash = list(args[0])
            elif op == b"m":
                subpaths.append({"points": [to_page(*args)], "closed": False})
            elif op in (b"l", b"c", b"v", b"y"):
                subpaths[-1]["points"].append(to_page(*args[-2:]))
            elif op == b"h":
                subpaths[-1]["closed"] = True
            elif op == b"re":
                x, y, w, h = args
                subpaths.append({"points": [to_page(x, y), to_page(x + w, y), to_page(x + w, y + h),
                                            to_page(x, y + h)], "closed": True, "re": (x, y, w, h)})
            elif op in (b"W", b"W*"):
                clip_next = True
            elif op in PAINT:
                if clip_next:
                    clips.extend(s["re"] for s in subpaths if "re" in s)
                elif subpaths:
                    paths.append({"subpaths": subpaths, "dash": dash, "op": op})
                subpaths, clip_next = [], False
            elif op == b"BT":
                text = []
            elif op in (b"Tj", b"'"):
                text.append(args[-1])
            elif op == b"TJ":
                text.append("".join(v for v in args[-1] if isinstance(v, str)))
            elif op == b"ET":
                texts.append("".join(text))
    return paths, clips, texts


def axis_aligned_boxes(paths):
    """(xmin, ymin, width, height) in points of every 4-corner axis-aligned closed subpath."""
    boxes = []
    for path in paths:
        for sub in path["subpaths"]:
            points = np.array(sub["points"])
            if len(points) == 5 and np.allclose(points[0], points[-1], atol=1e-6):
                points = points[:4]
            if len(points) != 4 or not (sub["closed"] or len(sub["points"]) == 5):
                continue
            sides = np.diff(np.vstack([points, points[:1]]), axis=0)
            if np.all(np.isclose(sides, 0, atol=1e-6).any(axis=1)):
                low, high = points.min(axis=0), points.max(axis=0)
                boxes.append((*low, *(high - low)))
    return boxes


def squares_with_side(paths, side_pt, tolerance=0.05):
    return [b for b in axis_aligned_boxes(paths) if abs(b[2] - side_pt) < tolerance
            and abs(b[3] - side_pt) < tolerance]


def pdf_pages(tmp_path, pattern, name="out.pdf", **options):
    path = tmp_path / name
    tiles = write_tiled_pdf(pattern, path, **options)
    return tiles, [(mediabox, *parse_content(stream)) for mediabox, stream, _ in read_pages(path.read_bytes())]


def tile_pages(tiles, pages):
    """The pages that hold the tiles (after the test squares' own page, when there is one)."""
    assert len(pages) in (len(tiles), len(tiles) + 1)
    return pages[len(pages) - len(tiles):]


# ---------------------------------------------------------------- PDF: scale, pages, labels

@pytest.mark.parametrize("paper, mediabox", [("A4", A4_PT), ("Letter", LETTER_PT)])
def test_media_box_and_test_squares_are_true_size(tmp_path, paper, mediabox):
    _, pages = pdf_pages(tmp_path, pattern_of(rectangle_piece(300, 200)), paper=paper)
    for box_pt, paths, _, _ in pages:
        assert box_pt[:2] == [0, 0]
        assert box_pt[2:] == pytest.approx(mediabox, abs=0.1)
    first_paths = pages[0][1]
    assert len(squares_with_side(first_paths, 100 * PT_PER_MM)) == 1  # 283.46 pt
    assert 100 * PT_PER_MM == pytest.approx(283.46, abs=0.005)
    assert len(squares_with_side(first_paths, 288.0)) == 1  # 4 in
    for _, paths, _, _ in pages[1:]:
        assert not squares_with_side(paths, 100 * PT_PER_MM, tolerance=3.0)
        assert not squares_with_side(paths, 288.0, tolerance=3.0)
    assert any("10 cm x 10 cm" in t for t in pages[0][3])
    assert any("4 in x 4 in" in t for t in pages[0][3])


@pytest.mark.parametrize("paper, rows, columns", [
    # cut 380 x 520 mm. A4 printable 190 x 277, steps 180 x 267: columns 1 + ceil(190 / 180) = 3,
    # rows 1 + ceil(243 / 267) = 2. Letter printable 195.9 x 259.4, steps 185.9 x 249.4:
    # columns 1 + ceil(184.1 / 185.9) = 2, rows 1 + ceil(260.6 / 249.4) = 3.
    ("A4", 2, 3), ("Letter", 3, 2)])
def test_pages_are_the_tiles_needed_each_labelled(tmp_path, paper, rows, columns):
    tiles, pages = pdf_pages(tmp_path, pattern_of(rectangle_piece(360, 500)), paper=paper)
    assert len(tiles) == rows * columns
    expected = [f"R{r} C{c}" for r in range(1, rows + 1) for c in range(1, columns + 1)]
    first = len(pages) - len(tiles) + 1  # after the test squares' own page, if they needed one
    for index, (label, (_, _, _, texts)) in enumerate(zip(expected, tile_pages(tiles, pages)), start=first):
        assert label in texts
        assert f"page {index} of {len(pages)}" in texts
        others = {f"R{r} C{c}" for r in range(1, 4) for c in range(1, 4)} - {label}
        assert not others & set(texts)


def test_rectangle_maps_back_to_its_size_across_tiles(tmp_path):
    # Net 300 x 200 at the origin, cut -10..310 x -10..210. A4 with 10 mm margins: printable
    # 190 x 277, two columns 180 mm apart cover 370 mm, 50 mm spare: the cut keeps 15 mm from
    # the right edge, 35 mm from the left, so C1 starts at x = -10 - 35 = -45 and C2 at 135.
    # One row, 57 mm spare: 15 mm below the cut, so y0 = -10 - 15 = -25.
    tiles, pages = pdf_pages(tmp_path, pattern_of(rectangle_piece(300, 200)), margin_mm=10, overlap_mm=10)
    origins = [(-45.0, -25.0), (135.0, -25.0)]
    assert [(t.x0, t.y0) for t in tiles] == origins
    margin = 10.0
    net_x = []
    for (_, paths, clips, _), (x0, y0) in zip(tile_pages(tiles, pages), origins):
        # Everything is clipped to the printable area, the same rectangle on every page.
        assert {tuple(round(v, 3) for v in c) for c in clips} == {
            (round(margin * PT_PER_MM, 3),) * 2 + (round(190 * PT_PER_MM, 3), round(277 * PT_PER_MM, 3))}

        def to_pattern_mm(points):
            return np.array(points) / PT_PER_MM - margin + (x0, y0)

        # One path's points (clipping to the paper splits a path into subpaths).
        drawn = [(to_pattern_mm(np.vstack([s["points"] for s in p["subpaths"]])), bool(p["dash"])) for p in paths]
        # Height 200 and width: the net (the fold line on x = 0 is also 200 high, dash-dotted).
        net = [q for q, dashed in drawn if dashed and np.ptp(q[:, 1]) == pytest.approx(200, abs=1e-3)
               and np.ptp(q[:, 0]) > 100]
        cut = [q for q, dashed in drawn if not dashed and np.ptp(q[:, 1]) == pytest.approx(220, abs=1e-3)]
        assert len(net) == 1 and len(cut) == 1
        assert net[0][:, 1].min() == pytest.approx(0.0, abs=1e-3)
        assert cut[0][:, 1].min() == pytest.approx(-10.0, abs=1e-3)
        net_x.append(net[0][:, 0])
        if x0 == 135.0:  # page 2 shows the notch on the right edge and the grain line (x = 150)
            strokes = [q for q, _ in drawn if len(q) == 2]
            assert any(np.allclose(q, [[300, 100], [310, 100]], atol=1e-3) for q in strokes)
            points = np.vstack([q for q, _ in drawn])
            for tip in ([150, 20], [150, 180]):  # arrow heads at both ends
                # matplotlib pulls a head's outline back by about its stroke width.
                assert np.abs(points - tip).max(axis=1).min() < 0.5
    # The left edge is on page 1, the right edge on page 2 (the rest runs off the paper).
    left, right = net_x[0].min(), net_x[1].max()
    assert left == pytest.approx(0.0, abs=1e-3)
    assert right == pytest.approx(300.0, abs=1e-3)
    assert right - left == pytest.approx(300.0, abs=1e-3)
    assert net_x[0].max() > 190 - 45 and net_x[1].min() < 135  # each page's part runs off its paper


def test_registration_marks_of_neighbours_fall_on_the_same_pattern_points(tmp_path):
    tiles, pages = pdf_pages(tmp_path, pattern_of(rectangle_piece(300, 200)))
    crosses = []
    for (_, paths, _, _), tile in zip(tile_pages(tiles, pages), tiles):
        # A cross is a horizontal and a vertical 10 mm stroke through the same point.
        strokes = [np.array(s["points"]) / PT_PER_MM - 10 + (tile.x0, tile.y0)
                   for p in paths for s in p["subpaths"] if len(s["points"]) == 2]
        horizontal = {tuple(np.round(s.mean(axis=0), 3)) for s in strokes
                      if abs(s[0, 1] - s[1, 1]) < 1e-6 and abs(abs(s[0, 0] - s[1, 0]) - 10) < 1e-6}
        vertical = {tuple(np.round(s.mean(axis=0), 3)) for s in strokes
                    if abs(s[0, 0] - s[1, 0]) < 1e-6 and abs(abs(s[0, 1] - s[1, 1]) - 10) < 1e-6}
        crosses.append(horizontal & vertical)
        assert len(crosses[-1]) == 4
    # C1's right-hand crosses are C2's left-hand ones: x = -45 + 190 - 5 = 140 = 135 + 5.
    shared = crosses[0] & crosses[1]
    assert {x for x, _ in shared} == {140.0} and len(shared) == 2


def test_compress_option_and_rc_params_untouched(tmp_path):
    before = matplotlib.rcParams["pdf.compression"]
    pattern = pattern_of(rectangle_piece(300, 200))
    write_tiled_pdf(pattern, tmp_path / "plain.pdf", compress=False)
    write_tiled_pdf(pattern, tmp_path / "deflated.pdf")
    assert matplotlib.rcParams["pdf.compression"] == before
    plain, deflated = (read_pages((tmp_path / n).read_bytes()) for n in ("plain.pdf", "deflated.pdf"))
    assert not any(d for _, _, d in plain) and all(d for _, _, d in deflated)
    assert [s for _, s, _ in plain] == [s for _, s, _ in deflated]  # same drawing either way


@pytest.mark.parametrize("pieces", [
    [rectangle_piece(40, 30, allowance=5)],
    # A piece in the top left corner, where stacking the squares would put them, and one at
    # the bottom right: there is room between them only for squares placed around them.
    [rectangle_piece(30, 30, allowance=0, name="a").transformed(np.eye(2), (0, 220)),
     rectangle_piece(30, 30, allowance=0, name="b").transformed(np.eye(2), (120, 0))]])
def test_test_squares_keep_clear_of_pieces_when_there_is_room(tmp_path, pieces):
    tiles, pages = pdf_pages(tmp_path, pattern_of(*pieces))
    assert len(pages) == 1
    tile, paths = tiles[0], pages[0][1]
    cut = unary_union([Polygon(p.cut) for p in pieces])
    found = squares_with_side(paths, 100 * PT_PER_MM) + squares_with_side(paths, 288.0)
    assert len(found) == 2
    squares = []
    for x, y, w, h in found:
        x_mm, y_mm = x / PT_PER_MM - 10 + tile.x0, y / PT_PER_MM - 10 + tile.y0
        squares.append(box(x_mm, y_mm, x_mm + w / PT_PER_MM, y_mm + h / PT_PER_MM))
        assert not squares[-1].intersects(cut)
        assert box(*tile.region()).contains(squares[-1])
    assert not squares[0].intersects(squares[1])
    # the title block too: clear of the pieces and of both squares
    (x, y, w, h), = [b for b in axis_aligned_boxes(paths)
                     if (b[2], b[3]) == pytest.approx(tuple(v * PT_PER_MM for v in TITLE_BLOCK_MM), abs=0.5)]
    x_mm, y_mm = x / PT_PER_MM - 10 + tile.x0, y / PT_PER_MM - 10 + tile.y0
    title = box(x_mm, y_mm, x_mm + w / PT_PER_MM, y_mm + h / PT_PER_MM)
    assert not title.intersects(cut) and not any(title.intersects(q) for q in squares)
    assert any(t.startswith("scheme") for t in pages[0][3])  # the pattern's title, in it


# pieces filling 3 x 2 tiles to within a few mm: the first tile has no free corner
@pytest.mark.parametrize("paper, width, height", [("A4", 545, 540), ("Letter", 555, 506)])
def test_a_full_first_page_puts_the_test_squares_on_a_page_of_their_own(tmp_path, paper, width, height):
    tiles, pages = pdf_pages(tmp_path, pattern_of(rectangle_piece(width, height, allowance=0)), paper=paper)
    assert len(pages) == len(tiles) + 1
    mediabox, paths, _, texts = pages[0]
    assert len(squares_with_side(paths, 100 * PT_PER_MM)) == 1 and len(squares_with_side(paths, 288.0)) == 1
    assert any("10 cm x 10 cm" in t for t in texts) and f"page 1 of {len(pages)}" in texts
    # nothing of the pattern on it: its only ink (past the white page) is the two squares
    assert not any(t.startswith("R1 C1") for t in texts)
    # and the title block
    assert len([b for b in axis_aligned_boxes(paths) if b[2] < mediabox[2] - 1.0]) == 3
    assert sum(len(p["subpaths"]) for p in paths) == 4
    for index, (_, tile_paths, _, tile_texts) in enumerate(pages[1:], start=2):
        assert not squares_with_side(tile_paths, 100 * PT_PER_MM, tolerance=3.0)
        assert f"page {index} of {len(pages)}" in tile_texts


def test_failed_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "pattern.pdf"
    target.write_bytes(b"old")
    with pytest.raises(MTMError, match="no pieces"):
        write_tiled_pdf(pattern_of(), target)
    with pytest.raises(MTMError, match="unknown paper"):
        write_tiled_pdf(pattern_of(rectangle_piece(300, 200)), target, paper="A3")
    with pytest.raises(MTMError, match="no room for the test squares"):
        write_tiled_pdf(pattern_of(rectangle_piece(300, 200)), target, margin_mm=50)
    with pytest.raises(MTMError, match="cannot write"):
        write_tiled_pdf(pattern_of(rectangle_piece(300, 200)), tmp_path / "missing" / "p.pdf")
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pattern.pdf"]


@settings(max_examples=60, deadline=None)
@given(width=st.floats(1, 2500), height=st.floats(1, 2500), overlap=st.floats(0, 40),
       paper=st.sampled_from(["A4", "Letter"]))
def test_tiles_cover_the_pattern_with_the_fewest_pages(width, height, overlap, paper):
    bounds = (-20.0, 5.0, -20.0 + width, 5.0 + height)
    tiles = tile_grid(bounds, paper, margin_mm=10, overlap_mm=overlap)
    columns, rows = max(t.column for t in tiles), max(t.row for t in tiles)
    assert len(tiles) == rows * columns
    t = tiles[0]
    for count, extent, size in ((columns, width, t.width), (rows, height, t.height)):
        covered = size + (count - 1) * (size - overlap)
        assert covered >= extent - 1e-6
        assert count == 1 or covered - (size - overlap) < extent  # one fewer would not do
    assert min(u.x0 for u in tiles) <= bounds[0] and max(u.x0 + u.width for u in tiles) >= bounds[2] - 1e-6
    assert min(u.y0 for u in tiles) <= bounds[1] and max(u.y0 + u.height for u in tiles) >= bounds[3] - 1e-6
    by_place = {(u.row, u.column): u for u in tiles}
    for (row, column), u in by_place.items():
        if (row, column + 1) in by_place:  # neighbours share the overlap; regions abut
            right = by_place[row, column + 1]
            assert u.x0 + u.width - right.x0 == pytest.approx(overlap, abs=1e-9)
            assert u.region()[2] == pytest.approx(right.region()[0], abs=1e-9)
        if (row + 1, column) in by_place:  # row 2 lies below row 1
            below = by_place[row + 1, column]
            assert below.y0 + below.height - u.y0 == pytest.approx(overlap, abs=1e-9)


# ---------------------------------------------------------------- strain map and layout PNGs

SQUARE_UV = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])
SQUARE_TRIANGLES = np.array([[0, 1, 2], [0, 2, 3]])
# Edges in no particular order, one written j-i: triangle sides must still be found.
SQUARE_EDGES = np.array([[2, 3], [1, 0], [0, 2], [1, 2], [0, 3]])
# Lower triangle (0-1, 1-2, 0-2): (6 + 3 + 0) / 3 = 3 %; upper (0-2, 2-3, 0-3): (0 - 3 - 1.5) / 3 = -1.5 %.
SQUARE_STRAIN = np.array([-0.03, 0.06, 0.0, 0.03, -0.015])


def test_triangle_strain_is_the_mean_of_its_edges():
    assert triangle_strain_pct(SQUARE_TRIANGLES, SQUARE_EDGES, SQUARE_STRAIN) == pytest.approx([3.0, -1.5])
    with pytest.raises(GeometryError, match="not one of the mesh edges"):
        triangle_strain_pct(SQUARE_TRIANGLES, SQUARE_EDGES[:-1], SQUARE_STRAIN[:-1])
    with pytest.raises(GeometryError, match="strains for"):
        triangle_strain_pct(SQUARE_TRIANGLES, SQUARE_EDGES, SQUARE_STRAIN[:-1])


def centroid_pixels(figure, uv, triangles):
    """(row, column) of each triangle's centroid in the figure's PNG."""
    figure.canvas.draw()  # settles the equal aspect
    x, y = figure.axes[0].transData.transform(uv[triangles].mean(axis=1)).T
    return np.column_stack([figure.bbox.height - y, x]).astype(int)


def test_strain_png_colours_triangles_by_strain(tmp_path):
    path = tmp_path / "strain.png"
    write_strain_png(SQUARE_UV, SQUARE_TRIANGLES, SQUARE_EDGES, SQUARE_STRAIN, path, title="front")
    image = matplotlib.image.imread(path)
    assert image.shape == (600, 800, 4)
    pixels = centroid_pixels(strain_figure(SQUARE_UV, SQUARE_TRIANGLES, SQUARE_EDGES, SQUARE_STRAIN),
                             SQUARE_UV, SQUARE_TRIANGLES)
    colourmap = matplotlib.colormaps[STRAIN_COLOURMAP]
    # The scale is +-3 % (the largest triangle value): +3 % is the red end, -1.5 % a quarter up.
    stretched, compressed = (image[r, c, :3] for r, c in pixels)
    assert stretched == pytest.approx(colourmap(1.0)[:3], abs=2 / 255)
    assert compressed == pytest.approx(colourmap(0.25)[:3], abs=2 / 255)
    assert stretched[0] > 3 * max(stretched[1], stretched[2])  # red
    assert compressed[2] > compressed[0] + 0.2  # blue


def test_strain_png_of_an_unstrained_mesh_is_neutral(tmp_path):
    path = tmp_path / "zero.png"
    zero = np.zeros(len(SQUARE_EDGES))
    write_strain_png(SQUARE_UV, SQUARE_TRIANGLES, SQUARE_EDGES, zero, path)
    image = matplotlib.image.imread(path)
    for row, column in centroid_pixels(strain_figure(SQUARE_UV, SQUARE_TRIANGLES, SQUARE_EDGES, zero),
                                       SQUARE_UV, SQUARE_TRIANGLES):
        rgb = image[row, column, :3]
        assert rgb == pytest.approx(matplotlib.colormaps[STRAIN_COLOURMAP](0.5)[:3], abs=2 / 255)
        assert rgb.min() > 0.9 and np.ptp(rgb) < 0.03  # near white, no tint


def test_rasterised_triangles_cover_the_pixel_centres_inside_them():
    # A 10 x 6 pixel image; the square 2..8 x 0..6 split on its diagonal (2, 0)-(8, 6), which
    # runs through six pixel centres; the second triangle wound the other way (a flipped one is
    # drawn too); a third of no area.
    corners = np.array([[[2, 0], [8, 0], [8, 6]], [[2, 0], [2, 6], [8, 6]], [[0, 0], [5, 0], [9, 0]]], float)
    covering = rasterise_triangles(corners, 10, 6)
    assert covering.shape == (6, 10)
    rows, columns = np.mgrid[0:6, 0:10] + 0.5
    in_square = (columns > 2) & (columns < 8)  # 36 centres, none on the square's edges
    assert np.array_equal(covering >= 0, in_square)
    # right of the diagonal (rows run down) the first triangle; on it and left of it the
    # second: a centre on the shared side goes to the higher index
    assert np.array_equal(covering[in_square], np.where(rows < columns - 2, 0, 1)[in_square])
    assert (covering[(rows == columns - 2) & in_square] == 1).sum() == 6
    assert not (covering == 2).any()
    assert (rasterise_triangles(corners + (20.0, 0.0), 10, 6) == -1).all()  # off the image


def test_strain_pngs_written_together_match_those_written_one_by_one(tmp_path):
    # The batch keeps one figure: the second map must not inherit the first's scale or title.
    other_uv = np.array([[0.0, 0.0], [300.0, 0.0], [300.0, 40.0], [0.0, 40.0]])
    maps = [(SQUARE_UV, SQUARE_TRIANGLES, SQUARE_EDGES, SQUARE_STRAIN, tmp_path / "a.png", "first"),
            (other_uv, SQUARE_TRIANGLES, SQUARE_EDGES, 0.2 * SQUARE_STRAIN, tmp_path / "b.png", "")]
    write_strain_pngs(maps)
    for uv, triangles, edges, strain, path, title in maps:
        alone = tmp_path / f"alone-{path.name}"
        write_strain_png(uv, triangles, edges, strain, alone, title=title)
        assert np.array_equal(matplotlib.image.imread(path), matplotlib.image.imread(alone))
    assert not np.array_equal(*(matplotlib.image.imread(tmp_path / n) for n in ("a.png", "b.png")))


@pytest.mark.parametrize("dpi, size", [
    # Cut 320 x 220 plus a 50 mm frame each side at 1:5: (420, 320) mm * 0.2 * dpi / 25.4, rounded up.
    (100, (331, 252)), (200, (662, 504))])
def test_layout_png_size_and_cut_line_position(tmp_path, dpi, size):
    pattern = pattern_of(rectangle_piece(300, 200))
    path = tmp_path / "layout.png"
    write_layout_png(pattern, path, dpi=dpi)
    image = matplotlib.image.imread(path)
    assert layout_size_px(pattern, dpi) == size
    assert image.shape[:2] == (size[1], size[0])
    # The image is centred on the bounds' centre (150, 100) mm at px_per_mm = 0.2 * dpi / 25.4.
    px_per_mm = 0.2 * dpi / 25.4

    def pixel(x, y):
        return (int(size[1] / 2 - (y - 100) * px_per_mm), int(size[0] / 2 + (x - 150) * px_per_mm))

    row, column = pixel(-10, 100)  # the middle of the cut line's left edge
    assert image[row, column - 1:column + 2, :3].min() < 0.5
    row, column = pixel(250, 50)  # inside the piece, away from every line and label
    assert image[row - 1:row + 2, column - 1:column + 2, :3].min() > 0.95
    row, column = pixel(150, -30)  # in the frame below the piece
    assert image[row - 1:row + 2, column - 1:column + 2, :3].min() > 0.95
    with pytest.raises(GeometryError, match="no pieces"):
        write_layout_png(pattern_of(), tmp_path / "empty.png")
    assert not (tmp_path / "empty.png").exists()


def test_writers_leave_pyplot_and_the_backend_alone(tmp_path):
    script = (
        "import sys, matplotlib\n"
        "backend = matplotlib.rcParams._get_backend_or_none()\n"
        "from tests.test_pattern_pdf import *\n"
        f"write_strain_png(SQUARE_UV, SQUARE_TRIANGLES, SQUARE_EDGES, SQUARE_STRAIN, {str(tmp_path / 's.png')!r})\n"
        f"write_layout_png(pattern_of(rectangle_piece(300, 200)), {str(tmp_path / 'l.png')!r})\n"
        f"write_tiled_pdf(pattern_of(rectangle_piece(300, 200)), {str(tmp_path / 'p.pdf')!r})\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
        "assert matplotlib.rcParams._get_backend_or_none() == backend\n")
    env = dict(os.environ, PYTHONPATH=str(pathlib.Path(__file__).resolve().parents[1]))
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l.png", "p.pdf", "s.png"]
