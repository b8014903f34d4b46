"""Many customers: the whole run over many scans on a Dask cluster.

A workshop receives scans all day; one core turns one body into its patterns in about a
minute. :func:`run_batch` hands one task per scan to Dask distributed (a LocalCluster of one
single-threaded worker process per core, or a running cluster at ``scheduler``), each task
the same :func:`MTMWorkbench.cad.pipeline.run_pipeline` that ``run`` calls, in that worker's
own FreeCAD. One task per scan, not per scheme: the scheme tasks of one scan would each
rebuild the shared torso, and ``bench/batch.py --split`` measured one task per scan 1.37x as
fast on 2 workers and 1.48x on 4 (2 scans, every scheme, 2 cores).

Each scan's files are written to ``OUT/.tmp-<stem>-*/`` and renamed to ``OUT/<stem>/`` when
complete, with ``OUT/<stem>/batch.json`` (the scan's row), so a folder is either complete or
absent. A scan that fails (a bad file, no torso) leaves ``OUT/<stem>.failed.json`` with its
one-line error and never stops the others. A rerun skips every complete folder and every
recorded failure whose scan file has not changed since, so a crashed batch resumes where it
stopped. A task whose worker died (killed, out of memory) is run again on another worker by
the scheduler (Dask's ``allowed-failures``). ``OUT/batch.csv`` and ``OUT/batch.md`` list every
scan: status, error, seconds, girths, worst line, worst seam and the verdict.

Workers elsewhere (``dask scheduler`` on one machine, ``dask worker tcp://HOST:8786`` on
others, see the README) must see the scans and ``OUT`` at the same paths (a shared file
system) and import this package (``PYTHONPATH``).
"""

import csv
import io
import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field

from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.core.readers import EXTENSIONS, format_from_name, scan_stem
from MTMWorkbench.errors import MTMError

#: Columns of ``batch.csv`` (``batch.md`` shows the same).
COLUMNS = ("scan", "stem", "status", "error", "seconds", "bust_mm", "waist_mm", "hip_mm",
           "worst_line", "worst_line_pct", "worst_seam", "worst_seam_mm", "verdict")

#: A folder's row, written last before the folder is renamed into place.
ROW_FILE = "batch.json"
FAILED_SUFFIX = ".failed.json"
TEMPORARY_PREFIX = ".tmp-"


@dataclass
class BatchResult:
    """What :func:`run_batch` did: one row per scan (dicts with :data:`COLUMNS`), in the
    order of the scans; ``ran`` how many scans were run now (the rest were complete)."""

    rows: list = field(default_factory=list)
    ran: int = 0
    seconds: float = 0.0

    def count(self, status):
        return sum(1 for row in self.rows if row["status"] == status)


def scans_in(folder):
    """The scan files of a folder (by their extensions), sorted by name."""
    if not os.path.isdir(folder):
        raise MTMError(folder, "no such folder")
    names = sorted(n for n in os.listdir(folder)
                   if format_from_name(n) is not None and os.path.isfile(os.path.join(folder, n)))
    if not names:
        raise MTMError(folder, f"no scan files in it ({', '.join(EXTENSIONS)})")
    return [os.path.join(folder, n) for n in names]


def _checked_scans(scans):
    stems = {}
    for scan in scans:
        stem = scan_stem(scan)
        if stem in stems:
            raise MTMError(scan, f"has the same name as {stems[stem]}: both would write {stem}/")
        stems[stem] = scan
    return [os.path.abspath(s) for s in scans]


def _signature(scan):
    """What says a scan file changed since a failure was recorded: its size and mtime."""
    try:
        stat = os.stat(scan)
    except OSError:
        return None
    return [stat.st_size, stat.st_mtime_ns]


def earlier_row(scan, out):
    """The row of a scan done (or failed on an unchanged file) by an earlier batch, or None."""
    stem = scan_stem(scan)
    try:
        with open(os.path.join(out, stem, ROW_FILE)) as handle:
            return {**json.load(handle), "status": "done"}
    except (OSError, ValueError):
        pass
    try:
        with open(os.path.join(out, stem + FAILED_SUFFIX)) as handle:
            failed = json.load(handle)
    except (OSError, ValueError):
        return None
    return failed["row"] if failed.get("signature") == _signature(scan) else None


