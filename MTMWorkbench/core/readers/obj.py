"""Wavefront OBJ reader (``v`` and ``f`` statements) and writer."""

import re

import numpy as np

from ...errors import ScanError
from ..atomic import atomic_write
from ._common import (finish, first_columns, float_token, has_hash_nonfinite, line_number, mesh_arrays,
                      normalise_nonfinite, parse_numbers, read_bytes, row_counts, token_starts, triangulate_polygons)

_VERTEX = re.compile(rb"^v[ \t]+([^\n]*)", re.M)
_FACE = re.compile(rb"^f[ \t]+([^\n]*)", re.M)
_LEADING_BLANKS = re.compile(rb"^[ \t]+", re.M)
_SLASH_TAIL = re.compile(rb"/[^ \t\n]*")  # "/t/n" after a vertex index
_TRAILING_COMMENT = re.compile(rb"#[^\n]*")
_SLASH, _NEWLINE = ord("/"), ord("\n")
MAX_RUNS = 10_000  # more runs of consecutive v (or f) lines than this: select bytes with numpy


class _Lines:
    """Where each line of the text starts and which statement it holds (numpy, no loop)."""

    def __init__(self, data):
        self.codes = np.frombuffer(data, dtype=np.uint8)
        newlines = np.flatnonzero(self.codes == _NEWLINE)
        self.starts = np.concatenate([[0], newlines + 1])
        self.lengths = np.diff(np.concatenate([self.starts, [len(self.codes)]]))  # with the newline
        padded = np.concatenate([self.codes, np.full(3, _NEWLINE, dtype=np.uint8)])
        self.heads = [padded[self.starts + k] for k in range(3)]  # first 3 bytes of each line

    def keyword(self, word):
        """Boolean mask of the lines starting with ``word`` (1 or 2 bytes) and a blank."""
        after = self.heads[len(word)]
        mask = (after == 32) | (after == 9)
        for k, byte in enumerate(word):
            mask &= self.heads[k] == byte
        return mask

    def body(self, mask):
        """The selected lines (which all start with the same 1-byte keyword) joined, one
        per row, with the keyword blanked."""
        selected = np.flatnonzero(mask)
        if not len(selected):
            return b""
        breaks = np.flatnonzero(np.diff(selected) != 1)
        run_first = np.concatenate([selected[:1], selected[breaks + 1]])
        run_last = np.concatenate([selected[breaks], selected[-1:]])
        if len(run_first) > MAX_RUNS:  # statements interleaved line by line: select bytes
            keep = np.repeat(mask, self.lengths)
            keep[self.starts[mask]] = False
            return self.codes[keep].tobytes()
        # Usually the v (or f) lines form a few long runs: slice them out.
        begins = self.starts[run_first].tolist()
        ends = (self.starts[run_last] + self.lengths[run_last]).tolist()
        joined = b"".join(self.codes[b:e].tobytes() for b, e in zip(begins, ends))
        keyword = joined[:1]
        return b" " + joined[1:].replace(b"\n" + keyword, b"\n ")


def _rows(buf, n_rows, dtype, source, what):
    """Numbers of ``n_rows`` newline-separated rows: (values (k,), counts (n_rows,))."""
    if b"#" in buf:
        buf = _TRAILING_COMMENT.sub(b"", buf)
    if dtype is np.int64 and b"/" in buf:
        # "i/t/n": every number right after a "/" is a texture or normal index
        codes = np.frombuffer(buf, dtype=np.uint8)
        buf = buf.replace(b"/", b" ")
        starts = token_starts(buf)
        values = parse_numbers(buf, dtype, source, what, n_tokens=len(starts))
        is_vertex = np.ones(len(starts), dtype=bool)
        is_vertex[starts > 0] = codes[starts[starts > 0] - 1] != _SLASH
        values, starts = values[is_vertex], starts[is_vertex]
    else:
        starts = token_starts(buf)
        values = parse_numbers(buf, dtype, source, what, n_tokens=len(starts))
    counts = row_counts(buf, starts)[:n_rows]  # the last row's newline adds an empty row
    return values, np.pad(counts, (0, n_rows - len(counts)))


