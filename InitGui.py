# MTM Workbench: GUI registration. FreeCAD exec's this file, so __file__ is undefined here.
import FreeCADGui as Gui


class MTMWorkbenchGui(Gui.Workbench):
    # FreeCAD exec's this file with separate globals and locals: a class body sees no import
    MenuText = "MTM"
    ToolTip = "Made-to-measure garment prototype patterns from 3D body scans"

    def __init__(self):
        import os
        import MTMWorkbench

        self.__class__.Icon = os.path.join(
            os.path.dirname(os.path.dirname(MTMWorkbench.__file__)), "icons", "MTMWorkbench.svg"
        )

    def Initialize(self):
        # names imported at the top are gone when FreeCAD calls the methods: import here
        from PySide.QtCore import QT_TRANSLATE_NOOP

        from MTMWorkbench.commands_package import load

        commands = load()  # commands/, under a name no other addon's module can take
        names = commands.register()
        self.appendToolbar(QT_TRANSLATE_NOOP("Workbench", "MTM"), names)
        self.appendMenu(QT_TRANSLATE_NOOP("Workbench", "&MTM"), names + ["Separator", commands.HELP_COMMAND])
        self.appendMenu(QT_TRANSLATE_NOOP("Workbench", "&Help"), [commands.HELP_COMMAND])

    def ContextMenu(self, recipient):
        import FreeCADGui as Gui

        # what can be done with a selection: greyed out where it does not fit
        if recipient in ("View", "Tree") and Gui.Selection.getSelection():
            self.appendContextMenu("", ["Separator", "MTM_EditObject", "MTM_ChangeScheme", "MTM_EditLandmarks",
                                        "MTM_TriangulatePieces", "MTM_FlattenPieces", "Separator", "Std_Refresh"])

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(MTMWorkbenchGui())
