"""GUI test, run inside the real FreeCAD window (under Xvfb in CI):

    SHAPE_TERRA_TEST_OUT=dir xvfb-run -a freecad .../tests/gui_test.py

It activates the workbench, runs ShapeTerra_Recognize through its task panel on a fixture
part, checks the result objects, saves a screenshot (dir/shape_terra_gui.png), then checks
Cancel and an error, writes dir/gui_result.json and exits with 0 when everything passed.
"""

import json
import os
import time
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

OUT = os.environ.get("SHAPE_TERRA_TEST_OUT") or os.getcwd()
results = {"checks": [], "failures": []}


def check(name, ok, detail=""):
    results["checks"].append({"name": name, "ok": bool(ok), "detail": str(detail)})
    if not ok:
        results["failures"].append("%s: %s" % (name, detail))
    App.Console.PrintMessage("GUI-TEST %s %s %s\n" % ("ok  " if ok else "FAIL", name, detail))


class StallMeter:
    """Longest gap between ticks of a 20 ms timer: how long the GUI was unresponsive."""

    def __init__(self):
        self.last = time.monotonic()
        self.longest = 0.0
        self.timer = QtCore.QTimer()
        self.timer.timeout.connect(self.tick)
        self.timer.start(20)

    def tick(self):
        now = time.monotonic()
        self.longest = max(self.longest, now - self.last)
        self.last = now

    def reset(self):
        self.last = time.monotonic()
        self.longest = 0.0


