#!/usr/bin/env bash
# Tests of the FreeCAD add-on (issue 5). Exit status non-zero when any suite fails.
#
#   scripts/freecad_tests.sh [--no-gui] [--no-truth] [--truth-report-only]
#
# Needs: cargo build --release (or SHAPE_TERRA_LIB), and on Debian 12
#   apt-get install -y freecad xvfb python3-pytest
# Suites:
#   1. pytest of the ctypes binding (Debian's /usr/bin/python3, no FreeCAD)
#   2. freecadcmd -t freecad.shape_terra.tests.test_core   (plumbing)
#   2b. freecadcmd -t freecad.shape_terra.tests.test_cam    (Path drilling from the holes)
#   3. freecadcmd -t freecad.shape_terra.tests.test_truth  (fixture truth; --truth-report-only
#      prints the TRUTH lines without failing the run)
#   4. the GUI test under Xvfb (real FreeCAD window, screenshot in $OUT)
# HOME is a temporary folder holding the add-on, installed by freecad_addon/install.py.
# Artifacts (logs, screenshots, gui_result.json) go to $SHAPE_TERRA_TEST_OUT, default
# target/freecad-tests.
set -u
REPO=$(cd "$(dirname "$0")/.." && pwd)
GUI=1 TRUTH=1 TRUTH_STRICT=1
for a in "$@"; do
  case "$a" in
    --no-gui) GUI=0 ;;
    --no-truth) TRUTH=0 ;;
    --truth-report-only) TRUTH_STRICT=0 ;;
    *) echo "unknown option $a" >&2; exit 2 ;;
  esac
done

LIB=${SHAPE_TERRA_LIB:-}
if [ -z "$LIB" ]; then
  for p in release debug; do
    if [ -f "$REPO/target/$p/libshape_terra.so" ]; then LIB="$REPO/target/$p/libshape_terra.so"; break; fi
  done
fi
if [ -z "$LIB" ] || [ ! -f "$LIB" ]; then
  echo "freecad_tests: no libshape_terra.so (run cargo build --release or set SHAPE_TERRA_LIB)" >&2
  exit 2
fi
OUT=${SHAPE_TERRA_TEST_OUT:-$REPO/target/freecad-tests}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
TMPHOME=$(mktemp -d)
trap 'rm -rf "$TMPHOME"' EXIT
PY=/usr/bin/python3   # Debian's python: has python3-pytest, is FreeCAD's python

# Install exactly as a user would: copy the add-on and the library into the Mod folder.
HOME="$TMPHOME" $PY "$REPO/freecad_addon/install.py" --copy --lib "$LIB" >"$OUT/install.log" 2>&1 || {
  cat "$OUT/install.log"; exit 1; }

export SHAPE_TERRA_REPO="$REPO" SHAPE_TERRA_TEST_OUT="$OUT" QTWEBENGINE_DISABLE_SANDBOX=1
status=0
declare -a summary

run_suite() {  # name, strict (1 = counts), command...
  local name=$1 strict=$2; shift 2
  local t0=$(date +%s%N)
  "$@" >"$OUT/$name.log" 2>&1
  local rc=$?
  local ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  local dt="$((ms / 1000)).$(( (ms % 1000) / 100 ))"
  grep -a -E '^(TRUTH|GUI-TEST)|^(Ran|OK|FAILED)|passed|failed' "$OUT/$name.log" | grep -av '%)' | tail -40
  if [ $rc -ne 0 ]; then
    if [ "$strict" = 1 ]; then status=1; fi
    summary+=("$name: FAILED (rc $rc, ${dt}s, log $OUT/$name.log)")
  else
    summary+=("$name: ok (${dt}s)")
  fi
}

echo "== binding (pytest)"
run_suite binding 1 env SHAPE_TERRA_LIB="$LIB" $PY -m pytest -q -s -p no:cacheprovider "$REPO/freecad_addon/tests"

echo "== headless core (freecadcmd -t)"
run_suite core 1 env HOME="$TMPHOME" SHAPE_TERRA_LIB="$LIB" freecadcmd -t freecad.shape_terra.tests.test_core

echo "== CAM hand-off (freecadcmd -t)"
run_suite cam 1 env HOME="$TMPHOME" SHAPE_TERRA_LIB="$LIB" freecadcmd -t freecad.shape_terra.tests.test_cam

if [ $TRUTH = 1 ]; then
  echo "== fixture truth (freecadcmd -t)"
  run_suite truth $TRUTH_STRICT env HOME="$TMPHOME" SHAPE_TERRA_LIB="$LIB" freecadcmd -t freecad.shape_terra.tests.test_truth
fi

if [ $GUI = 1 ]; then
  echo "== GUI (xvfb-run freecad)"
  rm -f "$OUT/gui_result.json" "$OUT/shape_terra_gui.png"
  # no SHAPE_TERRA_LIB here: the add-on must find the copy install.py placed next to it
  GUITEST="$TMPHOME/.local/share/FreeCAD/Mod/shape_terra/freecad/shape_terra/tests/gui_test.py"
  run_suite gui 1 env -u SHAPE_TERRA_LIB HOME="$TMPHOME" timeout 900 \
    xvfb-run -a -s "-screen 0 1600x1000x24" freecad "$GUITEST"
  if [ ! -f "$OUT/gui_result.json" ]; then
    echo "GUI test wrote no result (crash or hang?)"; status=1
  fi
fi

echo "== summary"
printf '%s\n' "${summary[@]}"
exit $status
