"""Scan file readers: VRML97, PLY, OBJ, STL and text point lists, as `RawScan`.

`read_scan` picks the reader from the file name (or an explicit ``format``) and trusts
the content over a misleading extension: gzip, ``#VRML``, ``ply`` and binary-STL
signatures are recognised whatever the file is called.
"""

import os

from ...errors import ScanError
from ._common import GZIP_MAGIC, gunzip_if_needed, read_bytes
from .obj import parse_obj, read_obj, write_obj
from .ply import parse_ply, read_ply, write_ply
from .stl import looks_binary, parse_stl, read_stl
from .vrml import parse_vrml, read_vrml
from .xyz import parse_xyz, read_xyz

__all__ = ["read_scan", "sniff_format", "scan_stem", "FORMATS", "EXTENSIONS",
           "read_vrml", "read_ply", "read_obj", "read_stl", "read_xyz", "write_obj", "write_ply"]

PARSERS = {"vrml": parse_vrml, "ply": parse_ply, "obj": parse_obj, "stl": parse_stl, "xyz": parse_xyz}
FORMATS = tuple(PARSERS)
EXTENSIONS = {
    ".wrl": "vrml", ".wrl.gz": "vrml", ".wrz": "vrml", ".vrml": "vrml", ".vrml.gz": "vrml",
    ".ply": "ply", ".obj": "obj", ".stl": "stl", ".xyz": "xyz", ".asc": "xyz", ".txt": "xyz",
}
_NAMES = {"vrml": "VRML", "ply": "PLY", "obj": "OBJ", "stl": "STL", "xyz": "a point list"}


def scan_stem(path):
    """A scan file's name without its scan extension (``f01_scan_points`` of
    ``f01_scan_points.wrl.gz``): the body's name in the run's files and a batch's folders."""
    name = os.path.basename(os.fspath(path))
    for suffix in (".gz", ".wrl", ".wrz", ".vrml", ".ply", ".obj", ".stl", ".xyz", ".asc", ".txt"):
        if name.lower().endswith(suffix):
            name = name[: -len(suffix)]
    return name


def format_from_name(path):
    """Format implied by the file name, or None. ``name.ext.gz`` counts as ``.ext``."""
    name = os.path.basename(os.fspath(path)).lower()
    for extension in sorted(EXTENSIONS, key=len, reverse=True):
        if name.endswith(extension):
            return EXTENSIONS[extension]
    if name.endswith(".gz"):
        return format_from_name(name[:-3])
    return None


def _extension(path):
    name = os.path.basename(os.fspath(path)).lower()
    stem, extension = os.path.splitext(name)
    if extension == ".gz":
        extension = os.path.splitext(stem)[1] + extension
    return extension


def sniff_format(data):
    """Format recognisable from the (decompressed) content alone, or None.

    Only unambiguous signatures count: the VRML header, the PLY magic line, and a
    binary STL whose size matches its triangle count (OBJ, ascii STL and point lists
    are told apart by the name).
    """
    head = data[:64].lstrip(b"\xef\xbb\xbf")
    if head.startswith(b"#VRML"):
        return "vrml"
    if head[:4] in (b"ply\n", b"ply\r") or head.startswith(b"ply \n"):
        return "ply"
    if looks_binary(data):
        return "stl"
    return None


def read_scan(path, format=None):
    """Read a scan file of any supported format.

    Parameters
    ----------
    path : str or path-like
        ``.wrl``, ``.wrl.gz``, ``.vrml``, ``.ply``, ``.obj``, ``.stl``, ``.xyz``,
        ``.asc`` or ``.txt``.
    format : str, optional
        One of ``"vrml"``, ``"ply"``, ``"obj"``, ``"stl"``, ``"xyz"``: read the file as
        that format whatever its name (no sniffing).

    Returns
    -------
    RawScan

    Raises
    ------
    ScanError
        For every problem with the file, as ``"<path>: <problem>"``.
    """
    source = os.fspath(path)
    if format is not None:
        if format not in PARSERS:
            raise ScanError(source, f"unknown scan format '{format}' (expected {', '.join(FORMATS)})")
        chosen = format
    else:
        chosen = format_from_name(source)
        if chosen is None:
            extension = _extension(source)
            expected = ", ".join(EXTENSIONS)
            shown = f"'{extension}'" if extension else "(no file extension)"
            raise ScanError(source, f"unknown scan format {shown} (expected {expected})")
    data = read_bytes(source)
    warnings = []
    if data.startswith(GZIP_MAGIC):
        data = gunzip_if_needed(data, source)
    if format is None:
        sniffed = sniff_format(data)
        if sniffed is not None and sniffed != chosen:
            warnings.append(f"read as {_NAMES[sniffed]}: the content is {_NAMES[sniffed]}, "
                            f"not what the name '{_extension(source)}' suggests")
            chosen = sniffed
    try:
        scan = PARSERS[chosen](data, source)
    except MemoryError:
        raise ScanError(source, "not enough memory to read the file") from None
    scan.warnings[:0] = warnings
    return scan
