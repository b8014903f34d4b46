"""Scheme reports on the method's own numbers (Yang & Zhang, Tables 1 and 2)."""

import csv
import json
import math
import os

import numpy as np
import pytest

from MTMWorkbench.errors import MTMError
from MTMWorkbench.pattern.report import (CSV_COLUMNS, comparison_markdown, fit_flags, make_report, read_report_json,
                                         report_markdown, verdict, write_comparison_md, write_report_csv,
                                         write_report_json, write_report_md)

# The bounds of MTMWorkbench/cad/flat_scheme.py METHOD_BOUNDS_PCT (cad imports FreeCAD, so not imported).
BOUNDS = {"A": {"area": 0.50, "line": 3.10}, "B": {"area": 0.27, "line": 1.51}, "C": {"area": 0.19, "line": 1.92}}

# Table 1, cm^2: front and back of the 3-D surface, the 3-D mesh and each scheme's 2-D pattern.
SURFACE = {"front": 668.119, "back": 600.084}
MESH = {"front": 667.227, "back": 599.974}
PATTERN = {"A": {"front": 664.937, "back": 599.475}, "B": {"front": 666.325, "back": 599.654},
           "C": {"front": 666.860, "back": 599.763}}

# Table 2: curve, piece, 3-D surface cm, 2-D pattern cm of A, B, C (None: not in the scheme),
# and the error % the paper prints for A, B, C.
TABLE_2 = [
    ("FNP-FWP", "front", 33.88, (34.93, 33.86, 33.64), (3.10, -0.06, -0.71)),
    ("BNP-BWP", "back", 37.17, (37.59, 37.27, 37.17), (1.13, 0.27, 0.00)),
    ("SXP-SWP", "front", 17.44, (17.35, 17.27, 17.38), (-0.52, -0.97, -0.34)),
    ("SNP-SP", "front", 8.94, (8.91, 8.92, 8.89), (-0.34, -0.22, -0.56)),
    ("SNP-FNP", "front", 11.95, (11.81, 11.77, 11.72), (-1.17, -1.51, -1.92)),
    ("SNP-BNP", "back", 8.60, (8.64, 8.6, 8.59), (0.47, 0.00, -0.12)),
    ("FWP-SWP", "front", 19.23, (18.98, 19.06, 19.15), (-1.30, -0.88, -0.42)),
    ("BWP-SWP", "back", 13.43, (13.34, 13.35, 13.41), (-0.67, -0.60, -0.15)),
    ("SP-SXP", "front", 20.63, (21.18, 20.62, 20.52), (2.67, -0.05, -0.53)),
    ("SP-SXP", "back", 22.96, (23.45, 23.03, 23.03), (2.13, 0.30, 0.30)),
    ("P1-P2", "front", 40.47, (None, 40.49, None), (None, 0.05, None)),
    ("P1-P3", "back", 39.40, (None, 39.51, None), (None, 0.28, None)),
    ("C1-C2", "front", 14.96, (None, None, 14.94), (None, None, -0.13)),
    ("C2-BP", "front", 12.08, (None, None, 12.17), (None, None, 0.75)),
    ("BP-D1", "front", 16.88, (None, None, 16.75), (None, None, -0.77)),
    ("C2-D2", "front", 24.05, (None, None, 23.93), (None, None, -0.50)),
    ("P1-P4", "back", 10.00, (None, None, 9.94), (None, None, -0.60)),
    ("B3-D3", "back", 23.28, (None, None, 23.31), (None, None, 0.13)),
    ("B2-D4", "back", 23.51, (None, None, 23.67), (None, None, 0.68)),
    ("B1-B2", "back", 14.74, (None, None, 14.75), (None, None, 0.07)),
    ("B3-B4", "back", 14.45, (None, None, 14.49), (None, None, 0.28)),
]
SCHEMES = "ABC"


def paper_pieces(scheme):
    return [{"name": name, "area_surface_mm2": 100 * SURFACE[name], "area_mesh_mm2": 100 * MESH[name],
             "area_pattern_mm2": 100 * PATTERN[scheme][name], "triangles": 1500 + 10 * i,
             "strain_rms_pct": 0.41 + i, "strain_max_pct": 2.37 + i} for i, name in enumerate(("front", "back"))]


