//! Integration tests, compiled as one binary: one submodule per area.
mod io;
mod filtering;
mod ffi;
mod cli;
#[cfg(feature = "cxx-checks")]
mod cxx_checks;
mod recognize;
