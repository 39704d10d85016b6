"""The task panel of ShapeTerra_Recognize: parameters, progress, cancel, the results table.

The GUI never waits on the work: a solid is tessellated one face per timer tick, the library
runs in a worker thread (ctypes releases the GIL), and a QTimer polls its progress every
100 ms. Cancel stops the tessellation at the next face and the library at its next progress
call, which the library promises within a fraction of a second.
"""

import time

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from shape_terra import binding

from . import core

POLL_MS = 100

# states of a panel
IDLE, TESSELLATING, RUNNING, DONE, FAILED, CANCELLED = "idle", "tessellating", "running", "done", "failed", "cancelled"


class RecognizePanel:
    """Parameters of one run on ``obj`` (restricted to ``subnames`` faces when given)."""

    def __init__(self, obj, subnames=()):
        self.obj = obj
        self.subnames = list(subnames or [])
        self.state = IDLE
        self.job = None
        self.data = None
        self.result_group = None
        self.last_error = None
        self.error_box = None
        self.cancel_requested_at = None
        self.stopped_after = None  # seconds from cancel request to stop, for tests
        self.longest_tick = (0.0, "")  # (seconds, state) of the longest timer tick, for tests
        self._gen = None
        self._timer = QtCore.QTimer()
        self._timer.timeout.connect(self._tick)
        self.form = self._build_form()
        self._load_prefs()

    # -- the form --------------------------------------------------------------------

    def _build_form(self):
        w = QtGui.QWidget()
        w.setWindowTitle("Recognize features")
        lay = QtGui.QVBoxLayout(w)
        what = "mesh" if core.is_mesh_object(self.obj) else "solid"
        region = "%d selected face(s)" % len(self.subnames) if self.subnames else "the whole object"
        info = QtGui.QLabel("<b>%s</b> (%s), analysing %s" % (self.obj.Label, what, region))
        info.setWordWrap(True)
        lay.addWidget(info)

        box = QtGui.QGroupBox("Mesh")
        form = QtGui.QFormLayout(box)
        self.max_length = QtGui.QDoubleSpinBox()
        self.max_length.setRange(0.01, 1000.0)
        self.max_length.setSingleStep(0.5)
        self.max_length.setDecimals(3)
        self.max_length.setValue(core.DEFAULT_MAX_LENGTH)
        self.max_length.setSuffix(" mm")
        self.max_length.setToolTip("Maximum edge length of the tessellation of a solid (MeshPart Mefisto)")
        self.max_length.setEnabled(what == "solid")
        form.addRow("Mesh edge length", self.max_length)
        lay.addWidget(box)

        # every library parameter, from the library's own list, under a collapsed group
        self.advanced_button = QtGui.QToolButton()
        self.advanced_button.setText("Advanced (library parameters)")
        self.advanced_button.setCheckable(True)
        self.advanced_button.setChecked(False)
        self.advanced_button.setToolButtonStyle(QtCore.Qt.ToolButtonTextBesideIcon)
        self.advanced_button.setArrowType(QtCore.Qt.RightArrow)
        self.advanced_button.toggled.connect(self._toggle_advanced)
        lay.addWidget(self.advanced_button)
        self.advanced_box = QtGui.QWidget()
        adv = QtGui.QFormLayout(self.advanced_box)
        self.advanced = {}
        for name, default in sorted(core.load_library().defaults().items()):
            field = ParamField(name, default)
            self.advanced[name] = field
            adv.addRow(name, field.widget)
        defaults = QtGui.QPushButton("Restore defaults")
        defaults.clicked.connect(self.restore_defaults)
        adv.addRow(defaults)
        self.advanced_box.setVisible(False)
        lay.addWidget(self.advanced_box)

        self.progress = QtGui.QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setValue(0)
        self.progress.setFormat("ready")
        lay.addWidget(self.progress)
        self.stop_button = QtGui.QPushButton("Stop")
        self.stop_button.setEnabled(False)
        self.stop_button.clicked.connect(self.cancel)
        lay.addWidget(self.stop_button)
        self.status = QtGui.QLabel("Press OK to run.")
        self.status.setWordWrap(True)
        lay.addWidget(self.status)

        self.results = ResultsWidget()
        self.results.setVisible(False)
        lay.addWidget(self.results, 1)
        return w

    def _toggle_advanced(self, on):
        self.advanced_box.setVisible(on)
        self.advanced_button.setArrowType(QtCore.Qt.DownArrow if on else QtCore.Qt.RightArrow)

    def restore_defaults(self):
        self.max_length.setValue(core.DEFAULT_MAX_LENGTH)
        for field in self.advanced.values():
            field.reset()

    def _load_prefs(self):
        p = App.ParamGet(core.PREF_PATH)
        self.max_length.setValue(p.GetFloat("MaxLength", self.max_length.value()))

    def _save_prefs(self):
        App.ParamGet(core.PREF_PATH).SetFloat("MaxLength", self.max_length.value())

    def params(self):
        """The keyword parameters of core.recognize from the form: the Advanced fields that
        differ from the library's defaults (the others are left to the library)."""
        out = {}
        for name, field in self.advanced.items():
            v = field.value()
            if v != field.default:
                out[name] = v
        return out

    def _set_status(self, text, error=False):
        self.status.setText(text)
        self.status.setStyleSheet("color: #c00000;" if error else "")

    def _set_running(self, running):
        self.stop_button.setEnabled(running)
        self.max_length.setEnabled(not running and not core.is_mesh_object(self.obj))
        self.advanced_box.setEnabled(not running)

    # -- task dialog protocol --------------------------------------------------------

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        """OK starts a run; once the results are in (the table shows them), OK closes."""
        if self.state in (TESSELLATING, RUNNING):
            return False
        if self.state == DONE:
            Gui.Control.closeDialog()
            return True
        self.start()
        return False

    def reject(self):
        """Cancel stops a run (within a second) and closes the dialog."""
        if self.state in (TESSELLATING, RUNNING):
            self.cancel()
            if self.job is not None:
                self.job.wait(1.5)
            self._finish_cancel()
        Gui.Control.closeDialog()
        return True

    # -- the run ---------------------------------------------------------------------

    def start(self):
        """Starts the run (tessellation on timer ticks, then the library in a thread)."""
        self._save_prefs()
        self.last_error = None
        self.result_group = None
        self.cancel_requested_at = None
        self.stopped_after = None
        self._set_running(True)
        self.results.setVisible(False)
        try:
            self._kwargs = self.params()
            core.make_params(**self._kwargs)  # reject bad names early
            if core.is_mesh_object(self.obj):
                self.data = core.mesh_data_from_mesh(self.obj.Mesh)
                self._start_job()
            else:
                shape = core.solid_shape_of(self.obj)
                if shape is None:
                    raise core.InputError("%s holds no solid any more" % self.obj.Label)
                self._gen = core.tessellate_steps(shape, self.max_length.value())
                self.state = TESSELLATING
                self.progress.setFormat("tessellate %p%")
                self._timer.start(0)
        except Exception as e:
            self._fail(e)

    def _start_job(self):
        region = core.region_of(self.data, self.subnames)
        self._region = region
        self.job = core.Job(self.data, core.make_params(region=region, **self._kwargs))
        self.job.start()
        self.state = RUNNING
        self.progress.setValue(0)
        self.progress.setFormat("starting")
        self._set_status("Recognizing features of %d vertices, %d triangles..." % (len(self.data.points), len(self.data.triangles)))
        self._timer.start(POLL_MS)

    def _tick(self):
        t0 = time.monotonic()
        phase = self.state
        try:
            self._tick_work()
        finally:
            dt = time.monotonic() - t0
            if dt > self.longest_tick[0]:
                self.longest_tick = (dt, phase if self.state == phase else "%s -> %s" % (phase, self.state))

    def _tick_work(self):
        try:
            if self.state == TESSELLATING:
                if self.cancel_requested_at is not None:
                    self._finish_cancel()
                    return
                try:
                    done, total = next(self._gen)
                    self.progress.setValue(int(1000 * done / total))
                    self._set_status("Tessellating face %d of %d..." % (done, total))
                except StopIteration as stop:
                    self._timer.stop()
                    self._gen = None
                    self.data = stop.value
                    self._start_job()
            elif self.state == RUNNING:
                job = self.job
                self.progress.setValue(int(1000 * max(0.0, min(1.0, job.fraction))))
                self.progress.setFormat("%s %%p%%" % job.stage)
                if job.done():
                    self._timer.stop()
                    if isinstance(job.error, binding.CancelledError) or (job.error is not None and job.cancelled):
                        self._finish_cancel()
                    elif job.error is not None:
                        self._fail(job.error)
                    else:
                        self._finish(job.report)
        except Exception as e:
            self._fail(e)

    def cancel(self):
        """Stops the run (the Stop button)."""
        if self.state in (TESSELLATING, RUNNING) and self.cancel_requested_at is None:
            self.cancel_requested_at = time.monotonic()
            self._set_status("Stopping...")
            if self.job is not None:
                self.job.cancel()

    def _finish_cancel(self):
        self._timer.stop()
        self._gen = None
        if self.cancel_requested_at is not None:
            self.stopped_after = time.monotonic() - self.cancel_requested_at
        self.state = CANCELLED
        self.progress.setValue(0)
        self.progress.setFormat("cancelled")
        self._set_status("Cancelled; the document is unchanged.")
        self._set_running(False)

    def _fail(self, e):
        self._timer.stop()
        self._gen = None
        self.state = FAILED
        self.last_error = e
        msg = "Shape Terra: %s" % e
        App.Console.PrintError(msg + "\n")
        self._set_status(msg, error=True)
        self.progress.setFormat("failed")
        self._set_running(False)
        # a message box, not modal: the event loop (and the user) carry on
        box = QtGui.QMessageBox(QtGui.QMessageBox.Critical, "Shape Terra", str(e), QtGui.QMessageBox.Ok, Gui.getMainWindow())
        box.setWindowModality(QtCore.Qt.NonModal)
        box.setAttribute(QtCore.Qt.WA_DeleteOnClose, False)
        box.show()
        self.error_box = box

    def _finish(self, report):
        try:
            ml = self.max_length.value() if self.data.facet_faces is not None else None
            self.result_group = core.build_results(self.obj.Document, self.obj, self.data, report, ml, self._region)
        except Exception as e:
            self._fail(e)
            return
        self.state = DONE
        n = len(report.get("features", []))
        self.progress.setValue(1000)
        self.progress.setFormat("done")
        App.Console.PrintMessage("Shape Terra: %d feature(s) found in %s\n" % (n, self.obj.Label))
        self._set_running(False)
        self._set_status("%d feature(s) found. Click a row to select its faces; OK closes the panel." % n)
        self.results.set_group(self.result_group)
        self.results.setVisible(True)
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(self.result_group)


