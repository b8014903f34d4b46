"""Errors a user sees: one line naming the file (or stage) and the problem."""


class MTMError(Exception):
    """Base class of every error the product reports to a user.

    ``str(error)`` is a single line, ``"<where>: <problem>"``, fit for a terminal or
    FreeCAD's report view. The CLI prints it and exits with code 2, no traceback.
    """

    def __init__(self, where, problem):
        self.where = str(where)
        self.problem = " ".join(str(problem).split())  # keep it on one line
        super().__init__(f"{self.where}: {self.problem}")


class ScanError(MTMError):
    """A scan file cannot be read or holds no usable body."""


class GeometryError(MTMError):
    """A stage met geometry it cannot handle (no torso, degenerate sections, ...)."""


class SchemeError(MTMError):
    """A cutting scheme (a scheme file or its data) is not one: see
    :func:`MTMWorkbench.core.schemes.load_scheme`."""


class Cancelled(MTMError):
    """The user cancelled a long step; what it had done is undone."""


#: How a user gives a landmark or a level by hand: the ``landmarks`` command writes what it
#: found and lists what it could not; the edited file goes back with ``--landmarks``.
LANDMARK_FILE_HOW = "landmarks SCAN --out L.json, edit, --landmarks L.json"


def give_hint(*names, verb="give"):
    """``(give SXP in a landmark file: landmarks SCAN --out L.json, edit, --landmarks L.json)``."""
    listed = ", ".join(names[:-1]) + f" and {names[-1]}" if len(names) > 1 else names[0]
    return f"({verb} {listed} in a landmark file: {LANDMARK_FILE_HOW})"


class LevelsNotFound(GeometryError):
    """Body preparation could not decide some of its levels (crotch, armpits, shoulder and
    side neck points).

    Attributes
    ----------
    found : dict name -> ndarray (3,)
        What was found or given, as landmarks in the body frame (``CROTCH``, ``SXP``,
        ``SP``, ``SNP``; the subject's right).
    missing : dict name -> str
        The landmark each undecided level is given by, and a one-line reason.
    frame : BodyFrame or None
        The body frame, once known (to write ``found`` in the scan's axes).
    """

    def __init__(self, where, problem, found=None, missing=None, frame=None):
        super().__init__(where, problem)
        self.found = dict(found or {})
        self.missing = dict(missing or {})
        self.frame = frame
