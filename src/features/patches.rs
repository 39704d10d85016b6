//! The surface split into faces along sharp edges, with each face's plane when it is planar.
//!
//! Triangles are joined across an edge when their normals differ by less than the smooth
//! angle; the connected groups are the faces ("patches") of the part. Only edges shared by
//! exactly two consistently oriented triangles join; a boundary or non-manifold edge always
//! separates.

use crate::geom::{add, dot, normalize, scale};
use crate::mesh::Mesh;

pub use crate::mesh::halfedges::{Halfedges, NO_TWIN, endpoints, opposite};

/// One face of the part.
#[derive(Debug, Clone)]
pub struct Patch {
    /// Its triangles, ascending.
    pub triangles: Vec<u32>,
    /// Area, in squared mesh units.
    pub area: f64,
    /// Area-weighted mean normal (unit).
    pub normal: [f64; 3],
    /// Whether the triangle normals of 98% of the area are within the planar tolerance of
    /// `normal`.
    pub planar: bool,
    /// Plane offset `dot(normal, p)` averaged over the face's vertices (meaningful when
    /// planar).
    pub offset: f64,
}

/// The faces of a mesh.
#[derive(Debug, Clone)]
pub struct Patches {
    /// Patch of each triangle.
    pub of_triangle: Vec<u32>,
    /// The patches, numbered by their smallest triangle.
    pub patches: Vec<Patch>,
    /// Unit normal of each triangle.
    pub normals: Vec<[f64; 3]>,
    /// Triangle connectivity.
    pub halfedges: Halfedges,
}

impl Patches {
    /// Splits `mesh` along edges sharper than `smooth_angle_deg`.
    pub fn new(mesh: &Mesh, smooth_angle_deg: f64, planar_tolerance_deg: f64) -> Self {
        let halfedges = Halfedges::new(mesh);
        let normals = filtered_normals(mesh, 3, 30.0);
        let sharp = crate::geom::SharpAngle::new(smooth_angle_deg);
        let cos_planar = planar_tolerance_deg.to_radians().cos();
        let nf = mesh.n_faces();
        // 1. Region growing across smooth edges.
        let mut label = vec![u32::MAX; nf];
        let mut n_labels = 0u32;
        let mut stack = Vec::new();
        for seed in 0..nf {
            if label[seed] != u32::MAX {
                continue;
            }
            label[seed] = n_labels;
            stack.push(seed as u32);
            while let Some(f) = stack.pop() {
                for k in 0..3 {
                    let t = halfedges.twin[(3 * f + k) as usize];
                    if t == NO_TWIN {
                        continue;
                    }
                    let g = t / 3;
                    if label[g as usize] == u32::MAX
                        && !sharp.is_sharp(normals[f as usize], normals[g as usize])
                    {
                        label[g as usize] = n_labels;
                        stack.push(g);
                    }
                }
            }
            n_labels += 1;
        }
        // 2. Slivers: on a noisy scan a tiny triangle can tilt past the smooth angle and stand
        // alone, which punches a false hole in its face. Groups of at most 4 triangles below
        // 1e-4 of the part's area join the neighbour they share the longest border with.
        let total_area = mesh.area();
        let mut size = vec![(0usize, 0.0f64); n_labels as usize];
        for f in 0..nf {
            let e = &mut size[label[f] as usize];
            e.0 += 1;
            e.1 += mesh.face_area(f);
        }
        let small = |l: u32| size[l as usize].0 <= 4 && size[l as usize].1 < 1e-4 * total_area;
        let mut border: std::collections::BTreeMap<(u32, u32), f64> = Default::default();
        for h in 0..3 * nf as u32 {
            let t = halfedges.twin[h as usize];
            if t == NO_TWIN {
                continue;
            }
            let (a, b) = (label[(h / 3) as usize], label[(t / 3) as usize]);
            if a != b && small(a) && !small(b) {
                let (p, q) = endpoints(mesh, h);
                let len = crate::geom::norm(crate::geom::sub(
                    mesh.positions[q as usize],
                    mesh.positions[p as usize],
                ));
                *border.entry((a, b)).or_insert(0.0) += len;
            }
        }
        let mut merge_into: Vec<u32> = (0..n_labels).collect();
        let mut best: std::collections::BTreeMap<u32, (f64, u32)> = Default::default();
        for (&(a, b), &len) in &border {
            let e = best.entry(a).or_insert((f64::MIN, b));
            if len > e.0 {
                *e = (len, b);
            }
        }
        for (a, (_, b)) in best {
            merge_into[a as usize] = b;
        }
        // 3. Number the patches by their smallest triangle and measure them.
        let mut renumber = vec![u32::MAX; n_labels as usize];
        let mut of_triangle = vec![0u32; nf];
        let mut members: Vec<Vec<u32>> = Vec::new();
        for f in 0..nf {
            let l = merge_into[label[f] as usize] as usize;
            if renumber[l] == u32::MAX {
                renumber[l] = members.len() as u32;
                members.push(Vec::new());
            }
            of_triangle[f] = renumber[l];
            members[renumber[l] as usize].push(f as u32);
        }
        let mut patches = Vec::with_capacity(members.len());
        for tris in members {
            let mut nsum = [0.0; 3];
            let mut area = 0.0;
            for &f in &tris {
                let a = mesh.face_area(f as usize);
                area += a;
                nsum = add(nsum, scale(normals[f as usize], a));
            }
            let normal = normalize(nsum);
            // Planar when 98% of the area has its normal within the tolerance: a few sliver
            // triangles of a noisy scan tilt far more than the face does.
            let off_plane: f64 = tris
                .iter()
                .filter(|&&f| dot(normals[f as usize], normal) <= cos_planar)
                .map(|&f| mesh.face_area(f as usize))
                .sum();
            let planar = off_plane <= 0.02 * area;
            let mut seen = std::collections::BTreeSet::new();
            for &f in &tris {
                for &v in &mesh.triangles[f as usize] {
                    seen.insert(v);
                }
            }
            let offset = seen
                .iter()
                .map(|&v| dot(normal, mesh.positions[v as usize]))
                .sum::<f64>()
                / seen.len().max(1) as f64;
            patches.push(Patch {
                triangles: tris,
                area,
                normal,
                planar,
                offset,
            });
        }
        Self {
            of_triangle,
            patches,
            normals,
            halfedges,
        }
    }

