"""Batch runs on a Dask LocalCluster: every scan's folder complete or absent, failures
recorded without stopping the others, a killed worker's scan run again, a rerun idle."""

import csv
import json
import os
import signal
import threading
import time

import pytest

from conftest import PYTHON, ROOT, SHARED, run_cli

distributed = pytest.importorskip("distributed")

POPULATION = SHARED / "bodies-population"
#: Slim bodies with few points run fastest.
BODIES = ("p14_slim_male_24", "p06_slim_male_52", "p10_slim_male_38", "p23_slim_female_71")
OPTIONS = {"schemes": "A"}

pytestmark = pytest.mark.skipif(not all((POPULATION / b).is_dir() for b in BODIES),
                                reason="needs ../shared/bodies-population")


def scan_of(body):
    return str(POPULATION / body / f"{body}_scan_points.wrl.gz")


def broken(folder):
    path = folder / "broken_scan.wrl"
    path.write_text("#VRML V2.0 utf8\nShape { geometry PointSet { coord Coordinate { point [ 1 2 3 ] } } }\n")
    return str(path)


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster

    local = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(local)
    yield client
    client.close()
    local.close()


def complete(folder):
    row = json.loads((folder / "batch.json").read_text())
    return row["status"] == "done" and (folder / "A" / "pattern.dxf").is_file() and (folder / "report.md").is_file()


def test_four_bodies_and_a_broken_file_give_four_folders_one_failed_row_and_a_rerun_does_nothing(tmp_path, cluster):
    from MTMWorkbench.batch import run_batch

    out = tmp_path / "out"
    scans = [scan_of(b) for b in BODIES] + [broken(tmp_path)]
    said = []
    result = run_batch(scans, str(out), OPTIONS, client=cluster, progress=said.append)
    assert result.ran == 5 and result.count("done") == 4 and result.count("failed") == 1
    stems = sorted(p.name for p in out.iterdir() if p.is_dir())
    assert stems == sorted(f"{b}_scan_points" for b in BODIES)  # no temporary folder left
    assert all(complete(out / stem) for stem in stems)
    failed = [r for r in result.rows if r["status"] == "failed"]
    assert failed[0]["stem"] == "broken_scan" and "too few for a body scan" in failed[0]["error"]
    assert "\n" not in failed[0]["error"]
    with open(out / "batch.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["stem"] for r in rows] == [f"{b}_scan_points" for b in BODIES] + ["broken_scan"]
    for row in rows[:4]:
        # girths of adults, the method's bounds met on every one
        assert 700 < float(row["bust_mm"]) < 1300 and 550 < float(row["waist_mm"]) < 1300
        assert float(row["worst_line_pct"]) < 3.1 and abs(float(row["worst_seam_mm"])) < 1.0
        assert row["verdict"] == "A within"
    assert "broken_scan | failed" in (out / "batch.md").read_text()
    assert any("done 4, failed 1" in line for line in said)
    # a rerun: nothing to do, the same table
    started = time.perf_counter()
    again = run_batch(scans, str(out), OPTIONS, client=cluster)
    assert again.ran == 0 and time.perf_counter() - started < 5.0
    assert [(r["stem"], r["status"]) for r in again.rows] == [(r["stem"], r["status"]) for r in result.rows]
    # a fixed file is tried again
    os.utime(scans[-1], ns=(time.time_ns(), time.time_ns() + 10**9))
    assert run_batch(scans, str(out), OPTIONS, client=cluster).ran == 1


def test_a_worker_killed_in_the_middle_still_ends_with_every_folder_complete(tmp_path, cluster):
    from MTMWorkbench.batch import run_batch

    out = tmp_path / "out"
    scans = [scan_of(b) for b in BODIES[:3]]
    outcome = {}
    runner = threading.Thread(target=lambda: outcome.update(result=run_batch(scans, str(out), OPTIONS, client=cluster)))
    runner.start()
    deadline = time.time() + 120
    while time.time() < deadline and not any(cluster.processing().values()):
        time.sleep(0.2)
    time.sleep(5.0)  # well into the run: FreeCAD loaded, the scan being read
    busy = [address for address, tasks in cluster.processing().items() if tasks]
    assert busy, "no task started"
    pids = cluster.run(os.getpid)
    os.kill(pids[busy[0]], signal.SIGKILL)
    runner.join(timeout=900)
    assert not runner.is_alive()
    result = outcome["result"]
    assert result.count("done") == 3
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == sorted(f"{b}_scan_points" for b in BODIES[:3])
    assert all(complete(out / f"{b}_scan_points") for b in BODIES[:3])


def test_the_batch_command_names_what_failed_and_refuses_bad_usage(tmp_path):
    bad = broken(tmp_path)
    done = run_cli("batch", bad, "--out", tmp_path / "out", "--workers", "1", "--scheme", "A")
    assert done.returncode == 1, done.stderr
    assert "broken_scan: failed" in done.stderr and "1 scan(s): 0 done, 1 failed" in done.stdout
    assert "Dask dashboard: http://" in done.stderr
    assert "Traceback" not in done.stderr
    for args, message in ((("--out", tmp_path / "o"), "give scan files or --from-dir"),
                          ((bad, "--from-dir", tmp_path, "--out", tmp_path / "o"), "give scan files or --from-dir"),
                          (("--from-dir", tmp_path / "none", "--out", tmp_path / "o"), "no such folder"),
                          ((bad, "--out", tmp_path / "o", "--scheme", "Z"), "Z"),
                          ((bad, bad, "--out", tmp_path / "o"), "same name")):
        failed = run_cli("batch", *args)
        assert failed.returncode == 2 and message in failed.stderr and "Traceback" not in failed.stderr, failed.stderr
        assert len(failed.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_a_running_cluster_from_dask_scheduler_and_dask_worker_is_used_with_scheduler(tmp_path):
    import socket
    import subprocess

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    scheduler = subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                  "--port", str(port), "--no-dashboard"], env=env, cwd=tmp_path,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_worker", address, "--nworkers", "1",
                               "--nthreads", "1", "--no-dashboard"], env=env, cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        scans = tmp_path / "scans"
        scans.mkdir()
        broken(scans)
        (scans / "notes.txt.bak").write_text("not a scan")
        done = run_cli("batch", "--from-dir", scans, "--out", tmp_path / "out", "--scheduler", address)
        assert done.returncode == 1, done.stderr
        assert "on 1 worker(s)" in done.stderr and "broken_scan: failed" in done.stderr
        assert json.loads((tmp_path / "out" / "broken_scan.failed.json").read_text())["row"]["status"] == "failed"
        nobody = run_cli("batch", "--from-dir", scans, "--out", tmp_path / "o2", "--scheduler", "tcp://127.0.0.1:9")
        assert nobody.returncode == 2 and "no Dask scheduler answers there" in nobody.stderr
    finally:
        for process in (worker, scheduler):
            process.terminate()
            process.wait(timeout=60)
