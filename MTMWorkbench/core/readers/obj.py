"""Wavefront OBJ reader (``v`` and ``f`` statements) and writer."""

import re

import numpy as np

from ...errors import ScanError
from ..atomic import atomic_write
from ._common import (finish, first_columns, line_number, mesh_arrays, parse_rows, read_bytes,
                      triangulate_polygons)

_VERTEX = re.compile(rb"^[ \t]*v[ \t]+([^\n]*)", re.M)
_FACE = re.compile(rb"^[ \t]*f[ \t]+([^\n]*)", re.M)
_VERTEX_START = re.compile(rb"^[ \t]*v[ \t]", re.M)
_FACE_START = re.compile(rb"^[ \t]*f[ \t]", re.M)
_SLASH_TAIL = re.compile(rb"/[^ \t\n]*")  # "/t/n" after a vertex index
_TRAILING_COMMENT = re.compile(rb"#[^\n]*")
_IGNORED = (
    (re.compile(rb"^[ \t]*vn[ \t]", re.M), "vertex normals (vn)"),
    (re.compile(rb"^[ \t]*vt[ \t]", re.M), "texture coordinates (vt)"),
    (re.compile(rb"^[ \t]*[lp][ \t]", re.M), "line and point elements (l, p)"),
)


def _rows(lines, what, source, data, pattern, dtype):
    """Numbers of the statement lines ``lines`` (bytes, statement keyword removed)."""
    if not lines:
        return np.empty(0, dtype=dtype), np.empty(0, dtype=np.int64)
    joined = b"\n".join(lines)
    if b"#" in joined:
        joined = _TRAILING_COMMENT.sub(b"", joined)
    if dtype is np.int64:
        joined = _SLASH_TAIL.sub(b"", joined)
    try:
        return parse_rows(joined, dtype, source, what)
    except ScanError:
        # Name the first bad line (slow, error path only).
        for match in pattern.finditer(data):
            text = _TRAILING_COMMENT.sub(b"", match.group(1))
            if dtype is np.int64:
                text = _SLASH_TAIL.sub(b"", text)
            try:
                [int(t) if dtype is np.int64 else float(t) for t in text.split()]
            except ValueError:
                raise ScanError(source, f"bad OBJ {what} at line {line_number(data, match.start())}: "
                                        f"'{match.group(0).strip()[:60].decode('utf-8', 'replace')}'") from None
        raise


def parse_obj(data, source):
    """Read vertices and faces from the bytes of a Wavefront OBJ file.

    ``v x y z [w | r g b]``: the first three numbers are the point. ``f`` corners may be
    ``i``, ``i/t``, ``i//n`` or ``i/t/n``, 1-based or negative (relative to the vertices
    defined so far); polygons are fan-triangulated. Other statements are ignored.

    Returns
    -------
    RawScan
        ``faces`` is None when the file has no ``f`` statement.
    """
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    warnings = []
    values, counts = _rows(_VERTEX.findall(data), "vertex", source, data, _VERTEX, np.float64)
    if len(counts) and counts.min() < 3:
        row = int(np.argmin(counts))
        match = list(_VERTEX.finditer(data))[row]
        raise ScanError(source, f"OBJ vertex at line {line_number(data, match.start())} has "
                                f"{counts[row]} coordinate(s), expected 3")
    points = first_columns(values, counts, 3)
    if len(counts) and counts.max() > 3:
        extra = "weights (w)" if counts.max() == 4 else "colours"
        warnings.append(f"ignored OBJ vertex {extra}")
    for pattern, what in _IGNORED:
        if pattern.search(data):
            warnings.append(f"ignored OBJ {what}")
    faces = None
    face_lines = _FACE.findall(data)
    if face_lines:
        corners, corner_counts = _rows(face_lines, "face", source, data, _FACE, np.int64)
        if (corners < 0).any():
            # Relative indices count back from the vertices defined before that face line.
            vertex_starts = [m.start() for m in _VERTEX_START.finditer(data)]
            face_starts = [m.start() for m in _FACE_START.finditer(data)]
            defined = np.searchsorted(vertex_starts, face_starts)
            defined = np.repeat(defined, corner_counts)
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
