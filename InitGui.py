# MTM Workbench: GUI registration. FreeCAD exec's this file, so __file__ is undefined here.
import FreeCADGui as Gui


class MTMWorkbenchGui(Gui.Workbench):
    MenuText = "MTM"
    ToolTip = "Made-to-measure garment prototype patterns from 3D body scans"

    def __init__(self):
        import os
        import MTMWorkbench

        self.__class__.Icon = os.path.join(
            os.path.dirname(os.path.dirname(MTMWorkbench.__file__)), "icons", "MTMWorkbench.svg"
        )

    def Initialize(self):
        from MTMWorkbench.commands_package import load

        names = load().register()  # commands/, under a name no other addon's module can take
        self.appendToolbar("MTM", names)
        self.appendMenu("&MTM", names)

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(MTMWorkbenchGui())
