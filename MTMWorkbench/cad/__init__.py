"""FreeCAD App layer of MTM Workbench: document objects, Part geometry, exporters.

Never imports FreeCADGui at module level, so everything here runs under FreeCADCmd and in
plain Python once :func:`MTMWorkbench.cad.freecad_env.ensure_freecad` has found FreeCAD.
"""
