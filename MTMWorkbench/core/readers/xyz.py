"""Point-list reader (``.xyz``, ``.asc``, ``.txt``): one point per line, x y z first."""

import re

import numpy as np

from ...errors import ScanError
from ._common import finish, first_columns, float_token, has_hash_nonfinite, normalise_nonfinite, parse_rows, read_bytes

_COMMENT = re.compile(rb"(?:#|//)[^\n]*")
_SEPARATORS = bytes.maketrans(b",;", b"  ")


def _is_numeric_line(line):
    try:
        [float_token(token) for token in line.split()]
    except ValueError:
        return False
    return True


def parse_xyz(data, source):
    """Read points from the bytes of a text point list.

    Values may be separated by blanks, commas or semicolons; lines may have more than
    three columns (only x y z are read). Blank lines, ``#`` and ``//`` comments and one
    non-numeric header line (before the first point) are skipped. NaN and infinite
    values in any common spelling (``nan``, ``inf``, ``1.#QNAN``, ``-1.#IND``, ...) are
    read, and their points dropped with a warning.

    Returns
    -------
    RawScan
        ``faces`` is None.
    """
    warnings = []
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if b"#" in data or b"//" in data:
        if has_hash_nonfinite(data):  # 1.#QNAN, -1.#IND: numbers, not comments
            data = normalise_nonfinite(data, microsoft_only=True)
        data = _COMMENT.sub(b"", data)  # keeps the newlines, so line numbers stay right
    data = data.translate(_SEPARATORS)
    start = 0
    while True:  # the first non-blank line
        end = data.find(b"\n", start)
        end = len(data) if end < 0 else end
        if data[start:end].strip() or end == len(data):
            break
        start = end + 1
    first_line = data[start:end]
    if not first_line.strip():
        raise ScanError(source, "no points (only blank or comment lines)")
    header_line = None
    if not _is_numeric_line(first_line):
        header_line = data.count(b"\n", 0, start) + 1
        shown = first_line.strip()[:60].decode("utf-8", "replace")
        warnings.append(f"skipped header line {header_line} '{shown}'")
        data = data[:start] + data[end:]
    try:
        values, counts = parse_rows(data, np.float64, source, "point list")
    except ScanError:
        for number, line in enumerate(data.split(b"\n"), start=1):
            if number != header_line and not _is_numeric_line(line):
                raise ScanError(source, f"line {number} is not a list of numbers: "
                                        f"'{line.strip()[:60].decode('utf-8', 'replace')}'") from None
        raise
    used = counts > 0
    short = np.flatnonzero(used & (counts < 3))
    if len(short):
        raise ScanError(source, f"line {short[0] + 1} has {counts[short[0]]} value(s), expected at least 3 (x y z)")
    counts = counts[used]
    if len(counts) and counts.max() > 3:
        warnings.append(f"ignored columns after x y z (up to {counts.max() - 3} per line)")
    return finish(first_columns(values, counts, 3), None, source, "xyz", warnings)


def read_xyz(path):
    """Read a text point list. See `parse_xyz`."""
    return parse_xyz(read_bytes(path), str(path))
