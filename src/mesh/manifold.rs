//! Non-manifold vertices and edges, found and split so that every later stage sees a manifold.
//!
//! A closed part that touches itself at a point (two blocks meeting at a corner) has a
//! *pinched* vertex: the triangles around it form more than one fan. One that touches itself
//! along a line (two blocks sharing an edge) has edges used by four triangles. Both are common
//! in STL exports of real parts, and both are refused by the refinement and confuse the
//! halfedge walks of the feature stage. [`split_non_manifold`] repairs them the way the
//! solid's own topology reads them:
//!
//! - the triangles around an edge used by more than two of them are sorted by angle around
//!   the edge and each triangle running `a -> b` is paired with its neighbour on its material
//!   side, which runs `b -> a` (for a closed, outward-oriented solid the material of a face
//!   whose halfedge runs along the edge lies on its clockwise side, seen down the edge): each
//!   pair bounds one wedge of material, so two blocks sharing an edge become two blocks;
//!   triangles left without a partner (an odd fin, an inconsistent orientation) are cut open
//!   along the edge;
//! - each vertex whose triangles then form several fans (over the paired edges) is duplicated,
//!   one copy per fan, at the same position.
//!
//! The result maps each of its vertices back to the input's ([`Split::to_original`]), so
//! results are reported on the input's own vertices.

use super::Mesh;
use super::halfedges::{endpoints, opposite};
use crate::geom::{dot, normalize, plane_basis, sub};

/// What [`split_non_manifold`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// The manifold mesh: the input's vertices, then one copy per extra fan.
    pub mesh: Mesh,
    /// For each vertex of [`Self::mesh`], the input vertex it stands for.
    pub to_original: Vec<u32>,
    /// Edges used by more than two triangles (each is split into pairs).
    pub split_edges: usize,
    /// Of the triangles around those edges, how many were left without a partner and cut
    /// open along the edge (an odd count, an inconsistent orientation).
    pub unpaired: usize,
    /// Input vertices duplicated (their triangles formed several fans once the edges were
    /// paired): the pinched vertices and the ends of the split edges.
    pub split_vertices: usize,
    /// Copies added (vertices of [`Self::mesh`] beyond the input's).
    pub copies: usize,
}

impl Split {
    /// Whether anything was split.
    pub fn changed(&self) -> bool {
        self.copies > 0 || self.split_edges > 0
    }
}

/// Union-find over the 3 F corners of a mesh (corner `3 f + k` is corner `k` of triangle `f`).
type Corners = crate::mesh::union_find::UnionFind;

/// The corner of triangle `h / 3` at vertex `v`.
fn corner_at(mesh: &Mesh, h: u32, v: u32) -> u32 {
    let f = h / 3;
    let t = mesh.triangles[f as usize];
    let k = t.iter().position(|&x| x == v).unwrap_or(0) as u32;
    3 * f + k
}

/// A halfedge keyed by its undirected edge: (smaller end, larger end, halfedge).
type Keyed = (u32, u32, u32);

/// The halfedges of `mesh` grouped by undirected edge: each group as a range of the returned
/// list, sorted by (smaller end, larger end, halfedge).
fn edge_groups(mesh: &Mesh) -> (Vec<Keyed>, Vec<(usize, usize)>) {
    let keyed = super::halfedges::by_edge(mesh);
    let mut groups = Vec::new();
    let mut i = 0;
    while i < keyed.len() {
        let mut j = i + 1;
        while j < keyed.len() && keyed[j].0 == keyed[i].0 && keyed[j].1 == keyed[i].1 {
            j += 1;
        }
        groups.push((i, j));
        i = j;
    }
    (keyed, groups)
}

/// Joins the corners at both ends of the edge that halfedges `h1` and `h2` share.
fn join(mesh: &Mesh, corners: &mut Corners, h1: u32, h2: u32) {
    let (a, b) = endpoints(mesh, h1);
    for v in [a, b] {
        corners.union(corner_at(mesh, h1, v), corner_at(mesh, h2, v));
    }
}

/// Pairs the halfedges around one edge used by more than two triangles, each `a -> b` one
/// with the `b -> a` one on its material side (see the module docs); returns the pairs.
fn pair_around_edge(mesh: &Mesh, a: u32, b: u32, hs: &[u32]) -> Vec<(u32, u32)> {
    let pa = mesh.positions[a as usize];
    let e = normalize(sub(mesh.positions[b as usize], pa));
    let (u, w) = plane_basis(e);
    let mut around: Vec<(f64, bool, u32)> = hs
        .iter()
        .map(|&h| {
            let c = sub(mesh.positions[opposite(mesh, h) as usize], pa);
            let theta = dot(c, w).atan2(dot(c, u));
            (theta, endpoints(mesh, h).0 == a, h)
        })
        .collect();
    around.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.2.cmp(&y.2)));
    let n = around.len();
    let mut taken = vec![false; n];
    let mut pairs = Vec::new();
    for i in 0..n {
        // A face running a -> b has its material clockwise: its predecessor in angle.
        let j = (i + n - 1) % n;
        if around[i].1 && !around[j].1 && !taken[i] && !taken[j] {
            taken[i] = true;
            taken[j] = true;
            pairs.push((around[i].2, around[j].2));
        }
    }
    pairs
}

