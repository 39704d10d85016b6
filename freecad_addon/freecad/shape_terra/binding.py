"""ctypes binding of the Shape Terra C ABI (``include/shape_terra.h``).

This module imports nothing from FreeCAD, so it works from any Python 3 (plain pytest, a
script, FreeCAD's own interpreter). It turns the C ABI into three things:

* :func:`find_library` / :func:`load`: locate and open ``libshape_terra.so``;
* :class:`Params`: the recognition parameters by name, sent to the library as JSON
  (``st_params_set_json``); names, checks and defaults are the library's own;
* :meth:`Library.recognize`: positions and triangles in, the report-v1 document (a ``dict``)
  out, with a progress callback that may cancel.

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

#: Folder next to this file where ``install.py`` copies the built library.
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
    3. the copy that ``install.py`` placed in ``lib/`` next to this file.
    """
    out = []
    env = os.environ.get(ENV_VAR)
    if env:
        out.append(("environment variable %s" % ENV_VAR, env))
    if preference:
        out.append(("preference setting", preference))
    out.append(("copy next to the add-on", os.path.join(BUNDLED_DIR, LIB_NAME)))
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
        "`cargo build --release` and set %s, the add-on preference, or run install.py"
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

    def mesh_from_arrays(self, xyz: Sequence[float], triangles: Sequence[int]) -> "MeshHandle":
        """A mesh from flat sequences: ``xyz`` = x0, y0, z0, x1, ...; ``triangles`` = a0, b0,
        c0, a1, ... (zero-based vertex indices)."""
        if len(xyz) % 3 or len(triangles) % 3:
            raise ShapeTerraError(
                "xyz and triangles must hold multiples of 3 numbers (got %d and %d)" % (len(xyz), len(triangles))
            )
        xs = array.array("d", xyz)
        try:
            ts = array.array("I" if array.array("I").itemsize == 4 else "L", triangles)
        except OverflowError as e:
            raise ShapeTerraError("triangle indices must be non-negative 32-bit integers: %s" % e)
        px = (ctypes.c_double * len(xs)).from_buffer(xs) if len(xs) else None
        pt = (ctypes.c_uint32 * len(ts)).from_buffer(ts) if len(ts) else None
        out = ctypes.c_void_p()
        status = self.st_mesh_from_arrays(
            ctypes.cast(px, ctypes.POINTER(ctypes.c_double)),
            len(xs) // 3,
            ctypes.cast(pt, ctypes.POINTER(ctypes.c_uint32)),
            len(ts) // 3,
            ctypes.byref(out),
        )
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


class MeshHandle:
    """An ``st_mesh`` owned by Python; freed by :meth:`close`, ``with`` or garbage collection."""

    def __init__(self, lib: Library, handle: ctypes.c_void_p):
        self._lib = lib
        self._h = handle

    def close(self):
        """Frees the mesh (idempotent)."""
        if self._h:
            self._lib.st_mesh_free(self._h)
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


_loaded = {}
_lock = threading.Lock()


def load(preference: Optional[str] = None) -> Library:
    """The library found by :func:`find_library`, opened once per path."""
    path = os.path.realpath(find_library(preference))
    with _lock:
        if path not in _loaded:
            _loaded[path] = Library(path)
        return _loaded[path]
