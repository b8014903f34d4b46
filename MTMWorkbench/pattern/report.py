"""Accuracy report of one cutting scheme: the method's Tables 1 and 2 for our own patterns.

A report is a plain dict (JSON-ready) that other tools read; its shape is fixed::

    {"scan": "...", "scheme": "B",
     "pieces": [{"name": "front", "area_surface_mm2": ..., "area_mesh_mm2": ...,
                 "area_pattern_mm2": ..., "triangles": ..., "strain_rms_pct": ...,
                 "strain_max_pct": ...}],
     "curves": [{"name": "FNP-FWP", "piece": "front", "length_3d_mm": ..., "length_2d_mm": ...}],
     "seams":  [{"name": "side", "a": "front", "b": "back", "length_a_mm": ..., "length_b_mm": ...}],
     "bounds": {"area": 0.27, "line": 1.51} or None,
     "levels":    [{"name": "bust", "z_mm": ..., "length_3d_mm": ..., "length_2d_mm": ..., "ease_mm": ...,
                    "ease_target_mm": ...}],
     "junctions": [{"at": "SNP", "pieces": ["front", "back"], "angle_deg": ...}],
     "grain":     [{"piece": "front", "seam": "side", "class": "side", "angle_deg": ...}],
     "ease": {"bust": 80.0, ...},
     "units": "mm", "created_by": "MTM Workbench 0.1.0"}

With wearing ease (:mod:`MTMWorkbench.core.ease`, ``ease``) the 3-D surface, mesh and
structure lines are the garment's, the body's surface offset by the ease: what was
flattened (``run`` adds each piece's ``area_body_mm2`` too, the body under it). The levels
stay the body's: ``length_3d_mm`` is on the body, and ``ease_target_mm`` the girth ease
meant there.

``levels``, ``junctions`` and ``grain`` (how the pattern fits, see
:mod:`MTMWorkbench.pattern.fit`) may be empty: a level's lengths are the half body's, summed
over the pieces of the half, and ``ease_mm`` is what the pattern adds to the whole girth
there, ``2 (length_2d - length_3d)``, to be held to ``ease_target_mm``; a junction's angle
is the one its two outlines make as sewn; a grain row is a seam's angle off the piece's
grain line.

Everything is stored in mm and mm^2; the Markdown tables show cm and cm^2 as the paper does
(Yang & Zhang, Tables 1 and 2). Errors are always the 2-D pattern (or the 3-D mesh) against
the 3-D surface, ``100 (x - surface) / surface`` %. A bound is met when the error rounded to
0.01 % (the precision of the bounds and of the tables) is at most the bound: the paper's own
worst values (e.g. scheme C's SNP-FNP, -1.9247 % against its bound 1.92 %) then meet the
paper's bounds. ``tests/test_accuracy.py`` compares unrounded values, so the two can differ
within 0.005 % of a bound.

Pure Python: no FreeCAD, no numpy needed (numpy scalars are accepted and converted).
"""

import csv
import json
import math
import numbers

from MTMWorkbench import __version__
from MTMWorkbench.core.atomic import atomic_write
from MTMWorkbench.errors import MTMError

#: A seam whose two flat sides differ by more than this (mm) cannot be sewn flat without easing.
SEAM_EASE_LIMIT_MM = 1.0

#: A body level whose pattern length differs from the body's by more than this, %, is flagged.
LEVEL_LIMIT_PCT = 1.0
#: Sewn lines should run on straight through a seam's end: a junction off 180 degrees by
#: more than this is flagged.
JUNCTION_LIMIT_DEG = 5.0
#: A side seam more than this off the grain sews like a bias edge: flagged, degrees.
SIDE_GRAIN_LIMIT_DEG = 10.0
#: A line round a piece that turns this much more at one node than the body's line does
#: there has a kink the body has not: flagged, degrees.
KINK_LIMIT_DEG = 10.0
#: A dart opening wider than this is flagged, degrees: its mouth takes in more than 0.8 of
#: its length (2 tan 22.5 deg = 0.83), an intake a drafting room splits into two darts or
#: a panel seam (a block's bust and waist darts open 10-30 degrees).
DART_OPENING_LIMIT_DEG = 45.0

PIECE_NUMBERS = ("area_surface_mm2", "area_mesh_mm2", "area_pattern_mm2", "strain_rms_pct", "strain_max_pct")
CURVE_NUMBERS = ("length_3d_mm", "length_2d_mm")
SEAM_NUMBERS = ("length_a_mm", "length_b_mm")
#: Quantities an error % is taken against: zero would make it undefined.
REFERENCE_KEYS = ("area_surface_mm2", "length_3d_mm")

