"""View providers of MTM Workbench objects: icons, and the landmarks' names; drawing is
Part's default.

Pure Python with no FreeCADGui or pivy import at module level, so documents restore the
same in FreeCADCmd.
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


class LabelledPointsViewProvider(IconViewProvider):
    """An object of named points (``Names``, ``Points``; the Landmarks): Part draws the points,
    this adds each one's name beside it, in the 3D view; the view property ShowLabels
    switches the names off and on."""

    LABEL_COLOUR = (0.45, 0.0, 0.0)
    LABEL_SIZE = 13.0  # points on the screen, whatever the zoom

    def attach(self, view_object):
        super().attach(view_object)
        from pivy import coin

        if "ShowLabels" not in view_object.PropertiesList:
            view_object.addProperty("App::PropertyBool", "ShowLabels", "Labels", "Show each landmark's name beside it")
            view_object.ShowLabels = True
        self.switch = coin.SoSwitch()
        self.labels = coin.SoSeparator()
        self.switch.addChild(self.labels)
        view_object.RootNode.addChild(self.switch)
        self.rebuild(view_object.Object)
        self.onChanged(view_object, "ShowLabels")

    def updateData(self, obj, prop):  # noqa: N802 (FreeCAD's name)
        if prop in ("Names", "Points"):
            self.rebuild(obj)

    def onChanged(self, view_object, prop):  # noqa: N802 (FreeCAD's name)
        if prop == "ShowLabels" and getattr(self, "switch", None) is not None:
            self.switch.whichChild = 0 if getattr(view_object, "ShowLabels", True) else -1

    def rebuild(self, obj):
        labels = getattr(self, "labels", None)
        if labels is None:  # before attach
            return
        from pivy import coin

        labels.removeAllChildren()
        colour, font = coin.SoBaseColor(), coin.SoFont()
        colour.rgb = self.LABEL_COLOUR
        font.size = self.LABEL_SIZE
        labels.addChild(colour)
        labels.addChild(font)
        for name, point in zip(getattr(obj, "Names", []), getattr(obj, "Points", [])):
            label, at, text = coin.SoSeparator(), coin.SoTranslation(), coin.SoText2()
            at.translation = (point.x, point.y, point.z)
            text.string = f"  {name}"  # beside its point, not on it
            label.addChild(at)
            label.addChild(text)
            labels.addChild(label)

    def label_texts(self):
        """The names shown, in order (for scripts and tests)."""
        labels = getattr(self, "labels", None)
        if labels is None:
            return []
        return [labels.getChild(i).getChild(1).string.getValues()[0].strip() for i in range(2, labels.getNumChildren())]


def has_view_provider(obj):
    """True headless, or where ``obj``'s view already has a Python view provider of ours (a
    document saved from the GUI restores them; one saved without a GUI has none)."""
    import FreeCAD

    view = getattr(obj, "ViewObject", None) if FreeCAD.GuiUp else None
    return view is None or isinstance(getattr(view, "Proxy", None), IconViewProvider)


def attach_icon(obj, icon_name, provider=IconViewProvider, **style):
    """Give a new object its view provider (``provider``, a class of this module) and style
    when a GUI is up; nothing headless.

    ``style`` sets view properties that exist (e.g. ``LineColor=(0.1, 0.4, 0.8)``).
    """
    import FreeCAD

    view = getattr(obj, "ViewObject", None) if FreeCAD.GuiUp else None
    if view is None:
        return
    if "Proxy" in view.PropertiesList:  # C++ view providers keep theirs
        provider(view, icon_name)
    for name, value in style.items():
        if name in view.PropertiesList:
            setattr(view, name, value)
