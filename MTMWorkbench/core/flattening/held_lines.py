"""Lines across a piece held at their length, as a tape measure reads them: a body level
(the bust line) crosses the piece's triangles, not its edges, so it gets a term of its own.

A level is a chain of segments, one in each triangle it crosses (see
:class:`MTMWorkbench.core.level_lines.LevelLine`). A segment's vector is linear in the flat
positions (its ends are fixed fractions along mesh edges), so the segments are the rows of
a sparse matrix ``M`` (q, n): ``M @ uv`` gives them on the pattern. Each line's whole length
``S = sum |M_r uv|`` is held like one strut of eq. 1, ``1/2 k (S - L)^2 / L`` (``L`` its 3D
length, ``k`` :data:`~MTMWorkbench.defaults.HELD_LINE_STIFFNESS` times the mesh's mean EA):
the girth along the level is held, and how it is shared out along the line is left to the
fabric. Holding each segment instead made every triangle along the line stiff across, and
where the body is curved both ways the misfit gathered round them (a heavy woman's front
side in scheme B: 63 % largest edge strain, 45 % holding the whole line, 35 % not holding it).

Why hold them: a piece's outline is held at its length, and where the body is curved both
ways the inside gave instead. On a dome whose rim keeps its length the lines across the
apex come out short, so scheme A's front lay 5.8 % short along the bust line on the sample
though its seams matched to 0.1 %: the girth the garment is cut for.
"""

import numpy as np
import scipy.sparse as sp

#: Segments shorter than this fraction of the mesh's median edge are left out: they carry
#: no length.
SHORTEST_SEGMENT = 1e-3


class LineStruts:
    """Held lines, each as one strut along its whole length.

    Parameters
    ----------
    lines : sequence of LevelLine
    vertices : ndarray, shape (n, 3)
        The 3D positions the rest lengths are measured on, mm.
    stiffness : float
        EA of each line.
    shortest : float
        Segments shorter than this (mm) are left out.
    """

    def __init__(self, lines, vertices, stiffness, shortest):
        n = len(vertices)
        rows, cols, values, owner = [], [], [], []
        count = 0
        for number, line in enumerate(lines):
            q = len(line)
            r = count + np.arange(q)
            owner.append(np.full(q, number))
            for edges, t, sign in ((line.start, line.t0, -1.0), (line.end, line.t1, 1.0)):
                rows += [r, r]
                cols += [edges[:, 0], edges[:, 1]]
                values += [sign * (1.0 - t), sign * t]
            count += q
        if count:
            matrix = sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                                   shape=(count, n))
        else:
            matrix = sp.csr_matrix((0, n))
        segment_rest = np.linalg.norm(matrix @ vertices, axis=1)
        keep = segment_rest > shortest
        self.matrix = matrix[keep]
        self.matrix_t = self.matrix.T.tocsr()
        self.owner = np.concatenate(owner)[keep] if owner else np.zeros(0, dtype=np.int64)
        self.rest = np.bincount(self.owner, segment_rest[keep], minlength=len(lines))
        self.k_over_rest = float(stiffness) / np.maximum(self.rest, 1e-300)
        self.n = n

    def __len__(self):
        return len(self.rest)

    def lengths(self, uv):
        """Each line's length at ``uv`` (n, 2), shape (lines,)."""
        return self.stretch(uv)[2] + self.rest

    def stretch(self, uv):
        """At ``uv`` (n, 2): (segment vectors (q, 2), segment lengths (q,), each line's
        length minus its rest length (lines,))."""
        d = self.matrix @ uv
        length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
        return d, length, np.bincount(self.owner, length, minlength=len(self.rest)) - self.rest

    def energy(self, stretched):
        return 0.5 * float(np.dot(self.k_over_rest, stretched[2] * stretched[2]))

    def gradient(self, stretched):
        d, length, stretch = stretched
        coef = (self.k_over_rest * stretch)[self.owner]
        return self.matrix_t @ ((coef / np.maximum(length, 1e-300))[:, None] * d)
