"""Body measurements in the files other pattern tools read.

* FreeSewing (https://freesewing.org): a JSON object whose ``measurements`` hold
  FreeSewing's names in mm (``shoulderSlope`` in degrees), what a design's
  ``new Design({measurements})`` takes;
* Seamly2D / Valentina individual measurements (``.vit``, format 0.3.3, unit mm) with
  Valentina's own names.

Each name maps to one of :data:`MTMWorkbench.core.tape.DEFINITIONS`; ``docs/measurements.md``
has both tables with the definitions.
"""

import json
from xml.sax.saxutils import escape

from MTMWorkbench.core.atomic import atomic_write

FORMATS = ("freesewing", "vit")

#: FreeSewing name -> tape measure.
FREESEWING = {
    "chest": "bust_girth",
    "highBust": "high_bust_girth",
    "highBustFront": "high_bust_front_arc",
    "bustFront": "bust_front_arc",
    "underbust": "underbust_girth",
    "bustSpan": "bust_span",
    "bustPointToUnderbust": "bust_point_to_underbust",
    "waist": "waist_girth",
    "waistBack": "waist_back_arc",
    "hips": "high_hip_girth",
    "seat": "hip_girth",
    "seatBack": "hip_back_arc",
    "neck": "neck_girth",
    "hpsToBust": "hps_to_bust",
    "hpsToWaistFront": "hps_to_waist_front",
    "hpsToWaistBack": "hps_to_waist_back",
    "shoulderToShoulder": "shoulder_to_shoulder",
    "shoulderSlope": "shoulder_slope_deg",
    "waistToArmpit": "waist_to_armpit",
    "waistToUnderbust": "waist_to_underbust",
    "waistToHips": "waist_to_high_hip",
    "waistToSeat": "waist_to_hip",
    "height": "stature",
}

#: Valentina / Seamly2D name -> tape measure.
VIT = {
    "height": "stature",
    "bust_circ": "bust_girth",
    "highbust_circ": "high_bust_girth",
    "lowbust_circ": "underbust_girth",
    "waist_circ": "waist_girth",
    "highhip_circ": "high_hip_girth",
    "hip_circ": "hip_girth",
    "neck_circ": "neck_girth",
    "bust_arc_f": "bust_front_arc",
    "highbust_arc_f": "high_bust_front_arc",
    "lowbust_arc_f": "underbust_front_arc",
    "waist_arc_f": "waist_front_arc",
    "waist_arc_b": "waist_back_arc",
    "hip_arc_b": "hip_back_arc",
    "bustpoint_to_bustpoint": "bust_span",
    "neck_side_to_bust_f": "hps_to_bust",
    "neck_side_to_waist_bustpoint_f": "hps_to_waist_front",
    "neck_side_to_waist_b": "hps_to_waist_back",
    "bustpoint_to_lowbust": "bust_point_to_underbust",
    "shoulder_length": "shoulder_length",
    "shoulder_slope_neck_side_angle": "shoulder_slope_deg",
    "armpit_to_waist_side": "waist_to_armpit",
    "waist_to_highhip_side": "waist_to_high_hip",
    "waist_to_hip_side": "waist_to_hip",
    "height_armpit": "armpit_height",
    "height_bustpoint": "bust_point_height",
    "height_waist_side": "waist_height",
    "height_highhip": "high_hip_height",
    "height_hip": "hip_height",
    "height_neck_side": "neck_side_height",
    "height_neck_front": "neck_front_height",
    "height_neck_back": "neck_back_height",
    "height_shoulder_tip": "shoulder_tip_height",
}


def freesewing_measurements(measures, source=""):
    """The FreeSewing JSON object of a body's tape measures (see :data:`FREESEWING`)."""
    return {
        "measurements": {name: measures[key] for name, key in FREESEWING.items()},
        "units": "metric (mm; shoulderSlope in degrees)",
        "source": str(source),
        "generator": "MTM Workbench",
    }


def vit_text(measures, source="", notes=()):
    """A Valentina / Seamly2D individual-measurements file (``.vit``), as text."""
    lines = "\n".join(f'        <m name="{name}" value="{measures[key]:.1f}"/>' for name, key in VIT.items())
    note = "; ".join([f"measured by MTM Workbench from {source}" if source else "measured by MTM Workbench",
                      *notes])
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<vit>
    <!--Measurements created with MTM Workbench.-->
    <version>0.3.3</version>
    <read-only>false</read-only>
    <notes>{escape(note)}</notes>
    <unit>mm</unit>
    <pm_system>998</pm_system>
    <personal>
        <family-name/>
        <given-name/>
        <birth-date>1800-01-01</birth-date>
        <gender>unknown</gender>
        <email/>
    </personal>
    <body-measurements>
{lines}
    </body-measurements>
</vit>
"""


def write_measurements(measures, path, format, source="", notes=()):
    """Write a body's tape measures as ``format`` (one of :data:`FORMATS`) to ``path``."""
    if format == "freesewing":
        text = json.dumps(freesewing_measurements(measures, source), indent=1) + "\n"
    elif format == "vit":
        text = vit_text(measures, source, notes)
    else:
        raise ValueError(f"unknown measurement format {format!r} (one of {', '.join(FORMATS)})")
    with atomic_write(path, encoding="utf-8") as handle:
        handle.write(text)