CSV_COLUMNS = ("scan", "scheme", "table", "name", "piece", "a", "b",
               "area_surface_mm2", "area_mesh_mm2", "area_pattern_mm2",
               "mesh_error_mm2", "mesh_error_pct", "pattern_error_mm2", "pattern_error_pct",
               "within_area_bound", "triangles", "strain_rms_pct", "strain_max_pct", "strain_p99_pct", "kink_deg",
               "length_3d_mm", "length_2d_mm", "length_error_mm", "length_error_pct", "within_line_bound",
               "length_a_mm", "length_b_mm", "difference_mm", "needs_easing",
               "z_mm", "ease_mm", "ease_target_mm", "level_error_pct", "angle_deg", "flagged",
               "intake_mm", "opening_deg", "leg_a_mm", "leg_b_mm", "dropped")


# --------------------------------------------------------------------------- validation

def _number(value, where, label, positive=False):
    """``value`` as a finite non-negative (or positive) float, or MTMError naming ``label``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise MTMError(where, f"{label} is {value!r}, expected a number")
    value = float(value)
    if not math.isfinite(value):
        raise MTMError(where, f"{label} is {value!r}, expected a finite number")
    if positive and value <= 0.0:
        raise MTMError(where, f"{label} is {value!r}, expected a positive number")
    if value < 0.0:
        raise MTMError(where, f"{label} is {value!r}, expected a non-negative number")
    return value


def _count(value, where, label):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise MTMError(where, f"{label} is {value!r}, expected a non-negative integer")
    return int(value)


def _name(value, where, label):
    if not isinstance(value, str) or not value.strip():
        raise MTMError(where, f"{label} is {value!r}, expected a non-empty name")
    return value


def _entry(entry, where, table, index, names, numbers_, counts=()):
    """One row of ``table`` checked and normalised; extra keys are kept as they are."""
    label = f"{table}[{index}]"
    if not isinstance(entry, dict):
        raise MTMError(where, f"{label} is {type(entry).__name__}, expected an object")
    missing = [key for key in names + numbers_ + counts if key not in entry]
    if missing:
        raise MTMError(where, f"{label} lacks {', '.join(missing)}")
    row = dict(entry)
    for key in names:
        row[key] = _name(entry[key], where, f"{label}.{key}")
    label = f"{table}[{index}] {row[names[0]]!r}"
    for key in numbers_:
        row[key] = _number(entry[key], where, f"{label}.{key}", positive=key in REFERENCE_KEYS)
    for key in counts:
        row[key] = _count(entry[key], where, f"{label}.{key}")
    return row


def _list(value, where, table):
    if not isinstance(value, (list, tuple)):
        raise MTMError(where, f"{table} is {type(value).__name__}, expected a list")
    return value


def _unique(keys, where, what):
    seen = set()
    for key in keys:
        if key in seen:
            raise MTMError(where, f"{what} {key!r} appears twice")
        seen.add(key)


def _bounds(bounds, where):
    if bounds is None:
        return None
    if not isinstance(bounds, dict) or set(bounds) != {"area", "line"}:
        raise MTMError(where, f"bounds is {bounds!r}, expected {{'area': %, 'line': %}}")
    return {key: _number(bounds[key], where, f"bounds.{key}") for key in ("area", "line")}


def _validated(report, where):
    """A normalised copy of ``report`` (floats, ints), or MTMError(where, one line)."""
    if not isinstance(report, dict):
        raise MTMError(where, f"the report is {type(report).__name__}, expected an object")
    missing = [key for key in ("scan", "scheme", "pieces", "curves", "seams") if key not in report]
    if missing:
        raise MTMError(where, f"the report lacks {', '.join(missing)}")
    if report.get("units", "mm") != "mm":
        raise MTMError(where, f"units is {report['units']!r}, expected 'mm'")
    out = dict(report)
    out["scan"] = _name(report["scan"], where, "scan")
    out["scheme"] = _name(report["scheme"], where, "scheme")
    out["bounds"] = _bounds(report.get("bounds"), where)

    pieces = [_entry(entry, where, "pieces", i, ("name",), PIECE_NUMBERS, ("triangles",))
              for i, entry in enumerate(_list(report["pieces"], where, "pieces"))]
    if not pieces:
        raise MTMError(where, "the report has no pieces")
    _unique([p["name"] for p in pieces], where, "piece")
    piece_names = {p["name"] for p in pieces}

    curves = [_entry(entry, where, "curves", i, ("name", "piece"), CURVE_NUMBERS)
              for i, entry in enumerate(_list(report["curves"], where, "curves"))]
    seams = [_entry(entry, where, "seams", i, ("name", "a", "b"), SEAM_NUMBERS)
             for i, entry in enumerate(_list(report["seams"], where, "seams"))]
    _unique([(c["name"], c["piece"]) for c in curves], where, "curve (name, piece)")
    _unique([s["name"] for s in seams], where, "seam")
    for table, rows, keys in (("curve", curves, ("piece",)), ("seam", seams, ("a", "b"))):
        for row in rows:
            for key in keys:
                if row[key] not in piece_names:
                    raise MTMError(where, f"{table} {row['name']!r}.{key} is {row[key]!r}, not a piece of the report")
    out["pieces"], out["curves"], out["seams"] = pieces, curves, seams
    out["levels"] = [_entry(entry, where, "levels", i, ("name",), ("z_mm", "length_3d_mm", "length_2d_mm"))
                     for i, entry in enumerate(_list(report.get("levels", []), where, "levels"))]
    for row, entry in zip(out["levels"], report.get("levels", [])):
        row["ease_mm"] = _signed_number(entry.get("ease_mm"), where, f"levels {row['name']!r}.ease_mm")
        row["ease_target_mm"] = _number(entry.get("ease_target_mm", 0.0), where,
                                        f"levels {row['name']!r}.ease_target_mm")
    out["ease"] = {str(name): _number(mm, where, f"ease.{name}") for name, mm in (report.get("ease") or {}).items()}
    out["darts"] = []
    for i, entry in enumerate(_list(report.get("darts", []), where, "darts")):
        row = _entry(entry, where, "darts", i, ("piece", "name", "apex"),
                     ("intake_mm", "leg_a_mm", "leg_b_mm"))
        row["opening_deg"] = _signed_number(entry.get("opening_deg"), where, f"darts[{i}].opening_deg")
        if row["piece"] not in piece_names:
            raise MTMError(where, f"dart {row['name']!r} names {row['piece']!r}, not a piece of the report")
        out["darts"].append(row)
    out["truing"] = []
    for i, entry in enumerate(_list(report.get("truing", []), where, "truing")):
        row = _entry(entry, where, "truing", i, ("piece", "at", "line"), ())
        for key in ("turned_deg", "length_change_mm"):
            row[key] = _signed_number(entry.get(key), where, f"truing[{i}].{key}")
        if row["piece"] not in piece_names:
            raise MTMError(where, f"truing row {i} names {row['piece']!r}, not a piece of the report")
        out["truing"].append(row)
    _unique([row["name"] for row in out["levels"]], where, "level")
    out["junctions"] = []
    for i, entry in enumerate(_list(report.get("junctions", []), where, "junctions")):
        row = _entry(entry, where, "junctions", i, ("at",), ("angle_deg",))
        names = _list(entry.get("pieces"), where, f"junctions[{i}].pieces")
        if not 1 <= len(names) <= 2 or any(name not in piece_names for name in names):
            raise MTMError(where, f"junction at {row['at']!r} joins {names!r}, not one or two pieces of the report")
        row["pieces"] = list(names)
        out["junctions"].append(row)
    out["grain"] = [_entry(entry, where, "grain", i, ("piece", "seam"), ("angle_deg",))
                    for i, entry in enumerate(_list(report.get("grain", []), where, "grain"))]
    for row in out["grain"]:
        if row["piece"] not in piece_names:
            raise MTMError(where, f"grain row {row['seam']!r}.piece is {row['piece']!r}, not a piece of the report")
    return out


def _signed_number(value, where, label):
    """``value`` as a finite float of either sign, or MTMError naming ``label``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise MTMError(where, f"{label} is {value!r}, expected a finite number")
    return float(value)


