//! Surface primitives fitted to a face of the part: the shape of a curved host (a shaft's
//! cylinder, a dome's sphere) that features stand on or are cut into.
//!
//! The paper needs no host shape (its features are heat islands); the rim method does, to tell
//! a feature's rim from the outline of its host and to measure the feature from the host's
//! surface. Fits are closed-form least squares, so they cost one pass over the face:
//! - cylinder: the axis is the direction most orthogonal to the face's normals (the smallest
//!   eigenvector of their area-weighted scatter: a cylinder's normals are all orthogonal to its
//!   axis), then a circle fitted (Kasa's algebraic fit) to the vertices projected on the plane
//!   normal to it;
//! - sphere: the algebraic fit `|p|^2 + D.p + F = 0` to the vertices;
//! - cone ([`fit_cone`]): a cone's normals all make the angle `pi/2 - alpha` with its axis
//!   (`n.a = -sin alpha`), so their tips lie on one circle of the unit sphere, in a plane
//!   normal to the axis: the axis is the least eigenvector of the normals' scatter *about
//!   their mean* (the cylinder's uncentred scatter would put it off the axis by the normals'
//!   common tilt). In the frame of that axis (`x, y` across it, `h` along it) every section is a
//!   circle whose radius is linear in `h`: `(x - x0)^2 + (y - y0)^2 = (r0 + k h)^2`, which
//!   expanded is linear in five unknowns, `x^2 + y^2 + D x + E y + F + G h + H h^2 = 0` (Kasa's
//!   fit with a height term); its `D, E` give the axis through `(x0, y0)`, and a straight line
//!   `rho = r0 + k h` fitted to the vertices' distances from that axis gives the half-angle
//!   `atan |k|` and the apex at `h = -r0 / k`: two linear least squares.
//!
//! A fit is accepted when the vertices' RMS distance to the surface is under
//! [`MAX_RMS_FRACTION`] of the radius and the face normals agree with the surface's within
//! [`MAX_NORMAL_DEG`] on average; a face that fits none (a fillet strip, a torus) has no
//! primitive here and hosts no feature. A cone, having a parameter more than a cylinder, is
//! taken only where a cylinder or sphere does not explain the face about as well
//! ([`MAX_RMS_OF_SIMPLER`], [`fit_curved_with`]).

use crate::geom::{add, dot, norm, normalize, scale, sub};
use crate::mesh::Mesh;

/// RMS distance of the face's vertices to a fitted surface, as a fraction of its radius, above
/// which the fit is refused: 2% (a 2 mm mesh of an r 12 shaft has chords 0.04 mm inside the
/// surface, 0.3%; the noisy fixtures' sigma of 0.05 mm is 0.4%; a torus fillet of radius 3 on
/// an r 10 boss read as one cylinder is off by 15%).
pub const MAX_RMS_FRACTION: f64 = 0.02;

/// Mean angle between the face's triangle normals and the fitted surface's normal, above which
/// the fit is refused (degrees). A 2 mm chord on an r 12 cylinder turns by 4.8 degrees across
/// its triangle, so its face normals lie within 2.4 degrees of the surface's at their centroids.
pub const MAX_NORMAL_DEG: f64 = 8.0;

/// A face's surface, when it is one of the primitives a host can be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// A plane `dot(normal, p) = offset`.
    Plane {
        /// Unit normal, pointing out of the material.
        normal: [f64; 3],
        /// Offset along the normal, mesh units.
        offset: f64,
    },
    /// A circular cylinder.
    Cylinder {
        /// A point of the axis (the vertices' centroid projected on it).
        point: [f64; 3],
        /// Unit axis direction (sign arbitrary).
        axis: [f64; 3],
        /// Radius, mesh units.
        radius: f64,
        /// +1 when the face's normals point away from the axis (a shaft), -1 toward it (a bore).
        outward: f64,
    },
    /// A circular cone (one nappe).
    Cone {
        /// The apex.
        apex: [f64; 3],
        /// Unit axis from the apex into the cone: the radius grows along it.
        axis: [f64; 3],
        /// Angle between the axis and the surface, radians, in (0, pi/2).
        half_angle: f64,
        /// The cone's radius at the fitted face's mean height (its mean radius), mesh units:
        /// the scale of the fit's tolerances, as a cylinder's radius is.
        radius: f64,
        /// +1 when the face's normals point away from the axis (a frustum's outside), -1
        /// toward it (a conical bore, a countersink).
        outward: f64,
    },
    /// A sphere.
    Sphere {
        /// Centre.
        center: [f64; 3],
        /// Radius, mesh units.
        radius: f64,
        /// +1 when the normals point away from the centre (a dome), -1 toward it (a cup).
        outward: f64,
    },
}

