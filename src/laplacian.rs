//! Stage 1a: the discrete Laplace-Beltrami operator.
//!
//! The cotangent stiffness `W` and a diagonal mass `M` define the symmetric generalized
//! eigenproblem `W phi = lambda M phi`, with
//!
//! ```text
//! W_ij = -(cot a_ij + cot b_ij) / 2      (i != j, an edge)
//! W_ii = -sum_j W_ij
//! M_ii = S_i                              (the vertex's area, mixed Voronoi by default)
//! ```
//!
//! The paper's "area-normalised" operator `L_ij = (cot a_ij + cot b_ij) / (2 S_i)` (its
//! equation 3.6) is exactly `L = M^{-1} W`: solving the symmetric generalized problem instead
//! of the non-symmetric `L` keeps the eigenvectors `M`-orthonormal and lets a Cholesky-based
//! solver work. [`MassKind::Identity`] gives the plain cotangent matrix the paper compares to.
//!
//! **Scale.** The mass is divided by the total area, so the operator is that of the surface
//! scaled to unit area: eigenvalues and heat times are scale-invariant. A physical time is
//! `t * area` (squared mesh units), a physical eigenvalue `lambda / area`.
//!
//! **Robustness.** Raw CAD tessellations have long, skinny triangles with obtuse angles, whose
//! negative cotangents make `W` lose the maximum principle (heat can flow "uphill"). The
//! [`OperatorParams::intrinsic_delaunay`] option flips edges of the *intrinsic* triangulation
//! (edge lengths only, the surface is not changed) until every edge is locally Delaunay
//! (Bobenko and Springborn 2007), after which all cotangent weights are non-negative.

use crate::geom::{cross, norm, sub};
use crate::mesh::Mesh;
use crate::mesh::halfedges::next;
use faer::sparse::{SparseColMat, Triplet};

/// How the per-vertex area `S_i` (the mass) is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum MassKind {
    /// Mixed Voronoi area of Meyer et al. 2003: the Voronoi cell inside non-obtuse triangles,
    /// half or a quarter of the triangle otherwise. The paper's choice.
    #[default]
    MixedVoronoi,
    /// A third of the area of each incident triangle.
    Barycentric,
    /// No area: `M = I / n`, the plain (unnormalised) cotangent matrix, for comparison only.
    Identity,
}

/// Parameters of the operator.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct OperatorParams {
    /// Vertex area used as the mass. Default [`MassKind::MixedVoronoi`].
    pub mass: MassKind,
    /// Flip to the intrinsic Delaunay triangulation before computing weights. Default `false`
    /// (the paper's operator); the recognition pipeline turns it on for raw tessellations.
    pub intrinsic_delaunay: bool,
}

impl Default for OperatorParams {
    fn default() -> Self {
        Self {
            mass: MassKind::MixedVoronoi,
            intrinsic_delaunay: false,
        }
    }
}

/// Why an operator cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OperatorError {
    /// The mesh has zero total area.
    #[error("the mesh has zero area")]
    ZeroArea,
    /// A vertex used by the triangles has zero area (all its triangles are degenerate).
    #[error("vertex {0} has zero area: remove degenerate triangles first")]
    ZeroVertexArea(usize),
    /// A vertex is used by no triangle.
    #[error("vertex {0} is used by no triangle")]
    IsolatedVertex(usize),
}

/// The discrete operator: `W phi = lambda M phi` at unit area.
#[derive(Debug, Clone)]
pub struct Operator {
    /// Symmetric positive semi-definite cotangent stiffness, both triangles stored.
    pub stiffness: SparseColMat<usize, f64>,
    /// Diagonal mass, the vertex areas divided by the total area (sums to 1).
    pub mass: Vec<f64>,
    /// Total area of the mesh, in squared mesh units (the time and eigenvalue scale).
    pub area: f64,
    /// What building the operator found and did.
    pub info: OperatorInfo,
}

/// What building the operator found and did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OperatorInfo {
    /// Interior edges whose cotangent weight `(cot a + cot b) / 2` is negative (non-Delaunay
    /// edges); counted after the flips when `intrinsic_delaunay` is on. (A boundary edge
    /// opposite an obtuse angle keeps its negative weight: no flip can change it.)
    pub negative_weights: usize,
    /// Interior edges whose weight was negative before any flip.
    pub negative_weights_before: usize,
    /// Intrinsic edge flips performed.
    pub flips: usize,
}

