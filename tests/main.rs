//! Integration tests, compiled as one binary: one submodule per area.
mod io;
mod ffi;
mod cli;
#[cfg(feature = "cxx-checks")]
mod cxx_checks;
