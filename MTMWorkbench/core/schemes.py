"""Cutting schemes: which pieces the half torso is cut into, and how they sew together.

A scheme is a JSON file (``MTMWorkbench/schemes/scheme_<name>.json`` or a user's file;
``docs/schemes.md`` describes the format). :func:`load_scheme` reads and checks it and
returns a :class:`Scheme`: frozen dataclasses holding the scheme's topology only (which
landmarks bound each piece, which stretches are sewn together, which lie on the fold)
and the queries the other layers ask of it. Geometry (which feature line a stretch
follows, its length) is for the layers that have a torso model.

A *stretch* is the part of a piece's boundary between two consecutive landmarks of its
cycle, named by :func:`stretch_name` (``"SNP-SP"``: the two landmarks, sorted). Two
neighbouring pieces have the same stretch; a seam sews a run of such shared stretches.

Every mistake in a scheme is an :class:`~MTMWorkbench.errors.SchemeError`, one line
naming the file (or, for data not read from a file, the scheme and its element) and the
problem. Pure: stdlib and the landmark names of :mod:`MTMWorkbench.core.landmarks`;
never imports FreeCAD.
"""

import json
import os
from dataclasses import dataclass
from typing import Optional, Tuple

from MTMWorkbench.core.landmarks import LANDMARKS, LEVEL_ONLY
from MTMWorkbench.errors import SchemeError

#: The bundled schemes and the feature-line rules they refer to.
SCHEMES_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "schemes")
LINES_FILE = os.path.join(SCHEMES_DIR, "feature_lines.json")

#: The scheme file format this module reads (the file's ``"version"``).
VERSION = 1

#: What a stretch of a piece's boundary is, as a pattern maker says it: the centre line
#: (front or back, on the fold or a centre-back seam), the neckline, the shoulder seam,
#: the armhole, the side seam, the hem (waistline) and panel seams (princess lines,
#: side panels).
SEAM_CLASSES = ("centre", "neck", "shoulder", "armhole", "side", "hem", "panel")

#: Other names pattern makers give seam classes: a princess line is a panel seam, and
#: a bodice's waist seam its hem.
SEAM_CLASS_ALIASES = {"princess": "panel", "waist": "hem"}


def canonical_seam_class(name):
    """The :data:`SEAM_CLASSES` name of a class or of an alias of one, None if neither."""
    name = str(name).strip().lower()
    name = SEAM_CLASS_ALIASES.get(name, name)
    return name if name in SEAM_CLASSES else None


_TOP_KEYS = ("version", "name", "about", "pieces", "seams", "classes", "darts", "seam_allowance")
_PIECE_KEYS = ("boundary", "lines", "grain", "fold", "cut", "on_grain")
_SEAM_KEYS = ("name", "a", "b", "from", "to")
DEFAULT_GRAIN = (0.0, 0.0, 1.0)


def stretch_name(a, b):
    """Name of the boundary stretch between landmarks ``a`` and ``b``: ``"A-B"``, sorted."""
    return "-".join(sorted((a, b)))


def cycle_stretches(corners):
    """The (start, end) landmark pairs round a cycle of corners, the last back to the first."""
    corners = list(corners)
    return list(zip(corners, corners[1:] + corners[:1]))


@dataclass(frozen=True)
class Stretch:
    """One stretch of a piece's boundary, from landmark ``start`` to ``end`` (in the
    piece's cycle); ``line`` is the feature line its piece's ``lines`` map names for it,
    else None (the boundary follows the line through both landmarks)."""

    start: str
    end: str
    line: Optional[str] = None

    @property
    def name(self):
        return stretch_name(self.start, self.end)