impl Operator {
    /// Builds the operator of `mesh`. Every vertex must be used by a triangle of positive area
    /// (the pipeline drops unused vertices and degenerate triangles first).
    pub fn new(mesh: &Mesh, params: &OperatorParams) -> Result<Self, OperatorError> {
        let n = mesh.n_vertices();
        let mut tri = IntrinsicMesh::new(mesh);
        let negative_weights_before = tri.negative_edges();
        let flips = if params.intrinsic_delaunay {
            tri.flip_to_delaunay()
        } else {
            0
        };
        let negative_weights = tri.negative_edges();

        let mut triplets = Vec::with_capacity(4 * 3 * tri.n_faces());
        let mut diag = vec![0.0; n];
        let mut mass = vec![0.0; n];
        let mut used = vec![false; n];
        for f in 0..tri.n_faces() {
            let v = tri.face_vertices(f);
            let l = tri.face_lengths(f); // l[k] is opposite corner k
            let area = heron(l);
            for &x in &v {
                used[x as usize] = true;
            }
            if area <= 0.0 {
                continue;
            }
            let l2 = [l[0] * l[0], l[1] * l[1], l[2] * l[2]];
            // cot of the angle at corner k: (b^2 + c^2 - a^2) / (4 A), a opposite k.
            let cot = [
                (l2[1] + l2[2] - l2[0]) / (4.0 * area),
                (l2[2] + l2[0] - l2[1]) / (4.0 * area),
                (l2[0] + l2[1] - l2[2]) / (4.0 * area),
            ];
            for k in 0..3 {
                // The edge opposite corner k joins the other two corners.
                let (i, j) = (v[(k + 1) % 3] as usize, v[(k + 2) % 3] as usize);
                let w = 0.5 * cot[k];
                triplets.push(Triplet::new(i, j, -w));
                triplets.push(Triplet::new(j, i, -w));
                diag[i] += w;
                diag[j] += w;
            }
            match params.mass {
                MassKind::Barycentric | MassKind::Identity => {
                    for &x in &v {
                        mass[x as usize] += area / 3.0;
                    }
                }
                MassKind::MixedVoronoi => {
                    let obtuse = (0..3).find(|&k| cot[k] < 0.0);
                    for k in 0..3 {
                        let s = match obtuse {
                            None => {
                                // Voronoi area at corner k: (|kj|^2 cot i + |ki|^2 cot j) / 8,
                                // with |kj| the side opposite i.
                                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                                (l2[i] * cot[i] + l2[j] * cot[j]) / 8.0
                            }
                            Some(o) if o == k => area / 2.0,
                            Some(_) => area / 4.0,
                        };
                        mass[v[k] as usize] += s;
                    }
                }
            }
        }
        for v in 0..n {
            if !used[v] {
                return Err(OperatorError::IsolatedVertex(v));
            }
            triplets.push(Triplet::new(v, v, diag[v]));
        }
        let total: f64 = mass.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(OperatorError::ZeroArea);
        }
        if let Some(v) = mass.iter().position(|&m| m.is_nan() || m <= 0.0) {
            return Err(OperatorError::ZeroVertexArea(v));
        }
        if params.mass == MassKind::Identity {
            mass.iter_mut().for_each(|m| *m = 1.0 / n as f64);
        } else {
            mass.iter_mut().for_each(|m| *m /= total);
        }
        let stiffness = SparseColMat::try_new_from_triplets(n, n, &triplets)
            .expect("indices are in range by construction");
        Ok(Self {
            stiffness,
            mass,
            area: total,
            info: OperatorInfo {
                negative_weights,
                negative_weights_before,
                flips,
            },
        })
    }

    /// Number of vertices.
    pub fn n(&self) -> usize {
        self.mass.len()
    }

    /// `y = W x` for a dense vector.
    pub fn apply_stiffness(&self, x: &[f64]) -> Vec<f64> {
        let w = self.stiffness.as_ref();
        let mut y = vec![0.0; x.len()];
        for (j, &xj) in x[..w.ncols()].iter().enumerate() {
            let rows = w.row_idx_of_col_raw(j);
            let vals = w.val_of_col(j);
            for (&i, &v) in rows.iter().zip(vals) {
                y[i] += v * xj;
            }
        }
        y
    }
}

