"""``batch SCAN... | --from-dir DIR --out OUT``: the whole run of many scans on a Dask cluster."""

import json
import sys

from MTMWorkbench.cli.run import parse_seam_allowance
from MTMWorkbench.core.ease import EASE_NAMES, parse_ease
from MTMWorkbench.core.frame import AXIS_NAMES, UNIT_SCALE
from MTMWorkbench.defaults import DXF_VERSION, EASE_MM, MESH_SIZE_MM, SCHEMES
from MTMWorkbench.errors import MTMError

HELP = "the whole run of many scans, one Dask task each: OUT/<scan>/ as run writes it, OUT/batch.csv and .md"


def add_arguments(parser):
    parser.add_argument("scans", nargs="*", metavar="SCAN", help="scan files (or --from-dir)")
    parser.add_argument("--from-dir", metavar="DIR", help="every scan file in this folder")
    parser.add_argument("--out", "-o", required=True, help="output folder: OUT/<scan stem>/ per scan")
    parser.add_argument("--scheme", default=SCHEMES, help="A, B, C, all (default), a comma list, or a scheme file")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="worker processes of the local cluster (default one per core)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786",
                        help="a running Dask cluster (dask scheduler / dask worker) instead of a local one")
    parser.add_argument("--seam-allowance", action="append", metavar="MM|CLASS=MM", help="as for run")
    parser.add_argument("--ease", action="append", metavar="NAME=MM",
                        help=f"as for run ({', '.join(EASE_NAMES)}, or none)")
    parser.add_argument("--h", type=float, default=MESH_SIZE_MM, metavar="MM",
                        help=f"target mesh edge length, mm (default {MESH_SIZE_MM:g})")
    parser.add_argument("--unit", choices=sorted(UNIT_SCALE), help="every file's length unit (default: detected)")
    parser.add_argument("--up", choices=list(AXIS_NAMES), help="every file's up axis (default: detected)")
    parser.add_argument("--front", choices=list(AXIS_NAMES), help="every file's front axis (default: detected)")
    parser.add_argument("--dxf-version", choices=("R12", "R2000"), default=DXF_VERSION, help="as for run")
    parser.add_argument("--json", action="store_true", help="print the rows as one JSON object at the end")


def run(args):
    from MTMWorkbench.batch import run_batch, scans_in
    from MTMWorkbench.core.schemes import load_scheme, scheme_names

    if bool(args.scans) == bool(args.from_dir):
        raise MTMError("batch", "give scan files or --from-dir DIR (one of the two)")
    if args.workers is not None and args.workers < 1:
        raise MTMError("--workers", f"must be 1 or more, not {args.workers}")
    if args.workers is not None and args.scheduler:
        raise MTMError("--workers", "a --scheduler's cluster has its own workers")
    if not args.h > 0:
        raise MTMError("--h", f"the target edge length must be positive, not {args.h}")
    scans = scans_in(args.from_dir) if args.from_dir else list(args.scans)
    for name in scheme_names(args.scheme):
        load_scheme(name)  # an unknown scheme fails before any work
    options = {"schemes": args.scheme, "seam_allowance": parse_seam_allowance(args.seam_allowance),
               "ease": parse_ease(args.ease, EASE_MM), "h": args.h, "unit": args.unit, "up": args.up,
               "front": args.front, "dxf_version": args.dxf_version}

    def progress(text):
        print(text, file=sys.stderr, flush=True)

    result = run_batch(scans, args.out, options, workers=args.workers, scheduler=args.scheduler, progress=progress)
    if args.json:
        print(json.dumps({"out": args.out, "ran": result.ran, "seconds": round(result.seconds, 1),
                          "rows": result.rows}, indent=1))
    else:
        print(f"{len(result.rows)} scan(s): {result.count('done')} done, {result.count('failed')} failed "
              f"({result.ran} run now, {result.seconds:.0f} s) -> {args.out}/batch.md")
    return 0 if not result.count("failed") else 1