def make_report(scan, scheme, pieces, curves, seams, bounds=None, levels=(), junctions=(), grain=(), ease=None,
                truing=(), darts=()):
    """Build and validate the report of one scheme.

    Parameters
    ----------
    scan : str
        The scan the pattern was made from (path or body id).
    scheme : str
        Cutting scheme name (``"A"``, ``"B"``...).
    pieces : sequence of dict
        Per piece: ``name``; ``area_surface_mm2`` (3-D surface, > 0), ``area_mesh_mm2``
        (3-D mesh), ``area_pattern_mm2`` (2-D pattern), mm^2; ``triangles`` (int);
        ``strain_rms_pct``, ``strain_max_pct`` (edge strain of the flattening, %).
    curves : sequence of dict
        Per structure curve: ``name``, ``piece`` (a piece name), ``length_3d_mm`` (on the
        surface, > 0), ``length_2d_mm`` (on the pattern).
    seams : sequence of dict
        Per seam: ``name``, ``a`` and ``b`` (the two piece names), ``length_a_mm`` and
        ``length_b_mm`` (the seam's flat length on each piece).
    bounds : dict or None
        The method's bounds for this scheme, ``{"area": %, "line": %}`` (worst area error
        and worst line error the method reached, e.g. ``METHOD_BOUNDS_PCT["B"]``).
    levels, junctions, grain : sequence of dict, optional
        How the pattern fits (see the module docstring): per body level ``name``,
        ``z_mm``, ``length_3d_mm``, ``length_2d_mm``, ``ease_mm`` and optionally
        ``ease_target_mm`` (the girth ease meant there, default 0); per seam end ``at`` (a
        landmark), ``pieces`` (one name for a fold, else two), ``angle_deg``; per piece
        and seam ``piece``, ``seam``, ``angle_deg`` (and optionally its ``class``).
    ease : dict name -> mm, optional
        The wearing ease the pattern was made with (:mod:`MTMWorkbench.core.ease`).
    truing : sequence of dict, optional
        Per free line turned where a seam ends (:mod:`MTMWorkbench.pattern.truing`):
        ``piece``, ``at``, ``line``, ``turned_deg``, ``length_change_mm``.
    darts : sequence of dict, optional
        Per dart of the scheme: ``piece``, ``name``, ``apex``, ``opening_deg``, ``intake_mm``
        (the mouth's width), ``leg_a_mm``, ``leg_b_mm``; a dart left out has ``dropped``
        (why) and zeros.

    Returns
    -------
    dict
        The report (see the module docstring), numbers as float (``triangles`` int).

    Raises
    ------
    MTMError
        ``"report: <problem>"`` on a missing key, an empty name, a non-finite or negative
        number, a zero reference (surface area, 3-D length), a duplicate name or a curve or
        seam naming a piece the report lacks.
    """
    report = {"scan": scan, "scheme": scheme, "pieces": list(pieces), "curves": list(curves),
              "seams": list(seams), "bounds": bounds, "levels": list(levels), "junctions": list(junctions),
              "grain": list(grain), "ease": dict(ease or {}), "truing": list(truing), "darts": list(darts),
              "units": "mm",
              "created_by": f"MTM Workbench {__version__}"}
    return _validated(report, "report")


