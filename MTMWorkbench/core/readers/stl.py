"""STL reader (ascii and binary); duplicate corners are merged into shared vertices."""

import re

import numpy as np

from ...errors import ScanError
from ._common import finish, first_columns, parse_rows, read_bytes, triangulate_polygons

_BINARY_TRIANGLE = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
_HEADER_SIZE = 84
_VERTEX = re.compile(rb"^[ \t]*vertex[ \t]+([^\n]*)", re.M)
_SOLID = re.compile(rb"[ \t\r\n]*solid\b")


def binary_triangle_count(data):
    """Triangle count of a binary STL header, or None if ``data`` is too short."""
    if len(data) < _HEADER_SIZE:
        return None
    return int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])


def looks_binary(data):
    """True when the size is exactly what the binary header promises (84 + 50 n bytes)."""
    count = binary_triangle_count(data)
    return count is not None and len(data) == _HEADER_SIZE + _BINARY_TRIANGLE.itemsize * count


def merge_corners(corners):
    """Merge bit-identical corners into shared vertices, in order of first appearance.

    Parameters
    ----------
    corners : ndarray, shape (3 m, 3)
        The corners of m triangles, triangle after triangle.

    Returns
    -------
    points : ndarray, shape (n, 3), float64
    faces : ndarray, shape (m, 3), int64
    """
    corners = np.ascontiguousarray(corners, dtype=np.float64) + 0.0  # -0.0 -> 0.0
    keys = corners.view(np.dtype((np.void, 24))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    return corners[first[order]], rank[inverse.ravel()].reshape(-1, 3)


def _ascii_corners(data, source):
    lines = _VERTEX.findall(data.replace(b"\r", b"\n"))
    if not lines:
        raise ScanError(source, "ASCII STL without any 'vertex' line")
    values, counts = parse_rows(b"\n".join(lines), np.float64, source, "ASCII STL vertex")
    if counts.min() < 3:
        raise ScanError(source, "ASCII STL 'vertex' line with fewer than 3 coordinates")
    if len(counts) % 3:
        raise ScanError(source, f"ASCII STL has {len(counts)} vertex lines, not 3 per facet "
                                "(truncated or not made of triangles)")
    return first_columns(values, counts, 3)


def parse_stl(data, source):
    """Read triangles from the bytes of an ascii or binary STL file.

    Binary is recognised by its size (84 + 50 n bytes), not by the word "solid", which
    many binary writers put in their header.

    Returns
    -------
    RawScan
        Points are the distinct corners; faces index them.
    """
    warnings = []
    count = binary_triangle_count(data)
    if looks_binary(data):
        binary = True
    elif _SOLID.match(data) and re.search(rb"\bfacet\b", data[:4096]):
        binary = False
    elif count is None:
        raise ScanError(source, "not an STL file (too short for binary, no 'solid ... facet' text)")
    elif _HEADER_SIZE + _BINARY_TRIANGLE.itemsize * count > len(data):
        raise ScanError(source, f"truncated binary STL: the header promises {count} triangles "
                                f"({_HEADER_SIZE + 50 * count} bytes), the file has {len(data)} bytes")
    else:
        binary = True
        extra = len(data) - _HEADER_SIZE - _BINARY_TRIANGLE.itemsize * count
        warnings.append(f"ignored {extra} byte(s) after the last binary STL triangle")
    if binary:
        if count == 0:
            raise ScanError(source, "binary STL with no triangles")
        table = np.frombuffer(data, dtype=_BINARY_TRIANGLE, count=count, offset=_HEADER_SIZE)
        corners = table["corners"].reshape(-1, 3)
    else:
        corners = _ascii_corners(data, source)
        if not re.search(rb"\bendsolid\b", data[-4096:]):
            warnings.append("ASCII STL has no 'endsolid' line (the file may be truncated)")
    points, faces = merge_corners(corners)
    faces = triangulate_polygons(faces.ravel(), np.full(len(faces), 3), len(points), warnings)
    return finish(points, faces, source, "stl", warnings)


def read_stl(path):
    """Read an STL file. See `parse_stl`."""
    return parse_stl(read_bytes(path), str(path))
