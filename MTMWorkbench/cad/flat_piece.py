"""The "Flat piece" document object: a piece mesh laid flat by the energy model.

A ``Mesh::FeaturePython`` linked to any object with a ``Mesh`` property (a Piece mesh, a
plain ``Mesh::Feature``). On recompute it flattens the source with
:func:`MTMWorkbench.core.flattening.flatten` using the material and solver parameters in
its properties, keeps the flat mesh (z = 0, the same vertices in the same order) in its
``Mesh``, the exact flat coordinates in ``FlatPoints`` and the figures of merit in
read-only properties. Its ``Placement`` is the user's: recompute never moves the piece.

The mesh of a scheme's Pattern piece with its darts cut (its Piece mesh's ``Darts``) is
flattened as the run flattens it (:func:`MTMWorkbench.cad.flat_scheme.flatten_scheme_piece`):
every boundary line held and the fold laid straight by the scheme, so ``StructureLines`` and
``StraightLines`` are not read; the material and solver properties are.

Strain colours (blue = compressed, white = unstrained, red = stretched, on a symmetric
scale of +-``StrainRange`` %) are one colour per vertex in ``StrainColors``, an
``App::PropertyColorList`` that FreeCAD's mesh view provider draws when its ``Coloring``
is on; the view provider below turns it on and redraws after every recompute. Headless,
everything but the drawing is computed the same.
"""

import json

import numpy as np

from MTMWorkbench.cad.piece_mesh import mesh_of
from MTMWorkbench.cad.proxies import StatelessProxy, property_adder, restoring
from MTMWorkbench.cad.view_providers import IconViewProvider
from MTMWorkbench.errors import GeometryError, MTMError

METHODS = ["newton", "relax"]
ICON = "FlattenPieces.svg"
#: Gap between the pieces laid out by :func:`make_flat_pieces`, mm.
LAYOUT_GAP = 50.0


def is_mesh_source(obj):
    """Can ``obj`` be flattened: it has a ``Mesh`` and is not itself a Flat piece."""
    return (obj is not None and "Mesh" in getattr(obj, "PropertiesList", ())
            and not isinstance(getattr(obj, "Proxy", None), FlatPiece))


def mesh_arrays(obj):
    """Vertices and triangles of an object's ``Mesh``, in world coordinates.

    Returns
    -------
    vertices : ndarray, shape (n, 3), float64
        Mesh points with the object's placement applied (mm).
    triangles : ndarray, shape (m, 3), int64
    """
    if "Mesh" not in getattr(obj, "PropertiesList", ()):
        raise GeometryError(obj.Label, "has no Mesh property; select a mesh object")
    points, facets = obj.Mesh.Topology
    if not facets:
        raise GeometryError(obj.Label, "the mesh has no triangles")
    vertices = np.array([(p.x, p.y, p.z) for p in points], dtype=np.float64)
    return vertices, np.array(facets, dtype=np.int64).reshape(-1, 3)


def structure_paths(obj, names):
    """Vertex paths of the source's named boundary lines (its ``BoundaryJson``).

    Parameters
    ----------
    obj : document object
        The source; a Piece mesh stores ``{name: [vertex indices along the edge]}`` in
        ``BoundaryJson``. Objects without it have no structure lines.
    names : list of str
        Names to keep; ``["*"]`` means every line, ``[]`` none.

    Returns
    -------
    list of list of int
    """
    names = [n for n in names if n]
    if not names:
        return []
    text = getattr(obj, "BoundaryJson", "") or ""
    lines = json.loads(text) if text.strip() else {}
    if names == ["*"]:
        return [path for path in lines.values() if len(path) > 1]
    missing = [n for n in names if n not in lines]
    if missing:
        raise GeometryError(obj.Label, f"has no boundary line named {missing[0]!r} "
                            f"(StructureLines; known: {', '.join(sorted(lines)) or 'none'})")
    return [lines[n] for n in names if len(lines[n]) > 1]


def _pattern_pieces_of(source):
    """The Pattern pieces object a Piece mesh was meshed from (None for any other mesh)."""
    link = getattr(source, "Source", None)
    torso_piece = link[0] if isinstance(link, tuple) and link else None
    parent = getattr(torso_piece, "Pieces", None)
    return None if parent is None or getattr(parent, "Landmarks", None) is None else parent


