"""ctypes binding of the Shape Terra C ABI (``include/shape_terra.h``).

The one binding of the library: the Python package (``import shape_terra``) is built on it, and
the FreeCAD add-on imports it from that package (``freecad_addon/shape_terra`` is a link to
``python/shape_terra``). It imports nothing from FreeCAD and needs nothing beyond the standard
library (NumPy arrays are taken when NumPy is there), so it works from any Python 3: plain
pytest, a script, a Dask worker, FreeCAD's own interpreter. It turns the C ABI into:

* :func:`find_library` / :func:`load`: locate and open ``libshape_terra.so``;
* :class:`Params`: the recognition parameters by name, sent to the library as JSON
  (``st_params_set_json``); names, checks and defaults are the library's own;
* :meth:`Library.recognize`: positions and triangles in, the report-v1 document (a ``dict``)
  out, with a progress callback that may cancel;
* the pieces of a batch (:meth:`Library.list_inputs`, :meth:`Library.recognize_part`,
  :meth:`Library.open_index`): the file selection, part rows and index writer of ``shape-terra
  batch`` itself, for batches run elsewhere (``shape_terra.dask``).

Every failure of the library surfaces as a :class:`ShapeTerraError` carrying the status name
and the message of ``st_last_error()``; a cancelled run raises :class:`CancelledError`.
"""

import array
import ctypes
import json
import os
import sys
import threading
from typing import Callable, Optional, Sequence

#: Environment variable naming the shared library; it wins over every other setting.
ENV_VAR = "SHAPE_TERRA_LIB"

#: File name of the library on this platform.
LIB_NAME = {"win32": "shape_terra.dll", "darwin": "libshape_terra.dylib"}.get(
    sys.platform, "libshape_terra.so"
)

#: Folder next to this file holding the bundled library: the wheel's copy (``pip install``) or
#: the one the add-on's ``install.py`` places there.
BUNDLED_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib")

# st_status values, in the order of include/shape_terra.h.
STATUS_NAMES = {
    0: "ST_OK",
    1: "ST_ERR_INVALID_ARGUMENT",
    2: "ST_ERR_IO",
    3: "ST_ERR_PARSE",
    4: "ST_ERR_INVALID_MESH",
    5: "ST_ERR_NUMERICAL",
    6: "ST_ERR_CANCELLED",
    7: "ST_ERR_INTERNAL",
}
ST_OK = 0
ST_CANCELLED = 6

#: The C callback type: int (*)(void *user, const char *stage, double fraction).
PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double)


class ShapeTerraError(Exception):
    """A failure reported by the library (or by the binding before calling it).

    ``status`` is the numeric ``st_status`` (or ``None`` when the library was never called),
    ``status_name`` its name, ``message`` the text of ``st_last_error()``.
    """

    def __init__(self, message, status=None):
        self.status = status
        self.status_name = STATUS_NAMES.get(status, "ST_UNKNOWN_%s" % status) if status is not None else None
        self.message = message
        super().__init__(message if status is None else "%s (%s)" % (message, self.status_name))


class CancelledError(ShapeTerraError):
    """The progress callback asked the run to stop."""


class LibraryNotFoundError(ShapeTerraError):
    """No usable ``libshape_terra`` was found; the message lists every place tried."""


def candidate_paths(preference: Optional[str] = None):
    """Where the library is looked for, in order, as ``(origin, path)`` pairs.

    1. the environment variable ``SHAPE_TERRA_LIB``;
    2. ``preference``: the path stored in FreeCAD's preferences (the FreeCAD layer reads it and
       passes it in, so this module stays free of FreeCAD);
    3. the copy in ``lib/`` next to this file: bundled by ``pip install``, or placed by the
       add-on's ``install.py``.
    """
    out = []
    env = os.environ.get(ENV_VAR)
    if env:
        out.append(("environment variable %s" % ENV_VAR, env))
    if preference:
        out.append(("preference setting", preference))
    out.append(("copy bundled with the package", os.path.join(BUNDLED_DIR, LIB_NAME)))
    return out


