"""Make Debian's FreeCAD 0.20 importable from plain /usr/bin/python3 (module mode)."""

import glob
import os
import sys

FREECAD_LIB_DIRS = ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib")
FREECAD_SHARE = "/usr/share/freecad"


def ensure_freecad():
    """Import and return the FreeCAD module, adding Debian's paths to sys.path if needed.

    In module mode FreeCAD's HomePath is wrong, so its pure-Python modules (BOPTools,
    Draft, importDXF, ...) are not found unless every ``Mod/*`` folder and ``Ext`` is on
    the path as well.
    """
    if "FreeCAD" in sys.modules:
        return sys.modules["FreeCAD"]
    for lib in FREECAD_LIB_DIRS:
        if os.path.isdir(lib) and lib not in sys.path:
            sys.path.append(lib)
    for folder in sorted(glob.glob(os.path.join(FREECAD_SHARE, "Mod", "*"))) + [os.path.join(FREECAD_SHARE, "Ext")]:
        if os.path.isdir(folder) and folder not in sys.path:
            sys.path.append(folder)
    import FreeCAD  # noqa: E402

    return FreeCAD