def paper_curves(scheme):
    column = SCHEMES.index(scheme)
    return [{"name": name, "piece": piece, "length_3d_mm": 10 * length_3d, "length_2d_mm": 10 * lengths_2d[column]}
            for name, piece, length_3d, lengths_2d, _ in TABLE_2 if lengths_2d[column] is not None]


SEAMS = [{"name": "side", "a": "front", "b": "back", "length_a_mm": 174.0, "length_b_mm": 172.5},
         {"name": "shoulder", "a": "front", "b": "back", "length_a_mm": 89.4, "length_b_mm": 88.9}]


def paper_report(scheme, bounds="paper"):
    return make_report("f01_avg_young_female", scheme, paper_pieces(scheme), paper_curves(scheme), SEAMS,
                       bounds=BOUNDS[scheme] if bounds == "paper" else bounds)


def section(markdown, title):
    """The Markdown between the heading ``## <title>...`` and the next heading."""
    return markdown.split(f"\n## {title}", 1)[1].split("\n## ", 1)[0]


def table_row(markdown, *first_cells):
    """The cells of the one Markdown table row starting with ``first_cells``."""
    start = "| " + " | ".join(first_cells) + " |"
    rows = [line for line in markdown.splitlines() if line.startswith(start)]
    assert len(rows) == 1, (start, rows)
    return [cell.strip() for cell in rows[0].strip("|").split(" | ")]


def test_table_1_areas_and_errors_of_the_paper():
    markdown = section(report_markdown(paper_report("A")), "Table 1")
    # Table 1 prints the front of A as -3.182 (-0.50); its own areas give -3.182 cm^2 =
    # -0.476 % of 668.119 cm^2, so the % is -0.48 (the paper's -0.50 does not follow from it).
    assert table_row(markdown, "front") == ["front", "668.119", "667.227", "664.937", "-0.892 (-0.13)",
                                            "-3.182 (-0.48)", "yes"]
    # The paper prints "(0.10)" for the back of A: the sign is lost, -0.609 / 600.084 = -0.10 %.
    assert table_row(markdown, "back")[4:6] == ["-0.110 (-0.02)", "-0.609 (-0.10)"]
    total = table_row(markdown, "**Total**")
    assert total[1:6] == ["1268.203", "1267.201", "1264.412", "-1.002 (-0.08)", "-3.791 (-0.30)"]
    assert table_row(section(report_markdown(paper_report("B")), "Table 1"), "front")[5] == "-1.794 (-0.27)"
    # Table 1 prints -1.239 for the front of C, but 666.860 - 668.119 = -1.259 (-0.19 % either way).
    assert table_row(section(report_markdown(paper_report("C")), "Table 1"), "front")[5] == "-1.259 (-0.19)"


@pytest.mark.parametrize("scheme", SCHEMES)
def test_table_2_reproduces_every_error_the_paper_prints(scheme):
    markdown = report_markdown(paper_report(scheme))
    column = SCHEMES.index(scheme)
    checked = 0
    for name, piece, length_3d, lengths_2d, errors in TABLE_2:
        if lengths_2d[column] is None:
            assert f"| {name} | {piece} |" not in markdown
            continue
        cells = table_row(markdown, name, piece)
        expected_error = f"{errors[column]:+.2f}" if errors[column] else "0.00"
        assert cells[2:6] == [f"{length_3d:.2f}", f"{lengths_2d[column]:.2f}", expected_error, "yes"]
        checked += 1
    assert checked == {"A": 10, "B": 12, "C": 19}[scheme]


def test_fnp_fwp_of_scheme_a_is_stretched_by_3_10_percent():
    cells = table_row(report_markdown(paper_report("A")), "FNP-FWP", "front")
    assert cells == ["FNP-FWP", "front", "33.88", "34.93", "+3.10", "yes"]


def test_line_bound_flags_the_curves_beyond_it():
    # Scheme A's patterns judged against scheme B's bounds: the long uncut curves stretch too much.
    report = make_report("f01", "A", paper_pieces("A"), paper_curves("A"), SEAMS, bounds=BOUNDS["B"])
    markdown = report_markdown(report)
    outside = {(c["name"], c["piece"]) for c in report["curves"]
               if table_row(markdown, c["name"], c["piece"])[5] == "no"}
    assert outside == {("FNP-FWP", "front"), ("SP-SXP", "front"), ("SP-SXP", "back")}
    table_1 = section(markdown, "Table 1")
    assert table_row(table_1, "front")[6] == "no"  # -0.48 % > 0.27 %
    assert table_row(table_1, "back")[6] == "yes"  # -0.10 %


