"""View providers of MTM Workbench objects: icons only; drawing is Part's default.

Pure Python with no FreeCADGui import, so documents restore the same in FreeCADCmd.
"""

import os

ICONS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "icons")


def icon(name):
    return os.path.join(ICONS, name)


class IconViewProvider:
    """Gives an object its icon; every other view behaviour stays FreeCAD's default."""

    def __init__(self, view_object, icon_name):
        self.icon_name = icon_name
        view_object.Proxy = self

    def getIcon(self):
        return icon(self.icon_name)

    def attach(self, view_object):
        self.Object = view_object.Object

    def doubleClicked(self, view_object):
        """Open the object's own editing command (its proxy's ``EDIT_COMMAND``), if it has one;
        otherwise FreeCAD's default (the Transform panel)."""
        command = getattr(getattr(view_object.Object, "Proxy", None), "EDIT_COMMAND", None)
        if not command:
            return False
        import FreeCADGui

        FreeCADGui.Selection.clearSelection()
        FreeCADGui.Selection.addSelection(view_object.Object)
        FreeCADGui.runCommand(command)
        return True

    # Python 3.11 + FreeCAD 0.20 save proxies through all four of these.
    def dumps(self):
        return {"icon": self.icon_name}

    def loads(self, state):
        if isinstance(state, dict):
            self.icon_name = state.get("icon", "")

    def __getstate__(self):
        return self.dumps()

    def __setstate__(self, state):
        self.loads(state)


def has_view_provider(obj):
    """True headless, or where ``obj``'s view already has a Python view provider of ours (a
    document saved from the GUI restores them; one saved without a GUI has none)."""
    import FreeCAD

    view = getattr(obj, "ViewObject", None) if FreeCAD.GuiUp else None
    return view is None or isinstance(getattr(view, "Proxy", None), IconViewProvider)


def attach_icon(obj, icon_name, **style):
    """Give a new object its view provider and style when a GUI is up; nothing headless.

    ``style`` sets view properties that exist (e.g. ``LineColor=(0.1, 0.4, 0.8)``).
    """
    import FreeCAD

    view = getattr(obj, "ViewObject", None) if FreeCAD.GuiUp else None
    if view is None:
        return
    if "Proxy" in view.PropertiesList:  # C++ view providers keep theirs
        IconViewProvider(view, icon_name)
    for name, value in style.items():
        if name in view.PropertiesList:
            setattr(view, name, value)
