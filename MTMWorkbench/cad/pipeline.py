"""The whole run: a scan file in, pattern files and the error report out, per scheme.

Stages (each reported to ``progress``): read the scan and cut its sections, skin the
torso and place the landmarks and lines (once, in one FreeCAD document shared by every
scheme), then per scheme: split the surface into pieces, mesh and flatten them, build the
pattern pieces and lay them out, write the files, and save the document with the
scheme's objects as ``model.FCStd``. A scheme's folder appears only when all its files
are written (they are made in a hidden folder that is renamed at the end), so a failure
never leaves a partial ``DIR/<scheme>/``.
"""

import functools
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from typing import Dict

import numpy as np

from MTMWorkbench.cad.flat_scheme import METHOD_BOUNDS_PCT, fit_levels, flatten_scheme
from MTMWorkbench.cad.pieces import build_pieces
from MTMWorkbench.cad.run_model import folder_name, save_run_model
from MTMWorkbench.cad.torso_model import TorsoModel, document_torso_model
from MTMWorkbench.core.readers import scan_stem
from MTMWorkbench.core.schemes import scheme_names
from MTMWorkbench.core.schemes import as_scheme, cycle_stretches, load_scheme, stretch_name
from MTMWorkbench.defaults import DXF_VERSION, EASE_MM, MESH_SIZE_MM, SCHEMES, SEAM_ALLOWANCE_MM
from MTMWorkbench.errors import MTMError
from MTMWorkbench.pattern.layout import layout
from MTMWorkbench.pattern.piece import pattern_piece
from MTMWorkbench.pattern.truing import true_pattern

DEFAULT_SEAM_ALLOWANCE_MM = SEAM_ALLOWANCE_MM
#: Sampling of feature lines carried into the pattern as construction lines, mm.
INTERNAL_LINE_STEP_MM = 5.0
#: A point this close to a piece's mesh is on the piece, mm (the mesh's chords are finer).
ON_PIECE_MM = 0.5

FILES = ("model.FCStd", "pattern.dxf", "pattern.svg", "pattern-A4.pdf", "pattern-Letter.pdf",
         "torso.step", "pieces.step", "layout.png", "report.json", "report.md", "report.csv", "diagnosis.png")


@dataclass
class SchemeRun:
    """What the run made for one scheme.

    Attributes
    ----------
    scheme : str
    folder : str
        ``DIR/<scheme>``.
    files : list of str
        Every file written there.
    report : dict
        The ``report.json`` content.
    pattern : Pattern
        The laid-out pattern pieces.
    """

    scheme: str
    folder: str
    files: list
    report: dict
    pattern: object


@dataclass
class SchemeJob:
    """What one scheme's part of the run needs: the run's document and torso model (shared
    by every scheme), the scheme, where its files go and the run's settings."""

    doc: object
    model: TorsoModel
    scheme: object
    surface_obj: object
    landmarks_obj: object
    out: str
    body_name: str
    scan: str
    seam_allowance: object  # None (by seam class), mm everywhere, or class -> mm
    h: float
    diagnosis: object  # the PNG's bytes, or a DrawnLater the run fills while the schemes run
    ease: Dict[str, float] = field(default_factory=dict)
    size: str = ""
    customer: str = ""
    dxf_version: str = DXF_VERSION


@dataclass
class PipelineRun:
    """The result of :func:`run_pipeline`: one :class:`SchemeRun` per scheme, the side-by-side
    report and the seconds each stage took."""

    schemes: Dict[str, SchemeRun]
    comparison: str
    seconds: Dict[str, float] = field(default_factory=dict)
    #: The torso model the schemes were cut from (its body, levels and landmarks).
    model: TorsoModel = None


class _Stages:
    """Times stages and tells ``progress`` (stage name, what it does) as each one starts."""

    def __init__(self, progress):
        self.progress = progress
        self.seconds = {}
        self._current = None

    def start(self, name, text):
        self.stop()
        self._current = (name, time.perf_counter())
        if self.progress is not None:
            self.progress(name, text)

    def stop(self):
        if self._current is not None:
            name, started = self._current
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - started
            self._current = None


