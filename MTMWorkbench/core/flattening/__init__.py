"""Energy-model flattening of a triangle mesh piece into the plane (pure numpy/scipy).

Implements section "Surface mesh flattening" of the method (after Wang, Smith & Yuen
2002, "Surface flattening based on energy model", CAD 34): every mesh edge is an elastic
strut with energy ``W = 1/2 EA (l2d - l3d)**2 / l3d`` (eq. 1).

1. Initial flattening, grown from a seed triangle over the mesh (BFS). Every triangle is
   laid flat unconstrained (its own isometric copy, as the two-circle intersection
   gives it) and the conflicting candidates of a vertex are merged. The method merges
   them by their mean, triangle by triangle (``initial="bfs"``); on doubly curved
   pieces (a bust point) those conflicts grow along the front and fold the result, so
   by default the copies are merged by least squares with a smoothed rotation field
   (``initial="rotation"``). A start that still folds is untangled first.
2. Relaxation of the total energy with the area error ``|A2d - A3d| / A3d`` held within
   eps_S and no triangle flipped: the method's node-by-node relaxation (eq. 3 and 4,
   ``method="relax"``) or, by default, a global quasi-Newton minimiser (L-BFGS
   preconditioned by the factorised spring Laplacian; exact flip bound on each step; a
   barrier on squeezed triangles; the area bound as an active set).

Straight paths (a piece cut on the fold): exact linear constraints, every solver step
kept in the subspace where each path lies on one line (:class:`~.straight.StraightLines`).

Materials: EA per edge, orthotropic fabric (warp / weft along a grain, after McCartney,
Hinds & Chong 2005) and stiffer structure lines. Entry point: :func:`~.entry.flatten`.
Lengths are millimetres (any unit works; energies are in ``EA x length``). Memory is
linear in the mesh size apart from the sparse LU fill (two factorisations of graph
Laplacians, near-linear for surface meshes).

Modules, in the order a flattening runs through them:

- :mod:`.common`: constants every stage shares (error stage, tie tolerance, stall window).
- :mod:`.topology`: input checks, edges (:func:`~.topology.mesh_edges`), adjacency, BFS
  order, orientation, the refusal of handles and closed bands; mesh paths checked.
- :mod:`.materials`: EA per edge, orthotropic fabric, structure lines.
- :mod:`.energy`: springs and factorised Laplacians, areas, folds, the exact flip bound.
- :mod:`.initial`: the BFS and the rotation-field initial flattenings.
- :mod:`.straight`: straight paths and their subspace, :class:`~.straight.StraightLines`.
- :mod:`.solver`: area band, objective, the global L-BFGS solver, untangling.
- :mod:`.relaxation`: the method's node-by-node relaxation.
- :mod:`.output`: the result, :class:`~.output.FlatPieceResult`, and the upright turn.
- :mod:`.entry`: :func:`~.entry.flatten` and its defaults.
"""

from MTMWorkbench.core.flattening.common import STAGE, STALL_WINDOW, TIE_TOLERANCE
from MTMWorkbench.core.flattening.entry import (DEFAULT_AREA_TOLERANCE, DEFAULT_MAX_ITERATIONS,
                                                DEFAULT_TOL, METHODS, flatten)
from MTMWorkbench.core.flattening.output import FlatPieceResult
from MTMWorkbench.core.flattening.solver import LBFGS_MEMORY
from MTMWorkbench.core.flattening.topology import BAND_TURNING, DEGENERATE_ASPECT, mesh_edges

__all__ = ["flatten", "mesh_edges", "FlatPieceResult", "METHODS", "DEFAULT_AREA_TOLERANCE",
           "DEFAULT_TOL", "DEFAULT_MAX_ITERATIONS", "STAGE", "STALL_WINDOW", "TIE_TOLERANCE",
           "LBFGS_MEMORY", "DEGENERATE_ASPECT", "BAND_TURNING"]
