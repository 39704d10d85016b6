//! Isotropic remeshing (Botsch and Kobbelt, *A remeshing approach to multiresolution
//! modeling*, 2004) for meshes too coarse to carry a heat signature: a raw CAD tessellation
//! keeps only the boundary of each planar face (a block with two pockets can be 24 vertices
//! and long skinny triangles), while the paper's method worked on near-uniform meshes of
//! about 2 mm edges.
//!
//! Each iteration, with `L` the target edge length:
//! 1. split every edge longer than `4/3 L` at its midpoint (repeated until none is);
//! 2. collapse edges shorter than `4/5 L` when this makes no edge longer than `4/3 L`, keeps
//!    the mesh manifold (link condition) and turns no triangle over;
//! 3. flip edges where this brings the valences closer to 6 (4 on an open boundary);
//! 4. move every vertex in its tangent plane to the area-weighted centroid of its triangles,
//!    and project it back onto the input surface.
//!
//! Feature edges (dihedral angle above [`RemeshParams::sharp_angle_deg`], and open
//! boundaries) are kept exactly: they are never flipped, vertices on them slide only along
//! them (projected onto the input's own feature segments), and corners (where a feature line
//! ends, branches, or turns by more than the sharp angle) never move. Surface vertices are
//! projected onto the nearest input triangle of their own patch (the input triangles connected
//! without crossing a feature), so a planar CAD face stays exactly planar and every output
//! vertex lies on the input surface up to rounding.
//!
//! Input vertices are kept at their exact positions when [`RemeshParams::pin`] says so
//! (by default corners and every vertex on a feature line), and the output lists the
//! surviving input vertices first, in input order. [`Remeshed`] maps results back to the
//! input's own vertices ([`Remeshed::labels_to_input`]) and regions forward
//! ([`Remeshed::region_to_output`]).

mod bvh;
#[cfg(test)]
mod tests;
mod topology;

use super::halfedges::{next, prev};
use super::validate::cleaned;
use super::{Adjacency, Mesh, MeshError, check};
use crate::geom::{
    SharpAngle, add, closest_on_segment, closest_on_triangle, dot, norm, scale, sub,
};
use bvh::{Bvh, bounds_of};
use std::time::Instant;
use topology::{BuildError, Kind, NONE, Work, area_vec, face};

/// Target edge length of the remeshed surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EdgeLength {
    /// A fraction of the bounding-box diagonal (scale-free). The default 0.02 gives a 100 mm
    /// part edges of about 2 mm, the near-uniform meshes the paper found to work, and a cube
    /// about 6 000 vertices: enough to resolve pockets, within what the spectrum stage solves
    /// in seconds.
    RelativeToDiagonal(f64),
    /// In mesh units (usually millimetres).
    Absolute(f64),
}

impl Default for EdgeLength {
    fn default() -> Self {
        EdgeLength::RelativeToDiagonal(0.02)
    }
}

/// Which input vertices must survive remeshing at their exact positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pinning {
    /// Only corners (feature lines ending, branching or turning sharply). Other vertices,
    /// also those on feature lines, may slide and be collapsed: best triangles on inputs
    /// that are already finer than the target.
    Corners,
    /// Corners and every vertex on a feature line or open boundary (the default): on a CAD
    /// tessellation these are all of its vertices but those inside curved faces, so results
    /// map back exactly.
    #[default]
    Features,
    /// Every input vertex: the remesher only adds vertices (and moves the added ones).
    All,
}

/// Parameters of [`remesh`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RemeshParams {
    /// Target edge length (default 2% of the bounding-box diagonal).
    pub target_edge: EdgeLength,
    /// Split / collapse / flip / relax rounds (default 5; Botsch and Kobbelt found 5 to 10
    /// enough, and a coarse CAD input is already near its final form after 3).
    pub iterations: usize,
    /// Edges whose faces meet at a dihedral angle above this (degrees between the two face
    /// normals) are feature edges, kept exactly (default 40: a 45 degree chamfer is a
    /// feature, the facets of a cylinder tessellated with 10 or more segments are not).
    pub sharp_angle_deg: f64,
    /// Which input vertices are kept at their exact positions (default [`Pinning::Features`]).
    pub pin: Pinning,
    /// Refuse targets that would give more vertices than this (default 5 000 000: about the
    /// memory of a few hundred megabytes), instead of running out of memory on a tiny target.
    pub max_vertices: usize,
}