def _fit_heights(parent):
    """The heights of the body levels a scheme's run holds, for a Pattern pieces object."""
    from MTMWorkbench.cad.flat_scheme import fit_levels
    from MTMWorkbench.cad.scan_points import body_of
    from MTMWorkbench.core.measurements import measure

    return list(fit_levels(measure(body_of(parent.Landmarks.Surface.Sections.Scan))).values())


def held_levels_of(source, vertices, triangles):
    """The body levels a Piece mesh's flattening holds at their length, as a scheme's run
    does (:func:`~MTMWorkbench.cad.flat_scheme.fit_levels`); none for any other mesh."""
    parent = _pattern_pieces_of(source)
    if parent is None:
        return []
    from MTMWorkbench.core.level_lines import level_line

    return [line for line in (level_line(vertices, triangles, z) for z in _fit_heights(parent)) if len(line)]


def garment_of(source, vertices):
    """``vertices`` moved out by the wearing ease of the Pattern pieces that ``source`` (a
    Piece mesh of one of its pieces) was meshed from; as they are for any other mesh."""
    parent = _pattern_pieces_of(source)
    if parent is None:
        return vertices
    from MTMWorkbench.cad.pattern_pieces import ease_of

    ease = ease_of(parent)
    if not any(ease.values()):
        return vertices
    from MTMWorkbench.cad.flat_scheme import garment_vertices
    from MTMWorkbench.cad.landmark_objects import landmark_points
    from MTMWorkbench.cad.scan_points import body_of
    from MTMWorkbench.cad.torso_sections import stack_of
    from MTMWorkbench.core.measurements import measure

    landmarks = parent.Landmarks
    sections = landmarks.Surface.Sections
    return garment_vertices(vertices, ease, stack_of(sections), measure(body_of(sections.Scan)),
                            landmark_points(landmarks))


def vertex_strain(piece, n):
    """Signed strain of every vertex: the length-weighted mean over its edges, shape (n,)."""
    weight = np.bincount(piece.edges.ravel(), np.repeat(piece.rest_lengths, 2), minlength=n)
    total = np.bincount(piece.edges.ravel(), np.repeat(piece.rest_lengths * piece.edge_strain, 2),
                        minlength=n)
    return total / weight


def strain_colors(strain_pct, range_pct):
    """Blue (-range) -> white (0) -> red (+range) colours, shape (n, 3) in [0, 1].

    Parameters
    ----------
    strain_pct : array_like, shape (n,)
        Signed strains, %.
    range_pct : float
        Half-width of the symmetric scale, %; strains beyond it get the end colours.
    """
    t = np.clip(np.asarray(strain_pct, dtype=np.float64) / float(range_pct), -1.0, 1.0)
    fade = 1.0 - np.abs(t)
    colors = np.empty((len(t), 3))
    colors[:, 0] = np.where(t < 0, fade, 1.0)
    colors[:, 1] = fade
    colors[:, 2] = np.where(t > 0, fade, 1.0)
    return colors


