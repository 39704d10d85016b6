//! The paper's stage 5, kept to measure against: a feature is an island of the multiscale
//! filtering as it stands; its axis is the SVD line through its clusters' centroids (base to
//! tip), its height the extent of its vertices along the axis, and its cross-section the convex
//! outline of its vertices projected on the plane normal to the axis. The paper does not say
//! how a pocket is told from a protrusion; here a hot island is a protrusion and a cold one
//! (a basin of low retention) a pocket.

use super::profile;
use super::{axis_by_centroids, centroid};
use crate::filtering::Candidate;
use crate::geom::plane_basis;
use crate::geom::{add, dot, normalize, scale};
use crate::mesh::Mesh;
use crate::report::{CrossSection, Feature, FeatureKind};

/// The paper's feature for `candidate` (vertices of `work`), reported over the input's
/// vertices through `to_input`; `None` when it has fewer than three vertices.
pub fn feature(work: &Mesh, candidate: &Candidate, to_input: &[u32]) -> Option<Feature> {
    if candidate.vertices.len() < 3 {
        return None;
    }
    let axis = axis_by_centroids(&candidate.centroids).or_else(|| {
        // A single cluster: the mean normal of its vertices.
        let normals = work.vertex_normals();
        let mut n = [0.0; 3];
        for &v in &candidate.vertices {
            n = add(n, normals[v as usize]);
        }
        let n = normalize(n);
        (n != [0.0; 3]).then_some(n)
    })?;
    let along: Vec<f64> = candidate
        .vertices
        .iter()
        .map(|&v| dot(axis, work.positions[v as usize]))
        .collect();
    let lo = along.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = along.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (u, w) = plane_basis(axis);
    let pts: Vec<[f64; 2]> = candidate
        .vertices
        .iter()
        .map(|&v| {
            let p = work.positions[v as usize];
            [dot(p, u), dot(p, w)]
        })
        .collect();
    let hull = profile::convex_hull(&pts);
    if hull.len() < 3 {
        return None;
    }
    let prof = profile::classify(&hull);
    let c = centroid(work, &candidate.vertices);
    let base_point = add(
        add(scale(u, prof.centroid[0]), scale(w, prof.centroid[1])),
        scale(axis, lo),
    );
    let outline = hull
        .iter()
        .map(|q| add(add(scale(u, q[0]), scale(w, q[1])), scale(axis, lo)))
        .collect();
    let mut vertices: Vec<u32> = candidate
        .vertices
        .iter()
        .map(|&v| to_input[v as usize])
        .collect();
    vertices.sort_unstable();
    let kind = if candidate.cold {
        FeatureKind::Pocket
    } else {
        FeatureKind::Protrusion
    };
    let cross_section = CrossSection {
        shape: prof.shape.to_string(),
        area: prof.area,
        dimensions: prof.dimensions,
        outline,
    };
    Some(Feature {
        centroid: c,
        vertices,
        confidence: candidate.contrast.clamp(0.0, 1.0),
        ..Feature::new(kind, axis, hi - lo, base_point, cross_section)
    })
}
