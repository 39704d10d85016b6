//! Fuzzes format detection and every reader behind it, with each extension hint.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shape_terra::io::parse_mesh;

fuzz_target!(|data: &[u8]| {
    // The first byte picks the extension hint, the rest is the file.
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let ext = [
        None,
        Some("stl"),
        Some("ply"),
        Some("obj"),
        Some("off"),
        Some("dat"),
    ];
    if let Ok(mesh) = parse_mesh(bytes, ext[pick as usize % ext.len()]) {
        let n = mesh.positions.len();
        assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < n));
    }
});