def run_pipeline(scan, out, schemes=SCHEMES, landmarks_file=None, seam_allowance=None,
                 h=MESH_SIZE_MM, progress=None, unit=None, up=None, front=None, parallel=None, ease=None,
                 size=None, customer=None, dxf_version=DXF_VERSION):
    """Scan -> pattern files and report for each scheme (FreeCAD App only; no GUI needed).

    Parameters
    ----------
    scan : str
        Scan file (any format :func:`MTMWorkbench.core.readers.read_scan` reads).
    out : str
        Output folder; ``out/<scheme>/`` gets the files of :data:`FILES` plus
        ``strain-<piece>.png``; ``out/report.md`` compares the schemes.
    schemes : str or list
        ``"all"``, ``"A,B"``, a list of names or scheme files.
    landmarks_file : str, optional
        JSON landmarks (mm, the scan's axes) overriding the detected ones: its CROTCH,
        SXP, SP and SNP give the body's levels, all of them the surface landmarks.
    seam_allowance : float or dict, optional
        mm around the net line: one number for every stretch (0 gives the net prototype),
        or seam class -> mm over the scheme's and :data:`MTMWorkbench.defaults.
        SEAM_ALLOWANCE_BY_CLASS_MM` (the default: each stretch by its class).
    h : float
        Target mesh edge length, mm.
    progress : callable(stage, text), optional
        Told when each stage starts.
    unit, up, front : optional overrides of the detected unit and axes.
    parallel : bool, optional
        Run the schemes in forked processes, one a scheme, up to ``SCHEMES_PER_CORE`` a
        core (default: when there is more than one core, more than one scheme and no GUI;
        a forked GUI process is unsafe), the diagnosis picture drawn meanwhile.
    ease : dict name -> mm, optional
        Wearing ease (:mod:`MTMWorkbench.core.ease`; default
        :data:`MTMWorkbench.defaults.EASE_MM`, a close-fitting bodice block; ``{}`` none).
    size, customer : str, optional
        The size the pattern files name (AAMA ``Size:``) and whom the pattern is for;
        without either the size is the body's short id (`Pattern.size_name`).
    dxf_version : str
        ``"R12"`` (default, :data:`MTMWorkbench.defaults.DXF_VERSION`) or ``"R2000"``.

    Returns
    -------
    PipelineRun

    Raises
    ------
    MTMError
        Bad input, one line naming the file or stage; nothing is left in ``out`` for the
        scheme that failed (schemes finished before it keep their folders).
    """
    import FreeCAD

    from MTMWorkbench.cad.import_scan import add_torso_model, import_scan
    from MTMWorkbench.pattern.dxf import DXF_VERSIONS
    from MTMWorkbench.pattern.report import comparison_markdown, write_comparison_md

    for value in (seam_allowance.values() if isinstance(seam_allowance, dict) else
                  [] if seam_allowance is None else [seam_allowance]):
        if not value >= 0:
            raise MTMError("--seam-allowance", f"must be 0 or more mm, got {value}")
    ease = dict(EASE_MM if ease is None else ease)
    if dxf_version not in DXF_VERSIONS:
        raise MTMError("--dxf-version", f"{dxf_version!r} is not one of {', '.join(DXF_VERSIONS)}")
    names = scheme_names(schemes)
    scheme_data = [load_scheme(name) for name in names]  # unknown schemes fail before any work
    stages = _Stages(progress)
    doc = FreeCAD.newDocument("MTMRun", hidden=True)  # no tab flashing up in the GUI
    diagnosis = None
    try:
        stages.start("scan", f"reading {os.path.basename(scan)} and cutting its torso sections")
        points_obj, sections = import_scan(scan, doc, unit=unit, up=up, front=front, landmarks_file=landmarks_file)
        stages.start("torso", "skinning the torso surface; landmarks and feature lines")
        surface_obj, landmarks_obj, line_objs = add_torso_model(doc, sections, landmarks_file=landmarks_file)
        model = document_torso_model(landmarks_obj, line_objs)
        body_name = scan_stem(scan)
        try:
            os.makedirs(out, exist_ok=True)
        except OSError as exc:
            raise MTMError(out, f"cannot make the output folder: {exc.strerror or exc}") from None
        parallel = _in_workers(len(scheme_data), parallel)
        draw = functools.partial(_diagnosis_png, points_obj, sections, model)
        # in workers, the picture is drawn meanwhile and they take it when they write their files
        diagnosis = DrawnLater(out) if parallel else None
        if diagnosis is None:
            stages.start("diagnosis", "drawing the diagnosis picture: levels, arm cuts, sections, landmarks")
            diagnosis = draw()
        jobs = [SchemeJob(doc=doc, model=model, scheme=scheme, surface_obj=surface_obj, landmarks_obj=landmarks_obj,
                          out=out, body_name=body_name, scan=scan, seam_allowance=seam_allowance, h=h,
                          diagnosis=diagnosis, ease=ease, size=(size or "").strip(),
                          customer=(customer or "").strip(), dxf_version=dxf_version)
                for scheme in scheme_data]
        runs = _run_schemes(jobs, stages, parallel, draw)
        stages.start("compare", "comparing the schemes")
        reports = [r.report for r in runs.values()]
        write_comparison_md(reports, os.path.join(out, "report.md"))
        stages.stop()
        return PipelineRun(schemes=runs, comparison=comparison_markdown(reports), seconds=stages.seconds, model=model)
    finally:
        stages.stop()
        if isinstance(diagnosis, DrawnLater):
            diagnosis.remove()
        FreeCAD.closeDocument(doc.Name)


