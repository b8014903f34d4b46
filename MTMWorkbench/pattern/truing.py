"""Trued seams: where two pieces are sewn, the lines that cross the seam run on smoothly.

A pattern maker trues a pattern by laying the pieces together along each seam and blending
the neckline, armhole, waist or hem across it, so that the sewn line has no point or dip
at the seam: front and back meet at 180 degrees, and a piece cut on the fold meets its
mirror image at 180 (it is square to the fold).

:func:`true_pattern` does that on the flattened pieces. At every seam end (and fold end)
it takes the pieces' inside angles there (:func:`MTMWorkbench.pattern.fit.outline_angle`),
shares what is missing to 180 degrees between the pieces whose line there is free (not a
seam or a fold itself), and turns the start of each free line about the corner by its
share: rigidly for :data:`HOLD_MM`, then blending back to the line as flattened by
:data:`BLEND_MM` along it (a smoothstep). Where no line at a seam end is free (four pieces
meet: scheme B's and C's princess seams cross the shoulder seam at P1), the seam that
crosses the junction turns instead, both its sides by the same blend, one opening its
piece's angle and the other closing its own, so its sides stay alike; the four angles there
add up to 360 degrees less the body's curvature, shared evenly by the two junctions across
from each other. Folds are never touched, nor seams elsewhere: those keep their lengths
exactly.

Pure numpy and shapely (for the cut line, through :func:`MTMWorkbench.pattern.piece.cut_line`).
"""

from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry import Point, Polygon

from MTMWorkbench.core.schemes import DART_CORNERS, dart_corner, stretch_name
from MTMWorkbench.pattern.fit import outline_angle
from MTMWorkbench.pattern.piece import NOTCH_TOLERANCE, cut_line, outward_normal, piece_cut_line, with_darts_closed
from MTMWorkbench.pattern.types import Notch

#: The free line turns rigidly about the corner this far along it, mm (past the reach the
#: junction's angle is read over).
HOLD_MM = 10.0
#: ... and is back on its flattened course this far along it, mm (at most half the line).
BLEND_MM = 40.0
#: A piece's share larger than this is not trued: the line would fold over, degrees.
MAX_TURN_DEG = 80.0


@dataclass
class Truing:
    """One free line turned at one corner."""

    piece: str
    at: str
    line: str
    turned_deg: float
    length_change_mm: float


def _stretch_from(piece, name, corner):
    """The stretch ``name`` of a piece as points running from ``corner`` outwards, and
    whether that is the net's own (counter-clockwise) direction."""
    points = np.asarray(piece.stretches[name], dtype=float)
    at = piece.landmarks[corner]
    if np.linalg.norm(points[0] - at) <= np.linalg.norm(points[-1] - at):
        return points, True
    return points[::-1], False


def _blend_weights(points):
    """1 for the first HOLD_MM, a smoothstep down to 0 at the blend's end, 0 beyond."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    blend = min(BLEND_MM, 0.5 * s[-1])
    hold = min(HOLD_MM, 0.25 * blend)
    t = np.clip((s - hold) / max(blend - hold, 1e-9), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def turned(points, turn_deg):
    """A line (k, 2) from its first point, turned about that point by ``turn_deg``
    (counter-clockwise positive) at its start and blended back to itself along it."""
    points = np.asarray(points, dtype=float)
    angle = np.radians(turn_deg) * _blend_weights(points)
    c, s = np.cos(angle), np.sin(angle)
    d = points - points[0]
    new = points[0] + np.c_[c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]]
    # Points past the blend keep their coordinates bit for bit (a + (b - a) need not be b):
    # the far corner is shared with the next stretch, and pieces find stretches by them.
    still = angle == 0.0
    still[0] = True
    new[still] = points[still]
    return new


def _free_line(piece, corner, fixed):
    """The one stretch at ``corner`` that is not in ``fixed`` (seams, folds) nor a dart's
    leg, or None. A dart's edge is cut in two at its mouth; the part at ``corner`` is free
    (a waistline from the side seam to a waist dart)."""
    at = piece.landmarks.get(corner)
    if at is None:
        return None
    touching = [name for name, pts in piece.stretches.items()
                if min(np.linalg.norm(pts[0] - at), np.linalg.norm(pts[-1] - at)) < 1e-6]
    free = [name for name in touching if name not in fixed and not _is_leg(name)]
    return free[0] if len(touching) == 2 and len(free) == 1 else None


def _is_leg(stretch):
    """Does the stretch run to a dart's apex (a leg, from its mouth or its twin)?"""
    return any(dart_corner(part) and part.endswith(DART_CORNERS[1]) for part in stretch.split("-"))


