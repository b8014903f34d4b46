"""Scan file readers: exact coordinates and faces for every format, one-line ScanErrors."""

import gzip
import math
import struct

import numpy as np
import pytest

from MTMWorkbench.core.readers import EXTENSIONS, read_scan, write_obj, write_ply
from MTMWorkbench.core.readers.obj import read_obj
from MTMWorkbench.core.readers.ply import read_ply
from MTMWorkbench.core.readers.vrml import transform_matrix
from MTMWorkbench.core.scan import RawScan
from MTMWorkbench.errors import ScanError

from conftest import BODIES_DIR, BODY_IDS, SAMPLE, SAMPLE_META, body_meta

HEADER = "#VRML V2.0 utf8\n"


def write(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content.encode("utf-8") if isinstance(content, str) else content)
    return path


def check_scan(scan, fmt):
    """The RawScan contract every reader must keep."""
    assert isinstance(scan, RawScan) and scan.format == fmt
    assert scan.points.dtype == np.float64 and scan.points.ndim == 2 and scan.points.shape[1] == 3
    assert np.isfinite(scan.points).all()
    if scan.faces is not None:
        assert scan.faces.dtype == np.int64 and scan.faces.ndim == 2 and scan.faces.shape[1] == 3
        assert scan.faces.size == 0 or (scan.faces.min() >= 0 and scan.faces.max() < scan.n_points)
    assert all(isinstance(w, str) and "\n" not in w for w in scan.warnings)
    return scan


def scan_error(path, **kwargs):
    """Read ``path`` expecting a ScanError; returns its one-line problem."""
    with pytest.raises(ScanError) as caught:
        read_scan(path, **kwargs)
    message = str(caught.value)
    assert message.startswith(str(path) + ": ") and "\n" not in message
    return caught.value.problem


# ---------------------------------------------------------------------------- VRML
def test_vrml_point_set_with_optional_commas_and_comments(tmp_path):
    text = HEADER + """# a comment with [ brackets { and "quotes"
WorldInfo { title "scan # not a comment ]" info [ "unit=mm" "a ] b" ] }
Shape {
  appearance Appearance { material Material { emissiveColor 0.8 0.8 0.8 } }
  geometry PointSet { coord Coordinate { point [ 1 2 3, 4,5,6
     7.5 -8e1 +9.25,   -1.5e-3 .5 6.  ] } }
}
"""
    scan = check_scan(read_scan(write(tmp_path, "a.wrl", text)), "vrml")
    np.testing.assert_array_equal(scan.points, [[1, 2, 3], [4, 5, 6], [7.5, -80, 9.25], [-0.0015, 0.5, 6]])
    assert scan.faces is None and scan.warnings == []


def test_vrml_crlf_and_comment_inside_point_list(tmp_path):
    text = (HEADER + "Shape { geometry PointSet { coord Coordinate { point [\n"
            "  0 0 0,  # first ] point { not a brace\n"
            "  10 20 30 # second\n"
            "] } } }\n").replace("\n", "\r\n")
    scan = check_scan(read_scan(write(tmp_path, "crlf.wrl", text)), "vrml")
    np.testing.assert_array_equal(scan.points, [[0, 0, 0], [10, 20, 30]])


def test_vrml_coord_index_polygons_are_fan_triangulated_and_bad_ones_skipped(tmp_path):
    text = HEADER + """Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0.5 2 0 ] }
  coordIndex [ 0 1 2 -1,  0 2 3 4 -1,  1 1 2 -1,  0 9 2 -1,  0 1 -1, -1,  4 3 0 ]
} }
"""
    scan = check_scan(read_scan(write(tmp_path, "faces.wrl", text)), "vrml")
    # quad (0 2 3 4) -> (0 2 3) (0 3 4); the last polygon needs no closing -1
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [4, 3, 0]])
    assert scan.n_points == 5
    joined = " | ".join(scan.warnings)
    assert "1 face(s) with vertex indices out of range" in joined
    assert "1 degenerate triangle(s)" in joined
    assert "1 face(s) with fewer than 3 vertices" in joined


