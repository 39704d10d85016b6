//! Integration tests, compiled as one binary: one submodule per area.
mod batch;
mod cli;
#[cfg(feature = "cxx-checks")]
mod cxx_checks;
mod ffi;
mod filtering;
mod io;
mod recognize;
mod robust;
mod support;
