//! Checks a mesh before any numerics. Each finding is either handled downstream (open
//! boundaries get the natural Neumann condition of the cotangent operator; several components
//! are analysed separately; degenerate and duplicate triangles are dropped) or refused with a
//! [`MeshError`] that names the first offending vertex or triangle.

use super::{Adjacency, Mesh, components};
use serde::Serialize;

/// Why a mesh cannot be analysed at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The mesh has no triangle.
    #[error("the mesh has no triangles")]
    Empty,
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {value}")]
    NonFinite {
        /// Index of the vertex.
        vertex: usize,
        /// The offending value.
        value: f64,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {index}, but there are only {n_vertices} vertices"
    )]
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The offending vertex index.
        index: u64,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// Every triangle has zero area.
    #[error("all {0} triangles are degenerate (zero area)")]
    AllDegenerate(usize),
    /// More vertices than the `u32` indices can address.
    #[error("{0} vertices is more than this tool addresses (2^32 - 1)")]
    TooLarge(usize),
}

/// What [`validate`] found. Every count is reported by `shape-terra info`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Validation {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Connected components (over triangle edges).
    pub components: usize,
    /// Edges used by exactly one triangle (an open surface).
    pub boundary_edges: usize,
    /// Edges used by three or more triangles.
    pub non_manifold_edges: usize,
    /// Vertices whose triangles form more than one fan (the part touches itself at a point;
    /// the ends of a non-manifold edge are counted there, not here).
    pub non_manifold_vertices: usize,
    /// Triangles with a repeated corner or zero area (relative to the squared bounding-box
    /// diagonal, below 1e-14).
    pub degenerate_faces: usize,
    /// Triangles with the same three corners as an earlier one (in any order).
    pub duplicate_faces: usize,
    /// Vertices used by no triangle.
    pub unused_vertices: usize,
}

impl Validation {
    /// One line per finding worth a user's attention, for `shape-terra info`.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let mut say = |n: usize, what: &str, then: &str| {
            if n > 0 {
                w.push(format!("{n} {what}: {then}"));
            }
        };
        say(
            self.degenerate_faces,
            "degenerate (zero-area) triangles",
            "dropped before analysis (two corners at one point become one vertex)",
        );
        say(
            self.duplicate_faces,
            "duplicate triangles",
            "dropped before analysis",
        );
        say(
            self.non_manifold_edges,
            "non-manifold edges",
            "split for analysis, the triangles around each paired by orientation",
        );
        say(
            self.non_manifold_vertices,
            "non-manifold (pinched) vertices",
            "split for analysis, one copy per fan of triangles",
        );
        say(
            self.boundary_edges,
            "boundary edges",
            "open surface, free (Neumann) boundary condition",
        );
        say(self.unused_vertices, "unused vertices", "ignored");
        if self.components > 1 {
            w.push(format!(
                "{} connected components: each is analysed separately",
                self.components
            ));
        }
        w
    }
}

/// The refusals of [`validate`] alone, without its counts: what the pipeline and the remesher
/// need before they start (the counts take an adjacency, the components and the fans of
/// every vertex: called twice, they were 14% of a 1M-vertex recognition, measured with perf).
pub fn check(mesh: &Mesh) -> Result<(), MeshError> {
    refusals(mesh).map(|_| ())
}

/// The refusals of [`validate`]; the number of degenerate triangles when there are none.
fn refusals(mesh: &Mesh) -> Result<usize, MeshError> {
    let n = mesh.n_vertices();
    if n > u32::MAX as usize {
        return Err(MeshError::TooLarge(n));
    }
    for (v, p) in mesh.positions.iter().enumerate() {
        if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
            return Err(MeshError::NonFinite { vertex: v, value });
        }
    }
    for (f, t) in mesh.triangles.iter().enumerate() {
        if let Some(&i) = t.iter().find(|&&i| i as usize >= n) {
            return Err(MeshError::IndexOutOfRange {
                triangle: f,
                index: i as u64,
                n_vertices: n,
            });
        }
    }
    if mesh.triangles.is_empty() {
        return Err(MeshError::Empty);
    }
    let degenerate = degenerate_faces(mesh);
    let n_degenerate = degenerate.iter().filter(|&&d| d).count();
    if n_degenerate == mesh.n_faces() {
        return Err(MeshError::AllDegenerate(n_degenerate));
    }
    Ok(n_degenerate)
}