def _row(scan, status, seconds, error="", result=None):
    row = {column: "" for column in COLUMNS}
    row.update(scan=scan, stem=scan_stem(scan), status=status, error=error, seconds=round(seconds, 1))
    if result is None:
        return row
    from MTMWorkbench.pattern.report import worst_items

    measured = result.model.measurements
    row.update(bust_mm=round(measured.bust_girth, 1), waist_mm=round(measured.waist_girth, 1),
               hip_mm=round(measured.hip_girth, 1))
    lines, seams, verdicts = [], [], []
    for name, scheme in result.schemes.items():
        worst = worst_items(scheme.report)
        if worst["line"] is not None:
            lines.append((abs(worst["line"][1]), f"{name} {worst['line'][0]}", worst["line"][1]))
        if worst["seam"] is not None:
            seams.append((abs(worst["seam"][1]), f"{name} {worst['seam'][0]}", worst["seam"][1]))
        within = worst["within"]
        verdicts.append(f"{name} {'no bounds' if within is None else 'within' if within else 'outside'}")
    if lines:
        row.update(worst_line=max(lines)[1], worst_line_pct=round(max(lines)[2], 3))
    if seams:
        row.update(worst_seam=max(seams)[1], worst_seam_mm=round(max(seams)[2], 3))
    row["verdict"] = ", ".join(verdicts)
    return row


def run_one(scan, out, options):
    """One scan's whole run into ``out/<stem>/`` (atomically); its row. Never raises for the
    scan's own problems: a failure is a row with status ``failed`` and its one-line error
    (and ``out/<stem>.failed.json``). Runs in a Dask worker, in this process for tests."""
    started = time.perf_counter()
    earlier = earlier_row(scan, out)
    if earlier is not None:
        return earlier
    stem = scan_stem(scan)
    final = os.path.join(out, stem)
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix=f"{TEMPORARY_PREFIX}{stem}-", dir=out)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(work, 0o777 & ~umask)  # the folder a user gets, not mkdtemp's private one
    try:
        from MTMWorkbench.cad.freecad_env import ensure_freecad

        ensure_freecad()
        from MTMWorkbench.cad.pipeline import run_pipeline

        # one scheme after another: the cluster already keeps every core busy
        result = run_pipeline(scan, work, parallel=False, **options)
        row = _row(scan, "done", time.perf_counter() - started, result=result)
        with atomic_write(os.path.join(work, ROW_FILE)) as handle:
            json.dump(row, handle, indent=1)
        try:
            os.rename(work, final)
        except OSError:
            if not os.path.isfile(os.path.join(final, ROW_FILE)):
                raise
            # a retried task finished it first: its folder is as good as this one
        return row
    except MTMError as exc:
        return _failed(scan, out, time.perf_counter() - started, f"error: {exc}")
    except Exception as exc:  # noqa: BLE001 - one scan's bug must not stop the batch
        from MTMWorkbench.cli import _internal_error_line

        return _failed(scan, out, time.perf_counter() - started, _internal_error_line(exc, "batch"))
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _failed(scan, out, seconds, line):
    row = _row(scan, "failed", seconds, error=line)
    with atomic_write(os.path.join(out, scan_stem(scan) + FAILED_SUFFIX)) as handle:
        json.dump({"row": row, "signature": _signature(scan)}, handle, indent=1)
    return row


