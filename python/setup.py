"""Build step of the Python package: puts libshape_terra into the wheel (shape_terra/lib/).

The library comes from, in order:

1. ``SHAPE_TERRA_PREBUILT_LIB``: the path of a library built already (CI builds the crate once
   and passes it here, so that the wheel does not compile the crate a second time);
2. otherwise ``cargo build --release --locked --lib`` in the crate (the folder above this one),
   with ``CARGO_TARGET_DIR`` honoured, and the cdylib it makes.

Everything else is in pyproject.toml.
"""

import os
import shutil
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

try:  # setuptools >= 70.1 ships bdist_wheel itself
    from setuptools.command.bdist_wheel import bdist_wheel
except ImportError:  # older: the wheel package's
    from wheel.bdist_wheel import bdist_wheel

HERE = os.path.dirname(os.path.abspath(__file__))
CRATE = os.path.dirname(HERE)
LIB_NAME = {"win32": "shape_terra.dll", "darwin": "libshape_terra.dylib"}.get(sys.platform, "libshape_terra.so")
PREBUILT = "SHAPE_TERRA_PREBUILT_LIB"


def built_library():
    """The library to bundle: the prebuilt one, or one cargo builds now."""
    prebuilt = os.environ.get(PREBUILT)
    if prebuilt:
        if not os.path.isfile(prebuilt):
            sys.exit("shape-terra: %s=%r is not a file" % (PREBUILT, prebuilt))
        return prebuilt
    if not os.path.isfile(os.path.join(CRATE, "Cargo.toml")):
        sys.exit(
            "shape-terra: no crate at %s (the package builds the library from the repository it "
            "sits in; or set %s to a built %s)" % (CRATE, PREBUILT, LIB_NAME)
        )
    cargo = shutil.which("cargo")
    if cargo is None:
        sys.exit("shape-terra: building the library needs cargo (https://rustup.rs), or set %s" % PREBUILT)
    cmd = [cargo, "build", "--release", "--locked", "--lib"]
    print("shape-terra: " + " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=CRATE, check=True)
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(CRATE, "target")
    if not os.path.isabs(target):
        target = os.path.join(CRATE, target)
    lib = os.path.join(target, "release", LIB_NAME)
    if not os.path.isfile(lib):
        sys.exit("shape-terra: cargo built no %s" % lib)
    return lib


class BuildPyWithLibrary(build_py):
    """build_py, then the library copied into the package's lib/ folder."""

    def run(self):
        super().run()
        lib = built_library()
        dest = os.path.join(self.build_lib, "shape_terra", "lib")
        os.makedirs(dest, exist_ok=True)
        bundled = os.path.join(dest, LIB_NAME)
        shutil.copy2(lib, bundled)
        # The release profile keeps line tables for backtraces and profilers (debug = 1): the
        # library is 46 MB with them, 8 MB without. The wheel's copy drops them (the exported
        # symbols stay: ctypes needs them).
        strip = shutil.which("strip")
        if strip and sys.platform.startswith("linux"):
            subprocess.run([strip, "--strip-debug", bundled], check=True)
        print("shape-terra: bundled %s (%.1f MB)" % (lib, os.path.getsize(bundled) / 1e6), flush=True)


class PlatformWheel(bdist_wheel):
    """A wheel for this platform (it holds a native library) but any Python 3 (ctypes)."""

    def finalize_options(self):
        super().finalize_options()
        self.root_is_pure = False

    def get_tag(self):
        _, _, plat = super().get_tag()
        return "py3", "none", plat


class BinaryDistribution(Distribution):
    """Installs into platlib: the package holds a native library."""

    def has_ext_modules(self):
        return True


setup(
    cmdclass={"build_py": BuildPyWithLibrary, "bdist_wheel": PlatformWheel},
    distclass=BinaryDistribution,
)
