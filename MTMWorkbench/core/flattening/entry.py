"""The entry point :func:`flatten`: its defaults, and the stages run in order."""

import time

import numpy as np

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.flattening.bends import bend_struts
from MTMWorkbench.core.flattening.common import STAGE
from MTMWorkbench.core.flattening.corners import corner_struts
from MTMWorkbench.core.flattening.energy import (LaplacianSolver, Springs, count_folded,
                                                 enclosed_area, signed_double_areas,
                                                 start_area)
from MTMWorkbench.core.flattening.held_lines import SHORTEST_SEGMENT, LineStruts
from MTMWorkbench.core.flattening.initial import bfs_flattening, rotation_field_flattening
from MTMWorkbench.core.flattening.materials import (base_stiffness, orthotropic_factor,
                                                    structure_mask, tangent_grain)
from MTMWorkbench.core.flattening.output import FlatPieceResult, turn_upright
from MTMWorkbench.core.flattening.relaxation import relax_nodes
from MTMWorkbench.core.flattening.solver import AreaBand, Objective, solve_global, untangle
from MTMWorkbench.core.flattening.straight import (StraightLines, check_parallel_chords, check_straight_paths,
                                                   chord_directions, turned_towards)
from MTMWorkbench.core.flattening.topology import topology, validate
from MTMWorkbench.defaults import AREA_TOLERANCE, BEND_STIFFNESS, HELD_LINE_STIFFNESS, STRUCTURE_STIFFNESS

METHODS = ("newton", "relax")

DEFAULT_AREA_TOLERANCE = AREA_TOLERANCE
#: The solver stops when its last STALL_WINDOW steps lowered the energy by less than this
#: fraction. At 3e-3 a piece could stop after 24 steps (scheme C's front centre on the
#: sample) and scheme A's front after 86, with 1 % of its edges strained past 12.8 %; at
#: 1e-3 it takes 361 steps and that 1 % is past 7.9 % (the sample's run a few seconds longer).
DEFAULT_TOL = 1e-3
DEFAULT_MAX_ITERATIONS = {"newton": 500, "relax": 300}


