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
    /// The face's surface when it is a plane, or a cylinder or sphere that fits it
    /// ([`super::surfaces::fit_curved`]); `None` for other curved faces (fillet strips, tori).
    pub surface: Option<super::surfaces::Surface>,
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
    /// The vertex noise, mesh units: the RMS distance of the largest planar face from its
    /// plane ([`super::surfaces::mesh_noise`]; 0 on a CAD tessellation).
    pub noise: f64,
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
        for l in label.iter_mut() {
            *l = merge_into[*l as usize];
        }
        // The vertex noise, from the largest planar face: fits are accepted within it.
        let noise = {
            let mut members: Vec<Vec<u32>> = vec![Vec::new(); n_labels as usize];
            for f in 0..nf {
                members[label[f] as usize].push(f as u32);
            }
            let planar: Vec<&[u32]> = members
                .iter()
                .filter(|t| !t.is_empty() && planarity(mesh, &normals, t, cos_planar).0)
                .map(|t| t.as_slice())
                .collect();
            super::surfaces::mesh_noise(mesh, &planar)
        };
        // 3. Curved faces that no primitive fits, where surfaces meet tangentially (a dome on
        // a disk's side), split into the primitives they are made of, before flat parts are
        // looked for (which would carve the rows of a 2 mm dome's triangles as flat strips).
        let n_labels = {
            let mut members: Vec<Vec<u32>> = vec![Vec::new(); n_labels as usize];
            for f in 0..nf {
                members[label[f] as usize].push(f as u32);
            }
            let unfitted: Vec<u32> = (0..n_labels)
                .filter(|&l| {
                    let tris = &members[l as usize];
                    !tris.is_empty()
                        && !planarity(mesh, &normals, tris, cos_planar).0
                        && super::surfaces::fit_curved_with(mesh, tris, &normals, noise).is_none()
                })
                .collect();
            super::primitive_regions::split(
                mesh, &halfedges, &normals, &mut label, n_labels, &unfitted, noise,
            )
        };
        // 4. Planar faces inside curved patches: where a fillet or a soft chamfer joins a
        // face to its neighbours without a sharp edge, the three grow into one curved patch and
        // the face is lost as a host. The flat parts of such a patch become faces of their own.
        let (n_labels, grown_flat) = split_flat_parts(
            mesh,
            &halfedges,
            &normals,
            &mut label,
            n_labels,
            planar_tolerance_deg,
            noise,
        );
        // 5. Number the patches by their smallest triangle and measure them.
        let mut renumber = vec![u32::MAX; n_labels as usize];
        let mut of_triangle = vec![0u32; nf];
        let mut members: Vec<Vec<u32>> = Vec::new();
        let mut flat_by_growth: Vec<bool> = Vec::new();
        for f in 0..nf {
            let l = label[f] as usize;
            if renumber[l] == u32::MAX {
                renumber[l] = members.len() as u32;
                members.push(Vec::new());
                flat_by_growth.push(grown_flat.contains(&(l as u32)));
            }
            of_triangle[f] = renumber[l];
            members[renumber[l] as usize].push(f as u32);
        }
        let mut patches = Vec::with_capacity(members.len());
        for (tris, grown) in members.into_iter().zip(flat_by_growth) {
            // A flat part grown out of a curved patch is planar by construction: its last
            // triangles toward a fillet may tilt by the growth tolerance plus noise, which on
            // the noisy flange (noise spread 4.4 degrees, growth 12) puts more than 2% of its
            // area past the planar tolerance, and its hub and six counterbores were lost.
            let (planar, normal, area) = planarity(mesh, &normals, &tris, cos_planar);
            let planar = planar || grown;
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
            let surface = if planar {
                Some(super::surfaces::Surface::Plane { normal, offset })
            } else {
                super::surfaces::fit_curved_with(mesh, &tris, &normals, noise)
            };
            patches.push(Patch {
                triangles: tris,
                area,
                normal,
                planar,
                offset,
                surface,
            });
        }
        Self {
            of_triangle,
            patches,
            normals,
            halfedges,
            noise,
        }
    }

    /// Whether the edge of halfedge `h` separates two patches (or is a boundary).
    pub fn is_patch_border(&self, h: u32) -> bool {
        let t = self.halfedges.twin[h as usize];
        t == NO_TWIN || self.of_triangle[(h / 3) as usize] != self.of_triangle[(t / 3) as usize]
    }
}

