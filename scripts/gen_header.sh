#!/bin/sh
# Regenerates include/shape_terra.h from src/ffi/ with cbindgen; CI runs it and then
# `git diff --exit-code include/shape_terra.h` to catch a header that drifted from the code.
#
# cbindgen is an installed tool rather than a build-dependency: a build script writing into
# the source tree on every build is surprising, and the build-dependency would add cbindgen's
# ~40 crates (syn, toml, serde, ...) to every user's build of the library, which does not need
# the header. Pinned so that every machine generates the same bytes.
set -eu
CBINDGEN_VERSION=0.29.4
cd "$(dirname "$0")/.."
if ! command -v cbindgen >/dev/null 2>&1 ||
    [ "$(cbindgen --version)" != "cbindgen $CBINDGEN_VERSION" ]; then
    echo "gen_header.sh: needs cbindgen $CBINDGEN_VERSION:" >&2
    echo "    cargo install cbindgen --version $CBINDGEN_VERSION --locked" >&2
    exit 1
fi
# Only src/ffi/ (and the modules it declares) is parsed, so public items of other modules never
# leak into the header.
cbindgen --config cbindgen.toml --output include/shape_terra.h --quiet src/ffi/mod.rs