/// Fans of corners: corners of one vertex are in the same fan when their triangles are
/// joined across edges. With `pair_edges`, an edge of more than two triangles joins them in
/// pairs (as [`split_non_manifold`] splits it); without, it joins all of them (so only
/// pinched vertices have several fans). Returns the union-find and the edge statistics
/// (edges of more than two triangles, triangles left unpaired).
fn fans(mesh: &Mesh, pair_edges: bool) -> (Corners, usize, usize) {
    let mut corners = Corners::new(3 * mesh.n_faces());
    let (keyed, groups) = edge_groups(mesh);
    let (mut non_manifold, mut unpaired) = (0, 0);
    let mut hs: Vec<u32> = Vec::new();
    for (i, j) in groups {
        hs.clear();
        hs.extend(keyed[i..j].iter().map(|k| k.2));
        match hs.len() {
            1 => {}
            // Two triangles: joined whatever their orientation (the refinement reports an
            // inconsistent one by name).
            2 => join(mesh, &mut corners, hs[0], hs[1]),
            n => {
                non_manifold += 1;
                if pair_edges {
                    let pairs = pair_around_edge(mesh, keyed[i].0, keyed[i].1, &hs);
                    unpaired += n - 2 * pairs.len();
                    for (h1, h2) in pairs {
                        join(mesh, &mut corners, h1, h2);
                    }
                } else {
                    for &h in &hs[1..] {
                        join(mesh, &mut corners, hs[0], h);
                    }
                }
            }
        }
    }
    (corners, non_manifold, unpaired)
}

/// The roots of each vertex's fans, in order of first corner: one per vertex, and the few
/// more of the vertices with several fans (flat arrays: a list per vertex was a million
/// allocations on a 1M-vertex mesh).
struct FanRoots {
    /// The root of the fan of each vertex's first corner (`u32::MAX` for an unused vertex).
    first: Vec<u32>,
    /// `(vertex, root)` of every further fan, by vertex, then in order of first corner.
    more: Vec<(u32, u32)>,
}

fn fan_roots(mesh: &Mesh, corners: &mut Corners) -> FanRoots {
    let mut first = vec![u32::MAX; mesh.n_vertices()];
    let mut more: Vec<(u32, u32)> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for c in 0..3 * mesh.n_faces() as u32 {
        let v = mesh.triangles[(c / 3) as usize][(c % 3) as usize];
        let r = corners.find(c);
        let f = &mut first[v as usize];
        if *f == u32::MAX {
            *f = r;
        } else if *f != r && seen.insert((v, r)) {
            more.push((v, r));
        }
    }
    // Stable: each vertex's further roots stay in order of first corner.
    more.sort_by_key(|&(v, _)| v);
    FanRoots { first, more }
}

impl FanRoots {
    /// Number of vertices with more than one fan.
    fn split_vertices(&self) -> usize {
        let mut n = 0;
        let mut last = u32::MAX;
        for &(v, _) in &self.more {
            if v != last {
                n += 1;
                last = v;
            }
        }
        n
    }
}

/// Counts of what makes a mesh non-manifold, for validation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NonManifold {
    /// Vertices whose triangles form more than one fan even when every edge joins all of its
    /// triangles (pinched vertices; the ends of a non-manifold edge are not counted for it).
    pub vertices: usize,
    /// Edges used by more than two triangles.
    pub edges: usize,
}

/// Counts the pinched vertices and the non-manifold edges of `mesh`.
pub fn non_manifold(mesh: &Mesh) -> NonManifold {
    let (mut corners, edges, _) = fans(mesh, false);
    let vertices = fan_roots(mesh, &mut corners).split_vertices();
    NonManifold { vertices, edges }
}

