//! Fuzzes the Stl reader: any bytes must give a mesh or a ParseError, never a panic, a hang or
//! an allocation out of proportion to the input.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shape_terra::io::{Format, parse_as};

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = parse_as(data, Format::Stl) {
        let n = mesh.positions.len();
        assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < n));
    }
});
