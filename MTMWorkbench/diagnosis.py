"""Diagnosis pictures: what each stage found on a scan, seen from the front, the side and the back.

:func:`diagnose` runs the stages of the torso chain one by one (read, clean and orient,
levels, measurements, sections, landmarks) and keeps everything found before the first
failure; :func:`figure` draws it with equal aspect in the body frame:

* the cleaned points as small grey dots (the outliers removed in red); between the crotch
  and the top of the sections, the torso points the extraction keeps in dark grey and the
  points it drops as arm in orange (:func:`point_classes`), and the armscye cut (the line
  through the armpit and the shoulder point) dashed;
* the levels as labelled horizontal lines: stature, neck, armpit right and left, bust, waist,
  hip, crotch (heights in mm);
* the armpit, shoulder and side neck points of the levels as open diamonds;
* the section stack's outlines (blue) and the landmarks (labelled gold markers; each view
  shows those on its side of the body);
* a title naming the scan, the stages passed and the failing stage with its one-line error.

Drawn with :class:`matplotlib.figure.Figure` on an Agg canvas (no pyplot), as in
:mod:`MTMWorkbench.pattern.strain_map`. The stages use only the public functions of
``core`` (and ``cad.torso_model`` for the landmarks, which needs FreeCAD); level attributes
are read with fallbacks, so a picture is drawn from whatever a stage found.
"""

import os
import shutil
import tempfile
import textwrap
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba_array
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.patheffects import withStroke

from MTMWorkbench.errors import MTMError
from MTMWorkbench.pattern.strain_map import png_bytes

STAGES = ("read", "clean", "levels", "measurements", "sections", "landmarks")

#: The pictures one diagnosis writes: one per view and the three side by side.
FILES = ("front.png", "side.png", "back.png", "diagnosis.png")

#: Views: (title, horizontal axis and sign, depth axis and sign towards the viewer).
VIEWS = {
    "front": ("front (the subject's right on the left)", (0, -1.0), (1, 1.0)),
    "side": ("right side (front to the right)", (1, 1.0), (0, 1.0)),
    "back": ("back", (0, 1.0), (1, -1.0)),
}

DPI = 100
PX_PER_MM_TARGET = 1400.0  # about this many pixels for the body's height
MIN_WIDTH_PX = 820.0  # a narrow view gets room on both sides, for the title and the legend
LABEL_ROOM_MM = 210.0  # room right of the body for the level labels
FONT = 9.0  # pt, labels
MAX_DRAWN_POINTS = 150_000  # more are thinned (every k-th): at 1400 px a body shows no more
ARM_STEP_MM = 2.0  # slab spacing of the arm classification

BODY, TORSO, ARM = 0, 1, 2
POINT_COLOURS = {BODY: "#a6a6a6", TORSO: "#505050", ARM: "#ff7f0e"}
OUTLIER_COLOUR = "#d62728"
ARM_CUT_COLOUR = "#8c2d04"
SECTION_COLOUR = "#1f77b4"
LANDMARK_COLOUR = "#ffd400"
LEVEL_COLOURS = {
    "stature": "#555555", "neck": "#17becf", "armpit": "#9467bd", "bust": "#e377c2",
    "waist": "#2ca02c", "hip": "#8c564b", "crotch": "#bcbd22",
}
SIDES = {"right": 1.0, "left": -1.0}


@dataclass
class Diagnosis:
    """What the stages found on one scan.

    Attributes
    ----------
    source : str
    points : ndarray (n, 3) or None
        The cleaned points, body-frame mm; the raw points in the file's axes when the
        clean stage failed (``oriented`` False).
    outliers : ndarray (k, 3) or None
        The points the cleaning removed, body frame.
    body, levels, measurements, stack : the stages' results (None where not reached)
    landmarks : dict name -> ndarray (3,)
    passed : list of str
        The stages that passed, in order.
    failed, error : str or None
        The first stage that failed and its one-line error.
    """

    source: str
    points: Optional[np.ndarray] = None
    outliers: Optional[np.ndarray] = None
    oriented: bool = False
    n_outliers: int = 0
    body: object = None
    levels: object = None
    measurements: object = None
    stack: object = None
    landmarks: Dict[str, np.ndarray] = field(default_factory=dict)
    passed: List[str] = field(default_factory=list)
    failed: Optional[str] = None
    error: Optional[str] = None
    _classes: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def ok(self):
        return self.failed is None

    def status_line(self):
        """``levels: <error>``, or ``every stage passed``."""
        return "every stage passed" if self.ok else f"{self.failed}: {self.error}"

    def classes(self):
        """:func:`point_classes` of these points, computed once."""
        if self._classes is None or len(self._classes) != len(self.points):
            self._classes = point_classes(self)
        return self._classes


