"""Pieces -> conforming meshes -> flat pieces, with the errors of the method's Tables 1 and 2.

Every boundary stretch of every piece (the feature lines, split at landmarks) is a
structure line: its mesh edges get ``structure_stiffness`` times the fabric's EA, after
the method's first principle ("the length of key structure lines should be kept the same
as much as possible"). A piece cut on the fold (its spec's ``fold``, a pair of landmarks)
has that stretch laid out exactly straight: the fabric is folded along a straight line.
"""

import copy
from dataclasses import dataclass, field
from typing import Dict, Tuple

import numpy as np

from MTMWorkbench.cad.face_mesher import Slit, mesh_faces, shared_book
from MTMWorkbench.cad.pieces import build_pieces, stretch_edges
from MTMWorkbench.core.ease import EASE_NAMES, ease_displacement
from MTMWorkbench.core.flattening import flatten
from MTMWorkbench.core.level_lines import level_line
from MTMWorkbench.core.meshing.slits import close_slit
from MTMWorkbench.core.schemes import DART_CORNERS, as_scheme, cycle_stretches, stretch_name
from MTMWorkbench.core.tape import BELOW_ARMPIT_MM as TAPE_BELOW_ARMPIT_MM
from MTMWorkbench.defaults import MESH_MAX_AREA_ERROR, MESH_SIZE_MM, ON_GRAIN_WITHIN_DEG, STRUCTURE_STIFFNESS
from MTMWorkbench.errors import GeometryError

#: Bounds reached by Yang & Zhang (Tables 1 and 2): worst area error and worst
#: structure-line length error of the 2-D pattern against the 3-D surface, %.
METHOD_BOUNDS_PCT = {"A": {"area": 0.50, "line": 3.10}, "B": {"area": 0.27, "line": 1.51},
                     "C": {"area": 0.19, "line": 1.92}}

# 1e4 rather than 1e3: the two sides of every seam then come out within about 0.1 mm of
# each other on every shared body (1.2 mm on f02's bust princess seam at 1e3), at no cost
# in area error, flips or convergence.
DEFAULT_STRUCTURE_STIFFNESS = STRUCTURE_STIFFNESS


def stretch_names(pieces):
    """OCC edge hash -> 'A-B' landmark-pair name for every boundary stretch of the pieces."""
    names = {}
    for piece in pieces.values():
        for (a, b), edge in zip(cycle_stretches(piece["boundary"]), stretch_edges(piece)):
            names[edge.hashCode()] = stretch_name(a, b)
    return names


def _on_grain_paths(spec, corners, boundary_nodes, vertices):
    """The mesh nodes of each of a piece's on-grain stretches, in the spec's order; where a
    dart's mouth splits one (``corners``: the piece's cycle with its darts' corners), its
    longer part on ``vertices`` (the garment's: what is flattened, the stretches keeping
    their lengths, so the part the report checks the grain on, see
    :func:`MTMWorkbench.pattern.fit.seam_chord`)."""
    paths = []
    cycle = list(corners)
    for a, b in spec.on_grain:
        between = _corners_between(cycle, a, b)
        if any(not c.endswith(DART_CORNERS) for c in between[1:-1]):  # the stretch runs b -> a
            between = _corners_between(cycle, b, a)
        parts = [boundary_nodes.get(stretch_name(p, q)) for p, q in (between[:2], between[-2:])]
        parts = [np.asarray(nodes) for nodes in parts if nodes is not None]
        if parts:
            paths.append(max(parts, key=lambda nodes: float(np.linalg.norm(np.diff(vertices[nodes], axis=0),
                                                                           axis=1).sum())))
    return paths


def _corners_between(cycle, a, b):
    """The corners from ``a`` on to ``b`` round the cycle, both included."""
    i, j = cycle.index(a), cycle.index(b)
    return [cycle[(i + k) % len(cycle)] for k in range((j - i) % len(cycle) + 1)]


