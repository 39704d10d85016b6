//! The stock: the block (or bar) a machined part was cut from, read from the part's own faces.
//!
//! A milled part starts as a block; what the machine took away are its features, and what it
//! left untouched are the block's faces. The block is framed by the part's largest planar
//! faces: the first axis is the largest face's normal, the second the normal of the largest
//! face at right angles to it, the third their cross product. Its extent along each axis is the
//! part's; a planar face whose normal is an axis and that lies at the part's extent along it is
//! a face of the stock. Measured on the 150 MFCAD parts: every one of their 976 stock faces is
//! such a face, and none of their 2411 feature faces is (feature faces are either not normal to
//! an axis or lie inside the block). The frame follows the part, not the world: rotated copies
//! frame the same block.
//!
//! A turned part (its largest face a cylinder around an axis its planar ends are normal to) is
//! a revolution: its stock is the bar of its largest radius.

use super::patches::Patches;
use super::profile;
use super::surfaces::Surface;
use super::tolerances::Tolerances;
use crate::geom::{cross, dot, norm, normalize, plane_basis, scale, sub};
use crate::mesh::Mesh;
use crate::report::{Base, BaseKind, BaseTriangles, CrossSection};

/// How many of the largest planar faces are tried as the frame's first axis, and as its
/// second.
const FRAME_CANDIDATES: usize = 6;

/// The stock of a part, in the working mesh's coordinates.
#[derive(Debug, Clone)]
pub struct Stock {
    /// The block's axes: orthonormal, right-handed, each with its largest world component
    /// positive (so an unrotated block's axes are x, y and z in some order).
    pub axes: [[f64; 3]; 3],
    /// The part's least extent along each axis, mesh units.
    pub lo: [f64; 3],
    /// The part's greatest extent along each axis, mesh units.
    pub hi: [f64; 3],
    /// For each patch, the block face it lies on: `(axis, +1 or -1)`.
    pub face_of: Vec<Option<(usize, i8)>>,
    /// A turned part's axis (unit), a point on it and its largest radius, mesh units.
    pub turned: Option<([f64; 3], [f64; 3], f64)>,
}