class ParamField:
    """The editor of one library parameter, made from its default's type: a check box for a
    boolean, else a line edit holding the value as text (a list as comma-separated numbers,
    an unset value such as edge_length's as empty: "auto")."""

    def __init__(self, name, default):
        self.name = name
        self.default = default
        if isinstance(default, bool):
            self.widget = QtGui.QCheckBox()
        else:
            self.widget = QtGui.QLineEdit()
            if default is None:
                self.widget.setPlaceholderText("auto")
        self.widget.setObjectName("param_" + name)
        self.widget.setToolTip("%s (library default: %s)" % (name, self.text_of(default) or "auto"))
        self.reset()

    @staticmethod
    def text_of(v):
        if v is None:
            return ""
        if isinstance(v, (list, tuple)):
            return ", ".join(ParamField.text_of(x) for x in v)
        if isinstance(v, float):
            return repr(v)
        return str(v)

    def reset(self):
        if isinstance(self.default, bool):
            self.widget.setChecked(self.default)
        else:
            self.widget.setText(self.text_of(self.default))

    def set(self, value):
        """Sets the field to ``value`` (tests, scripts)."""
        if isinstance(self.default, bool):
            self.widget.setChecked(bool(value))
        else:
            self.widget.setText(self.text_of(value))

    def value(self):
        """The field's value in the type of the default; a text that does not read raises
        core.InputError naming the parameter."""
        if isinstance(self.default, bool):
            return self.widget.isChecked()
        text = self.widget.text().strip()
        d = self.default
        try:
            if d is None:
                return None if text in ("", "auto") else float(text)
            if isinstance(d, str):
                return text
            if isinstance(d, (list, tuple)):
                return [float(x) for x in text.replace(";", ",").split(",") if x.strip()]
            if isinstance(d, int):
                return int(text)
            return float(text)
        except ValueError:
            raise core.InputError("%s: %r is not a valid value (default %s)" % (self.name, text, self.text_of(d) or "auto"))