def diagnose(path, unit=None, up=None, front=None, landmarks_file=None):
    """Run the stages on a scan file one by one, stopping at the first failure.

    Never raises for bad input: the failing stage and its error are in the result (an
    unexpected exception is named by its type).

    Returns
    -------
    Diagnosis
    """
    d = Diagnosis(source=str(path))
    state = {}

    def read():
        from MTMWorkbench.core.readers import read_scan

        state["scan"] = scan = read_scan(path)
        d.source = scan.source
        d.points = np.asarray(scan.points, dtype=float)

    def clean():
        from MTMWorkbench.core.body import clean_and_orient, surface_points

        scan = state["scan"]
        points, frame, keep = clean_and_orient(scan, unit=unit, up=up, front=front)
        state["frame"] = frame
        d.points, d.oriented = points, True
        # ``keep`` also covers the points sampled on a mesh's faces, after the scan's own.
        d.outliers = frame.points_to_body(surface_points(scan)[~keep])
        d.n_outliers = int((~keep).sum())

    def levels():
        from MTMWorkbench.core.body import body_from_points
        from MTMWorkbench.core.landmarks import read_landmarks

        scan = state["scan"]
        state["given"] = read_landmarks(landmarks_file, state["frame"]) if landmarks_file else {}
        try:
            body = body_from_points(d.points, state["frame"], scan.source, n_raw=scan.n_points,
                                    warnings=scan.warnings, given=state["given"])
        except MTMError:
            d.levels = _partial_levels(d.points, state["given"])
            raise
        d.body, d.points, d.levels = body, body.points, body.levels
        missing = _missing_levels(body.levels)
        if missing:
            raise MTMError(scan.source, f"levels not found: {', '.join(missing)}")

    def measurements():
        from MTMWorkbench.core.measurements import measure

        d.measurements = measure(d.body)

    def sections():
        from MTMWorkbench.core.sections import torso_sections

        d.stack = torso_sections(d.body)

    def landmarks():
        try:
            from MTMWorkbench.cad.freecad_env import ensure_freecad

            ensure_freecad()
        except ImportError:
            raise MTMError("FreeCAD", "not importable: the landmarks need Debian's freecad-python3") from None
        from MTMWorkbench.cad.torso_model import build_torso_model

        model = build_torso_model(d.body, landmarks_file=landmarks_file)
        d.landmarks = {name: np.asarray(p, dtype=float) for name, p in model.landmarks.items()}

    for name, stage in zip(STAGES, (read, clean, levels, measurements, sections, landmarks)):
        try:
            stage()
        except MTMError as exc:
            d.failed, d.error = name, str(exc)
            break
        except Exception as exc:  # noqa: BLE001 - the diagnosis is for what goes wrong
            d.failed, d.error = name, " ".join(f"{type(exc).__name__}: {exc}".split())
            break
        d.passed.append(name)
    return d


def diagnosis_of(body, stack=None, landmarks=None):
    """The diagnosis of a body prepared elsewhere (the whole run has every stage's result)."""
    from MTMWorkbench.core.measurements import measure

    passed = ["read", "clean", "levels", "measurements"]
    if stack is not None:
        passed.append("sections")
        if landmarks:
            passed.append("landmarks")
    return Diagnosis(source=body.source, points=body.points, oriented=True, n_outliers=body.n_outliers,
                     body=body, levels=body.levels, measurements=measure(body), stack=stack,
                     landmarks={k: np.asarray(v, dtype=float) for k, v in (landmarks or {}).items()},
                     passed=passed)