impl Default for RemeshParams {
    fn default() -> Self {
        Self {
            target_edge: EdgeLength::default(),
            iterations: 5,
            sharp_angle_deg: 40.0,
            pin: Pinning::default(),
            max_vertices: 5_000_000,
        }
    }
}

/// Why a mesh cannot be remeshed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RemeshError {
    /// The mesh failed validation (empty, non-finite coordinates, bad indices, ...).
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// An edge is shared by more than two triangles.
    #[error("edge ({a}, {b}) is shared by {faces} triangles: the remesher needs a manifold mesh")]
    NonManifoldEdge {
        /// One end (input vertex index).
        a: u32,
        /// The other end.
        b: u32,
        /// Number of triangles on it.
        faces: u32,
    },
    /// Two triangles run along the same edge in the same direction.
    #[error(
        "the two triangles on edge ({a}, {b}) have opposite orientations: orient the mesh \
         consistently first"
    )]
    InconsistentOrientation {
        /// One end (input vertex index).
        a: u32,
        /// The other end.
        b: u32,
    },
    /// The triangles around a vertex form several fans (two surfaces touching at a point).
    #[error("the triangles around vertex {vertex} form more than one fan (non-manifold vertex)")]
    NonManifoldVertex {
        /// Input vertex index.
        vertex: u32,
    },
    /// The target edge length is not a positive finite number.
    #[error("target edge length {0} is not a positive finite number")]
    InvalidEdgeLength(f64),
    /// The sharp angle is outside (0, 180) degrees.
    #[error("sharp angle {0} degrees is not in (0, 180)")]
    InvalidSharpAngle(f64),
    /// The target edge is so small that the output would be huge.
    #[error(
        "target edge {edge} would give about {estimated} vertices, more than the limit {limit}"
    )]
    TooManyVertices {
        /// Target edge length, mesh units.
        edge: f64,
        /// Estimated output vertex count.
        estimated: usize,
        /// [`RemeshParams::max_vertices`].
        limit: usize,
    },
    /// Per-vertex values of the wrong length.
    #[error("{got} values given for {expected} vertices")]
    LabelCount {
        /// Values given.
        got: usize,
        /// Vertices expected.
        expected: usize,
    },
    /// An input vertex index out of range.
    #[error("input vertex {index} out of range ({n_vertices} input vertices)")]
    VertexOutOfRange {
        /// The index given.
        index: u32,
        /// Number of input vertices.
        n_vertices: usize,
    },
}

/// Where an output vertex lies on the input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// Exactly at this input vertex's position.
    Vertex(u32),
    /// On the input feature edge between these two input vertices.
    Edge([u32; 2]),
    /// On this input triangle (index into the input's triangles).
    Face(u32),
}

/// What [`remesh`] did.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct RemeshInfo {
    /// Target edge length used, mesh units.
    pub target_edge: f64,
    /// Input feature edges (sharp or open boundary).
    pub feature_edges: usize,
    /// Input corners (fixed vertices where feature lines end, branch or turn).
    pub corners: usize,
    /// Surface patches (input triangles connected without crossing a feature).
    pub patches: usize,
    /// Feature lines (chains of feature edges between corners, or closed loops).
    pub lines: usize,
    /// Edge splits, collapses and flips performed, over all iterations.
    pub splits: usize,
    /// See `splits`.
    pub collapses: usize,
    /// See `splits`.
    pub flips: usize,
    /// Wall-clock time, seconds.
    pub seconds: f64,
}

/// A remeshed surface and its relation to the input.
#[derive(Debug, Clone)]
pub struct Remeshed {
    /// The new mesh. Surviving input vertices come first, in input order.
    pub mesh: Mesh,
    /// For each output vertex, where it lies on the input.
    pub origin: Vec<Origin>,
    /// For each input vertex, the output vertex at its position (see [`Origin::Vertex`]), or
    /// for one removed by a collapse the nearest output vertex among the one it was merged
    /// into and that vertex's neighbours (so on the same surface), or for a vertex no
    /// triangle uses the nearest output vertex.
    pub input_to_output: Vec<u32>,
    /// What was done.
    pub info: RemeshInfo,
    input_triangles: Vec<[u32; 3]>,
}

impl Remeshed {
    /// Per-input-vertex values from per-output-vertex `labels` (for instance the heat
    /// retention level computed on the remeshed surface): each input vertex takes the value
    /// of [`Self::input_to_output`].
    pub fn labels_to_input<T: Clone>(&self, labels: &[T]) -> Result<Vec<T>, RemeshError> {
        if labels.len() != self.mesh.n_vertices() {
            return Err(RemeshError::LabelCount {
                got: labels.len(),
                expected: self.mesh.n_vertices(),
            });
        }
        Ok(self
            .input_to_output
            .iter()
            .map(|&o| labels[o as usize].clone())
            .collect())
    }

