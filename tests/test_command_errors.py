"""The GUI commands' one error path (commands/common.py), without a GUI."""

import pytest

from conftest import freecad_available
from MTMWorkbench.commands_package import load as load_commands

load_commands()  # commands/ as MTMWorkbench.commands, as the workbench imports it

pytestmark = [pytest.mark.freecad, pytest.mark.skipif(not freecad_available(), reason="FreeCAD not importable")]


class Failing:
    """A document object whose recompute fails while ``Fail`` is set."""

    def __init__(self, obj):
        obj.addProperty("App::PropertyBool", "Fail", "Test", "make execute fail")
        obj.addProperty("App::PropertyFloat", "Value", "Test", "what execute copies")
        obj.addProperty("App::PropertyFloat", "Copy", "Test", "the result")
        obj.Proxy = self

    def execute(self, obj):
        if obj.Fail:
            raise RuntimeError("cannot compute")
        obj.Copy = obj.Value


@pytest.fixture()
def doc():
    from MTMWorkbench.cad.freecad_env import ensure_freecad

    FreeCAD = ensure_freecad()
    document = FreeCAD.newDocument("CommandErrors")
    document.UndoMode = 1
    obj = document.addObject("App::FeaturePython", "Thing")
    Failing(obj)
    obj.Label = "Thing"
    obj.Value = 1.0
    document.recompute()
    yield document
    FreeCAD.closeDocument(document.Name)


def test_a_recompute_that_leaves_an_object_invalid_fails_the_command_and_is_undone(doc):
    import MTMWorkbench.commands.common as common

    thing = doc.getObject("Thing")

    def work():
        thing.Value = 2.0
        thing.Fail = True
        common.recompute(doc)
        return True

    assert common.run_in_transaction(doc, "Change thing", work) is None
    assert common.last_error.startswith("Change thing: CommandErrors: could not recompute Thing")
    assert "\n" not in common.last_error  # an MTMError: one line, no traceback
    assert thing.Value == 1.0 and not thing.Fail  # undone
    assert "Change thing" not in doc.UndoNames


def test_a_bug_in_a_command_shows_its_traceback_and_a_success_clears_the_last_error(doc):
    import MTMWorkbench.commands.common as common

    def broken():
        raise KeyError("oops")

    assert common.run_in_transaction(doc, "Broken", broken) is None
    assert common.last_error.startswith("Broken failed: 'oops'") and "Traceback" in common.last_error
    thing = doc.getObject("Thing")

    def work():
        thing.Value = 3.0
        common.recompute(doc)
        return thing.Copy

    assert common.run_in_transaction(doc, "Change thing", work) == 3.0
    assert common.last_error is None and "Change thing" in doc.UndoNames
    common.report_problem("Flatten", "select one or more mesh objects first")
    assert common.last_error == "Flatten: select one or more mesh objects first"
