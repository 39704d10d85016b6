//! Integration tests, compiled as one binary: one submodule per area.