    /// The output vertices in the region spanned by a subset of input vertices (a region of
    /// interest): those at a vertex of the subset, on an input feature edge with both ends in
    /// it, or on an input triangle with all three corners in it. Sorted.
    pub fn region_to_output(&self, input_vertices: &[u32]) -> Result<Vec<u32>, RemeshError> {
        let n = self.input_to_output.len();
        let mut inside = vec![false; n];
        for &v in input_vertices {
            if v as usize >= n {
                return Err(RemeshError::VertexOutOfRange {
                    index: v,
                    n_vertices: n,
                });
            }
            inside[v as usize] = true;
        }
        let is = |v: u32| inside[v as usize];
        Ok((0..self.origin.len() as u32)
            .filter(|&o| match self.origin[o as usize] {
                Origin::Vertex(v) => is(v),
                Origin::Edge([a, b]) => is(a) && is(b),
                Origin::Face(f) => self.input_triangles[f as usize].iter().all(|&v| is(v)),
            })
            .collect())
    }
}

/// The input surface that vertices are projected back onto.
struct Surface {
    pos: Vec<[f64; 3]>,
    tri: Vec<[u32; 3]>,
    /// Feature segments (input vertex pairs).
    segs: Vec<[u32; 2]>,
    patch_bvh: Vec<Bvh>,
    line_bvh: Vec<Bvh>,
}

impl Surface {
    fn on_patch(&self, patch: u32, p: [f64; 3]) -> Option<(u32, [f64; 3])> {
        self.patch_bvh.get(patch as usize)?.nearest(p, |t, p| {
            let t = self.tri[t as usize];
            closest_on_triangle(
                p,
                self.pos[t[0] as usize],
                self.pos[t[1] as usize],
                self.pos[t[2] as usize],
            )
        })
    }

    fn on_line(&self, line: u32, p: [f64; 3]) -> Option<(u32, [f64; 3])> {
        self.line_bvh.get(line as usize)?.nearest(p, |s, p| {
            let s = self.segs[s as usize];
            closest_on_segment(p, self.pos[s[0] as usize], self.pos[s[1] as usize])
        })
    }
}

