"""The product's defaults, in one place: every front end (CLI, ``run``, scripts, the GUI's
properties and, later, its preferences page) reads them from here.

Pure Python: no FreeCAD, no numpy. Lengths in mm.
"""

#: Distance between the torso's horizontal sections, mm. Every feature line moves < 1 %
#: between 10 and 8 mm (docs/landmarks.md).
SECTION_SPACING_MM = 10.0

#: Samples per section (even): the uniform-angle resampling of the method's step 3.
SECTION_SAMPLES = 128

#: Target edge length of the pieces' triangle meshes, mm.
MESH_SIZE_MM = 10.0

#: Bound on the interior chordal area deficit of the curvature size function (relative):
#: triangles shrink where the surface curves so flat triangles lose at most this of its
#: area. ``bench/mesh_size.py`` chose it: the coarsest bound whose meshes keep every error
#: within a fifth of the method's area and line bounds and of the 1 mm seam tolerance (mesh
#: area error 0.04 % against scheme C's 0.19 %, lines 0.013 %, seams 0.04 mm; 2e-3 reached
#: 0.06 %), 12-14 thousand triangles per half torso instead of 42-51 thousand at 2e-4, and
#: meshing and flattening two to three times faster.
MESH_MAX_AREA_ERROR = 1e-3

#: Seam allowance of a stretch that has no seam class, and of every stretch where one
#: allowance is asked for, mm (none along a fold).
SEAM_ALLOWANCE_MM = 10.0

#: Seam allowance by seam class (``core/schemes.SEAM_CLASSES``), mm: what pattern makers
#: add to a bodice block: narrow where the seam is curved and gets clipped or faced (neck,
#: armhole), wider on the straight seams that are let out in a fitting (side, shoulder,
#: panel), a hem's turn-up at the waist edge; the centre's is for a centre seam (a centre
#: on the fold has none). A scheme file's ``seam_allowance`` and ``run --seam-allowance
#: NAME=MM`` change it.
SEAM_ALLOWANCE_BY_CLASS_MM = {"neck": 6.0, "armhole": 6.0, "shoulder": 12.0, "side": 15.0, "panel": 12.0,
                              "hem": 20.0, "centre": 15.0}

#: Relative stiffness of the structure lines (the feature lines inside and along a piece)
#: against the mesh's other edges when flattening a scheme: they keep their 3D lengths.
STRUCTURE_STIFFNESS = 1e4

#: EA of the struts that hold each structure line's turn at every node (core/flattening/
#: bends.py), against the lines' own. Without them a held line buckles into teeth where the
#: piece has to give: turns past the body's own of 95 degrees on a heavy woman's dart leg,
#: 63 on f02's side seam, 30 on the sample's (a tooth's one node). At 0.01 the worst was 11
#: degrees on her, at 0.1 7 (f02's 12, the sample's 5), her front's largest edge strain
#: 37 -> 21 %; below the lines' own, so a line's turns can still change where the piece is
#: not developable, spread along it.
BEND_STIFFNESS = 0.1

#: Relative stiffness of the body levels held across a piece (the bust line, just below the
#: armpit, the waist; each line's whole length, see core/flattening/held_lines.py): they
#: keep their lengths to about 0.1 %.
HELD_LINE_STIFFNESS = 1e3

#: A scheme's on-grain stretches (a side seam, see core/schemes.Piece.on_grain) are turned
#: to within this of the grain on the pattern, degrees: a bodice block's side seam may lean
#: a little, and turning it the last degrees onto the grain costs shape (on the sample the
#: front's largest strain 24 -> 33 %, its bust dart shut), while the report flags 10.
ON_GRAIN_WITHIN_DEG = 8.0

#: The flattening's bound on the relative area error |A2d - A3d| / A3d.
AREA_TOLERANCE = 1e-4

#: Which cutting schemes ``run`` makes: a name (A, B, C), a scheme file or "all".
SCHEMES = "all"

#: The scheme ``pieces`` and the GUI start from.
SCHEME = "A"

#: Wearing ease of a close-fitting bodice block, added to the whole body's measure, mm
#: (MTMWorkbench/core/ease.py; ``--ease NAME=MM`` or ``--ease none``). The bust's 80 mm is
#: what Joseph-Armstrong's fitted bodice ends up with (about 8 cm; Aldrich's close-fitting
#: block gives 10 cm); waist, hip, across back, armhole depth and neck are the usual small
#: allowances of a block that is to be fitted, not worn loose (docs/ease.md).
EASE_MM = {"bust": 80.0, "waist": 30.0, "hip": 50.0, "across_back": 10.0, "armhole_depth": 20.0, "neck": 10.0}

#: DXF version of ``pattern.dxf``: R12 (AC1009), what ASTM D6673's readers, Seamly2D and most
#: cutting-room software read; ``--dxf-version R2000`` for FreeCAD 0.20's importer, which
#: reads no block geometry from an R12 file (docs/dxf.md).
DXF_VERSION = "R12"
