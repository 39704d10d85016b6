"""The task panel of ShapeTerra_Recognize: parameters, progress, cancel.

The GUI never waits on the work: a solid is tessellated one face per timer tick, the library
runs in a worker thread (ctypes releases the GIL), and a QTimer polls its progress every
100 ms. Cancel stops the tessellation at the next face and the library at its next progress
call, which the library promises within a fraction of a second.
"""

import time

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from . import binding, core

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
        self.cancel_requested_at = None
        self.stopped_after = None  # seconds from cancel request to stop, for tests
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

        box = QtGui.QGroupBox("Parameters")
        form = QtGui.QFormLayout(box)
        d = core.load_library().defaults()

        def dspin(lo, hi, step, decimals, value, suffix=""):
            s = QtGui.QDoubleSpinBox()
            s.setRange(lo, hi)
            s.setSingleStep(step)
            s.setDecimals(decimals)
            s.setValue(value)
            if suffix:
                s.setSuffix(suffix)
            return s

        self.max_length = dspin(0.01, 1000.0, 0.5, 3, core.DEFAULT_MAX_LENGTH, " mm")
        self.max_length.setToolTip("Maximum edge length of the tessellation of a solid (MeshPart Mefisto)")
        self.max_length.setEnabled(what == "solid")
        self.eigenpairs = QtGui.QSpinBox()
        self.eigenpairs.setRange(1, 100000)
        self.eigenpairs.setValue(d["eigenpairs"])
        self.eigenpairs.setToolTip("Number of smallest eigenpairs of the heat kernel")
        self.similarity = dspin(0.01, 1.0, 0.05, 3, d["similarity"])
        self.similarity.setToolTip("Similarity of the persistence clustering at which features are reported")
        self.t_min = dspin(1e-6, 1e6, 0.001, 6, d["t_min"])
        self.t_max = dspin(1e-6, 1e6, 0.1, 6, d["t_max"])
        self.t_step = dspin(1e-6, 1e6, 0.001, 6, d["t_step"])
        for s in (self.t_min, self.t_max, self.t_step):
            s.setToolTip("Time range of the retention record, at unit surface area")
        self.mu = dspin(1e-6, 1e6, 0.5, 3, d["mu"])
        self.mu.setToolTip("Threshold mu")
        self.edge_length = dspin(0.0, 1000.0, 0.5, 3, 0.0, " mm")
        self.edge_length.setSpecialValueText("auto")
        self.edge_length.setToolTip("Target edge length of the library's own refinement; auto picks 1/50 of the bounding box diagonal")
        form.addRow("Mesh edge length", self.max_length)
        form.addRow("Eigenpairs", self.eigenpairs)
        form.addRow("Similarity", self.similarity)
        form.addRow("Time min", self.t_min)
        form.addRow("Time max", self.t_max)
        form.addRow("Time step", self.t_step)
        form.addRow("Threshold mu", self.mu)
        form.addRow("Refine edge length", self.edge_length)
        defaults = QtGui.QPushButton("Restore defaults")
        defaults.clicked.connect(self.restore_defaults)
        form.addRow(defaults)
        lay.addWidget(box)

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
        return w

    def restore_defaults(self):
        d = core.load_library().defaults()
        self.max_length.setValue(core.DEFAULT_MAX_LENGTH)
        self.eigenpairs.setValue(d["eigenpairs"])
        self.similarity.setValue(d["similarity"])
        self.t_min.setValue(d["t_min"])
        self.t_max.setValue(d["t_max"])
        self.t_step.setValue(d["t_step"])
        self.mu.setValue(d["mu"])
        self.edge_length.setValue(0.0)

    def _fields(self):
        return {
            "MaxLength": self.max_length, "Eigenpairs": self.eigenpairs, "Similarity": self.similarity,
            "TMin": self.t_min, "TMax": self.t_max, "TStep": self.t_step, "Mu": self.mu,
            "EdgeLength": self.edge_length,
        }

    def _load_prefs(self):
        p = App.ParamGet(core.PREF_PATH)
        for name, w in self._fields().items():
            if isinstance(w, QtGui.QSpinBox):
                w.setValue(p.GetInt(name, w.value()))
            else:
                w.setValue(p.GetFloat(name, w.value()))

    def _save_prefs(self):
        p = App.ParamGet(core.PREF_PATH)
        for name, w in self._fields().items():
            if isinstance(w, QtGui.QSpinBox):
                p.SetInt(name, w.value())
            else:
                p.SetFloat(name, w.value())

    def params(self):
        """The keyword parameters of core.recognize from the form."""
        el = self.edge_length.value()
        return dict(
            eigenpairs=self.eigenpairs.value(), similarity=self.similarity.value(), t_min=self.t_min.value(),
            t_max=self.t_max.value(), t_step=self.t_step.value(), mu=self.mu.value(),
            edge_length=el if el > 0 else None,
        )

    def _set_status(self, text, error=False):
        self.status.setText(text)
        self.status.setStyleSheet("color: #c00000;" if error else "")

    def _set_running(self, running):
        self.stop_button.setEnabled(running)
        for w in self._fields().values():
            w.setEnabled(not running and (w is not self.max_length or not core.is_mesh_object(self.obj)))

    # -- task dialog protocol --------------------------------------------------------

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        """OK starts a run; the dialog closes by itself when the results are in."""
        if self.state in (TESSELLATING, RUNNING):
            return False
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
        self._set_status("%d feature(s) found." % n)
        App.Console.PrintMessage("Shape Terra: %d feature(s) found in %s\n" % (n, self.obj.Label))
        self._set_running(False)
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(self.result_group)
        Gui.Control.closeDialog()
