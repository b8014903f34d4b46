"""Batch benchmark: scans per hour on a Dask LocalCluster with 1 and with 2 workers, same run.

Also times the other way to split the work, one task per (scan, scheme) instead of one per
scan, on 2 and on 4 workers: each scheme task then rebuilds the scan's shared torso stages.
Prints the rates and their ratios (target, issue 17: 2 workers about twice 1 on 2 cores; the
per-scan split no slower than the per-scheme one, else ``MTMWorkbench.batch`` should split).

    /usr/bin/python3 bench/batch.py [--scans N] [--scheme A|all] [--split]

The scans are the bundled sample and the population's point files (``MTM_SHARED`` or
``../shared``), the first N; each run writes to a temporary folder.
"""

import argparse
import os
import pathlib
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from MTMWorkbench.batch import run_batch, run_one  # noqa: E402
from MTMWorkbench.core.readers import scan_stem  # noqa: E402
from MTMWorkbench.core.schemes import scheme_names  # noqa: E402

SHARED = pathlib.Path(os.environ.get("MTM_SHARED", ROOT.parent / "shared"))


def bench_scans(n):
    scans = [ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"]
    scans += sorted((SHARED / "bodies-population").glob("*/*_scan_points.wrl.gz"))
    return [str(s) for s in scans[:n]]


def cluster(workers):
    from distributed import Client, LocalCluster

    local = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(local), local


def per_scan(scans, workers, scheme):
    client, local = cluster(workers)
    try:
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            result = run_batch(scans, out, {"schemes": scheme}, client=client)
            seconds = time.perf_counter() - started
    finally:
        client.close()
        local.close()
    assert result.count("done") == len(scans), [r["error"] for r in result.rows if r["error"]]
    return seconds


def per_scheme(scans, workers, scheme):
    from distributed import wait

    client, local = cluster(workers)
    try:
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            futures = [client.submit(run_one, scan, os.path.join(out, f"{scan_stem(scan)}-{name}"),
                                     {"schemes": name}, pure=False)
                       for scan in scans for name in scheme_names(scheme)]
            wait(futures)
            rows = [f.result() for f in futures]
            seconds = time.perf_counter() - started
    finally:
        client.close()
        local.close()
    assert all(r["status"] == "done" for r in rows), [r["error"] for r in rows if r["error"]]
    return seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", type=int, default=4, help="how many scans (default 4)")
    parser.add_argument("--scheme", default="all", help="the schemes of each run (default all)")
    parser.add_argument("--split", action="store_true", help="also time one task per (scan, scheme)")
    args = parser.parse_args()
    scans = bench_scans(args.scans)
    print(f"{len(scans)} scans, schemes {args.scheme}, {os.cpu_count()} cores")
    rates = {}
    for workers in (1, 2):
        seconds = per_scan(scans, workers, args.scheme)
        rates[workers] = 3600.0 * len(scans) / seconds
        print(f"  one task per scan, {workers} worker(s): {seconds:6.1f} s, {rates[workers]:6.1f} scans per hour")
    print(f"  2 workers / 1 worker: {rates[2] / rates[1]:.2f}x (target about {min(2, os.cpu_count() or 1)}x)")
    if args.split and len(scheme_names(args.scheme)) > 1:
        for workers in (2, 4):
            whole = per_scan(scans, workers, args.scheme) if workers != 2 else len(scans) * 3600.0 / rates[2]
            split = per_scheme(scans, workers, args.scheme)
            print(f"  {workers} workers: one task per scan {whole:6.1f} s, one per (scan, scheme) {split:6.1f} s: "
                  f"per scan {split / whole:.2f}x as fast")


if __name__ == "__main__":
    main()
