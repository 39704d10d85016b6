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

/// A closed slab over the square [0, size]^2 with `n` x `n` cells: its top is the height field
/// `z = top(x, y)`, its bottom the plane `z = bottom`, joined by four planar walls one cell
/// tall; outward-oriented. For freeform tops (a smooth bump no plane, cylinder or sphere fits).
pub fn height_field_slab(size: f64, n: usize, bottom: f64, top: impl Fn(f64, f64) -> f64) -> Mesh {
    let side = n + 1;
    let at = |i: usize, j: usize| (i * side + j) as u32;
    let mut positions = Vec::with_capacity(2 * side * side);
    for z_of in [&top as &dyn Fn(f64, f64) -> f64, &|_, _| bottom] {
        for i in 0..side {
            for j in 0..side {
                let (x, y) = (size * i as f64 / n as f64, size * j as f64 / n as f64);
                positions.push([x, y, z_of(x, y)]);
            }
        }
    }
    let below = (side * side) as u32;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
            triangles.push([a + below, c + below, b + below]);
            triangles.push([a + below, d + below, c + below]);
        }
    }
    // The boundary ring, counter-clockwise seen from above.
    let mut ring = Vec::new();
    ring.extend((0..n).map(|i| at(i, 0)));
    ring.extend((0..n).map(|j| at(n, j)));
    ring.extend((0..n).map(|i| at(n - i, n)));
    ring.extend((0..n).map(|j| at(0, n - j)));
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        triangles.push([a + below, b + below, b]);
        triangles.push([a + below, b, a]);
    }
    Mesh::new(positions, triangles)
}
