"""The workbench installed as FreeCAD's Addon Manager installs it: the repository's files in a
fresh user's Mod folder, nothing on the Python path. FreeCADCmd runs the whole chain from
there, and the GUI loads the workbench and imports a scan with it."""

import json
import os
import shutil
import subprocess

import pytest

from conftest import ROOT
from gui_support import CAN_RUN_GUI, run_gui_macro

pytestmark = [pytest.mark.freecad, pytest.mark.slow,
              pytest.mark.skipif(shutil.which("freecadcmd") is None, reason="needs freecadcmd")]

SAMPLE_NAME = "samples/f01_avg_young_female_scan_points.wrl.gz"


def repository_files():
    """The files a clone of the repository has (git's list where there is a .git)."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True)
    if listed.returncode == 0 and listed.stdout:
        return [name for name in listed.stdout.decode().split("\0") if name]
    return [str(p.relative_to(ROOT)) for p in ROOT.rglob("*")
            if p.is_file() and not {".git", "out", "__pycache__", ".pytest_cache"} & set(p.parts)]


@pytest.fixture(scope="module")
def user_home(tmp_path_factory):
    """A fresh HOME with the workbench in ~/.local/share/FreeCAD/Mod/MTMWorkbench."""
    home = tmp_path_factory.mktemp("home")
    mod = home / ".local" / "share" / "FreeCAD" / "Mod" / "MTMWorkbench"
    for name in repository_files():
        if (ROOT / name).is_file():
            (mod / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, mod / name)
    return home, mod


def test_freecadcmd_runs_the_whole_chain_from_the_installed_workbench(user_home, tmp_path):
    home, mod = user_home
    out, result = tmp_path / "out", tmp_path / "result.json"
    script = tmp_path / "chain.py"
    # freecadcmd imports the script as a module (and runs it again when it raises): every
    # outcome goes into the result file instead
    script.write_text(f"""
import json, os, traceback
state = {{}}
try:
    import MTMWorkbench
    from MTMWorkbench.cli import main
    state["package"] = os.path.dirname(os.path.abspath(MTMWorkbench.__file__))
    state["code"] = main(["run", {str(mod / SAMPLE_NAME)!r}, "--scheme", "A", "--out", {str(out)!r}])
except BaseException as exc:
    state["error"] = traceback.format_exc()
if not os.path.exists({str(result)!r}):
    with open({str(result)!r}, "w") as handle:
        json.dump(state, handle)
""")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    run = subprocess.run(["freecadcmd", str(script)], cwd=tmp_path, env=dict(env, HOME=str(home)),
                         capture_output=True, text=True, timeout=900)
    assert result.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    state = json.loads(result.read_text())
    assert "error" not in state, state["error"]
    assert state["package"] == str(mod / "MTMWorkbench")  # the installed copy, not the repository
    assert state["code"] == 0
    folder = out / "A"
    for name in ("pattern.dxf", "pattern.svg", "pattern-A4.pdf", "pieces.step", "report.json", "model.FCStd"):
        assert (folder / name).stat().st_size > 1000, name
    report = json.loads((folder / "report.json").read_text())
    assert {p["name"] for p in report["pieces"]} == {"front", "back"}


@pytest.mark.gui
@pytest.mark.skipif(not CAN_RUN_GUI, reason="needs xvfb-run and freecad")
def test_the_gui_loads_the_installed_workbench_and_imports_a_scan(user_home):
    home, mod = user_home
    state = run_gui_macro("gui_addon_macro.py", home, timeout=240, module_path=None, scan=mod / SAMPLE_NAME)
    assert state["package"] == str(mod / "MTMWorkbench")
    assert state["workbench"] == "MTMWorkbenchGui"
    assert {"MTM_ImportScan", "MTM_TorsoModel", "MTM_ApplyScheme", "MTM_TriangulatePieces", "MTM_FlattenPieces",
            "MTM_RunPipeline", "MTM_EditObject"} <= set(state["commands"])
    assert state["command_error"] is None and state["sections"] > 40