impl Surface {
    /// The report-v1 name of the shape.
    pub fn name(&self) -> &'static str {
        match self {
            Surface::Plane { .. } => "plane",
            Surface::Cylinder { .. } => "cylinder",
            Surface::Cone { .. } => "cone",
            Surface::Sphere { .. } => "sphere",
        }
    }

    /// For a cone, the height of `p` along the axis from the apex and the vector from the axis
    /// to `p`, normal to it.
    fn cone_coordinates(apex: [f64; 3], axis: [f64; 3], p: [f64; 3]) -> (f64, [f64; 3]) {
        let w = sub(p, apex);
        let h = dot(w, axis);
        (h, sub(w, scale(axis, h)))
    }

    /// The unit normal of the surface at (or nearest to) `p`, out of the material; `None` on
    /// the axis of a cylinder or at the centre of a sphere.
    pub fn normal_at(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        match *self {
            Surface::Plane { normal, .. } => Some(normal),
            Surface::Cylinder {
                point,
                axis,
                outward,
                ..
            } => {
                let d = sub(p, point);
                let r = sub(d, scale(axis, dot(d, axis)));
                let l = norm(r);
                (l > 0.0).then(|| scale(r, outward / l))
            }
            Surface::Cone {
                apex,
                axis,
                half_angle,
                outward,
                ..
            } => {
                // cos(alpha) radially out, sin(alpha) back toward the apex.
                let (_, r) = Self::cone_coordinates(apex, axis, p);
                let l = norm(r);
                (l > 0.0).then(|| {
                    let (s, c) = half_angle.sin_cos();
                    scale(sub(scale(r, c / l), scale(axis, s)), outward)
                })
            }
            Surface::Sphere {
                center, outward, ..
            } => {
                let r = sub(p, center);
                let l = norm(r);
                (l > 0.0).then(|| scale(r, outward / l))
            }
        }
    }

    /// Signed distance of `p` to the surface, positive out of the material (above a shaft,
    /// inside a bore).
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        match *self {
            Surface::Plane { normal, offset } => dot(normal, p) - offset,
            Surface::Cylinder {
                point,
                axis,
                radius,
                outward,
            } => {
                let d = sub(p, point);
                outward * (norm(sub(d, scale(axis, dot(d, axis)))) - radius)
            }
            Surface::Cone {
                apex,
                axis,
                half_angle,
                outward,
                ..
            } => {
                // In the meridian plane of p the nappe is the ray from the apex at angle alpha
                // to the axis: p's distance to its line is rho cos(alpha) - h sin(alpha), where
                // p's foot on that line lies beyond the apex; behind it the apex is nearest.
                let (h, r) = Self::cone_coordinates(apex, axis, p);
                let rho = norm(r);
                let (s, c) = half_angle.sin_cos();
                let across = rho * c - h * s;
                if h * c + rho * s >= 0.0 {
                    outward * across
                } else {
                    outward * norm(sub(p, apex))
                }
            }
            Surface::Sphere {
                center,
                radius,
                outward,
            } => outward * (norm(sub(p, center)) - radius),
        }
    }

    /// Distance from the axis of a cylinder or the centre of a sphere (0 for a plane): a rim
    /// whose centroid is much nearer than the radius winds around the host (a shaft's end).
    pub fn radial_distance(&self, p: [f64; 3]) -> f64 {
        match *self {
            Surface::Plane { .. } => 0.0,
            Surface::Cylinder { point, axis, .. } => {
                let d = sub(p, point);
                norm(sub(d, scale(axis, dot(d, axis))))
            }
            Surface::Cone { apex, axis, .. } => norm(Self::cone_coordinates(apex, axis, p).1),
            Surface::Sphere { center, .. } => norm(sub(p, center)),
        }
    }

    /// The surface's radius where `p` lies: a cone's at `p`'s height along its axis (0 behind
    /// the apex), a cylinder's or sphere's radius; `None` for a plane.
    pub fn radius_at(&self, p: [f64; 3]) -> Option<f64> {
        match *self {
            Surface::Cone {
                apex,
                axis,
                half_angle,
                ..
            } => Some(Self::cone_coordinates(apex, axis, p).0.max(0.0) * half_angle.tan()),
            _ => self.radius(),
        }
    }

    /// The radius (`None` for a plane).
    pub fn radius(&self) -> Option<f64> {
        match *self {
            Surface::Plane { .. } => None,
            Surface::Cylinder { radius, .. }
            | Surface::Cone { radius, .. }
            | Surface::Sphere { radius, .. } => Some(radius),
        }
    }

    /// The point where the line `o + s d` meets the surface nearest to `near`, if it does.
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3], near: [f64; 3]) -> Option<[f64; 3]> {
        // Roots of a s^2 + b s + c = 0.
        let (a, b, c) = match *self {
            Surface::Plane { normal, offset } => {
                let den = dot(normal, d);
                if den.abs() < 1e-12 {
                    return None;
                }
                return Some(add(o, scale(d, (offset - dot(normal, o)) / den)));
            }
            Surface::Cylinder {
                point,
                axis,
                radius,
                ..
            } => {
                let w = sub(o, point);
                let wp = sub(w, scale(axis, dot(w, axis)));
                let dp = sub(d, scale(axis, dot(d, axis)));
                (
                    dot(dp, dp),
                    2.0 * dot(wp, dp),
                    dot(wp, wp) - radius * radius,
                )
            }
            Surface::Sphere { center, radius, .. } => {
                let w = sub(o, center);
                (dot(d, d), 2.0 * dot(w, d), dot(w, w) - radius * radius)
            }
            Surface::Cone {
                apex,
                axis,
                half_angle,
                ..
            } => {
                // Both nappes: (w.a)^2 = cos^2(alpha) |w|^2, w from the apex; the mirror nappe's
                // roots are dropped below.
                let c2 = half_angle.cos().powi(2);
                let w = sub(o, apex);
                let (wa, da) = (dot(w, axis), dot(d, axis));
                (
                    da * da - c2 * dot(d, d),
                    2.0 * (wa * da - c2 * dot(w, d)),
                    wa * wa - c2 * dot(w, w),
                )
            }
        };
        let roots: Vec<f64> = if a.abs() <= 1e-12 * (b.abs() + c.abs()) {
            // A line parallel to a cone's generator meets it once.
            if b == 0.0 { vec![] } else { vec![-c / b] }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 {
                return None;
            }
            let q = disc.sqrt();
            vec![(-b - q) / (2.0 * a), (-b + q) / (2.0 * a)]
        };
        roots
            .into_iter()
            .map(|s| add(o, scale(d, s)))
            .filter(|&p| match *self {
                Surface::Cone { apex, axis, .. } => dot(sub(p, apex), axis) >= 0.0,
                _ => true,
            })
            .min_by(|p, q| norm(sub(*p, near)).total_cmp(&norm(sub(*q, near))))
    }
}

/// Eigenvalues (ascending) and unit eigenvectors of a symmetric 3 x 3 matrix.
pub fn sym3_eigen(m: [[f64; 3]; 3]) -> Option<([f64; 3], [[f64; 3]; 3])> {
    let a = faer::Mat::<f64>::from_fn(3, 3, |i, j| m[i][j]);
    let eig = a.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let (s, u) = (eig.S(), eig.U());
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| s[i].total_cmp(&s[j]));
    let vals = order.map(|i| s[i]);
    let vecs = order.map(|i| [u[(0, i)], u[(1, i)], u[(2, i)]]);
    Some((vals, vecs))
}

