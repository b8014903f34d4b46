"""The global solver: the area band, the objective (springs plus a flip barrier), the
preconditioned L-BFGS minimiser with the area bound as an active set, and the untangling
of a folded start."""

import numpy as np
import scipy.sparse as sp

from MTMWorkbench.errors import GeometryError
from MTMWorkbench.core.flattening.common import STAGE, STALL_WINDOW, TIE_TOLERANCE
from MTMWorkbench.core.flattening.energy import (area_gradient, enclosed_area, flip_roots,
                                                 start_area)

LBFGS_MEMORY = 8


class AreaBand:
    """Scale a flat piece into the allowed area band [low, high] (mm^2)."""

    def __init__(self, area_3d, tolerance):
        # A hair inside the bound so that rounding never reports an error past it.
        margin = tolerance * (1.0 - 1e-9)
        self.area_3d = area_3d
        self.low = area_3d * (1.0 - margin)
        self.high = area_3d * (1.0 + margin)

    def scale(self, area):
        if area < self.low:
            return np.sqrt(self.low / area)
        if area > self.high:
            return np.sqrt(self.high / area)
        return 1.0


def _lbfgs_direction(grad, history, precondition):
    q = grad.ravel().copy()
    alphas = []
    for s, y, rho in reversed(history):
        alpha = rho * np.dot(s, q)
        q -= alpha * y
        alphas.append(alpha)
    r = precondition(q.reshape(-1, 2)).ravel()
    for (s, y, rho), alpha in zip(history, reversed(alphas)):
        beta = rho * np.dot(y, r)
        r += (alpha - beta) * s
    return -r.reshape(-1, 2)


def _difference_matrix(n, start, end):
    """Sparse (p, n) matrix whose product with uv (n, 2) is uv[end] - uv[start]."""
    p = len(start)
    return sp.csr_matrix((np.tile([-1.0, 1.0], p),
                          (np.repeat(np.arange(p), 2), np.stack([start, end], 1).ravel())),
                         shape=(p, n))