/// Whether the triangles `tris` (with unit `normals`) lie on one plane: the normals of 98% of
/// their area are within `cos_planar` of the area-weighted mean normal (a few sliver triangles
/// of a noisy scan tilt far more than the face does). Returns the mean normal too.
fn planarity(
    mesh: &Mesh,
    normals: &[[f64; 3]],
    tris: &[u32],
    cos_planar: f64,
) -> (bool, [f64; 3], f64) {
    let mut nsum = [0.0; 3];
    let mut area = 0.0;
    for &f in tris {
        let a = mesh.face_area(f as usize);
        area += a;
        nsum = add(nsum, scale(normals[f as usize], a));
    }
    let normal = normalize(nsum);
    let off_plane: f64 = tris
        .iter()
        .filter(|&&f| dot(normals[f as usize], normal) <= cos_planar)
        .map(|&f| mesh.face_area(f as usize))
        .sum();
    (off_plane <= 0.02 * area, normal, area)
}

/// Splits every non-planar patch of `label` into its flat parts and the curved rest; returns
/// the new number of labels and the labels of the flat parts.
///
/// A flat part grows from a seed triangle whose normal is within a third of the planar
/// tolerance of all its neighbours' (so no seed lies on a fillet or a cylinder, whose normals
/// turn from triangle to triangle), largest seeds first, over the triangles of the same patch
/// whose normal is within the growth tolerance of the part's mean (see below). A part is kept when it
/// holds at least 1e-3 of the mesh's area; the curved rest is split into connected pieces,
/// and a piece that touches a single flat part joins it when it is a sliver (at most 4
/// triangles below 1e-4 of the area) or a bump of noise (all its vertices within four times
/// the part's RMS distance to its plane). Measured on the noisy fillet fixtures (0.05 mm noise
/// on a 2 mm mesh): without the bump rule, the flat host faces keep holes of 3 to 18 vertices
/// that read as features of height 0 to 0.008 mm.
fn split_flat_parts(
    mesh: &Mesh,
    halfedges: &Halfedges,
    normals: &[[f64; 3]],
    label: &mut [u32],
    n_labels: u32,
    planar_tolerance_deg: f64,
    noise: f64,
) -> (u32, Vec<u32>) {
    let nf = mesh.n_faces();
    let cos_planar = planar_tolerance_deg.to_radians().cos();
    let mut all_flat = Vec::new();
    let cos_seed = (planar_tolerance_deg / 3.0).to_radians().cos();
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); n_labels as usize];
    for f in 0..nf {
        members[label[f] as usize].push(f as u32);
    }
    // How far the raw normals of this mesh's planar faces stray from their face's: the
    // area-weighted RMS angle (0 on a CAD tessellation, a few degrees on a noisy scan). A flat
    // part grows over the triangles whose raw normal is within three times that of its mean,
    // at least 2 degrees and at most the planar tolerance. Raw normals, because the filtered
    // ones blur a face into its fillet: on the raw r3 fillet fixture (facets of 15 degrees)
    // the filtered first facet is within 2 degrees of the face, which then ends 0.67 mm inside
    // the tangent line; on the 2 mm mesh the face's last triangles tilt and it ends 0.9 mm
    // outside it.
    let raw: Vec<[f64; 3]> = (0..nf).map(|f| mesh.face_normal(f)).collect();
    let (mut sq, mut wsum) = (0.0, 0.0);
    for tris in &members {
        let (planar, _, _) = planarity(mesh, normals, tris, cos_planar);
        if !planar {
            continue;
        }
        let (_, n, _) = planarity(mesh, &raw, tris, cos_planar);
        for &f in tris {
            let a = mesh.face_area(f as usize);
            let c = dot(raw[f as usize], n).clamp(-1.0, 1.0);
            sq += a * c.acos().powi(2);
            wsum += a;
        }
    }
    let spread_deg = if wsum > 0.0 {
        (sq / wsum).sqrt().to_degrees()
    } else {
        planar_tolerance_deg
    };
    let grow_deg = (3.0 * spread_deg).clamp(2.0, planar_tolerance_deg);
    let cos_grow = grow_deg.to_radians().cos();
    let total_area = mesh.area();
    let neighbours = |f: u32| {
        (0..3).filter_map(move |k| {
            let t = halfedges.twin[(3 * f + k) as usize];
            (t != NO_TWIN).then_some(t / 3)
        })
    };
    let mut next_label = n_labels;
    const UNSET: u32 = u32::MAX;
    let mut part = vec![UNSET; nf];
    for (l, tris) in members.iter().enumerate() {
        let l = l as u32;
        if tris.is_empty() || planarity(mesh, normals, tris, cos_planar).0 {
            continue;
        }
        // A whole cylinder or sphere (a shaft, a dome) has no flat part: on a 2 mm mesh of an
        // r 14 shaft the rows of triangles along its axis are flat to 2 degrees across, and
        // were carved out as 16 strips that hid the shaft as a host.
        if super::surfaces::fit_curved_with(mesh, tris, normals, noise).is_some() {
            continue;
        }
        // Seeds: triangles as flat as their neighbours, largest first.
        let mut seeds: Vec<u32> = tris
            .iter()
            .copied()
            .filter(|&f| {
                neighbours(f)
                    .filter(|&g| label[g as usize] == l)
                    .all(|g| dot(normals[f as usize], normals[g as usize]) > cos_seed)
            })
            .collect();
        seeds.sort_by(|&a, &b| {
            mesh.face_area(b as usize)
                .total_cmp(&mesh.face_area(a as usize))
                .then(a.cmp(&b))
        });
        let mut flat_labels = Vec::new();
        let mut tried = vec![false; nf];
        for &seed in &seeds {
            if part[seed as usize] != UNSET || tried[seed as usize] {
                continue;
            }
            // Against the area-weighted mean normal of the part grown so far, which noise on
            // the seed's own normal does not tilt (a seed's tilt of a few degrees would
            // otherwise cut a noisy face into pieces).
            let mut nsum = scale(raw[seed as usize], mesh.face_area(seed as usize));
            let mut region = vec![seed];
            tried[seed as usize] = true;
            let mut i = 0;
            while i < region.len() {
                let f = region[i];
                i += 1;
                let n0 = normalize(nsum);
                for g in neighbours(f) {
                    let gi = g as usize;
                    if label[gi] == l
                        && part[gi] == UNSET
                        && !tried[gi]
                        && dot(raw[gi], n0) > cos_grow
                    {
                        tried[gi] = true;
                        region.push(g);
                        nsum = add(nsum, scale(raw[gi], mesh.face_area(gi)));
                    }
                }
            }
            let area: f64 = region.iter().map(|&f| mesh.face_area(f as usize)).sum();
            if area >= 1e-3 * total_area {
                for &f in &region {
                    part[f as usize] = next_label;
                }
                flat_labels.push(next_label);
                next_label += 1;
            } else {
                // Not a face: its triangles may still join a later seed's face.
                for &f in &region {
                    tried[f as usize] = false;
                }
                tried[seed as usize] = true;
            }
        }
        if flat_labels.is_empty() {
            continue;
        }
        all_flat.extend_from_slice(&flat_labels);
        // The curved rest, by connected pieces.
        let mut pieces: Vec<Vec<u32>> = Vec::new();
        for &f in tris {
            if part[f as usize] != UNSET {
                continue;
            }
            part[f as usize] = next_label;
            let mut piece = vec![f];
            let mut i = 0;
            while i < piece.len() {
                let h = piece[i];
                i += 1;
                for g in neighbours(h) {
                    if label[g as usize] == l && part[g as usize] == UNSET {
                        part[g as usize] = next_label;
                        piece.push(g);
                    }
                }
            }
            pieces.push(piece);
            next_label += 1;
        }
        // Each flat part's plane and the RMS distance of its vertices to it (its noise).
        let planes: Vec<([f64; 3], f64, f64)> = flat_labels
            .iter()
            .map(|&fl| {
                let tris: Vec<u32> = tris
                    .iter()
                    .copied()
                    .filter(|&f| part[f as usize] == fl)
                    .collect();
                let (_, n, _) = planarity(mesh, normals, &tris, cos_planar);
                let verts = mesh.vertices_of(&tris);
                let d: Vec<f64> = verts
                    .iter()
                    .map(|&v| dot(n, mesh.positions[v as usize]))
                    .collect();
                let mean = d.iter().sum::<f64>() / d.len() as f64;
                let rms = (d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / d.len() as f64)
                    .sqrt();
                (n, mean, rms)
            })
            .collect();
        let diag = mesh.bbox().map_or(1.0, |b| b.diagonal());
        for piece in &pieces {
            let mut touching: Vec<u32> = piece
                .iter()
                .flat_map(|&f| neighbours(f))
                .map(|g| part[g as usize])
                .filter(|&p| p != UNSET && flat_labels.contains(&p))
                .collect();
            touching.sort_unstable();
            touching.dedup();
            let [only] = touching[..] else { continue };
            let area: f64 = piece.iter().map(|&f| mesh.face_area(f as usize)).sum();
            let sliver = piece.len() <= 4 && area < 1e-4 * total_area;
            // A bump of noise in the face: every vertex within four times the face's own
            // noise (and 1e-6 of the part's size) of its plane.
            let (n, d0, rms) = planes[flat_labels.iter().position(|&x| x == only).unwrap()];
            let tol = (4.0 * rms).max(1e-6 * diag);
            let in_plane = mesh
                .vertices_of(piece)
                .iter()
                .all(|&v| (dot(n, mesh.positions[v as usize]) - d0).abs() <= tol);
            if sliver || in_plane {
                for &f in piece {
                    part[f as usize] = only;
                }
            }
        }
        for &f in tris {
            label[f as usize] = part[f as usize];
        }
    }
    (next_label, all_flat)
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
