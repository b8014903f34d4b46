"""Lines across a piece held at their length, like its structure lines: a body level (the
bust line) crosses the piece's triangles, not its edges, so it gets struts of its own,
one per segment (see :class:`MTMWorkbench.core.level_lines.LevelLine`).

A segment's vector is linear in the flat positions (its ends are fixed fractions along
mesh edges), so each strut is one row of a sparse matrix ``M`` (q, n): ``M @ uv`` gives
the segments on the pattern. Energy as eq. 1, ``1/2 k (l2d - l3d)^2 / l3d``, with ``k`` the
structure lines' EA per unit, so a held line is as stiff as a seam of the same length.

Why: a piece's outline is held at its length, and where the body is curved both ways (a
bust) the inside gives instead. On a dome whose rim keeps its length the lines across
the apex come out short (the rim's 2D radius is its length over 2 pi, less than the
dome's), so scheme A's front lay 5.8 % short along the bust line on the sample though
its seams matched to 0.1 %: the girth the garment is cut for. Held, the bust line keeps
its length and the dome's excess goes into the darts and the up-and-down direction.
"""

import numpy as np
import scipy.sparse as sp

#: Segments shorter than this fraction of the mesh's median edge are left out: they carry
#: no length and their k / l would swamp the preconditioner.
SHORTEST_SEGMENT = 1e-3


class LineStruts:
    """Struts along held lines.

    Parameters
    ----------
    lines : sequence of LevelLine
    vertices : ndarray, shape (n, 3)
        The 3D positions the rest lengths are measured on, mm.
    stiffness : float
        EA of every strut.
    shortest : float
        Segments shorter than this (mm) are left out.
    """

    def __init__(self, lines, vertices, stiffness, shortest):
        n = len(vertices)
        rows, cols, values = [], [], []
        count = 0
        for line in lines:
            q = len(line)
            r = count + np.arange(q)
            for edges, t, sign in ((line.start, line.t0, -1.0), (line.end, line.t1, 1.0)):
                rows += [r, r]
                cols += [edges[:, 0], edges[:, 1]]
                values += [sign * (1.0 - t), sign * t]
            count += q
        matrix = sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                               shape=(count, n)) if count else sp.csr_matrix((0, n))
        rest = np.linalg.norm(matrix @ vertices, axis=1)
        keep = rest > shortest
        self.matrix = matrix[keep]
        self.matrix_t = self.matrix.T.tocsr()
        self.rest = rest[keep]
        self.k_over_rest = float(stiffness) / self.rest
        self.n = n

    def __len__(self):
        return len(self.rest)

    def stretch(self, uv):
        """The segments at ``uv`` (n, 2): (vectors (q, 2), lengths (q,), length - rest)."""
        d = self.matrix @ uv
        length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
        return d, length, length - self.rest

    def energy(self, stretched):
        return 0.5 * float(np.dot(self.k_over_rest, stretched[2] * stretched[2]))

    def gradient(self, stretched):
        d, length, stretch = stretched
        return self.matrix_t @ ((self.k_over_rest * stretch / np.maximum(length, 1e-300))[:, None] * d)

    def laplacian(self):
        """``M^T diag(k / l) M`` (n, n): the struts' share of the preconditioner."""
        return (self.matrix_t @ sp.diags(self.k_over_rest) @ self.matrix).tocsc()
