"""Pieces -> conforming meshes -> flat pieces, with the errors of the method's Tables 1 and 2.

Every boundary stretch of every piece (the feature lines, split at landmarks) is a
structure line: its mesh edges get ``structure_stiffness`` times the fabric's EA, after
the method's first principle ("the length of key structure lines should be kept the same
as much as possible"). A piece cut on the fold (its spec's ``fold``, a pair of landmarks)
has that stretch laid out exactly straight: the fabric is folded along a straight line.
"""

from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from MTMWorkbench.cad.face_mesher import mesh_faces
from MTMWorkbench.cad.pieces import build_pieces, stretch_edges
from MTMWorkbench.core.ease import EASE_NAMES, ease_displacement
from MTMWorkbench.core.flattening import flatten
from MTMWorkbench.core.schemes import cycle_stretches, stretch_name
from MTMWorkbench.defaults import MESH_SIZE_MM, STRUCTURE_STIFFNESS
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
    """

    mesh: object
    flat: object
    lines: Dict[str, Tuple[float, float]]
    piece: dict
    garment_vertices: np.ndarray = None

    def __post_init__(self):
        if self.garment_vertices is None:
            self.garment_vertices = self.mesh.vertices


def ease_levels(measurements, landmarks):
    """The levels the wearing ease is given at (hip, waist, bust, armpit, neck), mm."""
    m = measurements
    return {"hip": m.hip_height, "waist": m.waist_height, "bust": m.bust_height, "armpit": m.armpit_height,
            "neck": float(landmarks["SNP"][2])}


def garment_vertices(vertices, ease, stack, measurements, landmarks):
    """A mesh's vertices moved out onto the eased garment surface (``ease``: name -> mm),
    given the torso's section stack, measurements and landmarks (a TorsoModel's)."""
    if not ease or not any(ease.values()):
        return vertices
    full = {name: float(ease.get(name, 0.0)) for name in EASE_NAMES}
    return vertices + ease_displacement(vertices, stack.heights, stack.points, ease_levels(measurements, landmarks),
                                        landmarks, full)


def flatten_scheme(model, scheme, h=MESH_SIZE_MM, structure_stiffness=STRUCTURE_STIFFNESS, pieces=None, ease=None):
    """Mesh and flatten a scheme's pieces on a torso model (``scheme``: anything
    :func:`~MTMWorkbench.cad.pieces.build_pieces` takes), with the wearing ``ease``
    (name -> mm, see :mod:`MTMWorkbench.core.ease`; none by default) added to the surface.

    Returns
    -------
    dict name -> FlattenedPiece
        A piece with a ``fold`` in its spec has its fold stretch exactly straight in ``flat.uv``.
    """
    pieces = pieces or build_pieces(model, scheme)
    meshes = mesh_faces([p["face"] for p in pieces.values()], h=h, names=list(pieces),
                        size_function="curvature", edge_names=stretch_names(pieces))
    result = {}
    for name, mesh in meshes.items():
        paths = [np.asarray(nodes) for nodes in mesh.boundary_nodes.values()]
        straight = _fold_path(name, pieces[name]["spec"].fold, mesh.boundary_nodes)
        garment = garment_vertices(mesh.vertices, ease, model.stack, model.measurements, model.landmarks)
        flat = flatten(garment, mesh.triangles, structure_edges=paths, structure_stiffness=structure_stiffness,
                       straight_paths=straight)
        lines = {}
        for line, nodes in mesh.boundary_nodes.items():
            nodes = np.asarray(nodes)
            lines[line] = (float(np.linalg.norm(np.diff(garment[nodes], axis=0), axis=1).sum()),
                           float(np.linalg.norm(np.diff(flat.uv[nodes], axis=0), axis=1).sum()))
        result[name] = FlattenedPiece(mesh=mesh, flat=flat, lines=lines, piece=pieces[name], garment_vertices=garment)
    return result
