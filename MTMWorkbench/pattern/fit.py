"""How a pattern fits, measured as a pattern maker does: lengths along body levels, the
angles where sewn lines meet, and how far seams run off the grain.

- :func:`level_lengths`: a horizontal body level (the waist, the bust, ...) through one
  piece, its length on the 3D mesh and on the flat pattern (the same triangles, mapped).
- :func:`outline_angle`: a pattern outline's inside angle at a corner.
- :func:`junction_angle`: the angle two pieces' outlines make where a seam ends, as sewn
  (the sum of their inside angles there; a fold's mirror twin counts twice): a neckline,
  armhole, waist or hem runs on smoothly through the seam at 180 degrees.
- :func:`grain_angle`: how far a seam's chord turns from the grain line (0-90 degrees).

Pure numpy. Lengths in mm, angles in degrees.
"""

import numpy as np

from MTMWorkbench.core.level_lines import level_line
from MTMWorkbench.core.schemes import stretch_name

#: Outline directions at a corner are read this far along the outline from it, mm: past
#: the mesh's last few edges, short of the stretch's own curving.
CORNER_REACH_MM = 8.0


def level_lengths(vertices, triangles, uv, height):
    """Length of the level ``z = height`` across a flattened piece, in 3D and on the pattern.

    Each triangle the plane crosses holds one straight segment of the level; the segment's
    ends are mapped to the pattern by the same edge parameters (the flattening is linear on
    each triangle; see :mod:`MTMWorkbench.core.level_lines`).

    Parameters
    ----------
    vertices : ndarray, shape (n, 3)
        The piece's 3D mesh, mm (body frame, z up).
    triangles : ndarray, shape (m, 3)
    uv : ndarray, shape (n, 2)
        The flattened vertices, mm.
    height : float
        The level, mm.

    Returns
    -------
    length_3d, length_2d : float
        mm; both 0 where the level misses the piece. A vertex on the level counts as above
        it, so a level along the piece's top edge is counted (by the triangles below it)
        and one along its bottom edge is not: take such a level a little inside.
    """
    line = level_line(vertices, triangles, height)
    if not len(line):
        return 0.0, 0.0
    return line.length(vertices), line.length(uv)


def _along(polygon, start, distance, step):
    """The point ``distance`` mm along the closed ``polygon`` from vertex ``start``, walking
    forward (``step`` = 1) or backward (-1)."""
    n = len(polygon)
    walked, index = 0.0, start
    for _ in range(n):
        following = (index + step) % n
        edge = float(np.linalg.norm(polygon[following] - polygon[index]))
        if walked + edge >= distance and edge > 0.0:
            return polygon[index] + (distance - walked) / edge * (polygon[following] - polygon[index])
        walked += edge
        index = following
    return polygon[index]


def outline_angle(polygon, corner, reach=CORNER_REACH_MM):
    """Inside angle of a counter-clockwise outline at the vertex nearest ``corner``, degrees.

    Parameters
    ----------
    polygon : ndarray, shape (n, 2)
        Closed outline (first point not repeated), counter-clockwise, mm.
    corner : array_like, shape (2,)
    reach : float
        The two directions are the chords to the outline's points this far along it each
        way, mm (a mesh's last short edges at a corner are noise).

    Returns
    -------
    float
        In [0, 360): 90 at a square corner, 180 where the outline runs straight on.
    """
    polygon = np.asarray(polygon, dtype=np.float64)
    index = int(np.argmin(np.linalg.norm(polygon - np.asarray(corner, dtype=np.float64), axis=1)))
    here = polygon[index]
    ahead = _along(polygon, index, reach, +1) - here
    behind = _along(polygon, index, reach, -1) - here
    # Counter-clockwise, the inside lies to the left: from the way ahead round to the way back.
    angle = np.degrees(np.arctan2(ahead[0] * behind[1] - ahead[1] * behind[0], ahead @ behind))
    return float(angle % 360.0)


def junction_angle(angle_a, angle_b=None):
    """The angle two outlines make where a seam ends, as sewn, degrees.

    ``angle_a`` and ``angle_b`` are the two pieces' inside angles at the seam's end
    (:func:`outline_angle`); for a fold (the piece meets its own mirror image) give only
    ``angle_a``, which counts twice.
    """
    return float(2.0 * angle_a if angle_b is None else angle_a + angle_b)


