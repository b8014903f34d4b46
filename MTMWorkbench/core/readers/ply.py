"""PLY reader (ascii, binary little- and big-endian) and binary PLY writer."""

import re
import struct

import numpy as np

from ...errors import ScanError
from ..atomic import atomic_write
from ._common import finish, float_token, mesh_arrays, read_bytes, triangulate_polygons

_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}
_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
_END_HEADER = re.compile(rb"^end_header[ \t]*(\r\n|\n|\r|$)", re.M)
_FACE_LISTS = ("vertex_indices", "vertex_index")


class _Property:
    """A PLY property: scalar (``count_type`` None) or list."""

    __slots__ = ("name", "type", "count_type")

    def __init__(self, name, value_type, count_type=None):
        self.name, self.type, self.count_type = name, value_type, count_type


class _Element:
    __slots__ = ("name", "count", "properties")

    def __init__(self, name, count):
        self.name, self.count, self.properties = name, count, []


def _parse_header(data, source):
    """Return (format, elements, body offset)."""
    if not re.match(rb"ply[ \t]*(\r\n|\n|\r)", data):
        raise ScanError(source, "not a PLY file (it must start with a 'ply' line)")
    end = _END_HEADER.search(data)
    if end is None:
        raise ScanError(source, "truncated PLY: no 'end_header' line")
    header = data[:end.start()].decode("latin-1")  # keywords are ASCII; comments may not be
    fmt = None
    elements = []
    for number, line in enumerate(header.replace("\r\n", "\n").replace("\r", "\n").split("\n")[1:], start=2):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue

        def bad(problem=None):
            return ScanError(source, f"bad PLY header line {number} '{line.strip()[:60]}'"
                                     + (f": {problem}" if problem else ""))

        if words[0] == "format":
            if len(words) != 3 or words[1] not in _FORMATS:
                raise bad("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'")
            fmt = words[1]
        elif words[0] == "element":
            if len(words) != 3 or not re.fullmatch("[0-9]+", words[2]):
                raise bad("expected 'element <name> <count>'")
            elements.append(_Element(words[1], int(words[2])))
        elif words[0] == "property":
            if not elements:
                raise bad("property before any element")
            if len(words) == 3 and words[1] in _TYPES:
                elements[-1].properties.append(_Property(words[2], _TYPES[words[1]]))
            elif len(words) == 5 and words[1] == "list" and words[2] in _TYPES and words[3] in _TYPES:
                if _TYPES[words[2]][0] == "f":
                    raise bad("list counts must have an integer type")
                elements[-1].properties.append(_Property(words[4], _TYPES[words[3]], _TYPES[words[2]]))
            else:
                raise bad("unknown property type")
        else:
            raise bad("unknown keyword")
    if fmt is None:
        raise ScanError(source, "bad PLY header: no 'format' line")
    return fmt, elements, end.end()


def _truncated(source, element, needed, available, unit):
    return ScanError(source, f"truncated PLY: element '{element.name}' needs {needed} {unit}, "
                             f"the file has {available} left")


def _read_binary(data, offset, element, endian, wanted, source):
    """Read one element of a binary PLY.

    Returns
    -------
    columns : dict name -> ndarray (count,)   (scalar properties in ``wanted``)
    lists : dict name -> (items (k,), counts (count,))   (list properties in ``wanted``)
    offset : int
        Where the next element starts.
    """
    n = element.count
    props = element.properties
    available = len(data) - offset
    if not props or n == 0:
        return {}, {}, offset
    if all(p.count_type is None for p in props):
        dtype = np.dtype([(f"p{i}", endian + p.type) for i, p in enumerate(props)])
        if n * dtype.itemsize > available:
            raise _truncated(source, element, n * dtype.itemsize, available, "bytes")
        table = np.frombuffer(data, dtype=dtype, count=n, offset=offset)
        columns = {p.name: table[f"p{i}"] for i, p in enumerate(props) if p.name in wanted}
        return columns, {}, offset + n * dtype.itemsize
    min_row = sum(np.dtype(p.count_type or p.type).itemsize for p in props)
    if n * min_row > available:
        raise _truncated(source, element, f"at least {n * min_row}", available, "bytes")
    fixed = _read_binary_fixed_lists(data, offset, element, endian, wanted)
    if fixed is not None:
        return fixed
    return _read_binary_general(data, offset, element, endian, wanted, source)