/// Area from the three side lengths (Heron, in the numerically stable form of Kahan).
fn heron(l: [f64; 3]) -> f64 {
    let mut s = l;
    s.sort_by(|a, b| b.total_cmp(a));
    let [a, b, c] = s;
    let p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    if p > 0.0 { 0.25 * p.sqrt() } else { 0.0 }
}

/// A triangulation known only by its edge lengths, on which edges can be flipped without
/// moving the surface (a halfedge structure: halfedge `3 f + k` runs from corner `k` to corner
/// `k + 1` of face `f`).
struct IntrinsicMesh {
    /// Tail vertex of each halfedge.
    tail: Vec<u32>,
    /// Opposite halfedge, or `u32::MAX` on a boundary or non-manifold edge (never flipped).
    twin: Vec<u32>,
    /// Length of each halfedge's edge.
    length: Vec<f64>,
}

const NONE: u32 = crate::mesh::halfedges::NO_TWIN;

impl IntrinsicMesh {
    fn new(mesh: &Mesh) -> Self {
        let nh = 3 * mesh.n_faces();
        let mut tail = Vec::with_capacity(nh);
        let mut length = Vec::with_capacity(nh);
        for (f, t) in mesh.triangles.iter().enumerate() {
            let p = mesh.corners(f);
            for k in 0..3 {
                tail.push(t[k]);
                length.push(norm(sub(p[(k + 1) % 3], p[k])));
            }
        }
        // Pair halfedges (a -> b) with (b -> a) of consistently oriented manifold edges; any
        // other edge stays unpaired and is never flipped.
        let twin = crate::mesh::halfedges::Halfedges::new(mesh).twin;
        Self { tail, twin, length }
    }

    fn n_faces(&self) -> usize {
        self.tail.len() / 3
    }

    fn face_vertices(&self, f: usize) -> [u32; 3] {
        [self.tail[3 * f], self.tail[3 * f + 1], self.tail[3 * f + 2]]
    }

    /// Side lengths, `l[k]` opposite corner `k` (that is, of halfedge `3 f + k + 1`).
    fn face_lengths(&self, f: usize) -> [f64; 3] {
        [
            self.length[3 * f + 1],
            self.length[3 * f + 2],
            self.length[3 * f],
        ]
    }

    /// cot of the angle opposite halfedge `h` in its face.
    fn cot_opposite(&self, h: u32) -> f64 {
        let a = self.length[h as usize];
        let b = self.length[next(h) as usize];
        let c = self.length[next(next(h)) as usize];
        let area = heron([a, b, c]);
        if area <= 0.0 {
            return 0.0;
        }
        (b * b + c * c - a * a) / (4.0 * area)
    }

    /// Cotangent weight of the edge of `h`, summed over its one or two faces.
    fn weight(&self, h: u32) -> f64 {
        let t = self.twin[h as usize];
        let w = self.cot_opposite(h);
        if t == NONE {
            0.5 * w
        } else {
            0.5 * (w + self.cot_opposite(t))
        }
    }

    fn negative_edges(&self) -> usize {
        (0..self.tail.len() as u32)
            .filter(|&h| {
                let t = self.twin[h as usize];
                t != NONE && h < t && self.weight(h) < -1e-12
            })
            .count()
    }

    /// Flips every interior edge whose cotangent weight is negative until none is left.
    /// Terminates (each flip lowers a bounded energy; Bobenko-Springborn); a cap of
    /// `50 * edges` guards against a floating-point cycle.
    fn flip_to_delaunay(&mut self) -> usize {
        let nh = self.tail.len();
        let mut stack: Vec<u32> = (0..nh as u32).collect();
        let mut queued = vec![true; nh];
        let mut flips = 0;
        let cap = 50 * nh;
        while let Some(h) = stack.pop() {
            queued[h as usize] = false;
            let t = self.twin[h as usize];
            if t == NONE || self.weight(h) >= -1e-12 {
                continue;
            }
            if !self.flip(h) {
                continue;
            }
            flips += 1;
            if flips > cap {
                break;
            }
            // The four outer edges of the quad may have become non-Delaunay.
            for e in [next(h), next(next(h)), next(t), next(next(t))] {
                for x in [e, self.twin[e as usize]] {
                    if x != NONE && !queued[x as usize] {
                        queued[x as usize] = true;
                        stack.push(x);
                    }
                }
            }
        }
        flips
    }