impl Stock {
    /// The stock of `mesh`, framed by its planar faces; `None` when it has none.
    pub fn of(mesh: &Mesh, patches: &Patches, tol: &Tolerances) -> Option<Stock> {
        let mut planar: Vec<(f64, [f64; 3])> = patches
            .patches
            .iter()
            .filter_map(|p| match p.surface {
                Some(Surface::Plane { normal, .. }) => Some((p.area, normal)),
                _ => None,
            })
            .collect();
        planar.sort_by(|a, b| b.0.total_cmp(&a.0));
        planar.first()?;
        // The frame that holds the most planar area on its axes, among those made of one of
        // the largest faces' normals and a face at right angles to it: the largest face alone
        // can be a block face merged with a shallow cut beside it (MFCAD 0-7-7-8-13-23: the +y
        // face and a 24-degree corner step, one face tilted 8 degrees), which frames nothing.
        let aligned = |axes: &[[f64; 3]; 3]| -> f64 {
            planar
                .iter()
                .filter(|(_, n)| {
                    axes.iter()
                        .any(|&e| tol.parallel(*n, e) || tol.opposite(*n, e))
                })
                .map(|p| p.0)
                .sum()
        };
        let mut best: Option<([[f64; 3]; 3], f64)> = None;
        for &(_, e1) in planar.iter().take(FRAME_CANDIDATES) {
            let mut seconds: Vec<[f64; 3]> = planar
                .iter()
                .filter(|(_, n)| tol.perpendicular(*n, e1))
                .take(FRAME_CANDIDATES)
                .map(|&(_, n)| normalize(sub(n, scale(e1, dot(n, e1)))))
                .collect();
            if seconds.is_empty() {
                seconds.push(plane_basis(e1).0);
            }
            for e2 in seconds {
                let axes = [e1, e2, normalize(cross(e1, e2))];
                let score = aligned(&axes);
                if best.is_none_or(|(_, b)| score > b * (1.0 + 1e-9)) {
                    best = Some((axes, score));
                }
            }
        }
        let [e1, e2, e3] = best?.0;
        let mut axes = [e1, e2, e3].map(canonical_sign);
        // Right-handed after the sign changes.
        if dot(cross(axes[0], axes[1]), axes[2]) < 0.0 {
            axes[2] = scale(axes[2], -1.0);
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &p in &mesh.positions {
            for k in 0..3 {
                let d = dot(axes[k], p);
                lo[k] = lo[k].min(d);
                hi[k] = hi[k].max(d);
            }
        }
        let face_of: Vec<Option<(usize, i8)>> = patches
            .patches
            .iter()
            .map(|p| {
                let Some(Surface::Plane { normal, offset }) = p.surface else {
                    return None;
                };
                (0..3).find_map(|k| {
                    if tol.parallel(normal, axes[k]) && tol.level(offset, hi[k]) {
                        Some((k, 1))
                    } else if tol.opposite(normal, axes[k]) && tol.level(-offset, lo[k]) {
                        Some((k, -1))
                    } else {
                        None
                    }
                })
            })
            .collect();
        let turned = turned(mesh, patches, tol, &axes, &face_of);
        Some(Stock {
            axes,
            lo,
            hi,
            face_of,
            turned,
        })
    }

    /// The part's greatest extent along unit direction `d` (its support), mesh units: the
    /// block's face level for an axis, the highest vertex otherwise.
    pub fn support(&self, mesh: &Mesh, d: [f64; 3], tol: &Tolerances) -> f64 {
        self.support_of_positions(&mesh.positions, d, tol)
    }

    /// [`Self::support`] over `positions` (the input's vertices, where the mesh at hand is not
    /// the working one).
    pub fn support_of_positions(
        &self,
        positions: &[[f64; 3]],
        d: [f64; 3],
        tol: &Tolerances,
    ) -> f64 {
        for k in 0..3 {
            if tol.parallel(d, self.axes[k]) {
                return self.hi[k];
            }
            if tol.opposite(d, self.axes[k]) {
                return -self.lo[k];
            }
        }
        positions
            .iter()
            .map(|&p| dot(d, p))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The block's least and greatest level along each axis, as the features leave it: on each
    /// side, the outermost faces facing that way that no feature holds (their area-weighted
    /// fitted offsets, within the reach of the outermost), or the extreme vertex where there
    /// are none. From faces, because a noisy mesh's extreme vertices stand three sigmas out
    /// (20.34 for 20 mm at 0.05 mm); unclaimed ones, because a boss's cap lies on the block's
    /// top and the block it stands on is lower.
    fn face_levels(
        &self,
        patches: &Patches,
        claimed: &[bool],
        tol: &Tolerances,
    ) -> ([f64; 3], [f64; 3]) {
        let (mut lo, mut hi) = (self.lo, self.hi);
        for k in 0..3 {
            for (side, level) in [(1.0f64, &mut hi[k]), (-1.0, &mut lo[k])] {
                let e = scale(self.axes[k], side);
                let faces: Vec<(f64, f64)> = patches
                    .patches
                    .iter()
                    .enumerate()
                    .filter(|&(p, _)| !claimed[p])
                    .filter_map(|(_, p)| match p.surface {
                        Some(Surface::Plane { normal, offset }) if tol.parallel(normal, e) => {
                            Some((p.area, offset))
                        }
                        _ => None,
                    })
                    .collect();
                let Some(top) = faces.iter().map(|f| f.1).max_by(f64::total_cmp) else {
                    continue;
                };
                let (mut sum, mut area) = (0.0, 0.0);
                for &(a, off) in faces.iter().filter(|f| tol.level(f.1, top)) {
                    sum += a * off;
                    area += a;
                }
                *level = side * sum / area;
            }
        }
        (lo, hi)
    }

    /// The block's sides around direction `d`: each axis at more than 45 degrees from `d`,
    /// both ways, as `(unit outward normal, level)`.
    pub fn sides_around(&self, d: [f64; 3]) -> Vec<([f64; 3], f64)> {
        let mut out = Vec::new();
        for k in 0..3 {
            if dot(self.axes[k], d).abs() < std::f64::consts::FRAC_1_SQRT_2 {
                out.push((self.axes[k], self.hi[k]));
                out.push((scale(self.axes[k], -1.0), -self.lo[k]));
            }
        }
        out
    }

    /// The report's `base` (triangles are the working mesh's; the caller maps them to the
    /// input's). `claimed`: per patch, whether a feature holds it (such faces are no stock).
    pub fn base(&self, mesh: &Mesh, patches: &Patches, claimed: &[bool], tol: &Tolerances) -> Base {
        let mut side = Vec::new();
        let mut end = Vec::new();
        if let Some((axis, point, radius)) = self.turned {
            let (lo, hi) = extent(mesh, axis);
            for (p, patch) in patches.patches.iter().enumerate() {
                if claimed[p] {
                    continue;
                }
                match patch.surface {
                    Some(Surface::Plane { normal, .. })
                        if dot(normal, axis).abs() > 0.999 && self.face_of[p].is_some() =>
                    {
                        end.extend_from_slice(&patch.triangles)
                    }
                    Some(Surface::Cylinder {
                        axis: a, radius: r, ..
                    }) if dot(a, axis).abs() > 0.999 && (r - radius).abs() < 0.01 * radius => {
                        side.extend_from_slice(&patch.triangles)
                    }
                    _ => {}
                }
            }
            side.sort_unstable();
            end.sort_unstable();
            let (u, v) = plane_basis(axis);
            let c = sub(point, scale(axis, dot(point, axis) - lo));
            let ring: Vec<[f64; 2]> = (0..64)
                .map(|i| {
                    let t = i as f64 * std::f64::consts::TAU / 64.0;
                    [radius * t.cos(), radius * t.sin()]
                })
                .collect();
            let mut prof = profile::classify(&ring);
            prof.area = std::f64::consts::PI * radius * radius;
            let outline = ring
                .iter()
                .map(|q| [0, 1, 2].map(|k| c[k] + q[0] * u[k] + q[1] * v[k]))
                .collect();
            return Base {
                kind: BaseKind::Revolution,
                direction: axis,
                height: hi - lo,
                cross_section: CrossSection {
                    shape: prof.shape.to_string(),
                    area: prof.area,
                    dimensions: prof.dimensions,
                    outline,
                },
                triangles: BaseTriangles { side, end },
            };
        }
        // The extrusion direction: the axis whose faces (those no feature holds, on the block
        // or not: a boss's host lies below the block's top) hold the most area (a plate's top
        // and bottom), ties to the first.
        let mut end_area = [0.0f64; 3];
        for (p, patch) in patches.patches.iter().enumerate() {
            if claimed[p] {
                continue;
            }
            if let Some(Surface::Plane { normal, .. }) = patch.surface {
                for k in 0..3 {
                    if tol.parallel(normal, self.axes[k]) || tol.opposite(normal, self.axes[k]) {
                        end_area[k] += patch.area;
                    }
                }
            }
        }
        let k = (0..3)
            .max_by(|&a, &b| end_area[a].total_cmp(&end_area[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        for (p, f) in self.face_of.iter().enumerate() {
            if let (Some((j, _)), false) = (f, claimed[p]) {
                if *j == k {
                    end.extend_from_slice(&patches.patches[p].triangles);
                } else {
                    side.extend_from_slice(&patches.patches[p].triangles);
                }
            }
        }
        side.sort_unstable();
        end.sort_unstable();
        let d = self.axes[k];
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let (lo, hi) = self.face_levels(patches, claimed, tol);
        let corners3: Vec<[f64; 3]> = [
            (lo[i], lo[j]),
            (hi[i], lo[j]),
            (hi[i], hi[j]),
            (lo[i], hi[j]),
        ]
        .iter()
        .map(|&(a, b)| {
            [0, 1, 2].map(|c| self.axes[i][c] * a + self.axes[j][c] * b + self.axes[k][c] * lo[k])
        })
        .collect();
        let (u, v) = plane_basis(d);
        let mut corners2: Vec<[f64; 2]> =
            corners3.iter().map(|&p| [dot(p, u), dot(p, v)]).collect();
        if profile::area_centroid(&corners2).0 < 0.0 {
            corners2.reverse();
        }
        let prof = profile::classify(&corners2);
        Base {
            kind: BaseKind::Extrusion,
            direction: d,
            height: hi[k] - lo[k],
            cross_section: CrossSection {
                shape: prof.shape.to_string(),
                area: prof.area,
                dimensions: prof.dimensions,
                outline: corners3,
            },
            triangles: BaseTriangles { side, end },
        }
    }
}

/// `d`, or `-d`, whichever has its largest component positive.
fn canonical_sign(d: [f64; 3]) -> [f64; 3] {
    let k = (0..3)
        .max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()))
        .unwrap_or(0);
    if d[k] < 0.0 { scale(d, -1.0) } else { d }
}

/// The least and greatest level of the mesh's vertices along `d`.
fn extent(mesh: &Mesh, d: [f64; 3]) -> (f64, f64) {
    mesh.positions
        .iter()
        .map(|&p| dot(d, p))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// A turned part: its largest face is an outward cylinder (a shaft's or a disk's side) whose
/// axis is normal to a planar face (an end). Returns the axis, a point on it and the part's
/// largest distance from it.
///
/// Also a turned part: the largest outward cylinder along one of the block's axes where the
/// block has no planar face on either side around that axis (a flange: a disk with a hub, whose
/// planar top is larger than its rim).
fn turned(
    mesh: &Mesh,
    patches: &Patches,
    tol: &Tolerances,
    axes: &[[f64; 3]; 3],
    face_of: &[Option<(usize, i8)>],
) -> Option<([f64; 3], [f64; 3], f64)> {
    let largest = patches
        .patches
        .iter()
        .filter(|p| p.surface.is_some())
        .max_by(|a, b| a.area.total_cmp(&b.area))?;
    let outward_cylinder = |p: &super::patches::Patch| match p.surface {
        Some(Surface::Cylinder {
            point,
            axis,
            outward,
            ..
        }) if outward > 0.0 => Some((point, axis)),
        _ => None,
    };
    let no_sides_around = |axis: [f64; 3]| {
        (0..3).any(|k| {
            (tol.parallel(axis, axes[k]) || tol.opposite(axis, axes[k]))
                && face_of.iter().flatten().all(|&(j, _)| j == k)
        })
    };
    let (point, axis) = match outward_cylinder(largest) {
        Some(c) => c,
        None => {
            patches
                .patches
                .iter()
                .filter_map(|p| outward_cylinder(p).map(|c| (p.area, c)))
                .filter(|(_, (_, axis))| no_sides_around(*axis))
                .max_by(|a, b| a.0.total_cmp(&b.0))?
                .1
        }
    };
    let has_end = patches.patches.iter().any(|p| match p.surface {
        Some(Surface::Plane { normal, .. }) => {
            tol.parallel(normal, axis) || tol.opposite(normal, axis)
        }
        _ => false,
    });
    if !has_end {
        return None;
    }
    let axis = canonical_sign(axis);
    let farthest = mesh
        .positions
        .iter()
        .map(|&p| {
            let w = sub(p, point);
            norm(sub(w, scale(axis, dot(w, axis))))
        })
        .fold(0.0, f64::max);
    // The bar's radius: the largest fitted radius among the outward cylinders about this axis
    // within the reach of the farthest vertex (a noisy mesh's farthest vertex stands three
    // sigmas out: 40.19 for r 40 at 0.05 mm), else that vertex's distance.
    let radius = patches
        .patches
        .iter()
        .filter_map(|p| match p.surface {
            Some(Surface::Cylinder {
                axis: a,
                radius,
                outward,
                ..
            }) if outward > 0.0 && (tol.parallel(a, axis) || tol.opposite(a, axis)) => Some(radius),
            _ => None,
        })
        .filter(|&r| tol.level(r, farthest))
        .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))))
        .unwrap_or(farthest);
    Some((axis, point, radius))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn a_rotated_box_is_framed_by_its_own_faces() {
        // A 30 x 20 x 10 box turned 30 degrees about z and 20 about x.
        let b = primitives::box_mesh([0.0; 3], [30.0, 20.0, 10.0]);
        let (cz, sz) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let (cx, sx) = (20f64.to_radians().cos(), 20f64.to_radians().sin());
        let rot = |p: [f64; 3]| {
            let q = [cz * p[0] - sz * p[1], sz * p[0] + cz * p[1], p[2]];
            [q[0], cx * q[1] - sx * q[2], sx * q[1] + cx * q[2]]
        };
        let m = Mesh::new(
            b.positions.iter().map(|&p| rot(p)).collect(),
            b.triangles.clone(),
        );
        let patches = Patches::new(&m, 35.0, 12.0);
        let tol = Tolerances::new(patches.noise, 10.0, 38.0);
        let s = Stock::of(&m, &patches, &tol).unwrap();
        assert!(
            s.face_of.iter().all(|f| f.is_some()),
            "every face of a box is stock"
        );
        let mut ext: Vec<f64> = (0..3).map(|k| s.hi[k] - s.lo[k]).collect();
        ext.sort_by(f64::total_cmp);
        for (e, want) in ext.iter().zip([10.0, 20.0, 30.0]) {
            assert!((e - want).abs() < 1e-9, "{ext:?}");
        }
        let base = s.base(&m, &patches, &vec![false; patches.patches.len()], &tol);
        assert_eq!(base.kind, BaseKind::Extrusion);
        // The largest faces (30 x 20) are the ends: the direction is the 10 mm axis.
        assert!((base.height - 10.0).abs() < 1e-9);
        assert_eq!(base.cross_section.shape, "rectangle");
        assert!((base.cross_section.area - 600.0).abs() < 1e-6);
        assert_eq!(
            base.triangles.end.len() + base.triangles.side.len(),
            m.n_faces()
        );
    }
}
