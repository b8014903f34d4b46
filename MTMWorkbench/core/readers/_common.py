"""Helpers shared by the scan readers: file bytes, fast number parsing, polygon clean-up."""

import gzip
import os
import re
import warnings as _warnings
import zlib

import numpy as np

from ...errors import ScanError
from ..scan import NoFinitePointsError, RawScan, drop_nonfinite

GZIP_MAGIC = b"\x1f\x8b"
_COUNTED = re.compile(r"skipped (\d+) (.*)$")

# Bytes that separate numbers in every text format we read (after commas are blanked).
_BLANKS = np.zeros(256, dtype=bool)
_BLANKS[[9, 10, 11, 12, 13, 32]] = True
_DIGITS = np.zeros(256, dtype=bool)
_DIGITS[ord("0"):ord("9") + 1] = True
_INTEGER_BYTES = _BLANKS | _DIGITS
_INTEGER_BYTES[[ord("+"), ord("-")]] = True

# Spellings of NaN and infinity that C's strtod (behind np.fromstring) or Python's float()
# do not all read: Microsoft's "1.#QNAN", "-1.#IND", "1.#INF" (with trailing digits or an
# exponent, or rounded by a short precision to "1.#R", "-1.#J"), "nan(ind)", "nanq",
# "qnan"; "nan", "inf" and "Infinity" (any case, signed) too, so that every reader agrees.
# Only whole tokens count (between blanks, commas, semicolons and list brackets). The
# patterns start where a literal or a few letters can be searched for at C speed; the
# token's start (a sign, the digit and dot of "1.#") is checked by hand.
_MSVC_TAIL = rb"#(?:QNAN|SNAN|IND|INF|[A-Z])[0-9]*(?:[eE][+-]?[0-9]+)?"
_C_WORD = rb"(?i:[qs]?nan[qs]?(?:\([0-9a-z_]*\))?|inf(?:inity)?)"
_TOKEN_END = rb"(?![^\s,;\]])"
_MSVC_AT = re.compile(_MSVC_TAIL + _TOKEN_END)
_C_AT = re.compile(_C_WORD + _TOKEN_END)
_NONFINITE_TOKEN = re.compile(rb"[+-]?(?:[0-9]\." + _MSVC_TAIL + rb"|" + _C_WORD + rb")")
_TOKEN_BOUNDARY = frozenset(b" \t\n\r\x0b\x0c,;[")
_INFINITE_WORD = re.compile(rb"(?i)inf")
_NAN_WORD = re.compile(rb"(?i)nan|ind")


def read_bytes(path):
    """Return the whole content of ``path``, turning OS failures into ScanError."""
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except FileNotFoundError:
        raise ScanError(path, "file not found") from None
    except IsADirectoryError:
        raise ScanError(path, "is a directory, not a scan file") from None
    except PermissionError:
        raise ScanError(path, "permission denied") from None
    except OSError as error:
        raise ScanError(path, f"cannot read the file ({error.strerror or error})") from None
    if not data:
        raise ScanError(path, "empty file")
    return data


def gunzip_if_needed(data, source):
    """Decompress ``data`` if it starts with the gzip magic bytes, else return it unchanged."""
    if not data.startswith(GZIP_MAGIC):
        return data
    try:
        data = gzip.decompress(data)
    except EOFError:
        raise ScanError(source, "truncated gzip data") from None
    except (OSError, zlib.error) as error:
        raise ScanError(source, f"corrupt gzip data ({error})") from None
    if not data:
        raise ScanError(source, "empty file (after gzip decompression)")
    return data


def line_number(data, offset):
    """1-based line of byte ``offset`` in ``data`` (for error messages only)."""
    return data.count(b"\n", 0, offset) + 1


def _nonfinite_value(token):
    """``nan``, ``-nan``, ``inf`` or ``-inf`` for a non-finite token (bytes)."""
    sign = b"-" if token[:1] == b"-" else b""
    infinite = _INFINITE_WORD.search(token) is not None and _NAN_WORD.search(token) is None
    return sign + (b"inf" if infinite else b"nan")