def _read_binary_fixed_lists(data, offset, element, endian, wanted):
    """Fast path: every row's lists have the lengths of the first row (e.g. all triangles)."""
    fields, position = [], offset
    for i, p in enumerate(element.properties):
        if p.count_type is None:
            fields.append((f"p{i}", endian + p.type))
            position += np.dtype(p.type).itemsize
            continue
        count_dtype = np.dtype(endian + p.count_type)
        if position + count_dtype.itemsize > len(data):
            return None
        length = int(np.frombuffer(data, count_dtype, 1, position)[0])
        if length < 0 or length * np.dtype(p.type).itemsize > len(data):
            return None
        fields.append((f"n{i}", count_dtype))
        fields.append((f"p{i}", endian + p.type, (length,)))
        position += count_dtype.itemsize + length * np.dtype(p.type).itemsize
    dtype = np.dtype(fields)
    size = element.count * dtype.itemsize
    if size > len(data) - offset:
        return None
    table = np.frombuffer(data, dtype=dtype, count=element.count, offset=offset)
    columns, lists = {}, {}
    for i, p in enumerate(element.properties):
        if p.count_type is None:
            if p.name in wanted:
                columns[p.name] = table[f"p{i}"]
            continue
        counts = table[f"n{i}"]
        length = table.dtype[f"p{i}"].shape[0]
        if (counts != length).any():
            return None
        if p.name in wanted:
            lists[p.name] = (table[f"p{i}"].reshape(-1), np.full(element.count, length, dtype=np.int64))
    return columns, lists, offset + size


def _read_binary_general(data, offset, element, endian, wanted, source):
    """Rows with lists of varying lengths: walk the rows in Python recording where the
    wanted values are, then gather them with numpy."""
    steps = []  # per property: (count struct or None, size of the scalar or count, item size, index)
    for i, p in enumerate(element.properties):
        if p.count_type is None:
            steps.append((None, np.dtype(p.type).itemsize, 0, i))
        else:
            steps.append((_count_struct(endian, p.count_type), np.dtype(p.count_type).itemsize,
                          np.dtype(p.type).itemsize, i))
    wanted_index = {i for i, p in enumerate(element.properties) if p.name in wanted}
    starts = {i: [] for i in wanted_index}
    lengths = {i: [] for i in wanted_index if element.properties[i].count_type is not None}
    position, end = offset, len(data)
    try:
        for _ in range(element.count):
            for count_struct, size, item_size, index in steps:
                if count_struct is None:
                    if index in starts:
                        starts[index].append(position)
                    position += size
                    continue
                length = count_struct.unpack_from(data, position)[0]
                if length < 0:
                    raise ScanError(source, f"bad PLY: negative list length in element '{element.name}'")
                position += size
                if index in starts:
                    starts[index].append(position)
                    lengths[index].append(length)
                position += length * item_size
            if position > end:
                raise struct.error
    except struct.error:
        raise _truncated(source, element, "more", end - offset, "bytes") from None
    codes = np.frombuffer(data, dtype=np.uint8)
    columns, lists = {}, {}
    for i in wanted_index:
        p = element.properties[i]
        item = np.dtype(endian + p.type)
        at = np.asarray(starts[i], dtype=np.int64)
        if p.count_type is None:
            columns[p.name] = _gather(codes, at, item)
            continue
        counts = np.asarray(lengths[i], dtype=np.int64)
        ramp = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        lists[p.name] = (_gather(codes, np.repeat(at, counts) + ramp * item.itemsize, item), counts)
    return columns, lists, position


def _count_struct(endian, count_type):
    return struct.Struct(endian + {"i1": "b", "u1": "B", "i2": "h", "u2": "H", "i4": "i", "u4": "I"}[count_type])


def _gather(codes, offsets, dtype):
    """Values of ``dtype`` stored at arbitrary (unaligned) byte ``offsets`` of ``codes``."""
    picked = codes[offsets[:, None] + np.arange(dtype.itemsize)]
    return np.ascontiguousarray(picked).view(dtype).reshape(-1)