def test_seam_sides_more_than_1_mm_apart_need_easing():
    markdown = report_markdown(paper_report("B"))
    assert table_row(markdown, "side", "front", "back")[3:] == ["174.00", "172.50", "+1.50", "**needs easing**"]
    assert table_row(markdown, "shoulder", "front", "back")[3:] == ["89.40", "88.90", "+0.50", "ok"]
    exactly_1_mm = [dict(SEAMS[0], length_a_mm=173.5)]
    report = make_report("f01", "B", paper_pieces("B"), [], exactly_1_mm, bounds=BOUNDS["B"])
    assert table_row(report_markdown(report), "side", "front", "back")[5:] == ["+1.00", "ok"]


def test_strain_summary_per_piece():
    strain = section(report_markdown(paper_report("A")), "Strain")
    assert table_row(strain, "front") == ["front", "1500", "0.41", "-", "2.37", "-", ""]  # no p99, no kink: dashes
    assert table_row(strain, "back") == ["back", "1510", "1.41", "-", "3.37", "-", ""]


def test_a_kink_in_a_pieces_outline_is_flagged(tmp_path):
    pieces = paper_pieces("A")
    pieces[0].update(kink_deg=3.24, kink_line="FWP-SWP")
    pieces[1].update(kink_deg=14.6, kink_line="BAP-SXP")  # a tooth: flagged past 10 degrees
    report = make_report("f01", "A", pieces, paper_curves("A"), [], bounds=BOUNDS["A"])
    strain = section(report_markdown(report), "Strain")
    assert table_row(strain, "front")[5:] == ["3.2 (FWP-SWP)", "ok"]
    assert table_row(strain, "back")[5:] == ["14.6 (BAP-SXP)", "**check**"]
    assert fit_flags(report) == [("kinks", "back", "BAP-SXP turns 15 deg past the body's own at one node")]
    path = tmp_path / "report.csv"
    write_report_csv(report, str(path))
    with open(path, newline="") as handle:
        kinks = {row["name"]: row["kink_deg"] for row in csv.DictReader(handle) if row["table"] == "piece"}
    assert kinks == {"front": "3.24", "back": "14.6"}


@pytest.mark.parametrize("scheme, worst_area, worst_line", [
    ("A", "front -0.48 %", "FNP-FWP +3.10 %"),
    ("B", "front -0.27 %", "SNP-FNP -1.51 %"),
    # -1.9247 % rounds to the bound 1.92 %: the paper's own worst value meets its bound.
    ("C", "front -0.19 %", "SNP-FNP -1.92 %")])
def test_the_papers_own_patterns_are_within_the_papers_bounds(scheme, worst_area, worst_line):
    line = verdict(paper_report(scheme))
    assert line.startswith(f"Within the method's Table 1/2 bounds for scheme {scheme} ")
    assert line.endswith(f"worst area {worst_area}, worst line {worst_line}.")
    assert f"**Verdict.** {line}\n" in report_markdown(paper_report(scheme))


def test_verdict_outside_names_the_worst_item_against_its_bound():
    report = make_report("f01", "A", paper_pieces("A"), paper_curves("A"), SEAMS, bounds=BOUNDS["B"])
    # Front area -0.476 % is 1.76 x its bound 0.27 %; FNP-FWP +3.099 % is 2.05 x its bound 1.51 %.
    assert verdict(report) == ("Outside the method's Table 1/2 bounds for scheme A (area 0.27 %, line 1.51 %): "
                               "4 items outside, worst line FNP-FWP +3.10 % > 1.51 %.")
    same_name = make_report("f01", "A", paper_pieces("A"), [c for c in paper_curves("A") if c["name"] == "SP-SXP"],
                            SEAMS, bounds=BOUNDS["B"])
    assert verdict(same_name).endswith("worst line SP-SXP (front) +2.67 % > 1.51 %.")
    assert verdict(paper_report("A", bounds=None)) == ("No method bounds given for scheme A: worst area front "
                                                       "-0.48 %, worst line FNP-FWP +3.10 %.")


def test_json_round_trip(tmp_path):
    report = paper_report("B")
    path = tmp_path / "report_B.json"
    write_report_json(report, path)
    assert read_report_json(path) == report
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["pieces"][0]["area_pattern_mm2"] == 66632.5
    assert data["bounds"] == {"area": 0.27, "line": 1.51} and data["units"] == "mm"