def _token_start(buf, at, microsoft):
    """Where the token holding the non-finite word found at ``at`` starts, or -1 when the
    word is only part of a token. ``microsoft``: the word is the ``#...`` of ``1.#QNAN``."""
    start = at
    if microsoft:
        start = at - 2
        if start < 0 or buf[at - 1] != 0x2E or not 0x30 <= buf[start] <= 0x39:
            return -1
    if start > 0 and buf[start - 1] in b"+-":
        start -= 1
    if start > 0 and buf[start - 1] not in _TOKEN_BOUNDARY:
        return -1
    return start


def _replace_nonfinite(buf, pattern, microsoft):
    pieces, done = [], 0
    for match in pattern.finditer(buf):
        start = _token_start(buf, match.start(), microsoft)
        if start >= 0:
            pieces += [buf[done:start], _nonfinite_value(buf[start:match.end()])]
            done = match.end()
    if not pieces:
        return buf
    pieces.append(buf[done:])
    return b"".join(pieces)


def normalise_nonfinite(buf, microsoft_only=False):
    """``buf`` with every spelling of NaN and infinity written ``nan``, ``-nan``, ``inf``
    or ``-inf``, which C's strtod reads everywhere.

    Used where the fast parse fails and, before comments are stripped, in formats whose
    comments start with ``#`` (Microsoft's ``1.#QNAN`` would otherwise lose its tail).

    Parameters
    ----------
    buf : bytes
    microsoft_only : bool
        Only the ``1.#QNAN`` family (fast: it is searched for by its ``#``).

    Returns
    -------
    bytes
    """
    buf = _replace_nonfinite(buf, _MSVC_AT, True)
    return buf if microsoft_only else _replace_nonfinite(buf, _C_AT, False)


def has_hash_nonfinite(buf):
    """True when ``buf`` may hold a Microsoft ``1.#QNAN``-style token (a cheap test)."""
    return b".#" in buf


def hash_is_in_nonfinite(buf, at):
    """True when the ``#`` at byte ``at`` of ``buf`` is inside a token like ``1.#QNAN``
    (not a comment)."""
    return _token_start(buf, at, True) >= 0 and _MSVC_AT.match(buf, at) is not None


def float_token(token):
    """One number token (bytes or str) as a float; every NaN / infinity spelling of
    `normalise_nonfinite` is accepted. Raises ValueError for anything else."""
    try:
        return float(token)
    except ValueError:
        raw = token.encode("ascii", "replace") if isinstance(token, str) else bytes(token)
        if _NONFINITE_TOKEN.fullmatch(raw) is None:
            raise
        return float(_nonfinite_value(raw))


def _first_bad_token(buf, integer):
    """The first whitespace-separated token of ``buf`` that is not a number (error path)."""
    convert = int if integer else float_token
    for token in buf.split():
        try:
            convert(token)
        except ValueError:
            return token.decode("ascii", "replace")
    return None


def token_starts(buf):
    """Byte offsets where whitespace-separated tokens of ``buf`` start, shape (k,) int64."""
    blank = np.frombuffer(buf, dtype=np.uint8) <= 32  # other control bytes fail in parse_numbers
    start = ~blank
    start[1:] &= blank[:-1]
    return np.flatnonzero(start)


def count_tokens(buf):
    """Number of whitespace-separated tokens in ``buf`` (bytes)."""
    blank = np.frombuffer(buf, dtype=np.uint8) <= 32
    if not len(blank):
        return 0
    return int(np.count_nonzero(blank[:-1] > blank[1:])) + int(not blank[0])