def _fold_path(piece_name, fold, boundary_nodes):
    """The fold stretch's mesh nodes as the one straight path of a piece, or None."""
    if not fold:
        return None
    stretch = stretch_name(*fold)
    if stretch not in boundary_nodes:
        raise GeometryError(f"piece {piece_name}", f"the fold {fold[0]}-{fold[1]} is not a stretch of its "
                            f"boundary (stretches: {', '.join(sorted(boundary_nodes))})")
    return [np.asarray(boundary_nodes[stretch])]


@dataclass
class FlattenedPiece:
    """One piece of a scheme, meshed and flattened (what :func:`flatten_scheme` returns per piece).

    Attributes
    ----------
    mesh : MTMWorkbench.core.meshing.PieceMeshResult
        The 3D mesh (its ``boundary_nodes``: stretch name -> node indices).
    flat : MTMWorkbench.core.flattening.FlatPieceResult
        Its flattening (``uv``, strains, areas).
    lines : dict stretch name -> (length_3d, length_2d)
        Each boundary stretch's length on the garment mesh and on the pattern, mm.
    piece : dict
        The piece as :func:`~MTMWorkbench.cad.pieces.build_pieces` made it (face, spec, lines).
    garment_vertices : ndarray, shape (n, 3)
        The mesh with the wearing ease added (:mod:`MTMWorkbench.core.ease`): what was
        flattened. ``mesh.vertices`` stay on the body, where the landmarks and levels are.
    corners : tuple of str
        The piece's corner cycle with its darts' corners in it (the scheme's boundary
        when it has none).
    darts : dict name -> (opening_deg, mouth_mm)
        Each dart cut: its opening at the apex and the width of its mouth (the intake).
    dropped : dict name -> str
        The scheme's darts on this piece left out, and why.
    off_grain : str
        Why the piece's on-grain stretches were left where the flattening put them ("" where
        they were turned onto the grain or it has none).
    renumber : ndarray of int or None
        Where darts were sewn shut: the index in ``mesh`` of every node of the mesh as it
        was cut (with all its slits); None where none was.
    """

    mesh: object
    flat: object
    lines: Dict[str, Tuple[float, float]]
    piece: dict
    garment_vertices: np.ndarray = None
    corners: Tuple[str, ...] = ()
    darts: Dict[str, Tuple[float, float]] = field(default_factory=dict)
    dropped: Dict[str, str] = field(default_factory=dict)
    off_grain: str = ""
    renumber: np.ndarray = None

    def __post_init__(self):
        if self.garment_vertices is None:
            self.garment_vertices = self.mesh.vertices
        if not self.corners:
            self.corners = tuple(self.piece["spec"].boundary)

    def flat_as_cut(self, triangles):
        """The flattening on the nodes of the mesh as it was cut, every slit in it
        (``triangles``, shape (m, 3), that mesh's): a node of a dart sewn shut lies on its
        partner, and its edges have their partners' strains.

        Returns
        -------
        MTMWorkbench.core.flattening.FlatPieceResult
        """
        if self.renumber is None:
            return self.flat
        from dataclasses import replace

        from MTMWorkbench.core.flattening.topology import mesh_edges

        flat, renumber = self.flat, self.renumber
        triangles = np.asarray(triangles, dtype=np.int64).copy()
        # keep the flattening's orientation: swap two corners where it reordered a triangle
        mapped, oriented = renumber[triangles], flat.triangles
        first = np.argmax(oriented == mapped[:, :1], axis=1)
        rows = np.arange(len(triangles))
        reversed_ = oriented[rows, (first + 1) % 3] != mapped[:, 1]
        triangles[reversed_] = triangles[reversed_][:, [0, 2, 1]]
        edges = mesh_edges(triangles)[0]
        ends = np.sort(renumber[edges], axis=1)
        n = len(flat.uv)
        at = np.searchsorted(flat.edges[:, 0] * n + flat.edges[:, 1], ends[:, 0] * n + ends[:, 1])
        return replace(flat, uv=flat.uv[renumber], edges=edges, triangles=triangles, edge_strain=flat.edge_strain[at],
                       rest_lengths=None if flat.rest_lengths is None else flat.rest_lengths[at],
                       stiffness=None if flat.stiffness is None else flat.stiffness[at])