def test_vrml_def_use_shares_coordinates_and_shapes(tmp_path):
    text = HEADER + """
DEF S Shape { geometry IndexedFaceSet {
  coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
  coordIndex [ 0 1 2 -1 ] } }
Transform { translation 10 0 0 children [
  Shape { geometry IndexedFaceSet { coord USE C coordIndex [ 2 1 0 -1 ] } } ] }
Shape { geometry PointSet { coord USE C } }
Transform { translation 0 0 5 children USE S }
Group { children [ USE S USE S ] }
"""
    scan = check_scan(read_scan(write(tmp_path, "defuse.wrl", text)), "vrml")
    # the PointSet and the Group's USEs reuse the untransformed copy (and its faces);
    # each distinct transform adds a copy
    np.testing.assert_array_equal(scan.points, [[0, 0, 0], [1, 0, 0], [0, 1, 0],
                                                [10, 0, 0], [11, 0, 0], [10, 1, 0],
                                                [0, 0, 5], [1, 0, 5], [0, 1, 5]])
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [5, 4, 3], [6, 7, 8]])
    assert "applied 2 VRML Transform node(s)" in scan.warnings


NESTED = HEADER + """
Transform {
  translation 10 0 0  scale 1 1 2
  children [
    Transform {
      translation 1 2 3
      rotation 0 0 2 1.5707963267948966      # axis need not be unit length
      scale 2 1 1
      scaleOrientation 0 0 1 1.5707963267948966
      center 1 0 0
      children Shape { geometry PointSet { coord Coordinate { point [ 2 0 0, 1 1 0, 1 0 5 ] } } }
    }
  ]
}
"""


def test_vrml_nested_transforms_match_a_hand_computation(tmp_path):
    # Inner, P' = T C R SR S -SR -C P (R and SR: +90 degrees about z):
    #   (2,0,0): -C (1,0,0) -SR (0,-1,0) S (0,-1,0) SR (1,0,0) R (0,1,0) C (1,1,0) T (2,3,3)
    #   (1,1,0): -C (0,1,0) -SR (1,0,0)  S (2,0,0)  SR (0,2,0) R (-2,0,0) C (-1,0,0) T (0,2,3)
    #   (1,0,5): the centre moves by T only: (2,2,8)
    # Outer: scale z by 2, then translate x by 10.
    scan = check_scan(read_scan(write(tmp_path, "nested.wrl", NESTED)), "vrml")
    np.testing.assert_allclose(scan.points, [[12, 3, 6], [10, 2, 6], [12, 2, 16]], atol=1e-12)
    assert "applied 2 VRML Transform node(s)" in scan.warnings


def test_transform_matrix_identity_and_order():
    assert transform_matrix({}) is None
    assert transform_matrix({"rotation": [0, 1, 0, 0.0], "scale": [1, 1, 1]}) is None
    # scale about a centre: x' = c + s (x - c)
    matrix = transform_matrix({"scale": [3, 1, 1], "center": [1, 0, 0]})
    np.testing.assert_array_equal(matrix @ [2, 5, 7, 1], [4, 5, 7, 1])


def test_vrml_ignores_other_nodes_fields_and_protos(tmp_path):
    text = HEADER + """
PROTO Fancy [ field SFVec3f size 1 1 1 ] { Shape { geometry Box { size IS size } } }
EXTERNPROTO Far [ field SFFloat x ] [ "far.wrl#Far" "http://x/far.wrl" ]
NavigationInfo { type [ "EXAMINE" "ANY" ] headlight TRUE speed 1.5 }
Viewpoint { position 0 0 10 orientation 0 1 0 0 description "front {" }
Background { skyColor [ 0 0 0, 0.1 0.1 0.1 ] skyAngle [ 1.2 ] }
DEF Script1 Script { url [ "javascript: function f() { return [1]; }" ] field SFNode n NULL }
Fancy { size 2 2 2 }
Unknown { some DEF Colours Color { color [ 1 0 0 ] } }
Collision { collide FALSE proxy Shape { geometry Box { } } children [
  Shape {
    appearance Appearance { material DEF M Material { diffuseColor 1 0 0 } texture ImageTexture { url "a.png" } }
    geometry IndexedFaceSet {
      solid FALSE ccw TRUE convex TRUE creaseAngle 0.5
      coord Coordinate { point [ 0 0 0, 2 0 0, 0 2 0 ] }
      normal Normal { vector [ 0 0 1, 0 0 1, 0 0 1 ] }
      color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] }
      texCoord TextureCoordinate { point [ 0 0, 1 0, 0 1 ] }
      coordIndex [ 0, 1, 2, -1 ] normalIndex [ 0 1 2 -1 ] colorPerVertex TRUE
    }
  }
  Shape { appearance Appearance { material USE M } geometry IndexedLineSet {
    coord Coordinate { point [ 5 5 5, 6 6 6 ] } coordIndex [ 0 1 -1 ] } }
  Shape { geometry Sphere { radius 3 } }
  Shape { geometry PointSet { coord USE Nowhere } }
  Shape { geometry PointSet { coord Coordinate { point [ 0 2 0 ] } color USE Colours } }
] }
ROUTE Script1.n TO M.diffuseColor
"""
    scan = check_scan(read_scan(write(tmp_path, "busy.wrl", text)), "vrml")
    np.testing.assert_array_equal(scan.points, [[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 2, 0]])
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2]])
    joined = " | ".join(scan.warnings)
    assert "ignored VRML geometry: IndexedLineSet, Sphere" in joined
    assert "ignored VRML Color, Normal, TextureCoordinate data" in joined
    assert "ignored PROTO definition(s) and their instances: Fancy, Far" in joined
    assert "ignored USE of undefined name(s): Nowhere" in joined
    assert "ignored VRML PointSet without a Coordinate node" in joined


