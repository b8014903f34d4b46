"""What the workbench's FeaturePython proxies share: properties added once, no saved state,
and their look in the GUI (icon and view style), given again when a document made without a
GUI (a ``run`` model) is opened in one."""

from MTMWorkbench.cad.view_providers import attach_icon, has_view_provider


def property_adder(obj):
    """A function ``add(kind, name, group, doc, value=None, read_only=False)`` for ``obj``.

    It adds a property only if the object lacks it (so documents saved by older versions
    gain new properties on restore without losing values) and marks it read-only if asked.
    """
    existing = set(obj.PropertiesList)

    def add(kind, name, group, doc, value=None, read_only=False):
        if name not in existing:
            obj.addProperty(kind, name, group, doc)
            if value is not None:
                setattr(obj, name, value)
        if read_only:
            obj.setEditorMode(name, 1)

    return add


def restoring(obj):
    """True while ``obj``'s document is being read from a file: its properties arrive one by
    one, so a change then is no edit to react to (FreeCAD's object state says "Restore")."""
    doc = getattr(obj, "Document", None)
    return "Restore" in obj.State or bool(getattr(doc, "Restoring", False))


class StatelessProxy:
    """A proxy whose state is all in typed properties.

    A subclass defines :meth:`setup_properties`; making the proxy attaches it to ``obj``
    and adds the properties, and restoring a document adds those an older version lacked.
    Python 3.11 + FreeCAD 0.20 save proxies through ``dumps``, ``loads``, ``__getstate__``
    and ``__setstate__``; they keep nothing, so a reopened document gets a fresh proxy of
    the same class (FreeCAD makes it without calling ``__init__``).
    """

    #: Icon file in icons/ of the object in the tree; None keeps FreeCAD's default look.
    ICON = None
    #: Name of its view provider class in :mod:`MTMWorkbench.cad.view_providers`.
    VIEW_PROVIDER = "IconViewProvider"

    def __init__(self, obj):
        obj.Proxy = self
        self.setup_properties(obj)

    @staticmethod
    def setup_properties(obj):
        """Add the proxy's properties to ``obj``, each only if missing (:func:`property_adder`)."""

    def view_style(self, obj):
        """View properties the object gets with its view provider, e.g. ``{"LineWidth": 2.0}``."""
        return {}

    def attach_view(self, obj):
        """Give ``obj`` its icon and view style when a GUI is up (nothing headless)."""
        if self.ICON:
            from MTMWorkbench.cad import view_providers

            attach_icon(obj, self.ICON, getattr(view_providers, self.VIEW_PROVIDER), **self.view_style(obj))

    def onDocumentRestored(self, obj):
        self.setup_properties(obj)  # objects saved by older versions gain new properties
        if not has_view_provider(obj):  # saved without a GUI: no GuiDocument.xml gave it one
            self.attach_view(obj)

    def dumps(self):
        return None

    def loads(self, state):
        return None

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None
