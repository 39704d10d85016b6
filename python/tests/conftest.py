"""pytest set-up of the Python package's tests: the package as installed (``pip install
./python``; run from the repository root, so that ``python/`` itself is not on the path), the
fixtures of the repository, and the command-line tool built beside the library (to compare with).

``SHAPE_TERRA_CLI``: the ``shape-terra`` binary (default: ``$CARGO_TARGET_DIR`` or ``target``,
``release``)."""

import os
import shutil
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "scripts", "fixtures"))


def cli_path():
    p = os.environ.get("SHAPE_TERRA_CLI")
    if p:
        return p
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(REPO, "target")
    p = os.path.join(target, "release", "shape-terra")
    if os.path.isfile(p):
        return p
    return shutil.which("shape-terra")


@pytest.fixture(scope="session")
def cli():
    p = cli_path()
    if not p or not os.path.isfile(p):
        pytest.fail("no shape-terra binary (cargo build --release, or set SHAPE_TERRA_CLI)")
    return p


@pytest.fixture(scope="session")
def fixtures_dir():
    return os.path.join(REPO, "fixtures")


@pytest.fixture(scope="session")
def repo():
    return REPO