/// Solves the symmetric positive system `a x = b` (normal equations of a small fit).
fn solve<const N: usize>(a: [[f64; N]; N], b: [f64; N]) -> Option<[f64; N]> {
    let m = faer::Mat::<f64>::from_fn(N, N, |i, j| a[i][j]);
    let lu = m.partial_piv_lu();
    let rhs = faer::Mat::<f64>::from_fn(N, 1, |i, _| b[i]);
    use faer::linalg::solvers::Solve;
    let x = lu.solve(&rhs);
    let out: [f64; N] = std::array::from_fn(|i| x[(i, 0)]);
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// A triangle of a face as the fits see it: area, unit normal, centroid.
type Facet = (f64, [f64; 3], [f64; 3]);

/// The face's vertices (each once) and its triangles' areas and unit normals.
fn face_samples(
    mesh: &Mesh,
    triangles: &[u32],
    normals: &[[f64; 3]],
) -> (Vec<[f64; 3]>, Vec<Facet>) {
    let verts: Vec<[f64; 3]> = mesh
        .vertices_of(triangles)
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let tris = triangles
        .iter()
        .map(|&f| {
            let [a, b, c] = mesh.corners(f as usize);
            let centre = scale(add(a, add(b, c)), 1.0 / 3.0);
            (mesh.face_area(f as usize), normals[f as usize], centre)
        })
        .collect();
    (verts, tris)
}

/// Fits a cylinder or a sphere to a curved face (`triangles`, with `normals` per triangle of
/// the mesh, filtered); `None` when neither fits (see the module's thresholds).
///
/// The cylinder's axis is tried from the filtered normals and from the triangles' own: the
/// filter blends a face's normals with a tangent neighbour's (the long triangles of a raw
/// disk side all touch the dome on it and tilt toward it, and the band was read as a sphere of
/// radius 20.88 instead of the cylinder of 20, which CGAL's fit on the same triangles gives),
/// while on a noisy mesh the filtered ones are the steadier. A fit is accepted when the
/// normals of either kind agree with it.
pub fn fit_curved(mesh: &Mesh, triangles: &[u32], normals: &[[f64; 3]]) -> Option<Surface> {
    fit_curved_with(mesh, triangles, normals, 0.0)
}

/// [`fit_curved`] on a mesh whose vertices carry noise of `noise` (RMS, mesh units, as
/// [`mesh_noise`] measures it): a fit is also accepted within [`NOISE_RMS_FACTOR`] times it,
/// since no surface fits a noisy face closer than its noise. On the noisy fixtures (0.05 mm
/// on each coordinate) an r 2.3 bolt hole's wall fits its cylinder to 0.05 mm, 2.2% of the
/// radius, and was refused by the 2% rule alone (its section, 8 vertices, read as a 7-gon).
pub fn fit_curved_with(
    mesh: &Mesh,
    triangles: &[u32],
    normals: &[[f64; 3]],
    noise: f64,
) -> Option<Surface> {
    let (verts, tris) = face_samples(mesh, triangles, normals);
    if verts.len() < 6 {
        return None;
    }
    let own: Vec<Facet> = tris
        .iter()
        .zip(triangles)
        .map(|(&(a, _, c), &f)| (a, mesh.face_normal(f as usize), c))
        .collect();
    // Fits are accepted by their distance to the vertices, and the better of two accepted fits
    // is chosen by the distance to the vertices and the triangles' centroids: a raw
    // tessellation's band has vertices on its two end circles only, which a sphere through both
    // fits as well as the cylinder does (the raw dome's disk side, r 20 and 12 high, fits a
    // sphere of r 20.88 to 4e-7), but its triangles' centroids lie 0.9 mm off that sphere.
    // (Centroids cannot decide acceptance: on an r 2.5 hole of a 2 mm mesh they lie 0.14 mm,
    // 5.6% of the radius, inside the cylinder.)
    let points: Vec<[f64; 3]> = verts
        .iter()
        .copied()
        .chain(tris.iter().map(|t| t.2))
        .collect();
    let flat = plane_rms(&verts)?;
    // A cylinder's normals span a plane: the smallest eigenvalue of their scatter is ~0
    // (exactly 0 for a perfect one). 0.02 is a mean |cos| of 0.14 (8 degrees) off the plane.
    let cylinder = |facets: &[Facet]| {
        let pairs: Vec<(f64, [f64; 3])> = facets.iter().map(|&(a, n, _)| (a, n)).collect();
        let (axis, _) = extrusion_axis(&pairs)?;
        let total: f64 = pairs.iter().map(|p| p.0).sum();
        let off: f64 = pairs
            .iter()
            .map(|&(a, n)| a * dot(n, axis).powi(2))
            .sum::<f64>()
            / total;
        (off < 0.02).then(|| fit_cylinder(&verts, axis)).flatten()
    };
    let candidates = [
        cylinder(&tris),
        cylinder(&own),
        fit_sphere(&verts),
        fit_cone(&verts, &tris, noise),
        fit_cone(&verts, &own, noise),
    ];
    let accepted: Vec<(Surface, f64)> = candidates
        .into_iter()
        .flatten()
        .filter(|surf| accepts(surf, &verts, &tris, noise) || accepts(surf, &verts, &own, noise))
        // Model selection: a curved fit must explain the face much better than a plane does
        // (a noisy flat face fits a sphere of radius 350 to its noise, as well as a plane).
        .filter(|surf| rms(surf, &verts) < MAX_RMS_OF_PLANE * flat)
        .map(|surf| (surf, rms(&surf, &points)))
        .collect();
    // And a cone, one parameter more than a cylinder, must explain the face much better than
    // an accepted cylinder or sphere does: a noisy cylinder fits a cone of a fraction of a
    // degree a little closer than its cylinder, by fitting the noise.
    let simpler = accepted
        .iter()
        .filter(|(s, _)| !matches!(s, Surface::Cone { .. }))
        .map(|&(_, r)| r)
        .fold(f64::INFINITY, f64::min);
    accepted
        .into_iter()
        .filter(|(s, r)| !matches!(s, Surface::Cone { .. }) || *r < MAX_RMS_OF_SIMPLER * simpler)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(surf, _)| oriented(surf, &tris))
}

