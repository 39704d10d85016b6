"""pytest set-up for the binding tests: plain Python, no FreeCAD (the binding is the Python
package's, python/shape_terra/binding.py, reached as the add-on reaches it).

The library is SHAPE_TERRA_LIB when set, else the repository's target/release or target/debug
build (`cargo build --release` first)."""

import os
import sys

import pytest

ADDON = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPO = os.path.dirname(ADDON)
sys.path.insert(0, ADDON)
sys.path.insert(0, os.path.join(REPO, "scripts", "fixtures"))

# The binding as the add-on imports it: the `shape_terra` package it carries (a link to
# python/shape_terra), made importable by the add-on's package itself.
import freecad.shape_terra  # noqa: E402,F401
from shape_terra import binding  # noqa: E402


def built_library():
    for profile in ("release", "debug"):
        p = os.path.join(REPO, "target", profile, binding.LIB_NAME)
        if os.path.isfile(p):
            return p
    return None


if not os.environ.get(binding.ENV_VAR) and built_library():
    os.environ[binding.ENV_VAR] = built_library()


@pytest.fixture(scope="session")
def lib():
    return binding.load()


@pytest.fixture
def fixtures_dir():
    return os.environ.get("SHAPE_TERRA_FIXTURES") or os.path.join(REPO, "fixtures")
