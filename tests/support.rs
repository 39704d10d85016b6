//! Helpers shared by the integration test modules.

use shape_terra::Mesh;
use std::path::Path;

/// Writes `m` as OBJ (1-based corners). Rust's `{}` prints the shortest decimal that reads
/// back to the same `f64`, so our reader gets the positions exactly.
pub fn write_obj(m: &Mesh, path: &Path) {
    let mut s = String::new();
    for p in &m.positions {
        s += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for t in &m.triangles {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, s).unwrap();
}

/// Writes `m` as OFF, positions exact as in [`write_obj`].
pub fn write_off(m: &Mesh, path: &Path) {
    let mut s = format!("OFF\n{} {} 0\n", m.n_vertices(), m.n_faces());
    for p in &m.positions {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    for t in &m.triangles {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(path, s).unwrap();
}
