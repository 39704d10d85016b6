//! Generated meshes whose spectra are known in closed form (sphere, flat rectangle) or that
//! serve as benchmarks of a given size (torus). Used by tests and benchmarks, never by the
//! recognition itself.

use super::Mesh;
use crate::geom::{normalize, scale};
use std::collections::HashMap;
use std::f64::consts::PI;

/// An icosahedron of radius `r` subdivided `level` times (each level splits every triangle in
/// four and projects the new vertices on the sphere): `10 * 4^level + 2` vertices. Its
/// Laplace-Beltrami eigenvalues tend to `l (l + 1) / r^2` with multiplicity `2 l + 1`.
pub fn icosphere(r: f64, level: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| normalize(p))
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(triangles.len() * 4);
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let pa = positions[a as usize];
                let pb = positions[b as usize];
                positions.push(normalize([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                (positions.len() - 1) as u32
            })
        };
        for [a, b, c] in triangles {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    for p in &mut positions {
        *p = scale(*p, r);
    }
    Mesh::new(positions, triangles)
}

/// A flat `w x h` rectangle in the z = 0 plane split into `nx x ny` cells, each cut in two
/// triangles along alternating diagonals (so the mesh has no preferred direction). With free
/// (Neumann) edges its eigenvalues are `pi^2 (i^2 / w^2 + j^2 / h^2)` for `i, j >= 0`.
pub fn grid(w: f64, h: f64, nx: usize, ny: usize) -> Mesh {
    let mut positions = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            positions.push([w * i as f64 / nx as f64, h * j as f64 / ny as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    Mesh::new(positions, triangles)
}

/// A torus with tube centre radius `big_r` and tube radius `small_r`, `nu` segments around
/// the axis and `nv` around the tube: `nu * nv` vertices. The benchmark mesh of issue 2.
pub fn torus(big_r: f64, small_r: f64, nu: usize, nv: usize) -> Mesh {
    let mut positions = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let u = 2.0 * PI * i as f64 / nu as f64;
        for j in 0..nv {
            let v = 2.0 * PI * j as f64 / nv as f64;
            let rr = big_r + small_r * v.cos();
            positions.push([rr * u.cos(), rr * u.sin(), small_r * v.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + (j % nv)) as u32;
    let mut triangles = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh::new(positions, triangles)
}

/// An axis-aligned box from corner `lo` to corner `hi`: 8 vertices, 12 outward triangles (two
/// per face). The plainest machined stock, for tests of the stock and its features.
pub fn box_mesh(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    let positions = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]
        })
        .collect();
    let triangles = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    Mesh::new(positions, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icosphere_counts_and_area() {
        let m = icosphere(2.0, 3);
        assert_eq!(m.n_vertices(), 10 * 64 + 2);
        assert_eq!(m.n_faces(), 20 * 64);
        // Inscribed polyhedron: area slightly below 4 pi r^2, within 1% at level 3.
        let a = m.area();
        let exact = 4.0 * PI * 4.0;
        assert!(a < exact && a > 0.99 * exact, "area {a} vs {exact}");
        assert!(m.signed_volume() > 0.0, "triangles must face outward");
    }

    #[test]
    fn torus_is_outward_and_sized() {
        let m = torus(3.0, 1.0, 64, 32);
        assert_eq!(m.n_vertices(), 64 * 32);
        let exact = 4.0 * PI * PI * 3.0;
        let a = m.area();
        assert!((a - exact).abs() / exact < 0.01, "area {a} vs {exact}");
        assert!(m.signed_volume() > 0.0);
    }
}
