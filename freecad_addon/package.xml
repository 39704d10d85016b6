<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<package format="1" xmlns="https://wiki.freecad.org/Package_Metadata">
  <name>Shape Terra</name>
  <description>Recognizes the protrusions and pockets of a part or a mesh (direction, height, cross-section) from a persistent heat signature, and shows them coloured, listed and measured in the document.</description>
  <version>0.1.0</version>
  <date>2026-12-12</date>
  <maintainer email="shape-terra@example.invalid">shape-terra project</maintainer>
  <license>MIT OR Apache-2.0</license>
  <icon>freecad/shape_terra/icons/ShapeTerra_Workbench.svg</icon>
  <content>
    <workbench>
      <name>Shape Terra</name>
      <classname>ShapeTerraWorkbench</classname>
      <subdirectory>./</subdirectory>
      <icon>freecad/shape_terra/icons/ShapeTerra_Workbench.svg</icon>
      <freecadmin>0.20.0</freecadmin>
      <pythonmin>3.8.0</pythonmin>
    </workbench>
  </content>
</package>