class Objective:
    """Spring energy of eq. 1 plus a flip barrier, with sparse difference matrices.

    The barrier acts on triangles squeezed below ``threshold`` of their 3D area. The
    spring energy alone is lowest with some triangles folded over (the issue's peer
    table: 221 flips), and a line search that merely stops short of the first flip then
    crawls towards that fold forever. The term ``w (x - 1 - log x)``, x = area /
    (threshold area_3d), is zero and flat at the threshold, grows like -log(area) below
    and keeps every triangle open; elsewhere it leaves the minimiser alone.
    """

    def __init__(self, springs, triangles, triangle_edges, areas_3d, threshold=0.25,
                 untangle=0.0):
        n = springs.n
        self.n = n
        self.springs = springs
        self.edge_diff = _difference_matrix(n, springs.i, springs.j)
        self.edge_diff_t = self.edge_diff.T.tocsr()
        self.side1 = _difference_matrix(n, triangles[:, 0], triangles[:, 1])
        self.side2 = _difference_matrix(n, triangles[:, 0], triangles[:, 2])
        self.triangles = triangles
        self.area_3d = areas_3d
        # Barrier weight: the triangle's mean edge stiffness k/l times its area.
        self.weight = springs.k_over_rest[triangle_edges].mean(axis=1) * areas_3d
        self.threshold = threshold
        # Untangling (a folded start): instead of the barrier, a finite penalty
        # untangle * w (threshold - ratio)^2 that pulls folded triangles open.
        self.untangle = untangle
        self.lines = springs.lines

    def value(self, x):
        """Objective at x (n, 2) and a cache for :meth:`gradient` and step bounds."""
        d = self.edge_diff @ x
        length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
        stretch = length - self.springs.rest
        energy = 0.5 * float(np.dot(self.springs.k_over_rest, stretch * stretch))
        held = None
        if self.lines is not None:
            held = self.lines.stretch(x)
            energy += self.lines.energy(held)
        side1, side2 = self.side1 @ x, self.side2 @ x
        ratio = 0.5 * (side1[:, 0] * side2[:, 1] - side1[:, 1] * side2[:, 0]) / self.area_3d
        near = np.flatnonzero(ratio < self.threshold)
        squeeze = ratio[near] / self.threshold
        if self.untangle:
            energy += self.untangle * float(np.sum(self.weight[near] * (1.0 - squeeze) ** 2))
        elif len(near):
            if np.any(squeeze <= 0):
                return np.inf, None
            energy += float(np.sum(self.weight[near] * (squeeze - 1.0 - np.log(squeeze))))
        return energy, (x, d, length, stretch, side1, side2, near, squeeze, ratio, held)

    def gradient(self, cache):
        x, d, length, stretch, _, _, near, squeeze, _, held = cache
        force = (self.springs.k_over_rest * stretch / np.maximum(length, 1e-300))[:, None] * d
        grad = self.edge_diff_t @ force
        if held is not None:
            grad += self.lines.gradient(held)
        if len(near):
            # d/d(area) of the barrier w (x - 1 - log x) (or of the penalty), then
            # d(area)/d(corner) = 1/2 R(next - prev) with R(x, y) = (y, -x).
            if self.untangle:
                slope = -2.0 * self.untangle * (1.0 - squeeze)
            else:
                slope = 1.0 - 1.0 / squeeze
            coef = self.weight[near] * slope / (self.threshold * self.area_3d[near])
            corners = self.triangles[near]
            p = x[corners]
            for slot in range(3):
                diff = p[:, (slot + 1) % 3] - p[:, (slot + 2) % 3]
                grad[:, 0] += np.bincount(corners[:, slot], 0.5 * coef * diff[:, 1], self.n)
                grad[:, 1] -= np.bincount(corners[:, slot], 0.5 * coef * diff[:, 0], self.n)
        return grad

    def roots(self, cache, direction):
        return flip_roots(cache[4], cache[5], self.side1 @ direction, self.side2 @ direction)

    def max_step(self, cache, direction, fraction=0.8):
        """Largest step in (0, 1] along ``direction`` (times ``fraction``) with no new
        flip (any step while untangling)."""
        if self.untangle:
            return 1.0
        return min(1.0, fraction * float(self.roots(cache, direction).min()))

    def folded(self, cache):
        """Triangles collapsed or reversed, at the point ``cache`` was made for."""
        return int(np.sum(cache[8] <= TIE_TOLERANCE))


