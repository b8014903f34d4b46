"""An import prepared in a worker (the GUI's) makes the very document a plain import makes."""

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


def test_a_prepared_import_gives_the_plain_imports_sections_and_uses_what_was_prepared():
    import FreeCAD

    from MTMWorkbench.cad import precomputed, scan_points
    from MTMWorkbench.cad.import_scan import import_scan, prepare_import

    precomputed.discard()
    prepared = prepare_import(str(SAMPLE), spacing=20.0, samples=64)
    assert precomputed.pending() == 0  # nothing kept until the import stores it
    plain, ahead = FreeCAD.newDocument("Plain"), FreeCAD.newDocument("Ahead")
    try:
        _, sections = import_scan(str(SAMPLE), doc=plain, spacing=20.0, samples=64)
        points_ahead, sections_ahead = import_scan(str(SAMPLE), doc=ahead, spacing=20.0, samples=64,
                                                   prepared=prepared)
        assert precomputed.pending() == 0  # the measurements and the stack were both used
        assert sections_ahead.StackJson == sections.StackJson
        assert sections_ahead.BustGirth.Value == sections.BustGirth.Value
        assert sections_ahead.SectionCount == sections.SectionCount > 20  # 20 mm apart
        assert sections_ahead.Spacing.Value == 20.0 and sections_ahead.Samples == 64
        assert scan_points.body_of(points_ahead) is prepared["body"]
        assert np.array_equal(scan_points.body_of(points_ahead).points, prepared["body"].points)
    finally:
        FreeCAD.closeDocument(plain.Name)
        FreeCAD.closeDocument(ahead.Name)
