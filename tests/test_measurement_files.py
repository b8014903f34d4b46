"""Measurement files for other pattern tools: FreeSewing JSON and Valentina/Seamly2D .vit.

On every shared body the tape measures are held to the meta's ground truth where it has
one, and to the invariants of a tape where it has none; Debian's Valentina reads the
.vit file and drafts a small block from it on its command line.
"""

import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import BODY_IDS, SAMPLE, body_meta, body_scan_path, freecad_available, run_cli
from population_support import LANDMARK_TOLERANCE_MM, TOLERANCE_MM

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]

#: The measurements FreeSewing's Bella bodice block needs (designs/bella/src/back.mjs, v4).
BELLA = ("highBust", "chest", "underbust", "waist", "waistBack", "bustSpan", "neck", "hpsToBust",
         "hpsToWaistFront", "hpsToWaistBack", "shoulderToShoulder", "shoulderSlope")


@pytest.fixture(scope="module", params=BODY_IDS)
def measured(request):
    from MTMWorkbench.cli.measure import measure_scan

    return request.param, measure_scan(body_scan_path(request.param))


def _truth(meta, name):
    return np.array(meta["landmarks"][name]["xyz"])


def test_girths_heights_and_landmark_distances_match_the_meta(measured):
    body_id, result = measured
    tape, truth = result["tape"], body_meta(body_id)["ground_truth"]
    girth_tol = TOLERANCE_MM["girth"][0]
    for ours, theirs in (("bust_girth", "bust"), ("waist_girth", "waist"), ("hip_girth", "hip")):
        assert tape[ours] == pytest.approx(truth["measurements"][theirs]["girth_mm"], abs=girth_tol), ours
    assert tape["stature"] == pytest.approx(truth["measurements"]["stature"]["value_mm"],
                                            abs=TOLERANCE_MM["stature"][0])
    # the shared bodies' files are in the truth frame (identity), so heights compare directly
    for ours, (name, landmark) in {"neck_side_height": ("side_neck_point_right", "SNP"),
                                   "neck_front_height": ("front_neck_point", "FNP"),
                                   "neck_back_height": ("back_neck_point", "BNP"),
                                   "shoulder_tip_height": ("shoulder_point_right", "SP"),
                                   "bust_point_height": ("bust_point_right", "BP")}.items():
        assert tape[ours] == pytest.approx(_truth(truth, name)[2], abs=LANDMARK_TOLERANCE_MM[landmark][1]), ours
    bp_r, bp_l = _truth(truth, "bust_point_right"), _truth(truth, "bust_point_left")
    assert tape["bust_span"] == pytest.approx(abs(bp_r[0] - bp_l[0]), abs=2 * LANDMARK_TOLERANCE_MM["BP"][1])
    sp_r, sp_l = _truth(truth, "shoulder_point_right"), _truth(truth, "shoulder_point_left")
    assert tape["shoulder_to_shoulder"] == pytest.approx(np.linalg.norm(sp_r - sp_l),
                                                         abs=2 * LANDMARK_TOLERANCE_MM["SP"][1])


def test_tapes_obey_what_a_tape_on_a_body_must(measured):
    _, result = measured
    t = result["tape"]
    # front and back arcs split one girth at the side seam
    assert t["waist_front_arc"] + t["waist_back_arc"] == pytest.approx(t["waist_girth"], abs=0.5)
    assert 0.35 * t["bust_girth"] < t["bust_front_arc"] < 0.7 * t["bust_girth"]
    # a tape down the body is at least the drop it covers, and not much more on a torso
    drop_bust = t["neck_side_height"] - t["bust_point_height"]
    assert drop_bust <= t["hps_to_bust"] <= 1.4 * drop_bust
    for tape, drop in (("hps_to_waist_front", t["neck_side_height"] - t["waist_height"]),
                       ("hps_to_waist_back", t["neck_side_height"] - t["waist_height"])):
        assert drop <= t[tape] <= 1.4 * drop, tape
    assert t["hps_to_waist_front"] > t["hps_to_bust"] + t["bust_point_to_underbust"]
    assert t["waist_height"] < t["underbust_height"] < t["bust_point_height"] + 1.0
    assert t["hip_height"] < t["high_hip_height"] < t["waist_height"]
    assert t["waist_girth"] < t["underbust_girth"] < t["bust_girth"] + 1.0
    assert 0.0 < t["shoulder_slope_deg"] < 45.0


def test_freesewing_file_has_every_bella_measurement(measured, tmp_path):
    from MTMWorkbench.core.measurement_files import FREESEWING, freesewing_measurements

    _, result = measured
    data = freesewing_measurements(result["tape"], "scan.wrl")
    assert set(BELLA) <= set(data["measurements"])
    assert all(np.isfinite(v) and v > 0 for v in data["measurements"].values())
    assert data["measurements"]["chest"] == result["tape"]["bust_girth"]
    assert set(FREESEWING.values()) <= set(result["tape"])


def test_vit_file_is_valentina_xml_with_its_names(measured):
    from MTMWorkbench.core.measurement_files import VIT, vit_text

    _, result = measured
    root = ET.fromstring(vit_text(result["tape"], "a & b.wrl", result["tape_notes"]))
    assert root.tag == "vit" and root.findtext("unit") == "mm" and "a & b.wrl" in root.findtext("notes")
    values = {m.get("name"): float(m.get("value")) for m in root.iter("m")}
    assert set(values) == set(VIT)
    assert values["bust_circ"] == pytest.approx(result["tape"]["bust_girth"], abs=0.05)


