"""A ``run``'s model.FCStd opened in the real FreeCAD GUI under Xvfb, and again once saved
from the GUI: finished to read, nothing added, not modified by opening."""

import re
import zipfile

import numpy as np
import pytest

from conftest import SAMPLE, freecad_available, run_cli
from gui_support import CAN_RUN_GUI, keep_screenshots, run_gui_macro

pytestmark = [
    pytest.mark.gui,
    pytest.mark.slow,
    pytest.mark.skipif(not (CAN_RUN_GUI and freecad_available()), reason="needs xvfb-run and freecad"),
]

#: Proxies of the workbench's objects; each must get its view provider when the GUI opens the model.
MTM_PROXIES = {"TorsoSections", "TorsoSurface", "Landmarks", "FeatureLine", "PatternPieces", "TorsoPiece",
               "PieceMesh", "FlatPiece", "StrainLegend"}
SHOWN = {"TorsoPiece", "FlatPiece", "StrainLegend"}
HIDDEN = {"TorsoSections", "TorsoSurface", "Landmarks", "FeatureLine", "PatternPieces", "PieceMesh"}


@pytest.fixture(scope="module")
def opened(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("model")
    run = run_cli("run", SAMPLE, "--scheme", "A", "--out", tmp / "out")
    assert run.returncode == 0, run.stderr
    model = tmp / "out" / "A" / "model.FCStd"
    shot = tmp / "model.png"
    state = run_gui_macro("gui_model_macro.py", tmp, timeout=300, model=model, saved=tmp / "saved.FCStd", shot=shot)
    with zipfile.ZipFile(model) as archive:
        saved_names = re.findall(r'<Object type="[^"]+" name="([^"]+)"', archive.read("Document.xml").decode())
    return state, saved_names, shot


def overlaps(a, b):
    return a[0] < b[3] and b[0] < a[3] and a[1] < b[4] and b[1] < a[4]


def coloured_pixels(png):
    import matplotlib.image

    image = matplotlib.image.imread(str(png))[:, :, :3]
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(np.sum((r > 0.6) & (g < 0.35) & (b < 0.35))), int(np.sum((b > 0.6) & (r < 0.35) & (g < 0.35)))


@pytest.mark.parametrize("which", ["run_model", "saved_model"])
def test_the_model_opens_finished_to_read(opened, which):
    state, saved_names, shot = opened
    model = state[which]
    objects = model["objects"]
    by_proxy = {}
    for obj in objects:
        by_proxy.setdefault(obj["proxy"], []).append(obj)

    # the pieces read as pieces
    assert sorted(o["label"] for o in by_proxy["FlatPiece"]) == ["back flat", "front flat"]

    # nothing added, nothing broken, and opening is no change
    assert [o["name"] for o in objects] == saved_names
    assert not model["modified"]
    assert not [o["label"] for o in objects if o["invalid"]]

    # every workbench object has its view provider and icon
    for obj in objects:
        if obj["proxy"] in MTM_PROXIES:
            assert obj["view_proxy"] in ("IconViewProvider", "FlatPieceViewProvider", "LabelledPointsViewProvider"), \
                obj["label"]
            assert obj["icon"].endswith(".svg"), obj["label"]

    # the results are shown, the earlier stages hidden
    for obj in objects:
        if obj["proxy"] in SHOWN or obj["type"] in ("Sketcher::SketchObject", "App::Annotation"):
            assert obj["visible"], obj["label"]
        if obj["proxy"] in HIDDEN or obj["type"] == "Points::Feature":
            assert not obj["visible"], obj["label"]

    # flat pieces and sketches beside the body, none on another, at the body's lowest level (a trimmed
    # B-spline face's box is good to a few mm)
    body = np.array([o["box"] for o in by_proxy["TorsoPiece"]])
    flats = [o["box"] for o in by_proxy["FlatPiece"]]
    sketches = [o["box"] for o in objects if o["type"] == "Sketcher::SketchObject"]
    assert len(flats) == len(sketches) == 2
    laid = flats + sketches + [by_proxy["StrainLegend"][0]["box"]]
    for i, a in enumerate(laid):
        assert a[0] > body[:, 3].max(), "beside the body"
        assert a[2] == pytest.approx(body[:, 2].min(), abs=5.0) and a[5] == pytest.approx(a[2], abs=1e-6)
        for b in laid[i + 1:]:
            assert not overlaps(a, b), (a, b)

    # strain colours on the Flat pieces and the scale, and on screen
    for obj in by_proxy["FlatPiece"] + by_proxy["StrainLegend"]:
        assert obj["coloring"] and obj["colors"] == obj["points"] > 0, obj["label"]
    picture = shot if which == "run_model" else shot.with_name(shot.name.replace(".png", "-saved.png"))
    red, blue = coloured_pixels(picture)
    assert red > 300 and blue > 100, (red, blue)
    keep_screenshots(picture)


def test_freecads_step_importer_shows_each_piece_by_name(opened, tmp_path):
    """FreeCAD's own STEP import (ImportGui, the File > Import path) of a run's pieces.step:
    one Part feature per piece, labelled with the piece's name and holding its area, inside
    an App::Part named after the scan and scheme (headless, Import.insert of such a file
    crashes FreeCAD 0.20, see the FreeCAD notes)."""
    import json

    _, _, shot = opened
    out = shot.parent / "out" / "A"
    report = json.loads((out / "report.json").read_text())
    state = run_gui_macro("gui_step_macro.py", tmp_path, timeout=200, step=out / "pieces.step")
    features = {label: area for kind, label, area in state["objects"] if kind == "Part::Feature"}
    assert set(features) == {p["name"] for p in report["pieces"]}
    for piece in report["pieces"]:
        assert features[piece["name"]] == pytest.approx(piece["area_body_mm2"], rel=1e-3), piece["name"]
    assert [label for kind, label, _ in state["objects"] if kind == "App::Part"] == [
        f"{SAMPLE.name.split('.')[0]} scheme A"]
