"""The accuracy report as a FreeCAD spreadsheet that recomputes its own errors.

Input is the report dict of :mod:`MTMWorkbench.pattern.report` (``scan``, ``scheme``,
``pieces``, ``curves``, ``seams``). The sheet holds three tables, one under the other with an
empty row between them, each a title row, a header row, one row per entry; numbers are
numbers (mm, mm^2, %), and every error is a formula of the cells beside it, so editing a
value in FreeCAD recomputes the error:

* pieces: ``name, area_surface_mm2, area_mesh_mm2, area_pattern_mm2, triangles,
  strain_rms_pct, strain_max_pct, mesh_error_pct, pattern_error_pct`` (errors against the
  surface, ``=(D5-B5)/B5*100``), then a ``total`` row with sums and the total errors;
* curves: ``name, piece, length_3d_mm, length_2d_mm, length_error_mm, length_error_pct``;
* seams: ``name, a, b, length_a_mm, length_b_mm, difference_mm`` (``a - b``).

The totals have aliases (:data:`TOTAL_ALIASES`): ``total_area_surface``,
``total_area_mesh``, ``total_area_pattern``, ``total_triangles``, ``total_mesh_error_pct``,
``total_pattern_error_pct``, ``max_strain_pct``; read them as ``sheet.total_area_pattern``
or use them in expressions (``Report.total_area_pattern``).
"""

import math
import numbers

from MTMWorkbench.errors import MTMError

#: Row of the scan / scheme line; the pieces table's title is two rows below it.
INFO_ROW = 1
PIECE_VALUES = ("area_surface_mm2", "area_mesh_mm2", "area_pattern_mm2", "triangles", "strain_rms_pct",
                "strain_max_pct")
CURVE_VALUES = ("length_3d_mm", "length_2d_mm")
SEAM_VALUES = ("length_a_mm", "length_b_mm")
PIECE_HEADER = ("name",) + PIECE_VALUES + ("mesh_error_pct", "pattern_error_pct")
CURVE_HEADER = ("name", "piece") + CURVE_VALUES + ("length_error_mm", "length_error_pct")
SEAM_HEADER = ("name", "a", "b") + SEAM_VALUES + ("difference_mm",)
#: Alias -> column of the pieces' total row.
TOTAL_ALIASES = {"total_area_surface": "B", "total_area_mesh": "C", "total_area_pattern": "D",
                 "total_triangles": "E", "max_strain_pct": "G", "total_mesh_error_pct": "H",
                 "total_pattern_error_pct": "I"}
COLUMNS = "ABCDEFGHIJ"


def _text(value):
    """Cell content that stays text (a leading ``'``), even if it looks like a number or formula."""
    return "'" + str(value)


def _number(where, label, value):
    """Cell content of a finite number, written exactly (``repr`` round-trips a float)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise MTMError(where, f"{label} is {value!r}, expected a finite number")
    return repr(int(value)) if isinstance(value, numbers.Integral) else repr(float(value))


def _rows(report, where, table, names, values):
    """The entries of ``table`` as lists of cell contents (names as text, values as numbers)."""
    entries = report.get(table, [])
    if not isinstance(entries, (list, tuple)):
        raise MTMError(where, f"{table} is {type(entries).__name__}, expected a list")
    rows = []
    for index, entry in enumerate(entries):
        label = f"{table}[{index}]"
        if not isinstance(entry, dict):
            raise MTMError(where, f"{label} is {type(entry).__name__}, expected an object")
        missing = [key for key in names + values if key not in entry]
        if missing:
            raise MTMError(where, f"{label} lacks {', '.join(missing)}")
        rows.append([_text(entry[key]) for key in names]
                    + [_number(where, f"{label}.{key}", entry[key]) for key in values])
    return rows


def _error_pct(value, reference):
    """Formula of ``100 (value - reference) / reference`` for two cells."""
    return f"=({value}-{reference})/{reference}*100"


class _Writer:
    """Writes tables row by row from the top of the sheet."""

    def __init__(self, sheet):
        self.sheet, self.row = sheet, INFO_ROW

    def line(self, contents, bold=False):
        for column, content in zip(COLUMNS, contents):
            if content is not None:
                self.sheet.set(f"{column}{self.row}", content)
        if bold:
            self.sheet.setStyle(f"A{self.row}:{COLUMNS[len(contents) - 1]}{self.row}", "bold")
        self.row += 1
        return self.row - 1

    def table(self, title, header, rows, formulas):
        """Title, header and rows; ``formulas(row)`` gives the derived cells of a row. First/last row."""
        self.row += 1  # an empty row above every table
        self.line([_text(title)], bold=True)
        self.line([_text(h) for h in header], bold=True)
        first = self.row
        for cells in rows:
            self.line(cells + formulas(self.row))
        return first, self.row - 1


def make_report_sheet(doc, report, name="Report"):
    """Add a ``Spreadsheet::Sheet`` with the report's tables (layout in the module docstring).

    Parameters
    ----------
    doc : FreeCAD document
    report : dict
        ``{"scan", "scheme", "pieces": [...], "curves": [...], "seams": [...]}`` as
        :func:`MTMWorkbench.pattern.report.make_report` builds it; extra keys are ignored.
    name : str
        Object name and Label.

    Returns
    -------
    Spreadsheet::Sheet
        Recomputed: formula cells hold their values.

    Raises
    ------
    MTMError
        An entry lacks a key or holds something that is not a finite number.
    """
    where = f"report sheet {name}"
    pieces = _rows(report, where, "pieces", ["name"], list(PIECE_VALUES))
    curves = _rows(report, where, "curves", ["name", "piece"], list(CURVE_VALUES))
    seams = _rows(report, where, "seams", ["name", "a", "b"], list(SEAM_VALUES))

    sheet = doc.addObject("Spreadsheet::Sheet", name)
    sheet.Label = name
    out = _Writer(sheet)
    out.line([_text("scan"), _text(report.get("scan", "")), _text("scheme"), _text(report.get("scheme", ""))])

    first, last = out.table("Pieces", PIECE_HEADER, pieces,
                            lambda r: [_error_pct(f"C{r}", f"B{r}"), _error_pct(f"D{r}", f"B{r}")])
    total = out.row
    if pieces:
        def sum_of(column):
            return f"=sum({column}{first}:{column}{last})"

        out.line([_text("total"), sum_of("B"), sum_of("C"), sum_of("D"), sum_of("E"), None,
                  f"=max(G{first}:G{last})", _error_pct(f"C{total}", f"B{total}"),
                  _error_pct(f"D{total}", f"B{total}")], bold=True)
        for alias, column in TOTAL_ALIASES.items():
            sheet.setAlias(f"{column}{total}", alias)

    out.table("Curves", CURVE_HEADER, curves, lambda r: [f"=D{r}-C{r}", _error_pct(f"D{r}", f"C{r}")])
    out.table("Seams", SEAM_HEADER, seams, lambda r: [f"=D{r}-E{r}"])
    sheet.setColumnWidth("A", 160)
    doc.recompute([sheet])
    return sheet
