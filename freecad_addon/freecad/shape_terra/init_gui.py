"""The Shape Terra workbench (GUI only). Commands are imported in Initialize, so FreeCAD's
start-up pays only for this small file."""

import os

import FreeCADGui as Gui

from . import ICON_DIR


class ShapeTerraWorkbench(Gui.Workbench):
    """Recognize the features of the selected part or mesh."""

    MenuText = "Shape Terra"
    ToolTip = "Recognize protrusions and pockets of a part or a mesh"
    Icon = os.path.join(ICON_DIR, "ShapeTerra_Workbench.svg")

    def Initialize(self):
        from . import commands

        commands.register()
        self.appendToolbar("Shape Terra", list(commands.TOOLBAR))
        self.appendMenu("Shape Terra", list(commands.MENU))

    def Activated(self):
        pass

    def Deactivated(self):
        pass

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(ShapeTerraWorkbench())