#: Most scheme workers a core runs at once.
SCHEMES_PER_CORE = 2

# Set just before the worker processes fork, so they inherit the document and the model.
_FORKED_JOBS = []


def _in_workers(schemes, parallel):
    """Do the schemes run in forked workers? ``parallel`` as given, or by default when there
    is more than one core and scheme, no GUI (a forked GUI process is unsafe) and fork."""
    import multiprocessing

    import FreeCAD

    cores = os.cpu_count() or 1
    if parallel is None:
        parallel = cores > 1 and not FreeCAD.GuiUp and "fork" in multiprocessing.get_all_start_methods()
    return bool(parallel) and min(schemes, SCHEMES_PER_CORE * cores) >= 2


class DrawnLater:
    """The diagnosis picture, drawn by the run while the scheme workers run: a worker that
    writes its files first waits for it (a hidden folder in the output folder carries it)."""

    #: How long a worker waits for the picture before giving up, s.
    WAIT_S = 600.0

    def __init__(self, out):
        self.folder = tempfile.mkdtemp(prefix=".diagnosis-", dir=out)

    def _path(self, name):
        return os.path.join(self.folder, name)

    def put(self, png):
        with open(self._path("picture.part"), "wb") as handle:
            handle.write(png)
        os.replace(self._path("picture.part"), self._path("picture.png"))

    def failed(self, message):
        with open(self._path("failed.part"), "w") as handle:
            handle.write(message)
        os.replace(self._path("failed.part"), self._path("failed"))

    def png(self):
        """The picture's bytes, once drawn; MTMError if drawing it failed or took too long."""
        waited = 0.0
        while not os.path.exists(self._path("picture.png")):
            if os.path.exists(self._path("failed")):
                raise MTMError("diagnosis", "the picture could not be drawn")
            if waited > self.WAIT_S:
                raise MTMError("diagnosis", f"the picture was not drawn within {self.WAIT_S:.0f} s")
            time.sleep(0.05)
            waited += 0.05
        with open(self._path("picture.png"), "rb") as handle:
            return handle.read()

    def remove(self):
        shutil.rmtree(self.folder, ignore_errors=True)


def _run_schemes(jobs, stages, parallel, draw=None):
    """Each job's scheme, in forked workers when ``parallel`` (`_in_workers`); name ->
    SchemeRun. With workers, ``draw()`` makes the diagnosis picture meanwhile, for the
    jobs' `DrawnLater`."""
    import multiprocessing

    order = [job.scheme.name for job in jobs]
    if not parallel:
        return {job.scheme.name: _run_scheme(job, stages) for job in jobs}
    # one worker a scheme, even past the cores: the schemes then share them to the end (on
    # two cores, three schemes in two workers left the last two of them one after the other)
    workers = min(len(jobs), SCHEMES_PER_CORE * (os.cpu_count() or 1))
    later = jobs[0].diagnosis if isinstance(jobs[0].diagnosis, DrawnLater) else None
    stages.stop()
    # the schemes with most pieces take longest: start them first
    jobs = sorted(jobs, key=lambda job: -len(job.scheme.pieces))
    _import_before_forking()
    _FORKED_JOBS[:] = [(job, stages.progress) for job in jobs]
    drawing_error = None
    try:
        with multiprocessing.get_context("fork").Pool(workers) as pool:
            pending = pool.map_async(_forked_scheme, range(len(jobs)), chunksize=1)
            if later is not None:
                started = time.perf_counter()
                try:
                    later.put(draw())
                except Exception as exc:  # the workers must not wait for it
                    later.failed(str(exc))
                    drawing_error = exc
                except BaseException:  # an interrupt: leaving the pool stops the workers
                    later.failed("interrupted")
                    raise
                stages.seconds["diagnosis"] = time.perf_counter() - started
            outcomes = pending.get()
    finally:
        _FORKED_JOBS.clear()
    if drawing_error is not None:
        raise drawing_error
    runs = {}
    for kind, payload, seconds in sorted(outcomes, key=lambda o: o[0] != "error"):
        for stage, value in seconds.items():
            stages.seconds[stage] = stages.seconds.get(stage, 0.0) + value
        if kind == "error":
            error_type, where, problem = payload
            raise error_type(where, problem)
        runs[payload.scheme] = payload
    return {job.scheme.name: runs[job.scheme.name]
            for job in sorted(jobs, key=lambda job: order.index(job.scheme.name))}