def grain_angle(grain, chord):
    """How far a seam's chord turns from the grain line, degrees in [0, 90].

    Parameters
    ----------
    grain : array_like, shape (2, 2) or (2,)
        The grain line (from its first to its second point) or its direction.
    chord : array_like, shape (k, 2)
        The seam's polyline on the pattern; its first and last points give its direction.
    """
    grain = np.asarray(grain, dtype=np.float64)
    direction = grain[1] - grain[0] if grain.ndim == 2 else grain
    chord = np.asarray(chord, dtype=np.float64)
    along = chord[-1] - chord[0]
    cosine = abs(direction @ along) / (np.linalg.norm(direction) * np.linalg.norm(along))
    return float(np.degrees(np.arccos(np.clip(cosine, 0.0, 1.0))))


def fit_tables(scheme, meshes, pieces, levels, ease=None):
    """The report's ``levels``, ``junctions`` and ``grain`` rows of a flattened scheme.

    Parameters
    ----------
    scheme : MTMWorkbench.core.schemes.Scheme
    meshes : dict piece name -> (vertices (n, 3), triangles (m, 3), uv (n, 2))
        Each piece's 3D mesh and its flattening, mm.
    pieces : sequence of MTMWorkbench.pattern.types.PatternPiece
        The pattern pieces (their net lines, corner landmarks and grain lines).
    levels : dict name -> float
        Body levels to measure (``"waist"``: height in mm); a level that crosses no piece
        is left out.
    ease : dict name -> float, optional
        The girth ease meant at each level, mm (``ease_target_mm``; default 0).

    Returns
    -------
    levels, junctions, grain : list of dict
        See :func:`MTMWorkbench.pattern.report.make_report`.
    """
    by_name = {piece.name: piece for piece in pieces}
    level_rows = []
    for name, height in levels.items():
        lengths = [level_lengths(*meshes[piece], height) for piece in meshes]
        length_3d, length_2d = (sum(pair[k] for pair in lengths) for k in (0, 1))
        if length_3d > 0.0:
            level_rows.append({"name": name, "z_mm": float(height), "length_3d_mm": length_3d,
                               "length_2d_mm": length_2d, "ease_mm": 2.0 * (length_2d - length_3d),
                               "ease_target_mm": float((ease or {}).get(name, 0.0))})
    junctions, seen = [], set()

    def junction(at, names):
        key = (at, tuple(names))
        if key in seen:
            return
        seen.add(key)
        angles = [outline_angle(by_name[n].net, by_name[n].landmarks[at]) for n in names]
        junctions.append({"at": at, "pieces": list(names), "angle_deg": junction_angle(*angles)})

    for seam in scheme.seams:
        for end in (seam.start, seam.end):
            junction(end, [seam.a, seam.b])
    for fold in scheme.folds:
        for end in (fold.stretch.start, fold.stretch.end):
            junction(end, [fold.piece])
    grain_rows = []
    for seam in scheme.seams:
        for side in seam.sides:
            piece = by_name[side.piece]
            grain_rows.append({"piece": side.piece, "seam": seam.name, "class": seam.seam_class or "",
                               "angle_deg": grain_angle(piece.grain, seam_chord(scheme, piece, seam))})
    return level_rows, junctions, grain_rows


def seam_chord(scheme, piece, seam):
    """The seam's chord on a pattern piece, shape (2, 2): from its start to its end, or,
    where an open dart's mouth splits it (a side bust dart), its longer part's. A pattern
    maker checks the grain there: the short part above a side bust dart turns with the
    dart, and the chord across the open dart would count its opening as the seam's turn
    (a woman's front: 18 degrees off the grain across a 31-degree dart, 8 along the seam
    below it); the flattening puts that longer part on the grain too."""
    ends = (seam.start, seam.end)
    parts = []
    for dart in scheme.darts:
        if dart.piece == piece.name and set(dart.edge) == set(ends):
            m1, _, m2 = dart.corners
            parts += [piece.stretches[key] for key in (stretch_name(e, m) for e in ends for m in (m1, m2))
                      if key in piece.stretches]
    if not parts:
        return np.array([piece.landmarks[seam.start], piece.landmarks[seam.end]])
    longest = max(parts, key=lambda line: float(np.linalg.norm(np.diff(line, axis=0), axis=1).sum()))
    return np.array([longest[0], longest[-1]])
