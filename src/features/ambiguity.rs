//! Where the part's own geometry leaves its features open: the surface that neither a fitted
//! face (a plane, a cylinder, a sphere) nor a recognized feature (its walls, tip or floor,
//! and its blends) explains.
//!
//! The heat stages earn their run there and nowhere else. On a part whose every triangle is
//! explained, the heat islands can only agree with the rims (measured over every fixture,
//! scans included: `--skip-heat` gives the same features with the same measures, F1 1.000, in
//! 0.02 s instead of 1.6 s a part), so the default skips them. Surface that nothing explains
//! (a freeform bump, a worn or heavily smoothed scan) is where a feature may hide from the
//! rims: there the heat stages run and their islands may propose features.
//!
//! Not every unexplained triangle is such a place. A scan rounds every edge of the part, and
//! the host's own rounded edges (between two planar faces of the stock, or around a feature
//! whose rim is not part of it) are strips a few cells wide that no primitive fits. A strip
//! cannot hold a feature; a region is *open* when it is wider than a strip: its thickness
//! (twice its area over its boundary length: a strip's width, a disk's radius) is more than
//! [`AmbiguityParams::min_thickness`] times the mesh's median edge length and its area more
//! than [`AmbiguityParams::min_area_fraction`] of the part's.

use super::patches::Patches;
use super::rims::RimFeature;
use crate::mesh::Mesh;
use crate::mesh::halfedges::{NO_TWIN, endpoints};

/// When unexplained surface counts as open (see the module's text).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct AmbiguityParams {
    /// A region is open when its thickness (2 area / boundary length) exceeds this many
    /// median edge lengths. Default 4: over every fixture mesh the unexplained regions are
    /// 0.03 to 1.14 edge lengths thick (the thickest: the rotated scans' rounded outer edges,
    /// one strip of 6.7% of the part's area, 1.0 mm thick on a 0.88 mm mesh).
    #[serde(rename = "open_min_thickness_edges")]
    pub min_thickness: f64,
    /// ... and its area this fraction of the part's. Default 0.002 (12.8 mm^2, a disk of 2 mm
    /// radius, on a 40 x 40 x 20 block).
    #[serde(rename = "open_min_area_fraction")]
    pub min_area_fraction: f64,
}

impl Default for AmbiguityParams {
    fn default() -> Self {
        Self {
            min_thickness: 4.0,
            min_area_fraction: 0.002,
        }
    }
}

/// One connected region of unexplained triangles.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Its triangles, sorted.
    pub triangles: Vec<u32>,
    /// Its area, in squared mesh units.
    pub area: f64,
    /// Twice its area over its boundary length, in mesh units: a strip's width, a disk's
    /// radius.
    pub thickness: f64,
}

/// The connected regions (across edges) of triangles that no fitted face and no feature
/// explains, largest first.
pub fn unexplained_regions(mesh: &Mesh, patches: &Patches, features: &[RimFeature]) -> Vec<Region> {
    let nf = mesh.n_faces();
    let mut explained = vec![false; nf];
    for (f, e) in explained.iter_mut().enumerate() {
        let p = &patches.patches[patches.of_triangle[f] as usize];
        *e = p.planar || p.surface.is_some();
    }
    for feature in features {
        for &t in &feature.triangles {
            explained[t as usize] = true;
        }
    }
    let mut seen = explained.clone();
    let mut out = Vec::new();
    for seed in 0..nf {
        if seen[seed] {
            continue;
        }
        seen[seed] = true;
        let mut stack = vec![seed as u32];
        let mut triangles = Vec::new();
        let (mut area, mut boundary) = (0.0, 0.0);
        while let Some(f) = stack.pop() {
            triangles.push(f);
            area += mesh.face_area(f as usize);
            for h in 3 * f..3 * f + 3 {
                let twin = patches.halfedges.twin[h as usize];
                let inside = twin != NO_TWIN && {
                    let g = twin / 3;
                    if !seen[g as usize] {
                        seen[g as usize] = true;
                        stack.push(g);
                    }
                    !explained[g as usize]
                };
                if !inside {
                    let (a, b) = endpoints(mesh, h);
                    boundary += crate::geom::norm(crate::geom::sub(
                        mesh.positions[b as usize],
                        mesh.positions[a as usize],
                    ));
                }
            }
        }
        triangles.sort_unstable();
        let thickness = if boundary > 0.0 {
            2.0 * area / boundary
        } else {
            f64::INFINITY
        };
        out.push(Region {
            triangles,
            area,
            thickness,
        });
    }
    out.sort_by(|a, b| b.area.total_cmp(&a.area));
    out
}

