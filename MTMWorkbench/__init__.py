"""MTM Workbench: made-to-measure garment prototype patterns from 3D body scans.

``MTMWorkbench.core`` is pure numpy/scipy (no FreeCAD); ``MTMWorkbench.cad`` is the
FreeCAD App layer; ``python3 -m MTMWorkbench`` is the command line over the same functions.
"""

__version__ = "0.1.0"