def test_vrml_gzip_by_extension_and_by_magic(tmp_path):
    packed = gzip.compress(NESTED.encode())
    plain = read_scan(write(tmp_path, "plain.wrl", NESTED))
    for name in ("packed.wrl.gz", "packed.wrl", "packed.wrz"):
        scan = check_scan(read_scan(write(tmp_path, name, packed)), "vrml")
        np.testing.assert_array_equal(scan.points, plain.points)


@pytest.mark.parametrize("content, problem", [
    (HEADER + "Shape { geometry PointSet { coord Coordinate { point [ 1 2 3, 4 5", "truncated VRML"),
    (HEADER + "Shape { geometry PointSet { coord Coordinate { point [ 1 2 3 ] } }", "truncated VRML"),
    (HEADER + "Transform { children [ Shape { geometry PointSet { coord Coordinate { point [ 1 2 3 ] } } }",
     "truncated VRML"),
    (HEADER + 'WorldInfo { title "never closed }', "truncated VRML"),
    (HEADER + "WorldInfo { title \"x\" }\nGroup { children [ Shape { geometry Box { } } ] }",
     "no PointSet or IndexedFaceSet geometry found (ignored: Box)"),
    ("Shape { geometry PointSet { coord Coordinate { point [ 1 2 3 ] } } }", "not a VRML97 file"),
    ("#VRML V1.0 ascii\nSeparator { }", "VRML 1.0 files are not supported"),
    (HEADER + "Shape { geometry PointSet { coord Coordinate { point [ 1 2 3 4 ] } } }",
     "holds 4 numbers, not a multiple of 3"),
    (HEADER + "Shape { geometry PointSet { coord Coordinate { point [ 1 2 x ] } } }", "'x' is not a number"),
    (HEADER + "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 1 2 3 ] } coordIndex [ 0 1.5 ] } }",
     "'1.5' is not an integer"),
    (HEADER + "Shape { geometry PointSet { coord Coordinate { point [ ] } } }", "no points"),
    (HEADER + "Shape { geometry PointSet } }", "expected '{' after PointSet"),
    (HEADER + "Transform { translation 1 2 children [] }", "Transform translation expects 3 numbers"),
    (HEADER.encode() + b"Shape { \xff\xfe\x00 }", "undecodable bytes at offset"),
    (bytes(range(256)) * 4, "not a VRML97 file"),
    (b"", "empty file"),
    (b"\x1f\x8b\x08\x00garbage", "gzip data"),
])
def test_vrml_errors_are_one_line_scan_errors(tmp_path, content, problem):
    assert problem in scan_error(write(tmp_path, "bad.wrl", content))


def test_vrml_nonfinite_points_are_dropped_with_their_faces(tmp_path):
    text = HEADER + """Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0, nan 1 0, 1 0 0, 0 1 0, 1 inf 0 ] }
  coordIndex [ 0 2 3 -1 0 1 2 -1 3 4 0 -1 2 3 0 ] } }
"""
    scan = check_scan(read_scan(write(tmp_path, "nan.wrl", text)), "vrml")
    np.testing.assert_array_equal(scan.points, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [1, 2, 0]])
    assert "dropped 2 point(s) with non-finite coordinates" in scan.warnings
    assert "skipped 2 face(s) using non-finite points" in scan.warnings


# ----------------------------------------------------------------------------- PLY
STRUCT_CODES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
                "float": "f", "double": "d", "int8": "b", "uint8": "B", "int32": "i", "float32": "f"}


