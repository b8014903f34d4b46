"""Cutting schemes as checked data (MTMWorkbench.core.schemes): pure, no FreeCAD."""

import copy
import dataclasses
import json
import subprocess

import pytest

from conftest import PYTHON, ROOT
from MTMWorkbench.core.schemes import (SEAM_CLASSES, as_scheme, cycle_stretches, list_schemes,
                                       load_line_rules, load_scheme, scheme_data, scheme_path, stretch_name)
from MTMWorkbench.errors import MTMError, SchemeError

#: Half pieces and cut parts of the bundled schemes (README, docs/schemes.md): a piece on the
#: fold is cut once, the others twice (left and right).
PIECES = {"A": (["front", "back"], 2),
          "B": (["front-centre", "front-side", "back-centre", "back-side"], 6),
          "C": (["front-centre", "front-middle", "front-side", "back-centre", "back-middle", "back-side"], 11)}


def test_the_core_never_imports_freecad():
    code = "import sys, MTMWorkbench.core.schemes as s; s.load_scheme('C'); print('FreeCAD' in sys.modules)"
    out = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "False"


def test_stretch_names_are_the_sorted_landmark_pair():
    assert stretch_name("SP", "SNP") == stretch_name("SNP", "SP") == "SNP-SP"
    assert cycle_stretches(["A", "B", "C"]) == [("A", "B"), ("B", "C"), ("C", "A")]


@pytest.mark.parametrize("name", sorted(PIECES))
def test_bundled_schemes_load_with_their_pieces(name):
    assert list_schemes() == sorted(PIECES)
    scheme = load_scheme(name)
    pieces, parts = PIECES[name]
    assert scheme.name == name and scheme.version == 1 and scheme.description
    assert list(scheme.piece_names) == pieces
    assert sum(p.cut for p in scheme.pieces) == parts
    assert all(p.cut == (1 if p.fold else 2) for p in scheme.pieces)
    assert all(d.piece in scheme.piece_names and d.edge_name in scheme.piece(d.piece).stretch_names
               for d in scheme.darts)
    assert [d.name for d in scheme.darts] == (["bust", "front-waist", "back-waist", "back-shoulder"]
                                              if name == "A" else [])
    assert scheme.path == scheme_path(name)
    with open(scheme.path) as handle:
        assert json.load(handle)["version"] == 1


@pytest.mark.parametrize("name", sorted(PIECES))
def test_every_seam_joins_two_pieces_along_stretches_both_have(name):
    scheme = load_scheme(name)
    assert scheme.seams
    for seam in scheme.seams:
        assert seam.a != seam.b and {seam.a, seam.b} <= set(scheme.piece_names), seam
        for side in seam.sides:
            piece = scheme.piece(side.piece)
            assert side.path[0] == seam.start and side.path[-1] == seam.end
            assert set(side.stretches) <= set(piece.stretch_names), (seam.name, side)
        # stretch k of one side sews to stretch k of the other: the same stretch of the torso
        assert seam.sides[0].stretches == seam.sides[1].stretches
        assert seam.seam_class in SEAM_CLASSES
    # every stretch bounds one or two pieces, and those of two pieces are sewn by one seam
    users = {}
    for piece in scheme.pieces:
        for stretch in piece.stretch_names:
            users.setdefault(stretch, []).append(piece.name)
    sewn = [s for seam in scheme.seams for s in seam.sides[0].stretches]
    assert sorted(sewn) == sorted(s for s, names in users.items() if len(names) == 2)
    assert all(len(names) <= 2 for names in users.values())
    # every stretch has its seam class
    assert all(scheme.stretch_class(s) in SEAM_CLASSES for s in users)


def test_folds_centre_front_and_centre_back():
    def folds(name):
        return [(f.piece, f.stretch.name) for f in load_scheme(name).folds]

    assert folds("A") == [("front", "FNP-FWP"), ("back", "BNP-BWP")]
    assert folds("B") == [("front-centre", "FNP-FWP"), ("back-centre", "BNP-BWP")]
    c = load_scheme("C")  # a centre-back seam: the back is cut in pairs
    assert folds("C") == [("front-centre", "FNP-FWP")]
    assert c.stretch_class("BNP-BWP") == "centre" and c.piece("back-centre").fold_stretch is None
    assert c.seam_corners("front-side") == {"C2", "D2", "SXP", "SWP"}