def flatten_call(obj):
    """The call ``(function, args, kwargs)`` a Flat piece makes: read from its source and
    properties on the GUI thread, the call itself pure (a command may run it in a worker
    first, see :mod:`.precomputed`). For most meshes the function is
    :func:`~MTMWorkbench.core.flattening.flatten`; for a Piece mesh with its scheme's
    darts cut it is :func:`~MTMWorkbench.cad.flat_scheme.flatten_scheme_piece`, which
    flattens it as a scheme's run does (every boundary line held, the fold straight, a
    dart that would not open sewn shut, the side seam turned onto the grain where a dart
    takes up the turn).

    Raises
    ------
    GeometryError
        No source, or a zero grain direction.
    """
    from MTMWorkbench.core.flattening import flatten

    source = obj.Source
    if source is None:
        raise GeometryError("Source", "no mesh object linked")
    vertices, triangles = mesh_arrays(source)
    newton = str(obj.Method) == "newton"
    grain = np.array(tuple(obj.GrainDirection), dtype=np.float64)
    if not np.linalg.norm(grain) > 0:
        raise GeometryError(obj.Label, "GrainDirection must not be the zero vector")
    solver = dict(grain=grain, warp_weft=(float(obj.WarpStiffness), float(obj.WeftStiffness)),
                  structure_stiffness=float(obj.StructureStiffness), method=str(obj.Method),
                  area_tolerance=float(obj.AreaTolerance) / 100.0, max_iterations=int(obj.MaxIterations) or None)
    darts = tuple(getattr(source, "Darts", ()) or ())
    parent = _pattern_pieces_of(source)
    if darts and parent is not None:
        from MTMWorkbench.cad.flat_scheme import flatten_scheme_piece
        from MTMWorkbench.cad.landmark_objects import landmark_points
        from MTMWorkbench.cad.pattern_pieces import scheme_of

        boundary = json.loads(source.BoundaryJson or "{}")
        args = (scheme_of(parent), source.Source[0].PieceName, vertices, triangles, boundary,
                landmark_points(parent.Landmarks), darts)
        kwargs = dict(solver, garment=garment_of(source, vertices), levels=_fit_heights(parent) if newton else [])
        return flatten_scheme_piece, args, kwargs
    held = held_levels_of(source, vertices, triangles) if newton else []
    straight = structure_paths(source, list(obj.StraightLines)) or None
    kwargs = dict(solver, structure_edges=structure_paths(source, list(obj.StructureLines)), straight_paths=straight,
                  held_lines=held)
    return flatten, (garment_of(source, vertices), triangles), kwargs


def _dart_lines(flattened):
    """What a Flat piece says of its darts: (cut and opened, left out)."""
    opened = [f"{name}: intake {mouth:.1f} mm, opens {angle:.1f} deg"
              for name, (angle, mouth) in flattened.darts.items()]
    return opened, [f"{name}: {why}" for name, why in flattened.dropped.items()]


