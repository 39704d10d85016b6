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

__version__ = "0.1.0"

#: Folder of this package (icons, the bundled library).
PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
#: Folder of the icons.
ICON_DIR = os.path.join(PACKAGE_DIR, "icons")


def recognize(obj, **params):
    """Recognizes the features of ``obj`` (a Mesh feature or a Part/PartDesign solid) and
    returns the result group; see :func:`freecad.shape_terra.core.recognize` for the keywords
    (faces, max_length, eigenpairs, similarity, t_min, t_max, t_step, mu, edge_length, ...)."""
    from . import core

    return core.recognize(obj, **params)