@pytest.mark.parametrize("name", sorted(PIECES))
def test_the_data_form_round_trips(name, tmp_path):
    scheme = load_scheme(name)
    data = scheme_data(name)
    assert data.pop("_path") == scheme.path
    path = tmp_path / "copy.json"
    path.write_text(json.dumps(data))
    assert load_scheme(str(path)) == dataclasses.replace(scheme, path=str(path))
    assert as_scheme(data) == dataclasses.replace(scheme, path=None)
    assert as_scheme(scheme) is scheme and as_scheme(name) == scheme


def test_the_source_finds_the_scheme_again(tmp_path):
    assert load_scheme("C").source == "C"
    data = scheme_data("C")
    del data["_path"]
    path = tmp_path / "scheme_C.json"  # a copy, not the built-in
    path.write_text(json.dumps(data))
    assert load_scheme(str(path)).source == str(path.resolve())
    assert load_scheme(load_scheme(str(path)).source).source == str(path.resolve())
    assert as_scheme(data).source is None


def test_a_file_without_a_version_is_read_as_version_1(tmp_path):
    data = scheme_data("B")
    del data["version"], data["_path"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    scheme = load_scheme(str(path))
    assert scheme.version == 1 and scheme.piece_names == load_scheme("B").piece_names


def _a():
    """Scheme A as data to break."""
    data = scheme_data("A")
    del data["_path"]
    return data


def _break(change):
    data = _a()
    change(data)
    return data


def _set(path, value):
    def change(data):
        *keys, last = path
        target = data
        for key in keys:
            target = target[key]
        if value is _DELETE:
            del target[last]
        else:
            target[last] = value
    return change


_DELETE = object()
_FRONT = ["pieces", "front"]
_YOKE = {"boundary": ["SNP", "SP", "P1"]}

BROKEN = [
    ("not JSON", "{\"name\": \"A\",", "not JSON: "),
    ("a list", "[1, 2]", "a scheme is one JSON object"),
    ("future version", _set(["version"], 2), "unknown scheme version 2 (this MTM Workbench reads version 1)"),
    ("version as text", _set(["version"], "1"), "unknown scheme version '1'"),
    ("no name", _set(["name"], _DELETE), "scheme has no 'name'"),
    ("no pieces", _set(["pieces"], _DELETE), "scheme has no 'pieces'"),
    ("empty pieces", _set(["pieces"], {}), "'pieces' must be an object of pieces by name"),
    ("unknown top key", _set(["peices"], {}), "unknown key 'peices'"),
    ("piece without boundary", _set(_FRONT + ["boundary"], _DELETE), "scheme A, piece front: no 'boundary'"),
    ("one landmark", _set(_FRONT + ["boundary"], ["FNP"]), "piece front: a piece needs at least two landmarks"),
    ("unknown landmark", _set(_FRONT + ["boundary", 0], "XNP"),
     "scheme A, piece front: unknown landmark XNP (known: SNP"),
    ("landmark twice", _set(_FRONT + ["boundary", 2], "FNP"), "piece front: the landmark FNP is twice in its boundary"),
    ("level only", _set(_FRONT + ["boundary", 0], "CROTCH"), "piece front: unknown landmark CROTCH"),
    ("unknown piece key", _set(_FRONT + ["flod"], ["FNP", "FWP"]), "piece front: unknown key 'flod'"),
    ("unknown line", _set(_FRONT + ["lines"], {"SXP-FAP": "SP-SXP-fornt"}),
     "piece front: unknown feature line SP-SXP-fornt for SXP-FAP (known: FNP-FWP"),
    ("lines off the boundary", _set(_FRONT + ["lines"], {"SXP-SP": "SP-SXP-front"}),
     "piece front: 'lines' names SXP-SP, not a stretch of its boundary"),
    ("bad grain", _set(_FRONT + ["grain"], [0, 0, 0]), "piece front: 'grain' must be three numbers"),
    ("bad cut", _set(_FRONT + ["cut"], 0), "piece front: 'cut' must be a whole number"),
    ("unknown fold landmark", _set(_FRONT + ["fold"], ["FNP", "FXP"]), "piece front: unknown fold landmark FXP"),
    ("on grain off the boundary", _set(_FRONT + ["on_grain"], [["SXP", "SP"]]),
     "piece front: 'on_grain': [\"SXP\", \"SP\"] is not a stretch of its boundary"),
    ("on grain without a fold", _set(_FRONT + ["fold"], _DELETE),
     "piece front: 'on_grain' stretches hang parallel to the fold: the piece needs a 'fold'"),
    ("the fold on grain", _set(_FRONT + ["on_grain"], [["FWP", "FNP"]]),
     "piece front: 'on_grain': the fold itself is on the grain already"),
    ("stretch of three pieces", _set(["pieces", "yoke"], _YOKE),
     "scheme A, stretch SNP-SP: bounds 3 pieces (front, back, yoke)"),
    ("seam to an unknown piece", _set(["seams", 0, "b"], "bak"),
     "scheme A, seam shoulder: no piece 'bak' (pieces: front, back)"),
    ("seam to itself", _set(["seams", 0, "b"], "front"), "seam shoulder: sews piece front to itself"),
    ("seam without an end", _set(["seams", 1, "to"], _DELETE), "seam side: no 'to'"),
    ("seam off a piece", _set(["seams", 1, "to"], "FAP"),
     "seam side: FAP is not a corner of piece back (its corners: BNP"),
    ("seam not shared", _set(["seams", 1, "to"], "SP"),
     "seam side: SXP to SP is not a run of stretches that pieces front and back share (shared: SNP-SP, SWP-SXP)"),
    ("unknown seam landmark", _set(["seams", 1, "to"], "SWX"), "seam side: unknown landmark SWX"),
    ("two seams, one name", _set(["seams", 1, "name"], "shoulder"), "seam shoulder: two seams have this name"),
    ("a stretch sewn twice",
     _set(["seams", 1], {"name": "again", "a": "back", "b": "front", "from": "SP", "to": "SNP"}),
     "seam again: sews the stretch SNP-SP, which seam shoulder sews"),
    ("unknown seam class", _set(["classes", "nek"], ["FNP-SNP"]), "unknown seam class 'nek' (known: centre, neck"),
    ("stretch in two classes", _set(["classes", "hem"], ["FWP-SWP", "SNP-FNP"]),
     "class hem: the stretch FNP-SNP is in class neck too"),
    ("class of a non-stretch", _set(["classes", "hem"], ["FWP"]), "class hem: \"FWP\" is not a stretch"),
    ("dart without apex", _set(["darts", 0], {"name": "x", "piece": "front", "edge": ["SXP", "SWP"]}),
     "dart x: no 'apex'"),
    ("dart on no piece", _set(["darts", 0, "piece"], "yoke"), "dart bust: 'piece' 'yoke' is not a piece of the scheme"),
    ("dart off its piece's edges", _set(["darts", 0, "edge"], ["SXP", "FWP"]),
     "dart bust: 'edge' must be two neighbouring corners of piece front"),
    ("dart on the fold", _set(["darts", 0, "edge"], ["FNP", "FWP"]), "dart bust: a dart cannot start on the fold"),
    ("two darts on a stretch", _set(["darts", 1, "edge"], ["SXP", "SWP"]),
     "dart front-waist: one dart per stretch: SWP-SXP has one"),
    ("dart mouth past the edge", _set(["darts", 3, "mouth"], 1.5), "dart back-shoulder: 'mouth' must be a fraction"),
    ("dart named like a landmark", _set(["darts", 0, "name"], "BP"), "'name' must be a new name, not a landmark"),
    ("two darts, one name", _set(["darts", 1, "name"], "bust"), "'name' must be a new name"),
    ("dart to nowhere", _set(["darts", 0, "apex"], "XYZ"), "dart bust: unknown apex XYZ"),
    ("dart cut short by a negative", _set(["darts", 0, "short_mm"], -5), "dart bust: 'short_mm' must be a length"),
    ("allowance not a table", _set(["seam_allowance"], 10), "'seam_allowance' must map seam classes to millimetres"),
    ("allowance of no class", _set(["seam_allowance"], {"nek": 6}), "seam_allowance: unknown seam class 'nek'"),
    ("negative allowance", _set(["seam_allowance"], {"neck": -6}), "seam_allowance: neck: -6 is not a length in mm"),
    ("allowance as text", _set(["seam_allowance"], {"neck": "6"}), "seam_allowance: neck: \"6\" is not a length"),
]


@pytest.mark.parametrize("content, expected", [b[1:] for b in BROKEN], ids=[b[0] for b in BROKEN])
def test_a_broken_scheme_file_names_the_file_and_the_mistake(tmp_path, content, expected):
    path = tmp_path / "my_scheme.json"
    path.write_text(content if isinstance(content, str) else json.dumps(_break(content)))
    with pytest.raises(SchemeError) as error:
        load_scheme(str(path))
    message = str(error.value)
    assert isinstance(error.value, MTMError) and "\n" not in message
    assert message.startswith(f"{path}: ") and expected in message, message


def test_a_seam_along_stretches_of_two_classes_is_refused():
    data = scheme_data("B")
    classes = data["classes"]
    classes["panel"].remove("BP-P2")
    classes["hem"].append("BP-P2")
    expected = "^scheme B, seam front-princess: runs along stretches of classes hem and panel$"
    with pytest.raises(SchemeError, match=expected):
        as_scheme(data)


def test_unreadable_and_unknown_schemes(tmp_path):
    with pytest.raises(SchemeError, match=r"^scheme: no scheme 'Z' \(built in: A, B, C; or give a scheme file\)$"):
        load_scheme("Z")
    path = tmp_path / "latin1.json"
    path.write_bytes(b'{"name": "\xe9"}')
    with pytest.raises(SchemeError, match="not UTF-8"):
        load_scheme(str(path))


def test_data_not_from_a_file_names_the_scheme_and_the_element():
    data = _break(_set(_FRONT + ["boundary", 0], "XNP"))
    with pytest.raises(SchemeError) as error:
        as_scheme(data)
    assert str(error.value).startswith("scheme A, piece front: unknown landmark XNP")
    assert error.value.where == "scheme A, piece front"


def test_keys_starting_with_an_underscore_are_notes():
    data = _a()
    data["_note"] = "mine"
    data["pieces"]["front"]["_why"] = "the fold is the centre front"
    assert as_scheme(data).piece_names == ("front", "back")


def test_a_scheme_may_use_the_lines_and_landmarks_of_its_rules():
    rules = copy.deepcopy(load_line_rules())
    rules["lines"].append(dict(rules["lines"][-1], name="SNP-SP-high"))
    rules["construction"]["P9"] = dict(rules["construction"]["P1"])
    data = _a()
    data["pieces"]["front"]["lines"] = {"SP-SNP": "SNP-SP-high"}
    with pytest.raises(SchemeError, match="unknown feature line SNP-SP-high"):
        as_scheme(data)
    assert as_scheme(data, rules).piece("front").stretches[-2].line == "SNP-SP-high"
    data["pieces"]["front"]["boundary"][4] = "P9"  # FAP -> P9
    del data["pieces"]["front"]["lines"]
    with pytest.raises(SchemeError, match="unknown landmark P9"):
        as_scheme(data)
    assert "P9" in as_scheme(data, rules).piece("front").boundary


def test_allowances_by_class_from_the_defaults_the_file_and_the_run():
    from MTMWorkbench.defaults import SEAM_ALLOWANCE_BY_CLASS_MM, SEAM_ALLOWANCE_MM

    scheme = as_scheme(_break(_set(["seam_allowance"], {"side": 18})))
    assert dict(scheme.seam_allowance) == {"side": 18.0}
    assert scheme.to_dict()["seam_allowance"] == {"side": 18.0}  # round trip
    table = scheme.allowance_table()
    assert table == {**SEAM_ALLOWANCE_BY_CLASS_MM, "side": 18.0}
    assert scheme.allowance_table({"neck": 4.0})["neck"] == 4.0 and scheme.allowance_table(7.0)["side"] == 7.0
    front = load_scheme("A").piece("front")
    stretches = [stretch_name(a, b) for a, b in cycle_stretches(front.boundary)]
    own = scheme.stretch_allowances("front", stretches + ["bust.m2-SWP", "SXP-X"])
    assert own["FNP-SNP"] == SEAM_ALLOWANCE_BY_CLASS_MM["neck"] and own["SWP-SXP"] == 18.0
    assert own["bust.m2-SWP"] == 18.0  # a stretch the side dart splits off keeps the side's class
    assert own["SXP-X"] == SEAM_ALLOWANCE_MM  # no class
    assert scheme.stretch_allowances("front", ["SXP-X", "SWP-SXP"], given=8.0) == {"SXP-X": 8.0, "SWP-SXP": 8.0}
    # a princess line is a panel seam and a waist seam the hem, by either name
    assert dict(as_scheme(_break(_set(["seam_allowance"], {"princess": 10, "waist": 25}))).seam_allowance) == {
        "panel": 10.0, "hem": 25.0}
