#!/usr/bin/env bash
# Every test of shape-terra, from a fresh Debian 12 machine with rustup: installs what the
# tests need (apt and pip), then runs the Rust tests (unit, integration, C and C++ harness),
# the header drift check, the fixture regeneration check, the recognition floor over a set of
# fixtures, the MeshLab and binding tests in Python and the FreeCAD add-on's tests.
#
#   scripts/test.sh            everything
#   SKIP_INSTALL=1 scripts/test.sh   skip apt/pip (a machine set up already)
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
steps=0
log() { [ -z "${started:-}" ] || steps=$((steps + 1)); started=1; printf '\n== %s\n' "$*"; }

if [ -z "${SKIP_INSTALL:-}" ]; then
  log "install system packages"
  SUDO=; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq -o DPkg::Lock::Timeout=900 \
    freecad openscad libopenmesh-dev libcgal-dev pkg-config cmake g++ valgrind \
    xvfb xauth python3-pytest python3-numpy libgl1 libglx0 libopengl0 libglib2.0-0 \
    libfontconfig1 libfreetype6 libx11-6 libxcb1 libpng16-16 >/dev/null
  log "install python packages"
  python3 -m pip install --quiet --disable-pip-version-check numpy scipy pymeshlab pytest
  log "install cbindgen (generates the C header)"
  command -v cbindgen >/dev/null || cargo install cbindgen --version 0.29.4 --locked --quiet
fi

log "build"
cargo build --release --locked

log "cargo test"
# (no doc tests: the crate's examples are its tests and benches)
cargo test --release --locked --lib --bins --tests

log "cross-checks against OpenMesh and CGAL (cxx)"
cargo test --release --locked --features cxx-checks --test main cxx_checks

log "header drift"
scripts/gen_header.sh
git diff --exit-code -- include/shape_terra.h

log "fixtures regenerate and match"
scripts/fixtures/check.sh

log "recognition floor (F1 on every variant)"
python3 scripts/eval.py --min-f1 0.95 --variants uniform2,raw,noisy,scad \
  --families block_top,nested,through,rotated

log "MeshLab reads the heat PLY"
python3 -m pytest -q tests/python

log "FreeCAD add-on"
scripts/freecad_tests.sh

log "all tests passed"
# The closing line CI reads: every step above passed (set -e stops at the first failure).
echo "steps: $steps passed, 0 failed"
