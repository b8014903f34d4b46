"""The MTM page of Edit > Preferences: one field per :data:`MTMWorkbench.cad.preferences.PREFERENCES`.

FreeCAD makes the page (``Gui.addPreferencePage(PreferencesPage, "MTM")``), shows its
``form`` and calls :meth:`PreferencesPage.loadSettings` when the dialog opens and
:meth:`PreferencesPage.saveSettings` on OK or Apply.
"""

from MTMWorkbench.cad import preferences as prefs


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
            field = self._field(p)
            field.setObjectName(f"MTM_{p.name}")  # found by name in macros and tests
            field.setToolTip(p.tooltip)
            field.setWhatsThis(p.tooltip)
            self.fields[p.name] = field
            rows.addRow(p.label + ":", field)
        layout.addWidget(box)
        restore = QtGui.QPushButton("Restore the defaults")
        restore.setToolTip("Show the workbench's own values (saved on OK or Apply)")
        restore.clicked.connect(self.show_defaults)
        layout.addWidget(restore)
        layout.addStretch(1)

    @staticmethod
    def _field(p):
        from PySide import QtGui

        if p.kind == "float":
            field = QtGui.QDoubleSpinBox()
            field.setDecimals(p.decimals)
            field.setRange(*p.range)
            field.setSingleStep(10.0 ** -p.decimals if p.decimals > 2 else 1.0)
            if p.unit:
                field.setSuffix(f" {p.unit}")
            if p.name == "SeamAllowance":
                field.setSpecialValueText("by seam class")  # shown at the lowest value
            return field
        if p.kind == "bool":
            return QtGui.QCheckBox()
        if p.kind == "choice":
            field = QtGui.QComboBox()
            field.addItems(list(p.choices))
            return field
        return QtGui.QLineEdit()

    def _show(self, name, value):
        field, kind = self.fields[name], prefs.preference(name).kind
        if kind == "float":
            field.setValue(float(value))
        elif kind == "bool":
            field.setChecked(bool(value))
        elif kind == "choice":
            field.setCurrentIndex(prefs.preference(name).choices.index(value))
        else:
            field.setText(str(value))

    def shown(self, name):
        """What the page's field for preference ``name`` holds."""
        field, kind = self.fields[name], prefs.preference(name).kind
        if kind == "float":
            return field.value()
        if kind == "bool":
            return field.isChecked()
        if kind == "choice":
            return field.currentText()
        return field.text().strip()

    def loadSettings(self):  # noqa: N802 (FreeCAD's name)
        for p in prefs.PREFERENCES:
            self._show(p.name, prefs.value(p.name))

    def saveSettings(self):  # noqa: N802 (FreeCAD's name)
        for p in prefs.PREFERENCES:
            prefs.set_value(p.name, self.shown(p.name))

    def show_defaults(self):
        for p in prefs.PREFERENCES:
            self._show(p.name, p.default)