def make_ply(fmt, elements):
    """Bytes of a PLY file written with ``struct`` (independent of the reader).

    ``elements``: [(name, properties, rows)]; a property is ``(type, name)`` or
    ``("list", count type, item type, name)``; a row holds one value (or sequence) each.
    """
    lines = ["ply", f"format {fmt} 1.0", "comment made by test_readers"]
    for name, props, rows in elements:
        lines.append(f"element {name} {len(rows)}")
        lines += ["property " + " ".join(p) for p in props]
    lines.append("end_header")
    out = bytearray(("\n".join(lines) + "\n").encode())
    endian = {"binary_little_endian": "<", "binary_big_endian": ">"}.get(fmt)
    for _, props, rows in elements:
        for row in rows:
            if endian is None:
                tokens = []
                for p, value in zip(props, row):
                    tokens += [len(value), *value] if p[0] == "list" else [value]
                out += (" ".join(map(str, tokens)) + "\n").encode()
                continue
            for p, value in zip(props, row):
                if p[0] == "list":
                    out += struct.pack(endian + STRUCT_CODES[p[1]], len(value))
                    out += struct.pack(endian + STRUCT_CODES[p[2]] * len(value), *value)
                else:
                    out += struct.pack(endian + STRUCT_CODES[p[0]], value)
    return bytes(out)


PLY_POINTS = [[0.5, 1.25, -3], [2, -0.75, 7], [4.5, 3, 100], [-1, 0, 0]]


def busy_ply(fmt, quads):
    """Vertex x/y/z of mixed types among other properties (one a list), an element
    between vertex and face, face lists with another face property, an element after."""
    vertex_props = [("float", "x"), ("float", "nx"), ("double", "y"), ("list", "uchar", "short", "extra"),
                    ("short", "z"), ("uchar", "red")]
    vertex_rows = [(x, 0.25, y, [1] * i, z, 200) for i, (x, y, z) in enumerate(PLY_POINTS)]
    polygons = [[0, 1, 2], [0, 2, 3, 1]] if quads else [[0, 1, 2], [0, 2, 3]]
    return make_ply(fmt, [
        ("vertex", vertex_props, vertex_rows),
        ("material", [("uchar", "ambient_red"), ("float", "power")], [(1, 0.5), (2, 1.5)]),
        ("face", [("list", "uchar", "int", "vertex_indices"), ("uchar", "flags")], [(p, 7) for p in polygons]),
        ("edge", [("int", "vertex1"), ("list", "uchar", "uint", "more")], [(0, [1, 2]), (1, [])]),
    ])


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("quads", [False, True])
def test_ply_reads_xyz_and_faces_among_other_properties_and_elements(tmp_path, fmt, quads):
    scan = check_scan(read_scan(write(tmp_path, "busy.ply", busy_ply(fmt, quads))), "ply")
    np.testing.assert_array_equal(scan.points, PLY_POINTS)
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [0, 2, 3], [0, 3, 1]] if quads else [[0, 1, 2], [0, 2, 3]])
    assert "ignored PLY vertex properties: nx extra red" in scan.warnings
    assert "ignored PLY face properties: flags" in scan.warnings
    assert "ignored PLY element(s): material (2), edge (2)" in scan.warnings


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
def test_ply_vertex_index_name_other_types_and_bad_indices(tmp_path, fmt):
    data = make_ply(fmt, [
        ("vertex", [("double", "z"), ("double", "y"), ("double", "x")], [(3, 2, 1), (6, 5, 4), (9, 8, 7)]),
        ("face", [("list", "ushort", "uint", "vertex_index")], [([0, 1, 2],), ([0, 1, 5],), ([2, 1, 0, 0],)]),
    ])
    scan = check_scan(read_ply(write(tmp_path, "idx.ply", data)), "ply")
    np.testing.assert_array_equal(scan.points, [[1, 2, 3], [4, 5, 6], [7, 8, 9]])
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [2, 1, 0]])
    assert any("1 face(s) with vertex indices out of range" in w for w in scan.warnings)
    assert any("1 degenerate triangle(s)" in w for w in scan.warnings)


def test_write_ply_round_trips_exactly(tmp_path):
    rng = np.random.default_rng(3)
    vertices = rng.uniform(-1000, 1000, (500, 3))
    faces = rng.integers(0, 500, (300, 3))
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    path = tmp_path / "out.ply"
    write_ply(path, vertices, faces, comment="two\nlines")
    scan = check_scan(read_scan(path), "ply")
    np.testing.assert_array_equal(scan.points, vertices)
    np.testing.assert_array_equal(scan.faces, faces)
    write_ply(path, vertices[:7])
    scan = read_scan(path)
    np.testing.assert_array_equal(scan.points, vertices[:7])
    assert scan.faces is None


