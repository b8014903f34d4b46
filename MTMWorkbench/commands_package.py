"""The GUI commands' package, the repository's top-level ``commands/`` folder, loaded as
``MTMWorkbench.commands``.

FreeCAD puts every Mod folder on one sys.path, where a top-level ``commands`` of another
addon would shadow ours (or ours theirs): the workbench never imports the folder by its own
name. After :func:`load`, ``import MTMWorkbench.commands.flatten`` and the like work as for
any subpackage; importing them needs no GUI until a command runs.
"""

import importlib.util
import os
import sys

#: The name the commands are imported under.
NAME = "MTMWorkbench.commands"
FOLDER = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "commands")


def load():
    """The commands' package (imported once); its ``register()`` adds them to the GUI."""
    if NAME not in sys.modules:
        import MTMWorkbench

        spec = importlib.util.spec_from_file_location(NAME, os.path.join(FOLDER, "__init__.py"),
                                                      submodule_search_locations=[FOLDER])
        package = importlib.util.module_from_spec(spec)
        sys.modules[NAME] = package
        try:
            spec.loader.exec_module(package)
        except BaseException:
            del sys.modules[NAME]
            raise
        MTMWorkbench.commands = package
    return sys.modules[NAME]