def solve_global(uv, objective, precondition, boundary, band, max_iterations, tol,
                 move_bound, stop_when=None):
    """Minimise the spring energy with the area inside ``band`` and no flipped triangle.

    L-BFGS preconditioned by the factorised spring Laplacian (an upper bound of the
    spring Hessian), on springs plus the flip barrier of :class:`Objective`. The area
    bound is an active set: while the energy pulls the area out of the band, the piece is
    parametrised as ``s(y) y`` with s scaling it exactly onto the band edge (area is
    homogeneous of degree 2) and the step keeps the area to first order; the bound is
    released when the multiplier changes sign. No step goes past the first triangle flip
    (exact root of each triangle's area along the step). ``stop_when(objective, cache)``
    may end the run early (counted as converged). Returns uv, iterations, converged.
    """
    n = len(uv)
    springs = objective.springs

    def evaluate(y, edge):
        area = enclosed_area(y, boundary)
        if area <= 0:
            return np.inf, None, None
        x = y * (band.scale(area) if edge is None else np.sqrt(edge / area))
        energy, cache = objective.value(x)
        return energy, cache, enclosed_area(x, boundary)

    def multiplier(x, grad, area):
        return float(np.vdot(grad, x)) / (2.0 * area)  # dW/dA along a scaling

    def edge_to_hold(x, grad, area, current):
        """Band edge the area must stay on, or None when it may move freely."""
        lam = multiplier(x, grad, area)
        if current is not None:
            keep = lam > 0 if current == band.low else lam < 0
            return current if keep else None
        if area <= band.low * (1 + 1e-10) and lam > 0:
            return band.low
        if area >= band.high * (1 - 1e-10) and lam < 0:
            return band.high
        return None

    def held_gradient(x, grad, area, edge):
        if edge is None:
            return grad
        return grad - multiplier(x, grad, area) * area_gradient(x, boundary, n)

    def keep_area(direction, x, area):
        """Remove the first-order area change (a multiple of x, a pure scaling)."""
        change = float(np.vdot(area_gradient(x, boundary, n), direction))
        return direction - (change / (2.0 * area)) * x

    start_area(uv, boundary, band)
    energy, cache, area = evaluate(uv, None)
    if not np.isfinite(energy):
        raise GeometryError(STAGE, "the initial flattening has folded triangles")
    if stop_when is not None and stop_when(objective, cache):
        return cache[0], 0, True
    x = cache[0]
    grad = objective.gradient(cache)
    edge = edge_to_hold(x, grad, area, None)
    gtilde = held_gradient(x, grad, area, edge)
    history = []
    energy_floor = 1e-20 * float(np.sum(springs.k * springs.rest))
    converged = False
    iteration = 0
    recent = [energy]
    while iteration < max_iterations:
        direction = _lbfgs_direction(gtilde, history, precondition)
        if edge is not None:
            direction = keep_area(direction, x, area)
        slope = float(np.vdot(gtilde, direction))
        if slope >= 0:  # stale memory: fall back to the preconditioned gradient
            history.clear()
            direction = -precondition(gtilde)
            if edge is not None:
                direction = keep_area(direction, x, area)
            slope = float(np.vdot(gtilde, direction))
        if -slope <= 1e-12 * energy + energy_floor:
            converged = True  # at the minimum to rounding (developable pieces)
            break
        if len(recent) > STALL_WINDOW and recent[-1 - STALL_WINDOW] - energy <= tol * energy:
            converged = True  # the last STALL_WINDOW steps gained less than tol
            break
        step = objective.max_step(cache, direction)
        if move_bound is not None:
            longest = float(np.sqrt(np.max(np.einsum("ij,ij->i", direction, direction))))
            step = min(step, move_bound / max(longest, 1e-300))
        accepted = False
        while step > 1e-12:
            trial = evaluate(x + step * direction, edge)
            if trial[0] <= energy + 1e-4 * step * slope:
                accepted = True
                break
            # Backtrack to the minimum of the quadratic through E(0), E'(0), E(step).
            curvature = trial[0] - energy - slope * step
            guess = -slope * step * step / (2.0 * curvature) if np.isfinite(curvature) else 0.0
            step = min(max(guess, 0.1 * step), 0.5 * step)
        iteration += 1
        if not accepted:
            if history:
                history.clear()
                continue
            break
        new_energy, new_cache, new_area = trial
        new_x = new_cache[0]
        new_grad = objective.gradient(new_cache)
        new_edge = edge_to_hold(new_x, new_grad, new_area, edge)
        new_gtilde = held_gradient(new_x, new_grad, new_area, new_edge)
        if new_edge != edge:
            history.clear()
        else:
            s = (new_x - x).ravel()
            y = (new_gtilde - gtilde).ravel()
            sy = float(np.dot(s, y))
            if sy > 1e-12 * float(np.dot(y, y)):
                history.append((s, y, 1.0 / sy))
                if len(history) > LBFGS_MEMORY:
                    history.pop(0)
        energy, cache, x, area, gtilde, edge = (new_energy, new_cache, new_x, new_area,
                                                new_gtilde, new_edge)
        recent.append(energy)
        if stop_when is not None and stop_when(objective, cache):
            converged = True
            break
    return x, iteration, converged


def untangle(uv, springs, topo, triangle_areas, precondition, band,
             strengths=(10.0, 100.0, 1000.0), steps=40):
    """Open the triangles a start has folded: minimise springs plus a finite penalty on
    squeezed or reversed triangles (no flip guard) until none is reversed, with a
    stronger penalty each round. Returns uv, success."""
    for strength in strengths:
        objective = Objective(springs, topo.triangles, topo.triangle_edges, triangle_areas,
                              untangle=strength)
        uv, _, unfolded = solve_global(uv, objective, precondition, topo.boundary_halfedges,
                                       band, steps, 0.0, None,
                                       stop_when=lambda o, c: o.folded(c) == 0)
        if unfolded:
            return uv, True
    return uv, False