def _bad_line(data, pattern, what, integer, source):
    """The ScanError naming the first unreadable ``pattern`` line (slow, error path only)."""
    for match in pattern.finditer(data):
        text = _TRAILING_COMMENT.sub(b"", match.group(1))
        if integer:
            text = _SLASH_TAIL.sub(b"", text)
        try:
            [int(t) if integer else float_token(t) for t in text.split()]
        except ValueError:
            shown = match.group(0).strip()[:60].decode("utf-8", "replace")
            return ScanError(source, f"bad OBJ {what} at line {line_number(data, match.start())}: '{shown}'")
    return None


def parse_obj(data, source):
    """Read vertices and faces from the bytes of a Wavefront OBJ file.

    ``v x y z [w | r g b]``: the first three numbers are the point. ``f`` corners may be
    ``i``, ``i/t``, ``i//n`` or ``i/t/n``, 1-based or negative (relative to the vertices
    defined so far); polygons are fan-triangulated. Other statements are ignored. NaN
    and infinite coordinates in any common spelling (``nan``, ``inf``, ``1.#QNAN``, ...)
    are read, and those vertices dropped with their faces and a warning.

    Returns
    -------
    RawScan
        ``faces`` is None when the file has no ``f`` statement.
    """
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if has_hash_nonfinite(data):  # 1.#QNAN, -1.#IND: numbers, not comments
        data = normalise_nonfinite(data, microsoft_only=True)
    lines = _Lines(data)
    if ((lines.heads[0] == 32) | (lines.heads[0] == 9)).any():
        data = _LEADING_BLANKS.sub(b"", data)
        lines = _Lines(data)
    warnings = []
    is_vertex, is_face = lines.keyword(b"v"), lines.keyword(b"f")
    n_vertices = int(is_vertex.sum())
    try:
        values, counts = _rows(lines.body(is_vertex), n_vertices, np.float64, source, "vertex")
    except ScanError as error:
        raise _bad_line(data, _VERTEX, "vertex", False, source) or error from None
    if n_vertices and counts.min() < 3:
        row = int(np.argmin(counts))
        line = int(np.flatnonzero(is_vertex)[row]) + 1
        raise ScanError(source, f"OBJ vertex at line {line} has {counts[row]} coordinate(s), expected 3")
    points = first_columns(values, counts, 3)
    if n_vertices and counts.max() > 3:
        warnings.append(f"ignored OBJ vertex {'weights (w)' if counts.max() == 4 else 'colours'}")
    for word, what in ((b"vn", "vertex normals (vn)"), (b"vt", "texture coordinates (vt)")):
        if lines.keyword(word).any():
            warnings.append(f"ignored OBJ {what}")
    if (lines.keyword(b"l") | lines.keyword(b"p")).any():
        warnings.append("ignored OBJ line and point elements (l, p)")
    faces = None
    if is_face.any():
        try:
            corners, corner_counts = _rows(lines.body(is_face), int(is_face.sum()), np.int64, source, "face")
        except ScanError as error:
            raise _bad_line(data, _FACE, "face", True, source) or error from None
        if (corners < 0).any():
            # Relative indices count back from the vertices defined before that face line.
            defined = np.repeat(np.cumsum(is_vertex)[is_face], corner_counts)
            corners = np.where(corners < 0, defined + corners, corners - 1)
        else:
            corners = corners - 1  # 1-based; a 0 becomes -1, out of range
        faces = triangulate_polygons(corners, corner_counts, len(points), warnings)
    return finish(points, faces, source, "obj", warnings)


def read_obj(path):
    """Read a Wavefront OBJ file. See `parse_obj`."""
    return parse_obj(read_bytes(path), str(path))


def write_obj(path, vertices, faces=None, comment=None):
    """Write vertices (and triangles) as a Wavefront OBJ file, atomically.

    Coordinates are written with Python's shortest round-trip representation, so
    `read_obj` returns exactly the same float64 values, in the same order.

    Parameters
    ----------
    path : str or path-like
    vertices : array_like, shape (n, 3)
        Coordinates (mm).
    faces : array_like, shape (m, 3), int, optional
        0-based triangles indexing ``vertices`` (written 1-based).
    comment : str, optional
        Written as ``#`` lines at the top.
    """
    vertices, faces = mesh_arrays(vertices, faces)
    lines = [f"# {line}" for line in (comment or "").splitlines()]
    lines += [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices.tolist()]
    if faces is not None:
        lines += [f"f {a} {b} {c}" for a, b, c in (faces + 1).tolist()]
    with atomic_write(path, "w", encoding="ascii", newline="\n") as handle:
        handle.write("\n".join(lines) + "\n")