class FlatPiece(StatelessProxy):
    """Proxy of the Mesh::FeaturePython "Flat piece"."""

    EDIT_COMMAND = "MTM_EditObject"  # a double-click edits its options in a task panel

    ICON = ICON

    def attach_view(self, obj):
        attach_view_provider(obj)

    def onDocumentRestored(self, obj):
        super().onDocumentRestored(obj)
        view = getattr(obj, "ViewObject", None)
        # A GUI-saved model restores Coloring before the mesh it colours: set it again.
        if isinstance(getattr(view, "Proxy", None), FlatPieceViewProvider) and view.Coloring:
            view.Coloring = True

    @staticmethod
    def setup_properties(obj):
        add = property_adder(obj)
        add("App::PropertyLink", "Source", "Flattening", "Mesh object to flatten (anything with a Mesh)")
        add("App::PropertyEnumeration", "Method", "Flattening",
            "newton: global quasi-Newton minimiser of the spring energy; relax: node-by-node relaxation")
        if not obj.Method:
            obj.Method = list(METHODS)
            obj.Method = METHODS[0]
        add("App::PropertyFloatConstraint", "AreaTolerance", "Flattening",
            "Bound on the area error |A2d - A3d| / A3d, in % (0.01 % = 1e-4)", (0.01, 1e-6, 100.0, 0.01))
        add("App::PropertyIntegerConstraint", "MaxIterations", "Flattening",
            "Solver steps (newton) or sweeps (relax); 0: the method's default", (0, 0, 1000000, 50))
        add("App::PropertyFloatConstraint", "WarpStiffness", "Material",
            "Relative stiffness EA along the grain (warp)", (1.0, 1e-6, 1e6, 0.1))
        add("App::PropertyFloatConstraint", "WeftStiffness", "Material",
            "Relative stiffness EA across the grain (weft)", (1.0, 1e-6, 1e6, 0.1))
        add("App::PropertyVector", "GrainDirection", "Material",
            "Straight grain in 3D; the flat piece has it along +Y", (0.0, 0.0, 1.0))
        add("App::PropertyFloatConstraint", "StructureStiffness", "Material",
            "Stiffness multiplier of the structure-line edges (their lengths are kept)", (10.0, 1e-6, 1e6, 1.0))
        add("App::PropertyStringList", "StructureLines", "Material",
            "Boundary lines of the source (its BoundaryJson) held by StructureStiffness; * = all (a darted "
            "Pattern piece's mesh: all, by its scheme)", ["*"])
        add("App::PropertyStringList", "StraightLines", "Material",
            "Boundary lines of the source laid exactly straight (a piece's fold; a darted Pattern piece's mesh: "
            "its scheme's fold)", [])

        add("App::PropertyFloat", "AreaErrorPercent", "Result", "100 (A2d - A3d) / A3d", read_only=True)
        add("App::PropertyFloat", "RmsStrainPercent", "Result", "Length-weighted RMS edge strain, %",
            read_only=True)
        add("App::PropertyFloat", "MaxStrainPercent", "Result", "Largest absolute edge strain, %", read_only=True)
        add("App::PropertyFloat", "Energy", "Result", "Spring energy W of the result (EA x mm)", read_only=True)
        add("App::PropertyInteger", "Flips", "Result", "Triangles reversed in the plane", read_only=True)
        add("App::PropertyInteger", "Iterations", "Result", "Solver iterations", read_only=True)
        add("App::PropertyFloat", "Seconds", "Result", "Time the last flattening took, s", read_only=True)
        add("App::PropertyArea", "Area3D", "Result", "Area of the source mesh", read_only=True)
        add("App::PropertyArea", "Area2D", "Result", "Area of the flat piece", read_only=True)
        add("App::PropertyBool", "Converged", "Result", "The solver met its stop rule", read_only=True)
        add("App::PropertyStringList", "Warnings", "Result", "What the flattener reported", read_only=True)
        add("App::PropertyStringList", "Darts", "Result",
            "The source's darts as flattened: intake at the mouth and opening at the apex", read_only=True)
        add("App::PropertyStringList", "DartsLeftOut", "Result",
            "The scheme's darts of the piece sewn shut or not cut, and why", read_only=True)
        add("App::PropertyString", "OffGrain", "Result",
            "Why the piece's side seam was left where the flattening put it, not on the grain", read_only=True)
        add("App::PropertyVectorList", "FlatPoints", "Result",
            "Exact flat vertex positions in the piece's own frame (z = 0), the source's vertex order",
            read_only=True)
        add("App::PropertyFloatList", "VertexStrain", "Result", "Signed strain of every vertex, %",
            read_only=True)

        add("App::PropertyFloatConstraint", "StrainRange", "Strain colours",
            "Strain shown full blue (-) or full red (+), %", (2.0, 1e-6, 1000.0, 0.5))
        add("App::PropertyColorList", "StrainColors", "Strain colours", "One colour per vertex")
        for name in ("FlatPoints", "VertexStrain", "StrainColors"):
            obj.setEditorMode(name, 2)  # hidden: large, for scripts and the view
        for name in ("StrainRange", "StrainColors"):
            # Output: changing the colour scale recolours without touching (re-flattening).
            obj.setPropertyStatus(name, "Output")

    def execute(self, obj):
        from MTMWorkbench.cad import precomputed
        from MTMWorkbench.core.flattening import flatten

        try:
            function, args, kwargs = flatten_call(obj)
            result = precomputed.call(function, *args, **kwargs)  # made ahead in a worker, if it was
        except (MTMError, ValueError) as exc:  # ValueError: a parameter the flattener refuses
            self._clear(obj, str(exc))
            raise GeometryError(obj.Label, str(exc)) from None
        if function is flatten:
            self.store(obj, result, len(args[0]))
            obj.Darts, obj.DartsLeftOut, obj.OffGrain = [], [], ""
            return
        vertices, triangles = args[2], args[3]
        self.store(obj, result.flat_as_cut(triangles), len(vertices))
        obj.Darts, obj.DartsLeftOut = _dart_lines(result)
        obj.OffGrain = result.off_grain

    @staticmethod
    def _clear(obj, message):
        """An error state a user can read: no mesh, no results, the message in Warnings."""
        empty = mesh_of(np.zeros((0, 3)), np.zeros((0, 3), np.int64))
        empty.Placement = obj.Placement
        obj.Mesh = empty
        obj.FlatPoints = []
        obj.VertexStrain = []
        obj.StrainColors = []
        for name in ("AreaErrorPercent", "RmsStrainPercent", "MaxStrainPercent", "Energy", "Seconds",
                     "Area3D", "Area2D"):
            setattr(obj, name, 0.0)
        obj.Flips = obj.Iterations = 0
        obj.Converged = False
        obj.Darts, obj.DartsLeftOut, obj.OffGrain = [], [], ""
        obj.Warnings = [" ".join(message.split())]

    @staticmethod
    def store(obj, piece, n):
        import FreeCAD

        uv = piece.uv - piece.uv.min(axis=0)  # the piece's own frame starts at its corner
        flat = np.column_stack([uv, np.zeros(n)])
        mesh = mesh_of(flat, piece.triangles)
        # Mesh::Feature copies a new mesh's placement into Placement: give it the user's.
        mesh.Placement = obj.Placement
        obj.Mesh = mesh
        obj.FlatPoints = [FreeCAD.Vector(*p) for p in flat.tolist()]
        obj.VertexStrain = (100.0 * vertex_strain(piece, n)).tolist()
        obj.AreaErrorPercent = float(piece.area_error_pct)
        obj.RmsStrainPercent = piece.rms_strain_pct
        obj.MaxStrainPercent = piece.max_strain_pct
        obj.Energy = float(piece.energy)
        obj.Flips = int(piece.flips)
        obj.Iterations = int(piece.iterations)
        obj.Seconds = float(piece.seconds)
        obj.Area3D = float(piece.area_3d)
        obj.Area2D = float(piece.area_2d)
        obj.Converged = bool(piece.converged)
        obj.Warnings = list(piece.warnings)
        FlatPiece.recolor(obj)

    @staticmethod
    def recolor(obj):
        """Refresh ``StrainColors`` from ``VertexStrain`` and ``StrainRange``."""
        strain = np.array(obj.VertexStrain, dtype=np.float64)
        obj.StrainColors = [tuple(c) for c in strain_colors(strain, float(obj.StrainRange)).tolist()]

    def onChanged(self, obj, prop):
        # Properties are being added or restored until both lists exist.
        ready = {"VertexStrain", "StrainColors"} <= set(obj.PropertiesList) and not restoring(obj)
        if prop == "StrainRange" and ready:
            self.recolor(obj)


