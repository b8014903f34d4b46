"""Options shared by the sub-commands that read a scan."""

from MTMWorkbench.core.frame import AXIS_NAMES, UNIT_SCALE


def add_scan_arguments(parser):
    parser.add_argument("scan", help="body scan: .wrl/.wrl.gz (VRML97), .ply, .obj, .stl, .xyz/.asc/.txt")
    parser.add_argument("--unit", choices=sorted(UNIT_SCALE),
                        help="the file's length unit (default: detected from the stature)")
    parser.add_argument("--up", choices=list(AXIS_NAMES), help="the file axis pointing up (default: detected)")
    parser.add_argument("--front", choices=list(AXIS_NAMES),
                        help="the file axis the subject faces (default: detected from the feet)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def scan_overrides(args):
    return {"unit": args.unit, "up": args.up, "front": args.front}