def flatten(vertices, triangles, *, edge_stiffness=None, grain=None, warp_weft=(1.0, 1.0),
            structure_edges=None, structure_stiffness=STRUCTURE_STIFFNESS, seed_triangle=None,
            method="newton", move_bound=None, area_tolerance=DEFAULT_AREA_TOLERANCE,
            max_iterations=None, tol=DEFAULT_TOL, initial="rotation", straight_paths=None,
            held_corners=None, parallel_chords=(), parallel_within_deg=0.0, held_lines=(),
            held_line_stiffness=HELD_LINE_STIFFNESS, bend_stiffness=BEND_STIFFNESS):
    """Flatten a triangle mesh piece into the plane by the energy model.

    Every edge is a strut of stiffness EA with energy ``1/2 EA (l2d - l3d)^2 / l3d``
    (eq. 1 of the method). The piece is laid flat triangle by triangle from a seed
    triangle, then its total energy W is relaxed with the area error held within
    ``area_tolerance`` and no triangle flipped (and every path of ``straight_paths`` on
    one straight line).

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions (mm). Every vertex must belong to a triangle.
    triangles : array_like, shape (m, 3), int
        One connected, manifold, orientable piece with a boundary (a disc-like patch).
        Inconsistent orientation is repaired: the result is counter-clockwise in uv for
        the orientation most triangles have (an even split: that of ``seed_triangle``).
    edge_stiffness : None, float, array_like (k,) or callable, optional
        EA of every edge in the order of :func:`mesh_edges`; a callable gets
        ``(edges (k, 2), vertices (n, 3))`` and returns (k,). Default 1.
    grain : array_like, shape (3,) or (m, 3), optional
        Straight-grain (warp) direction in 3D, one for the piece or one per triangle.
        Used by ``warp_weft`` and to turn the result: the grain points along +v. Without
        it the +z axis (the body's vertical) is put along +v where it lies in the piece.
    warp_weft : (float, float)
        Relative stiffness along and across the grain (orthotropic fabric after
        McCartney, Hinds & Chong 2005); an edge at angle theta to the grain gets
        ``warp cos^2 + weft sin^2``. (1, 1) is isotropic.
    structure_edges : list of paths, optional
        Key structure lines (each a sequence of vertex indices joined by mesh edges; an
        edge list is a list of two-vertex paths). Their edges get ``structure_stiffness``
        times their EA so that their lengths are kept (the method's first principle).
    structure_stiffness : float
        Stiffness multiplier of the structure-line edges (default
        :data:`MTMWorkbench.defaults.STRUCTURE_STIFFNESS`, what a scheme's flattening uses).
    bend_stiffness : float
        EA, against the structure lines' own, of a strut across every inside node of every
        path of ``structure_edges`` holding the line's turn there (see :mod:`.bends`): a line
        keeps its shape, not only its length, and does not buckle into teeth (a path's two
        edges at a node; an edge list has none). 0 leaves the nodes free hinges. Default
        :data:`MTMWorkbench.defaults.BEND_STIFFNESS`.
    seed_triangle : int, optional
        Triangle the flattening grows from (default: the one nearest the piece's
        area-weighted centroid; among equally near ones the first).
    method : {"newton", "relax"}
        ``"newton"``: a global quasi-Newton minimiser of the total energy (L-BFGS
        preconditioned by the factorised spring Laplacian, exact flip bound on every
        step, area bound as an active set). ``"relax"``: the method's node-by-node
        relaxation (eq. 3 and 4).
    move_bound : float, optional
        The method's r (mm): the largest move of a node in one step. Default: unbounded
        for "newton", a quarter of the median edge length for "relax".
    area_tolerance : float
        The method's eps_S: ``|A2d - A3d| / A3d`` is kept at or below it.
    max_iterations : int, optional
        Solver steps ("newton") or sweeps over all nodes ("relax").
    tol : float
        Stop when the last 10 steps (or sweeps) lowered the energy by less than ``tol``
        times its value.
    initial : {"rotation", "bfs"} or array_like, shape (n, 2)
        ``"bfs"``: the method's literal initial flattening (:func:`bfs_flattening`);
        where it folds triangles the default ``"rotation"`` is used instead, with a
        warning. ``"rotation"``: triangles flattened one by one and assembled by least
        squares with a smoothed rotation field (:func:`rotation_field_flattening`).
        An array: a flattening of this piece to relax from (mm, any placement, mirrored
        or not), such as
        the piece's own earlier result when it is flattened again with more constraints.
    straight_paths : list of paths, optional
        Paths that must come out straight, such as the edge of a piece cut on the fold:
        each a sequence of vertex indices (p,) joined by mesh edges, usually along the
        boundary. An exact constraint, not a penalty: the nodes of each path are put on
        a line in the direction of its chord in the initial flattening (the rest of the
        piece follows by the smoothest correction) and then move only along it, so the
        path can still stretch or shrink. With ``method="newton"`` the line may also shift sideways
        (several paths: their directions relative to each other stay those of the
        initial flattening; two paths may share a vertex, which stays where their lines
        cross); with ``"relax"`` the lines stay put. In the result every path's nodes lie
        on the line through its two ends to rounding.
    held_corners : sequence of int, optional
        Vertices where two ``structure_edges`` paths meet (the ends of both) whose 3D
        angle the flattening keeps: a strut across each corner, between the first nodes
        along the two lines, as stiff as the lines and as long as its 3D chord (see
        :mod:`.corners`; corners of 150 degrees or more are left free). Sewn pieces'
        corners then add up to what the body's do where they meet.

    parallel_chords : sequence of (int, int, int), optional
        ``(a, b, j)``: the chord from vertex a to vertex b comes out parallel to straight
        path j (a side seam's ends on the grain of a piece cut on the fold; the seam may
        still curve between them). The chord is turned onto the path's direction from the
        relaxed piece a few degrees at a time; a dart the piece holds opens or closes to
        take up the turn.
    parallel_within_deg : float
        The chords are turned to within this of their paths' directions (0: parallel).
    held_lines : sequence of MTMWorkbench.core.level_lines.LevelLine, optional
        Lines across the piece (body levels, such as the bust line) held at their length
        like the structure lines: each line's whole length as one strut (see
        :mod:`.held_lines`). ``method="newton"`` only.
    held_line_stiffness : float
        Their EA against the mesh's mean EA (default
        :data:`MTMWorkbench.defaults.HELD_LINE_STIFFNESS`).

    Returns
    -------
    FlatPieceResult

    Raises
    ------
    GeometryError
        Empty, non-finite, degenerate, non-manifold, disconnected, closed or
        non-orientable meshes, meshes with handles, closed bands (tubes; see
        :func:`check_flat_topology`), bad structure lines or straight paths (not along mesh
        edges, a repeated vertex, a vertex on three paths, two paths sharing two
        vertices), or a start that cannot be unfolded.
    """
    started = time.perf_counter()
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    start = None
    if isinstance(initial, str):
        if initial not in ("rotation", "bfs"):
            raise ValueError(f"initial must be 'rotation', 'bfs' or an (n, 2) array, got {initial!r}")
    else:
        start = np.array(initial, dtype=np.float64)
    if not area_tolerance > 0:
        raise ValueError("area_tolerance must be positive")
    vertices, triangles, triangle_areas = validate(vertices, triangles)
    topo, level_order, level_start = topology(vertices, triangles, triangle_areas,
                                              seed_triangle)
    n = len(vertices)
    if start is not None and (start.shape != (n, 2) or not np.isfinite(start).all()):
        raise ValueError(f"an initial flattening must be {n} finite (u, v) rows, got shape {start.shape}")
    edges = topo.edges
    rest = np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)
    stiffness = base_stiffness(edge_stiffness, edges, vertices)
    if tuple(float(v) for v in warp_weft) != (1.0, 1.0):
        tangent = tangent_grain((0.0, 0.0, 1.0) if grain is None else grain, vertices,
                                topo.triangles)
        stiffness = stiffness * orthotropic_factor(tangent, vertices, topo.triangles,
                                                   topo.triangle_edges, edges, warp_weft)
    if len(held_lines) and method != "newton":
        raise ValueError("held_lines need method='newton'")
    fabric_ea = float(np.mean(stiffness))
    if structure_edges is not None and len(structure_edges):
        if not structure_stiffness > 0:
            raise ValueError("structure_stiffness must be positive")
        mask = structure_mask(structure_edges, edges, n)
        stiffness = np.where(mask, stiffness * float(structure_stiffness), stiffness)
    area_3d = float(triangle_areas.sum())
    band = AreaBand(area_3d, area_tolerance)
    springs = Springs(edges, rest, stiffness, n)
    laplacian = springs.laplacian()
    solve_laplacian = LaplacianSolver(laplacian)
    if not bend_stiffness >= 0:
        raise ValueError("bend_stiffness must be 0 or more")
    held = _relaxation_springs(held_corners, structure_edges, vertices, topo.triangles, springs, structure_stiffness,
                               bend_stiffness * float(structure_stiffness) * fabric_ea)
    warnings = []
    uv = start
    if start is not None:
        if np.sum(signed_double_areas(start, topo.triangles) < 0) > len(topo.triangles) / 2:
            uv = start * (-1.0, 1.0)  # a mirrored placement: the result is counter-clockwise
    elif initial == "bfs":
        uv = bfs_flattening(vertices, topo, level_order, level_start)
        folded = count_folded(uv, topo.triangles, triangle_areas)
        if folded:
            warnings.append(f"the triangle-by-triangle flattening folded {folded} triangles; "
                            "started from the rotation-field flattening instead")
            uv = None
    if uv is None:
        uv = rotation_field_flattening(vertices, topo, level_order, level_start,
                                       solve_laplacian, springs.k_over_rest)
    if max_iterations is None:
        max_iterations = DEFAULT_MAX_ITERATIONS[method]
    strain_springs = springs
    if held is not None:
        # The start is the mesh's own; the corner and bend struts join the relaxation only.
        springs, laplacian = held, held.laplacian()
        solve_laplacian = LaplacianSolver(laplacian)
    if len(held_lines):
        struts = LineStruts(held_lines, vertices, float(held_line_stiffness) * fabric_ea,
                            SHORTEST_SEGMENT * float(np.median(rest)))
        springs = Springs(np.stack([springs.i, springs.j], axis=1), springs.rest, springs.k, n, lines=struts)
    lines = None
    precondition = solve_laplacian
    paths = check_straight_paths(straight_paths, edges, n) if straight_paths is not None else []
    chords, parallel = check_parallel_chords(parallel_chords, straight_paths, paths, n)
    if paths:
        # L-BFGS stays in the subspace of straight paths (every step is an image of the
        # preconditioner, a combination of earlier steps, or a scaling); the node
        # relaxation moves path nodes along their lines.
        lines = StraightLines(paths, uv, laplacian)
        uv = lines.project(uv)
        precondition = lines
    uv = _unfold(uv, springs, topo, triangle_areas, precondition, band, warnings)
    # A given start is already relaxed as a rule (the piece's earlier result): no soft stage
    uv, iterations, converged = _solve(method, uv, springs, topo, triangle_areas, precondition, band,
                                       max_iterations, tol, move_bound, rest, lines, soften=start is None)
    if parallel:
        # Turning a chord onto a path's direction in one go folds the piece where the turn
        # is taken up: from the relaxed piece, a few degrees at a time.
        paths = paths + chords
        start = chord_directions(paths, uv)
        turn = max(np.degrees(np.arccos(np.clip(abs(start[i] @ start[j]), 0.0, 1.0))) for i, j in parallel)
        steps = int(np.ceil((turn - parallel_within_deg) / PARALLEL_STEP_DEG))
        for step in range(1, steps + 1):
            directions = turned_towards(start, parallel, step / steps, parallel_within_deg)
            lines = StraightLines(paths, uv, laplacian, directions)
            uv = _unfold(lines.project(uv), springs, topo, triangle_areas, lines, band, warnings)
            # the steps on the way only need the piece near its balance; the last, converged
            budget = max_iterations if step == steps else min(max_iterations, PARALLEL_STEP_ITERATIONS)
            uv, iterations, converged = _solve(method, uv, springs, topo, triangle_areas, lines, band,
                                               budget, tol, move_bound, rest, lines)
    uv = turn_upright(uv, vertices, topo.triangles, triangle_areas,
                      (0.0, 0.0, 1.0) if grain is None else grain)
    springs = strain_springs
    length = springs.lengths(uv)[1]
    strain = (length - rest) / rest
    area_2d = enclosed_area(uv, topo.boundary_halfedges)
    flips = int(np.sum(signed_double_areas(uv, topo.triangles) <= 0))
    if not converged:
        warnings.append(f"stopped after {iterations} iterations before reaching tol={tol}")
    return FlatPieceResult(
        uv=uv, energy=springs.energy(uv),
        energy_unit=0.5 * float(np.dot(rest, strain * strain)),
        edge_strain=strain, edges=edges, area_3d=area_3d, area_2d=area_2d,
        area_error_pct=100.0 * (area_2d - area_3d) / area_3d, flips=flips,
        iterations=iterations, seconds=time.perf_counter() - started, method=method,
        triangles=topo.triangles, rest_lengths=rest, stiffness=stiffness,
        converged=converged, warnings=warnings)