    /// Flips the edge of halfedge `h` inside the quad of its two faces. Returns false when the
    /// quad cannot be laid out (degenerate).
    fn flip(&mut self, h: u32) -> bool {
        let t = self.twin[h as usize];
        // Face 1: h = (a -> b), h1 = (b -> c), h2 = (c -> a). Face 2: t = (b -> a),
        // t1 = (a -> d), t2 = (d -> b). After the flip the diagonal joins c and d.
        let (h1, h2) = (next(h), next(next(h)));
        let (t1, t2) = (next(t), next(next(t)));
        let a = self.tail[h as usize];
        let b = self.tail[h1 as usize];
        let c = self.tail[h2 as usize];
        let d = self.tail[t2 as usize];
        let (lab, lbc, lca) = (
            self.length[h as usize],
            self.length[h1 as usize],
            self.length[h2 as usize],
        );
        let (lad, ldb) = (self.length[t1 as usize], self.length[t2 as usize]);
        // Lay the quad in the plane: a at the origin, b on the x axis, c above, d below.
        let ax = [0.0, 0.0, 0.0];
        let bx = [lab, 0.0, 0.0];
        let place = |r0: f64, r1: f64, up: bool| -> Option<[f64; 3]> {
            let x = (r0 * r0 - r1 * r1 + lab * lab) / (2.0 * lab);
            let y2 = r0 * r0 - x * x;
            (y2 > 0.0).then(|| [x, if up { y2.sqrt() } else { -y2.sqrt() }, 0.0])
        };
        let (Some(cx), Some(dx)) = (place(lca, lbc, true), place(lad, ldb, false)) else {
            return false;
        };
        // The flipped diagonal must lie inside the quad (both new triangles positively
        // oriented), which holds when a and b are on opposite sides of line cd.
        let side = |p: [f64; 3]| cross(sub(dx, cx), sub(p, cx))[2];
        let opposite = side(ax) * side(bx) < 0.0;
        if !opposite {
            return false;
        }
        let lcd = norm(sub(cx, dx));
        // New faces reuse the slots: face 1 = (c -> d, d -> b, b -> c) in h, h1, h2 and
        // face 2 = (d -> c, c -> a, a -> d) in t, t1, t2.
        let twin_h1 = self.twin[h1 as usize]; // was b->c
        let twin_h2 = self.twin[h2 as usize]; // was c->a
        let twin_t1 = self.twin[t1 as usize]; // was a->d
        let twin_t2 = self.twin[t2 as usize]; // was d->b
        self.tail[h as usize] = c;
        self.tail[h1 as usize] = d;
        self.tail[h2 as usize] = b;
        self.tail[t as usize] = d;
        self.tail[t1 as usize] = c;
        self.tail[t2 as usize] = a;
        self.length[h as usize] = lcd;
        self.length[h1 as usize] = ldb;
        self.length[h2 as usize] = lbc;
        self.length[t as usize] = lcd;
        self.length[t1 as usize] = lca;
        self.length[t2 as usize] = lad;
        let mut link = |x: u32, y: u32| {
            self.twin[x as usize] = y;
            if y != NONE {
                self.twin[y as usize] = x;
            }
        };
        link(h1, twin_t2);
        link(h2, twin_h1);
        link(t1, twin_h2);
        link(t2, twin_t1);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    /// x^T W x for a dense x.
    fn energy(op: &Operator, x: &[f64]) -> f64 {
        op.apply_stiffness(x)
            .iter()
            .zip(x)
            .map(|(a, b)| a * b)
            .sum()
    }

    #[test]
    fn constants_are_in_the_kernel_and_linear_functions_are_exact_on_a_plane() {
        let m = primitives::grid(2.0, 1.0, 8, 5);
        let op = Operator::new(&m, &OperatorParams::default()).unwrap();
        let ones = vec![1.0; m.n_vertices()];
        assert!(op.apply_stiffness(&ones).iter().all(|v| v.abs() < 1e-12));
        // Dirichlet energy of f = x on a 2 x 1 rectangle is |grad f|^2 * area = 2.
        let x: Vec<f64> = m.positions.iter().map(|p| p[0]).collect();
        assert!((energy(&op, &x) - 2.0).abs() < 1e-12);
        // W applied to a linear function vanishes at interior vertices.
        let wx = op.apply_stiffness(&x);
        for (v, p) in m.positions.iter().enumerate() {
            let interior = p[0] > 0.0 && p[0] < 2.0 && p[1] > 0.0 && p[1] < 1.0;
            if interior {
                assert!(wx[v].abs() < 1e-12, "vertex {v}: {}", wx[v]);
            }
        }
        assert!((op.area - 2.0).abs() < 1e-12);
        assert!((op.mass.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn mixed_voronoi_areas_sum_to_the_surface_area() {
        let m = primitives::icosphere(1.5, 3);
        for kind in [MassKind::MixedVoronoi, MassKind::Barycentric] {
            let op = Operator::new(
                &m,
                &OperatorParams {
                    mass: kind,
                    ..Default::default()
                },
            )
            .unwrap();
            assert!((op.area - m.area()).abs() < 1e-9 * m.area());
        }
    }

    #[test]
    fn intrinsic_delaunay_removes_negative_weights_and_keeps_energy_of_linear_functions() {
        // Two long thin triangles of a raw tessellation sharing their long side: a 10 x 1
        // rhombus cut along its long diagonal, with 168-degree angles opposite it.
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [10.0, 0.0, 0.0],
                [5.0, 0.5, 0.0],
                [5.0, -0.5, 0.0],
            ],
            vec![[0, 1, 2], [1, 0, 3]],
        );
        let plain = Operator::new(&m, &OperatorParams::default()).unwrap();
        let flipped = Operator::new(
            &m,
            &OperatorParams {
                intrinsic_delaunay: true,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(plain.info.negative_weights > 0);
        assert_eq!(flipped.info.negative_weights, 0);
        assert!(flipped.info.flips > 0);
        // Both operators are exact on linear functions over a flat domain: the Dirichlet
        // energy of x or y over the rhombus is its area, 5.
        for f in [|p: &[f64; 3]| p[0], |p: &[f64; 3]| p[1]] {
            let x: Vec<f64> = m.positions.iter().map(f).collect();
            assert!((energy(&plain, &x) - 5.0).abs() < 1e-9);
            assert!((energy(&flipped, &x) - 5.0).abs() < 1e-9);
        }
        // All off-diagonal entries of the flipped operator are <= 0 (the maximum principle);
        // the long diagonal is gone and the short one joins vertices 2 and 3.
        let w = flipped.stiffness.as_ref();
        assert_eq!(w.get(0, 1).copied().unwrap_or(0.0), 0.0);
        assert!(w.get(2, 3).copied().unwrap_or(0.0) < 0.0);
        for j in 0..w.ncols() {
            for (&i, &v) in w.row_idx_of_col_raw(j).iter().zip(w.val_of_col(j)) {
                if i != j {
                    assert!(v <= 1e-12, "W[{i},{j}] = {v}");
                }
            }
        }
    }

    #[test]
    fn operator_is_scale_and_rotation_invariant() {
        let m = primitives::icosphere(1.0, 2);
        let a = Operator::new(&m, &OperatorParams::default()).unwrap();
        let (c, s) = (0.6f64, 0.8f64);
        let mut r = m.clone();
        for p in &mut r.positions {
            *p = [
                3.0 * (c * p[0] - s * p[1]) + 7.0,
                3.0 * (s * p[0] + c * p[1]) - 2.0,
                3.0 * p[2] + 1.0,
            ];
        }
        let b = Operator::new(&r, &OperatorParams::default()).unwrap();
        for (x, y) in a.mass.iter().zip(&b.mass) {
            assert!((x - y).abs() < 1e-12);
        }
        let x: Vec<f64> = (0..m.n_vertices())
            .map(|i| (i as f64 * 0.37).sin())
            .collect();
        assert!((energy(&a, &x) - energy(&b, &x)).abs() < 1e-9 * energy(&a, &x));
        assert!((b.area / a.area - 9.0).abs() < 1e-9);
    }
}