/// The rounding the mesh gives the part's edges, in mesh units: the area-weighted mean
/// thickness of the unexplained regions that are not open (the strips along edges that no
/// feature owns; see the module's text), 0 when there is none. A CAD tessellation has no such
/// strip (0 on every uniform2, raw and scad fixture); a scan rounds every edge and its strips
/// are 0.6 to 1.0 mm thick (0.88 mm cells).
pub fn edge_rounding<'a>(regions: impl Iterator<Item = &'a Region>, open: &[Region]) -> f64 {
    let (mut area, mut weighted) = (0.0, 0.0);
    for r in regions.filter(|r| !open.iter().any(|o| o.triangles == r.triangles)) {
        if r.thickness.is_finite() {
            area += r.area;
            weighted += r.area * r.thickness;
        }
    }
    if area > 0.0 { weighted / area } else { 0.0 }
}

/// A feature's blend is reported only when larger than this many times the mesh's edge
/// rounding ([`edge_rounding`]): a smaller one cannot be told from the rounding the mesh puts
/// on every edge of the part. Measured on the scans: the blends read where the designed edges
/// are sharp are 0.30 to 1.11 mm (11 reported, 2 true), the strips 0.6 to 1.0 mm thick, the
/// true blends read 1.87 to 2.59 mm.
pub const MIN_BLEND_OVER_ROUNDING: f64 = 1.5;

/// The regions of `regions` that are open (see the module's text), given the mesh's median
/// edge length and the part's area.
pub fn open_regions<'a>(
    regions: &'a [Region],
    params: &AmbiguityParams,
    median_edge: f64,
    part_area: f64,
) -> impl Iterator<Item = &'a Region> + 'a {
    let (min_thickness, min_area) = (
        params.min_thickness * median_edge,
        params.min_area_fraction * part_area,
    );
    regions
        .iter()
        .filter(move |r| r.thickness > min_thickness && r.area > min_area)
}

/// A feature on open surface: the heat signature proposed it, the region and its rim measure
/// it.
#[derive(Debug, Clone)]
pub struct OpenFeature {
    /// Protrusion or pocket: the side of the rim plane the region lies on.
    pub kind: crate::report::FeatureKind,
    /// Unit normal of the plane fitted to the region's rim, oriented like the surrounding
    /// faces (outward): from base to tip, or from floor to opening.
    pub direction: [f64; 3],
    /// Extent of the region along `direction` from the rim plane, in mesh units (report-v1).
    pub height: f64,
    /// Where the profile's centroid meets the rim plane.
    pub base_point: [f64; 3],
    /// The section at mid-height (or the hull of the region's projection where it does not
    /// close).
    pub profile: super::profile::Profile,
    /// The profile's outline on the rim plane.
    pub outline: Vec<[f64; 3]>,
    /// The region's vertices, ascending.
    pub vertices: Vec<u32>,
    /// The heat contrast of its tip with its rim, `|tip - rim| / rim` of the retention values
    /// (dimensionless, above [`MIN_HEAT_CONTRAST`]).
    pub contrast: f64,
}

/// An open region is a feature when the retention of its tip (its vertices in the farthest
/// tenth of its extent from the rim plane) differs from its rim's by this fraction. Measured on
/// a 60 x 60 x 10 slab with a saddle top (z = 0.004 (x^2 - y^2) about its centre): the
/// retention value varies by 2.5% over the saddle away from the slab's edges, while a smooth
/// bump 8 high (sigma 6) on it keeps 14% more at its tip than at its foot, and the slab's
/// sharp edges 12% more than the saddle.
pub const MIN_HEAT_CONTRAST: f64 = 0.05;

