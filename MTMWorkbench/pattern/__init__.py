"""Flat pieces -> pattern pieces -> files a pattern maker or a cutting room reads.

Pure Python over numpy, shapely (offsets), ezdxf (DXF), xml.etree (SVG) and matplotlib
(PDF, PNG); never imports FreeCAD. The types are in :mod:`MTMWorkbench.pattern.types`.
"""