/// A cone is taken over an accepted cylinder or sphere only when its RMS distance to the
/// face's vertices and centroids is under this fraction of theirs: the extra parameter (the
/// half-angle) must explain at least half of what the simpler surface leaves. A 2 mm mesh of
/// the fixtures' frustum (r 20 to 10 over 40 mm) leaves 2.9 mm to the best cylinder and 0.01
/// to its cone; a noisy cylinder leaves about the same to both.
pub const MAX_RMS_OF_SIMPLER: f64 = 0.5;

/// A curved fit is accepted within this many times the mesh's noise ([`fit_curved_with`]).
pub const NOISE_RMS_FACTOR: f64 = 1.5;

/// The vertex noise of a mesh, in mesh units: the RMS distance of the vertices of its largest
/// planar face (`faces`: groups of triangles, the planar ones among them) to their
/// least-squares plane; 0 when there is none.
pub fn mesh_noise(mesh: &Mesh, planar_faces: &[&[u32]]) -> f64 {
    planar_faces
        .iter()
        .max_by(|a, b| {
            let area = |t: &[u32]| t.iter().map(|&f| mesh.face_area(f as usize)).sum::<f64>();
            area(a).total_cmp(&area(b))
        })
        .and_then(|tris| {
            let verts: Vec<[f64; 3]> = mesh
                .vertices_of(tris)
                .iter()
                .map(|&v| mesh.positions[v as usize])
                .collect();
            plane_rms(&verts)
        })
        .unwrap_or(0.0)
}

/// A curved fit is kept only when its RMS distance is under this fraction of the best plane's.
pub const MAX_RMS_OF_PLANE: f64 = 0.25;

/// The principal axes of a set of points ([`principal_axes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalAxes {
    /// Their mean, in mesh units.
    pub mean: [f64; 3],
    /// Eigenvalues of their covariance, ascending, in squared mesh units.
    pub values: [f64; 3],
    /// The unit eigenvectors, in the order of `values`.
    pub vectors: [[f64; 3]; 3],
}

/// The principal axes of `points`. The least eigenvector is the normal of their
/// least-squares plane (the square root of its eigenvalue their RMS distance to it), the
/// greatest the direction of their best-fit line. `None` for no points.
pub fn principal_axes(points: &[[f64; 3]]) -> Option<PrincipalAxes> {
    if points.is_empty() {
        return None;
    }
    let n = points.len() as f64;
    let mean = crate::geom::mean(points);
    let mut m = [[0.0; 3]; 3];
    for &p in points {
        let d = sub(p, mean);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += d[i] * d[j] / n;
            }
        }
    }
    let (values, vectors) = sym3_eigen(m)?;
    Some(PrincipalAxes {
        mean,
        values,
        vectors,
    })
}

/// RMS distance of `verts` to their least-squares plane.
fn plane_rms(verts: &[[f64; 3]]) -> Option<f64> {
    Some(principal_axes(verts)?.values[0].max(0.0).sqrt())
}

/// RMS distance to `surf` of the vertices of `triangles` (each once): a face's noise about its
/// fitted surface.
pub fn rms_of_triangles(surf: &Surface, mesh: &Mesh, triangles: &[u32]) -> f64 {
    let points: Vec<[f64; 3]> = mesh
        .vertices_of(triangles)
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    rms(surf, &points)
}

/// RMS distance of `verts` to `surf` (0 for none).
fn rms(surf: &Surface, verts: &[[f64; 3]]) -> f64 {
    if verts.is_empty() {
        return 0.0;
    }
    (verts
        .iter()
        .map(|&p| surf.signed_distance(p).powi(2))
        .sum::<f64>()
        / verts.len() as f64)
        .sqrt()
}

/// Whether `surf` is close to the vertices and its normals to the face's.
fn accepts(surf: &Surface, verts: &[[f64; 3]], tris: &[Facet], noise: f64) -> bool {
    let Some(r) = surf.radius() else { return true };
    let limit = (MAX_RMS_FRACTION * r).max(NOISE_RMS_FACTOR * noise);
    if !(r.is_finite() && r > 0.0) || rms(surf, verts) > limit {
        return false;
    }
    let (mut w, mut dev) = (0.0, 0.0);
    for &(a, n, c) in tris {
        if let Some(m) = surf.normal_at(c) {
            dev += a * dot(n, m).abs().min(1.0).acos();
            w += a;
        }
    }
    w > 0.0 && (dev / w).to_degrees() < MAX_NORMAL_DEG
}

/// `surf` with `outward` set from the face's normals.
fn oriented(surf: Surface, tris: &[Facet]) -> Surface {
    let vote: f64 = tris
        .iter()
        .filter_map(|&(a, n, c)| surf.normal_at(c).map(|m| a * dot(n, m)))
        .sum();
    let sign = if vote >= 0.0 { 1.0 } else { -1.0 };
    match surf {
        Surface::Cylinder {
            point,
            axis,
            radius,
            outward,
        } => Surface::Cylinder {
            point,
            axis,
            radius,
            outward: outward * sign,
        },
        Surface::Sphere {
            center,
            radius,
            outward,
        } => Surface::Sphere {
            center,
            radius,
            outward: outward * sign,
        },
        Surface::Cone {
            apex,
            axis,
            half_angle,
            radius,
            outward,
        } => Surface::Cone {
            apex,
            axis,
            half_angle,
            radius,
            outward: outward * sign,
        },
        plane => plane,
    }
}

/// The cylinder of axis direction `axis` through `verts`: Kasa's circle fit in the plane
/// normal to the axis.
fn fit_cylinder(verts: &[[f64; 3]], axis: [f64; 3]) -> Option<Surface> {
    let axis = normalize(axis);
    let (u, v) = crate::geom::plane_basis(axis);
    let c0 = crate::geom::mean(verts);
    // Minimise sum (x^2 + y^2 + D x + E y + F)^2 over centred coordinates.
    let (mut a, mut b) = ([[0.0; 3]; 3], [0.0; 3]);
    for &p in verts {
        let d = sub(p, c0);
        let (x, y) = (dot(d, u), dot(d, v));
        let row = [x, y, 1.0];
        let rhs = -(x * x + y * y);
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += row[i] * row[j];
            }
            b[i] += row[i] * rhs;
        }
    }
    let [dd, ee, ff] = solve(a, b)?;
    let (cx, cy) = (-dd / 2.0, -ee / 2.0);
    let r2 = cx * cx + cy * cy - ff;
    if r2 <= 0.0 {
        return None;
    }
    Some(Surface::Cylinder {
        point: add(c0, add(scale(u, cx), scale(v, cy))),
        axis,
        radius: r2.sqrt(),
        outward: 1.0,
    })
}