@pytest.mark.parametrize("cut", [1, 30, 99])
def test_truncated_binary_ply_is_a_scan_error(tmp_path, cut):
    data = busy_ply("binary_little_endian", quads=True)
    header_end = data.index(b"end_header\n") + len(b"end_header\n")
    body = len(data) - header_end
    path = write(tmp_path, "cut.ply", data[:header_end + body * cut // 100])
    assert "truncated PLY" in scan_error(path)


@pytest.mark.parametrize("content, problem", [
    (b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
     b"end_header\n1 2 3\n4 5\n", "truncated PLY: element 'vertex' needs"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n",
     "no 'end_header'"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
     "no x, y, z properties"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\nend_header\n", "unknown property type"),
    (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
     b"end_header\n1 2 abc\n", "non-numeric value"),
    (b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
     b"end_header\n", "no points"),
    (b"solid x\n", "not a PLY file"),
])
def test_ply_errors(tmp_path, content, problem):
    assert problem in scan_error(write(tmp_path, "bad.ply", content))


def test_shared_true_meshes_read_with_the_meta_counts():
    for body_id in BODY_IDS:
        meta = body_meta(body_id)["files"]["true_mesh"]
        scan = check_scan(read_scan(BODIES_DIR / body_id / meta["path"]), "ply")
        assert (scan.n_points, scan.n_faces) == (meta["vertices"], meta["faces"])


# ----------------------------------------------------------------------------- OBJ
def test_write_obj_round_trips_exactly_in_order(tmp_path):
    rng = np.random.default_rng(5)
    vertices = np.concatenate([rng.uniform(-2000, 2000, (400, 3)), [[1e-7, -0.0, 1 / 3], [1e6, 123.456, -7]]])
    faces = rng.integers(0, len(vertices), (250, 3))
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    path = tmp_path / "out.obj"
    write_obj(path, vertices, faces, comment="made by\nthe tests")
    assert path.read_text().startswith("# made by\n# the tests\nv ")
    scan = check_scan(read_obj(path), "obj")
    np.testing.assert_array_equal(scan.points, vertices)
    np.testing.assert_array_equal(scan.faces, faces)
    write_obj(path, vertices[:3])
    assert read_scan(path).faces is None


def test_obj_corner_forms_negative_indices_and_polygons(tmp_path):
    text = """# comment
mtllib a.mtl
o thing
v 0 0 0
v 1 0 0
  v 1 1 0
v 0 1 0
vt 0 0
vn 0 0 1
s off
f 1/1/1 2/1/1 3/1/1 4/1/1
v 0 0 1 1.0
v 1 0 1 0.5 0.5 0.5
g part
usemtl red
f -2//1 -1//1 -4
f 1/1 5 6 7
f 6 5 4 3 2
l 1 2
"""
    scan = check_scan(read_scan(write(tmp_path, "a.obj", text.replace("\n", "\r\n"))), "obj")
    np.testing.assert_array_equal(scan.points, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1]])
    # quad 1 2 3 4 -> two fan triangles; -2 -1 -4 after 6 vertices -> 5 6 3; 7 is out of range
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [0, 2, 3], [4, 5, 2], [5, 4, 3], [5, 3, 2], [5, 2, 1]])
    joined = " | ".join(scan.warnings)
    for expected in ("1 face(s) with vertex indices out of range", "vertex normals (vn)",
                     "texture coordinates (vt)", "vertex colours", "line and point elements"):
        assert expected in joined


def test_obj_interleaved_statements_read_the_same_either_way(tmp_path, monkeypatch):
    text = "".join(f"v {i} {i * 2} -{i}\nvn 0 0 1\nf -1 -1 -1\nf 1 {i + 1} {max(i, 1)}\n" for i in range(1, 40))
    path = write(tmp_path, "mixed.obj", text)
    by_runs = read_scan(path)
    monkeypatch.setattr("MTMWorkbench.core.readers.obj.MAX_RUNS", 0)
    by_bytes = read_scan(path)
    expected = np.array([[i, i * 2, -i] for i in range(1, 40)], dtype=float)
    for scan in (by_runs, by_bytes):
        np.testing.assert_array_equal(scan.points, expected)
        # "f 1 i+1 i" -> (0, i, i-1); "f -1 -1 -1" and "f 1 2 1" are degenerate, and the
        # last line's i+1 = 40 is out of range
        np.testing.assert_array_equal(scan.faces, [[0, i, i - 1] for i in range(2, 39)])


@pytest.mark.parametrize("content, problem", [
    ("v 1 2 3\nv 1 2\n", "OBJ vertex at line 2 has 2 coordinate(s), expected 3"),
    ("v 1 2 3\nv 1 x 3\n", "bad OBJ vertex at line 2"),
    ("v 1 2 3\nf 1 2 a\n", "bad OBJ face at line 2"),
    ("o nothing\n", "no points"),
])
def test_obj_errors(tmp_path, content, problem):
    assert problem in scan_error(write(tmp_path, "bad.obj", content))


