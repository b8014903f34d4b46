"""``sections SCAN --out FILE``: the preprocessed torso section stack as JSON."""

from MTMWorkbench.cli._options import add_scan_arguments, scan_overrides
from MTMWorkbench.core.body import load_body
from MTMWorkbench.core.sections import torso_sections
from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM

HELP = "cut, fit, resample, symmetrise and hull the torso sections; write them as JSON"


def add_arguments(parser):
    add_scan_arguments(parser)
    parser.add_argument("--out", "-o", required=True, help="section stack file to write (.json)")
    parser.add_argument("--spacing", type=float, default=SECTION_SPACING_MM,
                        help=f"distance between sections, mm (default {SECTION_SPACING_MM:g})")
    parser.add_argument("--samples", type=int, default=SECTION_SAMPLES,
                        help=f"samples per section, even (default {SECTION_SAMPLES})")
    parser.add_argument("--no-symmetrise", dest="symmetrise", action="store_false", help="skip step 4")
    parser.add_argument("--no-hull", dest="convex_hull", action="store_false", help="skip step 6")


def run(args):
    body = load_body(args.scan, **scan_overrides(args))
    stack = torso_sections(body, spacing=args.spacing, samples=args.samples,
                           symmetrise=args.symmetrise, convex_hull=args.convex_hull)
    stack.save(args.out)
    if args.json:
        import json

        print(json.dumps({"out": args.out, "sections": stack.n_sections, "samples": stack.samples_per_section,
                          "bottom_mm": float(stack.heights[0]), "top_mm": float(stack.heights[-1])}))
    else:
        print(f"wrote {stack.n_sections} sections x {stack.samples_per_section} samples "
              f"({stack.heights[0]:.0f}-{stack.heights[-1]:.0f} mm) to {args.out}")
    return 0