def _rebuilt(piece, changed):
    """The piece with some stretches replaced (name -> new points in the stretch's own
    order): net, cut line, landmarks and notches on them follow."""
    net = np.array(piece.net, dtype=float)
    index = {tuple(p): i for i, p in enumerate(net)}
    moved = {}
    for name, points in changed.items():
        for old, new in zip(piece.stretches[name], points):
            i = index[tuple(old)]
            moved[tuple(old)] = new
            net[i] = new
    stretches = {name: np.asarray(changed.get(name, pts), dtype=float) for name, pts in piece.stretches.items()}
    polygon = Polygon(net)
    if not polygon.is_valid or not polygon.area > 0:
        return None
    landmarks = {k: np.asarray(moved.get(tuple(v), v), dtype=float) for k, v in piece.landmarks.items()}
    notches = []
    scale = float(np.ptp(net, axis=0).max())
    for notch in piece.notches:
        if tuple(notch.point) in index:
            # a corner's notch follows its corner and stays square to the seam it marks (of
            # two seams ending there, each has its own): the corner's bisector is neither
            point = np.asarray(moved.get(tuple(notch.point), notch.point), dtype=float)
            notches.append(Notch(point, np.asarray(notch.direction, dtype=float), notch.name))
            continue
        point = np.asarray(notch.point, dtype=float)
        if polygon.exterior.distance(Point(point)) > NOTCH_TOLERANCE:
            point = np.array(polygon.exterior.interpolate(polygon.exterior.project(Point(point))).coords[0])
        notches.append(Notch(point, outward_normal(net, point, 1e-9 * scale), notch.name))
    # the cut line runs straight across a dart's mouth, as pattern_piece drew it
    darts = [(m1, m1[:-3] + ".apex", m1[:-3] + ".m2") for m1 in landmarks if m1.endswith(".m1")]
    closed = with_darts_closed(polygon, landmarks, [d for d in darts if all(c in landmarks for c in d)])
    if piece.allowances:
        cut = piece_cut_line(f"piece {piece.name}", closed, stretches, piece.fold, piece.allowances)
    else:
        cut = cut_line(f"piece {piece.name}", closed, piece.seam_allowance,
                       stretches[piece.fold] if piece.fold else None)
    return replace(piece, net=net, cut=cut, stretches=stretches, landmarks=landmarks, notches=notches)


#: Passes of truing: a blend shorter than the angle's reach leaves a little of the turn
#: to the next pass.
PASSES = 3
#: A junction within this of 180 degrees is left as it is, degrees.
TRUE_WITHIN_DEG = 0.5


def true_pattern(pieces, scheme):
    """The pattern pieces with every seam end trued (see the module docstring).

    Parameters
    ----------
    pieces : sequence of PatternPiece
        A scheme's pieces, each in its own frame (before layout).
    scheme : MTMWorkbench.core.schemes.Scheme

    Returns
    -------
    pieces : list of PatternPiece
        In the same order.
    truings : list of Truing
        Per piece and corner: the free line turned, by how much in all, and how its length
        changed.
    """
    fixed = {p.name: set() for p in pieces}
    ends = []
    for seam in scheme.seams:
        for side in seam.sides:
            fixed[side.piece].update(side.stretches)
        ends += [(end, [seam.a, seam.b]) for end in (seam.start, seam.end)]
    for fold in scheme.folds:
        fixed[fold.piece].add(fold.stretch.name)
        ends += [(end, [fold.piece]) for end in (fold.stretch.start, fold.stretch.end)]
    for dart in scheme.darts:  # a dart's mouth cuts its edge in two: a seam's parts stay seam
        if dart.piece in fixed and dart.edge_name in fixed[dart.piece]:
            m1, _, m2 = dart.corners
            fixed[dart.piece].update(stretch_name(c, m) for c in dart.edge for m in (m1, m2))
    pieces = list(pieces)
    done = {}  # (piece, corner, line) -> Truing
    crossing = _crossing_seams(scheme)
    for _ in range(PASSES):
        turns = _turns(pieces, ends, fixed, crossing)
        if not turns:
            break
        for k, piece in enumerate(pieces):
            for (name, corner, line), share in turns.items():
                if name != piece.name:
                    continue
                points, forward = _stretch_from(pieces[k], line, corner)
                # The inside angle opens when the line leaving the corner along the net
                # turns clockwise, or the line arriving at it turns counter-clockwise.
                new = turned(points, -share if forward else share)
                trued = _rebuilt(pieces[k], {line: new if forward else new[::-1]})
                if trued is None:
                    continue
                change = _length(new) - _length(points)
                before = done.get((name, corner, line), Truing(name, corner, line, 0.0, 0.0))
                done[(name, corner, line)] = Truing(name, corner, line, before.turned_deg + float(share),
                                                    before.length_change_mm + change)
                pieces[k] = trued
    return pieces, list(done.values())