def _name_dart_stretches(mesh, darts, landmarks):
    """Rename a slit mesh's edges by corners (``SWP-bust.m2``, ``bust.apex-bust.m1``...) and
    return the piece's corner cycle with each dart's corners put in between its edge's."""
    renamed = {}
    for dart in darts:
        m1, apex, m2 = dart.corners
        part1, part2 = (np.asarray(mesh.boundary_nodes.pop(dart.edge_name + k)) for k in (":1", ":2"))
        leg_a, leg_b = (np.asarray(mesh.boundary_nodes.pop(dart.name + k)) for k in (":a", ":b"))
        mouth = int(leg_a[0])
        a, b = dart.edge
        start = min((a, b), key=lambda c: np.linalg.norm(mesh.vertices[part1[0]] - landmarks[c]))
        end = b if start == a else a
        first_mouth = m1 if part1[-1] == mouth else m2
        renamed[stretch_name(start, first_mouth)] = part1
        renamed[stretch_name(end, m2 if first_mouth == m1 else m1)] = part2
        renamed[stretch_name(m1, apex)] = leg_a
        renamed[stretch_name(apex, m2)] = leg_b
    mesh.boundary_nodes.update(renamed)


def dart_cycle(corners, darts, boundary_nodes):
    """The corner cycle with each dart's (mouth, apex, twin) between its edge's corners, in
    the order the stretches join them."""
    cycle = list(corners)
    for dart in darts:
        m1, apex, m2 = dart.corners
        a, b = dart.edge
        i, j = cycle.index(a), cycle.index(b)
        first = m1 if stretch_name(a, m1) in boundary_nodes else m2
        inserted = [first, apex, m2 if first == m1 else m1]
        if (i + 1) % len(cycle) == j:
            cycle[i + 1:i + 1] = inserted
        else:  # b comes first round the cycle
            cycle[j + 1:j + 1] = inserted[::-1]
    return tuple(cycle)


def ease_levels(measurements, landmarks):
    """The levels the wearing ease is given at (hip, waist, bust, armpit, neck), mm."""
    m = measurements
    return {"hip": m.hip_height, "waist": m.waist_height, "bust": m.bust_height, "armpit": m.armpit_height,
            "neck": float(landmarks["SNP"][2])}


#: The waist level is taken this far above the waistline, inside the pieces (the waistline
#: is their lower edge), mm.
WAIST_LEVEL_INSIDE_MM = 2.0


def fit_levels(measurements):
    """The horizontal body levels a pattern maker checks a bodice at (name -> height, mm):
    the waist, the bust and just below the armpit (the high bust of the tape measures). The
    flattening holds them at their length and the report measures them."""
    m = measurements
    return {"waist": m.waist_height + WAIST_LEVEL_INSIDE_MM, "bust": m.bust_height,
            "below armpit": m.armpit_height - TAPE_BELOW_ARMPIT_MM}


def garment_vertices(vertices, ease, stack, measurements, landmarks):
    """A mesh's vertices moved out onto the eased garment surface (``ease``: name -> mm),
    given the torso's section stack, measurements and landmarks (a TorsoModel's)."""
    if not ease or not any(ease.values()):
        return vertices
    full = {name: float(ease.get(name, 0.0)) for name in EASE_NAMES}
    return vertices + ease_displacement(vertices, stack.heights, stack.points, ease_levels(measurements, landmarks),
                                        landmarks, full)