def _read_ascii(tokens, cursor, element, wanted, source):
    """Read one element of an ascii PLY from the list of body tokens; same returns as binary."""
    n = element.count
    props = element.properties
    if not props or n == 0:
        return {}, {}, cursor
    available = len(tokens) - cursor

    def numbers(begin, end):
        try:
            return np.array(tokens[begin:end], dtype=np.float64)
        except ValueError:
            pass
        try:  # NaN or infinity spelt as Python does not read it (1.#QNAN, nan(ind), ...)
            return np.array([float_token(token) for token in tokens[begin:end]], dtype=np.float64)
        except ValueError:
            raise ScanError(source, f"bad PLY: non-numeric value in element '{element.name}'") from None

    if n * len(props) > available:
        raise _truncated(source, element, f"at least {n * len(props)}", available, "values")
    # Fast path: each row as long as the first (all scalars, or equal-length lists).
    row_length = 0
    for p in props:
        if p.count_type is None:
            row_length += 1
        else:
            length = _list_length(tokens, cursor + row_length, element, source)
            row_length += 1 + length
    if n * row_length <= available:
        table = numbers(cursor, cursor + n * row_length).reshape(n, row_length)
        result = _split_ascii_rows(table, props, wanted)
        if result is not None:
            return result[0], result[1], cursor + n * row_length
    # General path: walk the rows.
    starts = {i: [] for i, p in enumerate(props) if p.count_type is not None and p.name in wanted}
    lengths = {i: [] for i in starts}
    scalar_at = {i: [] for i, p in enumerate(props) if p.count_type is None and p.name in wanted}
    position = cursor
    for _ in range(n):
        for i, p in enumerate(props):
            if position >= len(tokens):
                raise _truncated(source, element, "more", available, "values")
            if p.count_type is None:
                if i in scalar_at:
                    scalar_at[i].append(position)
                position += 1
                continue
            length = _list_length(tokens, position, element, source)
            if i in starts:
                starts[i].append(position + 1)
                lengths[i].append(length)
            position += 1 + length
    if position > len(tokens):
        raise _truncated(source, element, position - cursor, available, "values")
    values = numbers(cursor, position)
    columns = {props[i].name: values[np.asarray(at, dtype=np.int64) - cursor] for i, at in scalar_at.items()}
    lists = {}
    for i in starts:
        counts = np.asarray(lengths[i], dtype=np.int64)
        flat = (np.repeat(np.asarray(starts[i], dtype=np.int64) - cursor, counts)
                + np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
        lists[props[i].name] = (values[flat], counts)
    return columns, lists, position


def _list_length(tokens, position, element, source):
    if position >= len(tokens):
        raise ScanError(source, f"truncated PLY: element '{element.name}' ends early")
    try:
        length = int(tokens[position])
    except ValueError:
        raise ScanError(source, f"bad PLY: list length in element '{element.name}' is not an integer") from None
    if length < 0:
        raise ScanError(source, f"bad PLY: negative list length in element '{element.name}'")
    return length


def _split_ascii_rows(table, props, wanted):
    """Columns and lists of an ascii table whose rows all have the first row's layout, or None."""
    columns, lists, column = {}, {}, 0
    for p in props:
        if p.count_type is None:
            if p.name in wanted:
                columns[p.name] = table[:, column]
            column += 1
            continue
        length = int(table[0, column])
        if (table[:, column] != length).any():
            return None
        if p.name in wanted:
            lists[p.name] = (table[:, column + 1:column + 1 + length].reshape(-1),
                             np.full(len(table), length, dtype=np.int64))
        column += 1 + length
    return columns, lists


def parse_ply(data, source):
    """Read points (and triangles) from the bytes of a PLY file.

    The ``vertex`` element's ``x``, ``y``, ``z`` (any numeric type) are the points; the
    ``face`` element's ``vertex_indices`` (or ``vertex_index``) lists are the polygons,
    fan-triangulated. Other properties and elements are skipped, with a warning. In ascii
    files NaN and infinite coordinates in any common spelling (``nan``, ``inf``,
    ``1.#QNAN``, ...) are read, and those vertices dropped with their faces and a warning.

    Returns
    -------
    RawScan
        ``faces`` is None when the file has no face element.
    """
    fmt, elements, offset = _parse_header(data, source)
    warnings = []
    vertex = next((e for e in elements if e.name == "vertex"), None)
    if vertex is None:
        raise ScanError(source, "PLY file has no 'vertex' element")
    names = [p.name for p in vertex.properties if p.count_type is None]
    if not {"x", "y", "z"} <= set(names):
        raise ScanError(source, "PLY 'vertex' element has no x, y, z properties")
    face = next((e for e in elements if e.name == "face"), None)
    face_list = None
    if face is not None:
        face_list = next((p.name for p in face.properties if p.count_type is not None and p.name in _FACE_LISTS),
                         None)
        if face_list is None:
            warnings.append("ignored the PLY 'face' element: it has no vertex_indices list")
    ignored_vertex = [p.name for p in vertex.properties if p.name not in ("x", "y", "z")]
    if ignored_vertex:
        warnings.append(f"ignored PLY vertex properties: {' '.join(ignored_vertex)}")
    if face_list is not None:
        ignored_face = [p.name for p in face.properties if p.name != face_list]
        if ignored_face:
            warnings.append(f"ignored PLY face properties: {' '.join(ignored_face)}")
    ignored = [f"{e.name} ({e.count})" for e in elements if e is not vertex and e is not face]
    if ignored:
        warnings.append(f"ignored PLY element(s): {', '.join(ignored)}")
    wanted = {id(vertex): {"x", "y", "z"}, id(face): {face_list}}
    read = {}
    if fmt == "ascii":
        try:
            tokens = data[offset:].decode("ascii").split()
        except UnicodeDecodeError as error:
            raise ScanError(source, f"undecodable bytes at offset {offset + error.start} in an ascii PLY") from None
        cursor = 0
        for element in elements:
            columns, lists, cursor = _read_ascii(tokens, cursor, element, wanted.get(id(element), ()), source)
            read[id(element)] = columns, lists
        if cursor < len(tokens):
            warnings.append(f"ignored {len(tokens) - cursor} value(s) after the last PLY element")
    else:
        endian = _FORMATS[fmt]
        for element in elements:
            columns, lists, offset = _read_binary(data, offset, element, endian, wanted.get(id(element), ()), source)
            read[id(element)] = columns, lists
        if offset < len(data):
            warnings.append(f"ignored {len(data) - offset} byte(s) after the last PLY element")
    columns = read[id(vertex)][0]
    if vertex.count:
        points = np.column_stack([columns["x"], columns["y"], columns["z"]]).astype(np.float64)
    else:
        points = np.empty((0, 3))
    faces = None
    if face_list is not None:
        if face.count:
            items, counts = read[id(face)][1][face_list]
            corners = _as_indices(items)
            faces = triangulate_polygons(corners, counts, len(points), warnings)
        else:
            faces = np.empty((0, 3), dtype=np.int64)
    return finish(points, faces, source, "ply", warnings)


def _as_indices(items):
    """Vertex indices as int64; non-integral (ascii) or float-typed values become invalid (-1)."""
    if np.issubdtype(items.dtype, np.integer):
        return items.astype(np.int64)
    integral = np.isfinite(items) & (items == np.round(items)) & (np.abs(items) < 2.0**62)
    return np.where(integral, items, -1).astype(np.int64)


def read_ply(path):
    """Read a PLY scan or mesh file. See `parse_ply`."""
    return parse_ply(read_bytes(path), str(path))


def write_ply(path, vertices, faces=None, comment=None):
    """Write points (and triangles) as a binary little-endian PLY, atomically.

    Parameters
    ----------
    path : str or path-like
    vertices : array_like, shape (n, 3)
        Coordinates (mm), written as doubles (exact round trip).
    faces : array_like, shape (m, 3), int, optional
        Triangles indexing ``vertices``; written as ``list uchar int vertex_indices``.
    comment : str, optional
        Written as header ``comment`` lines.
    """
    vertices, faces = mesh_arrays(vertices, faces)
    lines = ["ply", "format binary_little_endian 1.0"]
    lines += [f"comment {line}" for line in (comment or "").splitlines()]
    lines += [f"element vertex {len(vertices)}", "property double x", "property double y", "property double z"]
    face_table = None
    if faces is not None:
        face_table = np.empty(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
        face_table["n"] = 3
        face_table["v"] = faces
        lines += [f"element face {len(faces)}", "property list uchar int vertex_indices"]
    lines.append("end_header")
    with atomic_write(path, "wb") as handle:
        handle.write(("\n".join(lines) + "\n").encode("ascii"))
        handle.write(vertices.astype("<f8").tobytes())
        if face_table is not None:
            handle.write(face_table.tobytes())
