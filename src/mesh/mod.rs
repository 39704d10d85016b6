//! The indexed triangle mesh every stage works on, and what is needed around it: validation,
//! welding, adjacency, generated primitives with known spectra, and refinement.
//!
//! Vertex indices are `u32` (a mesh of more than four billion vertices is far beyond what the
//! spectrum stage can handle) and positions are `f64` in the input's own units.

pub mod adjacency;
pub mod halfedges;
pub mod manifold;
pub mod primitives;
pub mod remesh;
pub mod reorder;
pub mod union_find;
pub mod validate;
pub mod weld;

pub use adjacency::{Adjacency, EdgeLengths, components};

use crate::geom::{add, cross, dot, norm, normalize, sub};
pub use validate::{MeshError, Validation, check, validate};

/// An indexed triangle mesh: positions in the input's own units and counter-clockwise triangles
/// (seen from outside) indexing into them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, in mesh units (usually millimetres for CAD parts).
    pub positions: Vec<[f64; 3]>,
    /// Triangles as three vertex indices each.
    pub triangles: Vec<[u32; 3]>,
}

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: [f64; 3],
    /// Largest corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// Length of the diagonal, in mesh units.
    pub fn diagonal(&self) -> f64 {
        norm(sub(self.max, self.min))
    }
}

impl Mesh {
    /// A mesh from positions and triangles, unchecked (see [`validate`]).
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            triangles,
        }
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn n_faces(&self) -> usize {
        self.triangles.len()
    }

    /// Bounding box, or `None` for a mesh without vertices.
    pub fn bbox(&self) -> Option<Aabb> {
        let first = *self.positions.first()?;
        let mut b = Aabb {
            min: first,
            max: first,
        };
        for p in &self.positions {
            for k in 0..3 {
                b.min[k] = b.min[k].min(p[k]);
                b.max[k] = b.max[k].max(p[k]);
            }
        }
        Some(b)
    }

    /// The three corner positions of triangle `f`.
    #[inline]
    pub fn corners(&self, f: usize) -> [[f64; 3]; 3] {
        let t = self.triangles[f];
        [
            self.positions[t[0] as usize],
            self.positions[t[1] as usize],
            self.positions[t[2] as usize],
        ]
    }

    /// Area of triangle `f`, in squared mesh units.
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.corners(f);
        0.5 * norm(cross(sub(b, a), sub(c, a)))
    }

    /// Total surface area, in squared mesh units.
    pub fn area(&self) -> f64 {
        (0..self.n_faces()).map(|f| self.face_area(f)).sum()
    }

    /// Unit normal of triangle `f` (zero for a degenerate triangle).
    pub fn face_normal(&self, f: usize) -> [f64; 3] {
        let [a, b, c] = self.corners(f);
        normalize(cross(sub(b, a), sub(c, a)))
    }

    /// Area-weighted vertex normals (unit length; zero where undefined).
    pub fn vertex_normals(&self) -> Vec<[f64; 3]> {
        let mut n = vec![[0.0; 3]; self.n_vertices()];
        for (f, t) in self.triangles.iter().enumerate() {
            let [a, b, c] = self.corners(f);
            let w = cross(sub(b, a), sub(c, a));
            for &v in t {
                n[v as usize] = add(n[v as usize], w);
            }
        }
        n.into_iter().map(normalize).collect()
    }

    /// Signed volume enclosed by a closed, consistently oriented mesh (positive when the
    /// triangles face outward), in cubed mesh units.
    pub fn signed_volume(&self) -> f64 {
        (0..self.n_faces())
            .map(|f| {
                let [a, b, c] = self.corners(f);
                dot(a, cross(b, c)) / 6.0
            })
            .sum()
    }

    /// The same surface with vertex `v` renumbered `new_of_old[v]`; triangles keep their order
    /// and orientation. `None` when `new_of_old` is not a permutation of `0..n_vertices()`.
    /// (The invariance tests renumber meshes with it.)
    pub fn renumbered(&self, new_of_old: &[u32]) -> Option<Mesh> {
        let n = self.n_vertices();
        if new_of_old.len() != n {
            return None;
        }
        let mut positions = vec![None; n];
        for (old, &new) in new_of_old.iter().enumerate() {
            let slot = positions.get_mut(new as usize)?;
            if slot.is_some() {
                return None;
            }
            *slot = Some(self.positions[old]);
        }
        let positions = positions.into_iter().collect::<Option<Vec<_>>>()?;
        let triangles = self
            .triangles
            .iter()
            .map(|t| t.map(|v| new_of_old[v as usize]))
            .collect();
        Some(Mesh::new(positions, triangles))
    }

    /// The vertices used by `triangles` (indices into [`Self::triangles`]), ascending.
    pub fn vertices_of(&self, triangles: &[u32]) -> Vec<u32> {
        let mut v: Vec<u32> = triangles
            .iter()
            .flat_map(|&f| self.triangles[f as usize])
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// The sub-mesh made of the triangles whose three corners are all in `keep`, with vertices
    /// renumbered; returns it with, for each new vertex, its index in `self`.
    pub fn submesh(&self, keep: &[bool]) -> (Mesh, Vec<u32>) {
        let mut new_index = vec![u32::MAX; self.n_vertices()];
        let mut old_index = Vec::new();
        let mut triangles = Vec::new();
        for t in &self.triangles {
            if t.iter().all(|&v| keep[v as usize]) {
                let mut nt = [0u32; 3];
                for k in 0..3 {
                    let v = t[k] as usize;
                    if new_index[v] == u32::MAX {
                        new_index[v] = old_index.len() as u32;
                        old_index.push(v as u32);
                    }
                    nt[k] = new_index[v];
                }
                triangles.push(nt);
            }
        }
        let positions = old_index
            .iter()
            .map(|&v| self.positions[v as usize])
            .collect();
        (Mesh::new(positions, triangles), old_index)
    }
}

#[cfg(test)]
mod tests {
    use super::primitives;

    #[test]
    fn renumbering_moves_vertices_and_keeps_the_surface() {
        let m = primitives::icosphere(2.0, 2);
        let n = m.n_vertices();
        let perm: Vec<u32> = (0..n as u32).map(|i| (i * 37 + 11) % n as u32).collect();
        let r = m
            .renumbered(&perm)
            .expect("37 is coprime with 162: a permutation");
        for old in 0..n {
            assert_eq!(r.positions[perm[old] as usize], m.positions[old]);
        }
        assert!((r.signed_volume() - m.signed_volume()).abs() < 1e-12 * m.signed_volume());
        assert_eq!(r.triangles[5], m.triangles[5].map(|v| perm[v as usize]));
        let mut twice = perm.clone();
        twice[1] = twice[0];
        assert!(m.renumbered(&twice).is_none(), "a repeated index");
        assert!(m.renumbered(&perm[1..]).is_none(), "too short");
        let mut out = perm;
        out[0] = n as u32;
        assert!(m.renumbered(&out).is_none(), "out of range");
    }
}