#: What every scheme worker imports to write its files and model (matplotlib, ezdxf,
#: FreeCAD's Import, Sketcher and Spreadsheet), and the diagnosis picture in the parent.
WORKER_MODULES = ("MTMWorkbench.diagnosis", "MTMWorkbench.pattern.pdf", "MTMWorkbench.pattern.strain_map",
                  "MTMWorkbench.pattern.svg", "MTMWorkbench.pattern.dxf", "MTMWorkbench.cad.pattern_sketch",
                  "MTMWorkbench.cad.report_sheet", "Import", "Sketcher", "Spreadsheet")


def _import_before_forking():
    """Import :data:`WORKER_MODULES` once in the parent: each forked worker then finds them
    loaded, where three workers importing them each spent about 0.5 s of the two cores."""
    import importlib

    for name in WORKER_MODULES:
        importlib.import_module(name)


def _forked_scheme(index):
    """One scheme in a worker: its SchemeRun, or the user error it met, and its stage times."""
    job, progress = _FORKED_JOBS[index]
    stages = _Stages(progress)
    try:
        return "run", _run_scheme(job, stages), stages.seconds
    except MTMError as exc:
        # MTMError's (where, problem) does not survive pickling as an exception
        return "error", (type(exc), exc.where, exc.problem), stages.seconds
    finally:
        stages.stop()


def _diagnosis_png(points_obj, sections_obj, model):
    """``diagnosis.png`` of the run: the body, its levels and arm cuts, the sections, the landmarks."""
    from MTMWorkbench.cad.scan_points import body_of
    from MTMWorkbench.cad.torso_sections import stack_of
    from MTMWorkbench.diagnosis import diagnosis_of, diagnosis_png

    return diagnosis_png(diagnosis_of(body_of(points_obj), stack_of(sections_obj), model.landmarks))


def _run_scheme(job, stages):
    doc, model, scheme, surface_obj, landmarks_obj = job.doc, job.model, job.scheme, job.surface_obj, job.landmarks_obj
    out, body_name, scan, seam_allowance, h, diagnosis = (job.out, job.body_name, job.scan, job.seam_allowance, job.h,
                                                          job.diagnosis)
    name = scheme.name
    stages.start(f"{name}: pieces", f"scheme {name}: cutting the surface into pieces")
    pieces = build_pieces(model, scheme)
    stages.start(f"{name}: mesh+flatten", f"scheme {name}: meshing and flattening {len(pieces)} pieces")
    results = flatten_scheme(model, scheme, h=h, pieces=pieces, ease=job.ease)
    stages.start(f"{name}: pattern", f"scheme {name}: pattern pieces, seam allowance {_allowance_text(seam_allowance)}")
    flat_pieces = [_pattern_piece(piece_name, results[piece_name], scheme, model, body_name, seam_allowance)
                   for piece_name in pieces]
    flat_pieces, truings = true_pattern(flat_pieces, scheme)
    pattern = layout(flat_pieces, gap=30.0, scheme=name, body=body_name)
    pattern.size, pattern.customer = job.size, job.customer
    report = scheme_report(scan, scheme, pieces, results, flat_pieces, fit_levels(model.measurements), ease=job.ease,
                           truings=truings)
    final = os.path.join(out, folder_name(name))
    staging = tempfile.mkdtemp(prefix=f".{folder_name(name)}-", dir=out)
    try:
        stages.start(f"{name}: files", f"scheme {name}: DXF, SVG, PDF, STEP, strain maps, report")
        files = _write_files(staging, pattern, report, results, pieces, surface_obj, diagnosis, job.dxf_version)
        stages.start(f"{name}: model", f"scheme {name}: the FreeCAD model (sketches, report sheet)")
        files.append(save_run_model(doc, staging, landmarks_obj, scheme, pieces, results, pattern, report, job.ease))
        _replace_folder(staging, final)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return SchemeRun(scheme=name, folder=final, files=sorted(os.path.join(final, os.path.basename(f)) for f in files),
                     report=report, pattern=pattern)


