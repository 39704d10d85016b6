//! Vertex and edge adjacency of a triangle mesh, and its connected components.

use super::Mesh;
use std::collections::HashMap;

/// Undirected edges with the triangles on each, and each vertex's neighbours (compressed rows).
#[derive(Debug, Clone)]
pub struct Adjacency {
    /// Unique undirected edges `(a, b)` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// For each edge, the number of triangles that use it (1: boundary, 2: manifold interior,
    /// more: non-manifold).
    pub edge_faces: Vec<u32>,
    /// `neighbours[offsets[v]..offsets[v + 1]]` are the vertices adjacent to `v`, sorted.
    pub offsets: Vec<usize>,
    /// Concatenated neighbour lists.
    pub neighbours: Vec<u32>,
}

/// The lengths of a mesh's unique edges, ascending, in mesh units: the edge statistics of
/// `shape-terra info` and the refinement's "too coarse or irregular" test.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeLengths(pub Vec<f64>);

impl EdgeLengths {
    /// The lengths of the unique edges of `mesh`.
    pub fn of(mesh: &Mesh) -> Self {
        let mut l: Vec<f64> = Adjacency::new(mesh)
            .edges
            .iter()
            .map(|e| {
                crate::geom::norm(crate::geom::sub(
                    mesh.positions[e[0] as usize],
                    mesh.positions[e[1] as usize],
                ))
            })
            .collect();
        l.sort_unstable_by(f64::total_cmp);
        Self(l)
    }

    /// The length at fraction `f` in [0, 1] of the sorted list (index `floor((n - 1) f)`, no
    /// interpolation); 0 for a mesh without edges.
    pub fn quantile(&self, f: f64) -> f64 {
        match self.0.len() {
            0 => 0.0,
            n => self.0[((n - 1) as f64 * f.clamp(0.0, 1.0)) as usize],
        }
    }

    /// The median (the mean of the two middle lengths for an even count); 0 when empty.
    pub fn median(&self) -> f64 {
        let (l, n) = (&self.0, self.0.len());
        match n {
            0 => 0.0,
            _ if n % 2 == 1 => l[n / 2],
            _ => 0.5 * (l[n / 2 - 1] + l[n / 2]),
        }
    }

    /// The mean length; 0 when empty.
    pub fn mean(&self) -> f64 {
        if self.0.is_empty() {
            0.0
        } else {
            self.0.iter().sum::<f64>() / self.0.len() as f64
        }
    }
}

impl Adjacency {
    /// Builds the adjacency of `mesh`. Triangles with a repeated corner contribute only their
    /// distinct edges. Indices must be in range (see [`super::validate`]).
    pub fn new(mesh: &Mesh) -> Self {
        let n = mesh.n_vertices();
        // Every triangle side as (smaller end, larger end), sorted, degenerate ones left out.
        let directed = super::halfedges::by_edge(mesh)
            .into_iter()
            .filter(|k| k.0 != k.1)
            .map(|k| [k.0, k.1]);
        let mut edges = Vec::new();
        let mut edge_faces = Vec::new();
        for e in directed {
            if edges.last() == Some(&e) {
                *edge_faces.last_mut().unwrap() += 1;
            } else {
                edges.push(e);
                edge_faces.push(1);
            }
        }
        let mut degree = vec![0usize; n + 1];
        for e in &edges {
            degree[e[0] as usize] += 1;
            degree[e[1] as usize] += 1;
        }
        let mut offsets = vec![0usize; n + 1];
        for v in 0..n {
            offsets[v + 1] = offsets[v] + degree[v];
        }
        let mut fill = offsets.clone();
        let mut neighbours = vec![0u32; offsets[n]];
        for e in &edges {
            let (a, b) = (e[0] as usize, e[1] as usize);
            neighbours[fill[a]] = e[1];
            fill[a] += 1;
            neighbours[fill[b]] = e[0];
            fill[b] += 1;
        }
        for v in 0..n {
            neighbours[offsets[v]..offsets[v + 1]].sort_unstable();
        }
        Self {
            edges,
            edge_faces,
            offsets,
            neighbours,
        }
    }

    /// The neighbours of vertex `v`.
    #[inline]
    pub fn of(&self, v: usize) -> &[u32] {
        &self.neighbours[self.offsets[v]..self.offsets[v + 1]]
    }

    /// Index of edge `(a, b)` in [`Self::edges`], if it exists.
    pub fn edge_index(&self, a: u32, b: u32) -> Option<usize> {
        let key = [a.min(b), a.max(b)];
        self.edges.binary_search(&key).ok()
    }

    /// Number of edges used by exactly one triangle.
    pub fn boundary_edges(&self) -> usize {
        self.edge_faces.iter().filter(|&&c| c == 1).count()
    }

    /// Number of edges used by more than two triangles.
    pub fn non_manifold_edges(&self) -> usize {
        self.edge_faces.iter().filter(|&&c| c > 2).count()
    }
}

/// Connected components over the triangles' edges: for each vertex its component id
/// (`u32::MAX` for a vertex no triangle uses), and the number of components. Components are
/// numbered by their smallest vertex, so the numbering is deterministic.
pub fn components(mesh: &Mesh) -> (Vec<u32>, usize) {
    let n = mesh.n_vertices();
    let mut sets = super::union_find::UnionFind::new(n);
    let mut used = vec![false; n];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
        for k in 1..3 {
            sets.union(t[0], t[k]);
        }
    }
    let mut id = vec![u32::MAX; n];
    let mut root_id: HashMap<u32, u32> = HashMap::new();
    for v in 0..n {
        if used[v] {
            let r = sets.find(v as u32);
            let next = root_id.len() as u32;
            id[v] = *root_id.entry(r).or_insert(next);
        }
    }
    let count = root_id.len();
    (id, count)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn closed_sphere_has_no_boundary_and_euler_two() {
        let m = primitives::icosphere(1.0, 2);
        let adj = Adjacency::new(&m);
        assert_eq!(adj.boundary_edges(), 0);
        assert_eq!(adj.non_manifold_edges(), 0);
        let chi = m.n_vertices() as i64 - adj.edges.len() as i64 + m.n_faces() as i64;
        assert_eq!(chi, 2);
    }

    #[test]
    fn two_disjoint_grids_are_two_components() {
        let a = primitives::grid(1.0, 1.0, 3, 3);
        let mut b = a.clone();
        let off = a.n_vertices() as u32;
        for p in &mut b.positions {
            p[2] += 5.0;
        }
        let mut m = a.clone();
        m.positions.extend(b.positions);
        m.triangles.extend(
            b.triangles
                .iter()
                .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
        );
        let (id, count) = components(&m);
        assert_eq!(count, 2);
        assert_eq!(id[0], 0);
        assert_eq!(id[off as usize], 1);
        let adj = Adjacency::new(&a);
        // A 3x3-cell grid has 12 boundary edges.
        assert_eq!(adj.boundary_edges(), 12);
    }
}