def pump(until, timeout):
    """Runs the event loop until ``until()`` or ``timeout`` seconds; True when until() held."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        QtGui.QApplication.processEvents()
        if until():
            return True
        time.sleep(0.01)
    return False


def open_panel(obj, subs=()):
    from freecad.shape_terra import commands

    Gui.Selection.clearSelection()
    if subs:
        for s in subs:
            Gui.Selection.addSelection(obj.Document.Name, obj.Name, s)
    else:
        Gui.Selection.addSelection(obj.Document.Name, obj.Name)
    commands.last_panel = None
    Gui.runCommand("ShapeTerra_Recognize")
    pump(lambda: commands.last_panel is not None, 5)
    return commands.last_panel


def run():
    from freecad.shape_terra import commands, core, task_panel
    from freecad.shape_terra.tests import util

    Gui.activateWorkbench("ShapeTerraWorkbench")
    pump(lambda: False, 0.5)
    wb = Gui.activeWorkbench()
    check("workbench active", wb.__class__.__name__ == "ShapeTerraWorkbench", wb.__class__.__name__)
    check("command registered", "ShapeTerra_Recognize" in Gui.listCommands())
    lib = core.load_library()
    results["library"] = lib.path
    check("the library installed next to the add-on is found", "/Mod/shape_terra/" in lib.path, lib.path)

    doc = App.newDocument("ShapeTerraGui")
    part = util.add_part(doc, util.holes_boss_solid(), "HolesBoss")
    Gui.SendMsgToActiveView("ViewFit")
    Gui.Selection.clearSelection()
    check("command inactive without selection", not commands.RecognizeCommand().IsActive())
    Gui.Selection.addSelection(doc.Name, part.Name)
    check("command active on a solid", commands.RecognizeCommand().IsActive())

    # -- a full run through the task panel ---------------------------------------
    meter = StallMeter()
    panel = open_panel(part)
    check("task panel open", panel is not None and Gui.Control.activeDialog())
    check("the library parameters are under a collapsed Advanced group, all of them",
          not panel.advanced_box.isVisible() and set(panel.advanced) == set(lib.defaults()),
          sorted(set(lib.defaults()) ^ set(panel.advanced)))
    check("the form's parameters are the defaults: nothing sent", panel.params() == {}, panel.params())
    pump(lambda: False, 0.3)
    Gui.getMainWindow().grab().save(os.path.join(OUT, "shape_terra_panel.png"))
    undo_before = doc.UndoCount
    meter.reset()
    t0 = time.monotonic()
    panel.accept()
    finished = pump(lambda: panel.state in (task_panel.DONE, task_panel.FAILED, task_panel.CANCELLED), 600)
    elapsed = time.monotonic() - t0
    results["run_seconds"] = round(elapsed, 3)
    results["longest_gui_stall_seconds"] = round(meter.longest, 3)
    results["longest_panel_tick"] = [round(panel.longest_tick[0], 3), panel.longest_tick[1]]
    check("run finished", finished and panel.state == task_panel.DONE, "%s %s" % (panel.state, panel.last_error))
    # the longest stall is the Mefisto tessellation of the largest face or writing the results
    # (well under a second here on an idle machine); 3 s leaves room for a loaded CI machine
    check("GUI responsive during the run", meter.longest < 3.0, "longest stall %.3f s over %.1f s" % (meter.longest, elapsed))
    pump(lambda: False, 0.3)
    check("the panel stays open with the results", Gui.Control.activeDialog() and panel.results.isVisible())
    group = panel.result_group
    check("result group created", group is not None and group.Name in {o.Name for o in doc.Objects})
    report = json.loads(group.ReportJson) if group is not None else {"features": []}
    feats = report["features"]
    results["features"] = len(feats)
    check("three features found (two holes, one boss)",
          sorted(f["kind"] for f in feats) == ["pocket", "pocket", "protrusion"], [f["kind"] for f in feats])
    if group is not None:
        objs = [o for o in group.Group if hasattr(o, "Kind")]
        check("one object per feature", len(objs) == len(feats), "%d objects" % len(objs))
        check("analysed mesh coloured per triangle",
              group.AnalysedMesh.ViewObject.Coloring and len(group.AnalysedMesh.FaceColors) == group.AnalysedMesh.Mesh.CountFacets)
        check("one undo step", doc.UndoCount == undo_before + 1, "%d -> %d" % (undo_before, doc.UndoCount))
        check("source hidden", not part.ViewObject.Visibility)

    # -- the results table ---------------------------------------------------------
    rw = panel.results
    table = rw.table
    heads = [table.horizontalHeaderItem(c).text() for c in range(table.columnCount())]
    check("the table has one row per feature", table.rowCount() == len(feats), table.rowCount())
    check("the table's columns", heads[:7] == ["Id", "Kind", "Class", "Through", "Direction", "Height / depth", "Profile"], heads)
    by_id = {f["id"]: f for f in feats}
    hcol = heads.index("Height / depth")
    ok = all(abs(float(table.item(r, hcol).text()) - by_id[rw.row_ids(False)[r]]["height"]) < 1e-3
             for r in range(table.rowCount()))
    check("the rows show the report's heights", ok)
    ccol = heads.index("Dimensions")
    check("the rows show the profile's dimensions",
          all(table.item(r, ccol).text().startswith("radius=") for r in range(table.rowCount())))
    table.sortItems(hcol, QtCore.Qt.DescendingOrder)
    shown = [by_id[i]["height"] for i in rw.row_ids()]
    check("sorting by height sorts numerically", shown == sorted(shown, reverse=True), shown)
    rw.kind_filter.setCurrentIndex(rw.kind_filter.findData("pocket"))
    shown_kinds = [by_id[i]["kind"] for i in rw.row_ids()]
    check("the kind filter shows the pockets only", shown_kinds == ["pocket", "pocket"], shown_kinds)
    rw.kind_filter.setCurrentIndex(0)
    check("All kinds shows every row", len(rw.row_ids()) == len(feats))
    # export from the panel's functions (the buttons only add a file dialog)
    core.export_csv(group, os.path.join(OUT, "gui_features.csv"), rw.row_ids())
    core.export_json(group, os.path.join(OUT, "gui_report.json"))
    with open(os.path.join(OUT, "gui_features.csv")) as fh:
        check("CSV export: a header and the rows shown, in the table's order",
              [l.split(",")[0] for l in fh.read().splitlines()] == ["id"] + [str(i) for i in rw.row_ids()])

    # click the boss's row (as a user does: a mouse click on its cell)
    boss_id = [f["id"] for f in feats if f["kind"] == "protrusion"][0]
    boss_obj = core.feature_objects(group)[boss_id]
    r = rw.row_of(boss_id)
    table.scrollToItem(table.item(r, 1))
    rect = table.visualItemRect(table.item(r, 1))
    try:
        from PySide2 import QtTest  # FreeCAD's PySide shim has no QtTest

        QtTest.QTest.mouseClick(table.viewport(), QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, rect.center())
        results["row_clicked_with"] = "QTest.mouseClick"
    except ImportError:
        table.selectRow(r)
        results["row_clicked_with"] = "selectRow"
    pump(lambda: False, 0.3)
    check("a click selects the row", rw.selected_id() == boss_id, rw.selected_id())
    sel = Gui.Selection.getSelectionEx()
    sel_objs = [x.Object.Name for x in sel]
    check("the feature's object is selected (tree)", boss_obj.Name in sel_objs, sel_objs)
    src_subs = [list(x.SubElementNames) for x in sel if x.Object is part]
    want = core.source_face_names(boss_obj)
    check("the solid's faces of the feature are selected", src_subs and sorted(src_subs[0]) == sorted(want),
          "%s vs %s" % (src_subs, want))
    facets = sorted(group.AnalysedMesh.Mesh.getSelectedFacets()) if hasattr(group.AnalysedMesh.Mesh, "getSelectedFacets") \
        else sorted(group.AnalysedMesh.Mesh.getFacetSelection())
    check("the feature's facets are highlighted on the coloured mesh", facets == sorted(boss_obj.Facets) and facets,
          "%d facets" % len(facets))
    tree_items = [i for i in Gui.getMainWindow().findChildren(QtGui.QTreeWidget)]
    sel_tree = [it.text(0) for t in tree_items for it in t.selectedItems()]
    check("the tree shows the feature selected", boss_obj.Label in sel_tree, sel_tree)

    # widen the task panel so the table's columns show, as a user would drag it
    docks = [d for d in Gui.getMainWindow().findChildren(QtGui.QDockWidget) if d.objectName() == "Combo View"]
    if docks:
        Gui.getMainWindow().resizeDocks(docks, [640], QtCore.Qt.Horizontal)
    view = Gui.ActiveDocument.ActiveView
    view.viewTrimetric()  # not isometric: the headlight would light three faces alike
    view.fitAll()
    pump(lambda: False, 0.8)
    shot = os.path.join(OUT, "shape_terra_gui.png")
    view.saveImage(shot, 1280, 900, "White")
    check("screenshot saved", os.path.isfile(shot) and os.path.getsize(shot) > 10000, shot)
    win = Gui.getMainWindow()
    win.grab().save(os.path.join(OUT, "shape_terra_gui_window.png"))
    # what the X server shows: the real window as a user sees it, 3D view included
    screen = QtGui.QApplication.primaryScreen() if hasattr(QtGui.QApplication, "primaryScreen") else None
    if screen is None:
        from PySide2 import QtGui as QtGui2

        screen = QtGui2.QGuiApplication.primaryScreen()
    screen_png = os.path.join(OUT, "shape_terra_gui_screen.png")
    screen.grabWindow(0).save(screen_png)
    check("screen capture saved", os.path.isfile(screen_png) and os.path.getsize(screen_png) > 10000, screen_png)
    results["screen_capture"] = screen_png

    # OK closes the panel; the results stay
    panel.accept()
    check("OK closes the panel after the run", pump(lambda: not Gui.Control.activeDialog(), 5))
    check("the results stay", group.Name in {o.Name for o in doc.Objects})

    # -- the CAM hand-off from the GUI ------------------------------------------------
    from freecad.shape_terra import cam

    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(group)
    check("drill command active on a solid's results", commands.DrillCommand().IsActive())
    Gui.runCommand("ShapeTerra_Drill")
    pump(lambda: False, 0.5)
    jobs = cam.jobs_of(doc)
    ops = [o for j in jobs for o in j.Operations.Group if hasattr(o, "ShapeTerraFeatures")]
    check("the drill command makes a job with one drilling per hole", len(jobs) == 1 and len(ops) == 2,
          "%d jobs, %d ops" % (len(jobs), len(ops)))
    check("the drilling operations have Path's view provider",
          all(o.ViewObject is not None and o.ViewObject.Proxy is not None for o in ops))
    results["drilling_ops"] = [{"label": o.Label, "base": [(b.Name, list(s)) for b, s in o.Base],
                                "start": o.StartDepth.Value, "final": o.FinalDepth.Value} for o in ops]
    Gui.ActiveDocument.ActiveView.fitAll()
    win.grab().save(os.path.join(OUT, "shape_terra_gui_drilling.png"))
    # the job's objects are not the subject of the rest: remove them (undo the step)
    doc.undo()
    pump(lambda: False, 0.3)
    part.ViewObject.Visibility = False

    # -- a part with several features, through the scripting entry -----------------
    try:
        import freecad.shape_terra as st

        combo_doc = App.newDocument("ShapeTerraCombo")
        combo = util.add_mesh(combo_doc, util.fixture("combo/two_pockets_boss.uniform2.ply"), "TwoPocketsBoss")
        g = st.recognize(combo)
        truth = util.load_truth("combo/two_pockets_boss.uniform2.truth.json")
        results["combo_features"] = [len(json.loads(g.ReportJson)["features"]), len(truth["features"])]
        cview = Gui.getDocument(combo_doc.Name).ActiveView
        cview.viewTrimetric()
        cview.fitAll()
        pump(lambda: False, 0.5)
        cview.saveImage(os.path.join(OUT, "shape_terra_gui_combo.png"), 1280, 900, "White")
        App.setActiveDocument(doc.Name)
        Gui.setActiveDocument(doc.Name)
        Gui.activeDocument().activeView()  # back to the first document's view
    except Exception:
        results["combo_error"] = traceback.format_exc()

    # -- cancel -------------------------------------------------------------------
    names = {o.Name for o in doc.Objects}
    undo = doc.UndoCount
    part.ViewObject.Visibility = True
    panel = open_panel(part)
    panel.max_length.setValue(1.0)  # more faces work: time to cancel in the middle
    panel.accept()
    pump(lambda: panel.state == task_panel.RUNNING or panel.progress.value() > 0, 30)
    panel.cancel()
    stopped = pump(lambda: panel.state in (task_panel.CANCELLED, task_panel.DONE, task_panel.FAILED), 10)
    check("cancel stops the run within a second",
          stopped and panel.state == task_panel.CANCELLED and panel.stopped_after is not None and panel.stopped_after < 1.0,
          "state %s after %s s" % (panel.state, panel.stopped_after))
    results["cancel_seconds"] = panel.stopped_after
    check("a cancelled run leaves the document unchanged", {o.Name for o in doc.Objects} == names and doc.UndoCount == undo)
    panel.reject()
    pump(lambda: not Gui.Control.activeDialog(), 5)

    # -- an error from the library --------------------------------------------------
    mesh = util.add_mesh(doc, util.fixture("block_top/boss_circle.raw.ply"), "RawMesh")
    # a region of a mesh: its facet selection (Mesh workbench selection tools)
    pts, tris = mesh.Mesh.Topology
    top = [i for i, t in enumerate(tris) if all(abs(pts[v].z - 30.0) < 1e-6 for v in t)]
    mesh.ViewObject.addSelection(top)
    panel = open_panel(mesh)
    check("command active on a mesh", panel is not None)
    check("the mesh's facet selection is the region", panel is not None and len(panel.subnames) == len(top) > 0,
          "%d facets" % len(top))
    panel.accept()
    pump(lambda: panel.state in (task_panel.DONE, task_panel.FAILED, task_panel.CANCELLED), 120)
    want = sorted({v for i in top for v in tris[i]})
    check("a region run on a mesh", panel.state == task_panel.DONE and list(panel.result_group.Region) == want,
          "%s, region %s" % (panel.state, panel.result_group and len(panel.result_group.Region)))
    panel.accept()  # close the results
    pump(lambda: not Gui.Control.activeDialog(), 5)
    mesh.ViewObject.clearSelection()
    mesh.ViewObject.Visibility = True

    names = {o.Name for o in doc.Objects}
    panel = open_panel(mesh)
    panel.advanced["t_min"].set(2.0)
    panel.advanced["t_max"].set(1.0)
    panel.accept()
    pump(lambda: panel.state in (task_panel.DONE, task_panel.FAILED, task_panel.CANCELLED), 60)
    check("a library error is shown in the panel",
          panel.state == task_panel.FAILED and "t_min" in panel.status.text(), panel.status.text())
    box = panel.error_box
    check("a library error is a message box", box is not None and box.isVisible() and "t_min" in box.text(),
          box.text() if box is not None else None)
    if box is not None:
        box.close()
    check("a failed run leaves the document unchanged", {o.Name for o in doc.Objects} == names)
    # close it as a user does: the task view's Cancel button
    boxes = [b for b in Gui.getMainWindow().findChildren(QtGui.QDialogButtonBox)
             if b.isVisible() and b.button(QtGui.QDialogButtonBox.Cancel) is not None]
    check("task view Cancel button found", len(boxes) == 1, len(boxes))
    if boxes:
        boxes[0].button(QtGui.QDialogButtonBox.Cancel).click()
    check("the Cancel button closes the dialog", pump(lambda: not Gui.Control.activeDialog(), 5))


def main():
    code = 1
    try:
        run()
        code = 0 if not results["failures"] else 1
    except Exception:
        results["failures"].append(traceback.format_exc())
        App.Console.PrintError(traceback.format_exc())
    with open(os.path.join(OUT, "gui_result.json"), "w") as fh:
        json.dump(results, fh, indent=1)
    os._exit(code)


QtCore.QTimer.singleShot(500, main)
