"""The parametric "Pattern pieces" object: a cutting scheme applied to the torso.

One parent object (the scheme, all pieces as a compound) with one coloured child per
piece. The parent hangs off the Landmarks object, so moving a landmark, editing the
sections or choosing another scheme recomputes the pieces.
"""

import json

from MTMWorkbench.cad.body_container import place_like
from MTMWorkbench.cad.feature_lines import load_line_rules
from MTMWorkbench.cad.pieces import build_pieces, seam_lengths, surface_area
from MTMWorkbench.cad.proxies import StatelessProxy, property_adder, restoring
from MTMWorkbench.cad.view_providers import attach_icon, has_view_provider
from MTMWorkbench.cad.torso_model import document_torso_model
from MTMWorkbench.core.ease import EASE_NAMES
from MTMWorkbench.core.schemes import LINES_FILE, list_schemes, load_scheme
from MTMWorkbench.defaults import EASE_MM
from MTMWorkbench.errors import MTMError

#: Ease name -> the Pattern pieces property holding it (mm, group "Ease").
EASE_PROPERTIES = {name: "Ease" + "".join(part.title() for part in name.split("_")) for name in EASE_NAMES}

#: Piece colours, cycled (pattern makers' pastel card).
PALETTE = [(0.95, 0.62, 0.55), (0.55, 0.75, 0.95), (0.6, 0.88, 0.6), (0.98, 0.85, 0.45),
           (0.8, 0.65, 0.95), (0.5, 0.88, 0.85), (0.95, 0.7, 0.85), (0.75, 0.75, 0.55)]


#: The Scheme enumeration's last choice: the scheme is the file named in SchemeFile.
FROM_FILE = "Scheme file"
SCHEME_FILE_DOC = f"The scheme file (.json, docs/schemes.md) when Scheme is '{FROM_FILE}'"


def scheme_choices():
    """What the Scheme property offers: the built-in schemes, then :data:`FROM_FILE`."""
    return list_schemes() + [FROM_FILE]


def scheme_source(parent):
    """The built-in scheme's name or the scheme file a Pattern pieces object names."""
    if parent.Scheme == FROM_FILE:
        if not parent.SchemeFile:
            raise MTMError(parent.Label, "Scheme is 'Scheme file' but SchemeFile names no file")
        return parent.SchemeFile
    return parent.Scheme or "A"


def scheme_of(parent):
    """The Scheme a Pattern pieces object names, checked against its Landmarks' line rules."""
    landmarks = getattr(parent, "Landmarks", None)
    rules = load_line_rules(landmarks.RulesFile or LINES_FILE) if landmarks is not None else None
    return load_scheme(scheme_source(parent), rules)


def set_scheme(parent, scheme):
    """Point a Pattern pieces object at ``scheme``: a built-in scheme's name or a scheme file."""
    scheme = str(scheme)
    if scheme in list_schemes():
        parent.Scheme = scheme
    else:
        parent.SchemeFile = scheme
        parent.Scheme = FROM_FILE


