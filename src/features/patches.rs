//! The surface split into faces along sharp edges, with each face's plane when it is planar.
//!
//! Triangles are joined across an edge when their normals differ by less than the smooth
//! angle; the connected groups are the faces ("patches") of the part. Only edges shared by
//! exactly two consistently oriented triangles join; a boundary or non-manifold edge always
//! separates.

use crate::mesh::{Mesh, add, dot, normalize, scale};

/// Halfedge `3 f + k` runs from corner `k` to corner `k + 1` of triangle `f`.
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
        let mut keyed: Vec<(u32, u32, u32)> = (0..nh as u32)
            .map(|h| {
                let (a, b) = endpoints(mesh, h);
                (a.min(b), a.max(b), h)
            })
            .collect();
        keyed.sort_unstable();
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

/// One face of the part.
#[derive(Debug, Clone)]
pub struct Patch {
    /// Its triangles, ascending.
    pub triangles: Vec<u32>,
    /// Area, in squared mesh units.
    pub area: f64,
    /// Area-weighted mean normal (unit).
    pub normal: [f64; 3],
    /// Whether every triangle normal is within the planar tolerance of `normal`.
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
        let normals: Vec<[f64; 3]> = (0..mesh.n_faces()).map(|f| mesh.face_normal(f)).collect();
        let cos_smooth = smooth_angle_deg.to_radians().cos();
        let cos_planar = planar_tolerance_deg.to_radians().cos();
        let nf = mesh.n_faces();
        let mut of_triangle = vec![u32::MAX; nf];
        let mut patches = Vec::new();
        let mut stack = Vec::new();
        for seed in 0..nf {
            if of_triangle[seed] != u32::MAX {
                continue;
            }
            let id = patches.len() as u32;
            of_triangle[seed] = id;
            stack.push(seed as u32);
            let mut tris = Vec::new();
            while let Some(f) = stack.pop() {
                tris.push(f);
                for k in 0..3 {
                    let t = halfedges.twin[(3 * f + k) as usize];
                    if t == NO_TWIN {
                        continue;
                    }
                    let g = t / 3;
                    if of_triangle[g as usize] == u32::MAX
                        && dot(normals[f as usize], normals[g as usize]) > cos_smooth
                    {
                        of_triangle[g as usize] = id;
                        stack.push(g);
                    }
                }
            }
            tris.sort_unstable();
            let mut nsum = [0.0; 3];
            let mut area = 0.0;
            for &f in &tris {
                let a = mesh.face_area(f as usize);
                area += a;
                nsum = add(nsum, scale(normals[f as usize], a));
            }
            let normal = normalize(nsum);
            let planar = tris
                .iter()
                .all(|&f| dot(normals[f as usize], normal) > cos_planar);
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
