"""Form fields for options (:class:`MTMWorkbench.cad.preferences.Preference`): the
preferences page and the commands' task panels build, fill and read them alike."""


def make_field(option):
    """A Qt widget for ``option`` (float: a spin box with its unit, range and decimals; int: a
    spin box; bool: a check box; choice: a combo box; text: a line), named ``MTM_<name>`` so
    macros and tests find it, its tooltip and What's This the option's."""
    from PySide import QtGui

    if option.kind == "float":
        field = QtGui.QDoubleSpinBox()
        field.setDecimals(option.decimals)
        field.setRange(*option.range)
        field.setSingleStep(10.0 ** -option.decimals if option.decimals > 2 else 1.0)
        if option.unit:
            field.setSuffix(f" {option.unit}")
    elif option.kind == "int":
        field = QtGui.QSpinBox()
        field.setRange(int(option.range[0]), int(option.range[1]))
        if option.unit:
            field.setSuffix(f" {option.unit}")
    elif option.kind == "bool":
        field = QtGui.QCheckBox()
    elif option.kind == "choice":
        field = QtGui.QComboBox()
        field.addItems(list(option.choices))
    else:
        field = QtGui.QLineEdit()
    field.setObjectName(f"MTM_{option.name}")
    field.setToolTip(option.tooltip)
    field.setWhatsThis(option.tooltip)
    return field


def show(field, option, value):
    """Put ``value`` into ``field``; a choice not offered is an error (a caller's bug)."""
    if option.kind in ("float", "int"):
        field.setValue(float(value) if option.kind == "float" else int(value))
    elif option.kind == "bool":
        field.setChecked(bool(value))
    elif option.kind == "choice":
        field.setCurrentIndex(list(option.choices).index(value))
    else:
        field.setText(str(value))


def read(field, option):
    """What ``field`` holds, as the option's kind (float, int, bool or str)."""
    if option.kind == "float":
        return float(field.value())
    if option.kind == "int":
        return int(field.value())
    if option.kind == "bool":
        return field.isChecked()
    if option.kind == "choice":
        return field.currentText()
    return field.text().strip()
