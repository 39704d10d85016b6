"""GUI commands of the workbench: ShapeTerra_Recognize and ShapeTerra_SetLibrary."""

import os

import FreeCAD as App
import FreeCADGui as Gui

from . import ICON_DIR, core

#: The last task panel opened by ShapeTerra_Recognize (scripts and the GUI test drive it).
last_panel = None


def selected_target():
    """(object, sub-element names) of the first selected Mesh feature or solid, else None."""
    for sel in Gui.Selection.getSelectionEx():
        obj = sel.Object
        if core.is_supported(obj):
            subs = [s for s in sel.SubElementNames if s.startswith("Face") or s.startswith("Facet")]
            if not subs and core.is_mesh_object(obj):
                # FreeCAD 0.20 names no facet when a mesh is picked; a region of a mesh is the
                # facet selection made with the Mesh workbench's selection tools
                subs = ["Facet%d" % i for i in obj.Mesh.getFacetSelection()]
            return obj, subs
    return None


class RecognizeCommand:
    """Opens the task panel that recognizes the features of the selection."""

    def GetResources(self):
        return {
            "Pixmap": os.path.join(ICON_DIR, "ShapeTerra_Recognize.svg"),
            "MenuText": "Recognize features",
            "ToolTip": "Recognize the protrusions and pockets of the selected part or mesh "
            "(select faces to restrict the analysis to them)",
        }

    def IsActive(self):
        return App.ActiveDocument is not None and selected_target() is not None

    def Activated(self):
        global last_panel
        from . import task_panel

        target = selected_target()
        if target is None:
            App.Console.PrintError("Shape Terra: select a Mesh feature or a Part/PartDesign solid first\n")
            return
        if Gui.Control.activeDialog():
            App.Console.PrintError("Shape Terra: close the open task dialog first\n")
            return
        obj, subs = target
        last_panel = task_panel.RecognizePanel(obj, subs)
        Gui.Control.showDialog(last_panel)


class SetLibraryCommand:
    """Chooses the libshape_terra shared library and stores it in the preferences."""

    def GetResources(self):
        return {
            "Pixmap": os.path.join(ICON_DIR, "ShapeTerra_Workbench.svg"),
            "MenuText": "Set library path...",
            "ToolTip": "Choose the built libshape_terra shared library (used when SHAPE_TERRA_LIB is not set)",
        }

    def IsActive(self):
        return True

    def Activated(self):
        from PySide import QtGui

        from . import binding

        path, _ = QtGui.QFileDialog.getOpenFileName(
            Gui.getMainWindow(), "Shape Terra library", core.library_preference() or os.path.expanduser("~"),
            "Shared library (%s);;All files (*)" % binding.LIB_NAME,
        )
        if path:
            App.ParamGet(core.PREF_PATH).SetString("LibraryPath", path)
            try:
                lib = binding.Library(path)
                App.Console.PrintMessage("Shape Terra: using %s (version %s)\n" % (path, lib.version()))
            except binding.ShapeTerraError as e:
                App.Console.PrintError("Shape Terra: %s\n" % e)


TOOLBAR = ("ShapeTerra_Recognize",)
MENU = ("ShapeTerra_Recognize", "ShapeTerra_SetLibrary")
_registered = False


def register():
    """Adds the commands to FreeCAD (once)."""
    global _registered
    if not _registered:
        Gui.addCommand("ShapeTerra_Recognize", RecognizeCommand())
        Gui.addCommand("ShapeTerra_SetLibrary", SetLibraryCommand())
        _registered = True
