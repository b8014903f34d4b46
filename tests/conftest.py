"""Shared test set-up: FreeCAD on sys.path, the bundled sample and the shared bodies."""

import contextlib
import json
import os
import pathlib
import subprocess
import sys

import pytest
from hypothesis import settings

# Property tests draw the same examples on every machine and every run (seeded by each
# test), with no example database carried over from earlier runs: an outcome must not
# hinge on which random examples one machine happened to draw (a health check once failed
# on CI's kind of machine and passed on the next run).
settings.register_profile("deterministic", derandomize=True, database=None)
settings.load_profile("deterministic")

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = pathlib.Path(os.environ.get("MTM_SHARED", ROOT.parent / "shared"))
BODIES_DIR = SHARED / "bodies"
SAMPLE = ROOT / "samples" / "f01_avg_young_female_scan_points.wrl.gz"
SAMPLE_META = ROOT / "samples" / "f01_avg_young_female_meta.json"
PYTHON = "/usr/bin/python3"

BODY_IDS = sorted(p.name for p in BODIES_DIR.iterdir() if p.is_dir()) if BODIES_DIR.is_dir() else []

_BODY_CACHE = {}


def body_scan_path(body_id):
    return BODIES_DIR / body_id / f"{body_id}_scan_points.wrl"


def body_meta(body_id):
    return json.loads((BODIES_DIR / body_id / f"{body_id}_meta.json").read_text())


def prepared_body(path):
    """Read and prepare a scan once per test session (it is the slow part of most tests)."""
    from MTMWorkbench.core.body import load_body

    key = str(path)
    if key not in _BODY_CACHE:
        _BODY_CACHE[key] = load_body(path)
    return _BODY_CACHE[key]


def run_cli(*args, cwd=None):
    """Run ``python3 -m MTMWorkbench ARGS`` as a user would; returns CompletedProcess."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([PYTHON, "-m", "MTMWorkbench", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd or ROOT, env=env, timeout=300)


@pytest.fixture(scope="session")
def sample_body():
    return prepared_body(SAMPLE)


#: The population run (tests/test_population.py: 36 scans through the whole run, about 25
#: minutes) is part of the suite; ``MTM_POPULATION=0`` leaves it out of a quick local run.
RUN_POPULATION = os.environ.get("MTM_POPULATION") != "0"


def pytest_collection_modifyitems(config, items):
    if not RUN_POPULATION:
        skip_population = pytest.mark.skip(reason="population run left out (MTM_POPULATION=0)")
        for item in items:
            if item.fspath.basename == "test_population.py" and "made_up" not in item.name:
                item.add_marker(skip_population)
    if not BODY_IDS:
        skip = pytest.mark.skip(reason=f"shared bodies not found in {BODIES_DIR}")
        for item in items:
            if "shared_body" in item.fixturenames or "body_id" in item.fixturenames:
                item.add_marker(skip)


def freecad_available():
    try:
        from MTMWorkbench.cad.freecad_env import ensure_freecad

        ensure_freecad()
        return True
    except ImportError:
        return False


sys.path.insert(0, str(ROOT))


@contextlib.contextmanager
def torso_document(name, scan=SAMPLE):
    """A FreeCAD document with a scan imported and its torso model: (doc, landmarks_obj);
    closed afterwards."""
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    from MTMWorkbench.cad.import_scan import add_torso_model, import_scan

    doc = FreeCAD.newDocument(name)
    try:
        _, sections = import_scan(str(scan), doc=doc)
        _, landmarks, _ = add_torso_model(doc, sections)
        yield doc, landmarks
    finally:
        FreeCAD.closeDocument(doc.Name)


def reopen_in_freecadcmd(doc, tmp_path, script, name="model.FCStd"):
    """Save ``doc`` and run ``script`` on it in a fresh FreeCADCmd; the JSON it wrote.

    ``script`` is a Python template with ``{path}`` (the saved document) and ``{out}`` (the
    JSON file the script writes). The process gets its own HOME, so no user Mod folder is
    read: the workbench comes from ``-M`` (this repository).
    """
    import json
    import subprocess

    path = str(tmp_path / name)
    doc.saveAs(path)
    source = tmp_path / "reopen.py"
    out = tmp_path / "reopen.json"
    source.write_text(script.format(path=path, out=str(out)))
    run = subprocess.run(["freecadcmd", str(source), "-M", str(ROOT)], capture_output=True, text=True,
                         timeout=300, env=dict(os.environ, HOME=str(tmp_path)))
    assert out.exists(), run.stdout[-3000:] + run.stderr[-3000:]
    return json.loads(out.read_text())