def _partial_levels(points, given=None):
    """What ``find_levels`` returns on points where the prepared body failed (None when it raises)."""
    from MTMWorkbench.core.torso import find_levels

    try:
        return find_levels(points, given=given)
    except Exception:  # noqa: BLE001 - partial results are a bonus
        return None


def _missing_levels(levels):
    missing = [name for name in ("crotch_z", "neck_top_z") if _number(getattr(levels, name, None)) is None]
    for name in ("armpit", "shoulder", "side_neck"):
        for side in SIDES:
            if _level_point(levels, name, side) is None:
                missing.append(f"{name.replace('_', ' ')} {side}")
    return missing


def _number(value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if np.isfinite(value) else None


def _level_point(levels, name, side):
    """``levels.<name>[side]`` as a finite (3,) array, or None."""
    points = getattr(levels, name, None)
    try:
        point = np.asarray(points.get(side), dtype=float)
    except (AttributeError, TypeError, ValueError):
        return None
    return point if point.shape == (3,) and np.isfinite(point).all() else None


# --- what to draw -------------------------------------------------------------------------

def level_lines(d):
    """The horizontal levels found: list of (kind, label, z), top to bottom."""
    levels, measured = d.levels, d.measurements
    found = [("stature", "stature", _number(getattr(levels, "stature", None)))]
    neck = _number(getattr(measured, "neck_height", None))
    if neck is None:
        necks = [p[2] for p in (_level_point(levels, "side_neck", s) for s in SIDES) if p is not None]
        neck = float(np.mean(necks)) if necks else None
    found.append(("neck", "neck", neck))
    armpits = {side: _level_point(levels, "armpit", side) for side in SIDES}
    armpits = {side: p[2] for side, p in armpits.items() if p is not None}
    if len(armpits) == 2 and abs(armpits["right"] - armpits["left"]) < 1.0:
        found.append(("armpit", "armpit R/L", armpits["right"]))
    else:
        found += [("armpit", f"armpit {side[0].upper()}", z) for side, z in armpits.items()]
    for name in ("bust", "waist", "hip"):
        found.append((name, name, _number(getattr(measured, f"{name}_height", None))))
    found.append(("crotch", "crotch", _number(getattr(levels, "crotch_z", None))))
    return sorted(((k, label, z) for k, label, z in found if z is not None), key=lambda item: -item[2])


def point_classes(d):
    """Per point of ``d.points``: BODY, or between the crotch and the sections' top TORSO
    (kept by the torso extraction) or ARM (in the slab but dropped as arm).

    Each point is judged in the slab centred nearest to it (``torso_slab`` against the
    whole ``slicer.slab``); everything is BODY when the levels are incomplete.
    """
    classes = np.full(len(d.points), BODY, dtype=np.int8)
    body, levels = d.body, d.levels
    slicer = getattr(body, "slicer", None)
    low, high = _number(getattr(levels, "crotch_z", None)), _number(getattr(levels, "neck_top_z", None))
    if slicer is None or low is None or high is None or _missing_levels(levels) or slicer.points is not d.points:
        return classes
    from MTMWorkbench.core.sections import torso_slab

    z = slicer.z
    for h in np.arange(low, high + ARM_STEP_MM / 2, ARM_STEP_MM):
        lo, hi = np.searchsorted(z, [h - ARM_STEP_MM / 2, h + ARM_STEP_MM / 2])
        if hi <= lo:
            continue
        try:
            kept = torso_slab(slicer, levels, h)
        except Exception:  # noqa: BLE001 - a slab the extraction cannot cut stays unclassified
            continue
        window = _row_keys(slicer.points[lo:hi])
        in_slab = np.isin(window, _row_keys(slicer.slab(h)))
        in_torso = np.isin(window, _row_keys(kept))
        classes[lo:hi] = np.where(in_torso, TORSO, np.where(in_slab, ARM, BODY))
    return classes


def _row_keys(points):
    rows = np.ascontiguousarray(np.asarray(points, dtype=float)[:, :3])
    return rows.view(np.dtype((np.void, rows.dtype.itemsize * 3))).ravel()


def _vertical_axis(d):
    """The up axis of the points drawn: z in the body frame, the longest extent otherwise."""
    return 2 if d.oriented else int(np.argmax(np.ptp(d.points, axis=0)))


def _view_axes(d, view):
    """(horizontal axis, sign), (depth axis, sign), vertical axis of a view."""
    _, u, depth = VIEWS[view]
    up = _vertical_axis(d)
    if up != 2:  # not oriented: the other two file axes stand in for x and y
        others = [a for a in range(3) if a != up]
        remap = {0: others[0], 1: others[1]}
        u, depth = (remap[u[0]], u[1]), (remap[depth[0]], depth[1])
    return u, depth, up


def visible_landmarks(d, view):
    """The landmarks a view shows: front view the front and the sides of the body, back view
    the back and the sides, side view the right half and the centre line."""
    if not d.landmarks:
        return {}
    if view == "side":
        return {n: p for n, p in d.landmarks.items() if p[0] >= -5.0}
    shown = {}
    for name, p in d.landmarks.items():
        y_mid, half = _depth_at(d, p[2])
        facing = (p[1] - y_mid) / half if half > 0 else 0.0
        if (view == "front" and facing > -0.55) or (view == "back" and facing < 0.55):
            shown[name] = p
    return shown


def _depth_at(d, z):
    """Middle and half depth (y) of the torso at height z: from the nearest section, else the points."""
    if d.stack is not None and len(d.stack.heights):
        section = d.stack.points[int(np.argmin(np.abs(d.stack.heights - z)))]
    else:
        section = d.points[np.abs(d.points[:, 2] - z) < 5.0]
    if not len(section):
        return 0.0, 0.0
    return 0.5 * float(section[:, 1].max() + section[:, 1].min()), 0.5 * float(np.ptp(section[:, 1]))


# --- drawing ------------------------------------------------------------------------------

class _Canvas:
    """Sizes shared by the views of one picture: equal aspect, the same scale in every view."""

    def __init__(self, d):
        self.d = d
        points = d.points
        up = _vertical_axis(d)
        self.z0 = float(points[:, up].min()) - 40.0
        self.z1 = float(points[:, up].max()) + 60.0
        self.px_per_mm = PX_PER_MM_TARGET / (self.z1 - self.z0)
        self.mm_per_pt = DPI / 72.0 / self.px_per_mm
        step = max(1, int(np.ceil(len(points) / MAX_DRAWN_POINTS)))
        self.drawn = np.arange(0, len(points), step)
        self.classes = d.classes()[self.drawn]
        # dots about half the point spacing across (the body's skin is about 0.62 stature^2)
        spacing = np.sqrt(0.62 * (self.z1 - self.z0 - 100.0) ** 2 / len(self.drawn))
        self.dot_area = min(2.5, max(0.8, 0.55 * spacing * self.px_per_mm * 72.0 / DPI)) ** 2
        self.label_room = LABEL_ROOM_MM if d.levels is not None else 40.0
        self.room = {}  # view -> extra mm on each side

    def body_range(self, view):
        (ua, us), _, _ = _view_axes(self.d, view)
        u = self.d.points[:, ua] * us
        return float(u.min()), float(u.max())

    def u_range(self, view):
        u0, u1 = self.body_range(view)
        room = self.room.get(view, 0.0)
        return u0 - 40.0 - room, u1 + self.label_room + room

    def width_px(self, view):
        u0, u1 = self.u_range(view)
        return (u1 - u0) * self.px_per_mm

    @property
    def height_px(self):
        return (self.z1 - self.z0) * self.px_per_mm


def figure(d, views=("front", "side", "back")):
    """The diagnosis picture of ``views`` side by side: a Figure on an Agg canvas.

    Every view has the same scale (about :data:`PX_PER_MM_TARGET` px for the body's height)
    and equal aspect; title (scan, stages, failure) at the top, legend at the bottom.
    """
    if d.points is None or not len(d.points):
        raise MTMError(d.source, "nothing to draw: the scan was not read")
    canvas = _Canvas(d)
    gap, side, bottom = 16.0, 12.0, 100.0
    narrow = MIN_WIDTH_PX - sum(canvas.width_px(v) for v in views) - gap * (len(views) - 1) - 2 * side
    if narrow > 0:
        for view in views:
            canvas.room[view] = narrow / len(views) / 2 / canvas.px_per_mm
    widths = [canvas.width_px(v) for v in views]
    width_px = sum(widths) + gap * (len(views) - 1) + 2 * side
    title = _title_lines(d, width_px - 2 * side)
    top = 10.0 + sum(_line_px(size) * text.count("\n") + _line_px(size) for text, size, _, _ in title) + 30.0
    height_px = canvas.height_px + top + bottom
    fig = Figure(figsize=(width_px / DPI, height_px / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    left = side
    for view, w in zip(views, widths):
        ax = fig.add_axes([left / width_px, bottom / height_px, w / width_px, canvas.height_px / height_px])
        _draw_view(ax, canvas, view)
        left += w + gap
    y = 10.0
    for text, size, colour, bold in title:
        fig.text(0.5, 1 - y / height_px, text, ha="center", va="top", fontsize=size, color=colour,
                 fontweight="bold" if bold else "normal", linespacing=1.2)
        y += _line_px(size) * (text.count("\n") + 1)
    _legend(fig, d, canvas, bottom / height_px, columns=max(1, int(width_px // 270)))
    return fig


def _line_px(size_pt):
    return 1.3 * size_pt * DPI / 72.0


def _title_lines(d, width_px):
    """(text, size pt, colour, bold) of the title block: the scan, the stages, the outcome."""
    def wrap(text, size, bold=False):
        chars = max(20, int(width_px / ((0.66 if bold else 0.6) * size * DPI / 72.0)))
        return "\n".join(textwrap.wrap(text, chars, break_on_hyphens=False))

    marks = "   ".join(f"{s}\u00a0{'✓' if s in d.passed else ('✗' if s == d.failed else '·')}" for s in STAGES)
    if d.ok:
        status, colour = "every stage passed", "#2b7a2b"
    else:
        error = d.error
        if error.startswith(d.source + ": "):
            error = error[len(d.source) + 2:]
        status, colour = f"stopped at {d.failed}: {error}", OUTLIER_COLOUR
    return [(wrap(os.path.basename(d.source), 13, True), 13, "black", True),
            (wrap(marks, 10), 10, "#333333", False),
            (wrap(status, 11, True), 11, colour, True)]


def _legend(fig, d, canvas, bottom_frac, columns):
    counts = np.bincount(canvas.classes, minlength=3)
    dot = dict(marker="o", linestyle="none", markersize=5)
    what = "cleaned points" if d.oriented else "points read"
    handles = [Line2D([], [], color=POINT_COLOURS[BODY], label=f"{what} ({len(d.points)})", **dot)]
    if d.n_outliers:
        handles.append(Line2D([], [], color=OUTLIER_COLOUR, label=f"outliers removed ({d.n_outliers})", **dot))
    if counts[TORSO]:
        handles.append(Line2D([], [], color=POINT_COLOURS[TORSO], label="torso points kept", **dot))
    if counts[ARM]:
        handles.append(Line2D([], [], color=POINT_COLOURS[ARM], label="dropped as arm", **dot))
        handles.append(Line2D([], [], color=ARM_CUT_COLOUR, linestyle="--", label="armscye cut"))
    if d.levels is not None:
        handles.append(Line2D([], [], color="black", marker="D", markerfacecolor="none", linestyle="none",
                              label="armpit, shoulder, side neck points"))
    if d.stack is not None:
        handles.append(Line2D([], [], color=SECTION_COLOUR, label=f"sections ({d.stack.n_sections})"))
    if d.landmarks:
        handles.append(Line2D([], [], color="black", marker="o", markerfacecolor=LANDMARK_COLOUR,
                              linestyle="none", markersize=7, label="landmarks"))
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.08 * bottom_frac),
               ncol=min(len(handles), columns, 4), fontsize=9, frameon=False, handletextpad=0.4, columnspacing=1.4)


def _draw_view(ax, canvas, view):
    d = canvas.d
    (ua, us), (da, ds), up = _view_axes(d, view)
    u0, u1 = canvas.u_range(view)
    ax.set_xlim(u0, u1)
    ax.set_ylim(canvas.z0, canvas.z1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_axis_off()
    if d.oriented:
        ax.set_title(VIEWS[view][0], fontsize=10, pad=3)
    else:
        ax.set_title(f"{'-' if us < 0 else ''}{'XYZ'[ua]} across, {'XYZ'[up]} up (file axes)", fontsize=10, pad=3)
    if d.oriented:
        ax.axhline(0.0, color="#999999", linewidth=0.6)  # the floor

    def project(p):
        p = np.atleast_2d(p)
        return p[:, ua] * us, p[:, up]

    # the points as dots on the axes' own pixels, near ones covering far ones
    drawn = d.points[canvas.drawn]
    u, z = project(drawn)
    width, height = max(1, int(round(canvas.width_px(view)))), max(1, int(round(canvas.height_px)))
    colours = (255 * to_rgba_array([POINT_COLOURS[c] for c in (BODY, TORSO, ARM)] + [ax.get_facecolor()])).round()
    dots = splat_points(np.column_stack([u, z]), drawn[:, da] * ds, (u0, u1, canvas.z0, canvas.z1), width, height,
                        0.5 * np.sqrt(canvas.dot_area) * DPI / 72.0)
    classes = np.append(canvas.classes, len(colours) - 1)  # -1, no point: the axes' own colour
    image = AxesImage(ax, interpolation="nearest", origin="upper", zorder=1)
    image.set_data(colours.astype(np.uint8)[classes[dots]])
    image.set_extent((u0, u1, canvas.z0, canvas.z1))
    ax.add_image(image)
    ax.set_xlim(u0, u1)  # add_image's autoscaling must not move them
    ax.set_ylim(canvas.z0, canvas.z1)
    if d.outliers is not None and len(d.outliers):
        u, z = project(d.outliers)
        ax.scatter(u, z, s=6.0, c=OUTLIER_COLOUR, marker="x", linewidths=0.8)
    body_u0, body_u1 = canvas.body_range(view)
    if d.stack is not None:
        _draw_sections(ax, d.stack, project)
    if d.oriented:
        _draw_levels(ax, canvas, d, body_u0, body_u1)
        _draw_level_points(ax, d, view, project, labelled=not d.landmarks)
        if view != "side" and (canvas.classes == ARM).any():
            _draw_arm_cuts(ax, d, project)
    shown = visible_landmarks(d, view)
    if shown:
        _draw_landmarks(ax, canvas, shown, project, centre=0.5 * (body_u0 + body_u1))


def _draw_sections(ax, stack, project):
    lows, highs, outlines = [], [], []
    for section in stack.points:
        u, z = project(np.vstack([section, section[:1]]))
        outlines.append(np.column_stack([u, z]))
        lows.append((u.min(), z[0]))
        highs.append((u.max(), z[0]))
    # one collection, each outline still its own path (the same alpha blending as one line each)
    ax.add_collection(LineCollection(outlines, colors=SECTION_COLOUR, linewidths=0.5, alpha=0.3, zorder=2),
                      autolim=False)
    for outline in (lows, highs):
        outline = np.array(outline)
        ax.plot(outline[:, 0], outline[:, 1], color=SECTION_COLOUR, linewidth=1.6)


def splat_points(points, depth, limits, width, height, radius):
    """Which point shows in each pixel of an image of ``points`` drawn as dots, near over far.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Positions in the image's data units (e.g. mm across and up).
    depth : array_like, shape (n,)
        Towards the viewer: the larger covers the smaller; of equal depths the later point.
    limits : (left, right, bottom, top)
        Data extent of the image.
    width, height : int
        Image size, pixels.
    radius : float
        Dot radius, pixels: a dot covers the pixels whose centres lie within it of its point
        (and always the pixel its point is in), about as much as the dot's area.

    Returns
    -------
    ndarray, shape (height, width), int
        Index into ``points`` of the dot shown in each pixel (row 0 at the top), -1 where none.
    """
    points, depth = np.asarray(points, dtype=float).reshape(-1, 2), np.asarray(depth, dtype=float)
    left, right, bottom, top = limits
    order = np.argsort(depth, kind="stable")  # far first: the last dot on a pixel shows
    x = (points[order, 0] - left) / (right - left) * width  # pixels from the left edge
    y = (top - points[order, 1]) / (top - bottom) * height  # and from the top
    reach = int(np.ceil(max(radius, 0.0)))
    di, dj = np.mgrid[-reach:reach + 1, -reach:reach + 1].reshape(2, -1)
    rows, columns = np.floor(y).astype(np.int64)[:, None] + di, np.floor(x).astype(np.int64)[:, None] + dj
    near = ((columns + 0.5 - x[:, None]) ** 2 + (rows + 0.5 - y[:, None]) ** 2 <= radius ** 2) | ((di == 0) & (dj == 0))
    inside = near & (rows >= 0) & (rows < height) & (columns >= 0) & (columns < width)
    pixel = (rows * width + columns)[inside]  # point by point, in drawing order
    point = np.broadcast_to(order[:, None], rows.shape)[inside]
    last = len(pixel) - 1 - np.unique(pixel[::-1], return_index=True)[1]
    shown = np.full(height * width, -1, dtype=np.int64)
    shown[pixel[last]] = point[last]
    return shown.reshape(height, width)


def _draw_levels(ax, canvas, d, u0, u1):
    lines = level_lines(d)
    if not lines:
        return
    height = FONT * 1.35 * canvas.mm_per_pt
    placed = []
    for kind, label, z in lines:  # top to bottom: each label at least one line below the last
        placed.append(min(z, placed[-1] - height) if placed else z)
    for (kind, label, z), z_label in zip(lines, placed):
        colour = LEVEL_COLOURS[kind]
        ax.plot([u0, u1 + 8.0], [z, z], color=colour, linewidth=1.3, alpha=0.9)
        ax.plot([u1 + 8.0, u1 + 22.0], [z, z_label], color=colour, linewidth=0.8)
        ax.text(u1 + 24.0, z_label, f"{label} {z:.0f}", color=colour, fontsize=FONT, ha="left", va="center",
                fontweight="bold", bbox=dict(boxstyle="round,pad=0.15", facecolor="white", edgecolor="none",
                                             alpha=0.8))


def _draw_level_points(ax, d, view, project, labelled):
    names = {"armpit": "armpit", "shoulder": "shoulder", "side_neck": "side neck"}
    for attribute, label in names.items():
        for side, sign in SIDES.items():
            p = _level_point(d.levels, attribute, side)
            if p is None or (view == "side" and sign < 0):
                continue
            u, z = project(p)
            ax.plot(u, z, marker="D", markersize=7, markerfacecolor="none", markeredgecolor="black",
                    markeredgewidth=1.2, linestyle="none")
            if labelled:
                outward = 1.0 if (view == "side" or u[0] > 0) else -1.0
                ax.annotate(f"{label} {side[0].upper()}", (u[0], z[0]), xytext=(8 * outward, 6),
                            textcoords="offset points", fontsize=FONT - 1, ha="left" if outward > 0 else "right",
                            bbox=dict(boxstyle="round,pad=0.15", facecolor="white", edgecolor="none", alpha=0.8))


def _draw_arm_cuts(ax, d, project):
    for side in SIDES:
        a, s = _level_point(d.levels, "armpit", side), _level_point(d.levels, "shoulder", side)
        if a is None or s is None or s[2] <= a[2]:
            continue
        ends = np.array([a - 0.15 * (s - a), s + 0.25 * (s - a)])
        ends[:, 1] = a[1]
        u, z = project(ends)
        ax.plot(u, z, color=ARM_CUT_COLOUR, linestyle="--", linewidth=1.4)


def _draw_landmarks(ax, canvas, landmarks, project, centre):
    """Gold markers with labels placed where they overlap no other label or marker and lie
    nearer their own marker than any other; a leader line where a label stands off."""
    scale = canvas.mm_per_pt
    size = 4.0 * scale  # a marker's radius and a little room
    spots = {name: tuple(float(v[0]) for v in project(p)) for name, p in landmarks.items()}
    taken = [(u - size, z - size, u + size, z + size) for u, z in spots.values()]
    for name, (u, z) in sorted(spots.items(), key=lambda item: -item[1][1]):
        ax.plot(u, z, marker="o", markersize=7, markerfacecolor=LANDMARK_COLOUR, markeredgecolor="black",
                markeredgewidth=1.0, linestyle="none", zorder=5)
        w, h = (0.75 * len(name) * FONT + 4.0) * scale, FONT * 1.4 * scale  # bold, with its box
        others = [spot for other, spot in spots.items() if other != name]
        box = _label_box(u, z, w, h, 1.0 if u >= centre else -1.0, scale, taken, others)
        taken.append(box)
        near = _nearest_on_box(box, u, z)
        if np.hypot(near[0] - u, near[1] - z) > 5.5 * scale:  # any label not right beside its marker
            ax.plot([u, near[0]], [z, near[1]], color="black", linewidth=0.9, zorder=4,
                    path_effects=[withStroke(linewidth=2.6, foreground="white")])
        ax.text(0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]), name, fontsize=FONT, ha="center", va="center",
                fontweight="bold", zorder=6,
                bbox=dict(boxstyle="round,pad=0.12", facecolor="white", edgecolor="#333333", linewidth=0.5,
                          alpha=0.9))


def _label_box(u, z, w, h, outward, scale, taken, others):
    """The first free box of size w x h round (u, z), outward first, and nearer (u, z) than any
    other marker where one is (markers a few mm apart get just a free box)."""
    def nearer(box):
        own = np.hypot(*np.subtract(_nearest_on_box(box, u, z), (u, z)))
        return all(np.hypot(*np.subtract(_nearest_on_box(box, *spot), spot)) > own + 2.0 * scale for spot in others)

    for test in (nearer, lambda box: True):
        for radius in (1.0, 1.8, 2.8, 4.0, 5.5, 7.5, 10.0):
            for du, dz in ((outward, 0), (outward, 1), (outward, -1), (0, 1.2), (0, -1.2), (-outward, 0),
                           (-outward, 1), (-outward, -1)):
                cu = u + du * (radius * 5.0 * scale + (w / 2 if du else 0))
                cz = z + dz * (0.5 * h + radius * 4.0 * scale)
                box = (cu - w / 2, cz - h / 2, cu + w / 2, cz + h / 2)
                if not any(_overlap(box, other) for other in taken) and test(box):
                    return box
    return (u + 5.0 * scale, z - h / 2, u + 5.0 * scale + w, z + h / 2)


def _nearest_on_box(box, u, z):
    return min(max(u, box[0]), box[2]), min(max(z, box[1]), box[3])


def _overlap(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


# --- files --------------------------------------------------------------------------------

def diagnosis_png(d):
    """The three views side by side as PNG bytes (``diagnosis.png``)."""
    return png_bytes(figure(d))


def render(d):
    """Every file of :data:`FILES`: name -> PNG bytes."""
    images = {f"{view}.png": png_bytes(figure(d, views=(view,))) for view in VIEWS}
    images["diagnosis.png"] = diagnosis_png(d)
    return images


def write_diagnosis(d, out):
    """Write :data:`FILES` into the folder ``out``; a new folder appears only when whole.

    Everything is drawn before anything is written. Returns the paths written.
    """
    from MTMWorkbench.pattern.pdf import write_bytes

    out = os.path.abspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise MTMError(out, "cannot make the output folder: a file of that name is in the way")
    images = render(d)
    if os.path.isdir(out):
        for name, data in images.items():
            write_bytes(os.path.join(out, name), data)
        return [os.path.join(out, name) for name in images]
    try:
        os.makedirs(os.path.dirname(out), exist_ok=True)
        staging = tempfile.mkdtemp(prefix=f".{os.path.basename(out)}-", dir=os.path.dirname(out))
    except OSError as exc:
        raise MTMError(out, f"cannot make the output folder: {exc.strerror or exc}") from None
    try:
        for name, data in images.items():
            write_bytes(os.path.join(staging, name), data)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(staging, 0o777 & ~mask)
        try:
            os.rename(staging, out)
        except OSError as exc:
            raise MTMError(out, f"cannot make the output folder: {exc.strerror or exc}") from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return [os.path.join(out, name) for name in images]