def find_library(preference: Optional[str] = None) -> str:
    """The path of the first existing candidate of :func:`candidate_paths`.

    A candidate that is set but missing is an error rather than silently skipped, when it is
    the environment variable: a user who sets it means it.
    """
    tried = []
    for origin, path in candidate_paths(preference):
        path = os.path.expanduser(path)
        if os.path.isdir(path):
            path = os.path.join(path, LIB_NAME)
        if os.path.isfile(path):
            return path
        tried.append("%s: %s" % (origin, path))
        if origin.startswith("environment"):
            raise LibraryNotFoundError(
                "%s is set to %r, but no such file exists" % (ENV_VAR, os.environ.get(ENV_VAR))
            )
    raise LibraryNotFoundError(
        "the Shape Terra library (%s) was not found; tried %s. Build it with "
        "`cargo build --release` and set %s or the add-on preference, run the add-on's install.py, "
        "or `pip install ./python`"
        % (LIB_NAME, "; ".join(tried), ENV_VAR)
    )


class Params:
    """Recognition parameters by name: the names of the report's ``params`` object (see
    :meth:`Library.defaults` for every one with its default). A name left out, or given as
    ``None``, keeps the library's default; the library checks names and values, and refuses an
    unknown name or a value out of range with a message naming it. ``region``: the vertex
    indices to analyse (a face selection), ``None`` for all.
    """

    def __init__(self, region: Optional[Sequence[int]] = None, **values):
        self.region = region
        self.values = {k: v for k, v in values.items() if v is not None}

    def __repr__(self):
        return "Params(%s)" % ", ".join("%s=%r" % kv for kv in sorted(self.values.items()))


def defaults(preference: Optional[str] = None) -> dict:
    """Every library parameter with its default, read from the library (``st_params_json``)."""
    return load(preference).defaults()