    /// Whether the edge of halfedge `h` separates two patches (or is a boundary).
    pub fn is_patch_border(&self, h: u32) -> bool {
        let t = self.halfedges.twin[h as usize];
        t == NO_TWIN || self.of_triangle[(h / 3) as usize] != self.of_triangle[(t / 3) as usize]
    }
}

/// Face normals after `iterations` rounds of a bilateral filter: each becomes the
/// area-weighted mean of the normals of the triangles around its corners that lie within
/// `max_angle_deg` of it. A 90-degree machined edge is kept (its two sides never mix) while the
/// tilt that vertex noise gives small triangles is averaged away; a sliver, whose area is tiny,
/// takes its neighbours' normal. Measured on the noisy fixtures (0.05 mm noise on a 2 mm mesh),
/// this is what lets faces stay whole.
pub fn filtered_normals(mesh: &Mesh, iterations: usize, max_angle_deg: f64) -> Vec<[f64; 3]> {
    let nf = mesh.n_faces();
    let mut normals: Vec<[f64; 3]> = (0..nf).map(|f| mesh.face_normal(f)).collect();
    let areas: Vec<f64> = (0..nf).map(|f| mesh.face_area(f)).collect();
    let n = mesh.n_vertices();
    let mut offsets = vec![0usize; n + 1];
    for t in &mesh.triangles {
        for &v in t {
            offsets[v as usize + 1] += 1;
        }
    }
    for v in 0..n {
        offsets[v + 1] += offsets[v];
    }
    let mut fill = offsets.clone();
    let mut ring = vec![0u32; offsets[n]];
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &v in t {
            ring[fill[v as usize]] = f as u32;
            fill[v as usize] += 1;
        }
    }
    let cos_max = max_angle_deg.to_radians().cos();
    for _ in 0..iterations {
        let next: Vec<[f64; 3]> = (0..nf)
            .map(|f| {
                let nf_ = normals[f];
                let mut sum = [0.0; 3];
                for &v in &mesh.triangles[f] {
                    for &g in &ring[offsets[v as usize]..offsets[v as usize + 1]] {
                        let ng = normals[g as usize];
                        if dot(nf_, ng) > cos_max {
                            sum = add(sum, scale(ng, areas[g as usize]));
                        }
                    }
                }
                let m = normalize(sum);
                if m == [0.0; 3] { nf_ } else { m }
            })
            .collect();
        normals = next;
    }
    normals
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 12-triangle unit cube, outward.
    pub(crate) fn cube() -> Mesh {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let t = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        Mesh::new(p, t)
    }

    #[test]
    fn a_cube_has_six_planar_faces() {
        let m = cube();
        assert!(m.signed_volume() > 0.0);
        let p = Patches::new(&m, 50.0, 12.0);
        assert_eq!(p.patches.len(), 6);
        for patch in &p.patches {
            assert!(patch.planar);
            assert_eq!(patch.triangles.len(), 2);
            assert!((patch.area - 1.0).abs() < 1e-12);
            // Each face's offset is 0 or 1 along its axis-aligned normal.
            let o = patch.offset;
            assert!(o.abs() < 1e-12 || (o - 1.0).abs() < 1e-12, "offset {o}");
        }
    }

    #[test]
    fn a_fine_sphere_is_one_curved_face() {
        let m = crate::mesh::primitives::icosphere(1.0, 3);
        let p = Patches::new(&m, 50.0, 12.0);
        assert_eq!(p.patches.len(), 1);
        assert!(!p.patches[0].planar);
    }
}
