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