# --------------------------------------------------------------------------- derived numbers

def _error(value, reference):
    return value - reference, 100.0 * (value - reference) / reference


def _within(error_pct, bound):
    """``|error| <= bound`` at the bounds' precision (0.01 %), the precision the tables show."""
    return None if bound is None else abs(round(error_pct, 2)) <= bound


def _with_area_errors(areas):
    """``areas`` plus the mesh's and the pattern's error against the surface (mm^2 and %)."""
    row = dict(areas)
    for kind in ("mesh", "pattern"):
        row[f"{kind}_error_mm2"], row[f"{kind}_error_pct"] = _error(areas[f"area_{kind}_mm2"],
                                                                    areas["area_surface_mm2"])
    return row


def _derive(report):
    """The report's rows with every error computed (mm, mm^2, %), plus totals and worst items."""
    bounds = report.get("bounds") or {}
    area_bound, line_bound = bounds.get("area"), bounds.get("line")
    pieces = []
    for p in report["pieces"]:
        row = _with_area_errors(p)
        row["within_area_bound"] = _within(row["pattern_error_pct"], area_bound)
        pieces.append(row)
    total = _with_area_errors({key: math.fsum(p[key] for p in report["pieces"])
                               for key in ("area_surface_mm2", "area_mesh_mm2", "area_pattern_mm2")})
    curves = []
    for c, label in zip(report["curves"], _curve_labels(report["curves"])):
        row = dict(c, label=label)
        row["length_error_mm"], row["length_error_pct"] = _error(c["length_2d_mm"], c["length_3d_mm"])
        row["within_line_bound"] = _within(row["length_error_pct"], line_bound)
        curves.append(row)
    seams = []
    for s in report["seams"]:
        row = dict(s)
        row["difference_mm"] = s["length_a_mm"] - s["length_b_mm"]
        row["needs_easing"] = abs(row["difference_mm"]) > SEAM_EASE_LIMIT_MM
        seams.append(row)
    within = (None if area_bound is None else
              all(p["within_area_bound"] for p in pieces) and all(c["within_line_bound"] for c in curves))
    return {"pieces": pieces, "total": total, "curves": curves, "seams": seams,
            "area_bound": area_bound, "line_bound": line_bound, "within": within,
            "worst_area": max(pieces, key=lambda r: abs(r["pattern_error_pct"])),
            "worst_line": max(curves, key=lambda r: abs(r["length_error_pct"]), default=None),
            "worst_seam": max(seams, key=lambda r: abs(r["difference_mm"]), default=None)}


def worst_items(report):
    """The report's worst line and seam: ``{"line": (label, error %) or None, "seam": (name,
    difference mm) or None, "within": bool or None}`` (within the method's bounds)."""
    d = _derive(_validated(report, "report"))
    line, seam = d["worst_line"], d["worst_seam"]
    return {"line": None if line is None else (line["label"], line["length_error_pct"]),
            "seam": None if seam is None else (seam["name"], seam["difference_mm"]),
            "within": d["within"]}


def _curve_labels(curves):
    """Curve label per row: its name, or ``"name (piece)"`` when the name is on several pieces."""
    counts = {}
    for c in curves:
        counts[c["name"]] = counts.get(c["name"], 0) + 1
    return [c["name"] if counts[c["name"]] == 1 else f"{c['name']} ({c['piece']})" for c in curves]


def _share(error_pct, bound):
    """How many times its bound an error is, so that an area and a line error compare."""
    return abs(error_pct) / bound if bound > 0 else math.inf


