"""GUI commands of the workbench: ShapeTerra_Recognize, ShapeTerra_Drill and ShapeTerra_SetLibrary."""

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


def selected_result_group():
    """The result group of the selection: a selected group, or the group holding a selected
    feature object; else None."""
    for sel in Gui.Selection.getSelectionEx():
        o = sel.Object
        if hasattr(o, "ReportJson") and hasattr(o, "Source"):
            return o
        for parent in o.InList:
            if hasattr(parent, "ReportJson") and hasattr(parent, "Source"):
                return parent
    return None


def selected_job():
    """A Path job in the selection, else None."""
    from . import cam

    for sel in Gui.Selection.getSelectionEx():
        if sel.Object in cam.jobs_of(sel.Object.Document):
            return sel.Object
    return None


class DrillCommand:
    """Makes Path drilling operations from the round holes of a solid's results."""

    def GetResources(self):
        return {
            "Pixmap": os.path.join(ICON_DIR, "ShapeTerra_Recognize.svg"),
            "MenuText": "Drill the round holes (Path)",
            "ToolTip": "Make Path drilling operations from the recognized round holes of the selected "
            "results (select a Path job too to add them to it; else the solid's job, or a new one)",
        }

    def IsActive(self):
        g = selected_result_group()
        return g is not None and core.solid_shape_of(g.Source) is not None

    def Activated(self):
        from PySide import QtGui

        from . import cam

        group = selected_result_group()
        if group is None:
            return
        job = selected_job()
        if job is None:
            mine = [j for j in cam.jobs_of(group.Document) if j.Proxy.resourceClone(j, group.Source) is not None]
            job = mine[0] if mine else None
        try:
            job, ops, skipped = cam.make_drilling(group, job)
        except Exception as e:  # a message, never a crash
            QtGui.QMessageBox.warning(Gui.getMainWindow(), "Shape Terra", str(e))
            return
        msg = "%d drilling operation(s) in %s" % (len(ops), job.Label)
        if skipped:
            msg += "; not drilled: " + "; ".join("feature %d (%s)" % (o.FeatureId, r) for o, r in skipped)
        App.Console.PrintMessage("Shape Terra: %s\n" % msg)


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

        from shape_terra import binding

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


TOOLBAR = ("ShapeTerra_Recognize", "ShapeTerra_Drill")
MENU = ("ShapeTerra_Recognize", "ShapeTerra_Drill", "ShapeTerra_SetLibrary")
_registered = False


def register():
    """Adds the commands to FreeCAD (once)."""
    global _registered
    if not _registered:
        Gui.addCommand("ShapeTerra_Recognize", RecognizeCommand())
        Gui.addCommand("ShapeTerra_Drill", DrillCommand())
        Gui.addCommand("ShapeTerra_SetLibrary", SetLibraryCommand())
        _registered = True
