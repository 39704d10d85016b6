#!/bin/sh
# Installs the C interface into PREFIX: the release library (shared and static), the C header,
# the C++17 wrapper, a pkg-config file and a CMake package configuration.
#
#   cpp/install.sh PREFIX
#
# Afterwards: `PKG_CONFIG_PATH=PREFIX/lib/pkgconfig pkg-config --cflags --libs shape-terra`, or
# `cmake -DCMAKE_PREFIX_PATH=PREFIX ...` with `find_package(shape-terra CONFIG REQUIRED)`.
set -eu
[ $# -eq 1 ] || { echo "usage: cpp/install.sh PREFIX" >&2; exit 1; }
root="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$1"
prefix="$(cd "$1" && pwd)"
cd "$root"
# PROFILE=dev installs the debug build (quick, for testing this script); default release.
profile="${PROFILE:-release}"
cargo build --profile "$profile" --lib
dir="$profile"
[ "$profile" = dev ] && dir=debug
target="${CARGO_TARGET_DIR:-$root/target}/$dir"
version="$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n 1)"
install -d "$prefix/include" "$prefix/lib/pkgconfig" "$prefix/lib/cmake/shape-terra"
install -m 644 include/shape_terra.h cpp/shape_terra.hpp "$prefix/include/"
install -m 755 "$target/libshape_terra.so" "$prefix/lib/"
install -m 644 "$target/libshape_terra.a" "$prefix/lib/"
sed -e "s|@PREFIX@|$prefix|" -e "s|@VERSION@|$version|" cpp/shape-terra.pc.in \
    > "$prefix/lib/pkgconfig/shape-terra.pc"
install -m 644 cpp/shape-terraConfig.cmake "$prefix/lib/cmake/shape-terra/"
printf 'set(PACKAGE_VERSION "%s")\nset(PACKAGE_VERSION_COMPATIBLE TRUE)\nif(PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)\n  set(PACKAGE_VERSION_COMPATIBLE FALSE)\nendif()\n' \
    "$version" > "$prefix/lib/cmake/shape-terra/shape-terraConfigVersion.cmake"
echo "installed shape-terra $version into $prefix"