/// Validates `mesh`: refuses what cannot be analysed, counts the rest.
pub fn validate(mesh: &Mesh) -> Result<Validation, MeshError> {
    let n = mesh.n_vertices();
    let n_degenerate = refusals(mesh)?;
    let duplicate_faces = duplicate_faces(mesh).iter().filter(|&&d| d).count();
    let adj = Adjacency::new(mesh);
    let (_, n_components) = components(mesh);
    let mut used = vec![false; n];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    Ok(Validation {
        vertices: n,
        faces: mesh.n_faces(),
        components: n_components,
        boundary_edges: adj.boundary_edges(),
        non_manifold_edges: adj.non_manifold_edges(),
        non_manifold_vertices: super::manifold::non_manifold(mesh).vertices,
        degenerate_faces: n_degenerate,
        duplicate_faces,
        unused_vertices: used.iter().filter(|&&u| !u).count(),
    })
}

/// For each triangle, whether it is degenerate: a repeated corner, or an area below
/// `1e-14 * diag^2` where `diag` is the bounding-box diagonal (scale-free).
pub fn degenerate_faces(mesh: &Mesh) -> Vec<bool> {
    let diag = mesh.bbox().map_or(0.0, |b| b.diagonal());
    let eps = 1e-14 * diag * diag;
    mesh.triangles
        .iter()
        .enumerate()
        .map(|(f, t)| t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || mesh.face_area(f) <= eps)
        .collect()
}

/// For each triangle, whether an earlier triangle has the same corners (in any order).
pub fn duplicate_faces(mesh: &Mesh) -> Vec<bool> {
    // Sorted by corners, then index: a counting sort by the smallest corner, then a sort of
    // each vertex's few triangles (as `halfedges::by_edge` does for edges).
    let key = |t: &[u32; 3]| {
        let mut k = *t;
        k.sort_unstable();
        k
    };
    let n = mesh.n_vertices();
    let mut start = vec![0usize; n + 1];
    for t in &mesh.triangles {
        start[key(t)[0] as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut keyed: Vec<([u32; 3], usize)> = vec![([0; 3], 0); mesh.n_faces()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        let k = key(t);
        keyed[fill[k[0] as usize]] = (k, f);
        fill[k[0] as usize] += 1;
    }
    for v in 0..n {
        keyed[start[v]..start[v + 1]].sort_unstable();
    }
    let mut dup = vec![false; mesh.n_faces()];
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            dup[w[1].1] = true;
        }
    }
    dup
}

