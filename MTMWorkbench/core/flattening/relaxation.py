"""The method's node-by-node relaxation (eq. 3 and 4), by independent sets of nodes."""

import numpy as np

from MTMWorkbench.core.flattening.common import STALL_WINDOW
from MTMWorkbench.core.flattening.energy import enclosed_area


def _independent_sets(edges, n):
    """Colour classes of the vertex graph (no class holds both ends of an edge).

    Deterministic Jones-Plassmann rounds: an uncoloured vertex whose hashed priority is
    below all of its uncoloured neighbours' takes the smallest colour none of its
    neighbours has (kept as a bit mask), so the classes stay few (about the degree).
    Returns the list of classes (vertex indices) and the colour of every vertex.
    """
    i, j = edges[:, 0], edges[:, 1]
    priority = (np.arange(n, dtype=np.uint64) * np.uint64(2654435761)) % np.uint64(2 ** 32)
    priority = priority.astype(np.int64) * n + np.arange(n)  # unique
    colour = np.full(n, -1)
    taken = np.zeros(n, dtype=np.int64)  # bit c set: a neighbour has colour c
    ends = np.concatenate([i, j])
    others = np.concatenate([j, i])
    while (colour < 0).any():
        open_ = colour < 0
        both = open_[i] & open_[j]
        loses = np.zeros(n, dtype=bool)
        loses[i[both & (priority[j] < priority[i])]] = True
        loses[j[both & (priority[i] < priority[j])]] = True
        pick = open_ & ~loses
        mask = taken[pick]
        lowest_free = ~mask & (mask + 1)
        colour[pick] = np.round(np.log2(lowest_free.astype(np.float64))).astype(np.int64)
        tell = pick[ends]
        np.bitwise_or.at(taken, others[tell], np.left_shift(1, colour[ends[tell]]))
    classes = [np.flatnonzero(colour == c) for c in range(colour.max() + 1)]
    return classes, colour


def relax_nodes(uv, springs, triangles, boundary, band, max_sweeps, tol, move_bound,
                lines=None):
    """The method's node-wise energy relaxation (eq. 3 and 4), vectorised.

    Each node moves to lower its own energy W_i (eq. 3, its incident edges) by a
    projected 2x2 Newton step, at most ``move_bound`` long, halved until W_i drops and
    none of its triangles flips; the global area stays inside ``band`` (moves that push
    it out are shortened). Nodes of one independent set move together (they share no
    edge, so their moves do not interact: Gauss-Seidel by colour). With ``lines``
    (:class:`StraightLines`) a node on a straight path takes the 1D Newton step along its
    line and a node where two lines cross stays (a node cannot shift a whole line).
    Returns uv, sweeps, converged.
    """
    n = len(uv)
    edges = np.stack([springs.i, springs.j], axis=1)
    classes, colour = _independent_sets(edges, n)
    i, j = springs.i, springs.j
    plans = []
    for members in classes:
        local = np.full(n, -1)
        local[members] = np.arange(len(members))
        side_i, side_j = colour[i] == colour[members[0]], colour[j] == colour[members[0]]
        node = np.concatenate([local[i[side_i]], local[j[side_j]]])
        other = np.concatenate([j[side_i], i[side_j]])
        edge = np.concatenate([np.flatnonzero(side_i), np.flatnonzero(side_j)])
        corner_in = local[triangles]
        tri, slot = np.nonzero(corner_in >= 0)
        plans.append((members, node, other, springs.k_over_rest[edge], springs.rest[edge],
                      corner_in[tri, slot], triangles[tri, (slot + 1) % 3],
                      triangles[tri, (slot + 2) % 3]))

    def node_energy(p, plan):
        members, node, other, kr, rest = plan[:5]
        stretch = np.linalg.norm(p[node] - uv[other], axis=1) - rest
        return np.bincount(node, 0.5 * kr * stretch * stretch, len(members))

    def node_areas(p, plan):
        owner, nxt, prv = plan[5:]
        a, b = uv[nxt] - p[owner], uv[prv] - p[owner]
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    area = enclosed_area(uv, boundary)
    energy = springs.energy(uv)
    recent = [energy]
    converged = False
    sweep = 0
    while sweep < max_sweeps:
        for plan in plans:
            members, node, other, kr, rest, owner = plan[:6]
            m = len(members)
            p = uv[members]
            d = p[node] - uv[other]
            length = np.maximum(np.linalg.norm(d, axis=1), 1e-300)
            unit = d / length[:, None]
            stretch = length - rest
            g0 = np.bincount(node, kr * stretch * unit[:, 0], m)
            g1 = np.bincount(node, kr * stretch * unit[:, 1], m)
            lateral = np.maximum(0.0, 1.0 - rest / length)
            h00 = np.bincount(node, kr * ((1 - lateral) * unit[:, 0] ** 2 + lateral), m)
            h01 = np.bincount(node, kr * (1 - lateral) * unit[:, 0] * unit[:, 1], m)
            h11 = np.bincount(node, kr * ((1 - lateral) * unit[:, 1] ** 2 + lateral), m)
            h00, h11 = h00 * (1 + 1e-9), h11 * (1 + 1e-9)
            det = h00 * h11 - h01 * h01
            step = -np.stack([h11 * g0 - h01 * g1, h00 * g1 - h01 * g0], axis=1) / det[:, None]
            if lines is not None:
                on_lines = lines.paths_at[members]
                d = lines.slide[members]
                curvature = h00 * d[:, 0] ** 2 + 2 * h01 * d[:, 0] * d[:, 1] + h11 * d[:, 1] ** 2
                along = -(g0 * d[:, 0] + g1 * d[:, 1]) / np.where(on_lines == 1, curvature, 1.0)
                step = np.where(on_lines[:, None] == 0, step, along[:, None] * d)
            size = np.linalg.norm(step, axis=1)
            step *= np.minimum(1.0, move_bound / np.maximum(size, 1e-300))[:, None]
            before = node_energy(p, plan)
            old_areas = node_areas(p, plan)
            move = np.zeros((m, 2))
            pending = np.ones(m, dtype=bool)
            factor = 1.0
            for _ in range(5):
                trial = p + factor * step * pending[:, None]
                flipped = np.bincount(owner, node_areas(trial, plan) <= 0, m) > 0
                better = (node_energy(trial, plan) < before) & ~flipped & pending
                move[better] = factor * step[better]
                pending &= ~better
                if not pending.any():
                    break
                factor *= 0.5
            # Exact area change: a triangle's area is affine in each of its corners.
            gain = np.bincount(owner, node_areas(p + move, plan) - old_areas, m) * 0.5
            total = area + gain.sum()
            if total > band.high or total < band.low:
                # Shorten the moves that push the area out, just enough; a shortened
                # move that no longer lowers its node's energy is dropped.
                limit = band.high if total > band.high else band.low
                worse = gain > 0 if total > band.high else gain < 0
                push = gain[worse].sum()
                room = limit - area - gain[~worse].sum()
                shrink = float(np.clip(room / push, 0.0, 1.0)) if push else 0.0
                move[worse] *= shrink
                gain[worse] *= shrink
                drop = worse & (node_energy(p + move, plan) >= before)
                move[drop] = 0.0
                gain[drop] = 0.0
            uv[members] = p + move
            area += float(gain.sum())
        sweep += 1
        energy = springs.energy(uv)
        recent.append(energy)
        if energy <= 1e-20 * float(np.sum(springs.k * springs.rest)):
            converged = True
            break
        if len(recent) > STALL_WINDOW and recent[-1 - STALL_WINDOW] - energy <= tol * energy:
            converged = True
            break
    return uv, sweep, converged
