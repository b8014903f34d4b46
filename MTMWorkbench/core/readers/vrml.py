"""VRML97 (``.wrl``, ``.wrl.gz``) reader: PointSet and IndexedFaceSet geometry.

Only the scene structure (nodes, braces, short fields) is tokenised in Python; the big
``[ ... ]`` number lists (points, indices, and the normals or colours we ignore) are
found with ``bytes.find`` and converted by numpy in one call, so a 1,000,000-point file
parses in well under a second.
"""

import math
import re

import numpy as np

from ...errors import ScanError
from ._common import (finish, gunzip_if_needed, hash_is_in_nonfinite, line_number, normalise_nonfinite, parse_numbers,
                      read_bytes, triangulate_polygons)

HEADER = b"#VRML V2.0 utf8"
_UTF8_BOM = b"\xef\xbb\xbf"

# Geometry reached through USE instancing is expanded; these bound a hostile file.
MAX_POINTS = 100_000_000
MAX_NODE_VISITS = 200_000

_SKIP = re.compile(rb"(?:[\s,]|#[^\n\r]*)*")
_WORD = re.compile(rb'[^\x00-\x20\x7f,\[\]{}"#]+')
_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.S)
_END_OF_LINE = re.compile(rb"[\n\r]")
_COMMENT = re.compile(rb"#[^\n\r]*")
_VALUE_START = frozenset(b"+-.0123456789")
_BOOLEANS = (b"TRUE", b"FALSE")

# Field kinds: "nodes" (MFNode), "node" (SFNode), "vec3" / "indices" (number lists),
# an int k (k floats). Fields not listed are skipped; nodes not listed are skipped whole.
_GROUP_FIELDS = {"children": "nodes"}
_NODE_FIELDS = {
    "Transform": {"children": "nodes", "translation": 3, "rotation": 4, "scale": 3,
                  "scaleOrientation": 4, "center": 3},
    "Group": _GROUP_FIELDS,
    "Anchor": _GROUP_FIELDS,
    "Billboard": _GROUP_FIELDS,
    "Collision": _GROUP_FIELDS,
    "Switch": {"choice": "nodes", "whichChoice": 1},
    "LOD": {"level": "nodes"},
    "Shape": {"geometry": "node", "appearance": "node"},
    "PointSet": {"coord": "node", "color": "node"},
    "IndexedFaceSet": {"coord": "node", "coordIndex": "indices", "color": "node",
                       "normal": "node", "texCoord": "node"},
    # Parsed only so that a Coordinate DEF'd inside it can be USE'd elsewhere.
    "IndexedLineSet": {"coord": "node", "color": "node"},
    "Coordinate": {"point": "vec3"},
}
_GROUPING = ("Transform", "Group", "Anchor", "Billboard", "Collision")
_GEOMETRY = ("PointSet", "IndexedFaceSet")


class _Node:
    """A parsed node; ``opaque`` nodes were skipped and only their type is known."""

    __slots__ = ("kind", "fields", "opaque")

    def __init__(self, kind, opaque=False):
        self.kind = kind
        self.fields = {}
        self.opaque = opaque