class PatternPieces(StatelessProxy):
    """Proxy of the Part::FeaturePython "Pattern pieces"."""

    EDIT_COMMAND = "MTM_ChangeScheme"  # a double-click: the scheme chooser again

    ICON = "ApplyScheme.svg"

    def view_style(self, obj):
        return {"Visibility": False}  # its children show the pieces

    @staticmethod
    def setup_properties(obj, ease=None):
        add = property_adder(obj)
        add("App::PropertyLink", "Landmarks", "Scheme", "Landmarks object of the torso")
        _scheme_property(obj)
        add("App::PropertyFile", "SchemeFile", "Scheme", SCHEME_FILE_DOC)
        # a name, not a link: the group links the children, which link this object
        add("App::PropertyString", "PiecesGroup", "Scheme", "Name of the group holding one child per piece")
        obj.setEditorMode("PiecesGroup", 2)
        obj.setPropertyStatus("PiecesGroup", "Output")  # naming the group is no reason to recompute
        add("App::PropertyStringList", "PieceNames", "Result", "Piece names, in the scheme's order", read_only=True)
        add("App::PropertyFloatList", "PieceAreas", "Result", "Piece surface areas (mm^2)", read_only=True)
        add("App::PropertyString", "SeamsJson", "Result", "Seam lengths on both sides (JSON)", read_only=True)
        ease = EASE_MM if ease is None else ease
        for name, prop in EASE_PROPERTIES.items():
            add("App::PropertyLength", prop, "Ease",
                f"Wearing ease added to the whole body's {name.replace('_', ' ')} before flattening (mm; "
                "docs/ease.md)", float(ease.get(name, 0.0)))
            obj.setPropertyStatus(prop, "Output")  # the pieces do not change: only their flattenings

    def onDocumentRestored(self, obj):
        # A document saved before ease existed was flattened without: it keeps none.
        self.setup_properties(obj, ease={})
        if not has_view_provider(obj):
            self.attach_view(obj)

    def onChanged(self, obj, prop):
        # Another scheme has other pieces: one child per piece of the new scheme (children
        # of pieces both schemes have are kept, so links to them survive).
        choosing = prop == "Scheme" or (prop == "SchemeFile" and getattr(obj, "Scheme", "") == FROM_FILE)
        if choosing and not restoring(obj) and not getattr(self, "_migrating", False) and _group(obj) is not None:
            _sync_children(obj, list(scheme_of(obj).piece_names))
        if prop in EASE_PROPERTIES.values() and not restoring(obj):
            from MTMWorkbench.cad.flat_piece import FlatPiece

            for dependent in obj.InListRecursive:  # their flattenings, not the pieces, change
                if isinstance(getattr(dependent, "Proxy", None), FlatPiece):
                    dependent.touch()

    def execute(self, obj):
        if obj.Landmarks is None:
            raise MTMError(obj.Label, "no Landmarks linked")
        scheme = scheme_of(obj)
        self.store(obj, build_pieces(document_torso_model(obj.Landmarks), scheme), scheme)

    @staticmethod
    def store(obj, pieces, scheme, areas=None):
        """Set the results from pieces already built (:func:`build_pieces`) for ``scheme``;
        ``areas`` (mm^2, the pieces' order), when known, save measuring them again."""
        import Part

        obj.Shape = Part.makeCompound([p["face"] for p in pieces.values()])
        obj.PieceNames = list(pieces)
        obj.PieceAreas = list(areas) if areas is not None else [surface_area(p["face"]) for p in pieces.values()]
        obj.SeamsJson = json.dumps(seam_lengths(pieces, scheme))
        for child in obj.InList:
            if isinstance(getattr(child, "Proxy", None), TorsoPiece):
                child.touch()


class TorsoPiece(StatelessProxy):
    """Proxy of one piece cut from the torso surface: a face of its parent's compound, by
    name (the flat pattern piece is :class:`MTMWorkbench.pattern.types.PatternPiece`)."""

    ICON = "ApplyScheme.svg"

    def view_style(self, obj):
        names = list(obj.Pieces.PieceNames) if obj.Pieces is not None else []
        return piece_style(names.index(obj.PieceName) if obj.PieceName in names else 0)

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)
        add("App::PropertyLink", "Pieces", "Piece", "The Pattern pieces object this piece belongs to")
        add("App::PropertyString", "PieceName", "Piece", "Name of the piece in the scheme")
        add("App::PropertyArea", "SurfaceArea", "Piece", "Area of the piece on the torso", read_only=True)

    def execute(self, obj):
        names = list(obj.Pieces.PieceNames)
        if obj.PieceName not in names:
            raise MTMError(obj.Label, f"the scheme has no piece {obj.PieceName!r} any more")
        index = names.index(obj.PieceName)
        obj.Shape = obj.Pieces.Shape.Faces[index].copy()
        obj.SurfaceArea = obj.Pieces.PieceAreas[index]


#: Documents saved before the rename store their piece proxies under this name.
PatternPiece = TorsoPiece


def _scheme_property(obj):
    """Scheme as an enumeration of :func:`scheme_choices`; a document saved when it was free
    text (a name or a file) keeps its scheme (a file moves to SchemeFile)."""
    proxy = getattr(obj, "Proxy", None)
    if proxy is not None:
        proxy._migrating = True  # the pieces stay as they are: the scheme does not change
    try:
        if "Scheme" in obj.PropertiesList and obj.getTypeIdOfProperty("Scheme") == "App::PropertyEnumeration":
            chosen = obj.Scheme
            obj.Scheme = scheme_choices()  # this version's built-in schemes
            obj.Scheme = chosen if chosen in scheme_choices() else FROM_FILE
            return
        old = getattr(obj, "Scheme", "") or "A"
        if "Scheme" in obj.PropertiesList:
            obj.removeProperty("Scheme")
        obj.addProperty("App::PropertyEnumeration", "Scheme", "Scheme",
                        f"Cutting scheme: a built-in one, or '{FROM_FILE}' for the file SchemeFile names")
        obj.Scheme = scheme_choices()
        if old in list_schemes():
            obj.Scheme = old
        else:
            if "SchemeFile" not in obj.PropertiesList:
                obj.addProperty("App::PropertyFile", "SchemeFile", "Scheme", SCHEME_FILE_DOC)
            obj.SchemeFile = old
            obj.Scheme = FROM_FILE
    finally:
        if proxy is not None:
            proxy._migrating = False