#: A dart whose legs part by less than this at the apex is not wanted: the surface there
#: has no excess to take up (under the bust it is saddle-shaped, and a slit would overlap
#: itself); the piece is flattened without it, degrees.
MIN_DART_OPENING_DEG = 1.0

#: A piece turned onto the grain is kept while its RMS edge strain stays within this many
#: times the piece's as it lies (the whole piece's, not the largest edge's: the strain the
#: turn adds gathers at the darts' tips, where the largest edge strain moves with the
#: solver's path by several points). On the sample the front's RMS goes 3.0 -> 4.3 % and
#: the back's, which lies nearly flat, 1.0 -> 2.0 %.
ON_GRAIN_STRAIN_FACTOR = 2.5


def dart_opening(mesh, uv, dart):
    """A flattened dart's opening at its apex (degrees; negative: the legs overlap) and the
    width of its mouth (mm)."""
    m1, apex, m2 = dart.corners
    leg_a = np.asarray(mesh.boundary_nodes[stretch_name(m1, apex)])
    leg_b = np.asarray(mesh.boundary_nodes[stretch_name(apex, m2)])
    tip = (set(leg_a[[0, -1]].tolist()) & set(leg_b[[0, -1]].tolist())).pop()
    mouth = leg_a[0] if leg_a[0] != tip else leg_a[-1]
    twin = leg_b[0] if leg_b[0] != tip else leg_b[-1]
    a, b = uv[mouth] - uv[tip], uv[twin] - uv[tip]
    # the boundary runs mouth -> apex -> twin with the piece on its left: the twin's leg
    # lies counter-clockwise of the mouth's when the dart is open, clockwise when it overlaps
    angle = float(np.degrees(np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b)))
    # a dart open at its mouth may still close over itself nearer the apex: legs that
    # cross anywhere but at the apex are an overlap too
    from shapely.geometry import LineString

    side_a, side_b = uv[leg_a if leg_a[-1] == tip else leg_a[::-1]], uv[leg_b if leg_b[0] == tip else leg_b[::-1]]
    if len(side_a) > 2 and len(side_b) > 2 and LineString(side_a[:-1]).intersects(LineString(side_b[1:])):
        angle = min(angle, -0.0)
    return angle, float(np.linalg.norm(uv[mouth] - uv[twin]))


def flatten_scheme(model, scheme, h=MESH_SIZE_MM, structure_stiffness=STRUCTURE_STIFFNESS, pieces=None, ease=None,
                   max_area_error=MESH_MAX_AREA_ERROR):
    """Mesh and flatten a scheme's pieces on a torso model (``scheme``: anything
    :func:`~MTMWorkbench.cad.pieces.build_pieces` takes; ``h`` the largest triangle edge, mm,
    and ``max_area_error`` the curvature size function's bound, see
    :func:`MTMWorkbench.cad.face_mesher.curvature_size_function`), with the wearing ``ease``
    (name -> mm, see :mod:`MTMWorkbench.core.ease`; none by default) added to the surface
    and the scheme's darts cut: the pieces are meshed once, with every dart their meshes
    can take (:func:`mesh_with_darts`), and each is flattened by :func:`flatten_piece`.

    Returns
    -------
    dict name -> FlattenedPiece
        A piece with a ``fold`` in its spec has its fold stretch exactly straight in
        ``flat.uv``; a dart left out is listed, with why, in its piece's ``dropped``.
    """
    pieces = pieces or build_pieces(model, scheme)
    scheme = as_scheme(scheme)
    book = shared_book([p["face"] for p in pieces.values()], h, "curvature", max_area_error, stretch_names(pieces))
    meshes, cut, uncut = mesh_with_darts(pieces, list(scheme.darts), model.landmarks, h=h, size_function=book.h,
                                         max_area_error=max_area_error, book=book)
    # Where seams cross, truing across one seam cannot make the others run on: the
    # flattening keeps those corners' 3D angles (see core.flattening.corners).
    crossing = crossing_corners(pieces)
    levels = list(fit_levels(model.measurements).values())
    result = {}
    for name, piece in pieces.items():
        mesh = meshes[name]
        garment = garment_vertices(mesh.vertices, ease, model.stack, model.measurements, model.landmarks)
        result[name] = flatten_piece(mesh, piece, [d for d in cut if d.piece == name], model.landmarks,
                                     garment=garment, levels=levels, crossing=crossing,
                                     structure_stiffness=structure_stiffness)
        left_out = {d.name: uncut[d.name] for d in scheme.darts if d.piece == name and d.name in uncut}
        result[name].dropped.update(left_out)
        spec = piece["spec"]
        if left_out and not result[name].darts and spec.on_grain and spec.fold and not result[name].off_grain:
            result[name].off_grain = "no dart could be cut to take up the turn onto the grain"
    return result