def test_numpy_numbers_are_stored_as_plain_numbers(tmp_path):
    pieces = paper_pieces("A")
    pieces[0].update(triangles=np.int64(1500), area_pattern_mm2=np.float32(66493.7))
    report = make_report("f01", "A", pieces, paper_curves("A"), SEAMS)
    assert type(report["pieces"][0]["triangles"]) is int
    assert type(report["pieces"][0]["area_pattern_mm2"]) is float
    write_report_json(report, tmp_path / "r.json")
    assert read_report_json(tmp_path / "r.json") == report


def test_csv_one_table_with_errors(tmp_path):
    report = paper_report("C")
    path = tmp_path / "report_C.csv"
    write_report_csv(report, path)
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        rows = list(reader)
    assert tuple(reader.fieldnames) == CSV_COLUMNS
    assert [row["table"] for row in rows] == ["piece"] * 2 + ["curve"] * 19 + ["seam"] * 2
    front = rows[0]
    assert front["name"] == "front" and front["scheme"] == "C"
    assert float(front["pattern_error_mm2"]) == pytest.approx(66686.0 - 66811.9)
    assert float(front["pattern_error_pct"]) == pytest.approx(100 * (666.860 - 668.119) / 668.119)
    assert front["within_area_bound"] == "yes" and front["length_3d_mm"] == ""
    fnp_fwp = rows[2]
    assert fnp_fwp["name"] == "FNP-FWP" and fnp_fwp["piece"] == "front"
    assert float(fnp_fwp["length_error_pct"]) == pytest.approx(100 * (33.64 - 33.88) / 33.88)
    side = rows[-2]
    assert (side["name"], side["a"], side["b"], float(side["difference_mm"]), side["needs_easing"]) == \
        ("side", "front", "back", 1.5, "yes")
    assert rows[-1]["needs_easing"] == "no"


def test_csv_carries_the_fit_and_the_darts(tmp_path):
    report = fit_report()
    report = make_report("f01", "A", report["pieces"], report["curves"], [], bounds=BOUNDS["A"],
                         levels=report["levels"], junctions=report["junctions"], grain=report["grain"],
                         darts=[{"piece": "front", "name": "bust", "apex": "BP", "opening_deg": 30.0, "intake_mm": 80.0,
                                 "leg_a_mm": 120.0, "leg_b_mm": 120.1}])
    path = tmp_path / "report.csv"
    write_report_csv(report, path)
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    by_table = {}
    for row in rows:
        by_table.setdefault(row["table"], []).append(row)
    bust = by_table["level"][0]
    assert (bust["name"], bust["flagged"]) == ("bust", "yes")
    assert float(bust["level_error_pct"]) == pytest.approx(100 * (405.3 - 430.0) / 430.0)
    snp = by_table["junction"][0]
    got = (snp["name"], snp["a"], snp["b"], float(snp["angle_deg"]), snp["flagged"])
    assert got == ("SNP", "front", "back", 236.0, "yes")
    assert [(g["piece"], g["name"], g["flagged"]) for g in by_table["grain"]] == [
        ("front", "side", "yes"), ("back", "side", "no"), ("front", "shoulder", "no")]
    (dart,) = by_table["dart"]
    assert (dart["name"], float(dart["intake_mm"]), dart["dropped"]) == ("bust", 80.0, "")


def test_comparison_has_one_column_per_scheme(tmp_path):
    reports = [paper_report(s) for s in SCHEMES]
    path = tmp_path / "comparison.md"
    write_comparison_md(reports, path)
    markdown = path.read_text(encoding="utf-8")
    assert markdown == comparison_markdown(reports)
    header = next(line for line in markdown.splitlines() if line.startswith("| "))
    assert header == "|  | A | B | C |"
    assert table_row(markdown, "FNP-FWP, cm")[1:] == ["33.88 → 34.93 (+3.10 %)", "33.88 → 33.86 (-0.06 %)",
                                                      "33.88 → 33.64 (-0.71 %)"]
    # Only B has the princess lines, only C the Bunka lines.
    assert table_row(markdown, "P1-P2, cm")[1:] == ["-", "40.47 → 40.49 (+0.05 %)", "-"]
    assert table_row(markdown, "C1-C2, cm")[1:] == ["-", "-", "14.96 → 14.94 (-0.13 %)"]
    # SP-SXP is on two pieces: one row for each.
    assert table_row(markdown, "SP-SXP (back), cm")[1] == "22.96 → 23.45 (+2.13 %)"
    curve_rows = [line for line in markdown.splitlines() if line.split(" | ")[0].endswith(", cm")]
    assert len(curve_rows) == 21
    assert table_row(markdown, "Pattern error, cm² (%)")[1:] == ["-3.791 (-0.30)", "-2.224 (-0.18)",
                                                                 "-1.580 (-0.12)"]
    assert table_row(markdown, "Worst seam difference, mm")[1] == "+1.50 (side) needs easing"
    assert table_row(markdown, "Within the bounds")[1:] == ["yes", "yes", "yes"]