class Library:
    """An opened ``libshape_terra``. Thread-safe: every call creates and frees its own handles."""

    def __init__(self, path: str):
        self.path = path
        try:
            self._lib = ctypes.CDLL(path)
        except OSError as e:
            raise LibraryNotFoundError("cannot load the Shape Terra library %s: %s" % (path, e))
        self._declare()

    def _declare(self):
        L = self._lib
        c_p = ctypes.c_void_p
        pp = ctypes.POINTER(ctypes.c_void_p)

        def fn(name, restype, *argtypes, optional=False):
            try:
                f = getattr(L, name)
            except AttributeError:
                if optional:
                    return None
                raise LibraryNotFoundError(
                    "%s does not export %s: it is not a Shape Terra library with the C ABI "
                    "(rebuild with `cargo build --release`)" % (self.path, name)
                )
            f.restype = restype
            f.argtypes = list(argtypes)
            return f

        self.st_version = fn("st_version", ctypes.c_char_p)
        self.st_last_error = fn("st_last_error", ctypes.c_char_p)
        self.st_mesh_read = fn("st_mesh_read", ctypes.c_int, ctypes.c_char_p, pp)
        self.st_mesh_from_arrays = fn(
            "st_mesh_from_arrays",
            ctypes.c_int,
            ctypes.POINTER(ctypes.c_double),
            ctypes.c_size_t,
            ctypes.POINTER(ctypes.c_uint32),
            ctypes.c_size_t,
            pp,
        )
        self.st_mesh_free = fn("st_mesh_free", None, c_p)
        self.st_params_default = fn("st_params_default", c_p)
        self.st_params_free = fn("st_params_free", None, c_p)
        self.st_params_set_json = fn("st_params_set_json", ctypes.c_int, c_p, ctypes.c_char_p)
        self.st_params_json = fn("st_params_json", ctypes.c_char_p, c_p)
        self.st_params_set_region = fn(
            "st_params_set_region", ctypes.c_int, c_p, ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t
        )
        self.st_recognize = fn("st_recognize", ctypes.c_int, c_p, c_p, PROGRESS_FN, c_p, pp)
        self.st_report_json = fn("st_report_json", ctypes.c_char_p, c_p)
        self.st_report_free = fn("st_report_free", None, c_p)
        # The batch's pieces (index-v1); optional so that recognition works with a library that
        # predates them (an error then names what is missing when they are used).
        cpp = ctypes.POINTER(ctypes.c_char_p)
        size = ctypes.c_size_t
        self.st_inputs_list = fn("st_inputs_list", ctypes.c_int, cpp, size, pp, optional=True)
        self.st_inputs_count = fn("st_inputs_count", size, c_p, optional=True)
        self.st_inputs_file = fn("st_inputs_file", ctypes.c_char_p, c_p, size, optional=True)
        self.st_inputs_path = fn("st_inputs_path", ctypes.c_char_p, c_p, size, optional=True)
        self.st_inputs_warning_count = fn("st_inputs_warning_count", size, c_p, optional=True)
        self.st_inputs_warning = fn("st_inputs_warning", ctypes.c_char_p, c_p, size, optional=True)
        self.st_inputs_free = fn("st_inputs_free", None, c_p, optional=True)
        self.st_part_recognize = fn(
            "st_part_recognize", ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, c_p, pp,
            optional=True,
        )
        self.st_part_json = fn("st_part_json", ctypes.c_char_p, c_p, optional=True)
        self.st_part_free = fn("st_part_free", None, c_p, optional=True)
        self.st_index_open = fn("st_index_open", ctypes.c_int, ctypes.c_char_p, pp, optional=True)
        self.st_index_contains = fn(
            "st_index_contains", ctypes.c_int, c_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_bool), optional=True
        )
        self.st_index_insert_part = fn(
            "st_index_insert_part", ctypes.c_int, c_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_bool), optional=True
        )
        self.st_index_delete_errors = fn(
            "st_index_delete_errors", ctypes.c_int, c_p, ctypes.POINTER(size), optional=True
        )
        self.st_index_params_differ = fn(
            "st_index_params_differ", ctypes.c_int, c_p, c_p, ctypes.POINTER(ctypes.c_bool), optional=True
        )
        self.st_index_free = fn("st_index_free", None, c_p, optional=True)

    # -- helpers -------------------------------------------------------------------------

    def last_error(self) -> str:
        """``st_last_error()`` of the calling thread, decoded (empty when there is none)."""
        msg = self.st_last_error()
        return msg.decode("utf-8", "replace") if msg else ""

    def _check(self, status: int, what: str):
        if status == ST_OK:
            return
        msg = self.last_error() or "%s failed" % what
        if status == ST_CANCELLED:
            raise CancelledError(msg, status)
        raise ShapeTerraError(msg, status)

    def version(self) -> str:
        """The library's version string."""
        return self.st_version().decode("utf-8", "replace")

    # -- meshes --------------------------------------------------------------------------

    def mesh_read(self, path: str) -> "MeshHandle":
        """Reads a mesh file (STL, PLY, OBJ, OFF, Nastran .dat)."""
        out = ctypes.c_void_p()
        status = self.st_mesh_read(os.fsencode(path), ctypes.byref(out))
        self._check(status, "reading %s" % path)
        return MeshHandle(self, out)

    def mesh_from_arrays(self, xyz, triangles) -> "MeshHandle":
        """A mesh from arrays: ``xyz`` the vertex positions and ``triangles`` the zero-based
        vertex indices of each triangle, either flat (x0, y0, z0, x1, ... and a0, b0, c0, a1,
        ...) or one row of 3 per vertex / triangle (sequences of triples or NumPy arrays of
        shape (n, 3)). The arrays are copied by the library."""
        xs = _flat_array(xyz, "xyz", "d")
        ts = _flat_array(triangles, "triangles", "I")
        px = _pointer(xs, ctypes.c_double)
        pt = _pointer(ts, ctypes.c_uint32)
        out = ctypes.c_void_p()
        status = self.st_mesh_from_arrays(px, len(xs) // 3, pt, len(ts) // 3, ctypes.byref(out))
        self._check(status, "building the mesh")
        return MeshHandle(self, out)

    # -- parameters ----------------------------------------------------------------------

    def defaults(self) -> dict:
        """Every parameter with its default, as the library reports it (``st_params_json`` of
        ``st_params_default()``), without ``region_vertices``."""
        if getattr(self, "_defaults", None) is None:
            h = self.st_params_default()
            if not h:
                raise ShapeTerraError(self.last_error() or "st_params_default returned NULL")
            try:
                d = json.loads(self.st_params_json(h).decode("utf-8"))
            finally:
                self.st_params_free(h)
            d.pop("region_vertices", None)
            self._defaults = d
        return dict(self._defaults)

    def param_names(self):
        """The names of every library parameter, sorted."""
        return sorted(self.defaults())

    def _make_params(self, params: Params):
        h = self.st_params_default()
        if not h:
            raise ShapeTerraError(self.last_error() or "st_params_default returned NULL")
        try:
            if params.values:
                try:
                    text = json.dumps(params.values, allow_nan=False)
                except (TypeError, ValueError) as e:
                    raise ShapeTerraError("parameters cannot be sent to the library: %s" % e)
                self._check(self.st_params_set_json(h, text.encode("utf-8")), "setting the parameters")
            if params.region is not None:
                reg = array.array("I" if array.array("I").itemsize == 4 else "L", params.region)
                buf = (ctypes.c_uint32 * len(reg)).from_buffer(reg) if len(reg) else None
                self._check(
                    self.st_params_set_region(h, ctypes.cast(buf, ctypes.POINTER(ctypes.c_uint32)), len(reg)),
                    "setting the region",
                )
        except BaseException:
            self.st_params_free(h)
            raise
        return h

    # -- recognition ---------------------------------------------------------------------

    def recognize(
        self,
        mesh: "MeshHandle",
        params: Optional[Params] = None,
        progress: Optional[Callable[[str, float], bool]] = None,
        cancel: Optional[threading.Event] = None,
    ) -> dict:
        """Runs the recognition and returns the report-v1 document as a ``dict``.

        ``progress(stage, fraction)`` is called from the library (in the calling thread) and
        returns a false value to stop; ``cancel`` is an event whose setting stops the run too.
        Either way the run ends with :class:`CancelledError`. An exception raised by
        ``progress`` stops the run and is re-raised here.
        """
        if mesh is None or not mesh._h:
            raise ShapeTerraError("recognize needs a mesh (got none, or one already freed)")
        raised = []

        def cb(_user, stage, fraction):
            try:
                if cancel is not None and cancel.is_set():
                    return 1
                if progress is not None:
                    go_on = progress(stage.decode("utf-8", "replace") if stage else "", float(fraction))
                    if go_on is not None and not go_on:
                        return 1
                return 0
            except BaseException as e:  # never let an exception unwind into Rust
                raised.append(e)
                return 1

        c_cb = PROGRESS_FN(cb)
        ph = self._make_params(params or Params())
        out = ctypes.c_void_p()
        try:
            status = self.st_recognize(mesh._h, ph, c_cb, None, ctypes.byref(out))
            if raised:
                if out:
                    self.st_report_free(out)
                raise raised[0]
            self._check(status, "recognition")
            try:
                text = self.st_report_json(out)
                if text is None:
                    raise ShapeTerraError(self.last_error() or "st_report_json returned NULL")
                return json.loads(text.decode("utf-8"))
            finally:
                self.st_report_free(out)
        finally:
            self.st_params_free(ph)

    def recognize_arrays(self, xyz, triangles, params=None, progress=None, cancel=None) -> dict:
        """:meth:`mesh_from_arrays` then :meth:`recognize`, freeing the mesh afterwards."""
        with self.mesh_from_arrays(xyz, triangles) as m:
            return self.recognize(m, params, progress, cancel)

    def recognize_file(self, path, params=None, progress=None, cancel=None) -> dict:
        """:meth:`mesh_read` then :meth:`recognize`, freeing the mesh afterwards."""
        with self.mesh_read(path) as m:
            return self.recognize(m, params, progress, cancel)


    # -- batches (index-v1) -----------------------------------------------------------

    def _need(self, name):
        f = getattr(self, name)
        if f is None:
            raise ShapeTerraError(
                "%s does not export %s: rebuild the library (`cargo build --release`) or "
                "reinstall the package" % (self.path, name)
            )
        return f

    def list_inputs(self, paths):
        """The mesh files that ``paths`` name, as ``shape-terra batch PATH...`` selects them
        (folders searched recursively in name order for the mesh extensions, files taken
        whatever their name, glob patterns expanded). Returns ``(inputs, warnings)``: a list of
        ``(file, path)`` pairs, ``file`` to open and ``path`` as the index records it, and the
        warnings (patterns that matched nothing)."""
        if isinstance(paths, (str, bytes, os.PathLike)):
            paths = [paths]
        enc = [os.fsencode(p) for p in paths]
        arr = (ctypes.c_char_p * len(enc))(*enc)
        out = ctypes.c_void_p()
        self._check(self._need("st_inputs_list")(arr, len(enc), ctypes.byref(out)), "listing the inputs")
        h = out
        try:
            n = self.st_inputs_count(h)
            inputs = [
                (os.fsdecode(self.st_inputs_file(h, k)), self.st_inputs_path(h, k).decode("utf-8", "replace"))
                for k in range(n)
            ]
            warnings = [
                self.st_inputs_warning(h, k).decode("utf-8", "replace") for k in range(self.st_inputs_warning_count(h))
            ]
        finally:
            self.st_inputs_free(h)
        return inputs, warnings

    def recognize_part(self, file, path, sha256=None, params=None) -> str:
        """One part of a batch recognized as ``shape-terra batch`` does it: the part's row of
        the index as JSON text (``path``, ``sha256``, ``seconds``, ``status``, ``error``,
        ``report``). A file that cannot be read or analysed gives a row with its error, not an
        exception; :class:`ShapeTerraError` is raised only when the file cannot be opened to be
        hashed (``sha256`` not given) or for bad arguments."""
        ph = self._make_params(params or Params())
        out = ctypes.c_void_p()
        try:
            status = self._need("st_part_recognize")(
                os.fsencode(file),
                str(path).encode("utf-8"),
                sha256.encode("ascii") if sha256 else None,
                ph,
                ctypes.byref(out),
            )
            self._check(status, "recognizing %s" % file)
            try:
                return self.st_part_json(out).decode("utf-8")
            finally:
                self.st_part_free(out)
        finally:
            self.st_params_free(ph)

    def open_index(self, db) -> "Index":
        """The feature index (SQLite, index-v1) ``db`` open for writing, created if missing, as
        ``shape-terra batch --db`` opens it."""
        out = ctypes.c_void_p()
        self._check(self._need("st_index_open")(os.fsencode(db), ctypes.byref(out)), "opening %s" % db)
        return Index(self, out)


class _Owned:
    """A library object owned by Python: freed once, by :meth:`close`, ``with`` or garbage
    collection. Subclasses name the library's free function in ``_FREE``."""

    _FREE = ""

    def __init__(self, lib: "Library", handle: ctypes.c_void_p):
        self._lib = lib
        self._h = handle

    def close(self):
        """Frees the object (idempotent)."""
        if self._h:
            getattr(self._lib, self._FREE)(self._h)
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


class Index(_Owned):
    """An index-v1 database open for writing, with the writer of ``shape-terra batch``. Close it
    with :meth:`close` or ``with``."""

    _FREE = "st_index_free"

    def _handle(self):
        if not self._h:
            raise ShapeTerraError("the index is closed")
        return self._h

    def contains(self, sha256: str) -> bool:
        """Whether a part with these bytes (hex SHA-256) is indexed."""
        found = ctypes.c_bool()
        st = self._lib.st_index_contains(self._handle(), sha256.encode("ascii"), ctypes.byref(found))
        self._lib._check(st, "reading the index")
        return bool(found.value)

    def insert_part(self, part_json: str) -> bool:
        """Writes a part row (as :meth:`Library.recognize_part` gives it) with its features in
        one transaction; False when a part with the same bytes was indexed already."""
        done = ctypes.c_bool()
        st = self._lib.st_index_insert_part(self._handle(), part_json.encode("utf-8"), ctypes.byref(done))
        self._lib._check(st, "writing the index")
        return bool(done.value)

    def params_differ(self, params=None) -> bool:
        """Whether the parts indexed before were recognized with other parameters than
        ``params`` (a :class:`Params`; threads and region aside): a run skips them all the
        same, and ``shape-terra batch`` warns."""
        ph = self._lib._make_params(params or Params())
        try:
            out = ctypes.c_bool()
            st = self._lib.st_index_params_differ(self._handle(), ph, ctypes.byref(out))
            self._lib._check(st, "reading the index")
            return bool(out.value)
        finally:
            self._lib.st_params_free(ph)

    def delete_errors(self) -> int:
        """Deletes the parts recorded as failed (so that a run retries them); how many."""
        n = ctypes.c_size_t()
        self._lib._check(self._lib.st_index_delete_errors(self._handle(), ctypes.byref(n)), "writing the index")
        return n.value



# -- report-v1's machining fields ----------------------------------------------------------
#
# Optional in report-v1 ("Machining class, surfaces and base"): a report that does not give
# them reads as None here, so a caller never needs to know which version of the library wrote
# the report.


def feature_class(feature: dict) -> Optional[str]:
    """What a machinist or a CAM system calls the feature (report-v1 ``class``: ``"hole"``,
    ``"slot"``, ``"boss"``, ...), or None when the report does not say."""
    return feature.get("class")


def open_ends(feature: dict) -> Optional[int]:
    """For slots and steps: how many ends of the feature's length break out through the stock
    (2 through, 1 or 0 blind), or None when the report does not say."""
    n = feature.get("open_ends")
    return None if n is None else int(n)


def hole(feature: dict) -> Optional[dict]:
    """A hole's machining measures (report-v1 ``hole``: ``type``, ``diameter`` and ``depth``
    in the report's units, ``bottom``, and where they apply ``tip_angle_deg``,
    ``counterbore``, ``countersink``, ``standard``), or None for a feature that is no hole."""
    return feature.get("hole")


def class_text(feature: dict) -> str:
    """The feature's class in words for a table: with a hole's type (``"hole
    (counterbore)"``) or a slot's or step's open ends (``"slot (2 open ends)"``); the kind
    (``"pocket"``) when the report gives no class."""
    c = feature_class(feature)
    if c is None:
        return feature.get("kind", "")
    h = hole(feature)
    if h is not None and h.get("type"):
        return "%s (%s)" % (c, h["type"])
    n = open_ends(feature)
    if n is not None:
        return "%s (%d open end%s)" % (c, n, "" if n == 1 else "s")
    return c


def _flat_array(values, name, code):
    """``values`` (flat, rows of 3, or a NumPy array) as a flat C array of doubles (``code``
    "d") or of uint32 (``code`` "I"): a contiguous NumPy array when NumPy is there, else an
    ``array.array``. Checks the length, and for indices the range, naming ``name``."""
    np = None
    if hasattr(values, "__array__") or type(values).__module__.startswith("numpy"):
        import numpy as np  # only when given NumPy data
    if np is not None:
        a = np.asarray(values)
        if (a.ndim == 2 and a.shape[1] != 3) or a.ndim not in (1, 2):
            raise ShapeTerraError("%s must be flat or of shape (n, 3), got shape %s" % (name, a.shape))
        a = a.reshape(-1)
        if code == "I":
            if a.size and a.dtype.kind not in "iu":
                raise ShapeTerraError("%s must hold integers, got %s" % (name, a.dtype))
            if a.size and (a.min() < 0 or a.max() > 0xFFFFFFFF):
                raise ShapeTerraError("%s must be non-negative 32-bit integers" % name)
            a = np.ascontiguousarray(a, dtype=np.uint32)
        else:
            a = np.ascontiguousarray(a, dtype=np.float64)
    else:
        seq = list(values)
        if seq and isinstance(seq[0], (list, tuple)):
            if any(len(r) != 3 for r in seq):
                raise ShapeTerraError("%s: every row must hold 3 numbers" % name)
            seq = [c for r in seq for c in r]
        try:
            a = array.array(code if code == "d" or array.array("I").itemsize == 4 else "L", seq)
        except (OverflowError, TypeError) as e:
            what = "non-negative 32-bit integers" if code == "I" else "numbers"
            raise ShapeTerraError("%s must hold %s: %s" % (name, what, e))
    if len(a) % 3:
        raise ShapeTerraError("%s must hold multiples of 3 numbers (got %d)" % (name, len(a)))
    return a


def _pointer(a, ctype):
    """A ctypes pointer to the data of a flat array from :func:`_flat_array` (NULL when empty).
    The array must outlive the call that uses the pointer."""
    if not len(a):
        return ctypes.POINTER(ctype)()
    if isinstance(a, array.array):
        return ctypes.cast((ctype * len(a)).from_buffer(a), ctypes.POINTER(ctype))
    return a.ctypes.data_as(ctypes.POINTER(ctype))


class MeshHandle(_Owned):
    """An ``st_mesh`` owned by Python; freed by :meth:`close`, ``with`` or garbage collection."""

    _FREE = "st_mesh_free"


_loaded = {}
_lock = threading.Lock()


def load(preference: Optional[str] = None) -> Library:
    """The library found by :func:`find_library`, opened once per path."""
    path = os.path.realpath(find_library(preference))
    with _lock:
        if path not in _loaded:
            _loaded[path] = Library(path)
        return _loaded[path]