/// A copy of `mesh` without its degenerate and duplicate triangles (vertices kept, so indices
/// still refer to the input's own vertices).
pub fn cleaned(mesh: &Mesh) -> Mesh {
    // The corners of a degenerate triangle closer than 1e-6 of the bounding box diagonal are
    // at one point: they become one vertex (the lowest index), which takes that triangle and
    // its neighbours across those sides out and leaves the surface closed. Dropped alone, it
    // would leave a hole of three edges in a closed mesh: a Poisson reconstruction of a scan
    // held one triangle with sides of 7e-6 to 1.1e-5 mm on the rim of a through hole, whose
    // rim then ended on the hole, and the hole was not found.
    let diag = mesh.bbox().map_or(0.0, |b| b.diagonal());
    let degenerate = degenerate_faces(mesh);
    let mut to: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    fn root(to: &mut [u32], mut v: u32) -> u32 {
        while to[v as usize] != v {
            to[v as usize] = to[to[v as usize] as usize];
            v = to[v as usize];
        }
        v
    }
    let mut merged = false;
    for (f, t) in mesh.triangles.iter().enumerate() {
        if !degenerate[f] || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let p = |k: usize| mesh.positions[t[k] as usize];
        let len = |a: usize, b: usize| crate::geom::norm(crate::geom::sub(p(a), p(b)));
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            if len(a, b) <= 1e-6 * diag {
                let (x, y) = (root(&mut to, t[a]), root(&mut to, t[b]));
                if x != y {
                    to[x.max(y) as usize] = x.min(y);
                    merged = true;
                }
            }
        }
    }
    let remapped;
    let mesh = if merged {
        let triangles = mesh
            .triangles
            .iter()
            .map(|t| t.map(|v| root(&mut to, v)))
            .collect();
        remapped = Mesh::new(mesh.positions.clone(), triangles);
        &remapped
    } else {
        mesh
    };
    let degenerate = degenerate_faces(mesh);
    let duplicate = duplicate_faces(mesh);
    let triangles = mesh
        .triangles
        .iter()
        .enumerate()
        .filter(|(f, _)| !degenerate[*f] && !duplicate[*f])
        .map(|(_, t)| *t)
        .collect();
    Mesh::new(mesh.positions.clone(), triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn refuses_nan_and_out_of_range() {
        let mut m = primitives::grid(1.0, 1.0, 2, 2);
        m.positions[3][1] = f64::NAN;
        assert!(matches!(
            validate(&m),
            Err(MeshError::NonFinite { vertex: 3, .. })
        ));
        let mut m = primitives::grid(1.0, 1.0, 2, 2);
        m.triangles[5][2] = 99;
        assert!(matches!(
            validate(&m),
            Err(MeshError::IndexOutOfRange {
                triangle: 5,
                index: 99,
                ..
            })
        ));
        assert_eq!(validate(&Mesh::default()), Err(MeshError::Empty));
    }

    #[test]
    fn counts_degenerate_duplicate_and_non_manifold() {
        let mut m = primitives::grid(1.0, 1.0, 2, 2);
        let t = m.triangles[0];
        m.triangles.push([t[2], t[0], t[1]]); // duplicate, rotated
        m.triangles.push([0, 0, 1]); // repeated corner
        let v = validate(&m).unwrap();
        assert_eq!(v.duplicate_faces, 1);
        assert_eq!(v.degenerate_faces, 1);
        // The duplicate makes its three edges shared by 3 or 2+1 triangles.
        assert!(v.non_manifold_edges >= 1);
        let c = cleaned(&m);
        assert_eq!(c.n_faces(), 8);
        let v = validate(&c).unwrap();
        assert_eq!(
            (v.duplicate_faces, v.degenerate_faces, v.non_manifold_edges),
            (0, 0, 0)
        );
        assert_eq!(v.boundary_edges, 8);
        assert_eq!(v.components, 1);
    }

    #[test]
    fn a_sliver_with_two_corners_at_one_point_is_collapsed_not_cut_out() {
        // A closed icosahedron with one vertex doubled 1e-15 away: the triangle between the two
        // copies and a third corner is degenerate, and its neighbour across the short side is
        // too. Cleaned, the copies are one vertex and the surface is closed again.
        let mut m = primitives::icosphere(1.0, 0);
        let v = m.positions.len() as u32;
        let p = m.positions[0];
        m.positions.push([p[0] + 1e-15, p[1], p[2]]);
        // Re-point one of vertex 0's triangles at the copy, and close the gap by a sliver
        // pair (0, copy, x) and (copy, 0, y) across the two sides the re-pointed triangle
        // now leaves open.
        let f = m.triangles.iter().position(|t| t.contains(&0)).unwrap();
        let t = m.triangles[f];
        let k = t.iter().position(|&x| x == 0).unwrap();
        let (x, y) = (t[(k + 1) % 3], t[(k + 2) % 3]);
        m.triangles[f][k] = v;
        m.triangles.push([0, v, y]);
        m.triangles.push([v, 0, x]);
        let before = validate(&m).unwrap();
        assert_eq!(before.degenerate_faces, 2);
        assert_eq!(before.boundary_edges, 0);
        let c = cleaned(&m);
        let after = validate(&c).unwrap();
        assert_eq!(after.boundary_edges, 0, "{after:?}");
        assert_eq!(after.degenerate_faces, 0);
        assert_eq!(c.n_faces(), 20);
    }
}
