"""package.xml, as FreeCAD's Addon Manager reads it: every library the code imports is declared."""

import ast
import sys
import xml.etree.ElementTree as ET

from conftest import ROOT

NS = {"p": "https://wiki.freecad.org/Package_Metadata"}
#: What FreeCAD itself provides (its modules, Qt through PySide, Coin through pivy).
FREECAD_MODULES = {"FreeCAD", "FreeCADGui", "Part", "Mesh", "MeshPart", "Points", "Sketcher", "Import", "ImportGui",
                   "Draft", "PySide", "pivy", "Base", "App"}
#: Imported only where present, each behind a check that says what is missing.
OPTIONAL = {"gmsh", "distributed"}  # distributed: only the batch command, which says when it is missing


def imported_top_level_modules():
    found = set()
    for path in [*(ROOT / "MTMWorkbench").rglob("*.py"), *(ROOT / "commands").rglob("*.py"), ROOT / "InitGui.py"]:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return found


def test_every_third_party_library_the_code_imports_is_declared():
    root = ET.parse(ROOT / "package.xml").getroot()
    declared = {d.text for d in root.findall("p:depend", NS) if d.get("type") == "python"}
    third_party = imported_top_level_modules() - set(sys.stdlib_module_names) - FREECAD_MODULES - OPTIONAL \
        - {"MTMWorkbench", "commands", "__main__"}
    assert third_party == declared, (third_party, declared)


def test_the_addon_manager_finds_the_workbench_its_tags_and_where_to_report():
    root = ET.parse(ROOT / "package.xml").getroot()
    workbench = root.find("p:content/p:workbench", NS)
    assert workbench.find("p:classname", NS).text == "MTMWorkbenchGui"
    assert (ROOT / workbench.find("p:subdirectory", NS).text / "InitGui.py").is_file()
    assert (ROOT / root.find("p:icon", NS).text).is_file()
    assert {u.get("type") for u in root.findall("p:url", NS)} >= {"repository", "bugtracker", "documentation"}
    assert len(root.findall("p:tag", NS)) >= 3
    assert "class MTMWorkbenchGui" in (ROOT / "InitGui.py").read_text()
