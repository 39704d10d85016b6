//! Features on curved hosts: holes, keyways and bosses on a shaft's cylinder, a cone or a
//! dome's sphere ([`super::surfaces`] fits the host).
//!
//! On a planar host the feature's direction is the host's normal and its height the distance
//! from the host plane to its cap. On a curved host neither holds: the host's normal turns
//! along the rim, and the rim is not planar. Here:
//! - direction: the feature's own axis, the direction most orthogonal to its walls' normals
//!   (a hole's or boss's cylinder, a keyway's sides and round ends are all parallel to it),
//!   replaced by its cap's normal (floor or tip) when the feature has a planar cap within 10
//!   degrees of it (a cap's mean normal averages more triangles than a thin wall's);
//! - height: the extent of the feature's surface along that direction (report-v1: from the
//!   floor to the rim's highest point for a pocket, from the base's lowest point to the tip for
//!   a protrusion);
//! - cross-section: the section at mid-height, normal to the direction;
//! - kind: the side of the host surface its surface lies on (the signed distance of its
//!   triangles' centroids, not a tangent plane, so a long keyway on a thin shaft is still below
//!   its host);
//! - through: a pocket whose region reaches another rim on a host facing the other way
//!   ([`THROUGH_COS`]); found from both ends, it is kept from the end where its axis is
//!   canonical (the axis, unlike the two ends' host normals, is one line).

use super::patches::{Patches, endpoints};
use super::profile::{self, area_centroid};
use super::rims::{
    Loop, Region, RimFeature, canonical, cap_height, lift, perimeter, plane_points, reported_draft,
    rim_agreement,
};
use super::section::{self, FeatureShape, cap_measures};
use super::surfaces::{Surface, extrusion_axis};
use crate::geom::{dot, scale};
use crate::mesh::Mesh;
use crate::report::FeatureKind;

/// Triangles whose normal is within this cosine of orthogonal to the host normal are the
/// feature's walls for the axis fit (60 degrees from the host's normal and beyond).
const WALL_COS: f64 = 0.5;

/// A feature spans more, along its host's normal, than this many times the host's RMS distance to
/// its fitted surface (its noise): 0.05 mm noise on the noisy fixtures, 0.3 mm; the smallest
/// fixture features reach 3 mm.
pub(super) const MIN_REACH_OF_NOISE: f64 = 6.0;

/// A planar cap whose normal is within this many degrees of the walls' axis gives the
/// direction.
const CAP_DEG: f64 = 10.0;

/// A pocket is through when another rim its region reaches lies on a host whose normal there
/// is within 60 degrees of opposite to this rim's (cosine -0.5). Through a cylinder or a
/// sphere a straight hole's two ends face opposite ways; through a cone of half-angle alpha
/// the far normal is turned by 2 alpha from opposite (28 degrees on the fixtures' frustum,
/// past the planar hosts' 14-degree rule), so cones up to 30 degrees are covered.
const THROUGH_COS: f64 = -0.5;

