# MTM Workbench: App-level initialisation (runs in FreeCAD and FreeCADCmd).
# Nothing to register: the workbench's document objects live in MTMWorkbench.cad and are
# imported by the documents that use them.
