"""Advancing-front surface meshing of pattern pieces (pure numpy/scipy, no FreeCAD).

- :mod:`.surfaces`: the surface protocol ``evaluate(uv) -> (xyz, du, dv)`` and analytic
  surfaces with exact areas.
- :mod:`.boundary`: trim loops of named edges, discretised with a 3D spacing h; an
  :class:`~.boundary.EdgeBook` discretises each seam once so neighbouring pieces conform.
- :mod:`.advancing_front`: the mesher, :func:`~.advancing_front.mesh_piece`.
- :mod:`.quality`: angles, areas, validity checks, edge swaps and smoothing.
- :mod:`.sizing`: curvature and a size function bounding flat triangles' area deficit.
"""

from MTMWorkbench.core.meshing.advancing_front import PieceMeshResult, mesh_boundary, mesh_piece
from MTMWorkbench.core.meshing.boundary import (Boundary, EdgeBook, TrimEdge,
                                                discretise_boundary)
from MTMWorkbench.core.meshing.sizing import curvature_size

__all__ = ["PieceMeshResult", "mesh_piece", "mesh_boundary", "TrimEdge", "EdgeBook", "Boundary",
           "discretise_boundary", "curvature_size"]