/// Remeshes `mesh` to near-uniform triangles of the target edge length, keeping its feature
/// edges and corners, and maps the result back to the input. Degenerate and duplicate input
/// triangles are dropped first; the rest must be manifold and consistently oriented.
pub fn remesh(mesh: &Mesh, params: &RemeshParams) -> Result<Remeshed, RemeshError> {
    let start = Instant::now();
    let angle = params.sharp_angle_deg;
    if !(angle > 0.0 && angle < 180.0) {
        return Err(RemeshError::InvalidSharpAngle(angle));
    }
    check(mesh)?;
    let clean = cleaned(mesh);
    let diag = clean.bbox().map_or(0.0, |b| b.diagonal());
    let l = match params.target_edge {
        EdgeLength::RelativeToDiagonal(f) => f * diag,
        EdgeLength::Absolute(l) => l,
    };
    if !(l.is_finite() && l > 0.0) {
        return Err(RemeshError::InvalidEdgeLength(l));
    }
    // An equilateral triangle of side L has area sqrt(3)/4 L^2; a closed mesh has about
    // twice as many triangles as vertices.
    let estimated = clean.area() / (3f64.sqrt() / 4.0 * l * l) / 2.0;
    if estimated > params.max_vertices as f64 {
        return Err(RemeshError::TooManyVertices {
            edge: l,
            estimated: estimated.min(usize::MAX as f64) as usize,
            limit: params.max_vertices,
        });
    }
    let adj = Adjacency::new(&clean);
    if let Some(e) = adj.edge_faces.iter().position(|&c| c > 2) {
        return Err(RemeshError::NonManifoldEdge {
            a: adj.edges[e][0],
            b: adj.edges[e][1],
            faces: adj.edge_faces[e],
        });
    }
    let work = Work::build(&clean).map_err(|e| match e {
        BuildError::SameDirection(a, b) => RemeshError::InconsistentOrientation { a, b },
        BuildError::NotAFan(v) => RemeshError::NonManifoldVertex { vertex: v },
    })?;
    let mut r = Remesher::new(work, &clean, l, params);
    for _ in 0..params.iterations {
        r.info.splits += r.split_long();
        r.info.collapses += r.collapse_short();
        r.info.flips += r.flip_valence();
        r.relax();
    }
    let mut out = r.finish(&clean);
    out.info.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

struct Remesher {
    w: Work,
    s: Surface,
    n_input: usize,
    lo2: f64,
    hi2: f64,
    /// Twice the smallest triangle area accepted, squared mesh units.
    area_eps: f64,
    /// The sharp angle: feature edges are sharper, and a flip may not create a dihedral
    /// beyond it.
    sharp: SharpAngle,
    info: RemeshInfo,
    ring: Vec<u32>,
    ring2: Vec<u32>,
    nb: Vec<u32>,
    nb2: Vec<u32>,
}

impl Remesher {
    /// Finds the feature edges, corners, feature lines and patches of the input and sets up
    /// the working mesh and the projection surface.
    fn new(mut w: Work, clean: &Mesh, l: f64, params: &RemeshParams) -> Self {
        let nf = clean.n_faces();
        let nv = clean.n_vertices();
        let sharp = SharpAngle::new(params.sharp_angle_deg);
        let normals: Vec<[f64; 3]> = (0..nf).map(|f| clean.face_normal(f)).collect();
        // Feature edges, once each: (halfedge, a, b).
        let mut feat: Vec<(u32, u32, u32)> = Vec::new();
        for h in 0..3 * nf as u32 {
            let t = w.twin[h as usize];
            if t != NONE && t < h {
                continue;
            }
            let sharp =
                t == NONE || sharp.is_sharp(normals[face(h) as usize], normals[face(t) as usize]);
            if sharp {
                feat.push((h, w.org(h), w.dst(h)));
            }
        }
        let mut at: Vec<Vec<u32>> = vec![Vec::new(); nv];
        for (i, &(_, a, b)) in feat.iter().enumerate() {
            at[a as usize].push(i as u32);
            at[b as usize].push(i as u32);
        }
        let mut corner = vec![false; nv];
        for v in 0..nv {
            let e = &at[v];
            corner[v] = match e.len() {
                0 => false,
                2 => {
                    let other = |i: u32| {
                        let (_, a, b) = feat[i as usize];
                        if a as usize == v { b } else { a }
                    };
                    let p = clean.positions[v];
                    let d1 = crate::geom::normalize(sub(p, clean.positions[other(e[0]) as usize]));
                    let d2 = crate::geom::normalize(sub(clean.positions[other(e[1]) as usize], p));
                    sharp.is_sharp(d1, d2)
                }
                _ => true,
            };
        }
        // Feature lines: chains of feature edges through non-corner vertices.
        let mut line_of = vec![NONE; feat.len()];
        let mut line_segs: Vec<Vec<u32>> = Vec::new();
        let mut stack = Vec::new();
        for e0 in 0..feat.len() {
            if line_of[e0] != NONE {
                continue;
            }
            let id = line_segs.len() as u32;
            line_segs.push(Vec::new());
            line_of[e0] = id;
            stack.push(e0 as u32);
            while let Some(e) = stack.pop() {
                line_segs[id as usize].push(e);
                let (_, a, b) = feat[e as usize];
                for v in [a, b] {
                    if corner[v as usize] {
                        continue;
                    }
                    for &e2 in &at[v as usize] {
                        if line_of[e2 as usize] == NONE {
                            line_of[e2 as usize] = id;
                            stack.push(e2);
                        }
                    }
                }
            }
        }
        for (i, &(h, _, _)) in feat.iter().enumerate() {
            w.hline[h as usize] = line_of[i];
            let t = w.twin[h as usize];
            if t != NONE {
                w.hline[t as usize] = line_of[i];
            }
        }
        // Patches: triangles connected across non-feature edges.
        let mut patch = vec![NONE; nf];
        let mut n_patches = 0u32;
        let mut fstack = Vec::new();
        for f0 in 0..nf {
            if patch[f0] != NONE {
                continue;
            }
            patch[f0] = n_patches;
            fstack.push(f0 as u32);
            while let Some(f) = fstack.pop() {
                for k in 0..3 {
                    let h = 3 * f + k;
                    let t = w.twin[h as usize];
                    if t != NONE && w.hline[h as usize] == NONE && patch[face(t) as usize] == NONE {
                        patch[face(t) as usize] = n_patches;
                        fstack.push(face(t));
                    }
                }
            }
            n_patches += 1;
        }
        w.fpatch = patch.clone();
        for v in 0..nv {
            let on_feature = !at[v].is_empty();
            w.kind[v] = if corner[v]
                || params.pin == Pinning::All
                || (params.pin == Pinning::Features && on_feature)
            {
                Kind::Fixed
            } else if on_feature {
                Kind::Crease
            } else {
                Kind::Smooth
            };
            if on_feature {
                w.vline[v] = line_of[at[v][0] as usize];
            }
        }
        let pos = clean.positions.clone();
        let tri = clean.triangles.clone();
        let mut patch_items: Vec<Vec<u32>> = vec![Vec::new(); n_patches as usize];
        for f in 0..nf {
            patch_items[patch[f] as usize].push(f as u32);
        }
        let patch_bvh = patch_items
            .into_iter()
            .map(|items| {
                Bvh::new(items, |t| {
                    let t = tri[t as usize];
                    bounds_of(&[pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]])
                })
            })
            .collect();
        let segs: Vec<[u32; 2]> = feat.iter().map(|&(_, a, b)| [a, b]).collect();
        let line_bvh = line_segs
            .iter()
            .map(|items| {
                Bvh::new(items.clone(), |s| {
                    let s = segs[s as usize];
                    bounds_of(&[pos[s[0] as usize], pos[s[1] as usize]])
                })
            })
            .collect();
        let info = RemeshInfo {
            target_edge: l,
            feature_edges: feat.len(),
            corners: corner.iter().filter(|&&c| c).count(),
            patches: n_patches as usize,
            lines: line_segs.len(),
            ..Default::default()
        };
        Remesher {
            w,
            s: Surface {
                pos,
                tri,
                segs,
                patch_bvh,
                line_bvh,
            },
            n_input: nv,
            lo2: (0.8 * l) * (0.8 * l),
            hi2: (4.0 / 3.0 * l) * (4.0 / 3.0 * l),
            area_eps: 1e-10 * l * l,
            sharp,
            info,
            ring: Vec::new(),
            ring2: Vec::new(),
            nb: Vec::new(),
            nb2: Vec::new(),
        }
    }

    /// `p` projected onto the input: onto feature line `line` for a crease vertex, else onto
    /// surface patch `patch`.
    fn project(&self, kind: Kind, line: u32, patch: u32, p: [f64; 3]) -> [f64; 3] {
        let q = match kind {
            Kind::Fixed => None,
            Kind::Crease => self.s.on_line(line, p),
            Kind::Smooth => self.s.on_patch(patch, p),
        };
        q.map_or(p, |(_, q)| q)
    }

    fn rank(&self, v: u32) -> u8 {
        match self.w.kind[v as usize] {
            Kind::Fixed => 3,
            Kind::Crease => 2,
            Kind::Smooth => 1,
        }
    }

    /// Splits every edge longer than `4/3 L` at its midpoint, longest first, until none is
    /// left. (A pass over triangle slots instead would never reach an edge whose triangles
    /// keep moving to new slots as their other edges are split.)
    fn split_long(&mut self) -> usize {
        let mut total = 0;
        let mut cand: Vec<(f64, u32, u32, u32)> = Vec::new();
        loop {
            cand.clear();
            for h in 0..self.w.twin.len() as u32 {
                if !self.w.falive[face(h) as usize] {
                    continue;
                }
                let t = self.w.twin[h as usize];
                let l2 = self.w.len2(h);
                if (t == NONE || h < t) && l2 > self.hi2 {
                    cand.push((l2, h, self.w.org(h), self.w.dst(h)));
                }
            }
            if cand.is_empty() {
                break;
            }
            cand.sort_unstable_by(|x, y| y.0.total_cmp(&x.0));
            for &(_, h0, a, b) in &cand {
                // The recorded halfedge, unless a split has reused its slot since.
                let w = &self.w;
                let h = if w.falive[face(h0) as usize] && w.org(h0) == a && w.dst(h0) == b {
                    h0
                } else if let Some(h) = w.find_edge(a, b, &mut self.ring) {
                    h
                } else {
                    continue;
                };
                if self.w.len2(h) <= self.hi2 {
                    continue;
                }
                let mid = scale(add(self.w.p(a), self.w.p(b)), 0.5);
                let line = self.w.hline[h as usize];
                let kind = if line != NONE {
                    Kind::Crease
                } else {
                    Kind::Smooth
                };
                let q = self.project(kind, line, self.w.fpatch[face(h) as usize], mid);
                self.w.split(h, q, kind, line);
                total += 1;
            }
        }
        total
    }

    /// Collapses edges shorter than `4/5 L` where allowed (one pass per call, twice).
    fn collapse_short(&mut self) -> usize {
        let mut total = 0;
        for _ in 0..2 {
            let n = self.w.twin.len() as u32;
            let mut count = 0;
            for h in 0..n {
                if !self.w.falive[face(h) as usize] {
                    continue;
                }
                let t = self.w.twin[h as usize];
                if (t != NONE && t < h) || self.w.len2(h) >= self.lo2 {
                    continue;
                }
                let (a, b) = (self.w.org(h), self.w.dst(h));
                let (ra, rb) = (self.rank(a), self.rank(b));
                // Remove the less constrained end; between equals, keep input vertices.
                let order = if ra < rb {
                    [(a, b), (NONE, NONE)]
                } else if rb < ra {
                    [(b, a), (NONE, NONE)]
                } else if (a as usize) < self.n_input && (b as usize) >= self.n_input {
                    [(b, a), (a, b)]
                } else {
                    [(a, b), (b, a)]
                };
                for (rem, keep) in order {
                    if rem != NONE && self.collapse_ok(h, rem, keep) {
                        // `collapse_ok` leaves the ring of `rem` in `self.ring`.
                        self.w.collapse(rem, keep, &self.ring);
                        count += 1;
                        break;
                    }
                }
            }
            total += count;
            if count == 0 {
                break;
            }
        }
        total
    }

    /// Whether edge `h` (between `rem` and `keep`) may be collapsed into `keep`. When it may,
    /// `self.ring` holds the ring of `rem` ([`Work::ring`]) on return.
    fn collapse_ok(&mut self, h: u32, rem: u32, keep: u32) -> bool {
        let w = &self.w;
        let feature = w.is_feature(h);
        match w.kind[rem as usize] {
            Kind::Fixed => return false,
            Kind::Crease if !feature => return false,
            Kind::Smooth if feature => return false,
            _ => {}
        }
        let t = w.twin[h as usize];
        // A triangle with two feature edges besides this one would vanish with its features.
        for x in [h, t] {
            if x != NONE && w.is_feature(next(x)) && w.is_feature(prev(x)) {
                return false;
            }
        }
        let c = w.opposite(h);
        let d = if t != NONE { w.opposite(t) } else { NONE };
        let br = w.neighbours(rem, &mut self.ring, &mut self.nb);
        let bk = w.neighbours(keep, &mut self.ring2, &mut self.nb2);
        if t != NONE && br && bk {
            return false;
        }
        // Link condition: the only common neighbours are the two opposite vertices.
        if self
            .nb
            .iter()
            .any(|x| *x != c && *x != d && self.nb2.contains(x))
        {
            return false;
        }
        for x in [c, d] {
            if x == NONE {
                continue;
            }
            let (val, b) = w.valence(x, &mut self.ring2);
            if (!b && val <= 3) || (b && val <= 2) {
                return false;
            }
        }
        let pk = w.p(keep);
        for &x in &self.nb {
            if x != keep {
                let e = sub(w.p(x), pk);
                if dot(e, e) > self.hi2 {
                    return false;
                }
            }
        }
        // `self.ring` still holds the ring of `rem` (from `neighbours` above), which the
        // caller passes on to the collapse.
        for &hh in &self.ring {
            let f = face(hh);
            if w.tri[f as usize].contains(&keep) {
                continue;
            }
            let t = w.tri[f as usize];
            let n0 = area_vec(w.p(t[0]), w.p(t[1]), w.p(t[2]));
            let n1 = w.moved_area_vec(f, rem, pk);
            let l1 = norm(n1);
            if l1 < self.area_eps || dot(n0, n1) < 0.5 * norm(n0) * l1 {
                return false;
            }
        }
        true
    }

    /// The valence a vertex should have: 6 inside, 4 on an open boundary, and at a corner the
    /// number of 60 degree angles its triangles span (plus one on a boundary).
    fn target_valence(&mut self, v: u32, boundary: bool) -> i64 {
        if self.w.kind[v as usize] != Kind::Fixed {
            return if boundary { 4 } else { 6 };
        }
        self.w.ring(v, &mut self.ring2);
        let p = self.w.p(v);
        let mut sum = 0.0;
        for &h in &self.ring2 {
            let a = sub(self.w.p(self.w.dst(h)), p);
            let b = sub(self.w.p(self.w.org(prev(h))), p);
            sum += norm(crate::geom::cross(a, b)).atan2(dot(a, b));
        }
        let n = (sum / (std::f64::consts::PI / 3.0)).round() as i64;
        (n + boundary as i64).max(2)
    }

    /// Flips interior non-feature edges where this brings the four valences closer to their
    /// targets and the new triangles are well formed.
    fn flip_valence(&mut self) -> usize {
        let mut total = 0;
        // Valences, boundary flags and targets once per call, kept up to date by each flip
        // (flips change no boundary, and move no vertex, so targets stay).
        let nv = self.w.pos.len();
        let mut val = vec![0i64; nv];
        let mut bnd = vec![false; nv];
        for h in 0..self.w.twin.len() as u32 {
            if self.w.falive[face(h) as usize] {
                val[self.w.org(h) as usize] += 1;
                if self.w.twin[h as usize] == NONE {
                    val[self.w.dst(h) as usize] += 1;
                    bnd[self.w.org(h) as usize] = true;
                    bnd[self.w.dst(h) as usize] = true;
                }
            }
        }
        let mut target = vec![6i64; nv];
        for v in 0..nv {
            if self.w.valive[v] {
                target[v] = self.target_valence(v as u32, bnd[v]);
            }
        }
        for _ in 0..2 {
            let mut count = 0;
            let n = self.w.twin.len() as u32;
            for h in 0..n {
                if !self.w.falive[face(h) as usize] || self.w.is_feature(h) {
                    continue;
                }
                let t = self.w.twin[h as usize];
                if t == NONE || t < h {
                    continue;
                }
                let w = &self.w;
                let (a, b, c, d) = (w.org(h), w.dst(h), w.opposite(h), w.opposite(t));
                if c == d {
                    continue;
                }
                let mut dev_before = 0;
                let mut dev_after = 0;
                let mut ok = true;
                for (v, delta) in [(a, -1i64), (b, -1), (c, 1), (d, 1)] {
                    let (n, bd, t) = (val[v as usize], bnd[v as usize], target[v as usize]);
                    if delta < 0 && ((!bd && n <= 3) || (bd && n <= 2)) {
                        ok = false;
                        break;
                    }
                    dev_before += (n - t).pow(2);
                    dev_after += (n + delta - t).pow(2);
                }
                if !ok || dev_after >= dev_before {
                    continue;
                }
                let w = &self.w;
                w.neighbours(c, &mut self.ring, &mut self.nb);
                if self.nb.contains(&d) {
                    continue;
                }
                let (pa, pb, pc, pd) = (w.p(a), w.p(b), w.p(c), w.p(d));
                let old = add(area_vec(pa, pb, pc), area_vec(pb, pa, pd));
                let n1 = area_vec(pc, pa, pd);
                let n2 = area_vec(pd, pb, pc);
                let (l1, l2) = (norm(n1), norm(n2));
                if l1 < self.area_eps
                    || l2 < self.area_eps
                    || dot(n1, old) <= 0.0
                    || dot(n2, old) <= 0.0
                    || dot(n1, n2) < self.sharp.cos() * l1 * l2
                {
                    continue;
                }
                self.w.flip(h);
                val[a as usize] -= 1;
                val[b as usize] -= 1;
                val[c as usize] += 1;
                val[d as usize] += 1;
                count += 1;
            }
            total += count;
            if count == 0 {
                break;
            }
        }
        total
    }

    /// Moves every free vertex towards the area-weighted centroid of its triangles, in its
    /// tangent plane (along its feature line for a crease vertex), then projects it back
    /// onto the input. A move that would turn a triangle over is not made.
    fn relax(&mut self) {
        let nv = self.w.pos.len();
        let mut target: Vec<Option<[f64; 3]>> = vec![None; nv];
        for v in 0..nv as u32 {
            if !self.w.valive[v as usize] || self.w.kind[v as usize] == Kind::Fixed {
                continue;
            }
            let w = &self.w;
            let bd = w.ring(v, &mut self.ring);
            let p = w.p(v);
            match w.kind[v as usize] {
                Kind::Smooth => {
                    let mut c = [0.0; 3];
                    let mut area = 0.0;
                    for &h in &self.ring {
                        let t = w.tri[face(h) as usize];
                        let (a, b, cc) = (w.p(t[0]), w.p(t[1]), w.p(t[2]));
                        let s = norm(area_vec(a, b, cc));
                        c = add(c, scale(add(a, add(b, cc)), s / 3.0));
                        area += s;
                    }
                    if area <= 0.0 {
                        continue;
                    }
                    let n = w.vertex_normal(&self.ring);
                    let d = sub(scale(c, 1.0 / area), p);
                    target[v as usize] = Some(add(p, sub(d, scale(n, dot(n, d)))));
                }
                Kind::Crease => {
                    let mut ends = [NONE; 2];
                    let mut k = 0;
                    for &h in &self.ring {
                        if w.is_feature(h) && k < 2 {
                            ends[k] = w.dst(h);
                            k += 1;
                        }
                    }
                    if bd {
                        if let Some(&last) = self.ring.last() {
                            if w.is_feature(prev(last)) && k < 2 {
                                ends[k] = w.org(prev(last));
                                k += 1;
                            }
                        }
                    }
                    if k != 2 {
                        continue;
                    }
                    let (u, x) = (w.p(ends[0]), w.p(ends[1]));
                    let dir = crate::geom::normalize(sub(x, u));
                    let mid = scale(add(u, x), 0.5);
                    target[v as usize] = Some(add(p, scale(dir, dot(dir, sub(mid, p)))));
                }
                Kind::Fixed => {}
            }
        }
        for v in 0..nv as u32 {
            let Some(q) = target[v as usize] else {
                continue;
            };
            let w = &self.w;
            w.ring(v, &mut self.ring);
            let patch = w.fpatch[face(w.vhe[v as usize]) as usize];
            let q = self.project(w.kind[v as usize], w.vline[v as usize], patch, q);
            let ok = self.ring.iter().all(|&h| {
                let f = face(h);
                let t = w.tri[f as usize];
                let n0 = area_vec(w.p(t[0]), w.p(t[1]), w.p(t[2]));
                let n1 = w.moved_area_vec(f, v, q);
                let l1 = norm(n1);
                l1 >= self.area_eps && dot(n0, n1) > 0.0
            });
            if ok {
                self.w.pos[v as usize] = q;
            }
        }
    }

    /// Compacts the working mesh and builds the maps to and from the input.
    fn finish(mut self, clean: &Mesh) -> Remeshed {
        let w = &self.w;
        let nv = w.pos.len();
        let mut new_id = vec![NONE; nv];
        let mut positions = Vec::new();
        let mut origin = Vec::new();
        for v in 0..nv {
            if !w.valive[v] || w.vhe[v] == NONE {
                continue;
            }
            new_id[v] = positions.len() as u32;
            let p = w.pos[v];
            positions.push(p);
            let o = if v < self.n_input && p == clean.positions[v] {
                Origin::Vertex(v as u32)
            } else {
                let patch = w.fpatch[face(w.vhe[v]) as usize];
                match w.kind[v] {
                    Kind::Crease => match self.s.on_line(w.vline[v], p) {
                        Some((s, _)) => Origin::Edge(self.s.segs[s as usize]),
                        None => Origin::Face(0),
                    },
                    _ => Origin::Face(self.s.on_patch(patch, p).map_or(0, |x| x.0)),
                }
            };
            origin.push(o);
        }
        let triangles: Vec<[u32; 3]> = (0..w.tri.len())
            .filter(|&f| w.falive[f])
            .map(|f| w.tri[f].map(|v| new_id[v as usize]))
            .collect();
        let mut input_to_output = vec![NONE; self.n_input];
        let mut point_bvh: Option<Bvh> = None;
        for i in 0..self.n_input {
            if new_id[i] != NONE {
                input_to_output[i] = new_id[i];
                continue;
            }
            let target = clean.positions[i];
            let mut v = i as u32;
            let mut steps = 0;
            while !w.valive[v as usize] && w.merged[v as usize] != NONE && steps < nv {
                v = w.merged[v as usize];
                steps += 1;
            }
            if w.valive[v as usize] && new_id[v as usize] != NONE {
                w.neighbours(v, &mut self.ring, &mut self.nb);
                let d2 = |u: u32| {
                    let d = sub(w.p(u), target);
                    dot(d, d)
                };
                let mut best = v;
                for &u in &self.nb {
                    if d2(u) < d2(best) {
                        best = u;
                    }
                }
                input_to_output[i] = new_id[best as usize];
            } else {
                let bvh = point_bvh.get_or_insert_with(|| {
                    Bvh::new((0..positions.len() as u32).collect(), |o| {
                        (positions[o as usize], positions[o as usize])
                    })
                });
                input_to_output[i] = bvh
                    .nearest(target, |o, _| positions[o as usize])
                    .map_or(0, |x| x.0);
            }
        }
        Remeshed {
            mesh: Mesh::new(positions, triangles),
            origin,
            input_to_output,
            info: self.info,
            input_triangles: clean.triangles.clone(),
        }
    }
}