/// The feature an open region holds, when the heat signature says its tip stands out from its
/// rim; `None` otherwise.
///
/// Why not the paper's islands: on that saddle slab they are its four corners (hot, sharp)
/// and none is the bump; the retention compared *within* the region sees it. And why not the
/// island's own measures (an axis through its clusters' centroids, the extent of its
/// vertices): off by degrees and 13% of the height on the fixtures (README). The heat says
/// *there is a feature*; the region measures it: the rim is where the fitted
/// faces stop, its plane the host, the height the region's extent from it.
///
/// `retention`: the retention value of every vertex of `mesh` (NaN where there is none).
pub fn propose(
    mesh: &Mesh,
    patches: &Patches,
    region: &Region,
    retention: &[f64],
) -> Option<OpenFeature> {
    use crate::geom::{add, dot, normalize, plane_basis, scale};
    use crate::report::FeatureKind;
    let vertices = mesh.vertices_of(&region.triangles);
    // The rim: the region's boundary edges, and the faces just outside them.
    let mut rim = Vec::new();
    let mut rim_vertices = Vec::new();
    let mut outside_normal = [0.0; 3];
    for &f in &region.triangles {
        for h in 3 * f..3 * f + 3 {
            let twin = patches.halfedges.twin[h as usize];
            let out = twin == NO_TWIN || region.triangles.binary_search(&(twin / 3)).is_err();
            if out {
                let (a, _) = endpoints(mesh, h);
                rim.push(mesh.positions[a as usize]);
                rim_vertices.push(a);
                if twin != NO_TWIN {
                    let g = (twin / 3) as usize;
                    outside_normal = add(
                        outside_normal,
                        scale(mesh.face_normal(g), mesh.face_area(g)),
                    );
                }
            }
        }
    }
    if rim.len() < 3 {
        return None;
    }
    let axes = super::surfaces::principal_axes(&rim)?;
    let c = axes.mean;
    let mut n = normalize(axes.vectors[0]);
    if dot(n, outside_normal) < 0.0 {
        n = scale(n, -1.0);
    }
    let d0 = dot(n, c);
    let offset = |v: u32| dot(n, mesh.positions[v as usize]) - d0;
    let (hi, lo) = vertices.iter().fold((0.0f64, 0.0f64), |(h, l), &v| {
        (h.max(offset(v)), l.min(offset(v)))
    });
    let (kind, height, sign) = if hi >= -lo {
        (FeatureKind::Protrusion, hi, 1.0)
    } else {
        (FeatureKind::Pocket, -lo, -1.0)
    };
    if height <= 0.0 {
        return None;
    }
    // The heat's say: the tip's retention against the rim's.
    let mean_of = |vs: &mut dyn Iterator<Item = u32>| {
        let (sum, k) = vs
            .map(|v| retention.get(v as usize).copied().unwrap_or(f64::NAN))
            .filter(|x| x.is_finite())
            .fold((0.0, 0usize), |(s, k), x| (s + x, k + 1));
        (k > 0).then(|| sum / k as f64)
    };
    let tip = mean_of(
        &mut vertices
            .iter()
            .copied()
            .filter(|&v| sign * offset(v) >= 0.9 * height),
    )?;
    let base = mean_of(&mut rim_vertices.iter().copied())?;
    if base.abs() <= 0.0 {
        return None;
    }
    // Only the size of the contrast counts: the heat kernel is intrinsic (it depends on the
    // surface's metric alone), and a bump and a dent of one shape are isometric. Measured: a
    // Gaussian dent 6 deep on the saddle slab keeps 8.0% more heat at its floor than at its
    // rim, a bump 8 high 13.5% more at its tip. The side of the rim plane gives the kind.
    let contrast = (tip - base) / base.abs();
    if contrast.abs() < MIN_HEAT_CONTRAST {
        return None;
    }
    let basis = plane_basis(n);
    let mid = super::section::section(mesh, &region.triangles, n, d0 + sign * 0.5 * height, basis);
    let profile = match &mid {
        Some(s) => super::profile::classify(&s.outline),
        None => {
            let pts: Vec<[f64; 2]> = vertices
                .iter()
                .map(|&v| {
                    let p = mesh.positions[v as usize];
                    [dot(p, basis.0), dot(p, basis.1)]
                })
                .collect();
            let hull = super::profile::convex_hull(&pts);
            if hull.len() < 3 {
                return None;
            }
            super::profile::classify(&hull)
        }
    };
    let lift = |q: [f64; 2]| {
        add(
            add(scale(basis.0, q[0]), scale(basis.1, q[1])),
            scale(n, d0),
        )
    };
    let outline = mid
        .map(|s| s.outline.iter().map(|&q| lift(q)).collect())
        .unwrap_or_default();
    Some(OpenFeature {
        kind,
        direction: n,
        height,
        base_point: lift(profile.centroid),
        profile,
        outline,
        vertices,
        contrast: contrast.abs(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn region(first: u32, area: f64, thickness: f64) -> Region {
        Region {
            triangles: vec![first, first + 1],
            area,
            thickness,
        }
    }

    /// The rounding is the strips' area-weighted thickness; open regions and regions without a
    /// boundary (a whole closed surface) do not count; no strip, no rounding.
    #[test]
    fn edge_rounding_weighs_the_strips_by_area() {
        let strips = [
            region(0, 10.0, 0.8),
            region(2, 30.0, 1.0),
            region(4, 500.0, 9.0),
            region(6, 1.0, f64::INFINITY),
        ];
        let open = [strips[2].clone()];
        let r = edge_rounding(strips.iter(), &open);
        assert!((r - (8.0 + 30.0) / 40.0).abs() < 1e-12, "{r}");
        assert_eq!(edge_rounding(strips[2..3].iter(), &open), 0.0);
        assert_eq!(edge_rounding([].iter(), &[]), 0.0);
    }
}