#: Largest turn of a parallel path's line between two relaxations, degrees.
PARALLEL_STEP_DEG = 4.0
#: Solver steps (or sweeps) for each turn on the way to the last.
PARALLEL_STEP_ITERATIONS = 60


def _unfold(uv, springs, topo, triangle_areas, precondition, band, warnings):
    """``uv`` with no triangle folded (``untangle``), or GeometryError."""
    folded = count_folded(uv, topo.triangles, triangle_areas)
    if not folded:
        return uv
    uv, untangled = untangle(uv, springs, topo, triangle_areas, precondition, band)
    if not untangled:
        raise GeometryError(STAGE, f"could not unfold {folded} triangles of the initial "
                            "flattening (a fold or pleat in the piece?)")
    warnings.append(f"unfolded {folded} triangles of the initial flattening")
    return uv


#: Struts stiffer than this times the median edge (the structure lines, the struts across
#: held corners) are first relaxed at this stiffness, then at their own from there. A
#: straight-line step cannot turn a stiff strut without stretching it, so at full stiffness
#: the solver crawls along that valley and stalls short of the minimum; at this stiffness
#: the lines turn freely and the stiff stage only has their lengths to settle (the sample's
#: scheme A front: 516 steps to an energy of 14.4 and 33 % largest edge strain, against
#: 128 + 18 steps to 9.5 and 27 %; every line still within 0.005 mm of its length).
SOFT_STAGE_STIFFNESS = 100.0