class _Lexer:
    """Tokens of VRML97 text: (kind, value, offset).

    Kinds: ``"word"``, ``"string"``, ``"{"``, ``"}"``, ``"["``, ``"]"``, ``"eof"`` and
    ``"block"``: a whole ``[ ... ]`` holding no node, brace or string (a number list),
    returned as its raw bytes (comments removed) without tokenising it.
    """

    def __init__(self, text, source):
        self.text = text
        self.source = source
        self.pos = 0
        self.ahead = []

    def peek(self, k=0):
        while len(self.ahead) <= k:
            self.ahead.append(self._scan())
        return self.ahead[k]

    def next(self):
        return self.ahead.pop(0) if self.ahead else self._scan()

    def reopen(self, block):
        """Tokenise the inside of a just-peeked ``block`` token after all (its '[' is read)."""
        self.ahead.clear()
        self.pos = block[2] + 1

    def line(self, offset):
        return line_number(self.text, offset)

    def truncated(self, problem):
        return ScanError(self.source, f"truncated VRML: {problem}")

    def malformed(self, offset, problem):
        return ScanError(self.source, f"malformed VRML at line {self.line(offset)}: {problem}")

    def _scan(self):
        text = self.text
        pos = _SKIP.match(text, self.pos).end()
        if pos >= len(text):
            self.pos = pos
            return ("eof", None, pos)
        char = text[pos]
        if char == 0x5B:  # [
            block = self._flat_block(pos)
            if block is not None:
                return block
            self.pos = pos + 1
            return ("[", None, pos)
        if char in (0x5D, 0x7B, 0x7D):  # ] { }
            self.pos = pos + 1
            return (chr(char), None, pos)
        if char == 0x22:  # "
            match = _STRING.match(text, pos)
            if match is None:
                raise self.truncated(f"string at line {self.line(pos)} is never closed")
            self.pos = match.end()
            return ("string", match.group(), pos)
        match = _WORD.match(text, pos)
        if match is None:
            raise self.malformed(pos, f"unexpected byte 0x{char:02x}")
        self.pos = match.end()
        return ("word", match.group(), pos)

    def _flat_block(self, pos):
        """The ``[ ... ]`` opening at ``pos`` as one token if it is a plain value list."""
        text = self.text
        start = pos + 1
        end = text.find(b"]", start)
        if end < 0:
            raise self.truncated(f"'[' at line {self.line(pos)} is never closed")
        hash_at = text.find(b"#", start, end)
        commented = nonfinite = False
        while hash_at >= 0:  # a ']' inside a comment does not close the list
            if hash_is_in_nonfinite(text, hash_at):  # 1.#QNAN, -1.#IND: a number, not a comment
                nonfinite = True
                hash_at = text.find(b"#", hash_at + 1, end)
                continue
            commented = True
            eol = _END_OF_LINE.search(text, hash_at)
            eol = eol.start() if eol else len(text)
            if eol > end:
                end = text.find(b"]", eol)
                if end < 0:
                    raise self.truncated(f"'[' at line {self.line(pos)} is never closed")
            hash_at = text.find(b"#", eol, end)
        if commented or nonfinite:
            body = text[start:end]
            if nonfinite:
                body = normalise_nonfinite(body, microsoft_only=True)
            if commented:
                body = _COMMENT.sub(b" ", body)
            if any(char in body for char in (b"{", b"}", b"[", b'"')):
                return None
        else:
            if any(text.find(char, start, end) >= 0 for char in (b"{", b"}", b"[", b'"')):
                return None
            body = text[start:end]
        self.pos = end + 1
        return ("block", body, pos)


def _describe(token):
    kind, value, _ = token
    if kind == "eof":
        return "end of file"
    if kind == "block":
        return "'[...]'"
    if kind in ("word", "string"):
        return repr(value[:40].decode("utf-8", "replace"))
    return f"'{kind}'"


