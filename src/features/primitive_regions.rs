//! Curved faces joined tangentially, split into the primitives they are made of.
//!
//! Faces are cut along sharp edges ([`super::patches`]); where two curved surfaces meet
//! tangentially (a dome on a disk's side, a hemispherical end on a shaft) no edge is sharp and
//! the two grow into one face that no single primitive fits, so neither hosts a feature. Here
//! such a face is grown again, this time by fitted primitive (region growing on the fit, as
//! the shape-detection literature does it): from a seed, a small disc of triangles is fitted
//! with a cylinder or a sphere ([`super::surfaces::fit_curved`]); the region then grows over
//! neighbouring triangles that lie on that surface (vertices within a distance tolerance,
//! normal within an angle), refitting as it doubles. Regions covering a large enough share of
//! the face become faces of their own; what is left stays one face.

use super::patches::{Halfedges, NO_TWIN};
use super::surfaces::{Surface, fit_curved_with, rms_of_triangles};
use crate::geom::dot;
use crate::mesh::Mesh;

/// Triangles of the disc first fitted around a seed.
const SEED_TRIANGLES: usize = 40;

/// Seeds tried per face before giving up on it.
const MAX_SEEDS: usize = 24;

/// A region is kept when it has at least this many triangles and this share of its face's
/// area (a dome's hemisphere is 70% of the dome-and-side face; a stray fit on a fillet's
/// strip of 40 triangles is not a face).
const MIN_TRIANGLES: usize = 60;
const MIN_AREA_SHARE: f64 = 0.15;

/// A triangle joins a region when its normal is within this many degrees of the surface's.
const NORMAL_DEG: f64 = 10.0;

/// Distance tolerance of the growth, as a fraction of the fitted radius (and at least three
/// times the seed fit's RMS, so noise does not stop it): 2%, the fits' own acceptance.
const DISTANCE_FRACTION: f64 = 0.02;

/// Splits each face of `label` (triangle to face) listed in `faces` into fitted primitive
/// regions; returns the new number of labels.
pub fn split(
    mesh: &Mesh,
    halfedges: &Halfedges,
    normals: &[[f64; 3]],
    label: &mut [u32],
    mut n_labels: u32,
    faces: &[u32],
    noise: f64,
) -> u32 {
    let nf = mesh.n_faces();
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); n_labels as usize];
    for f in 0..nf {
        members[label[f] as usize].push(f as u32);
    }
    let neighbours = |f: u32| {
        (0..3).filter_map(move |k| {
            let t = halfedges.twin[(3 * f + k) as usize];
            (t != NO_TWIN).then_some(t / 3)
        })
    };
    let cos_normal = NORMAL_DEG.to_radians().cos();
    for &l in faces {
        let tris = std::mem::take(&mut members[l as usize]);
        let face_area: f64 = tris.iter().map(|&f| mesh.face_area(f as usize)).sum();
        if tris.len() < MIN_TRIANGLES || face_area <= 0.0 {
            continue;
        }
        // Claimed triangles of this face: u32::MAX free, else the new label.
        let mut claimed = vec![u32::MAX; nf];
        let mut seeds_tried = 0;
        // Seeds in a fixed order spread over the face (every k-th triangle).
        let step = (tris.len() / MAX_SEEDS).max(1);
        for &seed in tris.iter().step_by(step) {
            if seeds_tried >= MAX_SEEDS {
                break;
            }
            if claimed[seed as usize] != u32::MAX {
                continue;
            }
            seeds_tried += 1;
            // The seed disc: breadth first within the face's free triangles.
            let mut region = vec![seed];
            let mut inside = std::collections::HashSet::from([seed]);
            let mut i = 0;
            while i < region.len() && region.len() < SEED_TRIANGLES {
                let f = region[i];
                i += 1;
                for g in neighbours(f) {
                    if label[g as usize] == l && claimed[g as usize] == u32::MAX && inside.insert(g)
                    {
                        region.push(g);
                    }
                }
            }
            let Some(mut surf) = fit_curved_with(mesh, &region, normals, noise) else {
                continue;
            };
            let tol_of = |s: &Surface, r: &[u32]| {
                (DISTANCE_FRACTION * s.radius().unwrap_or(0.0))
                    .max(3.0 * rms_of_triangles(s, mesh, r))
            };
            let mut tol = tol_of(&surf, &region);
            let mut refit_at = 2 * region.len();
            let mut i = 0;
            while i < region.len() {
                let f = region[i];
                i += 1;
                for g in neighbours(f) {
                    let gi = g as usize;
                    if label[gi] != l || claimed[gi] != u32::MAX || inside.contains(&g) {
                        continue;
                    }
                    let [a, b, c] = mesh.corners(gi);
                    let on = [a, b, c]
                        .iter()
                        .all(|&p| surf.signed_distance(p).abs() <= tol);
                    let centre = crate::geom::mean(&[a, b, c]);
                    let aligned = surf
                        .normal_at(centre)
                        .is_some_and(|m| dot(m, normals[gi]) > cos_normal);
                    if on && aligned {
                        inside.insert(g);
                        region.push(g);
                    }
                }
                if region.len() >= refit_at {
                    refit_at = 2 * region.len();
                    match fit_curved_with(mesh, &region, normals, noise) {
                        Some(s) => {
                            surf = s;
                            tol = tol_of(&surf, &region);
                        }
                        None => break,
                    }
                }
            }
            let area: f64 = region.iter().map(|&f| mesh.face_area(f as usize)).sum();
            if region.len() < MIN_TRIANGLES || area < MIN_AREA_SHARE * face_area {
                continue;
            }
            // The whole face fits: nothing to split (the face itself will be fitted).
            if region.len() == tris.len() {
                break;
            }
            for &f in &region {
                claimed[f as usize] = n_labels;
            }
            n_labels += 1;
        }
        for &f in &tris {
            if claimed[f as usize] != u32::MAX {
                label[f as usize] = claimed[f as usize];
            }
        }
    }
    n_labels
}