class FlatPieceViewProvider(IconViewProvider):
    """Draws a Flat piece in its strain colours (FreeCAD's mesh ``Coloring``)."""

    def __init__(self, view_object):
        super().__init__(view_object, ICON)

    def updateData(self, obj, prop):
        # The C++ view provider reads a colour list only when Coloring is set: set it again.
        view = getattr(obj, "ViewObject", None)
        if prop == "StrainColors" and view is not None and view.Coloring:
            view.Coloring = True

    def onChanged(self, view_object, prop):
        return None


def attach_view_provider(obj):
    """Strain-colour view provider and shaded style when a GUI is up; nothing headless."""
    import FreeCAD

    view = getattr(obj, "ViewObject", None) if FreeCAD.GuiUp else None
    if view is None:
        return
    FlatPieceViewProvider(view)
    view.DisplayMode = "Shaded"
    view.Lighting = "Two side"
    view.Coloring = True


def make_flat_piece(doc, source, name="FlatPiece", **params):
    """Add a Flat piece of ``source`` (not yet computed).

    ``params`` set properties by name, e.g. ``Method="relax"``, ``AreaTolerance=0.05``
    (%), ``GrainDirection=(0, 0, 1)``, ``WarpStiffness=2.0``, ``StrainRange=1.0``.
    """
    obj = doc.addObject("Mesh::FeaturePython", name)
    FlatPiece(obj)
    base = source.Label[:-len(" mesh")] if source.Label.endswith(" mesh") else source.Label
    obj.Label = f"{base} flat"  # "front flat", not "front mesh flat"
    obj.Source = source
    params = dict(pattern_piece_defaults(source), **params)
    for key, value in params.items():
        if key not in obj.PropertiesList:
            doc.removeObject(obj.Name)
            raise ValueError(f"a Flat piece has no property {key!r}")
        setattr(obj, key, value)
    attach_view_provider(obj)
    return obj


