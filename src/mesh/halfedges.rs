//! Halfedge connectivity of an indexed triangle mesh: halfedge `3 f + k` runs from corner `k`
//! to corner `k + 1` of triangle `f`, and its twin runs the other way in the neighbouring
//! triangle. Shared by the operator's intrinsic flips and the feature stage's faces and rims.

use super::Mesh;

/// The twin of a halfedge on a boundary or non-manifold edge.
pub const NO_TWIN: u32 = u32::MAX;

/// Triangle connectivity across edges.
#[derive(Debug, Clone)]
pub struct Halfedges {
    /// Twin halfedge, or [`NO_TWIN`] on boundary and non-manifold edges.
    pub twin: Vec<u32>,
}

impl Halfedges {
    /// Pairs the halfedges of `mesh`.
    pub fn new(mesh: &Mesh) -> Self {
        let nh = 3 * mesh.n_faces();
        let keyed = by_edge(mesh);
        let mut twin = vec![NO_TWIN; nh];
        let mut i = 0;
        while i < keyed.len() {
            let mut j = i + 1;
            while j < keyed.len() && keyed[j].0 == keyed[i].0 && keyed[j].1 == keyed[i].1 {
                j += 1;
            }
            if j - i == 2 {
                let (h1, h2) = (keyed[i].2, keyed[i + 1].2);
                if endpoints(mesh, h1).0 != endpoints(mesh, h2).0 {
                    twin[h1 as usize] = h2;
                    twin[h2 as usize] = h1;
                }
            }
            i = j;
        }
        Self { twin }
    }
}

/// Every halfedge as `(smaller end, larger end, halfedge)`, sorted: those of one edge next to
/// each other. A counting sort by the smaller end, then a sort of each vertex's few entries:
/// one sort of all of them was a tenth of a second per million vertices, its accesses
/// scattered over the whole array.
pub fn by_edge(mesh: &Mesh) -> Vec<(u32, u32, u32)> {
    let n = mesh.n_vertices();
    let nh = 3 * mesh.n_faces() as u32;
    let mut start = vec![0usize; n + 1];
    for h in 0..nh {
        let (a, b) = endpoints(mesh, h);
        start[a.min(b) as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut keyed = vec![(0u32, 0u32, 0u32); nh as usize];
    for h in 0..nh {
        let (a, b) = endpoints(mesh, h);
        let lo = a.min(b) as usize;
        keyed[fill[lo]] = (a.min(b), a.max(b), h);
        fill[lo] += 1;
    }
    for v in 0..n {
        keyed[start[v]..start[v + 1]].sort_unstable();
    }
    keyed
}

/// The halfedge after `h` in its triangle: `3 f + k` -> `3 f + (k + 1) % 3`. It starts where
/// `h` ends.
#[inline]
pub fn next(h: u32) -> u32 {
    if h % 3 == 2 { h - 2 } else { h + 1 }
}

/// The halfedge before `h` in its triangle: `3 f + k` -> `3 f + (k + 2) % 3`. It ends where
/// `h` starts.
#[inline]
pub fn prev(h: u32) -> u32 {
    if h % 3 == 0 { h + 2 } else { h - 1 }
}

/// Tail and head vertex of halfedge `h`.
#[inline]
pub fn endpoints(mesh: &Mesh, h: u32) -> (u32, u32) {
    let f = (h / 3) as usize;
    let k = (h % 3) as usize;
    let t = mesh.triangles[f];
    (t[k], t[(k + 1) % 3])
}

/// The vertex of `h`'s triangle opposite `h`.
#[inline]
pub fn opposite(mesh: &Mesh, h: u32) -> u32 {
    let f = (h / 3) as usize;
    let k = (h % 3) as usize;
    mesh.triangles[f][(k + 2) % 3]
}
