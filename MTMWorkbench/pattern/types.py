"""The pattern: pattern pieces laid out in the plane (mm), ready for the file writers."""

import re
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

import numpy as np


@dataclass
class Notch:
    """A notch (balance mark) on the net line.

    Attributes
    ----------
    point : ndarray, shape (2,)
        Where the notch sits on the net line (mm).
    direction : ndarray, shape (2,)
        Unit vector from the net line outwards, across the seam allowance.
    name : str
        What it marks: a landmark (``"BP"``) or a seam end (``"side:SXP"``).
    """

    point: np.ndarray
    direction: np.ndarray
    name: str = ""


@dataclass
class PatternPiece:
    """One flat piece as a pattern maker draws it.

    All coordinates are mm in the pattern plane, in the piece's own frame until
    :func:`MTMWorkbench.pattern.layout.layout` places it.

    Attributes
    ----------
    name : str
        Stable piece name from the scheme (``"front"``, ``"back-side"``...).
    net : ndarray, shape (n, 2)
        The net (sew) line, a closed polygon, counter-clockwise, first point not repeated.
    cut : ndarray, shape (m, 2)
        The cut line: ``net`` offset outwards by ``seam_allowance`` (equal to ``net`` when
        the allowance is 0), except along the ``fold``, where it runs on the fold itself.
        Closed, counter-clockwise, first point not repeated.
    seam_allowance : float
        mm: the allowance of every stretch that ``allowances`` does not name.
    allowances : dict str -> float
        Stretch name -> its own allowance, mm (none on the fold); empty: ``seam_allowance``
        everywhere.
    stretches : dict str -> ndarray, shape (k, 2)
        The net line split at the landmarks: boundary stretch name (``"SNP-SP"``, the two
        landmark names sorted) -> polyline along the net line.
    internal_lines : dict str -> ndarray, shape (k, 2)
        Feature lines inside the piece (construction lines), polylines.
    landmarks : dict str -> ndarray, shape (2,)
        Landmarks on or inside the piece.
    grain : ndarray, shape (2, 2)
        The grain line, from its first to its second point.
    notches : list of Notch
        One per mark of the seam line; see `double_notches` for how they are drawn.
    double_notches : bool
        Each notch is drawn as two (a back piece, by convention; see
        :func:`MTMWorkbench.pattern.notches.drawn_notches`).
    fold : str or None
        The stretch laid on the fold of the fabric (centre front / centre back), if any.
    cut_count : int
        How many to cut (1 on the fold, else 2 for a pair).
    label : list of str
        Text lines: piece name, scheme, body, size data.
    drill_holes : ndarray, shape (k, 2)
        Where a dart's stitching ends (its apex as cut) and the bust point where it lies
        inside the piece, each marked by a drill hole, mm.
    """

    name: str
    net: np.ndarray
    cut: np.ndarray
    seam_allowance: float = 0.0
    stretches: Dict[str, np.ndarray] = field(default_factory=dict)
    internal_lines: Dict[str, np.ndarray] = field(default_factory=dict)
    landmarks: Dict[str, np.ndarray] = field(default_factory=dict)
    grain: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    notches: List[Notch] = field(default_factory=list)
    fold: str = None
    cut_count: int = 2
    label: List[str] = field(default_factory=list)
    drill_holes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    allowances: Dict[str, float] = field(default_factory=dict)
    double_notches: bool = False

    def transformed(self, rotation, offset):
        """A copy moved by ``p -> rotation @ p + offset`` (rotation (2, 2), offset (2,))."""
        rotation = np.asarray(rotation, dtype=float)
        offset = np.asarray(offset, dtype=float)

        def move(points):
            return np.asarray(points, dtype=float) @ rotation.T + offset

        return PatternPiece(
            name=self.name, net=move(self.net), cut=move(self.cut), seam_allowance=self.seam_allowance,
            stretches={k: move(v) for k, v in self.stretches.items()},
            internal_lines={k: move(v) for k, v in self.internal_lines.items()},
            landmarks={k: move(v) for k, v in self.landmarks.items()},
            grain=move(self.grain),
            notches=[Notch(move(n.point), np.asarray(n.direction, dtype=float) @ rotation.T, n.name)
                     for n in self.notches],
            fold=self.fold, cut_count=self.cut_count, label=list(self.label),
            drill_holes=move(np.asarray(self.drill_holes, dtype=float).reshape(-1, 2)),
            allowances=dict(self.allowances), double_notches=self.double_notches)

    def bounds(self):
        """(xmin, ymin, xmax, ymax) of the cut line, mm."""
        return (*self.cut.min(axis=0), *self.cut.max(axis=0))


@dataclass
class Pattern:
    """The pieces of one scheme, laid out without overlap (mm).

    Attributes
    ----------
    pieces : list of PatternPiece
    scheme : str
    body : str
        Name of the scan the pattern was made from.
    size : str
        The size the files name (AAMA ``Size:``); empty: `size_name`'s default.
    customer : str
        Whom the pattern is made for (shown on the files where given).
    """

    pieces: List[PatternPiece]
    scheme: str = ""
    body: str = ""
    size: str = ""
    customer: str = ""

    def title(self):
        """One line naming the pattern: scheme, body, and the size and customer where given."""
        parts = [f"scheme {self.scheme}" if self.scheme else "", self.body,
                 f"size {self.size}" if self.size else "", f"for {self.customer}" if self.customer else ""]
        return " - ".join(p for p in parts if p) or "pattern"

    @property
    def size_name(self):
        """The size the files name: the one given, else the customer (a made-to-measure
        pattern's size is its customer), else the body's short id: its name's first word
        (``f01`` of ``f01_avg_young_female_scan_points``), at most 16 characters, since
        cutting systems show Size in narrow columns."""
        if self.size or self.customer:
            return (self.size or self.customer).strip()
        word = re.split(r"[\s_.-]+", str(self.body or "").strip())[0]
        return word[:16] or "MTM"

    def bounds(self) -> Tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) over every piece's cut line, mm."""
        boxes = np.array([p.bounds() for p in self.pieces])
        return (boxes[:, 0].min(), boxes[:, 1].min(), boxes[:, 2].max(), boxes[:, 3].max())
