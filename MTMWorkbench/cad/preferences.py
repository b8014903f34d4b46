"""The GUI's user preferences (Edit > Preferences > MTM), kept in FreeCAD's parameters.

Each preference starts at its value in :mod:`MTMWorkbench.defaults` and is kept under
``User parameter:BaseApp/Preferences/Mod/MTM``. Only the GUI commands read them, as the
starting values of their dialogs and new objects: a script or the command line gives its
options as arguments, so the same call gives the same pattern on every machine.
"""

from dataclasses import dataclass
from typing import Tuple

from MTMWorkbench.defaults import DXF_VERSION, MESH_MAX_AREA_ERROR, MESH_SIZE_MM

GROUP = "User parameter:BaseApp/Preferences/Mod/MTM"
#: The seam allowance preference's value for "each seam by its class"
#: (:data:`MTMWorkbench.defaults.SEAM_ALLOWANCE_BY_CLASS_MM`).
BY_CLASS = -1.0


@dataclass(frozen=True)
class Preference:
    """One preference: its parameter name, kind ("float", "bool", "choice", "text"), default,
    the page's label and tooltip, and for a float its unit, range and decimals, for a
    choice its choices."""

    name: str
    kind: str
    default: object
    label: str
    tooltip: str
    unit: str = ""
    range: Tuple[float, float] = (0.0, 0.0)
    decimals: int = 1
    choices: Tuple[str, ...] = ()


PREFERENCES = (
    Preference("Scheme", "choice", "all", "Cutting schemes",
               "What Apply cutting scheme offers first and what Run the whole pipeline runs",
               choices=("A", "B", "C", "all")),
    Preference("MeshSize", "float", MESH_SIZE_MM, "Largest triangle edge",
               "Triangulate pieces: the longest edge of a triangle (curvature sizing makes them smaller "
               "where the body curves)", unit="mm", range=(1.0, 100.0), decimals=1),
    Preference("MeshAreaError", "float", MESH_MAX_AREA_ERROR, "Curvature sizing's area bound",
               "Triangulate pieces: the share of a piece's area its flat triangles may lose where the body "
               "curves (smaller: finer meshes, longer runs)", range=(1e-5, 1e-1), decimals=5),
    Preference("SeamAllowance", "float", BY_CLASS, "Seam allowance",
               "Run the whole pipeline: one allowance for every seam, or (the lowest value) each seam by its "
               "class: neck and armhole 6 mm, side 15, shoulder and panels 12, waist 20",
               unit="mm", range=(BY_CLASS, 100.0), decimals=1),
    Preference("Ease", "bool", True, "Wearing ease",
               "Run the whole pipeline: add the default wearing ease of a fitted bodice block (docs/ease.md); "
               "off: the net body"),
    Preference("DxfVersion", "choice", DXF_VERSION, "DXF version",
               "Run the whole pipeline: R12 (AC1009) as most cutting-room software reads it, or R2000",
               choices=("R12", "R2000")),
    Preference("OutputFolder", "text", "~/MTM", "Output folders in",
               "Run the whole pipeline: each body's files go to a folder of its own in here"),
)

_BY_NAME = {p.name: p for p in PREFERENCES}


def _parameters():
    import FreeCAD

    return FreeCAD.ParamGet(GROUP)


def preference(name):
    """The :class:`Preference` called ``name`` (KeyError for another name)."""
    return _BY_NAME[name]


def value(name):
    """The preference's value: the user's, else its default (a stored choice no longer
    offered also gives the default)."""
    p, params = _BY_NAME[name], _parameters()
    if p.kind == "float":
        stored = params.GetFloat(name, float(p.default))
        low, high = p.range
        return min(max(stored, low), high)
    if p.kind == "bool":
        return params.GetBool(name, bool(p.default))
    stored = params.GetString(name, str(p.default))
    if p.kind == "choice" and stored not in p.choices:
        return p.default
    return stored


def set_value(name, new):
    """Keep ``new`` as the user's value of preference ``name``."""
    p, params = _BY_NAME[name], _parameters()
    if p.kind == "float":
        low, high = p.range
        if not low <= float(new) <= high:
            raise ValueError(f"{p.label} must be between {low:g} and {high:g}, not {new!r}")
        params.SetFloat(name, float(new))
    elif p.kind == "bool":
        params.SetBool(name, bool(new))
    else:
        if p.kind == "choice" and new not in p.choices:
            raise ValueError(f"{p.label} must be one of {', '.join(p.choices)}, not {new!r}")
        params.SetString(name, str(new))


def reset():
    """Forget every user value: the defaults again."""
    params = _parameters()
    for p in PREFERENCES:
        {"float": params.RemFloat, "bool": params.RemBool}.get(p.kind, params.RemString)(p.name)


def seam_allowance():
    """The seam allowance for a run: mm, or None for each seam by its class."""
    mm = value("SeamAllowance")
    return None if mm <= BY_CLASS else mm


def ease():
    """The ease for a run: None (the default table) or {} (none)."""
    return None if value("Ease") else {}
