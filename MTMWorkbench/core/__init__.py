"""Pure numpy/scipy core of MTM Workbench. Never imports FreeCAD.

All lengths are millimetres. Arrays in, arrays out.
"""
