<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<package format="1" xmlns="https://wiki.freecad.org/Package_Metadata">
  <name>MTM Workbench</name>
  <description>Made-to-measure garment prototype patterns from 3D body scans: torso sections, surface, landmarks, cutting schemes, advancing-front meshing and energy-model flattening.</description>
  <version>0.1.0</version>
  <date>2026-12-14</date>
  <maintainer email="mtm-workbench@users.noreply.github.com">MTM Workbench developers</maintainer>
  <license file="LICENSE">LGPL-2.1-or-later</license>
  <url type="repository" branch="main">https://github.com/mtm-workbench/MTMWorkbench</url>
  <url type="bugtracker">https://github.com/mtm-workbench/MTMWorkbench/issues</url>
  <url type="documentation">https://github.com/mtm-workbench/MTMWorkbench/blob/main/README.md</url>
  <tag>garment</tag>
  <tag>pattern</tag>
  <tag>made-to-measure</tag>
  <tag>body scan</tag>
  <tag>flattening</tag>
  <tag>DXF</tag>
  <icon>icons/MTMWorkbench.svg</icon>
  <content>
    <workbench>
      <classname>MTMWorkbenchGui</classname>
      <subdirectory>./</subdirectory>
      <freecadmin>0.20.0</freecadmin>
      <pythonmin>3.9</pythonmin>
    </workbench>
  </content>
  <depend type="python">numpy</depend>
  <depend type="python">scipy</depend>
  <depend type="python">ezdxf</depend>
  <depend type="python">matplotlib</depend>
  <depend type="python">contourpy</depend>
  <depend type="python">shapely</depend>
</package>