class _Parser:
    """Recursive-descent parser building the scene graph of the nodes we care about."""

    def __init__(self, text, source):
        self.lex = _Lexer(text, source)
        self.source = source
        self.defs = {}
        self.undefined = []
        self.protos = []

    # ----------------------------------------------------------------- statements
    def scene(self):
        roots = []
        while self.lex.peek()[0] != "eof":
            node = self.statement()
            if node is not None:
                roots.append(node)
        return roots

    def statement(self):
        """One node statement (``DEF n T {..}``, ``USE n``, ``T {..}``, ``NULL``) or a
        PROTO / EXTERNPROTO / ROUTE (skipped, None)."""
        token = self.lex.next()
        kind, value, pos = token
        if kind == "eof":
            raise self.lex.truncated("end of file where a node was expected")
        if kind != "word":
            raise self.lex.malformed(pos, f"expected a node, found {_describe(token)}")
        if value == b"DEF":
            name = self._word("a name after DEF")[1]
            node_type = self._word(f"a node type after DEF {name.decode('utf-8', 'replace')}")
            node = self._node(node_type[1], node_type[2])
            self.defs[name] = node
            return node
        if value == b"USE":
            name = self._word("a name after USE")[1]
            node = self.defs.get(name)
            if node is None:
                self.undefined.append(name.decode("utf-8", "replace"))
            return node
        if value == b"NULL":
            return None
        if value in (b"PROTO", b"EXTERNPROTO"):
            self._skip_proto(value)
            return None
        if value == b"ROUTE":  # ROUTE a.b TO c.d
            for what in ("a ROUTE source", "TO", "a ROUTE destination"):
                self._word(what)
            return None
        return self._node(value, pos)

    def _word(self, what):
        """The next token, which must be a word."""
        token = self.lex.next()
        if token[0] == "word":
            return token
        if token[0] == "eof":
            raise self.lex.truncated(f"end of file where {what} was expected")
        raise self.lex.malformed(token[2], f"expected {what}, found {_describe(token)}")

    def _node(self, kind_bytes, pos):
        """The body of a node of type ``kind_bytes`` (at ``pos``), from its '{'."""
        kind = kind_bytes.decode("utf-8", "replace")
        token = self.lex.next()
        if token[0] != "{":
            if token[0] == "eof":
                raise self.lex.truncated(f"end of file after node type {kind} (line {self.lex.line(pos)})")
            raise self.lex.malformed(token[2], f"expected '{{' after {kind}, found {_describe(token)}")
        spec = _NODE_FIELDS.get(kind)
        if spec is None:
            self._skip_nested("{", pos, kind)
            return _Node(kind, opaque=True)
        node = _Node(kind)
        while True:
            token = self.lex.next()
            if token[0] == "}":
                return node
            if token[0] == "eof":
                raise self.lex.truncated(f"end of file inside {kind} node opened at line {self.lex.line(pos)}")
            if token[0] != "word":
                raise self.lex.malformed(token[2], f"expected a field of {kind}, found {_describe(token)}")
            name = token[1].decode("utf-8", "replace")
            field_kind = spec.get(name)
            if field_kind is None:
                self._skip_value()
            else:
                node.fields[name] = self._field(field_kind, kind, name)

    # --------------------------------------------------------------------- fields
    def _field(self, field_kind, node_kind, name):
        if field_kind == "node":
            return self.statement()
        if field_kind == "nodes":
            return self._nodes(node_kind, name)
        if isinstance(field_kind, int):
            return self._floats(field_kind, f"{node_kind} {name}")
        what = f"{node_kind} {name}"
        token = self.lex.peek()
        if token[0] == "word":  # a single value may be written without brackets
            if field_kind == "indices":
                return np.array([self._integer(what)], dtype=np.int64)
            return np.array([self._floats(3, what)])
        self.lex.next()
        if token[0] == "block":
            dtype = np.int64 if field_kind == "indices" else np.float64
            try:
                values = parse_numbers(token[1].replace(b",", b" "), dtype, self.source, f"VRML {what}")
            except ScanError as error:
                raise ScanError(self.source, f"{error.problem} (list at line {self.lex.line(token[2])})") from None
            if field_kind == "indices":
                return values
            if len(values) % 3:
                raise ScanError(self.source, f"VRML {what} at line {self.lex.line(token[2])} holds "
                                             f"{len(values)} numbers, not a multiple of 3 (x y z)")
            return values.reshape(-1, 3)
        if token[0] == "eof":
            raise self.lex.truncated(f"end of file in {what}")
        raise self.lex.malformed(token[2], f"expected numbers for {what}, found {_describe(token)}")

    def _nodes(self, node_kind, name):
        token = self.lex.peek()
        if token[0] == "block":  # e.g. [ USE A USE B ]: no braces, yet nodes
            self.lex.reopen(token)
        elif token[0] == "[":
            self.lex.next()
        else:
            node = self.statement()
            return [] if node is None else [node]
        nodes = []
        while True:
            token = self.lex.peek()
            if token[0] == "]":
                self.lex.next()
                return nodes
            if token[0] == "eof":
                raise self.lex.truncated(f"end of file inside {node_kind} {name} [ ... ] "
                                         f"opened at line {self.lex.line(token[2])}")
            node = self.statement()
            if node is not None:
                nodes.append(node)

    def _floats(self, count, what):
        values = []
        for _ in range(count):
            token = self.lex.next()
            if token[0] == "eof":
                raise self.lex.truncated(f"end of file in {what}")
            try:
                values.append(float(token[1]) if token[0] == "word" else None)
            except ValueError:
                values.append(None)
            if values[-1] is None:
                raise self.lex.malformed(token[2], f"{what} expects {count} numbers, found {_describe(token)}")
        return values

    def _integer(self, what):
        token = self.lex.next()
        try:
            return int(token[1])
        except (TypeError, ValueError):
            raise self.lex.malformed(token[2], f"{what} expects an integer, found {_describe(token)}") from None

    # ------------------------------------------------------------------- skipping
    def _skip_value(self):
        """Skip the value of a field we do not read (any VRML field type)."""
        token = self.lex.peek()
        kind, value, pos = token
        if kind in ("block", "string"):
            self.lex.next()
        elif kind == "[":
            self.lex.next()
            self._skip_nested("[", pos, "a list")
        elif kind == "word":
            if value in (b"DEF", b"USE", b"NULL") or self.lex.peek(1)[0] == "{":
                self.statement()
                return
            while True:  # SF values: numbers and booleans, until the next field name
                kind, value, _ = self.lex.peek()
                if kind != "word" or not (value[0] in _VALUE_START or value in _BOOLEANS):
                    return
                self.lex.next()
        elif kind == "{":
            raise self.lex.malformed(pos, "unexpected '{' (a field value without a node type)")

    def _skip_nested(self, opener, pos, what):
        """Skip to the bracket closing ``opener`` (already read), keeping DEF names."""
        closers = ["}" if opener == "{" else "]"]
        while closers:
            kind, value, at = self.lex.next()
            if kind in ("{", "["):
                closers.append("}" if kind == "{" else "]")
            elif kind in ("}", "]"):
                if kind != closers.pop():
                    raise self.lex.malformed(at, f"unexpected '{kind}' inside {what}")
            elif kind == "eof":
                raise self.lex.truncated(f"end of file inside {what} opened at line {self.lex.line(pos)}")
            elif kind == "word" and value == b"DEF":
                name, node_type = self.lex.peek(), self.lex.peek(1)
                if name[0] == "word" and node_type[0] == "word":
                    self.defs[name[1]] = _Node(node_type[1].decode("utf-8", "replace"), opaque=True)

    def _skip_proto(self, keyword):
        name = self._word(f"a name after {keyword.decode()}")[1]
        self.protos.append(name.decode("utf-8", "replace"))
        token = self.lex.next()
        if token[0] == "[":
            self._skip_nested("[", token[2], f"{keyword.decode()} {self.protos[-1]} interface")
        elif token[0] != "block":
            raise self.lex.malformed(token[2], f"expected '[' after {keyword.decode()} {self.protos[-1]}")
        if keyword == b"PROTO":
            token = self.lex.next()
            if token[0] != "{":
                raise self.lex.malformed(token[2], f"expected '{{' for the body of PROTO {self.protos[-1]}")
            self._skip_nested("{", token[2], f"PROTO {self.protos[-1]}")
        else:
            self._skip_value()  # the URL (string or list of strings)