def ease_of(parent):
    """The wearing ease a Pattern pieces object holds: name -> mm."""
    return {name: float(getattr(parent, prop, 0.0)) for name, prop in EASE_PROPERTIES.items()}


def set_ease(parent, ease):
    """Set a Pattern pieces object's ease (name -> mm; names left out get 0)."""
    for name, prop in EASE_PROPERTIES.items():
        setattr(parent, prop, float(ease.get(name, 0.0)))


def piece_style(index):
    """View style of the scheme's ``index``-th piece: a colour of its own."""
    return {"ShapeColor": PALETTE[index % len(PALETTE)], "LineWidth": 2.0}


def _group(parent):
    name = getattr(parent, "PiecesGroup", "")
    return parent.Document.getObject(name) if name and parent.Document else None


def piece_children(parent):
    """The child objects of a Pattern pieces object, in its group's order."""
    group = _group(parent)
    return [o for o in (group.Group if group else []) if getattr(o, "Pieces", None) == parent]


def _sync_children(parent, names):
    """Make the parent's children exactly one per name, in order; returns them."""
    doc, group = parent.Document, _group(parent)
    existing = {c.PieceName: c for c in piece_children(parent)}
    for name, child in existing.items():
        if name not in names:
            _remove_with_dependents(child)
    children = []
    for i, name in enumerate(names):
        child = existing.get(name)
        if child is None:
            child = place_like(doc.addObject("Part::FeaturePython", "Piece"), parent)
            TorsoPiece(child)
            child.Pieces = parent
            child.PieceName = name
            child.Label = name
            attach_icon(child, TorsoPiece.ICON, **piece_style(i))
        children.append(child)
    group.Group = children
    name = scheme_of(parent).name
    group.Label = f"Pieces {name}"
    parent.Label = f"Pattern pieces {name}"
    return children


def _remove_with_dependents(piece):
    """Remove a piece the new scheme does not have, and what was made of it (its meshes,
    their flat pieces and sketches, each made of one source): left behind they could only fail."""
    from MTMWorkbench.cad.flat_piece import FlatPiece
    from MTMWorkbench.cad.piece_mesh import PieceMesh

    made_of = [o for o in piece.InListRecursive
               if isinstance(getattr(o, "Proxy", None), (PieceMesh, FlatPiece)) or o.TypeId == "Sketcher::SketchObject"]
    # what depends on nothing else first, so that every removal leaves no broken link
    for obj in sorted(made_of, key=lambda o: len(o.InListRecursive)) + [piece]:
        piece.Document.removeObject(obj.Name)


def make_pattern_pieces(doc, landmarks_obj, scheme="A", pieces=None, areas=None):
    """Add a Pattern pieces object and one coloured child per piece; returns (parent, children).

    ``pieces`` (from :func:`build_pieces` on the same landmarks) and their ``areas`` are
    stored as the object's result instead of building them again.
    """
    parent = place_like(doc.addObject("Part::FeaturePython", "PatternPieces"), landmarks_obj)
    PatternPieces(parent)
    parent.Landmarks = landmarks_obj
    set_scheme(parent, scheme)
    checked = scheme_of(parent)
    parent.Label = f"Pattern pieces {checked.name}"
    parent.Proxy.attach_view(parent)
    if pieces is None:
        doc.recompute()
    else:
        PatternPieces.store(parent, pieces, checked, areas)
        parent.purgeTouched()
    if "Invalid" in parent.State:
        return parent, []
    group = place_like(doc.addObject("App::DocumentObjectGroup", "Pieces"), parent)
    group.Label = f"Pieces {checked.name}"
    parent.PiecesGroup = group.Name
    children = _sync_children(parent, list(parent.PieceNames))
    doc.recompute()
    return parent, children