def parse_numbers(buf, dtype, source, what, n_tokens=None):
    """Parse whitespace-separated numbers at C speed, strictly.

    ``np.fromstring`` is fast but lenient (it stops silently at bad data, reads
    ``"1-2"`` as two numbers, a lone ``"-"`` as 0 in integer mode and blank input as -1),
    so the token count is checked independently and integer text is restricted to
    digits and signs followed by a digit. Floats may be NaN or infinite in any common
    spelling (``nan``, ``-nan``, ``inf``, ``Infinity``, ``1.#QNAN``, ``-1.#IND``,
    ``1.#INF``, ``nan(ind)``): when the fast parse stops short, the text is re-parsed once
    with those tokens normalised (`normalise_nonfinite`), still at C speed.

    Parameters
    ----------
    buf : bytes
        ASCII numbers separated by blanks (space, tab, CR, LF, VT, FF).
    dtype : numpy dtype
        ``np.float64`` or ``np.int64``.
    source : str
        File named in errors.
    what : str
        What the numbers are, for errors (e.g. ``"Coordinate point list"``).
    n_tokens : int, optional
        Number of tokens in ``buf`` if already known.

    Returns
    -------
    ndarray, shape (n_tokens,)
    """
    integer = np.issubdtype(dtype, np.integer)
    if n_tokens is None:
        n_tokens = count_tokens(buf)
    if n_tokens == 0:
        return np.empty(0, dtype=dtype)
    values = None
    if integer:
        codes = np.frombuffer(buf, dtype=np.uint8)
        after_sign = np.flatnonzero((codes == ord("-")) | (codes == ord("+"))) + 1
        lone_sign = len(after_sign) and (
            after_sign[-1] == len(codes) or not _DIGITS[codes[after_sign]].all())
        if lone_sign or not _INTEGER_BYTES[codes].all():
            values = ()
    if values is None:
        values = _fromstring(buf, dtype)
        if len(values) != n_tokens and not integer:
            values = _fromstring(normalise_nonfinite(buf), dtype)
    if len(values) != n_tokens:
        bad = _first_bad_token(buf, integer)
        kind = "an integer" if integer else "a number"
        detail = (f"'{bad[:40]}' is not {kind}" if bad is not None
                  else f"malformed {'integers' if integer else 'numbers'}")
        raise ScanError(source, f"{what}: {detail}")
    return values


def _fromstring(buf, dtype):
    """``np.fromstring`` of blank-separated text; ``()`` when it cannot read to the end."""
    with _warnings.catch_warnings():
        # numpy < 2 warns (later: raises) when the text cannot be read to its end
        _warnings.simplefilter("error", DeprecationWarning)
        try:
            return np.fromstring(buf, dtype=dtype, sep=" ")
        except (DeprecationWarning, ValueError):
            return ()


def parse_rows(buf, dtype, source, what):
    """Parse lines of numbers, returning all values and the count on each line.

    Parameters
    ----------
    buf : bytes
        Lines separated by ``b"\\n"``; numbers separated by blanks.

    Returns
    -------
    values : ndarray, shape (k,)
    counts : ndarray, shape (n_lines,), int64
        Numbers on each line (0 for blank lines); ``counts.sum() == k``.
    """
    starts = token_starts(buf)
    values = parse_numbers(buf, dtype, source, what, n_tokens=len(starts))
    return values, row_counts(buf, starts)


def row_counts(buf, starts):
    """Tokens on each ``b"\\n"``-separated line of ``buf``, given the token ``starts``.

    Returns
    -------
    ndarray, shape (number of newlines + 1,), int64
    """
    newlines = np.flatnonzero(np.frombuffer(buf, dtype=np.uint8) == 10)
    tokens_before = np.searchsorted(starts, newlines)  # fewer newlines than tokens: search those
    return np.diff(np.concatenate([[0], tokens_before, [len(starts)]])).astype(np.int64)


def first_columns(values, counts, n_columns):
    """The first ``n_columns`` values of every row of a ragged table.

    Parameters
    ----------
    values : ndarray, shape (k,)
    counts : ndarray, shape (n,), every entry >= n_columns

    Returns
    -------
    ndarray, shape (n, n_columns)
    """
    if len(counts) and (counts == n_columns).all():
        return values.reshape(-1, n_columns)
    row_starts = np.cumsum(counts) - counts
    return values[row_starts[:, None] + np.arange(n_columns)]


