"""Shape Terra for FreeCAD: recognizes the protrusions and pockets of a part or a mesh.

This package is imported by FreeCAD at start-up, headless or not, so it stays light: nothing
heavy is imported until :func:`recognize` is called. The GUI part lives in ``init_gui.py``.

Scripting entry::

    import freecad.shape_terra as st
    group = st.recognize(App.ActiveDocument.Part, similarity=0.85)
    for o in group.Group:
        if hasattr(o, "Kind"):
            print(o.Kind, o.Direction, o.Height, o.Profile, o.Area)
"""

import os
import sys

__version__ = "0.1.0"

#: Folder of this package (icons).
PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
#: Folder of the icons.
ICON_DIR = os.path.join(PACKAGE_DIR, "icons")
#: The add-on's own folder (the one in FreeCAD's Mod folder), which carries the Python package
#: ``shape_terra`` (a link to the repository's ``python/shape_terra``, copied by ``install.py
#: --copy``): the one ctypes binding, shared with ``pip install ./python``.
ADDON_DIR = os.path.dirname(os.path.dirname(PACKAGE_DIR))


def _use_shared_package():
    """Makes ``import shape_terra`` give the package the add-on carries, so that the add-on runs
    the binding it was installed with even when another version is pip-installed. Without a
    carried copy, a pip-installed ``shape_terra`` is used."""
    if not os.path.isfile(os.path.join(ADDON_DIR, "shape_terra", "__init__.py")):
        return
    if sys.path[:1] != [ADDON_DIR]:
        if ADDON_DIR in sys.path:
            sys.path.remove(ADDON_DIR)
        sys.path.insert(0, ADDON_DIR)
    m = sys.modules.get("shape_terra")
    if m is not None and getattr(m, "__file__", None) is None:
        # A namespace package (the Mod folder's `shape_terra` directory itself) imported
        # earlier: not the package, forget it.
        del sys.modules["shape_terra"]


_use_shared_package()


def recognize(obj, **params):
    """Recognizes the features of ``obj`` (a Mesh feature or a Part/PartDesign solid) and
    returns the result group; see :func:`freecad.shape_terra.core.recognize` for the keywords
    (faces, max_length, eigenpairs, similarity, t_min, t_max, t_step, mu, edge_length, ...)."""
    from . import core

    return core.recognize(obj, **params)
