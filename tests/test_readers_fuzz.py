"""Property tests: whatever bytes a reader is given, it returns a valid RawScan or raises
ScanError, never any other exception."""

import gzip

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from MTMWorkbench.core.readers.obj import parse_obj
from MTMWorkbench.core.readers.ply import parse_ply
from MTMWorkbench.core.readers.stl import parse_stl
from MTMWorkbench.core.readers.vrml import parse_vrml
from MTMWorkbench.core.readers.xyz import parse_xyz
from MTMWorkbench.core.scan import RawScan
from MTMWorkbench.errors import ScanError

from test_readers import CUBE, CUBE_TRIANGLES, ascii_stl, binary_stl, busy_ply, make_ply

FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])

VRML_SEEDS = [
    b"""#VRML V2.0 utf8
# comment [ {
DEF T Transform { translation 1 2 3 rotation 0 0 1 0.5 scale 2 2 2 scaleOrientation 1 0 0 0.3 center 1 1 1
  children [
    DEF S Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
      geometry IndexedFaceSet { coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }
        normal Normal { vector [ 0 0 1 ] } coordIndex [ 0 1 2 -1 0 2 3 -1 ] } }
    Shape { geometry PointSet { coord USE C } }
  ] }
Group { children [ USE S Transform { children USE T } ] }
WorldInfo { info [ "a ] b" ] }
""",
    b"""#VRML V2.0 utf8
Shape { geometry PointSet { coord Coordinate { point [ 1 2 3 4 5 6, 7 8 9 ] } } }
Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 0 0 1 ] }
  coordIndex [ 0 1 2 3 -1 3 2 1 ] } }
""",
]
PLY_SEEDS = [
    busy_ply("ascii", quads=True),
    busy_ply("binary_little_endian", quads=True),
    busy_ply("binary_big_endian", quads=False),
    make_ply("binary_little_endian", [
        ("vertex", [("float", "x"), ("float", "y"), ("float", "z")], [(0, 0, 0), (1, 0, 0), (0, 1, 0)]),
        ("face", [("list", "uchar", "int", "vertex_indices")], [([0, 1, 2],), ([2, 1, 0],)])]),
]


def assert_valid_or_scan_error(parse, data):
    try:
        scan = parse(data, "fuzz")
    except ScanError as error:
        assert "\n" not in str(error)
        return
    assert isinstance(scan, RawScan)
    assert scan.points.dtype == np.float64 and scan.points.ndim == 2 and scan.points.shape[1] == 3
    assert len(scan.points) > 0 and np.isfinite(scan.points).all()
    if scan.faces is not None:
        assert scan.faces.dtype == np.int64 and scan.faces.ndim == 2 and scan.faces.shape[1] == 3
        assert scan.faces.size == 0 or (scan.faces.min() >= 0 and scan.faces.max() < len(scan.points))


@st.composite
def mutated(draw, seeds):
    """A valid file truncated, with bytes flipped, a chunk deleted or a chunk duplicated."""
    data = bytearray(draw(st.sampled_from(seeds)))
    for _ in range(draw(st.integers(1, 3))):
        if not data:
            break
        kind = draw(st.sampled_from(["truncate", "flip", "delete", "duplicate", "insert"]))
        at = draw(st.integers(0, len(data) - 1))
        if kind == "truncate":
            del data[at:]
        elif kind == "flip":
            data[at] = draw(st.integers(0, 255))
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 40))]
        elif kind == "duplicate":
            data[at:at] = data[at:at + draw(st.integers(1, 40))]
        else:
            data[at:at] = draw(st.sampled_from([b"[", b"]", b"{", b"}", b'"', b"#", b"-1", b"DEF", b"USE C",
                                                b"\x00", b"\xff", b"nan", b"1e999", b"\n", b"-",
                                                b" 1.#QNAN", b"-1.#IND ", b"1.#INF]", b" nan(ind)", b"#I"]))
    return bytes(data)


VRML_ALPHABET = st.sampled_from(["Shape", "PointSet", "IndexedFaceSet", "Coordinate", "Transform", "Group",
                                 "children", "point", "coordIndex", "coord", "geometry", "translation",
                                 "rotation", "scale", "DEF", "USE", "A", "{", "}", "[", "]", "1", "-1", "0.5",
                                 "nan", "#", "\n", '"', ",", " ", "PROTO", "ROUTE", "Switch", "choice",
                                 "1.#QNAN", "-1.#IND", "1.#INF", "-nan(ind)", "Infinity"])


@FUZZ
@given(st.binary(max_size=400))
def test_vrml_random_bytes(data):
    assert_valid_or_scan_error(parse_vrml, data)
    assert_valid_or_scan_error(parse_vrml, b"#VRML V2.0 utf8\n" + data)


@FUZZ
@given(st.lists(VRML_ALPHABET, max_size=80))
def test_vrml_random_token_text(words):
    assert_valid_or_scan_error(parse_vrml, ("#VRML V2.0 utf8\n" + " ".join(words)).encode())


@FUZZ
@given(mutated(VRML_SEEDS))
def test_vrml_mutated_files(data):
    assert_valid_or_scan_error(parse_vrml, data)


@settings(max_examples=50, deadline=None)
@given(mutated(VRML_SEEDS))
def test_vrml_mutated_gzip_files(data):
    packed = gzip.compress(data)
    assert_valid_or_scan_error(parse_vrml, packed)
    assert_valid_or_scan_error(parse_vrml, packed[:len(packed) // 2])


@FUZZ
@given(st.binary(max_size=400))
def test_ply_random_bytes(data):
    assert_valid_or_scan_error(parse_ply, data)
    assert_valid_or_scan_error(parse_ply, PLY_SEEDS[0][:PLY_SEEDS[0].index(b"end_header")] + data)


@FUZZ
@given(mutated(PLY_SEEDS))
def test_ply_mutated_files(data):
    assert_valid_or_scan_error(parse_ply, data)


@FUZZ
@given(st.text(alphabet=st.sampled_from(list("ply formatelemntvrxyzfacpoisl_binary 0123456789-.\n")), max_size=300))
def test_ply_random_header_text(text):
    assert_valid_or_scan_error(parse_ply, ("ply\n" + text).encode())


STL_SEEDS = [ascii_stl(CUBE[CUBE_TRIANGLES[:3]]).encode(), binary_stl(CUBE[CUBE_TRIANGLES[:4]])]
TEXT_SEEDS = [b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf -1 -2 -3 1\n",
              b"x y z\n1 2 3\n4,5,6,7\n# c\n8;9;10\n"]


@settings(max_examples=100, deadline=None)
@given(mutated(STL_SEEDS + TEXT_SEEDS))
def test_other_readers_mutated_files(data):
    for parse in (parse_stl, parse_obj, parse_xyz):
        assert_valid_or_scan_error(parse, data)
