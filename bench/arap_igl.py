"""libigl's ARAP parametrisation of one mesh, run by ``bench/flatten.py`` in its own venv.

    <venv>/bin/python bench/arap_igl.py FOLDER [ITERATIONS]

Reads ``FOLDER/vertices.npy`` (n, 3) and ``FOLDER/triangles.npy`` (m, 3), writes
``FOLDER/uv.npy`` (n, 2) and ``FOLDER/times.json`` (seconds of the harmonic initial
guess, of ``arap_precomputation`` and of ``arap_solve``, and libigl's version).

Libigl's tutorial 503 (ARAP parametrisation): the boundary loop mapped to a circle, the
harmonic map as initial guess, 100 local/global iterations of the per-triangle ARAP energy
with the boundary free. Two changes, both because the tutorial's mesh is of unit size and
these are in millimetres: the initial guess is scaled to the piece's 3D area, and instead
of the tutorial's dynamics term (an inertia ``M / h^2`` towards the initial guess whose
weight grows with the mesh's scale; on a patch in mm it keeps the unit circle and folds
about half the triangles) one vertex is pinned, which only removes the translation.
Needs only numpy and libigl (PyPI ``libigl``), not this project.
"""

import json
import os
import sys
import time

import igl
import numpy as np

ITERATIONS = 100  # as tutorial 503


def arap(vertices, triangles, iterations=ITERATIONS):
    """ARAP parametrisation of a disc-like mesh, boundary free.

    Parameters
    ----------
    vertices : ndarray, shape (n, 3), float64
    triangles : ndarray, shape (m, 3), int64
    iterations : int
        Local/global iterations of ``arap_solve``.

    Returns
    -------
    uv : ndarray, shape (n, 2)
    times : dict
        Seconds of ``"initial"`` (boundary loop, circle, harmonic map),
        ``"precomputation"`` and ``"solve"``.
    """
    start = time.perf_counter()
    loop = igl.boundary_loop(triangles)
    circle = igl.map_vertices_to_circle(vertices, loop.astype(np.int32))
    guess = igl.harmonic(vertices, triangles, loop.astype(np.int64), circle, 1)
    p = vertices[triangles]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    guess = np.ascontiguousarray(guess * np.sqrt(area / np.pi))
    initial = time.perf_counter()
    data = igl.ARAPData()
    data.with_dynamics = False
    data.max_iter = iterations
    pinned = loop[:1].astype(np.int32)
    igl.arap_precomputation(vertices, triangles, 2, pinned, data)
    precomputed = time.perf_counter()
    uv = igl.arap_solve(guess[pinned], data, guess)
    solved = time.perf_counter()
    return np.asarray(uv), {"initial": initial - start, "precomputation": precomputed - initial,
                            "solve": solved - precomputed}


def main():
    folder = sys.argv[1]
    iterations = int(sys.argv[2]) if len(sys.argv) > 2 else ITERATIONS
    vertices = np.ascontiguousarray(np.load(os.path.join(folder, "vertices.npy")), dtype=np.float64)
    triangles = np.ascontiguousarray(np.load(os.path.join(folder, "triangles.npy")), dtype=np.int64)
    uv, times = arap(vertices, triangles, iterations)
    np.save(os.path.join(folder, "uv.npy"), uv)
    try:
        from importlib.metadata import version
        times["libigl"] = version("libigl")
    except Exception:  # the version is only printed
        times["libigl"] = "?"
    with open(os.path.join(folder, "times.json"), "w") as out:
        json.dump(times, out)


if __name__ == "__main__":
    main()