def mesh_with_darts(pieces, darts, landmarks, **options):
    """Mesh the pieces with the slits of every dart they can take (a dart whose slit its
    piece cannot be meshed with is left out, see :func:`uncuttable_darts`).

    Parameters
    ----------
    pieces : dict name -> piece
        Each with its ``face`` (and what :func:`stretch_names` reads).
    darts : list of Dart
    landmarks : dict name -> ndarray (3,)
        mm: the darts' apexes and edge ends.
    **options
        :func:`~MTMWorkbench.cad.face_mesher.mesh_faces` options (``h``, ``size_function``,
        ``max_area_error``, a shared ``book`` so that seams share their nodes, ``edge_names``).

    Returns
    -------
    meshes : dict name -> PieceMeshResult
        Each with its slits' sides and edge parts named as
        :func:`~MTMWorkbench.core.meshing.slits.slit_boundary` names them.
    cut : list of Dart
        The darts cut.
    uncut : dict dart name -> str
        The darts left out, and why.
    """
    uncut = {}
    while True:  # each try that fails leaves out at least one dart, so this ends
        slits = {}
        for dart in darts:
            slits.setdefault(dart.piece, []).append(_slit(dart, landmarks))
        names = list(pieces)
        try:
            meshes = mesh_faces([pieces[n]["face"] for n in names], names=names, slits=slits, **options)
        except GeometryError:
            stuck = uncuttable_darts(pieces, darts, landmarks, **options)
            if not stuck:
                raise  # not the darts: the pieces themselves do not mesh
            uncut.update(stuck)
            darts = [d for d in darts if d.name not in stuck]
            continue
        return meshes, darts, uncut


