"""Import a body scan into a FreeCAD document: the function behind the GUI command."""

from MTMWorkbench.cad.scan_points import make_scan_points
from MTMWorkbench.cad.torso_sections import make_torso_sections
from MTMWorkbench.core.body import load_body
from MTMWorkbench.defaults import SECTION_SAMPLES, SECTION_SPACING_MM
from MTMWorkbench.errors import MTMError


def prepare_import(path, unit=None, up=None, front=None, spacing=SECTION_SPACING_MM, samples=SECTION_SAMPLES,
                   symmetrise=True, convex_hull=True, landmarks_file=None):
    """Everything of :func:`import_scan` that needs no document, pure (a worker thread may
    run it while the GUI stays live): the scan read and prepared, and the body's
    measurements and sections as its Torso sections object makes them.

    Returns
    -------
    dict
        ``body`` and ``answers`` (for :func:`~MTMWorkbench.cad.precomputed.keep`); pass it
        to :func:`import_scan` as ``prepared`` with the same options.
    """
    from MTMWorkbench.cad import precomputed
    from MTMWorkbench.cad.torso_sections import section_calls

    body = load_body(path, unit=unit, up=up, front=front, landmarks_file=landmarks_file)
    options = dict(spacing=float(spacing), samples=int(samples), symmetrise=bool(symmetrise),
                   convex_hull=bool(convex_hull), bottom=None, top=None)
    answers = [precomputed.job(f, *args, **kwargs)() for f, args, kwargs in section_calls(body, options)]
    return {"body": body, "answers": answers}


def import_scan(path, doc=None, unit=None, up=None, front=None, spacing=SECTION_SPACING_MM, samples=SECTION_SAMPLES,
                symmetrise=True, convex_hull=True, landmarks_file=None, prepared=None):
    """Read a scan, add its Scan points and a parametric Torso sections object to ``doc``.

    Everything that can fail on bad input (reading, cleaning, finding the torso) happens
    before the document is touched; if adding the objects fails anyway they are removed,
    so the document is left as it was.

    Parameters
    ----------
    path : str
        Scan file (VRML97, PLY, OBJ, STL, XYZ/ASC/TXT).
    doc : FreeCAD.Document, optional
        Target document; a new one if None.
    landmarks_file : str, optional
        Landmarks (mm, the scan's axes) whose CROTCH, SXP, SP and SNP give the body's
        levels by hand (kept with the Scan points); pass it to `add_torso_model` too.
    prepared : dict, optional
        What :func:`prepare_import` made of this file with these options (in a worker):
        the objects are then only stored here.

    Returns
    -------
    (scan_points_obj, torso_sections_obj)
    """
    import FreeCAD

    from MTMWorkbench.cad import precomputed

    if prepared is None:
        body = load_body(path, unit=unit, up=up, front=front, landmarks_file=landmarks_file)
    else:
        body = prepared["body"]
        precomputed.keep(prepared["answers"])
    if doc is None:
        doc = FreeCAD.newDocument("BodyScan")
    before = {o.Name for o in doc.Objects}
    try:
        points = make_scan_points(doc, body)
        points.Label = "Scan points"
        sections = make_torso_sections(doc, points, spacing=spacing, samples=samples,
                                       symmetrise=symmetrise, convex_hull=convex_hull)
        if "Invalid" in sections.State:
            raise MTMError(path, "the torso sections could not be computed")
    except BaseException:
        for obj in list(doc.Objects):
            if obj.Name not in before:
                doc.removeObject(obj.Name)
        raise
    return points, sections


def raise_broken(obj, where=None):
    """An MTMError with why ``obj``'s last recompute failed (FreeCAD keeps the message in
    its status string), named by ``where`` (a file the failure is about) or the object."""
    reason = obj.getStatusString() or "could not be computed"
    for prefix in (f"{obj.Label}: ", f"{obj.Name}: "):
        if reason.startswith(prefix):
            reason = reason[len(prefix):]
    raise MTMError(where or obj.Label, reason)


def add_torso_model(doc, sections_obj, landmarks_file=None, side="right", run_jobs=None):
    """Add Torso surface, Landmarks and Feature line objects built on a Torso sections object.

    ``landmarks_file`` (JSON, mm in the scan's axes) sets user landmarks. On failure the
    objects added so far are removed, leaving the document as it was. ``run_jobs`` (the
    GUI's worker, see :func:`MTMWorkbench.commands.background.run_jobs`): the landmarks
    are placed there while the window stays live, once the surface is made here.

    Returns
    -------
    (surface_obj, landmarks_obj, [feature_line_obj, ...])
    """
    from MTMWorkbench.cad.feature_line_objects import make_feature_lines
    from MTMWorkbench.cad.landmark_objects import make_landmarks
    from MTMWorkbench.cad.scan_points import body_of
    from MTMWorkbench.cad.torso_surface import make_torso_surface
    from MTMWorkbench.core.landmarks import LEVEL_ONLY, read_landmarks

    given = read_landmarks(landmarks_file, body_of(sections_obj.Scan).frame) if landmarks_file else {}
    given = {name: p for name, p in given.items() if name not in LEVEL_ONLY}  # levels: the Scan points
    before = {o.Name for o in doc.Objects}
    try:
        surface = make_torso_surface(doc, sections_obj, side=side)
        landmarks = make_landmarks(doc, surface, given=given)
        if run_jobs is not None:
            from MTMWorkbench.cad.landmark_objects import landmarks_ahead

            surface.recompute()  # OCC: here, on the GUI thread
            if "Invalid" not in surface.State:
                landmarks_ahead([landmarks], run_jobs)
        lines = make_feature_lines(doc, landmarks)
        doc.recompute()
        broken = [o for o in [surface, landmarks] + lines if "Invalid" in o.State]
        if broken:
            raise_broken(broken[0], landmarks_file if broken[0] is landmarks else None)
    except BaseException:
        for obj in list(doc.Objects):
            if obj.Name not in before:
                doc.removeObject(obj.Name)
        raise
    return surface, landmarks, lines