def verdict(report):
    """One line: within the method's Table 1/2 bounds or not, naming the worst item."""
    d = _derive(_validated(report, "report"))
    area, line = d["worst_area"], d["worst_line"]
    worst = (f"worst area {area['name']} {_signed(area['pattern_error_pct'])} %, worst line "
             + ("(no curves)" if line is None else f"{line['label']} {_signed(line['length_error_pct'])} %"))
    if d["area_bound"] is None:
        return f"No method bounds given for scheme {report['scheme']}: {worst}."
    bounds = f"scheme {report['scheme']} (area {d['area_bound']:.2f} %, line {d['line_bound']:.2f} %)"
    outside = [(_share(p["pattern_error_pct"], d["area_bound"]),
                f"area {p['name']} {_signed(p['pattern_error_pct'])} % > {d['area_bound']:.2f} %")
               for p in d["pieces"] if not p["within_area_bound"]]
    outside += [(_share(c["length_error_pct"], d["line_bound"]),
                 f"line {c['label']} {_signed(c['length_error_pct'])} % > {d['line_bound']:.2f} %")
                for c in d["curves"] if not c["within_line_bound"]]
    if not outside:
        return f"Within the method's Table 1/2 bounds for {bounds}: {worst}."
    count = f"{len(outside)} item{'s' if len(outside) > 1 else ''}"
    return f"Outside the method's Table 1/2 bounds for {bounds}: {count} outside, worst {max(outside)[1]}."


# --------------------------------------------------------------------------- formatting

def _signed(value, digits=2):
    """``+1.23`` / ``-1.23``; a value that rounds to zero prints ``0.00`` (no ``-0.00``)."""
    text = f"{value:+.{digits}f}"
    return text[1:] if float(text) == 0.0 else text


def _cell(text):
    return str(text).replace("|", "\\|")