/// The cone through `verts` whose axis is the normal of the plane of the `facets`' normal tips
/// (the module's derivation); `None` when the normals do not lie on such a circle (a plane's,
/// a sphere's, a torus's) or when the cone is a cylinder within the fit's tolerance (its radius
/// changes over the face by less than [`MAX_RMS_FRACTION`] of itself or [`NOISE_RMS_FACTOR`]
/// times the mesh's `noise`: that face is a cylinder, which has a parameter less).
fn fit_cone(verts: &[[f64; 3]], facets: &[Facet], noise: f64) -> Option<Surface> {
    let total: f64 = facets.iter().map(|f| f.0).sum();
    if total <= 0.0 {
        return None;
    }
    let mean_n = scale(
        facets
            .iter()
            .fold([0.0; 3], |acc, &(a, n, _)| add(acc, scale(n, a))),
        1.0 / total,
    );
    let mut m = [[0.0; 3]; 3];
    for &(a, n, _) in facets {
        let d = sub(n, mean_n);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += a * d[i] * d[j] / total;
            }
        }
    }
    let (vals, vecs) = sym3_eigen(m)?;
    // The normals' tips lie on a circle: no spread along the axis (the variance of n.a, the
    // cylinder's 0.02, 8 degrees), against a circle's spread across it. A sphere's normals
    // fill a cap (a hemisphere's n.a has variance 1/12 against 1/3 across), a plane's
    // scatter only by their noise.
    if !(vals[0] < 0.02 && vals[0] < CONE_CIRCLE_RATIO * vals[1]) {
        return None;
    }
    let mut axis = normalize(vecs[0]);
    let (u, v) = crate::geom::plane_basis(axis);
    let c0 = crate::geom::mean(verts);
    let local: Vec<[f64; 3]> = verts
        .iter()
        .map(|&p| {
            let d = sub(p, c0);
            [dot(d, u), dot(d, v), dot(d, axis)]
        })
        .collect();
    // x^2 + y^2 + D x + E y + F + G h + H h^2 = 0, least squares.
    let (mut a, mut b) = ([[0.0; 5]; 5], [0.0; 5]);
    for &[x, y, h] in &local {
        let row = [x, y, 1.0, h, h * h];
        let rhs = -(x * x + y * y);
        for i in 0..5 {
            for j in 0..5 {
                a[i][j] += row[i] * row[j];
            }
            b[i] += row[i] * rhs;
        }
    }
    let [dd, ee, ..] = solve(a, b)?;
    let (x0, y0) = (-dd / 2.0, -ee / 2.0);
    // rho = r0 + k h, least squares over the distances from that axis.
    let n = local.len() as f64;
    let (mut sh, mut shh, mut sr, mut shr) = (0.0, 0.0, 0.0, 0.0);
    for &[x, y, h] in &local {
        let rho = (x - x0).hypot(y - y0);
        sh += h;
        shh += h * h;
        sr += rho;
        shr += h * rho;
    }
    let det = n * shh - sh * sh;
    if !(det > 0.0) {
        return None;
    }
    let mut k = (n * shr - sh * sr) / det;
    let r0 = (sr - k * sh) / n;
    let (h_lo, h_hi) = local
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, hi), p| {
            (l.min(p[2]), hi.max(p[2]))
        });
    let mean_radius = r0 + k * sh / n;
    let change = (k * (h_hi - h_lo)).abs();
    if !(mean_radius > 0.0)
        || change <= (MAX_RMS_FRACTION * mean_radius).max(NOISE_RMS_FACTOR * noise)
    {
        return None;
    }
    let mut h_apex = -r0 / k;
    if k < 0.0 {
        // The axis from the apex into the cone: the radius grows along it.
        axis = scale(axis, -1.0);
        k = -k;
        h_apex = -h_apex;
    }
    let centre = add(c0, add(scale(u, x0), scale(v, y0)));
    Some(Surface::Cone {
        apex: add(centre, scale(axis, h_apex)),
        axis,
        half_angle: k.atan(),
        radius: mean_radius,
        outward: 1.0,
    })
}

/// The normals' spread along a cone's axis is under this fraction of their spread across it
/// ([`fit_cone`]): the ratio [`super::curved`] asks of a feature's walls for their axis.
const CONE_CIRCLE_RATIO: f64 = 0.1;

/// The sphere through `verts`: the algebraic fit `|p|^2 + D.p + F = 0` on centred coordinates.
fn fit_sphere(verts: &[[f64; 3]]) -> Option<Surface> {
    let c0 = crate::geom::mean(verts);
    let (mut a, mut b) = ([[0.0; 4]; 4], [0.0; 4]);
    for &p in verts {
        let d = sub(p, c0);
        let row = [d[0], d[1], d[2], 1.0];
        let rhs = -dot(d, d);
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] += row[i] * row[j];
            }
            b[i] += row[i] * rhs;
        }
    }
    let [dx, dy, dz, f] = solve(a, b)?;
    let c = [-dx / 2.0, -dy / 2.0, -dz / 2.0];
    let r2 = dot(c, c) - f;
    if r2 <= 0.0 {
        return None;
    }
    Some(Surface::Sphere {
        center: add(c0, c),
        radius: r2.sqrt(),
        outward: 1.0,
    })
}

