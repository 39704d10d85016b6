//! Welding of triangle soups (STL) into indexed meshes.
//!
//! Exact welding is what report-v1 fixes for STL: vertices are equal when their coordinates
//! are bit-for-bit equal (with `-0.0 == 0.0`), numbered in order of first appearance. The
//! tolerance weld merges vertices closer than `tol` (mesh units) for soups written with
//! rounding, using a uniform hash grid of cell `tol` so it stays O(n).

use super::Mesh;
use std::collections::HashMap;

fn key(p: [f64; 3]) -> [u64; 3] {
    // Adding 0.0 turns -0.0 into +0.0, so the two zeros weld.
    [
        (p[0] + 0.0).to_bits(),
        (p[1] + 0.0).to_bits(),
        (p[2] + 0.0).to_bits(),
    ]
}

/// Welds a soup of triangles (three corners each) by exact coordinate equality, numbering
/// vertices in order of first appearance.
pub fn weld_exact(soup: &[[[f64; 3]; 3]]) -> Mesh {
    let mut index: HashMap<[u64; 3], u32> = HashMap::with_capacity(soup.len() / 2 + 3);
    let mut positions = Vec::new();
    let mut triangles = Vec::with_capacity(soup.len());
    for tri in soup {
        let mut t = [0u32; 3];
        for k in 0..3 {
            let p = tri[k];
            t[k] = *index.entry(key(p)).or_insert_with(|| {
                positions.push(p);
                (positions.len() - 1) as u32
            });
        }
        triangles.push(t);
    }
    Mesh::new(positions, triangles)
}

/// Merges the vertices of `mesh` that lie within `tol` (mesh units) of an earlier kept vertex;
/// returns the welded mesh and, for each input vertex, its new index. A vertex joins the first
/// kept vertex (in input order) within `tol`, so the result does not depend on hash order.
pub fn weld_tolerance(mesh: &Mesh, tol: f64) -> (Mesh, Vec<u32>) {
    assert!(
        tol > 0.0 && tol.is_finite(),
        "weld tolerance must be positive"
    );
    let cell = |p: [f64; 3]| -> [i64; 3] {
        [
            (p[0] / tol).floor() as i64,
            (p[1] / tol).floor() as i64,
            (p[2] / tol).floor() as i64,
        ]
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut map = Vec::with_capacity(mesh.n_vertices());
    for &p in &mesh.positions {
        let c = cell(p);
        let mut found: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &q in list {
                            let d = crate::geom::norm(crate::geom::sub(p, positions[q as usize]));
                            if d <= tol && found.is_none_or(|f| q < f) {
                                found = Some(q);
                            }
                        }
                    }
                }
            }
        }
        let id = found.unwrap_or_else(|| {
            positions.push(p);
            let id = (positions.len() - 1) as u32;
            grid.entry(c).or_default().push(id);
            id
        });
        map.push(id);
    }
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| [map[t[0] as usize], map[t[1] as usize], map[t[2] as usize]])
        .collect();
    (Mesh::new(positions, triangles), map)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_weld_shares_corners_and_merges_signed_zero() {
        let soup = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[1.0, 0.0, -0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ];
        let m = weld_exact(&soup);
        assert_eq!(m.n_vertices(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn tolerance_weld_merges_near_vertices_only() {
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0 + 1e-7, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0 - 1e-7, 0.0],
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        let (w, map) = weld_tolerance(&m, 1e-6);
        assert_eq!(w.n_vertices(), 4);
        assert_eq!(map, vec![0, 1, 2, 1, 3, 2]);
        let (w, _) = weld_tolerance(&m, 1e-9);
        assert_eq!(w.n_vertices(), 6);
    }
}