# ----------------------------------------------------------------------------- STL
CUBE = np.array([[x, y, z] for x in (0.0, 10.0) for y in (0.0, 20.0) for z in (0.0, 30.0)])
CUBE_TRIANGLES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                           [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def ascii_stl(triangles):
    lines = ["solid cube"]
    for tri in triangles:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += [f"      vertex {x!r} {y!r} {z!r}" for x, y, z in tri]
        lines += ["    endloop", "  endfacet"]
    return "\n".join(lines + ["endsolid cube", ""])


def binary_stl(triangles, header=b"solid but binary"):
    out = header.ljust(80, b" ") + struct.pack("<I", len(triangles))
    for tri in triangles:
        out += struct.pack("<3f", 0, 0, 1) + struct.pack("<9f", *np.ravel(tri)) + b"\0\0"
    return out


@pytest.mark.parametrize("kind", ["ascii", "binary"])
def test_stl_merges_shared_corners(tmp_path, kind):
    triangles = CUBE[CUBE_TRIANGLES]
    data = ascii_stl(triangles) if kind == "ascii" else binary_stl(triangles)
    scan = check_scan(read_scan(write(tmp_path, "cube.stl", data)), "stl")
    assert (scan.n_points, scan.n_faces) == (8, 12)
    np.testing.assert_array_equal(scan.points[scan.faces], triangles)
    # first-appearance order: corners of the first triangle come first
    np.testing.assert_array_equal(scan.points[:3], triangles[0])


def test_stl_degenerate_triangle_is_skipped(tmp_path):
    triangles = np.concatenate([CUBE[CUBE_TRIANGLES[:2]], [[CUBE[0], CUBE[0], CUBE[1]]]])
    scan = check_scan(read_scan(write(tmp_path, "d.stl", binary_stl(triangles))), "stl")
    assert scan.n_faces == 2
    assert "skipped 1 degenerate triangle(s) (repeated vertex)" in scan.warnings


@pytest.mark.parametrize("content, problem", [
    (binary_stl(CUBE[CUBE_TRIANGLES])[:-7], "truncated binary STL: the header promises 12 triangles"),
    (b"solid x\n  facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n", "not 3 per facet"),
    (b"tiny", "not an STL file"),
    (binary_stl([]), "binary STL with no triangles"),
])
def test_stl_errors(tmp_path, content, problem):
    assert problem in scan_error(write(tmp_path, "bad.stl", content))


# ----------------------------------------------------------------------- point lists
@pytest.mark.parametrize("text", [
    "x y z\n1 2 3\n4.5 -5 6e2\n\n7 8 9\n",
    "# scanner export\n// units mm\nX,Y,Z,R,G,B\n1,2,3,255,0,0\n4.5,-5,6e2,0,0,0\n7,8,9,1,1,1\n",
    "1;2;3\r\n4.5; -5; 6e2  # trailing comment\r\n7\t8\t9\r\n",
])
def test_point_list_separators_headers_and_comments(tmp_path, text):
    scan = check_scan(read_scan(write(tmp_path, "p.xyz", text)), "xyz")
    np.testing.assert_array_equal(scan.points, [[1, 2, 3], [4.5, -5, 600], [7, 8, 9]])
    assert scan.faces is None


def test_point_list_extra_columns_and_nonfinite_values(tmp_path):
    scan = check_scan(read_scan(write(tmp_path, "p.asc", "1 2 3 0 0 1\n4 5 nan 0 0 1\n7 8 9 0 1 0\n")), "xyz")
    np.testing.assert_array_equal(scan.points, [[1, 2, 3], [7, 8, 9]])
    assert "ignored columns after x y z (up to 3 per line)" in scan.warnings
    assert "dropped 1 point(s) with non-finite coordinates" in scan.warnings


@pytest.mark.parametrize("content, problem", [
    ("1 2 3\n4 5\n", "line 2 has 2 value(s), expected at least 3"),
    ("x y z\n1 2 3\n4 five 6\n", "line 3 is not a list of numbers: '4 five 6'"),
    ("# only a comment\n\n", "no points"),
    (b"1 2 3\n\xff\xfe 2 3\n", "line 2 is not a list of numbers"),
])
def test_point_list_errors(tmp_path, content, problem):
    assert problem in scan_error(write(tmp_path, "bad.txt", content))


# --------------------------------------------------------------- NaN and infinity
# Every spelling of a non-finite number that exporters write (C, Python, Java, MSVC's
# printf with and without precision): read as NaN or infinity, the point dropped.
NONFINITE = ["nan", "-nan", "NaN", "NAN", "+nan", "inf", "-inf", "INF", "+inf", "Infinity", "-Infinity",
             "1.#QNAN", "-1.#QNAN", "1.#SNAN", "-1.#IND", "1.#INF", "-1.#INF", "1.#QNAN0", "-1.#IND00",
             "1.#INF00e+000", "1.#R", "-1.#J", "nan(ind)", "-nan(ind)", "nan(0x7ff8)"]
# Seven points; 1, 3 and 5 hold a non-finite value (x, y, z), the other four are kept.
FINITE_ROWS = [0, 2, 4, 6]


def nonfinite_rows(token):
    rows = [[float(i), 10.0 + i, 20.0 + i] for i in range(7)]
    text = [[f"{v:g}" for v in row] for row in rows]
    text[1][0], text[3][1], text[5][2] = token, token, token
    return np.array(rows)[FINITE_ROWS], text


@pytest.mark.parametrize("token", NONFINITE)
def test_vrml_nonfinite_spellings(tmp_path, token):
    kept, rows = nonfinite_rows(token)
    plain = "point [ " + ", ".join(" ".join(row) for row in rows) + " ]"
    # comment lines, a comment right after a bad value, and one more bad point against the ']'
    lines = [" ".join(row) + ("  # the bad x" if i == 1 else "") for i, row in enumerate(rows)]
    commented = "point [\n  # x y z\n" + ",\n".join(lines) + f",\n7 17 {token}]  # last: {token}\n"
    for points, n_bad in ((plain, 3), (commented, 4)):
        text = HEADER + "Shape { geometry PointSet { coord Coordinate { " + points + " } } }\n"
        scan = check_scan(read_scan(write(tmp_path, "nan.wrl", text)), "vrml")
        np.testing.assert_array_equal(scan.points, kept)
        assert scan.warnings == [f"dropped {n_bad} point(s) with non-finite coordinates"]


@pytest.mark.parametrize("token", ["nan", "-1.#IND", "1.#QNAN", "Infinity"])
def test_vrml_nonfinite_points_drop_their_faces(tmp_path, token):
    kept, rows = nonfinite_rows(token)
    text = HEADER + ("Shape { geometry IndexedFaceSet { coord Coordinate { point [ "
                     + ", ".join(" ".join(row) for row in rows)
                     + " ] } coordIndex [ 0 2 4 -1 0 1 2 -1 4 5 6 -1 2 4 6 -1 ] } }\n")
    scan = check_scan(read_scan(write(tmp_path, "nan.wrl", text)), "vrml")
    np.testing.assert_array_equal(scan.points, kept)
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2], [1, 2, 3]])
    assert "skipped 2 face(s) using non-finite points" in scan.warnings