def _table(header, rows, text_columns=1):
    """Markdown table; the first ``text_columns`` columns align left, the numbers right."""
    lines = ["| " + " | ".join(_cell(h) for h in header) + " |",
             "|" + "|".join(" --- " if i < text_columns else " ---: " for i in range(len(header))) + "|"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return lines


def _yes_no(flag):
    return "-" if flag is None else ("yes" if flag else "no")


def _area_row(label, row):
    return [label, f"{row['area_surface_mm2'] / 100:.3f}", f"{row['area_mesh_mm2'] / 100:.3f}",
            f"{row['area_pattern_mm2'] / 100:.3f}",
            f"{_signed(row['mesh_error_mm2'] / 100, 3)} ({_signed(row['mesh_error_pct'])})",
            f"{_signed(row['pattern_error_mm2'] / 100, 3)} ({_signed(row['pattern_error_pct'])})"]


def report_markdown(report):
    """The report as Markdown text (the body of :func:`write_report_md`)."""
    report = _validated(report, "report")
    d = _derive(report)
    bounds = ("none given" if d["area_bound"] is None else
              f"area {d['area_bound']:.2f} %, line {d['line_bound']:.2f} %")
    lines = [f"# Pattern report: scheme {report['scheme']}", "",
             f"Scan: `{report['scan']}`. Method's bounds for this scheme (Yang & Zhang, Tables 1 and 2): "
             f"{bounds}.", "", f"**Verdict.** {verdict(report)}", "",
             "## Table 1. Areas of the 3D surface, 3D mesh and 2D pattern", "",
             "Errors are against the 3D surface, cm² (%)."
             + ("" if d["area_bound"] is None
                else f" Within bound: |pattern error| to 0.01 % at most {d['area_bound']:.2f} %."),
             ""]
    header = ["Piece", "3D surface, cm²", "3D mesh, cm²", "2D pattern, cm²", "Mesh error, cm² (%)",
              "Pattern error, cm² (%)", "Within area bound"]
    rows = [_area_row(p["name"], p) + [_yes_no(p["within_area_bound"])] for p in d["pieces"]]
    rows.append(_area_row("**Total**", d["total"]) + [""])
    lines += _table(header, rows)
    lines += ["", "## Table 2. Lengths of the structure curves on the 3D surface and the 2D pattern", "",
              "Error = (2D - 3D) / 3D."
              + ("" if d["line_bound"] is None
                 else f" Within bound: |error| to 0.01 % at most {d['line_bound']:.2f} %."), ""]
    rows = [[c["name"], c["piece"], f"{c['length_3d_mm'] / 10:.2f}", f"{c['length_2d_mm'] / 10:.2f}",
             _signed(c["length_error_pct"]), _yes_no(c["within_line_bound"])] for c in d["curves"]]
    lines += (_table(["Curve", "Piece", "3D surface, cm", "2D pattern, cm", "Error, %", "Within line bound"], rows, 2)
              if rows else ["No curves."])
    lines += ["", "## Seams", "",
              f"Flat length of each side; a seam whose sides differ by more than {SEAM_EASE_LIMIT_MM:g} mm "
              "cannot be sewn flat without easing.", ""]
    rows = [[s["name"], s["a"], s["b"], f"{s['length_a_mm']:.2f}", f"{s['length_b_mm']:.2f}",
             _signed(s["difference_mm"]), "**needs easing**" if s["needs_easing"] else "ok"] for s in d["seams"]]
    lines += (_table(["Seam", "Side a", "Side b", "Length a, mm", "Length b, mm", "a - b, mm", "Sewn flat"], rows, 3)
              if rows else ["No seams."])
    lines += _fit_markdown(report)
    lines += ["", "## Strain of the flattening", "",
              "Edge strain (2D - 3D) / 3D of the mesh edges: length-weighted RMS, the strain 99 % of the edge length "
              "stays within, and the largest absolute value (one edge's: at a dart's point it grows as the mesh is "
              "refined). Kink: the most a line round the piece turns at one node past the body's own turn there "
              f"(flagged past {KINK_LIMIT_DEG:g} deg).", ""]
    rows = [[p["name"], str(p["triangles"]), f"{p['strain_rms_pct']:.2f}",
             f"{p['strain_p99_pct']:.2f}" if "strain_p99_pct" in p else "-", f"{p['strain_max_pct']:.2f}",
             f"{p['kink_deg']:.1f} ({p.get('kink_line', '')})" if "kink_deg" in p else "-",
             ("**check**" if p.get("kink_deg", 0.0) > KINK_LIMIT_DEG else "ok") if "kink_deg" in p else ""]
            for p in report["pieces"]]
    lines += _table(["Piece", "Triangles", "RMS strain, %", "P99 strain, %", "Max strain, %", "Kink, deg", ""], rows)
    return "\n".join(lines) + "\n"


def fit_flags(report):
    """The fit rows a pattern maker would look at again: (table, what, one-line reason)."""
    flags = []
    for row in report.get("levels", []):
        error = level_error_pct(row)
        if abs(error) > LEVEL_LIMIT_PCT:
            meant = " with its ease" if row.get("ease_target_mm") else ""
            flags.append(("levels", row["name"], f"pattern {_signed(error)} % against the body{meant}"))
    for row in report.get("junctions", []):
        if abs(row["angle_deg"] - 180.0) > JUNCTION_LIMIT_DEG:
            flags.append(("junctions", f"{row['at']} {'+'.join(row['pieces'])}",
                          f"{' + '.join(row['pieces'])} meet at {row['angle_deg']:.0f} deg"))
    for row in report.get("grain", []):
        if row.get("class") == "side" and row["angle_deg"] > SIDE_GRAIN_LIMIT_DEG:
            flags.append(("grain", f"{row['piece']} {row['seam']}", f"{row['angle_deg']:.1f} deg off the grain"))
    for row in report.get("darts", []):
        if not row.get("dropped") and row["opening_deg"] > DART_OPENING_LIMIT_DEG:
            flags.append(("darts", f"{row['piece']} {row['name']}",
                          f"opens {row['opening_deg']:.0f} deg, {row['intake_mm']:.0f} mm at its mouth: more than one "
                          "dart should take"))
    for row in report.get("pieces", []):
        if row.get("kink_deg", 0.0) > KINK_LIMIT_DEG:
            flags.append(("kinks", row["name"], f"{row.get('kink_line', 'a line')} turns {row['kink_deg']:.0f} deg "
                                                "past the body's own at one node"))
    return flags


def level_error_pct(row):
    """A level's pattern length against the half body's plus half the ease meant there, %."""
    target = row["length_3d_mm"] + 0.5 * row.get("ease_target_mm", 0.0)
    return 100.0 * (row["length_2d_mm"] - target) / target


def _fit_markdown(report):
    """The levels, junctions and grain tables (empty when the report has none of them)."""
    if not (report.get("levels") or report.get("junctions") or report.get("grain")):
        return []
    flagged = {(table, what) for table, what, _ in fit_flags(report)}
    lines = ["", "## Fit: body levels, seam junctions, grain", "",
             f"Flagged: a level whose pattern length is off the body's by more than {LEVEL_LIMIT_PCT:g} %, a "
             f"junction off 180 deg by more than {JUNCTION_LIMIT_DEG:g} deg, a side seam more than "
             f"{SIDE_GRAIN_LIMIT_DEG:g} deg off the grain. Levels are the half body's; ease is what the "
             "pattern adds to the whole girth, the error is against the body plus the ease meant.", ""]
    ease = report.get("ease") or {}
    if any(ease.values()):
        lines += ["Wearing ease (whole body, mm): " + ", ".join(f"{k.replace('_', ' ')} {v:g}" for k, v in ease.items())
                  + ".", ""]
    else:
        lines += ["No wearing ease: the pattern is the body's own surface.", ""]
    rows = []
    for row in report.get("levels", []):
        rows.append([row["name"], f"{row['z_mm']:.0f}", f"{row['length_3d_mm']:.1f}", f"{row['length_2d_mm']:.1f}",
                     _signed(row["ease_mm"], 1), f"{row.get('ease_target_mm', 0.0):.0f}", _signed(level_error_pct(row)),
                     "**check**" if ("levels", row["name"]) in flagged else "ok"])
    if rows:
        lines += _table(["Level", "z, mm", "Body, mm", "Pattern, mm", "Ease, mm", "Ease meant, mm", "Error, %", ""],
                        rows) + [""]
    rows = [[row["at"], " + ".join(row["pieces"]), f"{row['angle_deg']:.1f}",
             "**check**" if ("junctions", f"{row['at']} {'+'.join(row['pieces'])}") in flagged else "ok"]
            for row in report.get("junctions", [])]
    if rows:
        lines += _table(["Seam end", "Pieces", "Angle as sewn, deg", ""], rows, 2) + [""]
    # a dart left out has no intake, opening or legs: a dash, not a measured 0.0
    sizes = ("intake_mm", "opening_deg", "leg_a_mm", "leg_b_mm")
    rows = [[row["piece"], row["name"], row["apex"]]
            + (["-"] * len(sizes) if row.get("dropped") else [f"{row[k]:.1f}" for k in sizes])
            + ["" if row.get("dropped") else
               "**check**" if ("darts", f"{row['piece']} {row['name']}") in flagged else "ok", row.get("dropped", "")]
            for row in report.get("darts", [])]
    if rows:
        lines += ["Darts: the intake is what the flattening opened at the mouth; both legs are sewn together. A dart "
                  "left out says why (most often the body has no excess there). Flagged: a dart opening more than "
                  f"{DART_OPENING_LIMIT_DEG:g} deg, more intake than one dart should take.", ""]
        lines += _table(["Piece", "Dart", "Towards", "Intake, mm", "Opening, deg", "Leg a, mm", "Leg b, mm", "",
                         "Left out"], rows, 3) + [""]
    rows = [[row["piece"], row["at"], row["line"], _signed(row["turned_deg"], 1), _signed(row["length_change_mm"], 1)]
            for row in report.get("truing", [])]
    if rows:
        lines += ["Trued: at each seam end the free line (neck, armhole, waist) was turned about the corner "
                  "and blended back; seams keep their lengths. Angles above are after truing.", ""]
        lines += _table(["Piece", "At", "Line", "Turned, deg", "Length change, mm"], rows, 3) + [""]
    rows = [[row["piece"], row["seam"], row.get("class", ""), f"{row['angle_deg']:.1f}",
             "**check**" if ("grain", f"{row['piece']} {row['seam']}") in flagged else "ok", row.get("note", "")]
            for row in report.get("grain", [])]
    if rows:
        lines += ["Grain: how far each seam's chord turns from the piece's grain line; a seam an open dart's "
                  "mouth splits is checked on its longer part (the short part above a side bust dart turns "
                  "with the dart).", ""]
        lines += _table(["Piece", "Seam", "Class", "Off grain, deg", "", "Note"], rows, 3)
    return lines


def _column_labels(reports):
    schemes = [r["scheme"] for r in reports]
    return [r["scheme"] if schemes.count(r["scheme"]) == 1 else f"{r['scheme']} ({r['scan']})" for r in reports]


def _curve_cell(curve):
    """``"33.88 → 34.93 (+3.10 %)"``: 3-D -> 2-D length in cm (error); ``*`` when outside the bound."""
    if curve is None:
        return "-"
    text = (f"{curve['length_3d_mm'] / 10:.2f} → {curve['length_2d_mm'] / 10:.2f} "
            f"({_signed(curve['length_error_pct'])} %)")
    return text + ("" if curve["within_line_bound"] in (None, True) else " *")


def _seam_cell(seam):
    if seam is None:
        return "-"
    return (f"{_signed(seam['difference_mm'])} ({seam['name']})"
            + (" needs easing" if seam["needs_easing"] else ""))


def comparison_markdown(reports):
    """Schemes side by side as Markdown text (the body of :func:`write_comparison_md`)."""
    reports = [_validated(r, f"reports[{i}]") for i, r in enumerate(reports)]
    if not reports:
        raise MTMError("comparison", "no reports to compare")
    derived = [_derive(r) for r in reports]
    header = ["", *_column_labels(reports)]
    rows = [["Scan", *(f"`{r['scan']}`" for r in reports)],
            ["Pieces", *(str(len(r["pieces"])) for r in reports)],
            ["Triangles", *(str(sum(p["triangles"] for p in r["pieces"])) for r in reports)]]
    for label, key in (("3D surface, cm²", "area_surface_mm2"), ("3D mesh, cm²", "area_mesh_mm2"),
                       ("2D pattern, cm²", "area_pattern_mm2")):
        rows.append([label, *(f"{d['total'][key] / 100:.3f}" for d in derived)])
    for label, key in (("Mesh error, cm² (%)", "mesh"), ("Pattern error, cm² (%)", "pattern")):
        rows.append([label, *(f"{_signed(d['total'][key + '_error_mm2'] / 100, 3)} "
                              f"({_signed(d['total'][key + '_error_pct'])})" for d in derived)])
    rows.append(["Worst piece area error, %", *(f"{_signed(d['worst_area']['pattern_error_pct'])} "
                                                f"({d['worst_area']['name']})" for d in derived)])
    # One row per curve label, in order of first appearance across the schemes.
    cells = [{c["label"]: c for c in d["curves"]} for d in derived]
    labels = list(dict.fromkeys(label for by_label in cells for label in by_label))
    rows += [[f"{label}, cm", *(_curve_cell(by_label.get(label)) for by_label in cells)] for label in labels]
    rows.append(["Worst seam difference, mm", *(_seam_cell(d["worst_seam"]) for d in derived)])
    rows.append(["Method's bounds area / line, %",
                 *("-" if d["area_bound"] is None else f"{d['area_bound']:.2f} / {d['line_bound']:.2f}"
                   for d in derived)])
    rows.append(["Within the bounds", *(_yes_no(d["within"]) for d in derived)])
    lines = ["# Cutting schemes compared", "",
             "Areas are the totals over each scheme's pieces; errors are against the 3D surface. "
             "A curve cell is 3D → 2D length in cm (error %); `*` marks an error outside the scheme's "
             "line bound; `-`: the scheme has no such curve.", ""]
    lines += _table(header, rows)
    lines += ["", *(f"- {label}: {verdict(r)}" for label, r in zip(header[1:], reports))]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- files

def write_report_json(report, path):
    """Write the validated report as JSON (UTF-8, indented); numbers in mm, mm^2 and %."""
    report = _validated(report, "report")
    try:
        text = json.dumps(report, indent=1, ensure_ascii=False, allow_nan=False)
    except (TypeError, ValueError) as error:
        raise MTMError(path, f"cannot write the report as JSON: {error}") from None
    with atomic_write(path, "w", encoding="utf-8") as handle:
        handle.write(text + "\n")


def _csv_value(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    return value  # floats print as Python's shortest exact text (repr)


def report_csv_rows(report):
    """The CSV rows as dicts over :data:`CSV_COLUMNS`: pieces, curves and seams, then the
    fit (levels, junctions, grain) and the darts."""
    report = _validated(report, "report")
    d = _derive(report)
    base = {"scan": report["scan"], "scheme": report["scheme"]}
    rows = [{**row, **base, "table": table} for table in ("piece", "curve", "seam") for row in d[table + "s"]]
    flagged = {(table, what) for table, what, _ in fit_flags(report)}
    for row in report.get("levels", []):
        rows.append({**row, **base, "table": "level", "level_error_pct": level_error_pct(row),
                     "flagged": ("levels", row["name"]) in flagged})
    for row in report.get("junctions", []):
        pieces = list(row["pieces"]) + [""]
        rows.append({**base, "table": "junction", "name": row["at"], "a": pieces[0], "b": pieces[1],
                     "angle_deg": row["angle_deg"],
                     "flagged": ("junctions", f"{row['at']} {'+'.join(row['pieces'])}") in flagged})
    for row in report.get("grain", []):
        rows.append({**base, "table": "grain", "name": row["seam"], "piece": row["piece"],
                     "angle_deg": row["angle_deg"], "flagged": ("grain", f"{row['piece']} {row['seam']}") in flagged})
    for row in report.get("darts", []):
        rows.append({**row, **base, "table": "dart", "flagged": ("darts", f"{row['piece']} {row['name']}") in flagged})
    return [{key: _csv_value(row.get(key)) for key in CSV_COLUMNS} for row in rows]


def write_report_csv(report, path):
    """Write one CSV table: a ``table`` column (piece, curve, seam, level, junction, grain,
    dart) and every error computed."""
    rows = report_csv_rows(report)
    with atomic_write(path, "w", encoding="utf-8", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def write_report_md(report, path):
    """Write the Markdown report: Tables 1 and 2, seams, strain and the verdict."""
    text = report_markdown(report)
    with atomic_write(path, "w", encoding="utf-8") as handle:
        handle.write(text)


def write_comparison_md(reports, path):
    """Write the schemes side by side (columns) as Markdown, like the method's Table 2."""
    text = comparison_markdown(reports)
    with atomic_write(path, "w", encoding="utf-8") as handle:
        handle.write(text)


def _reject_constant(name):
    raise ValueError(f"{name} is not a number JSON allows")


def read_report_json(path):
    """Read and validate a report written by :func:`write_report_json`.

    Raises
    ------
    MTMError
        ``"<path>: <problem>"`` (one line) when the file cannot be read, is not JSON or is
        not a report of the right shape.
    """
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle, parse_constant=_reject_constant)
    except OSError as error:
        raise MTMError(path, f"cannot read: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise MTMError(path, f"not UTF-8 text: {error.reason} at byte {error.start}") from None
    except json.JSONDecodeError as error:
        raise MTMError(path, f"not JSON: {error.msg} at line {error.lineno} column {error.colno}") from None
    except ValueError as error:
        raise MTMError(path, f"not a report: {error}") from None
    return _validated(data, path)