def _replace_folder(staging, final):
    """Put the finished folder in place; an older run's folder goes only once the new one is whole."""
    old = None
    if os.path.exists(final):
        old = tempfile.mkdtemp(prefix=os.path.basename(final) + ".old-", dir=os.path.dirname(final) or ".")
        os.rmdir(old)  # a free name beside the folder: the old folder moves there
        os.rename(final, old)
    os.rename(staging, final)
    os.chmod(final, 0o777 & ~_umask())
    if old:
        shutil.rmtree(old, ignore_errors=True)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


# --- pattern pieces --------------------------------------------------------------------------

def _internal_lines(on_mesh, model, boundary_lines):
    """Feature lines (parts of them) running inside a piece: name -> (k, 3) polyline.

    ``on_mesh(points (k, 3)) -> (k,) bool`` tells which points lie on the piece.
    """
    lines = {}
    for name, shape in model.lines.items():
        if name in boundary_lines:
            continue
        samples = np.array([tuple(p) for p in shape.discretize(Distance=INTERNAL_LINE_STEP_MM)])
        inside = on_mesh(samples)
        # maximal runs of samples on the piece, each long enough to draw
        edges = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(int), [0]])))
        for k, (i, j) in enumerate(zip(edges[::2], edges[1::2])):
            if j - i >= 3:
                lines[name if k == 0 else f"{name}.{k}"] = samples[i:j]
    return lines


def _on_mesh(mesh, flat):
    """A test: which 3-D points lie on a piece's mesh (within ``ON_PIECE_MM``)."""
    from MTMWorkbench.pattern.piece import MeshMap

    mapper = MeshMap(mesh.vertices, flat.triangles, flat.uv)

    def on_mesh(points):
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        return mapper(points)[1] < ON_PIECE_MM if len(points) else np.zeros(0, bool)

    return on_mesh


def _uniform(seam_allowance):
    """The one allowance asked for, or the allowance of a stretch of no class."""
    return float(seam_allowance) if isinstance(seam_allowance, (int, float)) else SEAM_ALLOWANCE_MM


def _allowance_text(seam_allowance):
    if isinstance(seam_allowance, (int, float)):
        return f"{seam_allowance:g} mm"
    given = ", ".join(f"{k} {v:g}" for k, v in (seam_allowance or {}).items())
    return "by seam class" + (f" ({given} mm)" if given else "")


def _pattern_piece(piece_name, result, scheme, model, body_name, seam_allowance):
    piece, mesh, flat = result.piece, result.mesh, result.flat
    spec = scheme.piece(piece_name)
    corners = list(result.corners)
    darts = [d for d in scheme.darts_of(piece_name) if d.name in result.darts]  # the darts cut
    marks = {c: c for c in scheme.seam_corners(piece_name)}
    marks.update({c: c for dart in darts for c in dart.corners if not c.endswith(".apex")})  # notch the legs
    on_mesh = _on_mesh(mesh, flat)
    inner = [n for n in model.landmarks if n not in corners and n in _landmark_names()]
    for name, inside in zip(inner, on_mesh([model.landmarks[n] for n in inner])):
        if inside:
            marks[name] = model.landmarks[name]
    label = [piece_name, f"scheme {scheme.name}", body_name]
    stretches = [stretch_name(a, b) for a, b in cycle_stretches(corners)]
    allowances = scheme.stretch_allowances(piece_name, stretches, given=seam_allowance)
    seams = {name for seam in scheme.seams_of(piece_name) for name in seam.side(piece_name).stretches}
    for dart in darts:  # the two parts of a seam a dart opens are seams too
        if stretch_name(*dart.edge) in seams:
            seams.update(n for n in stretches if set(n.split("-")) & {dart.corners[0], dart.corners[2]}
                         and not any(c == dart.corners[1] for c in n.split("-")))
    result = pattern_piece(piece_name, flat.uv, flat.triangles, mesh.boundary_nodes, corners,
                           vertices_3d=mesh.vertices, grain_3d=spec.grain,
                           internal_lines=_internal_lines(on_mesh, model, set(piece["lines"])), notch_points=marks,
                           fold=spec.fold, cut_count=spec.cut,
                           seam_allowance=_uniform(seam_allowance), label=label, darts=[d.corners for d in darts],
                           allowances=allowances, seams=seams,
                           double_notches=piece_name.startswith("back"))  # by convention
    if result.fold:
        _grain_along_fold(result)
    return result


