#!/usr/bin/env python3
"""Installs the Shape Terra add-on into FreeCAD's Mod folder and puts the built library next
to it, where the add-on finds it when neither SHAPE_TERRA_LIB nor the preference is set.

The add-on carries the Python package `shape_terra` (the ctypes binding, shared with `pip
install ./python`) as the link `freecad_addon/shape_terra -> ../python/shape_terra`: linked
with the add-on, or copied with --copy; the library goes into that package's `lib/` folder,
where the binding looks for its bundled copy.

    python3 freecad_addon/install.py            # link the add-on, copy target/release/libshape_terra.so
    python3 freecad_addon/install.py --copy     # copy the add-on instead of linking it
    python3 freecad_addon/install.py --lib PATH --mod-dir DIR
    python3 freecad_addon/install.py --uninstall

The Mod folder defaults to FreeCAD 0.20's ~/.local/share/FreeCAD/Mod (or ~/.FreeCAD/Mod when
that older folder exists). The library is copied, never linked, so a later `cargo build` does
not change a running FreeCAD under its feet.
"""

import argparse
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
NAME = "shape_terra"
LIB_NAME = {"win32": "shape_terra.dll", "darwin": "libshape_terra.dylib"}.get(sys.platform, "libshape_terra.so")


def default_mod_dir():
    old = os.path.expanduser("~/.FreeCAD/Mod")
    if os.path.isdir(old):
        return old
    base = os.environ.get("XDG_DATA_HOME") or os.path.expanduser("~/.local/share")
    return os.path.join(base, "FreeCAD", "Mod")


def default_lib():
    for profile in ("release", "debug"):
        p = os.path.join(REPO, "target", profile, LIB_NAME)
        if os.path.isfile(p):
            return p
    return None


def remove(path):
    if os.path.islink(path) or os.path.isfile(path):
        os.remove(path)
    elif os.path.isdir(path):
        shutil.rmtree(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mod-dir", default=None, help="FreeCAD's Mod folder (default: %s)" % default_mod_dir())
    ap.add_argument("--lib", default=None, help="the built library (default: target/release, else target/debug)")
    ap.add_argument("--copy", action="store_true", help="copy the add-on instead of linking it")
    ap.add_argument("--no-lib", action="store_true", help="do not copy the library (use SHAPE_TERRA_LIB or the preference)")
    ap.add_argument("--uninstall", action="store_true", help="remove the add-on from the Mod folder")
    a = ap.parse_args(argv)
    mod_dir = os.path.abspath(os.path.expanduser(a.mod_dir or default_mod_dir()))
    dest = os.path.join(mod_dir, NAME)
    if a.uninstall:
        remove(dest)
        print("removed %s" % dest)
        return 0
    os.makedirs(mod_dir, exist_ok=True)
    remove(dest)
    if a.copy:
        shutil.copytree(HERE, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.so", "*.dylib", "*.dll", "tests"))
        # the headless tests are part of the package and stay installed
        shutil.copytree(os.path.join(HERE, "freecad", NAME, "tests"), os.path.join(dest, "freecad", NAME, "tests"),
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        print("copied %s -> %s" % (HERE, dest))
    else:
        os.symlink(HERE, dest, target_is_directory=True)
        print("linked %s -> %s" % (dest, HERE))
    if not a.no_lib:
        lib = a.lib or default_lib()
        if lib is None or not os.path.isfile(lib):
            print("error: no built library (run `cargo build --release` or pass --lib PATH)", file=sys.stderr)
            return 1
        lib_dir = os.path.join(dest, NAME, "lib")  # the shape_terra package's bundled copy
        os.makedirs(lib_dir, exist_ok=True)
        shutil.copy2(lib, os.path.join(lib_dir, LIB_NAME))
        print("copied %s -> %s" % (lib, os.path.join(lib_dir, LIB_NAME)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