def flatten_piece(mesh, piece, darts, landmarks, garment=None, levels=(), crossing=frozenset(),
                  structure_stiffness=STRUCTURE_STIFFNESS, **options):
    """Flatten one piece meshed with its darts' slits, as a scheme's run does.

    Every boundary stretch is a structure line, the fold (the spec's) is laid straight and
    the body's ``levels`` are held at their length. A dart that would not open (see
    :data:`MIN_DART_OPENING_DEG`), or with which the outline would cross itself, is sewn
    shut (:func:`~MTMWorkbench.core.meshing.slits.close_slit`) and the piece flattened
    again. A piece with ``on_grain`` stretches, a fold and darts is flattened once more with
    its side seam turned onto the grain, every dart cut again to take up the turn; that is
    kept where a dart opens, the outline does not cross itself (:data:`TURN_CROSSES`) and
    the RMS strain stays within :data:`ON_GRAIN_STRAIN_FACTOR` times the piece's as it lay,
    else the piece stays as it lay and says why in ``off_grain``.

    Parameters
    ----------
    mesh : PieceMeshResult
        The piece's mesh with the slits of ``darts`` (see :func:`mesh_with_darts`); its
        ``boundary_nodes`` named by stretch. ``uv`` may be None.
    piece : dict
        The piece (its ``spec``, a :class:`~MTMWorkbench.core.schemes.PieceSpec`, is read).
    darts : list of Dart
        The scheme's darts cut into this mesh.
    landmarks : dict name -> ndarray (3,)
        mm; they tell which end of a dart's edge is which.
    garment : ndarray, shape (n, 3), optional
        The mesh's vertices on the eased garment (what is flattened); the body's by default.
    levels : sequence of float
        Heights of the body levels to hold (:func:`fit_levels`), mm; cut on the body.
    crossing : set of str
        Corners where three or more pieces meet: their 3D angles are kept.
    structure_stiffness : float
    **options
        More :func:`~MTMWorkbench.core.flattening.flatten` arguments (material, solver).

    Returns
    -------
    FlattenedPiece
        Its ``mesh`` with the darts left out sewn shut (``renumber`` maps the given mesh's
        nodes onto it), ``dropped`` the darts left out and why.
    """
    spec = piece["spec"]
    garment = mesh.vertices if garment is None else np.asarray(garment, dtype=np.float64)
    args = (mesh, piece, list(darts), landmarks, garment, levels, crossing, structure_stiffness, options)
    result = _flatten_opening(*args, on_grain=False)
    if spec.on_grain and spec.fold and darts:
        # The turn relaxes from scratch, not from the piece as it lies (1.8 s less on the
        # sample, the same pieces there): from that start f02's front kept one 92-degree
        # waist dart for the turn, p99 strain 11 -> 23 %, where from scratch it is refused.
        try:
            turned = _flatten_opening(*args, on_grain=True)
            why = _off_grain(result, turned)
        except GeometryError as exc:  # the piece as it lies stands: the turn is an extra
            why = f"the turn onto the grain could not be flattened ({exc.problem})"
        if why:
            result.off_grain = why
        else:
            result = turned
    return result


def _off_grain(natural, turned):
    """Why a piece's turned flattening is not kept ("" where it is): its darts must take up
    the turn, with the piece's RMS edge strain within :data:`ON_GRAIN_STRAIN_FACTOR` times
    its RMS strain as it lies."""
    if not turned.darts:
        return "no dart would open to take up the turn onto the grain"
    natural_rms, turned_rms = natural.flat.rms_strain_pct, turned.flat.rms_strain_pct
    if turned_rms > ON_GRAIN_STRAIN_FACTOR * natural_rms:
        return (f"turning it onto the grain would strain the piece {turned_rms:.1f} % RMS "
                f"(as it lies {natural_rms:.1f} %)")
    return ""


#: How a dart left out because its piece could not be meshed with its slit is listed.
UNMESHABLE = "the piece could not be meshed with its slit"


def flatten_scheme_piece(scheme, piece_name, vertices, triangles, boundary_nodes, landmarks, darts=(), garment=None,
                         levels=(), structure_stiffness=STRUCTURE_STIFFNESS, **options):
    """:func:`flatten_piece` for one piece of ``scheme`` meshed elsewhere (a document's
    Piece mesh, read back as plain arrays: what the GUI's Flat piece flattens, in a worker
    when it can).

    Parameters
    ----------
    scheme : Scheme
    piece_name : str
    vertices : ndarray, shape (n, 3)
        The body mesh, mm.
    triangles : ndarray, shape (m, 3)
    boundary_nodes : dict stretch name -> sequence of int
        Its named boundary lines, the slits' sides and edge parts among them.
    landmarks : dict name -> ndarray (3,)
    darts : sequence of str
        The scheme's darts of this piece cut into the mesh.
    garment, levels, structure_stiffness, **options
        As :func:`flatten_piece` takes them.

    Returns
    -------
    FlattenedPiece
    """
    from MTMWorkbench.core.meshing.advancing_front import PieceMeshResult
    from MTMWorkbench.core.triangles import boundary_loops

    nodes = {name: np.asarray(path, dtype=np.int64) for name, path in boundary_nodes.items()}
    on_boundary = np.unique(np.concatenate(list(nodes.values()))) if nodes else np.zeros(0, np.int64)
    mesh = PieceMeshResult(vertices=np.asarray(vertices, dtype=np.float64), uv=None,
                           triangles=np.asarray(triangles, dtype=np.int64), boundary_nodes=nodes,
                           boundary_loops=boundary_loops(triangles), n_boundary=len(on_boundary), stats={})
    crossing = crossing_corners({name: {"spec": scheme.piece(name)} for name in scheme.piece_names})
    cut = [d for d in scheme.darts if d.piece == piece_name and d.name in set(darts)]
    return flatten_piece(mesh, {"name": piece_name, "spec": scheme.piece(piece_name)}, cut, landmarks,
                         garment=garment, levels=levels, crossing=crossing, structure_stiffness=structure_stiffness,
                         **options)