def _grain_along_fold(piece):
    """A piece on the fold has its straight grain along the fold (the fabric's fold is a
    warp thread): the grain line turned parallel to the fold's chord, same centre and length."""
    fold = np.asarray(piece.stretches[piece.fold], dtype=float)
    direction = fold[-1] - fold[0]
    direction /= np.linalg.norm(direction)
    grain = np.asarray(piece.grain, dtype=float)
    if np.dot(grain[1] - grain[0], direction) < 0:
        direction = -direction
    centre, half = grain.mean(axis=0), 0.5 * np.linalg.norm(grain[1] - grain[0])
    piece.grain = np.array([centre - half * direction, centre + half * direction])


def _landmark_names():
    from MTMWorkbench.core.landmarks import LANDMARKS

    return LANDMARKS


# --- the report ------------------------------------------------------------------------------

def _kink(result):
    """``kink_deg``: the most a line round the flattened piece turns at one node past its own
    turn on the garment's surface (a tooth; :func:`~MTMWorkbench.core.flattening.bends.
    excess_turns`), and ``kink_line``, which line."""
    from MTMWorkbench.core.flattening.bends import excess_turns

    worst, where = 0.0, ""
    for line, nodes in result.mesh.boundary_nodes.items():
        turns = excess_turns(nodes, result.garment_vertices, result.flat.triangles, result.flat.uv)
        if len(turns) and turns.max() > worst:
            worst, where = float(turns.max()), line
    return {"kink_deg": worst, "kink_line": where}


def scheme_report(scan, scheme, pieces, results, pattern_pieces=(), levels=None, ease=None, truings=()):
    """The ``report.json`` dict of one scheme (anything :func:`as_scheme` takes) from
    :func:`flatten_scheme`'s results; with the pattern pieces and the body's levels
    (name -> height, mm, see :func:`~MTMWorkbench.cad.flat_scheme.fit_levels`) its fit tables too (levels, seam
    junctions, grain: :func:`MTMWorkbench.pattern.fit.fit_tables`), each level against
    the body plus the ``ease`` the run added (name -> mm), and the ``truings``
    (:func:`MTMWorkbench.pattern.truing.true_pattern`) that made them."""
    from shapely.geometry import Polygon

    from MTMWorkbench.core.triangles import triangle_areas
    from MTMWorkbench.pattern.fit import fit_tables
    from MTMWorkbench.pattern.report import make_report

    scheme = as_scheme(scheme)
    piece_rows, curve_rows, seam_rows = [], [], []
    nets = {p.name: p.net for p in pattern_pieces}
    for name, r in results.items():
        mesh, flat = r.mesh, r.flat
        # With ease the garment surface is the body's, grown as its mesh grew.
        grown = triangle_areas(r.garment_vertices, mesh.triangles).sum() / mesh.stats["area"]
        piece_rows.append({"name": name, "area_surface_mm2": float(mesh.stats["face_area"] * grown),
                           "area_mesh_mm2": float(mesh.stats["area"] * grown), "area_pattern_mm2": float(flat.area_2d),
                           "area_body_mm2": float(mesh.stats["face_area"]),
                           **({"area_net_mm2": float(Polygon(nets[name]).area)} if name in nets else {}),
                           "triangles": int(len(flat.triangles)), "strain_rms_pct": float(flat.rms_strain_pct),
                           "strain_max_pct": float(flat.max_strain_pct), "strain_p99_pct": float(flat.p99_strain_pct),
                           **_kink(r)})
        totals = {}
        for stretch, line in zip(scheme.piece(name).stretch_names, pieces[name]["lines"]):
            length_3d, length_2d = r.lines[stretch]
            t = totals.setdefault(line, [0.0, 0.0])
            t[0] += length_3d
            t[1] += length_2d
        for line, (length_3d, length_2d) in totals.items():
            curve_rows.append({"name": line, "piece": name, "length_3d_mm": length_3d, "length_2d_mm": length_2d})
    dart_rows = []
    for dart in scheme.darts:
        r = results[dart.piece]
        row = {"piece": dart.piece, "name": dart.name, "apex": dart.apex}
        if dart.name in r.darts:
            m1, apex, m2 = dart.corners
            opening, intake = r.darts[dart.name]
            row.update(opening_deg=opening, intake_mm=intake, leg_a_mm=r.lines[stretch_name(m1, apex)][1],
                       leg_b_mm=r.lines[stretch_name(apex, m2)][1])
        else:
            row.update(opening_deg=0.0, intake_mm=0.0, leg_a_mm=0.0, leg_b_mm=0.0,
                       dropped=r.dropped.get(dart.name, "not cut"))
        dart_rows.append(row)
    for seam in scheme.seams:
        row = {"name": seam.name, "a": seam.a, "b": seam.b}
        for key, side in zip(("length_a_mm", "length_b_mm"), seam.sides):
            row[key] = sum(results[side.piece].lines[stretch][1] for stretch in side.stretches)
        seam_rows.append(row)
    fit = ([], [], [])
    if pattern_pieces:
        meshes = {name: (r.mesh.vertices, r.flat.triangles, r.flat.uv) for name, r in results.items()}
        fit = fit_tables(scheme, meshes, pattern_pieces, levels or {}, ease=level_ease(levels or {}, ease or {}))
        for row in fit[2]:  # why an on-grain seam was left where the flattening put it
            stretches = {stretch_name(*pair) for pair in scheme.piece(row["piece"]).on_grain}
            side = next(s for s in scheme.seams if s.name == row["seam"]).side(row["piece"])
            if results[row["piece"]].off_grain and stretches & set(side.stretches):
                row["note"] = results[row["piece"]].off_grain
    return make_report(os.path.basename(scan), scheme.name, piece_rows, curve_rows, seam_rows,
                       bounds=METHOD_BOUNDS_PCT.get(scheme.name), levels=fit[0], junctions=fit[1], grain=fit[2],
                       ease=ease or {}, truing=[vars(t) for t in truings], darts=dart_rows)