def pattern_piece_defaults(mesh_obj):
    """Flat piece settings for the mesh of a scheme's Pattern piece: the run's structure
    stiffness, the scheme's grain, and its fold laid straight (what ``run`` does)."""
    from MTMWorkbench.cad.flat_scheme import DEFAULT_STRUCTURE_STIFFNESS
    from MTMWorkbench.cad.piece_mesh import pattern_piece_spec

    link = getattr(mesh_obj, "Source", None)
    piece, _ = pattern_piece_spec(link[0]) if isinstance(link, tuple) and link else (None, None)
    if piece is None:
        return {}
    spec = piece["spec"]
    defaults = {"StructureStiffness": DEFAULT_STRUCTURE_STIFFNESS, "GrainDirection": spec.grain}
    if spec.fold:
        defaults["StraightLines"] = [spec.fold_stretch]
    return defaults


def _layout_start(doc, sources):
    """Where the next row of flat pieces starts: right of the sources and earlier pieces."""
    from MTMWorkbench.cad.body_container import world_box

    boxes = [world_box(s) for s in sources]  # the body's meshes are turned: their boxes in the document
    earlier = [o.Mesh.BoundBox for o in doc.Objects
               if isinstance(getattr(o, "Proxy", None), FlatPiece) and o.Mesh.CountPoints]
    x = max(b.XMax for b in boxes + earlier) + LAYOUT_GAP
    return x, min(b.YMin for b in boxes)


def _flatten_ahead(objects, run_jobs):
    """Flatten the new pieces in ``run_jobs`` (a worker, see ``commands.background``) before
    their recompute picks the results up; a piece whose inputs are bad is left to its
    recompute, which reports it."""
    from MTMWorkbench.cad import precomputed

    jobs = []
    for obj in objects:
        try:
            function, args, kwargs = flatten_call(obj)
        except MTMError:
            continue
        jobs.append((obj.Label, precomputed.job(function, *args, **kwargs)))
    precomputed.keep(run_jobs(jobs))


def make_flat_pieces(doc, mesh_objects, step=None, run_jobs=None, **params):
    """One Flat piece per mesh object, flattened and laid out in a row; the new objects.

    Parameters
    ----------
    doc : FreeCAD document
    mesh_objects : sequence of document objects with a ``Mesh``
    step : callable, optional
        Called after each piece is flattened (a progress bar's ``step``).
    run_jobs : callable, optional
        Runs a list of ``(label, job)`` and returns their results (the GUI's worker with
        its progress dialog, :func:`MTMWorkbench.commands.background.run_jobs`): the pieces
        are flattened there first, and their recompute only stores the results.
    **params
        Flat piece properties, as in :func:`make_flat_piece`.

    Raises
    ------
    GeometryError
        An object has no Mesh, or a piece could not be flattened (its object stays in the
        document in an error state, unless the caller undoes the transaction).
    """
    import FreeCAD

    mesh_objects = list(mesh_objects)
    for obj in mesh_objects:
        if not is_mesh_source(obj):
            raise GeometryError(getattr(obj, "Label", "Flat piece"), "is not a mesh object to flatten")
    if not mesh_objects:
        raise GeometryError("Flatten pieces", "no mesh objects given")
    x, y = _layout_start(doc, mesh_objects)
    pieces, failed = [], []
    made = [make_flat_piece(doc, source, **params) for source in mesh_objects]
    if run_jobs is not None:
        _flatten_ahead(made, run_jobs)
    for obj in made:
        obj.Placement = FreeCAD.Placement(FreeCAD.Vector(x, y, 0.0), FreeCAD.Rotation())
        doc.recompute([obj])
        pieces.append(obj)
        if "Invalid" in obj.State:
            failed.append(obj)
        else:
            x = obj.Mesh.BoundBox.XMax + LAYOUT_GAP
        if step is not None:
            step()
    if failed:
        raise GeometryError(failed[0].Label, (failed[0].Warnings or ["could not be flattened"])[0])
    return pieces