def triangulate_polygons(corners, counts, n_points, warnings):
    """Fan-triangulate polygons, skipping broken ones with a warning.

    Parameters
    ----------
    corners : ndarray, shape (k,), int
        Vertex indices of all polygons, one polygon after the other.
    counts : ndarray, shape (m,), int
        Corners of each polygon (``counts.sum() == k``).
    n_points : int
        Valid indices are ``0 .. n_points - 1``.
    warnings : list of str
        Appended to: polygons with fewer than 3 corners, with indices out of range,
        and degenerate triangles (a repeated vertex), each counted on one line.

    Returns
    -------
    ndarray, shape (t, 3), int64
        Triangles ``(c0, ci, ci+1)`` of each kept polygon, in file order.
    """
    corners = np.asarray(corners, dtype=np.int64).ravel()
    counts = np.asarray(counts, dtype=np.int64).ravel()
    n_polygons = len(counts)
    starts = np.cumsum(counts) - counts
    too_small = counts < 3
    bad_corner = (corners < 0) | (corners >= n_points)
    out_of_range = np.zeros(n_polygons, dtype=bool)
    if bad_corner.any():
        polygon_of_corner = np.repeat(np.arange(n_polygons), counts)
        out_of_range[polygon_of_corner[bad_corner]] = True
        out_of_range &= ~too_small
    if too_small.any():
        warnings.append(f"skipped {int(too_small.sum())} face(s) with fewer than 3 vertices")
    if out_of_range.any():
        warnings.append(
            f"skipped {int(out_of_range.sum())} face(s) with vertex indices out of range "
            f"(valid: 0..{n_points - 1})")
    keep = ~(too_small | out_of_range)
    if keep.all() and (counts == 3).all():
        triangles = corners.reshape(-1, 3)
    else:
        kept_starts = starts[keep]
        n_triangles = counts[keep] - 2
        first = np.repeat(kept_starts, n_triangles)
        step = np.arange(int(n_triangles.sum())) - np.repeat(np.cumsum(n_triangles) - n_triangles, n_triangles)
        triangles = np.stack([corners[first], corners[first + 1 + step], corners[first + 2 + step]], axis=1)
    degenerate = ((triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2])
                  | (triangles[:, 0] == triangles[:, 2]))
    if degenerate.any():
        warnings.append(f"skipped {int(degenerate.sum())} degenerate triangle(s) (repeated vertex)")
        triangles = triangles[~degenerate]
    return np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1, 3)


def merge_counted(warnings):
    """Merge warnings ``"skipped <n> <what>"`` that differ only in n (one line per kind)."""
    merged, totals = [], {}
    for line in warnings:
        match = _COUNTED.match(line)
        if match is None:
            merged.append(line)
            continue
        what = match.group(2)
        if what not in totals:
            merged.append((what,))  # placeholder, filled with the total below
        totals[what] = totals.get(what, 0) + int(match.group(1))
    return [f"skipped {totals[item[0]]} {item[0]}" if isinstance(item, tuple) else item for item in merged]


def mesh_arrays(vertices, faces):
    """Validate writer input: vertices (n, 3) float64 and faces (m, 3) int64 (or None).

    Raises ValueError (a programming error, not a user's) for wrong shapes or indices.
    """
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3), not {vertices.shape}")
    if faces is None:
        return vertices, None
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
        raise ValueError(f"faces must be integers of shape (m, 3), not {faces.dtype} {faces.shape}")
    if len(faces) and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise ValueError("faces index vertices out of range")
    return vertices, faces.astype(np.int64)


def finish(points, faces, source, fmt, warnings):
    """Drop non-finite points (and their faces) and build the RawScan.

    Raises ScanError when there is no point, NoFinitePointsError (a ScanError holding
    the empty RawScan) when no point is finite.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        raise ScanError(source, "no points")
    warnings[:] = merge_counted(warnings)
    n_read = len(points)
    points, faces = drop_nonfinite(points, faces, warnings)
    if faces is not None:
        faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    scan = RawScan(points=np.ascontiguousarray(points), faces=faces, source=os.fspath(source),
                   format=fmt, warnings=warnings)
    if len(points) == 0:
        raise NoFinitePointsError(scan, f"no points with finite coordinates (all {n_read} are NaN or infinite)")
    return scan