/// The direction most orthogonal to the area-weighted normals of `triangles` (an extrusion's
/// walls are all parallel to it), with the ratio of its eigenvalue to the next (small when the
/// walls define it well).
pub fn extrusion_axis(triangles: &[(f64, [f64; 3])]) -> Option<([f64; 3], f64)> {
    let total: f64 = triangles.iter().map(|t| t.0).sum();
    if total <= 0.0 {
        return None;
    }
    let mut s = [[0.0; 3]; 3];
    for &(a, n) in triangles {
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += a * n[i] * n[j] / total;
            }
        }
    }
    let (vals, vecs) = sym3_eigen(s)?;
    (vals[1] > 0.0).then(|| (normalize(vecs[0]), vals[0] / vals[1]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;

    /// A closed tube (no caps): `n` segments around, `m` along, radius `r`, length `l`, along
    /// `axis` through `o`.
    fn tube(n: usize, m: usize, r: f64, l: f64, o: [f64; 3], axis: [f64; 3]) -> Mesh {
        let axis = normalize(axis);
        let (u, v) = crate::geom::plane_basis(axis);
        let mut positions = Vec::new();
        for j in 0..=m {
            for i in 0..n {
                let a = i as f64 * std::f64::consts::TAU / n as f64;
                let p = add(
                    o,
                    add(
                        scale(axis, l * j as f64 / m as f64),
                        add(scale(u, r * a.cos()), scale(v, r * a.sin())),
                    ),
                );
                positions.push(p);
            }
        }
        let mut triangles = Vec::new();
        for j in 0..m {
            for i in 0..n {
                let (a, b) = ((j * n + i) as u32, (j * n + (i + 1) % n) as u32);
                let (c, d) = (a + n as u32, b + n as u32);
                triangles.push([a, b, d]);
                triangles.push([a, d, c]);
            }
        }
        Mesh::new(positions, triangles)
    }

    /// A frustum's side (no caps): `n` segments around, `m` along, radius `r0` at `o` to `r1`
    /// at `o + l axis`.
    fn frustum(n: usize, m: usize, r0: f64, r1: f64, l: f64, o: [f64; 3], axis: [f64; 3]) -> Mesh {
        let mut mesh = tube(n, m, 1.0, l, o, axis);
        let axis = normalize(axis);
        for p in mesh.positions.iter_mut() {
            let d = sub(*p, o);
            let h = dot(d, axis);
            let radial = sub(d, scale(axis, h));
            let r = r0 + (r1 - r0) * h / l;
            *p = add(o, add(scale(axis, h), scale(radial, r)));
        }
        mesh
    }

    /// Uniform noise in [-e, e] on each coordinate (RMS e / sqrt 3), from a linear
    /// congruential sequence.
    fn jitter(m: &mut Mesh, e: f64, mut state: u64) {
        for p in m.positions.iter_mut() {
            for x in p.iter_mut() {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *x += e * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0);
            }
        }
    }

    fn normals(m: &Mesh) -> Vec<[f64; 3]> {
        (0..m.n_faces()).map(|f| m.face_normal(f)).collect()
    }

    /// A hole wall of radius 2.3 (16 segments around, 6 rows of 1 mm) whose vertices carry
    /// radial noise of RMS 0.058 (uniform in +-0.1: 2.5% of the radius): refused by the 2% rule
    /// alone, accepted as the cylinder of radius 2.3 within 1.5 times the mesh's noise when
    /// that is 0.06, and still refused when the mesh is said to be clean (noise 0.01).
    #[test]
    fn a_noisy_small_hole_fits_its_cylinder_within_the_mesh_noise() {
        let axis = [0.0, 0.0, 1.0];
        let mut m = tube(16, 6, 2.3, 6.0, [0.0; 3], axis);
        let mut state = 0x2545_f491_u64;
        for p in m.positions.iter_mut() {
            // Uniform in [-0.1, 0.1] (RMS 0.058), from a linear congruential sequence.
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let e = 0.1 * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0);
            let k = 1.0 + e / 2.3;
            p[0] *= k;
            p[1] *= k;
        }
        let all: Vec<u32> = (0..m.n_faces() as u32).collect();
        let n = normals(&m);
        assert_eq!(fit_curved(&m, &all, &n), None);
        assert_eq!(fit_curved_with(&m, &all, &n, 0.01), None);
        let s = fit_curved_with(&m, &all, &n, 0.06).expect("a cylinder");
        let Surface::Cylinder {
            axis: a, radius, ..
        } = s
        else {
            panic!("{s:?}")
        };
        assert!(dot(a, axis).abs() > 0.999, "{a:?}");
        assert!((radius - 2.3).abs() < 0.05, "{radius}");
    }

    /// The mesh's noise is its largest planar face's RMS off its plane: a 10 x 10 grid whose
    /// heights alternate +-0.05 reads 0.05 (to the sampling's 1%), a smaller clean face beside it
    /// is not asked, and no planar face reads 0.
    #[test]
    fn mesh_noise_is_the_largest_planar_faces_rms() {
        let mut positions = Vec::new();
        for i in 0..=10 {
            for j in 0..=10 {
                let z = if (i + j) % 2 == 0 { 0.05 } else { -0.05 };
                positions.push([i as f64, j as f64, z]);
            }
        }
        let mut triangles = Vec::new();
        for i in 0..10u32 {
            for j in 0..10u32 {
                let (a, b, c, d) = (
                    i * 11 + j,
                    (i + 1) * 11 + j,
                    (i + 1) * 11 + j + 1,
                    i * 11 + j + 1,
                );
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
        // A clean 1 x 1 square far away.
        let o = positions.len() as u32;
        positions.extend([
            [50.0, 0.0, 0.0],
            [51.0, 0.0, 0.0],
            [51.0, 1.0, 0.0],
            [50.0, 1.0, 0.0],
        ]);
        triangles.push([o, o + 1, o + 2]);
        triangles.push([o, o + 2, o + 3]);
        let m = Mesh::new(positions, triangles);
        let grid: Vec<u32> = (0..200).collect();
        let clean = [200u32, 201];
        let noise = mesh_noise(&m, &[&clean, &grid]);
        assert!((noise - 0.05).abs() < 0.0005, "{noise}");
        assert_eq!(mesh_noise(&m, &[]), 0.0);
    }

    #[test]
    fn a_tessellated_shaft_off_the_axes_fits_its_cylinder() {
        let axis = normalize([1.0, 0.35, 0.2]);
        let m = tube(40, 20, 12.0, 80.0, [3.0, -2.0, 5.0], axis);
        let all: Vec<u32> = (0..m.n_faces() as u32).collect();
        let s = fit_curved(&m, &all, &normals(&m)).expect("a cylinder");
        let Surface::Cylinder {
            axis: a,
            radius,
            outward,
            point,
        } = s
        else {
            panic!("{s:?}")
        };
        assert!(dot(a, axis).abs() > 1.0 - 1e-9, "{a:?}");
        // Vertices on the circle of radius 12; the chords' midpoints lie inside by r(1 - cos
        // (pi / 40)) = 0.037: the fit sits between.
        assert!((radius - 12.0).abs() < 0.04, "{radius}");
        assert_eq!(outward, 1.0);
        // The axis passes through the tube's axis line.
        let d = sub(point, [3.0, -2.0, 5.0]);
        assert!(norm(sub(d, scale(axis, dot(d, axis)))) < 1e-6);
        // A point 1 mm outside the surface is at +1.
        let p = add(
            [3.0, -2.0, 5.0],
            scale(crate::geom::plane_basis(axis).0, 13.0),
        );
        assert!((s.signed_distance(p) - 1.0).abs() < 0.05);
    }

    #[test]
    fn a_sphere_fits_as_a_sphere_and_a_torus_fits_nothing() {
        let mut sphere = crate::mesh::primitives::icosphere(20.0, 3);
        for p in sphere.positions.iter_mut() {
            *p = add(*p, [1.0, 2.0, 3.0]);
        }
        let all: Vec<u32> = (0..sphere.n_faces() as u32).collect();
        let s = fit_curved(&sphere, &all, &normals(&sphere)).expect("a sphere");
        let Surface::Sphere { center, radius, .. } = s else {
            panic!("{s:?}")
        };
        assert!(norm(sub(center, [1.0, 2.0, 3.0])) < 1e-6);
        assert!((radius - 20.0).abs() < 0.2, "{radius}");
        let torus = crate::mesh::primitives::torus(10.0, 3.0, 48, 16);
        let all: Vec<u32> = (0..torus.n_faces() as u32).collect();
        assert_eq!(fit_curved(&torus, &all, &normals(&torus)), None);
    }

    /// The fixtures' frustum (r 20 to 10 over 40 mm along unit(1, 0.35, 0.2)), tessellated 48
    /// around and 20 along, fits as its cone: axis from the apex into the cone (minus the
    /// frustum's), apex 80 mm from the wide end, half-angle atan(1/4) = 14.036 degrees, normals
    /// out; a point 1 mm out along the normal is at +1, the normal there the cone's.
    #[test]
    fn a_tessellated_frustum_off_the_axes_fits_its_cone() {
        let axis = normalize([1.0, 0.35, 0.2]);
        let o = [5.0, -3.0, 7.0];
        let m = frustum(48, 20, 20.0, 10.0, 40.0, o, axis);
        let all: Vec<u32> = (0..m.n_faces() as u32).collect();
        let s = fit_curved(&m, &all, &normals(&m)).expect("a cone");
        let Surface::Cone {
            apex,
            axis: a,
            half_angle,
            radius,
            outward,
        } = s
        else {
            panic!("{s:?}")
        };
        assert!(dot(a, axis) < -(1.0 - 1e-9), "{a:?}");
        // Vertices on the cone: the fit is exact up to rounding.
        assert!(
            norm(sub(apex, add(o, scale(axis, 80.0)))) < 1e-6,
            "{apex:?}"
        );
        assert!((half_angle.to_degrees() - 0.25f64.atan().to_degrees()).abs() < 1e-6);
        assert!((radius - 15.0).abs() < 1e-6, "{radius}");
        assert_eq!(outward, 1.0);
        assert_eq!(s.name(), "cone");
        // On the generator at station 10 (radius 17.5), 1 mm out along the normal.
        let (u, _) = crate::geom::plane_basis(axis);
        let on = add(o, add(scale(axis, 10.0), scale(u, 17.5)));
        let nrm = s.normal_at(on).unwrap();
        let k = 0.25f64.atan();
        let want = sub(scale(u, k.cos()), scale(axis, -k.sin()));
        assert!(norm(sub(nrm, want)) < 1e-9, "{nrm:?}");
        assert!((s.signed_distance(add(on, nrm)) - 1.0).abs() < 1e-9);
        assert!((s.radius_at(on).unwrap() - 17.5).abs() < 1e-9);
        assert!((s.radial_distance(on) - 17.5).abs() < 1e-9);
    }

    /// The same frustum, 2 mm triangles, with uniform noise of RMS 0.058 mm on each
    /// coordinate: still its cone, to 0.1 degree and 0.1 mm; turned inside out (a conical
    /// bore, normals toward the axis), the same cone with `outward` -1.
    #[test]
    fn a_noisy_frustum_and_a_conical_bore_fit_their_cone() {
        let axis = normalize([1.0, 0.35, 0.2]);
        let o = [5.0, -3.0, 7.0];
        let mut m = frustum(48, 20, 20.0, 10.0, 40.0, o, axis);
        jitter(&mut m, 0.1, 0x9e37_79b9);
        let all: Vec<u32> = (0..m.n_faces() as u32).collect();
        let check = |s: Surface, sign: f64| {
            let Surface::Cone {
                apex,
                axis: a,
                half_angle,
                outward,
                ..
            } = s
            else {
                panic!("{s:?}")
            };
            assert!(dot(a, axis) < -(0.1f64.to_radians().cos()), "{a:?}");
            assert!(
                (half_angle.to_degrees() - 14.036).abs() < 0.1,
                "{half_angle}"
            );
            // The apex lies 80 mm out on the axis: its error grows as 1 / tan(alpha), 0.4 mm.
            assert!(norm(sub(apex, add(o, scale(axis, 80.0)))) < 0.4, "{apex:?}");
            assert_eq!(outward, sign);
        };
        check(fit_curved(&m, &all, &normals(&m)).expect("a cone"), 1.0);
        for t in m.triangles.iter_mut() {
            t.swap(1, 2);
        }
        check(fit_curved(&m, &all, &normals(&m)).expect("a cone"), -1.0);
    }

    /// The rule between a cylinder and a cone, on faces r 12, 80 mm long along unit(1, 0.35,
    /// 0.2), with noise of RMS 0.058 (the mesh's noise given as such):
    /// - a noisy cylinder has no cone: the one its noise suggests changes its radius over the
    ///   face by less than the fits' tolerance ([`fit_cone`]), so it is its cylinder;
    /// - a cone whose radius changes by 0.25 mm (2.1% of it, just past that tolerance) leaves
    ///   0.090 mm (vertices and centroids) to the best cylinder against 0.051 to its cone: the
    ///   cone does not halve the cylinder's RMS ([`MAX_RMS_OF_SIMPLER`]) and the face is read
    ///   as the cylinder (from 0.3 mm on, 0.103 against 0.051, it is a cone);
    /// - one changing by 0.48 mm (4%) is a cone, of half-angle atan(0.48 / 80) = 0.34 degrees;
    ///   and a cone of 1 degree is one too.
    #[test]
    fn a_cylinder_is_not_taken_for_a_cone_of_a_tiny_half_angle() {
        let axis = normalize([1.0, 0.35, 0.2]);
        let o = [3.0, -2.0, 5.0];
        let noisy = |dr: f64| {
            let mut m = frustum(40, 40, 12.0, 12.0 - dr, 80.0, o, axis);
            jitter(&mut m, 0.1, 0x2545_f491);
            m
        };
        let m = noisy(0.0);
        let all: Vec<u32> = (0..m.n_faces() as u32).collect();
        let n = normals(&m);
        let (verts, tris) = face_samples(&m, &all, &n);
        assert_eq!(fit_cone(&verts, &tris, 0.0), None);
        let s = fit_curved_with(&m, &all, &n, 0.058).expect("a cylinder");
        assert!(matches!(s, Surface::Cylinder { .. }), "{s:?}");
        let read = |dr: f64| {
            let m = noisy(dr);
            let n = normals(&m);
            let (verts, tris) = face_samples(&m, &all, &n);
            let cone = fit_cone(&verts, &tris, 0.058).expect("a cone fit");
            (fit_curved_with(&m, &all, &n, 0.058).expect("a fit"), cone)
        };
        // 0.25 mm: the cone is fitted, and refused by the RMS rule (on the vertices and the
        // triangles' centroids, as fit_curved_with compares them).
        let m = noisy(0.25);
        let n = normals(&m);
        let (verts, tris) = face_samples(&m, &all, &n);
        let points: Vec<[f64; 3]> = verts
            .iter()
            .copied()
            .chain(tris.iter().map(|t| t.2))
            .collect();
        let cone = fit_cone(&verts, &tris, 0.058).expect("a cone fit");
        let s = fit_curved_with(&m, &all, &n, 0.058).expect("a fit");
        assert!(matches!(s, Surface::Cylinder { .. }), "{s:?}");
        let (r_cyl, r_cone) = (rms(&s, &points), rms(&cone, &points));
        assert!(
            r_cone > MAX_RMS_OF_SIMPLER * r_cyl && r_cone < 0.6 * r_cyl,
            "{r_cone} {r_cyl}"
        );
        for (dr, deg) in [
            (0.48, (0.48f64 / 80.0).atan().to_degrees()),
            (80.0 * 1f64.to_radians().tan(), 1.0),
        ] {
            let (s, _) = read(dr);
            let Surface::Cone { half_angle, .. } = s else {
                panic!("{dr}: {s:?}")
            };
            assert!(
                (half_angle.to_degrees() - deg).abs() < 0.05,
                "{dr}: {half_angle}"
            );
        }
    }

    #[test]
    fn lines_meet_cones_on_their_nappe() {
        // Apex at the origin, axis +z, 45 degrees: the nappe is z = sqrt(x^2 + y^2), z > 0.
        let c = Surface::Cone {
            apex: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            half_angle: std::f64::consts::FRAC_PI_4,
            radius: 5.0,
            outward: 1.0,
        };
        let p = c
            .intersect([0.0, 0.0, 5.0], [1.0, 0.0, 0.0], [4.0, 0.0, 5.0])
            .unwrap();
        assert!(norm(sub(p, [5.0, 0.0, 5.0])) < 1e-12, "{p:?}");
        // A line parallel to the axis meets both nappes, at z = 3 and z = -3: the nappe's
        // point, though the mirror's is nearer to `near`.
        let p = c
            .intersect([3.0, 0.0, 3.0], [0.0, 0.0, 1.0], [3.0, 0.0, -3.0])
            .unwrap();
        assert!(norm(sub(p, [3.0, 0.0, 3.0])) < 1e-12, "{p:?}");
        // A line parallel to a generator meets the cone once.
        let p = c
            .intersect([-1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0; 3])
            .unwrap();
        assert!(norm(sub(p, [-0.5, 0.0, 0.5])) < 1e-12, "{p:?}");
        // The one parallel to the generator on the other side meets only the mirror nappe.
        assert_eq!(
            c.intersect([1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0; 3]),
            None
        );
        // Below the apex, the mirror nappe is not the cone: a horizontal line there misses it.
        assert_eq!(
            c.intersect([0.0, 0.0, -2.0], [1.0, 0.0, 0.0], [2.0, 0.0, -2.0]),
            None
        );
        // Behind the apex the nearest point is the apex.
        assert!((c.signed_distance([0.0, 0.0, -2.0]) - 2.0).abs() < 1e-12);
        assert!((c.signed_distance([0.0, 0.0, 2.0]) + 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn lines_meet_cylinders_and_spheres_where_expected() {
        let c = Surface::Cylinder {
            point: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            radius: 5.0,
            outward: 1.0,
        };
        let p = c
            .intersect([0.0, 0.0, 2.0], [1.0, 0.0, 0.0], [4.0, 0.0, 2.0])
            .unwrap();
        assert!(norm(sub(p, [5.0, 0.0, 2.0])) < 1e-12);
        let s = Surface::Sphere {
            center: [0.0; 3],
            radius: 2.0,
            outward: 1.0,
        };
        let p = s
            .intersect([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -3.0, 0.0])
            .unwrap();
        assert!(norm(sub(p, [0.0, -2.0, 0.0])) < 1e-12);
        assert_eq!(
            c.intersect([0.0, 9.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]),
            None
        );
    }
}