def test_comparison_marks_a_curve_outside_its_schemes_bound():
    strict = make_report("f01", "A", paper_pieces("A"), paper_curves("A"), SEAMS, bounds=BOUNDS["B"])
    markdown = comparison_markdown([strict, paper_report("B")])
    assert table_row(markdown, "FNP-FWP, cm")[1:] == ["33.88 → 34.93 (+3.10 %) *", "33.88 → 33.86 (-0.06 %)"]
    assert table_row(markdown, "Within the bounds")[1:] == ["no", "yes"]


def test_markdown_file_is_the_report_text(tmp_path):
    report = paper_report("A")
    write_report_md(report, tmp_path / "report.md")
    assert (tmp_path / "report.md").read_text(encoding="utf-8") == report_markdown(report)


def one_line_error(excinfo, where, *words):
    message = str(excinfo.value)
    assert "\n" not in message and message.startswith(f"{where}: ")
    for word in words:
        assert word in message, message


@pytest.mark.parametrize("table, index, key, value, words", [
    ("pieces", 0, "area_pattern_mm2", math.nan, ("pieces[0] 'front'.area_pattern_mm2", "finite")),
    ("pieces", 1, "area_mesh_mm2", -1.0, ("area_mesh_mm2", "non-negative")),
    ("pieces", 0, "area_surface_mm2", 0.0, ("area_surface_mm2", "positive")),
    ("pieces", 0, "triangles", 10.5, ("pieces[0] 'front'.triangles", "integer")),
    ("pieces", 0, "strain_max_pct", "2.3", ("strain_max_pct", "expected a number")),
    ("pieces", 0, "name", " ", ("pieces[0].name", "non-empty")),
    ("curves", 0, "length_2d_mm", math.inf, ("curves[0] 'FNP-FWP'.length_2d_mm", "finite")),
    ("curves", 0, "piece", "sleeve", ("curve 'FNP-FWP'.piece", "'sleeve'")),
    ("seams", 0, "b", "", ("seams[0].b", "non-empty")),
])
def test_invalid_numbers_and_names_raise_one_line(table, index, key, value, words):
    parts = {"pieces": paper_pieces("A"), "curves": paper_curves("A"), "seams": [dict(s) for s in SEAMS]}
    parts[table][index][key] = value
    with pytest.raises(MTMError) as excinfo:
        make_report("f01", "A", parts["pieces"], parts["curves"], parts["seams"], bounds=BOUNDS["A"])
    one_line_error(excinfo, "report", *words)


def test_missing_keys_duplicates_and_bad_bounds_raise():
    pieces = paper_pieces("A")
    del pieces[1]["triangles"], pieces[1]["strain_rms_pct"]
    with pytest.raises(MTMError) as excinfo:
        make_report("f01", "A", pieces, [], [])
    one_line_error(excinfo, "report", "pieces[1] lacks strain_rms_pct, triangles")
    with pytest.raises(MTMError) as excinfo:
        make_report("f01", "A", paper_pieces("A") * 2, [], [])
    one_line_error(excinfo, "report", "piece 'front' appears twice")
    with pytest.raises(MTMError) as excinfo:
        make_report("f01", "A", paper_pieces("A"), [], [], bounds={"area": 0.5})
    one_line_error(excinfo, "report", "bounds")
    with pytest.raises(MTMError) as excinfo:
        make_report("", "A", paper_pieces("A"), [], [])
    one_line_error(excinfo, "report", "scan")
    with pytest.raises(MTMError) as excinfo:
        make_report("f01", "A", [], [], [])
    one_line_error(excinfo, "report", "no pieces")