/// Splits the non-manifold edges and vertices of `mesh` (see the module docs). Triangles keep
/// their order and orientation; a manifold mesh comes back unchanged.
pub fn split_non_manifold(mesh: &Mesh) -> Split {
    let (mut corners, split_edges, unpaired) = fans(mesh, true);
    let roots = fan_roots(mesh, &mut corners);
    let mut positions = mesh.positions.clone();
    let mut to_original: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    let split_vertices = roots.split_vertices();
    // A vertex's first fan keeps its index, each further one gets a copy (by vertex, then in
    // order of first corner); the corners of a fan take its vertex.
    for &(v, _) in &roots.more {
        positions.push(mesh.positions[v as usize]);
        to_original.push(v);
    }
    let copies = roots.more.len();
    let triangles = if copies == 0 {
        mesh.triangles.clone()
    } else {
        let mut vertex_of_root = vec![u32::MAX; 3 * mesh.n_faces()];
        for (v, &r) in roots.first.iter().enumerate() {
            if r != u32::MAX {
                vertex_of_root[r as usize] = v as u32;
            }
        }
        for (i, &(_, r)) in roots.more.iter().enumerate() {
            vertex_of_root[r as usize] = (mesh.n_vertices() + i) as u32;
        }
        (0..mesh.n_faces() as u32)
            .map(|f| {
                let mut t = [0u32; 3];
                for (k, slot) in t.iter_mut().enumerate() {
                    let r = corners.find(3 * f + k as u32);
                    *slot = vertex_of_root[r as usize];
                }
                t
            })
            .collect()
    };
    Split {
        mesh: Mesh::new(positions, triangles),
        to_original,
        split_edges,
        unpaired,
        split_vertices,
        copies,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    /// A closed unit cube, outward oriented.
    fn unit_box() -> Mesh {
        let positions = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh::new(positions, triangles)
    }

    /// Two closed unit boxes (12 triangles each), the second moved by `offset`, sharing the
    /// vertices at equal positions.
    pub(crate) fn two_boxes(offset: [f64; 3]) -> Mesh {
        let a = unit_box();
        let mut positions = a.positions.clone();
        let mut triangles = a.triangles.clone();
        let mut index = Vec::new();
        for p in &a.positions {
            let q = [p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]];
            let at = positions.iter().position(|&x| x == q);
            index.push(at.unwrap_or_else(|| {
                positions.push(q);
                positions.len() - 1
            }) as u32);
        }
        for t in &a.triangles {
            triangles.push(t.map(|v| index[v as usize]));
        }
        Mesh::new(positions, triangles)
    }

    /// `halfedges::by_edge` (a counting sort) gives the order of one sort of all the
    /// halfedges, on a mesh with a non-manifold edge (four halfedges on it) and a scattered
    /// numbering.
    #[test]
    fn halfedges_by_edge_is_the_full_sort() {
        let mut m = two_boxes([1.0, 0.0, 0.0]);
        m.triangles.reverse();
        let n = m.n_vertices() as u32;
        for t in m.triangles.iter_mut() {
            *t = t.map(|v| (v * 5 + 3) % n);
        }
        let mut full: Vec<(u32, u32, u32)> = (0..3 * m.n_faces() as u32)
            .map(|h| {
                let (a, b) = endpoints(&m, h);
                (a.min(b), a.max(b), h)
            })
            .collect();
        full.sort_unstable();
        let by = crate::mesh::halfedges::by_edge(&m);
        assert_eq!(by, full);
        let (_, groups) = edge_groups(&m);
        assert!(
            groups.iter().any(|&(i, j)| j - i == 4),
            "no non-manifold edge"
        );
    }

    #[test]
    fn a_manifold_mesh_comes_back_unchanged() {
        let m = primitives::icosphere(1.0, 2);
        let s = split_non_manifold(&m);
        assert!(!s.changed());
        assert_eq!(s.mesh, m);
        assert_eq!(non_manifold(&m), NonManifold::default());
    }

    #[test]
    fn boxes_touching_at_a_corner_split_into_two_closed_boxes() {
        let m = two_boxes([1.0, 1.0, 1.0]);
        assert_eq!(m.n_vertices(), 15);
        assert_eq!(
            non_manifold(&m),
            NonManifold {
                vertices: 1,
                edges: 0
            }
        );
        let s = split_non_manifold(&m);
        assert_eq!((s.split_vertices, s.copies, s.split_edges), (1, 1, 0));
        assert_eq!(s.mesh.n_vertices(), 16);
        assert_eq!(crate::mesh::components(&s.mesh).1, 2);
        let v = crate::mesh::validate(&s.mesh).unwrap();
        assert_eq!((v.boundary_edges, v.non_manifold_edges), (0, 0));
        assert_eq!(non_manifold(&s.mesh), NonManifold::default());
        // The copy stands for the shared corner, at its position.
        let copy = s.mesh.n_vertices() - 1;
        let orig = s.to_original[copy] as usize;
        assert_eq!(s.mesh.positions[copy], m.positions[orig]);
        assert_eq!(m.positions[orig], [1.0, 1.0, 1.0]);
        assert!((s.mesh.signed_volume() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn boxes_sharing_an_edge_are_paired_by_material_and_split() {
        let m = two_boxes([1.0, 1.0, 0.0]);
        let v = crate::mesh::validate(&m).unwrap();
        assert_eq!(v.non_manifold_edges, 1);
        assert_eq!(
            non_manifold(&m),
            NonManifold {
                vertices: 0,
                edges: 1
            }
        );
        let s = split_non_manifold(&m);
        assert_eq!(
            (s.split_edges, s.unpaired, s.split_vertices, s.copies),
            (1, 0, 2, 2)
        );
        assert_eq!(crate::mesh::components(&s.mesh).1, 2, "the two boxes");
        let v = crate::mesh::validate(&s.mesh).unwrap();
        assert_eq!((v.boundary_edges, v.non_manifold_edges), (0, 0));
        // Each component is a closed box of volume 1: the pairing followed the material.
        let (comp, _) = crate::mesh::components(&s.mesh);
        for c in 0..2 {
            let keep: Vec<bool> = comp.iter().map(|&x| x == c).collect();
            let (part, _) = s.mesh.submesh(&keep);
            assert_eq!(part.n_faces(), 12);
            assert!((part.signed_volume() - 1.0).abs() < 1e-12);
        }
    }
}