class ResultsWidget(QtGui.QWidget):
    """The features of a result group as a sortable table with a kind filter; selecting a row
    selects the feature's object, its solid faces and its mesh facets; Export as JSON (the
    library's report-v1 document) or CSV (the rows shown)."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.group = None
        self.report = None
        lay = QtGui.QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        top = QtGui.QHBoxLayout()
        top.addWidget(QtGui.QLabel("Kind:"))
        self.kind_filter = QtGui.QComboBox()
        self.kind_filter.currentIndexChanged.connect(self.apply_filter)
        top.addWidget(self.kind_filter, 1)
        lay.addLayout(top)
        heads = [h for h, _ in core.RESULT_COLUMNS]
        self.table = QtGui.QTableWidget(0, len(heads))
        self.table.setHorizontalHeaderLabels(heads)
        self.table.setEditTriggers(QtGui.QAbstractItemView.NoEditTriggers)
        self.table.setSelectionBehavior(QtGui.QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QtGui.QAbstractItemView.SingleSelection)
        self.table.setSortingEnabled(True)
        self.table.verticalHeader().setVisible(False)
        self.table.setMinimumHeight(180)
        self.table.itemSelectionChanged.connect(self._selection_changed)
        lay.addWidget(self.table, 1)
        buttons = QtGui.QHBoxLayout()
        self.export_json_button = QtGui.QPushButton("Export JSON...")
        self.export_json_button.clicked.connect(self._export_json)
        self.export_csv_button = QtGui.QPushButton("Export CSV...")
        self.export_csv_button.clicked.connect(self._export_csv)
        buttons.addWidget(self.export_json_button)
        buttons.addWidget(self.export_csv_button)
        lay.addLayout(buttons)

    def set_group(self, group):
        """Fills the table from ``group`` (a result group of core.build_results)."""
        self.group = group
        self.report = core.report_of(group)
        feats = self.report.get("features", [])
        self.table.setSortingEnabled(False)
        self.table.clearContents()
        self.table.setRowCount(len(feats))
        for r, f in enumerate(feats):
            for c, (_, get) in enumerate(core.RESULT_COLUMNS):
                v = get(f)
                item = QtGui.QTableWidgetItem()
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    item.setData(QtCore.Qt.DisplayRole, round(v, 4) if isinstance(v, float) else v)
                else:
                    item.setText(str(v))
                if c == 0:
                    item.setData(QtCore.Qt.UserRole, int(f.get("id", r)))
                if c == 1:  # the kind in the feature's colour, as on the mesh
                    item.setForeground(QtGui.QBrush(QtGui.QColor.fromRgbF(*core.feature_color(r))))
                self.table.setItem(r, c, item)
        self.table.setSortingEnabled(True)
        self.table.resizeColumnsToContents()
        self.kind_filter.blockSignals(True)
        self.kind_filter.clear()
        self.kind_filter.addItem("All kinds", "")
        for k in sorted({f.get("kind", "") for f in feats}):
            self.kind_filter.addItem(k, k)
        self.kind_filter.blockSignals(False)
        self.apply_filter()

    def row_ids(self, visible_only=True):
        """Feature ids of the rows, in the table's order (sorted as shown)."""
        out = []
        for r in range(self.table.rowCount()):
            if visible_only and self.table.isRowHidden(r):
                continue
            out.append(self.table.item(r, 0).data(QtCore.Qt.UserRole))
        return out

    def row_of(self, fid):
        for r in range(self.table.rowCount()):
            if self.table.item(r, 0).data(QtCore.Qt.UserRole) == fid:
                return r
        return None

    def apply_filter(self, *_):
        kind = self.kind_filter.currentData() if self.kind_filter.count() else ""
        for r in range(self.table.rowCount()):
            self.table.setRowHidden(r, bool(kind) and self.table.item(r, 1).text() != kind)

    def select_feature(self, fid):
        """Selects the row of feature ``fid`` (as a click does)."""
        r = self.row_of(fid)
        if r is not None:
            self.table.selectRow(r)

    def selected_id(self):
        rows = {i.row() for i in self.table.selectedItems()}
        if not rows:
            return None
        return self.table.item(min(rows), 0).data(QtCore.Qt.UserRole)

    def _selection_changed(self):
        if self.group is None:
            return
        fid = self.selected_id()
        try:
            core.select_feature(self.group, core.feature_objects(self.group).get(fid) if fid is not None else None)
        except Exception as e:  # a deleted group or object: a message, not a crash
            App.Console.PrintError("Shape Terra: cannot select feature %s: %s\n" % (fid, e))

    def _ask_path(self, title, suffix, filt):
        base = self.group.Label.replace("/", "_") if self.group is not None else "features"
        path, _ = QtGui.QFileDialog.getSaveFileName(self, title, base + suffix, filt)
        return path

    def _export_json(self):
        path = self._ask_path("Export the report (JSON)", ".json", "JSON (*.json);;All files (*)")
        if path:
            self._export(core.export_json, path)

    def _export_csv(self):
        path = self._ask_path("Export the features (CSV)", ".csv", "CSV (*.csv);;All files (*)")
        if path:
            self._export(lambda g, p: core.export_csv(g, p, self.row_ids()), path)

    def _export(self, fn, path):
        try:
            fn(self.group, path)
            App.Console.PrintMessage("Shape Terra: wrote %s\n" % path)
        except Exception as e:
            QtGui.QMessageBox.critical(self, "Shape Terra", "Cannot write %s:\n%s" % (path, e))