@pytest.mark.parametrize("text, words", [
    ('{"scan": "f01", "scheme": "A", "pieces": []', ("not JSON", "line 1")),
    ('[1, 2]', ("expected an object",)),
    ('{"scan": "f01", "scheme": "A", "pieces": [], "curves": []}', ("lacks seams",)),
    ('{"scan": "f01", "scheme": "A", "pieces": [{"name": "front", "area_surface_mm2": NaN}], '
     '"curves": [], "seams": []}', ("NaN",)),
    ('{"scan": "f01", "scheme": "A", "pieces": [], "curves": [], "seams": [], "units": "cm"}', ("units",)),
])
def test_read_rejects_a_bad_file_naming_it(tmp_path, text, words):
    path = tmp_path / "bad.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MTMError) as excinfo:
        read_report_json(path)
    one_line_error(excinfo, str(path), *words)


def test_read_rejects_a_file_that_is_not_there(tmp_path):
    with pytest.raises(MTMError) as excinfo:
        read_report_json(tmp_path / "none.json")
    one_line_error(excinfo, str(tmp_path / "none.json"), "cannot read")


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "report.json"
    write_report_json(paper_report("A"), path)
    before = path.read_text(encoding="utf-8")
    broken = paper_report("A")
    broken["pieces"][0]["extra"] = object()  # extra keys are kept, but this one is not JSON
    with pytest.raises(MTMError) as excinfo:
        write_report_json(broken, path)
    one_line_error(excinfo, str(path), "JSON")
    assert path.read_text(encoding="utf-8") == before
    assert os.listdir(tmp_path) == ["report.json"]


def fit_report():
    levels = [{"name": "bust", "z_mm": 1200.0, "length_3d_mm": 430.0, "length_2d_mm": 405.3, "ease_mm": -49.4},
              {"name": "waist", "z_mm": 1060.0, "length_3d_mm": 340.0, "length_2d_mm": 341.0, "ease_mm": 2.0}]
    junctions = [{"at": "SNP", "pieces": ["front", "back"], "angle_deg": 236.0},
                 {"at": "SWP", "pieces": ["front", "back"], "angle_deg": 181.2},
                 {"at": "FNP", "pieces": ["front"], "angle_deg": 178.0}]
    grain = [{"piece": "front", "seam": "side", "class": "side", "angle_deg": 29.7},
             {"piece": "back", "seam": "side", "class": "side", "angle_deg": 3.5},
             {"piece": "front", "seam": "shoulder", "class": "shoulder", "angle_deg": 70.0}]
    return make_report("f01", "A", paper_pieces("A"), paper_curves("A"), [], bounds=BOUNDS["A"],
                       levels=levels, junctions=junctions, grain=grain)


def test_levels_junctions_and_grain_flag_what_a_pattern_maker_would_check(tmp_path):
    report = fit_report()
    text = report_markdown(report)
    fit = section(text, "Fit: body levels, seam junctions, grain")
    assert "| bust | 1200 | 430.0 | 405.3 | -49.4 | 0 | -5.74 | **check** |" in fit  # past 1 %
    assert "| waist | 1060 | 340.0 | 341.0 | +2.0 | 0 | +0.29 | ok |" in fit
    assert "No wearing ease" in fit
    assert "| SNP | front + back | 236.0 | **check** |" in fit and "| SWP | front + back | 181.2 | ok |" in fit
    assert "| FNP | front | 178.0 | ok |" in fit
    assert "| front | side | side | 29.7 | **check** |" in fit  # a side seam 30 deg off the grain
    assert "| front | shoulder | shoulder | 70.0 | ok |" in fit  # only side seams are held to the grain
    path = tmp_path / "report.json"
    write_report_json(report, str(path))
    assert read_report_json(str(path))["junctions"] == report["junctions"]


