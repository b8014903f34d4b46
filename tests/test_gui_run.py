"""The "Run the whole pipeline" command in the real FreeCAD GUI under Xvfb: scheme A of the sample."""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import ROOT, SAMPLE

pytestmark = [
    pytest.mark.gui,
    pytest.mark.slow,
    pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which("freecad") is None,
                       reason="needs xvfb-run and freecad"),
]


def run_gui_macro(macro, tmp_path, timeout=300, **settings):
    """Run ``tests/<macro>`` in FreeCAD under Xvfb; the state it wrote (MTM_RESULT), as a dict.

    ``settings`` become MTM_<NAME> environment variables; MTM_RESULT is set here.
    """
    result = tmp_path / "result.json"
    env = dict(os.environ, HOME=str(tmp_path), QTWEBENGINE_DISABLE_SANDBOX="1", MTM_RESULT=str(result),
               **{f"MTM_{name.upper()}": str(value) for name, value in settings.items()})
    env.pop("QT_QPA_PLATFORM", None)
    run = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", str(ROOT / "tests" / macro),
         "-M", str(ROOT), "-u", str(tmp_path / "user.cfg")],
        capture_output=True, text=True, timeout=timeout, env=env,
    )
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    return state


def white_pixels(png):
    """Pixels of a screenshot that are (nearly) pure white: FreeCAD's background gradient has none."""
    import matplotlib.image

    image = matplotlib.image.imread(str(png))[:, :, :3]
    return int(np.sum(np.all(image > 0.95, axis=-1)))


def keep_screenshots(*shots):
    keep = os.environ.get("MTM_KEEP_SCREENSHOTS")
    if keep:
        os.makedirs(keep, exist_ok=True)
        for shot in shots:
            shutil.copy(shot, keep)


def test_run_pipeline_command_writes_scheme_a_and_opens_its_model(tmp_path):
    from MTMWorkbench.cad.pipeline import FILES

    out, shot = tmp_path / "out", tmp_path / "run-model.png"
    state = run_gui_macro("gui_run_macro.py", tmp_path, scan=SAMPLE, out=out, shot=shot)
    assert state["workbench"] == "MTMWorkbenchGui"
    assert "Run the whole pipeline" in state["toolbar"]

    # A missing scan: one line naming it, no traceback, nothing written.
    error = state["missing_scan_error"]
    assert error.startswith("Run the whole pipeline: ") and "no-such-scan.wrl" in error
    assert "\n" not in error and "Traceback" not in error
    assert state["bad_out"] is None
    assert state["active_after_failure"] == ["ScanDoc", "ScanDoc"]

    # The dialog: open, modal, and its scan is the active document's Scan points file.
    dialog = state["dialog"]
    assert dialog["visible"] and dialog["modal"] and not dialog["command_active"]
    assert dialog["values"]["scan"] == str(SAMPLE)
    assert dialog["values"]["out"] == str(tmp_path / "MTM" / "f01_avg_young_female_scan_points")  # HOME is tmp_path
    assert dialog["values"]["schemes"] == "all" and dialog["values"]["seam_allowance"] == 10.0
    assert state["empty_scan"]["visible"] and "scan file" in state["empty_scan"]["problem"]

    # The run with the dialog's values.
    assert state["command_error"] is None and state["dialog_gone"]
    assert state["defaults"]["schemes"] == "A" and state["defaults"]["seam_allowance"] == 12.5
    folder = out / "run" / "A"
    assert state["folders"] == {"A": str(folder)}
    stages = state["stages"]
    assert stages[:2] == ["scan", "torso"] and stages[-1] == "compare"
    assert len(stages) > 3 and all(s.startswith("A: ") for s in stages[2:-1])
    assert state["seam_allowances"] and set(state["seam_allowances"]) == {12.5}
    report = json.loads((folder / "report.json").read_text())
    assert report["scheme"] == "A" and len(report["pieces"]) == 2
    for name in FILES + tuple(f"strain-{p['name']}.png" for p in report["pieces"]):
        assert (folder / name).stat().st_size > 0, name
    assert (out / "run" / "report.md").stat().st_size > 0
    assert not [p for p in os.listdir(out / "run") if p.startswith(".")], "staging folders left behind"

    # The model is open; the run's own document is gone and the scan document is untouched.
    assert state["model_file"] == str(folder / "model.FCStd")
    assert "MTMRun" not in state["documents"]
    assert len(state["open_copies"]) == 1 and state["kept_modified"]
    assert state["scan_doc_after"] == state["scan_doc_before"]
    sketches = state["sketches"]
    assert len(sketches) == len(report["pieces"])
    assert all(count > 10 for count in sketches.values()), sketches

    # The sketches' lines and labels are the only pure white on FreeCAD's gradient.
    assert white_pixels(shot) > 500
    keep_screenshots(shot, str(shot).replace(".png", "-window.png"))
