//! Renumbering a mesh along a space-filling curve, so that vertices and triangles near each
//! other on the surface are near each other in memory.
//!
//! Every stage walks neighbourhoods (rings of triangles, edges, fans), and on a large mesh
//! whose numbering is scattered each step of such a walk is a cache miss: the remesher's own
//! output, refined and coarsened over several passes, is numbered in order of creation.
//! Measured on a 1M-vertex part (the stages bench, the machine shared): the whole recognition
//! took 50.9 s as numbered by the remesher and 16.5 s renumbered along a Z-order curve. A mesh
//! read from a scan's grid is already near that order, and renumbering it costs little (a sort
//! of one 64-bit key per vertex and per triangle).

use super::Mesh;

/// A mesh renumbered by [`spatially_ordered`], with the way back.
#[derive(Debug, Clone)]
pub struct Reordered {
    /// The renumbered mesh: the same positions and triangles (each with its corners in the
    /// same cyclic order, so the same orientation), in a new order.
    pub mesh: Mesh,
    /// For each vertex of [`Self::mesh`], its index in the original.
    pub to_original: Vec<u32>,
    /// For each triangle of [`Self::mesh`], its index in the original.
    pub triangle_to_original: Vec<u32>,
}

/// Spreads the low 21 bits of `x` to every third bit of a 64-bit word.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// Z-order (Morton) key of every position: its coordinates scaled to 21 bits over the bounding
/// box, bits interleaved.
fn morton_keys(positions: &[[f64; 3]]) -> Vec<u64> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    // One scale for the three axes, so that the cells are cubes.
    let extent = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
    let s = if extent > 0.0 {
        ((1u64 << 21) - 1) as f64 / extent
    } else {
        0.0
    };
    positions
        .iter()
        .map(|p| {
            let q = |i: usize| (((p[i] - lo[i]) * s) as u64).min((1 << 21) - 1);
            spread(q(0)) | spread(q(1)) << 1 | spread(q(2)) << 2
        })
        .collect()
}

/// `mesh` with its vertices in Z-order of their positions and its triangles in the order of
/// their first vertex in that numbering (ties kept in input order). Deterministic: equal keys
/// keep the input order. Indices must be in range ([`super::check`]).
pub fn spatially_ordered(mesh: &Mesh) -> Reordered {
    let keys = morton_keys(&mesh.positions);
    let mut order: Vec<(u64, u32)> = keys
        .iter()
        .enumerate()
        .map(|(v, &k)| (k, v as u32))
        .collect();
    order.sort_unstable();
    let to_original: Vec<u32> = order.into_iter().map(|(_, v)| v).collect();
    let mut new_id = vec![0u32; mesh.n_vertices()];
    for (i, &v) in to_original.iter().enumerate() {
        new_id[v as usize] = i as u32;
    }
    let mut tri_order: Vec<(u32, u32)> = mesh
        .triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            (
                t.iter().map(|&v| new_id[v as usize]).min().unwrap_or(0),
                f as u32,
            )
        })
        .collect();
    tri_order.sort_unstable();
    let triangle_to_original: Vec<u32> = tri_order.into_iter().map(|(_, f)| f).collect();
    let positions = to_original
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let triangles = triangle_to_original
        .iter()
        .map(|&f| mesh.triangles[f as usize].map(|v| new_id[v as usize]))
        .collect();
    Reordered {
        mesh: Mesh::new(positions, triangles),
        to_original,
        triangle_to_original,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn spread_puts_each_bit_three_apart() {
        assert_eq!(spread(0b1), 0b1);
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(spread(0b101), 0b1_000_001);
        assert_eq!(spread((1 << 21) - 1), 0x1249_2492_4924_9249);
        // Bits above the 21st are dropped.
        assert_eq!(spread(1 << 21), 0);
    }

    /// The renumbered mesh is the same surface: every triangle, mapped back, is the original
    /// one with its corners in the same order; positions follow their vertices.
    #[test]
    fn the_same_triangles_in_a_new_order() {
        // A torus numbered ring by ring, then scrambled by a fixed stride.
        let t = primitives::torus(3.0, 1.0, 48, 24);
        let n = t.n_vertices();
        let stride = 7919 % n; // a prime, coprime with n
        let scramble: Vec<u32> = (0..n).map(|i| ((i * stride) % n) as u32).collect();
        let mut positions = vec![[0.0; 3]; n];
        for (old, &new) in scramble.iter().enumerate() {
            positions[new as usize] = t.positions[old];
        }
        let mut triangles: Vec<[u32; 3]> = t
            .triangles
            .iter()
            .map(|tr| tr.map(|v| scramble[v as usize]))
            .collect();
        triangles.reverse();
        let m = Mesh::new(positions, triangles);
        let r = spatially_ordered(&m);
        assert_eq!(r.mesh.n_vertices(), n);
        assert_eq!(r.mesh.n_faces(), m.n_faces());
        let mut seen = vec![false; n];
        for (i, &v) in r.to_original.iter().enumerate() {
            assert!(!seen[v as usize], "vertex {v} twice");
            seen[v as usize] = true;
            assert_eq!(r.mesh.positions[i], m.positions[v as usize]);
        }
        let mut seen = vec![false; m.n_faces()];
        for (f, &g) in r.triangle_to_original.iter().enumerate() {
            assert!(!seen[g as usize], "triangle {g} twice");
            seen[g as usize] = true;
            let back = r.mesh.triangles[f].map(|v| r.to_original[v as usize]);
            assert_eq!(back, m.triangles[g as usize]);
        }
        // Keys ascend along the new numbering.
        let keys = morton_keys(&r.mesh.positions);
        assert!(keys.windows(2).all(|w| w[0] <= w[1]));
    }

    /// Neighbours end up near each other in memory: the median index distance across an edge
    /// of the scrambled torus is about a third of the vertex count, and a few dozen after.
    #[test]
    fn neighbours_come_close_in_memory() {
        let t = primitives::torus(3.0, 1.0, 200, 100);
        let n = t.n_vertices();
        let stride = 7919;
        let scramble: Vec<u32> = (0..n).map(|i| ((i * stride) % n) as u32).collect();
        let mut positions = vec![[0.0; 3]; n];
        for (old, &new) in scramble.iter().enumerate() {
            positions[new as usize] = t.positions[old];
        }
        let triangles = t
            .triangles
            .iter()
            .map(|tr| tr.map(|v| scramble[v as usize]))
            .collect();
        let m = Mesh::new(positions, triangles);
        let median_gap = |m: &Mesh| {
            let mut gaps: Vec<u32> = m
                .triangles
                .iter()
                .flat_map(|t| {
                    [
                        t[0].abs_diff(t[1]),
                        t[1].abs_diff(t[2]),
                        t[2].abs_diff(t[0]),
                    ]
                })
                .collect();
            gaps.sort_unstable();
            gaps[gaps.len() / 2]
        };
        let before = median_gap(&m);
        let after = median_gap(&spatially_ordered(&m).mesh);
        assert!(
            before as usize > n / 5,
            "scrambled median gap {before} of {n}"
        );
        assert!(after < 100, "reordered median gap {after} of {n}");
    }
}
