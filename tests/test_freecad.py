"""The FreeCAD App layer: import into a document, parametric recompute, save and reopen."""

import json
import os
import subprocess
import textwrap

import numpy as np
import pytest

from conftest import ROOT, SAMPLE, SAMPLE_META, freecad_available, prepared_body, reopen_in_freecadcmd

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


@pytest.fixture(scope="module")
def imported():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    from MTMWorkbench.cad.import_scan import import_scan

    doc = FreeCAD.newDocument("ImportTest")
    points, sections = import_scan(str(SAMPLE), doc=doc)
    yield doc, points, sections
    FreeCAD.closeDocument(doc.Name)


def test_import_adds_points_and_sections(imported):
    doc, points, sections = imported
    assert len(points.Points.Points) == len(prepared_body(SAMPLE).points)
    assert sections.SectionCount == len(sections.Shape.Wires) > 40
    assert all(w.isClosed() for w in sections.Shape.Wires)
    truth = json.loads(SAMPLE_META.read_text())["ground_truth"]["measurements"]
    assert abs(sections.BustGirth.Value - truth["bust"]["girth_mm"]) <= 9.0
    # The drawn wires interpolate the section samples.
    from MTMWorkbench.cad.torso_sections import stack_of

    stack = stack_of(sections)
    first = sections.Shape.Wires[0]
    distance = max(first.distToShape(__import__("Part").Vertex(*p))[0] for p in stack.points[0][::16])
    assert distance < 1e-6


def test_changing_a_property_recomputes(imported):
    doc, _, sections = imported
    before = sections.SectionCount
    sections.Spacing = 20.0
    doc.recompute()
    assert "Invalid" not in sections.State
    assert sections.SectionCount == pytest.approx(before / 2.0, abs=1.5)
    sections.Samples = 32
    sections.ConvexHull = False
    doc.recompute()
    from MTMWorkbench.cad.torso_sections import stack_of

    assert stack_of(sections).points.shape[1] == 32
    sections.Spacing = 10.0
    sections.Samples = 128
    sections.ConvexHull = True
    doc.recompute()
    assert sections.SectionCount == before


def test_failed_import_leaves_the_document_as_it_was(tmp_path):
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    from MTMWorkbench.cad.import_scan import import_scan
    from MTMWorkbench.errors import MTMError

    head = tmp_path / "head.xyz"
    pts = prepared_body(SAMPLE).points
    np.savetxt(head, pts[pts[:, 2] > 1450.0], fmt="%.2f")
    doc = FreeCAD.newDocument("FailTest")
    doc.addObject("Part::Box", "Box")
    with pytest.raises(MTMError, match="head.xyz"):
        import_scan(str(head), doc=doc)
    assert [o.Name for o in doc.Objects] == ["Box"]
    FreeCAD.closeDocument(doc.Name)


REOPEN_SCRIPT = textwrap.dedent(
    """
    import json, FreeCAD
    doc = FreeCAD.openDocument({path!r})
    sections = doc.getObject("TorsoSections")
    result = {{"proxy": sections.Proxy is not None, "count_saved": sections.SectionCount}}
    sections.Spacing = 15.0
    doc.recompute()
    result["state"] = list(sections.State)
    result["count_after"] = sections.SectionCount
    result["wires"] = len(sections.Shape.Wires)
    with open({out!r}, "w") as f:
        json.dump(result, f)
    """
)


def test_saved_document_reopens_and_recomputes_in_a_fresh_freecadcmd(imported, tmp_path):
    doc, _, sections = imported
    result = reopen_in_freecadcmd(doc, tmp_path, REOPEN_SCRIPT, "scan.FCStd")
    assert result["proxy"], result
    assert result["count_saved"] == sections.SectionCount
    assert "Invalid" not in result["state"] and "Touched" not in result["state"]
    assert result["wires"] == result["count_after"] != result["count_saved"]


SCRIPT_IMPORT = textwrap.dedent(
    """
    import json, FreeCAD
    from MTMWorkbench.cad.import_scan import import_scan
    doc = FreeCAD.newDocument("Scripted")
    points, sections = import_scan({scan!r}, doc=doc, spacing=12.0, samples=64)
    doc.saveAs({path!r})
    with open({out!r}, "w") as f:
        json.dump({{"sections": sections.SectionCount, "bust": sections.BustGirth.Value,
                   "state": list(sections.State)}}, f)
    """
)


def test_freecadcmd_script_imports_a_scan(tmp_path):
    script = tmp_path / "import.py"
    out = tmp_path / "import.json"
    path = tmp_path / "scripted.FCStd"
    script.write_text(SCRIPT_IMPORT.format(scan=str(SAMPLE), path=str(path), out=str(out)))
    env = dict(os.environ, HOME=str(tmp_path))
    run = subprocess.run(["freecadcmd", str(script), "-M", str(ROOT)], capture_output=True, text=True,
                         timeout=300, env=env)
    assert out.exists(), run.stdout + run.stderr
    result = json.loads(out.read_text())
    truth = json.loads(SAMPLE_META.read_text())["ground_truth"]["measurements"]
    assert result["sections"] > 30 and "Invalid" not in result["state"]
    assert abs(result["bust"] - truth["bust"]["girth_mm"]) <= 9.0
    assert path.stat().st_size > 100000