def _length(points):
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def _crossing_seams(scheme):
    """(piece, stretch) -> (partner piece, partner's stretch) for every seam's stretch: the
    two sides of a seam, which turn together where another seam crosses them."""
    partners = {}
    for seam in scheme.seams:
        a, b = seam.sides
        for sa, sb in zip(a.stretches, b.stretches):
            partners[(a.piece, sa)] = (b.piece, sb)
            partners[(b.piece, sb)] = (a.piece, sa)
    return partners


def _touching(piece, corner):
    at = piece.landmarks[corner]
    return [name for name, pts in piece.stretches.items()
            if min(np.linalg.norm(pts[0] - at), np.linalg.norm(pts[-1] - at)) < 1e-6]


def _turns(pieces, ends, fixed, crossing):
    """(piece, corner, line) -> degrees to open the piece's inside angle there by, for every
    seam or fold end that is off 180 degrees: its free lines turn; where a seam end has none
    (four pieces meet: the princess seams cross the shoulder seam), the seam that crosses it
    turns, both its sides together, one opening its piece's angle as the other closes its
    own, so the crossing seam keeps its two sides alike."""
    by_name = {p.name: p for p in pieces}
    turns = {}

    def add(key, share):
        if key not in turns and abs(share) <= MAX_TURN_DEG:
            turns[key] = share

    for corner, names in ends:
        if any(corner not in by_name[n].landmarks for n in names):
            continue
        angles = [outline_angle(by_name[n].net, by_name[n].landmarks[corner]) for n in names]
        sewn = 2.0 * angles[0] if len(names) == 1 else sum(angles)
        if abs(sewn - 180.0) <= TRUE_WITHIN_DEG:
            continue
        free = [(n, _free_line(by_name[n], corner, fixed[n])) for n in names]
        free = [(n, line) for n, line in free if line is not None]
        if free:
            share = (180.0 - sewn) / (2.0 if len(names) == 1 else len(free))
            for n, line in free:
                add((n, corner, line), share)
            continue
        across = _lines_across(by_name, names, corner, crossing)
        if across:
            # The four angles there add up to 360 degrees less what the body's curvature
            # takes; this junction and the one across from it share that evenly.
            opposite = [by_name[partner] for _, (partner, _) in across]
            total = sewn + sum(outline_angle(p.net, p.landmarks[corner]) for p in opposite)
            share = (0.5 * total - sewn) / len(across)
            for (n, line), (partner, partner_line) in across:
                add((n, corner, line), share)
                add((partner, corner, partner_line), -share)
    return turns


def _lines_across(by_name, names, corner, crossing):
    """For a seam end between two pieces with no free line: per piece, its other line at
    the corner and that line's other side, when it is a seam to a piece meeting there too
    (no darts, no folds); empty unless both pieces have one."""
    if len(names) != 2:
        return []
    touching = {n: _touching(by_name[n], corner) for n in names}
    shared = set(touching[names[0]]) & set(touching[names[1]])
    across = []
    for n in names:
        others = [line for line in touching[n] if line not in shared]
        if len(touching[n]) != 2 or len(others) != 1 or any(map(dart_corner, others[0].split("-"))):
            return []
        partner = crossing.get((n, others[0]))
        if partner is None or partner[0] in names or corner not in by_name[partner[0]].landmarks:
            return []
        across.append(((n, others[0]), partner))
    return across
