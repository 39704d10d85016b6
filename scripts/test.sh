#!/usr/bin/env bash
# Every test of shape-terra, from a fresh Debian 12 machine with rustup: installs what the
# tests need (apt and pip), then runs rustfmt and clippy, the Rust tests (unit, integration, C
# and C++ harness),
# the header drift check, the fixture regeneration check, the recognition floor over the
# fixtures, over held-out parts (heldout.py) and over the MFCAD sample in ../shared (as shipped
# and rotated), the MeshLab and binding tests in Python, the
# Python package (pip-installed into a
# venv: its functions and the Dask batch against `shape-terra batch`) and the FreeCAD add-on's
# tests.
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
    freecad openscad libopenmesh-dev libcgal-dev libeigen3-dev pkg-config cmake g++ \
    valgrind xvfb xauth python3-pytest python3-numpy python3-venv libgl1 libglx0 libopengl0 libglib2.0-0 \
    libfontconfig1 libfreetype6 libx11-6 libxcb1 libpng16-16 >/dev/null
  log "install python packages"
  # dask[distributed]: the Python package's Dask batch and its LocalCluster test.
  python3 -m pip install --quiet --disable-pip-version-check numpy scipy pymeshlab pytest \
    "dask[distributed]"
  log "install cbindgen (generates the C header), clippy and rustfmt"
  command -v cbindgen >/dev/null || cargo install cbindgen --version 0.29.4 --locked --quiet
  # Already there with a default rustup profile; added otherwise (needs the rustup server).
  cargo clippy --version >/dev/null 2>&1 && cargo fmt --version >/dev/null 2>&1 ||
    rustup component add clippy rustfmt
fi

# Each step below runs even when an earlier one failed (except that nothing runs without a
# build), so one CI log shows every failure; the script exits 1 if any failed.
failed=()
passed=0
step() {
  local name="$1"; shift
  printf '\n== %s\n' "$name"
  local t0=$SECONDS
  if "$@"; then
    passed=$((passed + 1)); printf -- '-- %s: ok (%d s)\n' "$name" $((SECONDS - t0))
  else
    failed+=("$name"); printf -- '-- %s: FAILED (%d s)\n' "$name" $((SECONDS - t0))
  fi
}

log "build"
cargo build --release --locked

step "rustfmt" cargo fmt --all --check
step "clippy (every target, warnings are errors)" \
  cargo clippy --release --locked --all-targets -- -D warnings
# (no doc tests: the crate's examples are its tests and benches)
step "cargo test" cargo test --release --locked --lib --bins --tests
step "cross-checks against OpenMesh and CGAL (cxx)" \
  cargo test --release --locked --features cxx-checks --test main cxx_checks
header_drift() { scripts/gen_header.sh && git diff --exit-code -- include/shape_terra.h; }
step "header drift" header_drift
step "fixtures regenerate and match" scripts/fixtures/check.sh
step "recognition floor (F1 on every family and variant, scans included)" \
  python3 scripts/eval.py --min-f1 0.95 --jobs 2
# Parts that are not in fixtures/: the families again with random sizes, positions, angles,
# blends, drafts and hosts (seed 1, two parts a family, uniform2/raw/noisy), held to the same
# floor. About 90 s, most of it FreeCAD.
heldout_floor() {
  local out
  out=$(mktemp -d /tmp/shape-terra-heldout.XXXXXX)
  python3 scripts/fixtures/heldout.py --seed 1 --per-family 2 --out "$out" >/dev/null &&
    python3 scripts/eval.py --fixtures "$out" --min-f1 0.95 --jobs 2 | grep "^ALL"
  local rc=$?
  rm -rf "$out"
  return $rc
}
step "recognition floor on held-out parts (scripts/fixtures/heldout.py)" heldout_floor
# Parts nobody here made: the 150 MFCAD parts beside the repository (../shared/data/mfcad-dev), as
# shipped and rotated, held to the figures measured when the floor was set (docs/accuracy-mfcad.md).
# About 5 s.
step "recognition floor on MFCAD parts, as shipped and rotated (scripts/mfcad_floor.py)" \
  python3 scripts/mfcad_floor.py
step "Python: MeshLab reads our PLY, the fixture check" python3 -m pytest -q tests/python
# `pip install ./python` into a fresh venv (the base's numpy, pytest and dask visible), bundling
# the library built above rather than compiling the crate again (SHAPE_TERRA_PREBUILT_LIB; a
# plain `pip install ./python` runs cargo itself); then its tests against the installed package
# and its bundled library (SHAPE_TERRA_LIB unset): the two functions against the CLI, and the
# Dask batch on a LocalCluster of 2 worker processes against `shape-terra batch --jobs 2`.
python_package() {
  local tmp rc target=${CARGO_TARGET_DIR:-target}
  case $target in /*) ;; *) target=$PWD/$target ;; esac
  tmp=$(mktemp -d)
  python3 -m venv --system-site-packages "$tmp/venv" &&
    SHAPE_TERRA_PREBUILT_LIB="$target/release/libshape_terra.so" \
      "$tmp/venv/bin/pip" install --quiet --disable-pip-version-check ./python &&
    env -u SHAPE_TERRA_LIB SHAPE_TERRA_EXPECT_INSTALLED=1 \
      "$tmp/venv/bin/python" -m pytest -q -p no:cacheprovider python/tests
  rc=$?
  rm -rf "$tmp"
  return $rc
}
step "Python package: pip install ./python in a venv, its tests, the Dask batch" python_package
step "FreeCAD add-on" scripts/freecad_tests.sh

steps=$((steps + passed))
if [ ${#failed[@]} -gt 0 ]; then
  printf '\n== FAILED:'; printf ' [%s]' "${failed[@]}"; printf '\n'
  echo "steps: $((steps + 1)) passed, ${#failed[@]} failed"
  exit 1
fi
log "all tests passed"
echo "steps: $steps passed, 0 failed"