@dataclass(frozen=True)
class Piece:
    """A pattern piece: the landmarks round its boundary, in order, and its cutting data.

    Attributes
    ----------
    name : str
    boundary : tuple of str
        The landmark cycle round the piece (the last joins the first).
    stretches : tuple of Stretch
        One per consecutive pair of ``boundary``, stretch k from corner k to corner k+1.
    grain : (float, float, float)
        The straight grain's direction on the body.
    fold : (str, str) or None
        The stretch laid on the fold of the fabric (centre front or back), by its corners.
    cut : int
        How many times the piece is cut from fabric (1 on the fold, else 2: left and right).
    on_grain : tuple of (str, str)
        Stretches that hang on the grain: straight and parallel to the fold on the pattern
        (a side seam), the darts taking up the turn. Where a dart's mouth splits one, its
        longer part.
    """

    name: str
    boundary: Tuple[str, ...]
    stretches: Tuple[Stretch, ...]
    grain: Tuple[float, float, float] = DEFAULT_GRAIN
    fold: Optional[Tuple[str, str]] = None
    cut: int = 2
    on_grain: Tuple[Tuple[str, str], ...] = ()

    @property
    def stretch_names(self):
        return tuple(s.name for s in self.stretches)

    @property
    def fold_stretch(self):
        """The name of the stretch on the fold, or None (whether the piece has that stretch
        is checked where the fold is laid out)."""
        return stretch_name(*self.fold) if self.fold else None


@dataclass(frozen=True)
class SeamSide:
    """One piece's side of a seam: the corners from the seam's start to its end, the way
    round the piece along the stretches both pieces have."""

    piece: str
    path: Tuple[str, ...]

    @property
    def stretches(self):
        """The stretch names along the side, from the seam's start to its end."""
        return tuple(stretch_name(a, b) for a, b in zip(self.path, self.path[1:]))


@dataclass(frozen=True)
class Seam:
    """Two pieces sewn together from landmark ``start`` to ``end``: stretch k of
    ``sides[0]`` is sewn to stretch k of ``sides[1]`` (the same stretch of the torso)."""

    name: str
    start: str
    end: str
    sides: Tuple[SeamSide, SeamSide]
    seam_class: Optional[str] = None

    @property
    def a(self):
        return self.sides[0].piece

    @property
    def b(self):
        return self.sides[1].piece

    def side(self, piece_name):
        """This seam's side on a piece; KeyError if the seam does not touch it."""
        for side in self.sides:
            if side.piece == piece_name:
                return side
        raise KeyError(f"seam {self.name} does not touch piece {piece_name}")


@dataclass(frozen=True)
class Fold:
    """A stretch of a piece laid on the fold of the fabric (the piece is cut once, whole)."""

    piece: str
    stretch: Stretch


#: What a dart's corners are called on its piece: the mouth on the edge where the cut
#: starts (``.m1``), its twin across the opened dart (``.m2``) and the apex (``.apex``).
DART_CORNERS = (".m1", ".apex", ".m2")
_DART_KEYS = ("name", "piece", "edge", "apex", "mouth", "short_mm", "about")


@dataclass(frozen=True)
class Dart:
    """A dart: a cut from a point of one of its piece's boundary stretches (the mouth) to
    an apex inside the piece, opened by the flattening.

    Attributes
    ----------
    name : str
        Unique in the scheme (``"bust"``); its corners on the piece are
        ``name + ".m1"``, ``".apex"``, ``".m2"`` (:data:`DART_CORNERS`).
    piece : str
    edge : (str, str)
        The stretch the mouth lies on, by its corners.
    apex : str
        The landmark the dart points to.
    mouth : float or None
        Where the mouth lies on the edge, as a fraction of its length from ``edge[0]``;
        None: the edge's point nearest the apex.
    short_mm : float
        The cut stops this far short of the apex (a dart ends before the bust point).
    """

    name: str
    piece: str
    edge: Tuple[str, str]
    apex: str
    mouth: Optional[float] = None
    short_mm: float = 0.0

    @property
    def corners(self):
        return tuple(self.name + suffix for suffix in DART_CORNERS)

    @property
    def edge_name(self):
        return stretch_name(*self.edge)


def dart_corner(name):
    """Is ``name`` one of a dart's corners (not a landmark)?"""
    return any(name.endswith(suffix) for suffix in DART_CORNERS) and name not in LANDMARKS


