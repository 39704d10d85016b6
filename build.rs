//! Build script. The library itself needs none; it serves the tests of the C side:
//! - it hands the target and host triples to the tests (`SHAPE_TERRA_TARGET`, `_HOST`), which
//!   compile `cpp/` with the `cc` crate at test time, against the library just built (a build
//!   script cannot link what it precedes);
//! - with feature `cxx-checks`, it compiles the C++ half of the OpenMesh/CGAL bridge of
//!   `tests/cxx_checks.rs` into a static archive that only the test binary links (no
//!   `rustc-link-lib`: the library and its cdylib stay free of OpenMesh).
//!
//! The header `include/shape_terra.h` is not generated here but by `scripts/gen_header.sh`
//! (see there why).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    for key in ["TARGET", "HOST"] {
        let value = std::env::var(key).expect("cargo sets TARGET and HOST for build scripts");
        println!("cargo:rustc-env=SHAPE_TERRA_{key}={value}");
    }
    #[cfg(feature = "cxx-checks")]
    cxx_checks();
}

/// Compiles `cpp/cxx/checks.cc` with the bridge generated from `tests/cxx_checks.rs`.
#[cfg(feature = "cxx-checks")]
fn cxx_checks() {
    use std::process::Command;
    for f in [
        "tests/cxx_checks.rs",
        "cpp/cxx/checks.h",
        "cpp/cxx/checks.cc",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
    let cflags = Command::new("pkg-config")
        // Eigen: CGAL's region growing fits (Eigen_diagonalize_traits).
        .args(["--cflags", "openmesh", "eigen3"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_else(|| {
            panic!(
                "feature cxx-checks needs OpenMesh, CGAL and Eigen: \
                 apt-get install -y libopenmesh-dev libcgal-dev libeigen3-dev pkg-config"
            )
        });
    let mut build = cxx_build::bridge("tests/cxx_checks.rs");
    build
        .file("cpp/cxx/checks.cc")
        .std("c++17")
        .opt_level(2)
        // CGAL's and OpenMesh's own headers are not ours to warn about.
        .flag_if_supported("-Wno-unused-parameter")
        .flag_if_supported("-Wno-maybe-uninitialized")
        .cargo_metadata(false);
    for flag in cflags.split_whitespace() {
        build.flag(flag);
    }
    build.compile("shape_terra_cxx_checks");
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    println!("cargo:rustc-link-search=native={out}");
}