def _start_cluster(workers, scheduler):
    """A Dask client: on the cluster at ``scheduler``, or on a new LocalCluster of
    ``workers`` single-threaded worker processes (default one per core)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise MTMError("batch", "Dask distributed is not installed (Debian: python3-distributed)") from None
    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except OSError as exc:
            raise MTMError(scheduler, f"no Dask scheduler answers there ({exc})") from None
    # processes, not threads: FreeCAD is one document engine per process
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=":0")  # a free port: another cluster may hold 8787
    return Client(cluster), cluster


def _has_dashboard():
    import importlib.util

    return importlib.util.find_spec("bokeh") is not None


def dashboard_line(client):
    """Where the Dask dashboard is (its plots need bokeh, which Debian 12 does not package;
    its info pages need nothing more), or that the scheduler serves none."""
    try:
        served = "dashboard" in client.scheduler_info().get("services", {})
    except Exception:  # noqa: BLE001 - a scheduler that will not say has none to show
        served = False
    if not served:
        return "Dask dashboard: not served by this scheduler"
    link = client.dashboard_link
    if _has_dashboard():
        return f"Dask dashboard: {link}"
    # Debian 12 has no bokeh: the dashboard's plots say so, its info pages work
    return f"Dask dashboard: {link} (its plots need bokeh; {link.rsplit('/', 1)[0]}/info/main/workers.html works)"


def run_batch(scans, out, options=None, workers=None, scheduler=None, progress=None, client=None):
    """The whole run of every scan, one Dask task each; the rows and ``OUT/batch.csv``/``.md``.

    Parameters
    ----------
    scans : list of str
        Scan files; their stems must differ (each names its folder).
    out : str
        ``out/<stem>/`` per scan, as ``run`` writes it, plus ``batch.json``.
    options : dict, optional
        Keyword arguments of :func:`~MTMWorkbench.cad.pipeline.run_pipeline` (schemes, ease,
        seam_allowance, h, unit, up, front, landmarks_file, dxf_version).
    workers : int, optional
        Worker processes of the LocalCluster (default one per core).
    scheduler : str, optional
        ``tcp://HOST:8786`` of a running cluster (then ``workers`` is the cluster's own).
    progress : callable(text), optional
        Told the dashboard's address and, after each scan, done / failed / running / left.
    client : distributed.Client, optional
        Use this client (tests); it is left open.

    Returns
    -------
    BatchResult
    """
    started = time.perf_counter()
    scans = _checked_scans(scans)
    options = dict(options or {})
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise MTMError(out, f"cannot make the output folder: {exc.strerror or exc}") from None
    rows = {scan: earlier_row(scan, out) for scan in scans}
    todo = [scan for scan in scans if rows[scan] is None]
    result = BatchResult(ran=len(todo))
    say = progress or (lambda text: None)
    if todo:
        own = client is None
        cluster = None
        if own:
            client, cluster = _start_cluster(workers, scheduler)
        try:
            from distributed import as_completed

            say(dashboard_line(client))
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            say(f"{len(todo)} scan(s) to run on {n_workers} worker(s); {len(scans) - len(todo)} done before")
            # pure=False: a rerun after a failed attempt must really run again
            futures = {client.submit(run_one, scan, os.path.abspath(out), options, key=f"mtm-{scan_stem(scan)}-"
                                     f"{time.time_ns()}", pure=False, retries=1): scan for scan in todo}
            finished, times = 0, []
            for future in as_completed(futures):
                scan = futures[future]
                try:
                    rows[scan] = future.result()
                except Exception as exc:  # noqa: BLE001 - the task itself never raises: its workers died
                    # not recorded as the scan's failure: a rerun tries it again
                    rows[scan] = _row(scan, "failed", 0.0, error=f"error: {scan}: its task could not finish on "
                                                                 f"the cluster ({type(exc).__name__}: {exc})")
                finished += 1
                times.append(rows[scan]["seconds"] or 0.0)
                left = len(todo) - finished
                eta = (sum(times) / len(times)) * left / n_workers if times else 0.0
                done = sum(1 for s in todo if rows[s] is not None and rows[s]["status"] == "done")
                failed = sum(1 for s in todo if rows[s] is not None and rows[s]["status"] == "failed")
                say(f"[{time.perf_counter() - started:6.0f} s] {rows[scan]['stem']}: {rows[scan]['status']}"
                    f"{(' (' + rows[scan]['error'] + ')') if rows[scan]['error'] else ''} | done {done}, "
                    f"failed {failed}, running {min(left, n_workers)}, left {left}, about {eta:.0f} s to go")
        finally:
            if own:
                client.close()
                if cluster is not None:
                    cluster.close()
    _remove_leftovers(out, [scan_stem(s) for s in todo])
    result.rows = [rows[scan] for scan in scans]
    result.seconds = time.perf_counter() - started
    write_tables(result.rows, out)
    return result


def _remove_leftovers(out, stems):
    """The temporary folders of these scans' tasks whose worker died mid-run (every task of
    theirs has ended, so none is in use)."""
    prefixes = tuple(f"{TEMPORARY_PREFIX}{stem}-" for stem in stems)
    for name in os.listdir(out) if prefixes else ():
        if name.startswith(prefixes) and os.path.isdir(os.path.join(out, name)):
            shutil.rmtree(os.path.join(out, name), ignore_errors=True)


def write_tables(rows, out):
    """``out/batch.csv`` and ``out/batch.md``: one row per scan."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({c: row.get(c, "") for c in COLUMNS} for row in rows)
    with atomic_write(os.path.join(out, "batch.csv")) as handle:
        handle.write(buffer.getvalue())
    done = sum(1 for r in rows if r["status"] == "done")
    lines = ["# Batch run", "", f"{len(rows)} scan(s): {done} done, {len(rows) - done} failed.", "",
             "| scan | status | error | s | bust | waist | hip | worst line % | worst seam mm | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        line = f"{r['worst_line']} {r['worst_line_pct']}" if r["worst_line"] else ""
        seam = f"{r['worst_seam']} {r['worst_seam_mm']}" if r["worst_seam"] else ""
        error = str(r["error"]).replace("|", "\\|")
        lines.append(f"| {r['stem']} | {r['status']} | {error} | {r['seconds']} | {r['bust_mm']} | {r['waist_mm']} | "
                     f"{r['hip_mm']} | {line} | {seam} | {r['verdict']} |")
    with atomic_write(os.path.join(out, "batch.md")) as handle:
        handle.write("\n".join(lines) + "\n")
