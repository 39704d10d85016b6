//! Stage 5: from candidate regions to measured features.
//!
//! The paper fits a line through the centroids of a feature's clusters (SVD) for its axis,
//! projects the feature's vertices on the plane normal to it for the cross-section, and takes
//! the extent along the axis as the height. Measured on FreeCAD parts, that gives axes a few
//! degrees off and heights about 13% off, because the clusters' centroids are not on the axis
//! (rings are cut by the mesh) and the extent of the cluster vertices is not the height of the
//! part. This stage goes past it where the part itself says more (each change is measured in
//! the README's table):
//!
//! - [`patches`] splits the surface into faces (planes, cylinders, ...) along sharp edges;
//! - [`rims`] finds each planar face's inner boundary loops: a machined feature's rim is a
//!   closed loop on its host face, *concave* for a protrusion (the wall rises from the face) and
//!   *convex* for a pocket (the wall sinks into it); the region beyond the loop, up to the rims
//!   of other faces, is the feature (walls and tip or floor); a pocket whose region ends on a
//!   rim of an opposite face is a through hole;
//! - the direction is the host face's fitted normal (exact for a planar host), the height the
//!   distance from the host plane to the feature's cap (its farthest face parallel to the
//!   host), or to the opposite host of a through hole;
//! - [`open_pockets`] finds the pockets that break out through a wall, which have no closed
//!   rim, from their floors;
//! - [`profile`] classifies the rim polygon (circle, rectangle, hexagon, slot, L, polygon) and
//!   measures it.
//!
//! The paper's own measurement is kept as [`axis_by_centroids`] for the paper-faithful mode.

pub mod ambiguity;
pub mod breakout;
pub mod classify;
pub mod curved;
pub mod open_pockets;
pub mod paper;
pub mod patches;
pub mod patterns;
pub mod primitive_regions;
pub mod profile;
pub mod rims;
pub mod section;
pub mod stock;
pub mod surfaces;
pub mod tolerances;

use crate::geom::{dot, normalize, sub};
use crate::mesh::Mesh;

/// Parameters of the feature stage.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct FeatureParams {
    /// Two triangles sharing an edge lie on the same face when their (filtered, see
    /// [`patches::filtered_normals`]) normals differ by less than this, in degrees. Default 35:
    /// above the 29 degrees between the facets of a 0.5 rad angular deflection, well below the
    /// 90 degrees of a machined edge. Measured on the fixtures: 50 without normal filtering
    /// let noisy meshes leak across edges (F1 0.30 on the noisy variant), 35 with three
    /// rounds of filtering gives F1 1.0 on every variant.
    pub smooth_angle_deg: f64,
    /// A face is planar when all its triangle normals are within this of their mean, in
    /// degrees. Default 12 (tolerates vertex noise of 5% of the edge length).
    pub planar_tolerance_deg: f64,
    /// A region beyond a rim that covers more than this fraction of the part's area is not a
    /// feature (the loop was the outline of a step, not a rim). Default 0.5.
    pub max_area_fraction: f64,
    /// When unexplained surface counts as open, for `heat_stages` auto
    /// ([`ambiguity::AmbiguityParams`]).
    #[serde(flatten)]
    pub ambiguity: ambiguity::AmbiguityParams,
}

impl Default for FeatureParams {
    fn default() -> Self {
        Self {
            smooth_angle_deg: 35.0,
            planar_tolerance_deg: 12.0,
            max_area_fraction: 0.5,
            ambiguity: ambiguity::AmbiguityParams::default(),
        }
    }
}

/// The paper's axis: the best-fit line (SVD) through `points` (the centroids of a feature's
/// clusters, base to tip). Returns the unit direction oriented from the first point towards the
/// last, or `None` for fewer than two distinct points.
pub fn axis_by_centroids(points: &[[f64; 3]]) -> Option<[f64; 3]> {
    if points.len() < 2 {
        return None;
    }
    // Principal direction of the scatter matrix = first right singular vector.
    let axes = surfaces::principal_axes(points)?;
    if axes.values[2] <= 0.0 {
        return None;
    }
    let mut a = normalize(axes.vectors[2]);
    let span = sub(points[points.len() - 1], points[0]);
    if dot(a, span) < 0.0 {
        a = [-a[0], -a[1], -a[2]];
    }
    Some(a)
}

/// Mean of the positions of `vertices`.
pub fn centroid(mesh: &Mesh, vertices: &[u32]) -> [f64; 3] {
    let mut c = [0.0; 3];
    if vertices.is_empty() {
        return c;
    }
    for &v in vertices {
        let p = mesh.positions[v as usize];
        for k in 0..3 {
            c[k] += p[k];
        }
    }
    let n = vertices.len() as f64;
    [c[0] / n, c[1] / n, c[2] / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svd_axis_of_points_on_a_line() {
        let d = normalize([1.0, 2.0, -0.5]);
        let pts: Vec<[f64; 3]> = (0..5)
            .map(|i| {
                let t = i as f64 * 1.7;
                [3.0 + t * d[0], -1.0 + t * d[1], 2.0 + t * d[2]]
            })
            .collect();
        let a = axis_by_centroids(&pts).unwrap();
        assert!((dot(a, d) - 1.0).abs() < 1e-12);
        let mut rev = pts.clone();
        rev.reverse();
        let b = axis_by_centroids(&rev).unwrap();
        assert!((dot(b, d) + 1.0).abs() < 1e-12);
        assert!(axis_by_centroids(&pts[..1]).is_none());
    }
}