def _flatten_opening(mesh, piece, darts, landmarks, garment, levels, crossing, structure_stiffness, options,
                     on_grain):
    """Flatten a piece with ``darts`` (all cut into ``mesh``), sewing shut those that would
    not open or would make the outline cross itself, until every dart left opens."""
    dropped, open_darts = {}, list(darts)
    while True:  # each round that does not return leaves out at least one dart, so this ends
        result = _flatten_once(mesh, piece, darts, open_darts, landmarks, garment, levels, crossing,
                               structure_stiffness, options, on_grain)
        shut = {d.name: "it would not open: the surface has no excess there" for d in open_darts
                if result.darts[d.name][0] < MIN_DART_OPENING_DEG}
        # a dart that will not open may be what crosses the outline: judge the rest without it
        if result.darts and not shut and not _simple_outline(result):
            if on_grain:  # sewing the darts shut leaves nothing to take up the turn
                raise GeometryError(f"piece {piece.get('name', 'piece')}", TURN_CROSSES)
            shut = {d.name: "the piece's outline would cross itself with it" for d in open_darts}
        if not shut:
            result.dropped.update(dropped)
            return result
        dropped.update(shut)
        open_darts = [d for d in open_darts if d.name not in shut]


#: Why a piece's turn onto the grain is given up where its outline would cross itself (a
#: heavy woman's short side seam under a large bust: the bust dart already opens 76 degrees
#: as the piece lies, and the turn folds the side seam over the dart's mouth).
TURN_CROSSES = "its outline would cross itself"


def _slit(dart, landmarks):
    return Slit(dart.name, dart.edge_name, landmarks[dart.apex], landmarks[dart.edge[0]], dart.mouth, dart.short_mm)


def uncuttable_darts(pieces, darts, landmarks, **options):
    """The darts whose slit its piece cannot be meshed with (each tried alone): name -> why.

    The slit runs on the surface from the mouth to the apex; where it comes too close to
    another boundary line the advancing front can get stuck. Such a dart is left out, as
    one that would not open is. ``options``: as :func:`mesh_with_darts` takes them (each
    try has a book of its own)."""
    options = dict(options, book=None)
    if callable(options.get("size_function")):
        options["size_function"] = "curvature"  # the shared book's; each try makes its own
    uncut = {}
    for dart in darts:
        piece = pieces[dart.piece]
        try:
            mesh_faces([piece["face"]], names=[dart.piece], slits={dart.piece: [_slit(dart, landmarks)]},
                       **dict(options, edge_names=stretch_names({dart.piece: piece})))
        except GeometryError as exc:
            uncut[dart.name] = f"{UNMESHABLE} ({exc.problem})"
    return uncut


def _simple_outline(result):
    """Is a flattened piece's outer boundary a simple polygon (no crossing, no touching)?"""
    from shapely.geometry import Polygon

    loop = np.asarray(result.mesh.boundary_loops[0])
    return Polygon(result.flat.uv[loop]).is_valid