@dataclass(frozen=True)
class Scheme:
    """A cutting scheme, checked (see :func:`load_scheme`).

    Attributes
    ----------
    name : str
        The scheme's name (``"A"``), used in reports, labels and folder names.
    description : str
        The file's ``about`` text.
    pieces : tuple of Piece
        In the file's order (the order of reports and layouts).
    seams : tuple of Seam
    classes : tuple of (class, tuple of stretch names)
        The :data:`SEAM_CLASSES` of stretches, as the file groups them (may name stretches
        no piece has, e.g. in a scheme derived from another; see :meth:`stretch_class`).
    darts : tuple of Dart
        In the file's order.
    seam_allowance : tuple of (class, mm)
        The file's own seam allowance per seam class, over
        :data:`MTMWorkbench.defaults.SEAM_ALLOWANCE_BY_CLASS_MM` (see :meth:`allowance_table`).
    version : int
        The file format's version (:data:`VERSION`).
    path : str or None
        The file the scheme was read from.
    """

    name: str
    description: str
    pieces: Tuple[Piece, ...]
    seams: Tuple[Seam, ...] = ()
    classes: Tuple[Tuple[str, Tuple[str, ...]], ...] = ()
    darts: Tuple = ()
    seam_allowance: Tuple[Tuple[str, float], ...] = ()
    version: int = VERSION
    path: Optional[str] = None

    @property
    def source(self):
        """What finds this scheme again with :func:`load_scheme`: a built-in scheme's name,
        else the file it was read from (None for data not read from a file)."""
        if self.path is None:
            return None
        builtin = os.path.join(SCHEMES_DIR, f"scheme_{self.name}.json")
        if os.path.isfile(builtin) and os.path.samefile(self.path, builtin):
            return self.name
        return os.path.abspath(self.path)

    @property
    def piece_names(self):
        return tuple(p.name for p in self.pieces)

    def piece(self, name):
        """The piece called ``name``; KeyError if the scheme has none."""
        for piece in self.pieces:
            if piece.name == name:
                return piece
        raise KeyError(f"scheme {self.name} has no piece {name!r}")

    @property
    def folds(self):
        """The pieces' stretches on the fold, in the pieces' order."""
        return tuple(Fold(p.name, Stretch(*p.fold)) for p in self.pieces if p.fold)

    def seams_of(self, piece_name):
        """The seams with a side on this piece, in the scheme's order."""
        return tuple(s for s in self.seams if piece_name in (s.a, s.b))

    def seam_corners(self, piece_name):
        """The piece's corners that lie on one of its seams (where notches go)."""
        return {corner for seam in self.seams_of(piece_name) for corner in seam.side(piece_name).path}

    def darts_of(self, piece_name):
        """The darts cut into this piece, in the scheme's order."""
        return tuple(d for d in self.darts if d.piece == piece_name)

    def allowance_table(self, given=None):
        """Seam class -> allowance, mm: the defaults, then the scheme file's, then ``given``
        (a class -> mm dict, or one number for every class)."""
        from MTMWorkbench.defaults import SEAM_ALLOWANCE_BY_CLASS_MM

        if given is not None and not isinstance(given, dict):
            return {c: float(given) for c in SEAM_CLASSES}
        return {**SEAM_ALLOWANCE_BY_CLASS_MM, **dict(self.seam_allowance), **(given or {})}

    def stretch_allowances(self, piece_name, stretches, given=None):
        """Stretch name -> allowance, mm, for the stretches of one piece: by each stretch's
        class (a stretch a dart splits takes the class of the stretch the dart sits on);
        a stretch of no class gets ``given`` where it is one number, else
        :data:`MTMWorkbench.defaults.SEAM_ALLOWANCE_MM`."""
        from MTMWorkbench.defaults import SEAM_ALLOWANCE_MM

        table = self.allowance_table(given)
        unclassed = float(given) if given is not None and not isinstance(given, dict) else SEAM_ALLOWANCE_MM
        split = {}
        for dart in self.darts_of(piece_name):
            m1, _, m2 = dart.corners
            for corner in (m1, m2):
                split[corner] = stretch_name(*dart.edge)
        result = {}
        for name in stretches:
            seam_class = self.stretch_class(name)
            if seam_class is None:
                ends = [split.get(corner) for corner in name.split("-")]
                seam_class = next((self.stretch_class(e) for e in ends if e is not None), None)
            result[name] = table.get(seam_class, unclassed)
        return result

    def stretch_class(self, stretch):
        """The seam class (:data:`SEAM_CLASSES`) of a stretch name, or None if unclassed."""
        for seam_class, stretches in self.classes:
            if stretch in stretches:
                return seam_class
        return None

    def content_key(self):
        """The scheme's data as one string: equal for equal schemes (a computation made
        ahead is found again by it, see :mod:`MTMWorkbench.cad.precomputed`)."""
        return json.dumps(self.to_dict(), sort_keys=True)

    def to_dict(self):
        """The scheme as the JSON data of a version-1 scheme file."""
        pieces = {}
        for piece in self.pieces:
            spec = {"boundary": list(piece.boundary), "grain": list(piece.grain)}
            if piece.fold:
                spec["fold"] = list(piece.fold)
            if piece.on_grain:
                spec["on_grain"] = [list(pair) for pair in piece.on_grain]
            spec["cut"] = piece.cut
            lines = {f"{s.start}-{s.end}": s.line for s in piece.stretches if s.line}
            if lines:
                spec["lines"] = lines
            pieces[piece.name] = spec
        data = {"version": self.version, "name": self.name}
        if self.description:
            data["about"] = self.description
        data["pieces"] = pieces
        data["seams"] = [{"name": s.name, "a": s.a, "b": s.b, "from": s.start, "to": s.end} for s in self.seams]
        if self.classes:
            data["classes"] = {c: list(stretches) for c, stretches in self.classes}
        if self.seam_allowance:
            data["seam_allowance"] = dict(self.seam_allowance)
        if self.darts:
            data["darts"] = [dict({"name": d.name, "piece": d.piece, "edge": list(d.edge), "apex": d.apex},
                                  **({"mouth": d.mouth} if d.mouth is not None else {}),
                                  **({"short_mm": d.short_mm} if d.short_mm else {})) for d in self.darts]
        return data

    @classmethod
    def from_dict(cls, data, path=None, rules=None):
        """Check scheme data (a scheme file's JSON) and build the Scheme.

        ``path`` is the file it was read from (named in errors); ``rules`` the feature-line
        rules (a dict as :func:`load_line_rules` returns, default the bundled file) whose
        line names and construction landmarks a scheme may use. Keys starting with ``_``
        are ignored (notes, tools' own data). Raises SchemeError.
        """
        return _Checker(path, rules).scheme(data)


