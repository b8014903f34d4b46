"""The MTM page of Edit > Preferences: one field per :data:`MTMWorkbench.cad.preferences.PREFERENCES`.

FreeCAD makes the page (``Gui.addPreferencePage(PreferencesPage, "MTM")``), shows its
``form`` and calls :meth:`PreferencesPage.loadSettings` when the dialog opens and
:meth:`PreferencesPage.saveSettings` on OK or Apply.
"""

from MTMWorkbench.cad import preferences as prefs

from . import fields


class PreferencesPage:
    def __init__(self, parent=None):
        from PySide import QtGui

        self.form = QtGui.QWidget(parent)
        self.form.setWindowTitle("MTM")
        layout = QtGui.QVBoxLayout(self.form)
        box = QtGui.QGroupBox("Starting values of the GUI commands (scripts and the command line take arguments)")
        rows = QtGui.QFormLayout(box)
        self.fields = {}
        for p in prefs.PREFERENCES:
            field = fields.make_field(p)
            if p.name == "SeamAllowance":
                field.setSpecialValueText("by seam class")  # shown at the lowest value
            self.fields[p.name] = field
            rows.addRow(p.label + ":", field)
        layout.addWidget(box)
        restore = QtGui.QPushButton("Restore the defaults")
        restore.setToolTip("Show the workbench's own values (saved on OK or Apply)")
        restore.clicked.connect(self.show_defaults)
        layout.addWidget(restore)
        layout.addStretch(1)

    def _show(self, name, value):
        fields.show(self.fields[name], prefs.preference(name), value)

    def shown(self, name):
        """What the page's field for preference ``name`` holds."""
        return fields.read(self.fields[name], prefs.preference(name))

    def loadSettings(self):  # noqa: N802 (FreeCAD's name)
        for p in prefs.PREFERENCES:
            self._show(p.name, prefs.value(p.name))

    def saveSettings(self):  # noqa: N802 (FreeCAD's name)
        for p in prefs.PREFERENCES:
            prefs.set_value(p.name, self.shown(p.name))

    def show_defaults(self):
        for p in prefs.PREFERENCES:
            self._show(p.name, p.default)