/// The feature beyond loop `li` on the curved `host`; `None` when it cannot be measured (no
/// mid-height section and no usable rim) or when it is the far end of a through hole whose
/// other end is kept.
pub(super) fn feature(
    mesh: &Mesh,
    patches: &Patches,
    loops: &[Loop],
    li: usize,
    region: Region,
    host: Surface,
) -> Option<RimFeature> {
    let l = &loops[li];
    let n = l.normal;
    let vertices = mesh.vertices_of(&region.triangles);
    // The side of the host the feature's surface lies on: the area-weighted signed distance
    // of its triangles' centroids. Not its vertices': the walls of a through hole in a raw
    // tessellation have none but its two rims', all on the host, and their mean sign is the
    // fit's error (a cone's through hole read as a boss), while the walls' centroids lie
    // inside the material.
    let (mut moment, mut area) = (0.0, 0.0);
    for &f in &region.triangles {
        let [a, b, c] = mesh.corners(f as usize);
        let w = mesh.face_area(f as usize);
        moment += w * host.signed_distance(crate::geom::mean(&[a, b, c]));
        area += w;
    }
    let mean = if area > 0.0 { moment / area } else { 0.0 };
    // A feature stands off its host by more than the host's own noise: on a noisy dome, a
    // triangle or two tilted past the smooth angle leave a loop of 3 edges around a bump of
    // 0.1 mm (the planar faces rejoin such bumps, see `patches`).
    let host_rms = super::surfaces::rms_of_triangles(
        &host,
        mesh,
        &patches.patches[l.patch as usize].triangles,
    );
    // The extent along the host's normal, not the distance off the host: the walls of a
    // through hole in a raw tessellation have no vertex but its two rims', all on the host.
    let along_n = vertices.iter().map(|&v| dot(n, mesh.positions[v as usize]));
    let (lo_n, hi_n) = along_n.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if hi_n - lo_n <= MIN_REACH_OF_NOISE * host_rms {
        return None;
    }
    let kind = if mean > 0.0 {
        FeatureKind::Protrusion
    } else {
        FeatureKind::Pocket
    };
    let through_host = match kind {
        FeatureKind::Pocket => region
            .touched
            .iter()
            .copied()
            .find(|&o| dot(loops[o].normal, n) < THROUGH_COS),
        _ => None,
    };
    let direction = axis(mesh, patches, &region.triangles, n);
    if through_host.is_some() && !canonical(direction) {
        return None;
    }
    // And off it: a blind feature has vertices (its floor, its tip) that far from the host
    // surface itself. The extent alone also counts the host's own curvature under the rim: a
    // noise bump of 7 vertices on an r 4.1 boss's wall spanned 0.39 mm along its normal but
    // stood 0.15 mm off the wall (3 sigma of the noise). A through hole's walls may have no
    // vertex off the host (a raw tessellation's), and it has its partner rim instead.
    let stand_off = vertices
        .iter()
        .map(|&v| host.signed_distance(mesh.positions[v as usize]).abs())
        .fold(0.0, f64::max);
    if through_host.is_none() && stand_off <= MIN_REACH_OF_NOISE * host_rms {
        return None;
    }
    let along = |v: &u32| dot(direction, mesh.positions[*v as usize]);
    let lo = vertices.iter().map(along).fold(f64::INFINITY, f64::min);
    let hi = vertices.iter().map(along).fold(f64::NEG_INFINITY, f64::max);
    let height = hi - lo;
    if !(height > 0.0) {
        return None;
    }
    let rim_pts: Vec<[f64; 3]> = l
        .halfedges
        .iter()
        .map(|&h| mesh.positions[endpoints(mesh, h).0 as usize])
        .collect();
    let rim_along = rim_pts.iter().map(|&p| dot(direction, p));
    let (d0, sign) = match kind {
        // From the base's lowest point up; from the rim's highest point down.
        FeatureKind::Protrusion => (rim_along.fold(f64::INFINITY, f64::min), 1.0),
        _ => (rim_along.fold(f64::NEG_INFINITY, f64::max), -1.0),
    };
    let offsets: Vec<f64> = vertices.iter().map(|v| along(v) - d0).collect();
    let (_, cap) = cap_height(
        mesh,
        patches,
        &region.triangles,
        direction,
        d0,
        kind,
        &offsets,
    );
    // A blind feature with a cap is measured on fitted surfaces, not on its extreme vertices:
    // from the rim's highest (a pocket) or lowest (a boss) point on the host surface, each rim
    // vertex within the noise of the fitted host projected on it, to the cap's mean level. The extremes of noisy
    // vertices stand about 3 sigma past the surfaces (on the noisy cone parts, heights 2.0 to
    // 2.2% long at 0.05 mm noise).
    let height = match cap.filter(|_| through_host.is_none()) {
        Some(c) => {
            // Only a vertex within 3 times the noise of the host moves onto it: farther, the
            // fit is what is off (a raw dome's sphere fitted 0.5 mm low, the disk's side in
            // its face), and the vertex is where the surface is.
            let on_host = |p: [f64; 3]| {
                let d = host.signed_distance(p);
                match host.normal_at(p) {
                    Some(nh) if d.abs() <= 3.0 * patches.noise => crate::geom::sub(p, scale(nh, d)),
                    _ => p,
                }
            };
            let rim_level = rim_pts.iter().map(|&p| dot(direction, on_host(p)));
            let rim_level = match kind {
                FeatureKind::Protrusion => rim_level.fold(f64::INFINITY, f64::min),
                _ => rim_level.fold(f64::NEG_INFINITY, f64::max),
            };
            let cap_vertices = mesh.vertices_of(&patches.patches[c as usize].triangles);
            let cap_level = cap_vertices.iter().map(along).sum::<f64>() / cap_vertices.len() as f64;
            let h = (cap_level - rim_level).abs();
            if h > 0.0 && h.is_finite() { h } else { height }
        }
        None => height,
    };
    let rim2 = plane_points(&rim_pts, direction);
    let shape = FeatureShape {
        triangles: &region.triangles,
        n: direction,
        d0,
        sign,
        height,
        rim: (area_centroid(&rim2).0.abs(), perimeter(&rim2)),
        cap: cap
            .filter(|&c| !loops.iter().any(|l| l.patch == c))
            .map(|c| cap_measures(mesh, &patches.patches[c as usize].triangles, direction)),
        through: through_host.is_some(),
        noise: patches.noise,
    };
    let walls = section::walls(mesh, &shape);
    let (profile, outline) = match &walls {
        Some(w) => {
            // As for blended walls on a plane (rims): simplified to 0.5% of the section's size.
            let eps = 0.005 * w.mid.area.sqrt();
            let d = d0 + sign * 0.5 * height;
            (
                profile::classify(&section::simplify(&w.mid.outline, eps)),
                w.mid
                    .outline
                    .iter()
                    .map(|&q| lift(q, direction, d))
                    .collect(),
            )
        }
        None => (profile::classify(&rim2), rim_pts.clone()),
    };
    let profile = super::rims::wall_profile(mesh, patches, &region.triangles, direction, &profile)
        .unwrap_or(profile);
    // Where the axis through the profile's centroid meets the host, on the rim's side.
    let rim_centre = crate::geom::mean(&rim_pts);
    let on_axis = lift(profile.centroid, direction, d0);
    let base_point = host
        .intersect(on_axis, direction, rim_centre)
        .unwrap_or(on_axis);
    Some(RimFeature {
        kind,
        through: through_host.is_some(),
        direction,
        height,
        base_point,
        profile,
        draft_deg: walls.as_ref().map(reported_draft),
        // The blend reading compares the rim's polygon with the sections, which needs a
        // planar rim: not reported on curved hosts.
        blends: None,
        outline,
        vertices,
        triangles: region.triangles,
        rim_agreement: rim_agreement(mesh, patches, l, kind),
        host_patch: l.patch,
        host,
        parent: None,
        edge_blend: None,
    })
}