def test_vrml_hash_after_a_number_is_still_a_comment(tmp_path):
    text = HEADER + ("Shape { geometry PointSet { coord Coordinate { point [ 0 0 0, 1 2 3.#First point\n"
                     " 4 5 6.#INFO\n ] } } }")
    scan = check_scan(read_scan(write(tmp_path, "c.wrl", text)), "vrml")
    np.testing.assert_array_equal(scan.points, [[0, 0, 0], [1, 2, 3], [4, 5, 6]])
    assert scan.warnings == []


@pytest.mark.parametrize("token", NONFINITE)
def test_point_list_nonfinite_spellings(tmp_path, token):
    kept, rows = nonfinite_rows(token)
    plain = "\n".join(" ".join(row) for row in rows) + "\n"
    first_bad = "\n".join(" ".join(row) for row in rows[1:]) + "\n"  # the first line is a point, not a header
    busy = "# scan\nX,Y,Z\n" + "\n".join(",".join(row) + (" # note" if i % 2 else "") for i, row in enumerate(rows))
    for text, expected in ((plain, kept), (first_bad, kept[1:]), (busy, kept)):
        scan = check_scan(read_scan(write(tmp_path, "nan.xyz", text)), "xyz")
        np.testing.assert_array_equal(scan.points, expected)
        assert "dropped 3 point(s) with non-finite coordinates" in scan.warnings
        assert not any(w.startswith("skipped header") for w in scan.warnings) or text is busy


@pytest.mark.parametrize("token", NONFINITE)
def test_ascii_ply_nonfinite_spellings(tmp_path, token):
    kept, rows = nonfinite_rows(token)
    header = ["ply", "format ascii 1.0", "element vertex 7", "property float x", "property float y",
              "property float z", "element face 2", "property list uchar int vertex_indices", "end_header"]
    text = "\n".join(header + [" ".join(row) for row in rows] + ["3 0 2 4", "3 4 5 6"]) + "\n"
    scan = check_scan(read_scan(write(tmp_path, "nan.ply", text)), "ply")
    np.testing.assert_array_equal(scan.points, kept)
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2]])
    assert "dropped 3 point(s) with non-finite coordinates" in scan.warnings


