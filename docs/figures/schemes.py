"""Draw docs/figures/schemes.png: the pieces of every built-in scheme on the sample body.

The half torso unrolled about the body's axis (horizontal: the angle from the centre front,
times 150 mm; vertical: height), so the centre front is on the left, the side seam in the
middle and the centre back on the right; each piece filled in its own colour and named. \
Run: ``/usr/bin/python3 docs/figures/schemes.py``.
"""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.cad.freecad_env import ensure_freecad  # noqa: E402

ensure_freecad()

import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from MTMWorkbench.cad.pieces import build_pieces  # noqa: E402
from MTMWorkbench.cad.torso_model import build_torso_model  # noqa: E402
from MTMWorkbench.core.body import load_body  # noqa: E402
from MTMWorkbench.core.schemes import list_schemes, load_scheme  # noqa: E402

SAMPLE = ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"
UNROLL_RADIUS_MM = 150.0
COLOURS = ["#8fb8de", "#f2b880", "#9fd39f", "#e89c9c", "#c3a6e0", "#e6d37a", "#9ad6d6", "#d9a3c7"]


def outline(face):
    """The face's outer wire as one closed polyline, mm."""
    points = face.OuterWire.discretize(Distance=2.0)
    return np.array([tuple(p) for p in points])


def main():
    model = build_torso_model(load_body(SAMPLE))
    schemes = list_schemes()
    figure = Figure(figsize=(3.2 * len(schemes), 4.6))
    FigureCanvasAgg(figure)
    for column, scheme_name in enumerate(schemes):
        pieces = build_pieces(model, load_scheme(scheme_name))
        axes = figure.add_subplot(1, len(schemes), column + 1)
        outlines = {name: outline(piece["face"]) for name, piece in pieces.items()}
        middle = np.vstack(list(outlines.values()))[:, 1].mean()
        for i, (name, xyz) in enumerate(outlines.items()):
            # |x|: points on the centre back must not jump between +pi and -pi
            x = UNROLL_RADIUS_MM * np.arctan2(np.abs(xyz[:, 0]), xyz[:, 1] - middle)
            axes.fill(x, xyz[:, 2], color=COLOURS[i % len(COLOURS)], edgecolor="k", linewidth=0.6)
            axes.text(x.mean(), xyz[:, 2].mean(), name, ha="center", va="center", fontsize=6, rotation=90)
        axes.set_title(f"scheme {scheme_name}: {len(pieces)} pieces", fontsize=9)
        axes.text(0.0, 0.01, "CF", transform=axes.transAxes, ha="left", fontsize=7)
        axes.text(1.0, 0.01, "CB", transform=axes.transAxes, ha="right", fontsize=7)
        axes.set_aspect("equal")
        axes.axis("off")
    figure.tight_layout()
    out = ROOT / "docs" / "figures" / "schemes.png"
    figure.savefig(out, dpi=130)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