def _solve(method, uv, springs, topo, triangle_areas, precondition, band, max_iterations, tol, move_bound, rest,
           lines, soften=True):
    """Relax ``uv`` by ``method``: (uv, iterations, converged); ``soften``: the Newton method
    first relaxes the stiff struts at :data:`SOFT_STAGE_STIFFNESS`."""
    if method == "newton":
        iterations = 0
        soft = _softened(springs, precondition, uv) if soften else None
        if soft is not None:
            uv, iterations, _ = _solve_newton(uv, *soft, topo, triangle_areas, band, max_iterations, tol, move_bound)
        uv, more, converged = _solve_newton(uv, springs, precondition, topo, triangle_areas, band, max_iterations,
                                            tol, move_bound)
        return uv, iterations + more, converged
    uv = uv * band.scale(start_area(uv, topo.boundary_halfedges, band))
    if move_bound is None:
        move_bound = 0.25 * float(np.median(rest))
    return relax_nodes(uv, springs, topo.triangles, topo.boundary_halfedges, band, max_iterations, tol, move_bound,
                       lines)


def _solve_newton(uv, springs, precondition, topo, triangle_areas, band, max_iterations, tol, move_bound):
    objective = Objective(springs, topo.triangles, topo.triangle_edges, triangle_areas)
    return solve_global(uv, objective, precondition, topo.boundary_halfedges, band, max_iterations, tol, move_bound)


