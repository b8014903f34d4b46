"""The "Run the whole pipeline" command in the real FreeCAD GUI under Xvfb: scheme A of the sample."""

import json
import os

import pytest

from conftest import SAMPLE
from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro, white_pixels, window_shot

pytestmark = [
    pytest.mark.gui,
    pytest.mark.slow,
    pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad"),
]


def test_run_pipeline_command_writes_scheme_a_and_opens_its_model(tmp_path):
    from MTMWorkbench.cad.pipeline import FILES

    out, shot = tmp_path / "out", tmp_path / "run-model.png"
    state = run_gui_macro("gui_run_macro.py", tmp_path, timeout=900, scan=SAMPLE, out=out, shot=shot)
    assert state["workbench"] == "MTMWorkbenchGui"
    assert "Run the whole pipeline" in state["toolbar"]

    # A missing scan: one line naming it, no traceback, nothing written.
    error = state["missing_scan_error"]
    assert error.startswith("Run the whole pipeline: ") and "no-such-scan.wrl" in error
    assert "\n" not in error and "Traceback" not in error
    assert state["bad_out"] is None
    assert state["active_after_failure"] == ["ScanDoc", "ScanDoc"]

    # Cancelled while writing its files: the process (and its scheme processes) stopped, no folder left.
    cancelled = state["cancelled"]
    assert state["cancel_while_writing"] and state["partial_before_cancel"]  # it was half-way through writing
    assert cancelled["finished"] and not cancelled["process_running"] and cancelled["was_cancelled"], cancelled
    assert cancelled["error"] == "Run the whole pipeline: cancelled; nothing written"
    assert cancelled["left"] is None  # the output folder it made is gone again

    # The dialog: open, modal, and its scan is the active document's Scan points file.
    dialog = state["dialog"]
    assert dialog["visible"] and dialog["modal"] and not dialog["command_active"]
    assert dialog["values"]["scan"] == str(SAMPLE)
    assert dialog["values"]["out"] == str(tmp_path / "MTM" / "f01_avg_young_female_scan_points")  # HOME is tmp_path
    assert dialog["values"]["schemes"] == "all" and dialog["values"]["seam_allowance"] is None  # by class
    assert state["empty_scan"]["visible"] and "scan file" in state["empty_scan"]["problem"]

    # The run with the dialog's values, in a process of its own: the window stays live, one run at a time.
    assert state["command_error"] is None and state["dialog_gone"]
    assert state["while_running"] == {"command_active": False, "progress_visible": True, "progress_modal": False}
    assert state["progress_lines"] == len(state["stages"])  # a step of the bar per stage
    assert state["defaults"]["schemes"] == "A" and state["defaults"]["seam_allowance"] == 12.5
    folder = out / "run" / "A"
    assert state["folders"] == {"A": str(folder)}
    stages = state["stages"]
    assert stages[:3] == ["scan", "torso", "diagnosis"] and stages[-1] == "compare"
    assert len(stages) > 4 and all(s.startswith("A: ") for s in stages[3:-1])
    assert state["seam_allowances"] and set(state["seam_allowances"]) == {12.5}
    report = json.loads((folder / "report.json").read_text())
    assert report["scheme"] == "A" and len(report["pieces"]) == 2
    for name in FILES + tuple(f"strain-{p['name']}.png" for p in report["pieces"]):
        assert (folder / name).stat().st_size > 0, name
    assert (out / "run" / "report.md").stat().st_size > 0
    assert not [p for p in os.listdir(out / "run") if p.startswith(".")], "staging folders left behind"

    # The model is open; the run's own document is gone and the scan document is untouched.
    assert state["model_file"] == str(folder / "model.FCStd")
    assert not state["model_modified"]  # opening it is no change
    assert "MTMRun" not in state["documents"]
    assert len(state["open_copies"]) == 1 and state["kept_modified"]
    assert state["scan_doc_after"] == state["scan_doc_before"]
    sketches = state["sketches"]
    assert len(sketches) == len(report["pieces"])
    assert all(count > 10 for count in sketches.values()), sketches

    # The sketches' lines and labels are the only pure white on FreeCAD's gradient.
    assert white_pixels(shot) > 500
    keep_screenshots(shot, window_shot(shot))