@pytest.mark.parametrize("token", NONFINITE)
def test_obj_nonfinite_spellings(tmp_path, token):
    kept, rows = nonfinite_rows(token)
    text = "# made by hand\n" + "\n".join("v " + " ".join(row) + (" # c" if i == 3 else "")
                                          for i, row in enumerate(rows)) + "\nf 1 3 5\nf 5 6 7\n"
    scan = check_scan(read_scan(write(tmp_path, "nan.obj", text)), "obj")
    np.testing.assert_array_equal(scan.points, kept)
    np.testing.assert_array_equal(scan.faces, [[0, 1, 2]])
    assert "skipped 1 face(s) using non-finite points" in scan.warnings


@pytest.mark.parametrize("token", ["nan", "-1.#IND", "1.#QNAN", "-inf", "nan(ind)"])
def test_ascii_stl_nonfinite_spellings(tmp_path, token):
    text = ascii_stl(CUBE[CUBE_TRIANGLES]).replace("vertex 0.0 0.0 0.0", f"vertex {token} 0.0 0.0", 1)
    scan = check_scan(read_scan(write(tmp_path, "nan.stl", text)), "stl")
    assert scan.n_points == 8 and scan.n_faces == 12 - 1
    assert "dropped 1 point(s) with non-finite coordinates" in scan.warnings


# ------------------------------------------------------------------------ dispatch
def test_read_scan_dispatch_sniffing_and_format_override(tmp_path):
    ply = write(tmp_path, "really_ply.wrl", busy_ply("binary_little_endian", quads=False))
    scan = check_scan(read_scan(ply), "ply")
    assert "read as PLY: the content is PLY, not what the name '.wrl' suggests" in scan.warnings
    vrml = check_scan(read_scan(write(tmp_path, "really_vrml.txt", NESTED)), "vrml")
    assert vrml.n_points == 3
    stl = check_scan(read_scan(write(tmp_path, "really_stl.obj", binary_stl(CUBE[CUBE_TRIANGLES]))), "stl")
    assert stl.n_faces == 12
    points = write(tmp_path, "points.dat", "1 2 3\n")
    assert check_scan(read_scan(points, format="xyz"), "xyz").n_points == 1
    assert set(EXTENSIONS.values()) == {"vrml", "ply", "obj", "stl", "xyz"}


def test_read_scan_errors_name_the_file(tmp_path):
    problem = scan_error(write(tmp_path, "scan.foo", "1 2 3\n"))
    assert problem.startswith("unknown scan format '.foo' (expected .wrl, .wrl.gz")
    assert "unknown scan format 'nope'" in scan_error(write(tmp_path, "a.xyz", "1 2 3\n"), format="nope")
    assert scan_error(tmp_path / "missing.wrl") == "file not found"
    assert "not a VRML97 file" in scan_error(write(tmp_path, "a.txt", "1 2 3\n"), format="vrml")


# -------------------------------------------------------------------- shared bodies
@pytest.mark.parametrize("body_id", BODY_IDS)
def test_shared_body_files_read_with_the_meta_counts(body_id):
    files = body_meta(body_id)["files"]
    folder = BODIES_DIR / body_id
    points = check_scan(read_scan(folder / files["scan_points_wrl"]["path"]), "vrml")
    assert points.n_points == files["scan_points_wrl"]["points"] and points.faces is None
    assert points.warnings == []
    mesh = check_scan(read_scan(folder / files["scan_mesh_wrl"]["path"]), "vrml")
    assert (mesh.n_points, mesh.n_faces) == (files["scan_mesh_wrl"]["vertices"], files["scan_mesh_wrl"]["faces"])
    listed = check_scan(read_scan(folder / files["scan_points_xyz"]["path"]), "xyz")
    np.testing.assert_array_equal(listed.points, points.points)


def test_bundled_sample_reads_gzipped():
    import json

    meta = json.loads(SAMPLE_META.read_text())
    scan = check_scan(read_scan(SAMPLE), "vrml")
    assert scan.n_points == meta["files"]["scan_points_wrl"]["points"]


def test_rotation_about_an_axis_is_right_handed():
    matrix = transform_matrix({"rotation": [1, 0, 0, math.pi / 2]})
    np.testing.assert_allclose(matrix[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-15)