def crossing_corners(pieces):
    """The corners where three or more of the scheme's pieces meet (scheme B's and C's P1,
    where the princess seams cross the shoulder seam), mesh-independent: corner names."""
    count = {}
    for piece in pieces.values():
        for corner in set(piece["spec"].boundary):
            count[corner] = count.get(corner, 0) + 1
    return {corner for corner, n in count.items() if n >= 3}


def _corner_nodes(mesh, names):
    """The mesh node of each named corner of a piece: the end its two stretches share."""
    nodes = []
    for name in sorted(names):
        ends = [{int(path[0]), int(path[-1])} for key, path in mesh.boundary_nodes.items()
                if name in key.split("-")]
        if len(ends) == 2 and len(ends[0] & ends[1]) == 1:
            nodes.extend(ends[0] & ends[1])
    return nodes


def _flatten_once(mesh, piece, cut, open_darts, landmarks, garment, levels, crossing, structure_stiffness,
                  options, on_grain):
    """One flattening of a piece with the darts ``cut`` into its mesh but ``open_darts``
    sewn shut."""
    renumber = None
    for dart in (d for d in cut if d not in open_darts):
        mesh, step = close_slit(mesh, dart.name, dart.edge_name)
        renumber = step if renumber is None else step[renumber]
    if renumber is None:
        mesh = copy.deepcopy(mesh)  # its stretches are renamed below
    else:  # each node's garment point is its own, side a's where two were sewn into one
        kept = np.empty(len(mesh.vertices), dtype=np.int64)
        kept[renumber[::-1]] = np.arange(len(renumber))[::-1]  # the first (side a's) wins
        garment = garment[kept]
    spec = piece["spec"]
    corners = tuple(spec.boundary)
    if open_darts:
        _name_dart_stretches(mesh, open_darts, landmarks)
        corners = dart_cycle(corners, open_darts, mesh.boundary_nodes)
    paths = [np.asarray(nodes) for nodes in mesh.boundary_nodes.values()]
    straight = _fold_path(piece.get("name", "piece"), spec.fold, mesh.boundary_nodes)
    # A side seam turns onto the grain only where a dart can take up the turn; without
    # one the turn would strain the piece (up to 40 % at the armpit on a heavy woman). Its
    # longer part is measured on the garment: the armhole's lowering lengthens the upper.
    grain_paths = _on_grain_paths(spec, corners, mesh.boundary_nodes, garment) \
        if on_grain and straight and open_darts else []
    # the body's levels, as the report reads them: cut on the body, held on the garment
    held = [level_line(mesh.vertices, mesh.triangles, z) for z in levels]
    flat = flatten(garment, mesh.triangles, structure_edges=paths, structure_stiffness=structure_stiffness,
                   held_lines=[line for line in held if len(line)],
                   straight_paths=straight, parallel_chords=[(int(p[0]), int(p[-1]), 0) for p in grain_paths],
                   parallel_within_deg=ON_GRAIN_WITHIN_DEG,
                   held_corners=_corner_nodes(mesh, set(crossing) & set(corners)), **options)
    lines = {}
    for line, nodes in mesh.boundary_nodes.items():
        nodes = np.asarray(nodes)
        lines[line] = (float(np.linalg.norm(np.diff(garment[nodes], axis=0), axis=1).sum()),
                       float(np.linalg.norm(np.diff(flat.uv[nodes], axis=0), axis=1).sum()))
    for dart in open_darts:  # the dart's edge, sewn with the dart closed: its two parts
        m1, _, m2 = dart.corners
        parts = [lines[stretch_name(c, m)] for c in dart.edge for m in (m1, m2) if stretch_name(c, m) in lines]
        lines[dart.edge_name] = (sum(p[0] for p in parts), sum(p[1] for p in parts))
    return FlattenedPiece(mesh=mesh, flat=flat, lines=lines, piece=piece, garment_vertices=garment, corners=corners,
                          darts={d.name: dart_opening(mesh, flat.uv, d) for d in open_darts}, renumber=renumber)