def _softened(springs, precondition, uv):
    """(springs, preconditioner) of the soft stage (`SOFT_STAGE_STIFFNESS`), or None where no
    strut is that stiff."""
    cap = SOFT_STAGE_STIFFNESS * float(np.median(springs.k))
    if not springs.k.max() > cap:
        return None
    soft = Springs(np.stack([springs.i, springs.j], axis=1), springs.rest, np.minimum(springs.k, cap), springs.n,
                   lines=springs.lines)
    if isinstance(precondition, StraightLines):
        return soft, StraightLines(precondition.paths, uv, soft.laplacian(), precondition.direction)
    return soft, LaplacianSolver(soft.laplacian())


def _relaxation_springs(held_corners, structure_edges, vertices, triangles, springs, structure_stiffness, bend_ea):
    """The mesh's springs with a strut across each held corner and across each inside node of
    the structure lines, of EA ``bend_ea`` (None: neither)."""
    has_lines = structure_edges is not None and len(structure_edges)
    if held_corners is not None and len(held_corners) and not has_lines:
        raise ValueError("held_corners need the structure_edges that meet there")
    # Per unit of EA: the mean EA of the mesh's edges.
    mean_ea = float(np.mean(springs.k))
    pairs, rest, k = [], [], []
    if held_corners is not None and len(held_corners):
        corner_pairs, corner_rest, _ = corner_struts(held_corners, structure_edges, vertices)
        pairs.append(corner_pairs)
        rest.append(corner_rest)
        k.append(np.full(len(corner_pairs), float(structure_stiffness) * mean_ea))  # as stiff as the lines
    if has_lines and bend_ea > 0:
        bend_pairs, bend_rest = bend_struts(structure_edges, vertices, triangles)
        pairs.append(bend_pairs)
        rest.append(bend_rest)
        k.append(np.full(len(bend_pairs), float(bend_ea)))
    if not sum(len(p) for p in pairs):
        return None
    edges = np.stack([springs.i, springs.j], axis=1)
    return Springs(np.concatenate([edges, *pairs]), np.concatenate([springs.rest, *rest]),
                   np.concatenate([springs.k, *k]), springs.n)