# --- files -----------------------------------------------------------------------------------

def list_schemes():
    """Names of the built-in schemes."""
    return sorted(f[7:-5] for f in os.listdir(SCHEMES_DIR) if f.startswith("scheme_") and f.endswith(".json"))


def scheme_path(name):
    """Path of a built-in scheme (``A``, ``B`` ...) or the given file."""
    name = os.fspath(name)
    if os.path.isfile(name):
        return name
    path = os.path.join(SCHEMES_DIR, f"scheme_{name}.json")
    if not os.path.isfile(path):
        built_in = ", ".join(list_schemes())
        raise SchemeError("scheme", f"no scheme {name!r} (built in: {built_in}; or give a scheme file)")
    return path


#: The built-in schemes, what ``--scheme all`` runs.
ALL_SCHEMES = ("A", "B", "C")


def scheme_names(choice):
    """``"all"`` -> A, B, C; ``"A,B"`` -> A, B; a scheme file stays as it is."""
    if choice in (None, "", "all"):
        return list(ALL_SCHEMES)
    if isinstance(choice, str):
        return [c.strip() for c in choice.split(",") if c.strip()]
    return list(choice)


def load_scheme(name_or_path, rules=None):
    """Read and check a scheme: a built-in name (``"A"``) or a scheme file.

    A file without ``"version"`` (written before scheme files had one) is read as
    version 1, the format it was written in: a user's old file keeps working, and the key
    matters once there is a version 2. Any other version is refused. ``rules``: as for
    :meth:`Scheme.from_dict`.

    Raises
    ------
    SchemeError
        One line naming the file and the problem: no such scheme, unreadable or not JSON,
        an unknown version, a missing name, pieces or boundary, an unknown key, landmark,
        feature line or seam class, a seam naming a piece or a corner it does not have or
        running along a stretch its two pieces do not share, a stretch bounding more than
        two pieces or sewn by two seams, darts.
    """
    path = scheme_path(name_or_path)
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except OSError as exc:
        raise SchemeError(path, f"cannot read the scheme file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise SchemeError(path, "not a scheme file: not UTF-8 text") from None
    except ValueError as exc:
        raise SchemeError(path, f"not JSON: {exc}") from None
    return Scheme.from_dict(data, path=path, rules=rules)


def scheme_data(name_or_path, rules=None):
    """The checked scheme as plain JSON data (a dict, :meth:`Scheme.to_dict`) to edit and
    pass on or write out as a new scheme file; ``"_path"`` names the file it was read from."""
    scheme = load_scheme(name_or_path, rules)
    return dict(scheme.to_dict(), _path=scheme.path)


def as_scheme(scheme, rules=None):
    """A Scheme from a Scheme, a built-in name or file path, or scheme data (a dict)."""
    if isinstance(scheme, Scheme):
        return scheme
    if isinstance(scheme, dict):
        return Scheme.from_dict(scheme, rules=rules)
    return load_scheme(scheme, rules)


def load_line_rules(path=LINES_FILE):
    """The feature-line rules (``feature_lines.json``): landmark constructions and lines."""
    with open(path) as handle:
        return json.load(handle)


def scheme_vocabulary(rules=None):
    """(landmark names, feature line names) a scheme may use with these line rules."""
    rules = load_line_rules() if rules is None else rules
    landmarks = [name for name in LANDMARKS if name not in LEVEL_ONLY]
    for key, rule in rules.get("construction", {}).items():
        for name in rule.get("snap", []) if rule.get("rule") == "snap" else [key]:
            if name not in landmarks:
                landmarks.append(name)
    return tuple(landmarks), tuple(rule["name"] for rule in rules.get("lines", []))


# --- checking --------------------------------------------------------------------------------

def _seam_path(cycle, start, end, shared):
    """Corners from ``start`` to ``end`` round a cycle, the way along shared stretches
    (forward first), or None."""
    n = len(cycle)
    for step in (1, -1):
        path = [start]
        i = cycle.index(start)
        while cycle[i] != end:
            i = (i + step) % n
            path.append(cycle[i])
        if all(stretch_name(a, b) in shared for a, b in zip(path, path[1:])):
            return tuple(path)
    return None


def _listed(names):
    return ", ".join(names) or "none"


class _Checker:
    """Checks scheme data, naming the file (or the scheme and element) in each error."""

    def __init__(self, path, rules):
        self.path = path
        self.landmarks, self.lines = scheme_vocabulary(rules)
        self.name = None

    def fail(self, element, problem):
        context = ", ".join(c for c in (f"scheme {self.name}" if self.name else None, element) if c)
        if self.path:
            raise SchemeError(self.path, f"{context}: {problem}" if context else problem)
        raise SchemeError(context or "scheme", problem)

    def keys(self, element, data, known):
        unknown = [k for k in data if k not in known and not str(k).startswith("_")]
        if unknown:
            self.fail(element, f"unknown key {unknown[0]!r} (known: {_listed(known)}; "
                      "keys starting with _ are ignored)")

    def landmark(self, element, name, what="landmark"):
        if not isinstance(name, str) or name not in self.landmarks:
            self.fail(element, f"unknown {what} {name} (known: {_listed(self.landmarks)})")
        return name

    def scheme(self, data):
        if not isinstance(data, dict):
            self.fail(None, "a scheme is one JSON object ({\"name\": ..., \"pieces\": ...}), "
                      f"not {type(data).__name__}")
        version = data.get("version", VERSION)
        if type(version) is not int or version != VERSION:
            self.fail(None, f"unknown scheme version {version!r} (this MTM Workbench reads version {VERSION})")
        for key in ("name", "pieces"):
            if key not in data:
                self.fail(None, f"scheme has no {key!r}")
        if not isinstance(data["name"], str) or not data["name"].strip():
            self.fail(None, "the scheme's 'name' must be a non-empty string")
        self.name = data["name"]
        self.keys(None, data, _TOP_KEYS)
        about = data.get("about", "")
        if not isinstance(about, str):
            self.fail(None, "'about' must be a string")
        if not isinstance(data["pieces"], dict) or not data["pieces"]:
            self.fail(None, "'pieces' must be an object of pieces by name, at least one")
        pieces = tuple(self.piece(name, spec) for name, spec in data["pieces"].items())
        self.shared_at_most_twice(pieces)
        classes = self.classes(data.get("classes", {}))
        seams = self.seams(data.get("seams", []), {p.name: p for p in pieces}, dict(
            (stretch, seam_class) for seam_class, stretches in classes for stretch in stretches))
        darts = self.darts(data.get("darts", []), {p.name: p for p in pieces})
        allowance = self.seam_allowance(data.get("seam_allowance", {}))
        return Scheme(name=self.name, description=about, pieces=pieces, seams=seams, classes=classes,
                      darts=darts, seam_allowance=allowance, version=VERSION, path=self.path)

    def seam_allowance(self, table):
        if not isinstance(table, dict):
            self.fail(None, "'seam_allowance' must map seam classes to millimetres ({\"neck\": 6})")
        for seam_class, mm in table.items():
            if canonical_seam_class(seam_class) is None:
                self.fail("seam_allowance", f"unknown seam class {seam_class!r} (known: {_listed(SEAM_CLASSES)})")
            if isinstance(mm, bool) or not isinstance(mm, (int, float)) or not (mm >= 0 and mm < 1e3):
                self.fail("seam_allowance", f"{seam_class}: {json.dumps(mm)} is not a length in mm (0 or more)")
        return tuple((canonical_seam_class(c), float(mm)) for c, mm in table.items())

    def darts(self, darts, pieces):
        if not isinstance(darts, list):
            self.fail(None, "'darts' must be a list of darts")
        found, seen = [], set()
        for i, spec in enumerate(darts):
            element = f"dart {spec.get('name', i) if isinstance(spec, dict) else i}"
            if not isinstance(spec, dict):
                self.fail(element, "a dart is a JSON object with 'name', 'piece', 'edge' and 'apex'")
            self.keys(element, spec, _DART_KEYS)
            for key in ("name", "piece", "edge", "apex"):
                if key not in spec:
                    self.fail(element, f"no {key!r}")
            name = spec["name"]
            if not isinstance(name, str) or not name.strip() or name in seen or name in LANDMARKS or "." in name:
                self.fail(element, "'name' must be a new name, not a landmark, without '.'")
            seen.add(name)
            piece = pieces.get(spec["piece"])
            if piece is None:
                self.fail(element, f"'piece' {spec['piece']!r} is not a piece of the scheme")
            edge = spec["edge"]
            if (not isinstance(edge, list) or len(edge) != 2
                    or stretch_name(*map(str, edge)) not in piece.stretch_names):
                self.fail(element, f"'edge' must be two neighbouring corners of piece {piece.name} "
                          f"({'-'.join(piece.boundary)}), got {json.dumps(edge)}")
            if piece.fold_stretch == stretch_name(*edge):
                self.fail(element, "a dart cannot start on the fold")
            if stretch_name(*edge) in {d.edge_name for d in found if d.piece == piece.name}:
                self.fail(element, f"one dart per stretch: {stretch_name(*edge)} has one")
            self.landmark(element, spec["apex"], "apex")
            mouth = spec.get("mouth")
            if mouth is not None and (type(mouth) not in (int, float) or not 0.0 < mouth < 1.0):
                self.fail(element, f"'mouth' must be a fraction of the edge between 0 and 1, got {json.dumps(mouth)}")
            short = spec.get("short_mm", 0.0)
            if type(short) not in (int, float) or not 0.0 <= short < 1e4:
                self.fail(element, f"'short_mm' must be a length in mm, 0 or more, got {json.dumps(short)}")
            found.append(Dart(name=name, piece=piece.name, edge=(str(edge[0]), str(edge[1])), apex=spec["apex"],
                              mouth=None if mouth is None else float(mouth), short_mm=float(short)))
        return tuple(found)

    def piece(self, name, spec):
        element = f"piece {name}"
        if not isinstance(spec, dict):
            self.fail(element, "a piece is a JSON object with a 'boundary'")
        self.keys(element, spec, _PIECE_KEYS)
        if "boundary" not in spec:
            self.fail(element, "no 'boundary' (the landmarks round the piece, in order)")
        cycle = spec["boundary"]
        if not isinstance(cycle, list) or len(cycle) < 2:
            self.fail(element, "a piece needs at least two landmarks round its boundary")
        for corner in cycle:
            self.landmark(element, corner)
        repeated = [c for i, c in enumerate(cycle) if c in cycle[:i]]
        if repeated:
            self.fail(element, f"the landmark {repeated[0]} is twice in its boundary")
        stretches = self.stretches(element, cycle, spec.get("lines", {}))
        grain = spec.get("grain", DEFAULT_GRAIN)
        if (not isinstance(grain, (list, tuple)) or len(grain) != 3
                or not all(type(g) in (int, float) and abs(g) < float("inf") for g in grain) or not any(grain)):
            self.fail(element, f"'grain' must be three numbers [x, y, z], not all zero, got {json.dumps(grain)}")
        fold = spec.get("fold")
        if fold is not None:
            if not isinstance(fold, list) or len(fold) != 2:
                self.fail(element, "'fold' must be the two landmarks of the stretch on the fold")
            for corner in fold:
                self.landmark(element, corner, "fold landmark")
            fold = tuple(fold)
        cut = spec.get("cut", 1 if fold else 2)
        if type(cut) is not int or cut < 1:
            self.fail(element, f"'cut' must be a whole number of pieces cut, 1 or more, got {json.dumps(cut)}")
        on_grain = spec.get("on_grain", [])
        if not isinstance(on_grain, list):
            self.fail(element, "'on_grain' must be a list of stretches, each its two landmarks")
        if on_grain and fold is None:
            self.fail(element, "'on_grain' stretches hang parallel to the fold: the piece needs a 'fold'")
        named = {frozenset((s.start, s.end)) for s in stretches}
        for pair in on_grain:
            if not isinstance(pair, list) or len(pair) != 2 or frozenset(pair) not in named:
                self.fail(element, f"'on_grain': {json.dumps(pair)} is not a stretch of its boundary")
            if frozenset(pair) == frozenset(fold):
                self.fail(element, "'on_grain': the fold itself is on the grain already")
        return Piece(name=name, boundary=tuple(cycle), stretches=stretches,
                     grain=tuple(float(g) for g in grain), fold=fold, cut=cut,
                     on_grain=tuple(tuple(pair) for pair in on_grain))

    def stretches(self, element, cycle, lines):
        if not isinstance(lines, dict):
            self.fail(element, "'lines' must map stretches (\"SXP-SP\") to feature line names")
        pairs = cycle_stretches(cycle)
        named = {f"{a}-{b}" for a, b in pairs} | {f"{b}-{a}" for a, b in pairs}
        for key, line in lines.items():
            if key not in named:
                self.fail(element, f"'lines' names {key}, not a stretch of its boundary ({'-'.join(cycle)})")
            if line not in self.lines:
                self.fail(element, f"unknown feature line {line} for {key} (known: {_listed(self.lines)})")
        # directional first: a two-landmark cycle takes two lines
        return tuple(Stretch(a, b, lines.get(f"{a}-{b}", lines.get(f"{b}-{a}"))) for a, b in pairs)

    def shared_at_most_twice(self, pieces):
        users = {}
        for piece in pieces:
            for stretch in piece.stretches:
                users.setdefault((stretch.name, stretch.line), []).append(piece.name)
        for (stretch, _), names in users.items():
            if len(names) > 2:
                self.fail(f"stretch {stretch}", f"bounds {len(names)} pieces ({', '.join(names)}); "
                          "a stretch separates two pieces at most")

    def seams(self, seams, pieces, class_of):
        if not isinstance(seams, list):
            self.fail(None, "'seams' must be a list of seams")
        result, sewn = [], {}
        for i, seam in enumerate(seams):
            element = f"seam {seam.get('name', i + 1) if isinstance(seam, dict) else i + 1}"
            if not isinstance(seam, dict):
                self.fail(element, "a seam is a JSON object with name, a, b, from and to")
            self.keys(element, seam, _SEAM_KEYS)
            for key in _SEAM_KEYS:
                if key not in seam:
                    self.fail(element, f"no {key!r} (a seam has {', '.join(_SEAM_KEYS)})")
            if any(s.name == seam["name"] for s in result):
                self.fail(element, "two seams have this name")
            a, b, start, end = seam["a"], seam["b"], seam["from"], seam["to"]
            for side in (a, b):
                if side not in pieces:
                    self.fail(element, f"no piece {side!r} (pieces: {_listed(list(pieces))})")
            if a == b:
                self.fail(element, f"sews piece {a} to itself")
            for corner in (start, end):
                self.landmark(element, corner)
            if start == end:
                self.fail(element, f"runs from {start} to {start}")
            for side in (a, b):
                cycle = pieces[side].boundary
                for corner in (start, end):
                    if corner not in cycle:
                        self.fail(element, f"{corner} is not a corner of piece {side} "
                                  f"(its corners: {', '.join(cycle)})")
            shared = set(pieces[a].stretch_names) & set(pieces[b].stretch_names)
            sides = tuple(SeamSide(side, _seam_path(pieces[side].boundary, start, end, shared)) for side in (a, b))
            if any(side.path is None for side in sides):
                self.fail(element, f"{start} to {end} is not a run of stretches that pieces {a} and {b} share "
                          f"(shared: {_listed(sorted(shared))})")
            for stretch in sides[0].stretches:
                if stretch in sewn:
                    self.fail(element, f"sews the stretch {stretch}, which seam {sewn[stretch]} sews")
                sewn[stretch] = seam["name"]
            found = sorted({class_of[s] for s in sides[0].stretches if s in class_of})
            if len(found) > 1:
                self.fail(element, f"runs along stretches of classes {' and '.join(found)}")
            result.append(Seam(seam["name"], start, end, sides, found[0] if found else None))
        return tuple(result)

    def classes(self, classes):
        if not isinstance(classes, dict):
            self.fail(None, "'classes' must map seam classes to lists of stretches (\"SNP-SP\")")
        result, seen = [], {}
        for seam_class, stretches in classes.items():
            if seam_class not in SEAM_CLASSES:
                self.fail(None, f"unknown seam class {seam_class!r} (known: {_listed(SEAM_CLASSES)})")
            if not isinstance(stretches, list):
                self.fail(f"class {seam_class}", "must list stretches (\"SNP-SP\")")
            names = []
            for stretch in stretches:
                ends = stretch.split("-") if isinstance(stretch, str) else []
                if len(ends) != 2:
                    self.fail(f"class {seam_class}",
                              f"{json.dumps(stretch)} is not a stretch (two landmarks: \"SNP-SP\")")
                for corner in ends:
                    self.landmark(f"class {seam_class}", corner)
                name = stretch_name(*ends)
                if name in seen:
                    self.fail(f"class {seam_class}", f"the stretch {name} is in class {seen[name]} too")
                seen[name] = seam_class
                names.append(name)
            result.append((seam_class, tuple(names)))
        return tuple(result)