def _rotation(axis_angle):
    """3x3 matrix of a VRML axis-angle rotation (right-handed), or None for identity."""
    x, y, z, angle = axis_angle
    if not all(map(math.isfinite, axis_angle)):
        return np.full((3, 3), np.nan)  # reported by the caller
    norm = math.hypot(x, y, z)
    if angle == 0 or norm == 0:
        return None
    k = np.array([x, y, z]) / norm
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return math.cos(angle) * np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * np.outer(k, k)


def transform_matrix(fields):
    """4x4 matrix of a VRML97 Transform, or None when it is the identity.

    VRML97 order: ``P' = T * C * R * SR * S * -SR * -C * P``.

    Parameters
    ----------
    fields : dict
        Any of ``translation`` (3), ``rotation`` (4, axis + radians), ``scale`` (3),
        ``scaleOrientation`` (4), ``center`` (3), as sequences of floats.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # huge values: caller rejects non-finite
        return _transform_matrix(fields)


def _transform_matrix(fields):
    translation = np.array(fields.get("translation", (0.0, 0.0, 0.0)), dtype=np.float64)
    center = np.array(fields.get("center", (0.0, 0.0, 0.0)), dtype=np.float64)
    scale = np.diag(np.array(fields.get("scale", (1.0, 1.0, 1.0)), dtype=np.float64))
    rotation = _rotation(fields.get("rotation", (0.0, 0.0, 1.0, 0.0)))
    scale_orientation = _rotation(fields.get("scaleOrientation", (0.0, 0.0, 1.0, 0.0)))
    if scale_orientation is not None:
        scale = scale_orientation @ scale @ scale_orientation.T
    linear = scale if rotation is None else rotation @ scale
    offset = translation + center - linear @ center
    if np.array_equal(linear, np.eye(3)) and not offset.any():
        return None
    matrix = np.eye(4)
    matrix[:3, :3] = linear
    matrix[:3, 3] = offset
    return matrix


class _Collector:
    """Walks the scene graph and gathers world-space points and triangles."""

    def __init__(self, source, warnings):
        self.source = source
        self.warnings = warnings
        self.point_blocks = []
        self.triangle_blocks = []
        self.n_points = 0
        self.offsets = {}  # (Coordinate, world matrix) -> offset of its points
        self.applied = set()  # non-identity Transforms above some geometry
        self.found_geometry = False
        self.has_faces = False
        self.ignored_geometry = set()
        self.ignored_data = set()
        self.other_notes = []
        self.visits = 0
        self.local_matrices = {}  # id(Transform) -> its matrix (None: identity)
        self.triangles = {}  # id(IndexedFaceSet) -> its triangles, indexing its own points
        self.emitted = set()  # (IndexedFaceSet, placement) whose triangles are out

    def visit(self, node, matrix, transforms):
        self.visits += 1
        if self.visits > MAX_NODE_VISITS:
            raise ScanError(self.source, f"VRML scene graph expands to more than {MAX_NODE_VISITS} "
                                         "nodes (USE instancing)")
        kind = node.kind
        if node.opaque:
            if kind == "Inline":
                self.other_notes.append("ignored VRML Inline node(s) (external files are not loaded)")
            return
        if kind in _GROUPING:
            if kind == "Transform":
                if id(node) not in self.local_matrices:
                    local = transform_matrix(node.fields)
                    if local is not None and not np.isfinite(local).all():
                        raise ScanError(self.source, "VRML Transform with non-finite or overflowing values")
                    self.local_matrices[id(node)] = local
                local = self.local_matrices[id(node)]
                if local is not None:
                    with np.errstate(over="ignore", invalid="ignore"):
                        matrix = local if matrix is None else matrix @ local
                    transforms = transforms + (id(node),)
            for child in node.fields.get("children", ()):
                if child is not None:
                    self.visit(child, matrix, transforms)
        elif kind == "Switch":
            choices = node.fields.get("choice", [])
            which = node.fields.get("whichChoice", [-1])[0]
            shown = [choices[int(which)]] if 0 <= which < len(choices) else []
            for child in shown:
                self.visit(child, matrix, transforms)
            if len(choices) > len(shown):
                self.other_notes.append("ignored the hidden choices of VRML Switch node(s)")
        elif kind == "LOD":
            levels = node.fields.get("level", [])
            if levels:
                self.visit(levels[0], matrix, transforms)
            if len(levels) > 1:
                self.other_notes.append("used only the first (most detailed) level of VRML LOD node(s)")
        elif kind == "Shape":
            geometry = node.fields.get("geometry")
            if geometry is not None:
                self.geometry(geometry, matrix, transforms)
        elif kind in _GEOMETRY or kind == "IndexedLineSet":
            self.other_notes.append(f"ignored VRML {kind} outside a Shape node")

    def geometry(self, node, matrix, transforms):
        if node.kind not in _GEOMETRY:
            self.ignored_geometry.add(node.kind)
            return
        self.found_geometry = True
        self.has_faces |= node.kind == "IndexedFaceSet"
        for name in ("color", "normal", "texCoord"):
            extra = node.fields.get(name)
            if extra is not None:
                self.ignored_data.add(extra.kind)
        coord = node.fields.get("coord")
        if coord is None or coord.kind != "Coordinate" or coord.opaque:
            self.other_notes.append(f"ignored VRML {node.kind} without a Coordinate node")
            return
        points = coord.fields.get("point", np.empty((0, 3)))
        key = (id(coord), None if matrix is None else matrix.tobytes())
        offset = self.offsets.get(key)
        if offset is None:
            offset = self.offsets[key] = self.n_points
            if matrix is not None:
                with np.errstate(over="ignore", invalid="ignore"):  # overflow: dropped as non-finite
                    points = points @ matrix[:3, :3].T + matrix[:3, 3]
            self.point_blocks.append(points)
            self.n_points += len(points)
            if self.n_points > MAX_POINTS:
                raise ScanError(self.source, f"VRML scene expands to more than {MAX_POINTS} points")
        if len(points):
            self.applied.update(transforms)
        if node.kind == "IndexedFaceSet":
            if (id(node), key) in self.emitted:  # the same faces again, in the same place
                return
            self.emitted.add((id(node), key))
            index = node.fields.get("coordIndex")
            if index is None or not len(index):
                if len(points):
                    self.other_notes.append("VRML IndexedFaceSet without coordIndex: read as points")
                return
            if id(node) not in self.triangles:  # once per node, however often it is USE'd
                corners, counts = polygons_from_coord_index(index)
                self.triangles[id(node)] = triangulate_polygons(corners, counts, len(points), self.warnings)
            self.triangle_blocks.append(self.triangles[id(node)] + offset)


def polygons_from_coord_index(coord_index):
    """Split a VRML ``coordIndex`` (polygons separated by -1) into corners and counts.

    Returns
    -------
    corners : ndarray, shape (k,), int64
        All indices except the -1 separators.
    counts : ndarray, shape (m,), int64
        Corners of each non-empty polygon (a final polygon need not end with -1).
    """
    coord_index = np.asarray(coord_index, dtype=np.int64)
    separator = coord_index == -1
    polygon = np.cumsum(separator)[~separator]
    counts = np.bincount(polygon, minlength=int(separator.sum()) + 1)
    return coord_index[~separator], counts[counts > 0]


def parse_vrml(data, source):
    """Read VRML97 geometry from the bytes of a ``.wrl`` (or gzipped ``.wrl.gz``) file.

    Every ``PointSet`` and ``IndexedFaceSet`` of every ``Shape`` is read, with the
    ``Transform`` nodes above it applied; shapes are concatenated (faces re-indexed, a
    Coordinate reached twice under the same transform is stored once).

    Parameters
    ----------
    data : bytes
    source : str
        Path named in errors and in the result.

    Returns
    -------
    RawScan
        ``faces`` is None unless the file has an IndexedFaceSet.
    """
    data = gunzip_if_needed(data, source)
    if data.startswith(_UTF8_BOM):
        data = data[len(_UTF8_BOM):]
    if not data.startswith(HEADER):
        if data.startswith(b"#VRML V1.0"):
            raise ScanError(source, "VRML 1.0 files are not supported (expected VRML97, '#VRML V2.0 utf8')")
        raise ScanError(source, "not a VRML97 file (missing '#VRML V2.0 utf8' header)")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ScanError(source, f"undecodable bytes at offset {error.start} (VRML97 files are UTF-8 text)") from None
    warnings = []
    parser = _Parser(data, source)
    collector = _Collector(source, warnings)
    try:
        for root in parser.scene():
            collector.visit(root, None, ())
    except RecursionError:
        raise ScanError(source, "VRML nodes nested too deeply") from None
    if not collector.found_geometry:
        ignored = sorted(collector.ignored_geometry)
        detail = f" (ignored: {', '.join(ignored)})" if ignored else ""
        raise ScanError(source, f"no PointSet or IndexedFaceSet geometry found{detail}")
    notes = []
    if collector.applied:
        notes.append(f"applied {len(collector.applied)} VRML Transform node(s)")
    if parser.undefined:
        notes.append(f"ignored USE of undefined name(s): {', '.join(sorted(set(parser.undefined)))}")
    if parser.protos:
        notes.append(f"ignored PROTO definition(s) and their instances: {', '.join(parser.protos)}")
    if collector.ignored_geometry:
        notes.append(f"ignored VRML geometry: {', '.join(sorted(collector.ignored_geometry))}")
    if collector.ignored_data:
        notes.append(f"ignored VRML {', '.join(sorted(collector.ignored_data))} data (only coordinates are read)")
    notes.extend(dict.fromkeys(collector.other_notes))
    warnings[:0] = notes
    points = np.concatenate(collector.point_blocks) if collector.point_blocks else np.empty((0, 3))
    faces = None
    if collector.has_faces:
        faces = (np.concatenate(collector.triangle_blocks) if collector.triangle_blocks
                 else np.empty((0, 3), dtype=np.int64))
    return finish(points, faces, source, "vrml", warnings)


def read_vrml(path):
    """Read a VRML97 scan file (plain or gzipped). See `parse_vrml`."""
    return parse_vrml(read_bytes(path), str(path))