/// The feature's axis, pointing to the side of the host normal `n`: its walls' extrusion
/// direction, or its planar cap's normal when one lies within [`CAP_DEG`] of that; `n` itself
/// when the walls define no direction (a shallow dimple).
fn axis(mesh: &Mesh, patches: &Patches, triangles: &[u32], n: [f64; 3]) -> [f64; 3] {
    let walls: Vec<(f64, [f64; 3])> = triangles
        .iter()
        .map(|&f| (mesh.face_area(f as usize), patches.normals[f as usize]))
        .filter(|&(_, m)| dot(m, n).abs() < WALL_COS)
        .collect();
    let toward = |a: [f64; 3]| if dot(a, n) < 0.0 { scale(a, -1.0) } else { a };
    let fitted = match extrusion_axis(&walls) {
        // A well-defined extrusion (eigenvalue ratio under 0.1) roughly along the host's
        // normal (within 60 degrees).
        Some((a, ratio)) if ratio < 0.1 && dot(a, n).abs() > 0.5 => toward(a),
        _ => n,
    };
    // The planar caps wholly inside the region, largest first.
    let mut by_patch: std::collections::BTreeMap<u32, usize> = Default::default();
    for &f in triangles {
        *by_patch.entry(patches.of_triangle[f as usize]).or_insert(0) += 1;
    }
    let cos_cap = CAP_DEG.to_radians().cos();
    by_patch
        .iter()
        .map(|(&p, &count)| (&patches.patches[p as usize], count))
        .filter(|(p, count)| p.planar && *count == p.triangles.len())
        .filter(|(p, _)| dot(p.normal, fitted).abs() > cos_cap)
        .max_by(|a, b| a.0.area.total_cmp(&b.0.area))
        .map_or(fitted, |(p, _)| toward(p.normal))
}
