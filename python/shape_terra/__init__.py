"""Shape Terra: mechanical feature recognition (protrusions, pockets) on triangle meshes.

The Python face of the Rust library (``libshape_terra.so``, bundled in the wheel), through the
library's C ABI (:mod:`shape_terra.binding`, the same binding the FreeCAD add-on uses)::

    import shape_terra
    report = shape_terra.recognize_file("part.stl", skip_heat=True)
    for f in report["features"]:
        print(f["kind"], f["through"], f["height"], f["cross_section"]["shape"])

    report = shape_terra.recognize_arrays(points, triangles)   # NumPy (n, 3) arrays or sequences

Both return the report (report-v1, ``shared/spec/report-v1.md``) as a ``dict``. Its optional
machining fields read through :func:`feature_class`, :func:`open_ends` and :func:`hole` (None
where the report lacks them), and :func:`class_text` puts them in words (``"hole
(counterbore)"``, the kind when there is no class). The keyword
parameters are the library's own, by the names ``shape-terra params`` prints (``eigenpairs``,
``similarity``, ``skip_heat``, ``method``, ...; :func:`defaults` lists them with their defaults);
an unknown name or a value out of range raises :class:`ShapeTerraError` with the library's
message. A batch over many files on a Dask cluster is :func:`shape_terra.dask.batch`.

Importing this package loads nothing: the library is opened on first use (see
:func:`shape_terra.binding.find_library` for where it is looked for: ``SHAPE_TERRA_LIB``, then
the copy bundled with the package).
"""

from .binding import (  # noqa: F401  (re-exported)
    CancelledError,
    Library,
    LibraryNotFoundError,
    Params,
    ShapeTerraError,
    class_text,
    feature_class,
    hole,
    load,
    open_ends,
)

__version__ = "0.1.0"

__all__ = [
    "recognize_file",
    "recognize_arrays",
    "defaults",
    "library_version",
    "Params",
    "Library",
    "load",
    "ShapeTerraError",
    "CancelledError",
    "LibraryNotFoundError",
    "feature_class",
    "open_ends",
    "hole",
    "class_text",
]


def recognize_file(path, *, region=None, progress=None, cancel=None, **params) -> dict:
    """Reads the mesh in ``path`` (STL, PLY, OBJ, OFF, Nastran ``.dat``/``.nas``/``.bdf``;
    the reader is chosen by content) and recognizes its features: the report-v1 ``dict``.

    ``params``: library parameters by name (``None`` keeps a default). ``region``: the vertex
    indices to analyse (``None``: all). ``progress(stage, fraction)`` is called as the run goes
    and returns a false value to stop; ``cancel`` is a ``threading.Event`` that stops it when
    set; either raises :class:`CancelledError`. Failures raise :class:`ShapeTerraError` with the
    library's message (naming the file and the line or byte for a file that does not read).
    """
    return load().recognize_file(str(path), Params(region=region, **params), progress, cancel)


def recognize_arrays(points, triangles, *, region=None, progress=None, cancel=None, **params) -> dict:
    """Recognizes the features of the mesh given by ``points`` (the vertex positions: an (n, 3)
    array or a sequence of triples, or flat x0, y0, z0, x1, ...) and ``triangles`` (zero-based
    vertex indices, an (m, 3) array, triples or flat), counter-clockwise seen from outside.
    Returns the report-v1 ``dict``; the other arguments are those of :func:`recognize_file`."""
    return load().recognize_arrays(points, triangles, Params(region=region, **params), progress, cancel)


def defaults() -> dict:
    """Every library parameter with its default (what ``shape-terra params`` prints)."""
    return load().defaults()


def library_version() -> str:
    """The version of the loaded library."""
    return load().version()