def level_ease(levels, ease):
    """The girth ease meant at each body level of the fit report (name -> mm): the waist's
    and the bust's their own; just below the armpit the bust's (held up to the armpit)."""
    return {name: float(ease.get("bust" if name == "below armpit" else name, 0.0)) for name in levels}


# --- files -----------------------------------------------------------------------------------

def _write_files(folder, pattern, report, results, pieces, surface_obj, diagnosis, dxf_version=DXF_VERSION):
    from MTMWorkbench.cad.torso_surface import export_step
    from MTMWorkbench.pattern.dxf import write_dxf
    from MTMWorkbench.pattern.pdf import write_bytes, write_tiled_pdf
    from MTMWorkbench.pattern.report import write_report_csv, write_report_json, write_report_md
    from MTMWorkbench.pattern.strain_map import write_layout_png, write_strain_pngs
    from MTMWorkbench.pattern.svg import write_svg

    def path(name):
        return os.path.join(folder, name)

    write_dxf(pattern, path("pattern.dxf"), version=dxf_version)
    write_svg(pattern, path("pattern.svg"))
    write_tiled_pdf(pattern, path("pattern-A4.pdf"), paper="A4")
    write_tiled_pdf(pattern, path("pattern-Letter.pdf"), paper="Letter")
    body = pattern.body or "torso"
    export_step([surface_obj.Shape], path("torso.step"), names=[f"{body} half torso"], product=body)
    export_step([p["face"] for p in pieces.values()], path("pieces.step"), names=list(pieces),
                product=f"{body} scheme {report['scheme']}")
    write_layout_png(pattern, path("layout.png"))
    strain = [path(f"strain-{name}.png") for name in results]
    write_strain_pngs((r.flat.uv, r.flat.triangles, r.flat.edges, r.flat.edge_strain, png,
                       f"{name}: edge strain (scheme {report['scheme']})")
                      for (name, r), png in zip(results.items(), strain))
    write_report_json(report, path("report.json"))
    write_report_md(report, path("report.md"))
    write_report_csv(report, path("report.csv"))
    write_bytes(path("diagnosis.png"), diagnosis.png() if isinstance(diagnosis, DrawnLater) else diagnosis)
    return [path(f) for f in FILES if f != "model.FCStd"] + strain