BLOCK = """<?xml version='1.0' encoding='UTF-8'?>
<pattern>
    <version>0.2.4</version>
    <unit>mm</unit>
    <author/>
    <description/>
    <notes/>
    <measurements>{vit}</measurements>
    <increments/>
    <draw name="Block">
        <calculation>
            <point type="single" x="0" y="0" name="A" id="1" mx="1" my="2"/>
            <point type="endLine" typeLine="hair" name="B" id="2" basePoint="1" lineColor="black" mx="1" my="2"
                   angle="0" length="bust_circ/4"/>
            <point type="endLine" typeLine="hair" name="C" id="3" basePoint="2" lineColor="black" mx="1" my="2"
                   angle="270" length="neck_side_to_waist_b"/>
            <point type="endLine" typeLine="hair" name="D" id="4" basePoint="1" lineColor="black" mx="1" my="2"
                   angle="270" length="neck_side_to_waist_b"/>
        </calculation>
        <modeling>
            <point type="modeling" inUse="true" id="5" idObject="1" mx="1" my="2"/>
            <point type="modeling" inUse="true" id="6" idObject="2" mx="1" my="2"/>
            <point type="modeling" inUse="true" id="7" idObject="3" mx="1" my="2"/>
            <point type="modeling" inUse="true" id="8" idObject="4" mx="1" my="2"/>
        </modeling>
        <details>
            <detail closed="1" name="Block" id="9" supplement="0" mx="0" width="10" my="0">
                <node type="NodePoint" nodeType="Contour" idObject="5" mx="0" my="0"/>
                <node type="NodePoint" nodeType="Contour" idObject="6" mx="0" my="0"/>
                <node type="NodePoint" nodeType="Contour" idObject="7" mx="0" my="0"/>
                <node type="NodePoint" nodeType="Contour" idObject="8" mx="0" my="0"/>
            </detail>
        </details>
    </draw>
</pattern>
"""


def _valentina_block(vit, folder):
    """Draft a bust/4 x HPS-to-waist-back block from ``vit`` in Valentina's console mode;
    returns (exit code, the exported piece's outline or None, log)."""
    import ezdxf

    pattern = folder / "block.val"
    pattern.write_text(BLOCK.format(vit=vit))
    out = folder / "out"
    out.mkdir()
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR=str(folder))
    # --exportOnlyDetails: the piece as drafted; the layout's nesting may turn it a quarter
    # turn, and did on one machine and not on another.
    done = subprocess.run(["valentina", "-b", "block", "-d", str(out), "-f", "7", "--exportOnlyDetails", "-m", str(vit),
                           str(pattern)],
                          capture_output=True, text=True, env=env, timeout=180)
    files = list(out.glob("block*.dxf"))
    if not files:
        return done.returncode, None, done.stdout + done.stderr
    polylines = ezdxf.readfile(files[0]).modelspace().query("POLYLINE")
    outline = np.array([(v.dxf.location.x, v.dxf.location.y) for p in polylines for v in p.vertices])
    return done.returncode, outline, ""


@pytest.mark.skipif(shutil.which("valentina") is None, reason="valentina not installed (make deps installs it)")
def test_valentina_drafts_a_block_from_the_vit_file_on_its_command_line(tmp_path):
    vit = tmp_path / "body.vit"
    done = run_cli("measure", SAMPLE, "--format", "vit", "--out", vit)
    assert done.returncode == 0, done.stderr
    values = {m.get("name"): float(m.get("value")) for m in ET.parse(vit).getroot().iter("m")}
    code, outline, log = _valentina_block(vit, tmp_path)
    assert code == 0 and outline is not None, log[-2000:]
    size = outline.max(axis=0) - outline.min(axis=0)
    assert size == pytest.approx([values["bust_circ"] / 4, values["neck_side_to_waist_b"]], abs=0.05)
    # Valentina refuses a name it does not know: the test can tell a wrong name
    bad = tmp_path / "bad" / "body.vit"
    bad.parent.mkdir()
    bad.write_text(vit.read_text().replace('name="hip_circ"', 'name="hip_circumference"'))
    code, outline, _ = _valentina_block(bad, bad.parent)
    assert code != 0 and outline is None


def test_measure_writes_the_freesewing_file_and_prints_it(tmp_path):
    out = tmp_path / "fs.json"
    done = run_cli("measure", SAMPLE, "--format", "freesewing", "--out", out)
    assert done.returncode == 0, done.stderr
    written = json.loads(out.read_text())
    assert set(BELLA) <= set(written["measurements"])
    printed = run_cli("measure", SAMPLE, "--format", "freesewing")
    assert json.loads(printed.stdout)["measurements"] == written["measurements"]


def test_measure_format_errors_are_one_line(tmp_path):
    done = run_cli("measure", SAMPLE, "--format", "vit", "--no-landmarks")
    assert done.returncode != 0 and "Traceback" not in done.stderr and "--no-landmarks" in done.stderr
    done = run_cli("measure", SAMPLE, "--out", tmp_path / "x.json")
    assert done.returncode != 0 and "--format" in done.stderr and not (tmp_path / "x.json").exists()
    done = run_cli("measure", SAMPLE, "--format", "vit", "--out", tmp_path / "no" / "such" / "dir" / "x.vit")
    assert done.returncode != 0 and "Traceback" not in done.stderr