def test_levels_are_held_to_the_body_plus_the_ease_meant_there():
    levels = [{"name": "bust", "z_mm": 1200.0, "length_3d_mm": 430.0, "length_2d_mm": 455.5, "ease_mm": 51.0,
               "ease_target_mm": 80.0},
              {"name": "waist", "z_mm": 1060.0, "length_3d_mm": 340.0, "length_2d_mm": 356.0, "ease_mm": 32.0,
               "ease_target_mm": 30.0}]
    report = make_report("f01", "A", paper_pieces("A"), paper_curves("A"), [], bounds=BOUNDS["A"], levels=levels,
                         ease={"bust": 80.0, "waist": 30.0})
    fit = section(report_markdown(report), "Fit: body levels, seam junctions, grain")
    assert "Wearing ease (whole body, mm): bust 80, waist 30." in fit
    assert "| bust | 1200 | 430.0 | 455.5 | +51.0 | 80 | -3.09 | **check** |" in fit  # 470 meant
    assert "| waist | 1060 | 340.0 | 356.0 | +32.0 | 30 | +0.28 | ok |" in fit  # 355 meant
    assert report["ease"] == {"bust": 80.0, "waist": 30.0}
    with pytest.raises(MTMError, match="ease_target_mm"):
        make_report("f01", "A", paper_pieces("A"), [], [], levels=[dict(levels[0], ease_target_mm=-1.0)])


def test_a_report_without_fit_tables_has_no_fit_section_and_bad_fit_rows_are_refused():
    plain = make_report("f01", "A", paper_pieces("A"), paper_curves("A"), [], bounds=BOUNDS["A"])
    assert plain["levels"] == [] and "## Fit" not in report_markdown(plain)
    stray = {"at": "SNP", "pieces": ["front", "yoke"], "angle_deg": 180.0}
    with pytest.raises(MTMError, match="junction at 'SNP' joins"):
        make_report("f01", "A", paper_pieces("A"), [], [], junctions=[stray])
    level = {"name": "bust", "z_mm": 1.0, "length_3d_mm": 1.0, "length_2d_mm": 1.0, "ease_mm": float("nan")}
    with pytest.raises(MTMError, match="ease_mm"):
        make_report("f01", "A", paper_pieces("A"), [], [], levels=[level])


def test_a_dart_left_out_reads_as_a_dash_not_a_measured_zero(tmp_path):
    report = fit_report()
    darts = [{"piece": "front", "name": "bust", "apex": "BP", "opening_deg": 30.0, "intake_mm": 80.0,
              "leg_a_mm": 120.0, "leg_b_mm": 120.1},
             {"piece": "back", "name": "back-shoulder", "apex": "SBP", "opening_deg": 0.0, "intake_mm": 0.0,
              "leg_a_mm": 0.0, "leg_b_mm": 0.0, "dropped": "it would not open: the surface has no excess there"}]
    report = make_report("f01", "A", report["pieces"], report["curves"], [], bounds=BOUNDS["A"],
                         levels=report["levels"], junctions=report["junctions"], grain=report["grain"], darts=darts)
    write_report_md(report, tmp_path / "report.md")
    text = (tmp_path / "report.md").read_text()
    assert "| front | bust | BP | 80.0 | 30.0 | 120.0 | 120.1 | ok |  |" in text
    left_out = "| back | back-shoulder | SBP | - | - | - | - |  | it would not open: the surface has no excess there |"
    assert left_out in text


def test_a_dart_too_wide_for_one_dart_is_flagged(tmp_path):
    report = fit_report()
    wide = {"piece": "front", "name": "bust", "apex": "BP", "opening_deg": 77.0, "intake_mm": 218.0,
            "leg_a_mm": 170.0, "leg_b_mm": 170.2}
    usual = {"piece": "front", "name": "front-waist", "apex": "BP", "opening_deg": 24.0, "intake_mm": 56.0,
             "leg_a_mm": 130.0, "leg_b_mm": 130.1}
    report = make_report("f02", "A", report["pieces"], report["curves"], [], bounds=BOUNDS["A"],
                         levels=report["levels"], junctions=report["junctions"], grain=report["grain"],
                         darts=[wide, usual])
    darts = [flag for flag in fit_flags(report) if flag[0] == "darts"]
    assert darts == [("darts", "front bust", "opens 77 deg, 218 mm at its mouth: more than one dart should take")]
    write_report_md(report, tmp_path / "report.md")
    text = (tmp_path / "report.md").read_text()
    assert "| front | bust | BP | 218.0 | 77.0 | 170.0 | 170.2 | **check** |  |" in text
    assert "| front | front-waist | BP | 56.0 | 24.0 | 130.0 | 130.1 | ok |  |" in text
    write_report_csv(report, tmp_path / "report.csv")
    rows = [r for r in csv.DictReader(open(tmp_path / "report.csv", encoding="utf-8")) if r["table"] == "dart"]
    assert [(r["name"], r["flagged"]) for r in rows] == [("bust", "yes"), ("front-waist", "no")]
