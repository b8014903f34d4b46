"""Macro run by tests/test_gui_model.py in the FreeCAD GUI under Xvfb.

Imports a run's pieces.step with FreeCAD's own STEP importer (ImportGui, as File > Import
does, compounds not merged) into a new document and records what it made: each object's
type and label. Settings: MTM_STEP, MTM_RESULT.
"""

import os
import sys

import FreeCAD

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # gui_support (see there)
from gui_support import finish, start, state  # noqa: E402


def run():
    import ImportGui

    document = FreeCAD.newDocument("StepImport")
    # merge=False: one object per STEP product, as with Preferences > Import-Export > STEP >
    # "Enable STEP compound merge" unchecked; merged, FreeCAD shows the file's name only
    ImportGui.insert(os.environ["MTM_STEP"], document.Name, merge=False, useLinkGroup=False)
    state["objects"] = [(o.TypeId, o.Label, float(o.Shape.Area) if hasattr(o, "Shape") else 0.0)
                        for o in document.Objects]
    finish(0)


start(run)
