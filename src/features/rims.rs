//! Features bounded by rims: inner boundary loops of planar faces.
//!
//! A planar face's boundary loops, walked with the face on the left (triangles are
//! counter-clockwise seen from outside), run counter-clockwise around its outline and clockwise
//! around its holes. Each hole loop is a candidate rim. Beyond it lies the feature: the
//! triangles reached from the loop without entering the host face and without crossing any
//! other rim (so nested features, a boss on a boss or a counterbore, stay separate). Whether the
//! region rises above the host plane or sinks below it makes it a protrusion or a pocket; the
//! convex or concave turn of the surface at the rim, which should agree, sets the confidence.

use super::FeatureParams;
use super::patches::{NO_TWIN, Patches, endpoints, opposite};
use super::profile::{self, Profile};
use super::section::{self, FeatureShape, cap_measures};
use super::surfaces::Surface;
use crate::geom::plane_basis;
use crate::geom::{dot, norm, scale, sub};
use crate::mesh::Mesh;
use crate::mesh::halfedges::next;
use crate::report::FeatureKind;
use std::collections::{BTreeMap, BTreeSet};

/// A feature found from a rim.
#[derive(Debug, Clone)]
pub struct RimFeature {
    /// Protrusion or pocket.
    pub kind: FeatureKind,
    /// Opens on an opposite face too (a through hole).
    pub through: bool,
    /// The host face's outward normal (unit).
    pub direction: [f64; 3],
    /// Height or depth along `direction`, in mesh units.
    pub height: f64,
    /// Where the profile's centroid meets the host plane.
    pub base_point: [f64; 3],
    /// The classified rim polygon.
    pub profile: Profile,
    /// The rim, in mesh coordinates, in order.
    pub outline: Vec<[f64; 3]>,
    /// The feature's vertices (walls and tip or floor, with the rim), ascending.
    pub vertices: Vec<u32>,
    /// The feature's triangles, ascending.
    pub triangles: Vec<u32>,
    /// Fraction of the rim's length whose turn (convex or concave) agrees with the kind.
    pub rim_agreement: f64,
    /// The patch the feature stands on or is cut into.
    pub host_patch: u32,
    /// That patch's surface (a plane, or a fitted cylinder or sphere).
    pub host: Surface,
    /// Wall taper in degrees (positive: narrowing toward tip or floor; 0 below
    /// [`DRAFT_DEG`]), when the sections could be read.
    pub draft_deg: Option<f64>,
    /// Fillets and chamfers read from the sections, when they could be read.
    pub blends: Option<Vec<crate::report::Blend>>,
    /// Index (in the list [`find`] returns) of the feature whose region holds this one's host
    /// face: a counterbore for the hole in its floor, a boss for the boss on its tip.
    pub parent: Option<usize>,
    /// An edge treatment's measures ([`super::breakout`]): chamfer leg or fillet radius, length
    /// along the edge and the angle between the faces it joins.
    pub edge_blend: Option<crate::report::EdgeBlend>,
}

/// A boundary loop of a patch: its halfedges in order.
#[derive(Debug, Clone)]
pub struct Loop {
    /// The patch whose border it is.
    pub patch: u32,
    /// Its halfedges, in order, the patch on their left.
    pub halfedges: Vec<u32>,
    /// The host's outward unit normal at the loop: the plane's, or a curved host's at the
    /// point nearest the loop's centroid.
    pub normal: [f64; 3],
}

/// A loop on a curved host is a rim only when its centroid lies at least this fraction of the
/// host's radius from the axis (or centre): a loop winding around the axis (a shaft's end, the
/// base of a dome) has its centroid on it.
const MIN_RIM_RADIAL_FRACTION: f64 = 0.5;

/// A curved host's area is at least this many times the area its rim encloses.
const MIN_HOST_AREA_RATIO: f64 = 4.0;

/// Chains the border halfedges of each host patch (planar, or a fitted cylinder or sphere)
/// into loops and returns the inner ones: walked with the host on the left, they turn
/// clockwise seen from outside (negative area in the plane normal to the host's normal at
/// the loop).
pub fn inner_loops(mesh: &Mesh, patches: &Patches) -> Vec<Loop> {
    let mut border_of: Vec<Vec<u32>> = vec![Vec::new(); patches.patches.len()];
    for h in 0..3 * mesh.n_faces() as u32 {
        let p = patches.of_triangle[(h / 3) as usize];
        if patches.patches[p as usize].surface.is_some() && patches.is_patch_border(h) {
            border_of[p as usize].push(h);
        }
    }
    let mut out = Vec::new();
    for (p, hs) in border_of.iter().enumerate() {
        if hs.is_empty() {
            continue;
        }
        let patch = &patches.patches[p];
        let Some(surface) = patch.surface else {
            continue;
        };
        let mut used: BTreeSet<u32> = BTreeSet::new();
        for &start in hs {
            if used.contains(&start) {
                continue;
            }
            let mut lp = vec![start];
            used.insert(start);
            let mut cur = start;
            let mut closed = false;
            // The next border halfedge is found by turning around the head vertex inside the
            // patch (across its interior edges), which stays right where the border touches
            // itself at a vertex (a pinch), unlike matching tails.
            while let Some(n) = next_border(patches, cur) {
                if n == start {
                    closed = true;
                    break;
                }
                if !used.insert(n) {
                    break;
                }
                lp.push(n);
                cur = n;
            }
            if !closed || lp.len() < 3 {
                continue;
            }
            let pts3: Vec<[f64; 3]> = lp
                .iter()
                .map(|&h| mesh.positions[endpoints(mesh, h).0 as usize])
                .collect();
            let c = crate::geom::mean(&pts3);
            // (A cone's radius where the loop lies: the narrow end of a frustum is half its wide
            // end's.)
            if let Some(r) = surface.radius_at(c) {
                if surface.radial_distance(c) < MIN_RIM_RADIAL_FRACTION * r {
                    continue;
                }
            }
            let Some(normal) = surface.normal_at(c) else {
                continue;
            };
            // Signed area in the plane normal to the host at the loop: negative for a hole.
            let (a, _) = profile::area_centroid(&plane_points(&pts3, normal));
            // A curved host surrounds its features: a narrow band (a countersink's 45-degree
            // cone, which a sphere fits to 2% over its 2.8 mm width) has its own ends as its
            // only loops, one of which turns as a hole would, enclosing more than a quarter of
            // the band's area (50 mm^2 of 88); a dome's r 4 hole encloses 2% of the dome.
            if surface.radius().is_some() && MIN_HOST_AREA_RATIO * a.abs() > patch.area {
                continue;
            }
            if a < 0.0 {
                out.push(Loop {
                    patch: p as u32,
                    halfedges: lp,
                    normal,
                });
            }
        }
    }
    out
}

/// The border halfedge of the same patch that follows border halfedge `h`: turn around `h`'s
/// head inside the patch until a border edge is met. `None` if the fan does not close (a
/// non-manifold vertex).
pub(super) fn next_border(patches: &Patches, h: u32) -> Option<u32> {
    let mut g = next(h);
    for _ in 0..10_000 {
        if patches.is_patch_border(g) {
            return Some(g);
        }
        g = next(patches.halfedges.twin[g as usize]);
    }
    None
}

/// Finds every rim-bounded feature of `mesh`. `part_area` is the area of the whole part (of
/// which `mesh` may be a region of interest), against which
/// [`FeatureParams::max_area_fraction`] is measured.
///
/// For each inner loop of a planar face: flood the region beyond it ([`flood_beyond`]), tell
/// its side of the host plane ([`side_of_host`]), find a through hole's far rim
/// ([`through_partner`]), measure the height and the profile, and weigh the rim's turn
/// ([`rim_agreement`]).
pub fn find(
    mesh: &Mesh,
    patches: &Patches,
    params: &FeatureParams,
    part_area: f64,
) -> Vec<RimFeature> {
    let loops = inner_loops(mesh, patches);
    let rim_of = rim_halfedges(patches, &loops);
    let max_area = params.max_area_fraction * part_area;
    let mut seen: BTreeSet<Vec<u32>> = BTreeSet::new();
    let mut found: Vec<RimFeature> = Vec::new();
    for (li, l) in loops.iter().enumerate() {
        let n = l.normal;
        let Some(region) = flood_beyond(mesh, patches, &loops, li, &rim_of, max_area) else {
            continue;
        };
        let host = patches.patches[l.patch as usize]
            .surface
            .expect("inner loops lie on fitted surfaces");
        if !matches!(host, Surface::Plane { .. }) {
            let Some(f) = super::curved::feature(mesh, patches, &loops, li, region, host) else {
                continue;
            };
            if seen.insert(f.triangles.clone()) {
                found.push(f);
            }
            continue;
        }
        // Rim geometry: its vertices lie in the host plane, at offset d0 along n.
        let rim_pts: Vec<[f64; 3]> = l
            .halfedges
            .iter()
            .map(|&h| mesh.positions[endpoints(mesh, h).0 as usize])
            .collect();
        let rim_pts = despiked(rim_pts, n);
        let d0 = rim_pts.iter().map(|&p| dot(n, p)).sum::<f64>() / rim_pts.len() as f64;
        let vertices = mesh.vertices_of(&region.triangles);
        let (kind, offsets) = side_of_host(mesh, &vertices, n, d0);
        let through_host = match kind {
            FeatureKind::Pocket => through_partner(&loops, &region.touched, n),
            _ => None,
        };
        let (height, cap) = match through_host {
            Some(o) => {
                let qp: Vec<f64> = loops[o]
                    .halfedges
                    .iter()
                    .map(|&h| dot(n, mesh.positions[endpoints(mesh, h).0 as usize]))
                    .collect();
                ((d0 - qp.iter().sum::<f64>() / qp.len() as f64).abs(), None)
            }
            None => cap_height(mesh, patches, &region.triangles, n, d0, kind, &offsets),
        };
        // A feature rises above or sinks below its host by more than the mesh's noise can: on
        // a scan the flattest band of a rounded edge becomes a face of its own, 0.12 mm below
        // the floor it rounds off (2 sigma of that scan's noise), and read as a pocket around
        // the through hole inside it. Curved hosts hold their features to the same bound
        // (`curved::MIN_REACH_OF_NOISE`).
        if through_host.is_none() && height <= super::curved::MIN_REACH_OF_NOISE * patches.noise {
            continue;
        }
        // Through holes are found from both ends: keep the end whose host normal is
        // canonical, so the result does not depend on the mesh's numbering.
        if through_host.is_some() && !canonical(n) {
            continue;
        }
        if !seen.insert(region.triangles.clone()) {
            continue;
        }
        let rim2 = plane_points(&rim_pts, n);
        let (mut profile, base_point) = rim_profile(&rim2, n, d0);
        // The walls, from sections parallel to the host. A cap with a feature of its own (a
        // boss on the tip, a hole in the floor) is not a whole face: no top or floor blend is
        // read from it.
        let shape = FeatureShape {
            triangles: &region.triangles,
            n,
            d0,
            sign: if kind == FeatureKind::Protrusion {
                1.0
            } else {
                -1.0
            },
            height,
            rim: (profile::area_centroid(&rim2).0.abs(), perimeter(&rim2)),
            cap: cap
                .filter(|&c| !loops.iter().any(|l| l.patch == c))
                .map(|c| cap_measures(mesh, &patches.patches[c as usize].triangles, n)),
            through: through_host.is_some(),
            noise: patches.noise,
        };
        let walls = section::walls(mesh, &shape);
        let mut outline = rim_pts;
        if let Some(w) = &walls {
            // Where the walls are blended or drafted the rim is not the profile: the profile
            // is the section at mid-height (report-v1), classified as the rim would be.
            if !w.blends.is_empty()
                || w.draft_deg.abs() > DRAFT_DEG.max(w.resolution_deg)
                || jagged(&rim2)
            {
                // Simplified to 0.5% of the section's size (0.07 mm for a 200 mm^2 boss, about
                // the sagitta of a 2 mm chord on an r8 circle and 1.5 times the noisy
                // fixtures' sigma): noise wiggles go, corners stay.
                let eps = 0.005 * w.mid.area.sqrt();
                profile = profile::classify(&section::simplify(&w.mid.outline, eps));
                let d = d0 + shape.sign * 0.5 * height;
                outline = w.mid.outline.iter().map(|&q| lift(q, n, d)).collect();
            }
        }
        if let Some(walled) = wall_profile(mesh, patches, &region.triangles, n, &profile) {
            profile = walled;
        }
        found.push(RimFeature {
            kind,
            through: through_host.is_some(),
            direction: n,
            height,
            base_point,
            profile,
            draft_deg: walls.as_ref().map(reported_draft),
            blends: walls.map(|w| w.blends),
            outline,
            vertices,
            triangles: region.triangles,
            rim_agreement: rim_agreement(mesh, patches, l, kind),
            host_patch: l.patch,
            host,
            parent: None,
            edge_blend: None,
        });
    }
    // Pockets that broke out through a wall have no closed rim: found from their floors.
    let open = super::open_pockets::find(mesh, patches, &mut found, max_area);
    found.extend(open);
    set_parents(patches, &mut found);
    found
}

/// Each feature's parent: of the other features whose region holds a triangle of its host
/// face, the smallest (the innermost).
pub fn set_parents(patches: &Patches, found: &mut [RimFeature]) {
    let parents: Vec<Option<usize>> = found
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let host = &patches.patches[f.host_patch as usize].triangles;
            found
                .iter()
                .enumerate()
                .filter(|&(j, g)| {
                    j != i && host.iter().any(|t| g.triangles.binary_search(t).is_ok())
                })
                .min_by_key(|(_, g)| g.triangles.len())
                .map(|(j, _)| j)
        })
        .collect();
    for (f, p) in found.iter_mut().zip(parents) {
        f.parent = p;
    }
}

/// The feature's profile read from its walls' fitted faces, when the polygon read from its rim
/// or section is not already a circle (nor a slot, for the slot rule):
/// - a circle, when one cylinder along `direction` covers 80% of the wall area: a hole of r 2.5
///   on a 2 mm mesh has 8 rim vertices, the polygon of an octagon (45-degree turns), while its
///   wall is one face that a cylinder fits (an octagonal prism's walls are 8 planar faces
///   between sharp edges);
/// - a slot, when two cylinders along `direction` of one radius (within 3%) on two axes, and
///   planar faces parallel to `direction`, cover 80% of it: on the noisy meshes the slot's
///   section wobbles past the polygon rules (3-sided polygons), its round ends still fit.
///
/// Walls: the region's triangles whose normal is within 60 degrees of orthogonal to the
/// direction; cylinder axes within 3 degrees of it.
pub(super) fn wall_profile(
    mesh: &Mesh,
    patches: &Patches,
    triangles: &[u32],
    direction: [f64; 3],
    profile: &Profile,
) -> Option<Profile> {
    if profile.shape == "circle" {
        return None;
    }
    let is_wall = |f: u32| dot(patches.normals[f as usize], direction).abs() < 0.5;
    let walls: f64 = triangles
        .iter()
        .filter(|&&f| is_wall(f))
        .map(|&f| mesh.face_area(f as usize))
        .sum();
    if walls <= 0.0 {
        return None;
    }
    let cos_axis = 3f64.to_radians().cos();
    // Area of the region per patch: cylinders along the direction, and planar walls.
    let mut cylinders: BTreeMap<u32, f64> = BTreeMap::new();
    let mut planes = 0.0;
    for &f in triangles {
        let p = patches.of_triangle[f as usize];
        match patches.patches[p as usize].surface {
            Some(Surface::Cylinder { axis, .. }) if dot(axis, direction).abs() > cos_axis => {
                *cylinders.entry(p).or_insert(0.0) += mesh.face_area(f as usize);
            }
            Some(Surface::Plane { normal, .. }) if dot(normal, direction).abs() < 0.05 => {
                planes += mesh.face_area(f as usize);
            }
            _ => {}
        }
    }
    let cyl = |p: u32| match patches.patches[p as usize].surface {
        Some(Surface::Cylinder { point, radius, .. }) => Some((point, radius)),
        _ => None,
    };
    let mut by_area: Vec<(u32, f64)> = cylinders.into_iter().collect();
    by_area.sort_by(|a, b| b.1.total_cmp(&a.1));
    let (big, _) = *by_area.first()?;
    let (point, radius) = cyl(big)?;
    let (u, v) = plane_basis(direction);
    let in_plane = |q: [f64; 3]| [dot(q, u), dot(q, v)];
    let same_radius = |r: f64| (r - radius).abs() <= 0.03 * radius;
    // Whether the axis through `q` is the one through `c` (within 10% of the radius).
    let same_axis = |q: [f64; 3], c: [f64; 3]| {
        let d = sub(q, c);
        norm(sub(d, scale(direction, dot(d, direction)))) <= 0.1 * radius
    };
    let coaxial = |q: [f64; 3]| same_axis(q, point);
    // The cylinders of the big one's radius on its axis, and on another axis.
    let (mut on_axis, mut other): (f64, Option<([f64; 3], f64)>) = (0.0, None);
    for &(p, a) in &by_area {
        let Some((q, r)) = cyl(p) else { continue };
        if !same_radius(r) {
            continue;
        }
        if coaxial(q) {
            on_axis += a;
        } else if other.is_none_or(|(_, oa)| a > oa) {
            other = Some((q, a));
        }
    }
    let mut dimensions = BTreeMap::new();
    if on_axis >= 0.8 * walls {
        dimensions.insert("radius".to_string(), radius);
        return Some(Profile {
            shape: "circle",
            area: std::f64::consts::PI * radius * radius,
            dimensions,
            centroid: in_plane(point),
        });
    }
    // A slot read from the section stays a slot (its own measures).
    if profile.shape == "slot" {
        return None;
    }
    let (q, _) = other?;
    // Exactly two axes (a rounded rectangle's corners are four cylinders of one radius on four
    // axes), apart by more than half the radius (two fits of one round wall are not a slot).
    let same_radius_axes: Vec<[f64; 3]> = by_area
        .iter()
        .filter_map(|&(p, _)| cyl(p))
        .filter(|&(_, r)| same_radius(r))
        .map(|(c, _)| c)
        .collect();
    if same_radius_axes
        .iter()
        .any(|&c| !coaxial(c) && !same_axis(c, q))
    {
        return None;
    }
    let ends: f64 = by_area
        .iter()
        .filter_map(|&(p, a)| cyl(p).map(|c| (c, a)))
        .filter(|&((c, r), _)| same_radius(r) && (coaxial(c) || same_axis(c, q)))
        .map(|(_, a)| a)
        .sum();
    if ends + planes < 0.8 * walls {
        return None;
    }
    let (a2, b2) = (in_plane(point), in_plane(q));
    let sep = [b2[0] - a2[0], b2[1] - a2[1]];
    let d = (sep[0] * sep[0] + sep[1] * sep[1]).sqrt();
    if d < 0.5 * radius {
        return None;
    }
    let (width, length) = (2.0 * radius, d + 2.0 * radius);
    // The walls measure the outline the rim or section drew, or they are something else:
    // two corners of a rounded rectangle whose other two did not fit (a noisy 27 x 55 pocket
    // with r 3.4 corners read as a 6.7 x 27 slot, 170 mm^2 for its 1460).
    let area = width * length - width * width * (1.0 - std::f64::consts::PI / 4.0);
    if (area - profile.area).abs() > SLOT_AREA_AGREEMENT * profile.area {
        return None;
    }
    let angle = sep[1].atan2(sep[0]).to_degrees().rem_euclid(180.0);
    dimensions.insert("width".to_string(), width);
    dimensions.insert("length".to_string(), length);
    dimensions.insert("angle_deg".to_string(), angle);
    Some(Profile {
        shape: "slot",
        area,
        dimensions,
        centroid: [0.5 * (a2[0] + b2[0]), 0.5 * (a2[1] + b2[1])],
    })
}

/// How far, as a fraction of the outline's area, a slot read from the walls (see
/// [`wall_profile`]) may hold more or less area than that outline: 15%. The noisy keyways'
/// sections held 4% less than their obrounds.
const SLOT_AREA_AGREEMENT: f64 = 0.15;

/// The draft a feature reports from its walls: the measured one when above [`DRAFT_DEG`] and
/// what the sections resolve, else 0 (straight walls).
pub(super) fn reported_draft(w: &section::Walls) -> f64 {
    if w.draft_deg.abs() > DRAFT_DEG.max(w.resolution_deg) {
        w.draft_deg
    } else {
        0.0
    }
}

/// A draft below this many degrees (or below what the sections resolve, see
/// [`section::walls`]) is reported as 0 and leaves the rim as the profile. Measured on the
/// fixtures: straight walls read up to 0.9 degrees (the 5 mm deep r10 counterbore of the
/// chamfer family on the 2 mm meshes, whose rings of vertices do not line up), true drafts of
/// 2 to 10 degrees within 0.4; cast and moulded parts are drafted 1 degree and more.
pub const DRAFT_DEG: f64 = 1.0;

/// A rim loop without the vertices where it turns back on itself (by more than
/// [`SPIKE_DEG`]), removed until none is left. On a noisy mesh a boundary can run forward
/// and back between two rows of vertices (seen on a 27 x 55 pocket's side: 24.7, 27.1, 25.6,
/// 27.5 along it); the turns of such a back-step read as corners, and the rectangle as a
/// 6-gon. An outline of a machined part never doubles back, so nothing
/// else is removed.
pub(super) fn despiked(mut points: Vec<[f64; 3]>, n: [f64; 3]) -> Vec<[f64; 3]> {
    let limit = SPIKE_DEG.to_radians();
    loop {
        let m = points.len();
        if m < 4 {
            return points;
        }
        let turns = profile::turning(&plane_points(&points, n));
        let spike = turns.iter().position(|t| t.abs() > limit);
        match spike {
            Some(i) => {
                points.remove(i);
            }
            None => return points,
        }
    }
}

/// Whether an outline zigzags: its vertices turn, all told (each turn's size, either way),
/// through more than three full turns. A machined outline turns once (an L or a slot a little
/// more, by noise); a scan's boundary between two faces that meet without an edge runs as a
/// staircase along the reconstruction's grid, 45 and 90 degrees at every step (a small round
/// boss's rim turned 1890 degrees and read as a 20-gon). Such a rim is not the profile; the
/// section at mid-height is.
fn jagged(p: &[[f64; 2]]) -> bool {
    if p.len() < 4 {
        return false;
    }
    let total: f64 = profile::turning(p).iter().map(|t| t.abs()).sum();
    total > 3.0 * 2.0 * std::f64::consts::PI
}

/// The turn, in degrees, past which a rim loop is turning back on itself (see [`despiked`]).
const SPIKE_DEG: f64 = 150.0;

/// `points` in the plane normal to `n`, in its canonical basis.
pub(super) fn plane_points(points: &[[f64; 3]], n: [f64; 3]) -> Vec<[f64; 2]> {
    let (u, v) = plane_basis(n);
    points.iter().map(|&p| [dot(p, u), dot(p, v)]).collect()
}

/// The point at plane coordinates `q` on the plane `dot(n, p) = d` (the inverse of
/// [`plane_points`] on that plane).
pub(super) fn lift(q: [f64; 2], n: [f64; 3], d: f64) -> [f64; 3] {
    let (u, v) = plane_basis(n);
    let mut p = scale(n, d);
    for k in 0..3 {
        p[k] += q[0] * u[k] + q[1] * v[k];
    }
    p
}

/// Length of a closed polygon.
pub(super) fn perimeter(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
        })
        .sum()
}

/// Every rim halfedge and its twin, with the index of its loop: the floods stop there.
pub(super) fn rim_halfedges(patches: &Patches, loops: &[Loop]) -> BTreeMap<u32, usize> {
    let mut rim_of = BTreeMap::new();
    for (i, l) in loops.iter().enumerate() {
        for &h in &l.halfedges {
            rim_of.insert(h, i);
            let t = patches.halfedges.twin[h as usize];
            if t != NO_TWIN {
                rim_of.insert(t, i);
            }
        }
    }
    rim_of
}

/// The triangles beyond a rim, and the other rims that bound them.
pub(super) struct Region {
    /// Triangles reached from the rim without entering the host face or crossing a rim,
    /// ascending.
    pub(super) triangles: Vec<u32>,
    /// Loops (indices) whose rim the region ends on, seen from beyond them (not from their
    /// own face): a through hole's far end.
    pub(super) touched: BTreeSet<usize>,
}

/// Floods from the triangles across loop `li` without entering its host face or crossing any
/// rim. `None` when the rim is open (a mesh border), the region is empty, or it grows past
/// `max_area` (the loop outlines a step, not a feature).
pub(super) fn flood_beyond(
    mesh: &Mesh,
    patches: &Patches,
    loops: &[Loop],
    li: usize,
    rim_of: &BTreeMap<u32, usize>,
    max_area: f64,
) -> Option<Region> {
    let l = &loops[li];
    let mut in_region = BTreeSet::new();
    let mut stack = Vec::new();
    for &h in &l.halfedges {
        let t = patches.halfedges.twin[h as usize];
        if t == NO_TWIN {
            return None;
        }
        if in_region.insert(t / 3) {
            stack.push(t / 3);
        }
    }
    let mut touched = BTreeSet::new();
    let mut area = 0.0;
    while let Some(f) = stack.pop() {
        area += mesh.face_area(f as usize);
        if area > max_area {
            return None;
        }
        for k in 0..3 {
            let h = 3 * f + k;
            if let Some(&other) = rim_of.get(&h) {
                if other != li && patches.of_triangle[f as usize] != loops[other].patch {
                    touched.insert(other);
                }
                continue;
            }
            let t = patches.halfedges.twin[h as usize];
            if t == NO_TWIN {
                continue;
            }
            let g = t / 3;
            if patches.of_triangle[g as usize] != l.patch && in_region.insert(g) {
                stack.push(g);
            }
        }
    }
    if in_region.is_empty() {
        return None;
    }
    Some(Region {
        triangles: in_region.into_iter().collect(),
        touched,
    })
}

/// Whether the region rises above the host plane (`n`, offset `d0`) or sinks below it, by the
/// mean signed offset of its vertices; with each vertex's offset.
pub(super) fn side_of_host(
    mesh: &Mesh,
    vertices: &[u32],
    n: [f64; 3],
    d0: f64,
) -> (FeatureKind, Vec<f64>) {
    let offsets: Vec<f64> = vertices
        .iter()
        .map(|&v| dot(n, mesh.positions[v as usize]) - d0)
        .collect();
    let mean_off = offsets.iter().sum::<f64>() / offsets.len() as f64;
    let kind = if mean_off > 0.0 {
        FeatureKind::Protrusion
    } else {
        FeatureKind::Pocket
    };
    (kind, offsets)
}

/// A pocket is through when its region also ends on a rim whose host normal opposes this
/// one's (within about 14 degrees): that loop's index.
pub(super) fn through_partner(
    loops: &[Loop],
    touched: &BTreeSet<usize>,
    n: [f64; 3],
) -> Option<usize> {
    touched
        .iter()
        .copied()
        .find(|&o| dot(loops[o].normal, n) < -0.97)
}

/// Fraction of the rim's length whose turn agrees with `kind`: concave (the surface beyond
/// rises off the host) for a protrusion, convex for a pocket.
pub(super) fn rim_agreement(mesh: &Mesh, patches: &Patches, l: &Loop, kind: FeatureKind) -> f64 {
    let (mut agree, mut length) = (0.0, 0.0);
    for &h in &l.halfedges {
        let (a, b) = endpoints(mesh, h);
        let t = patches.halfedges.twin[h as usize];
        let o = mesh.positions[opposite(mesh, t) as usize];
        let rise = dot(
            patches.normals[(h / 3) as usize],
            sub(o, mesh.positions[a as usize]),
        );
        let len = norm(sub(mesh.positions[b as usize], mesh.positions[a as usize]));
        length += len;
        if (rise > 0.0) == (kind == FeatureKind::Protrusion) {
            agree += len;
        }
    }
    if length > 0.0 { agree / length } else { 0.0 }
}

/// The rim polygon in the host plane, classified, and the point where its centroid meets the
/// plane.
fn rim_profile(rim2: &[[f64; 2]], n: [f64; 3], d0: f64) -> (Profile, [f64; 3]) {
    let prof = profile::classify(rim2);
    let base_point = lift(prof.centroid, n, d0);
    (prof, base_point)
}

/// Whether `n` points to the positive side of a fixed generic direction: of two opposite
/// normals exactly one is canonical (unless `n` is orthogonal to that direction, which no
/// axis-aligned or 45-degree face is). A rule such as "first component above 1e-6 positive"
/// fails on float32 meshes, whose face normals carry components of 1e-6 of either sign.
pub fn canonical(n: [f64; 3]) -> bool {
    dot(n, [0.5773, 0.5774, 0.5775]) > 0.0
}

/// Height of a feature: the distance from the host plane to its cap, the planar face of the
/// region parallel to the host and farthest from it (averaged over the cap's vertices, which is
/// robust to vertex noise), with that face; without such a cap, or when the feature reaches
/// well past it, the farthest vertex.
pub(super) fn cap_height(
    mesh: &Mesh,
    patches: &Patches,
    triangles: &[u32],
    n: [f64; 3],
    d0: f64,
    kind: FeatureKind,
    offsets: &[f64],
) -> (f64, Option<u32>) {
    let sign = if kind == FeatureKind::Protrusion {
        1.0
    } else {
        -1.0
    };
    let region: BTreeSet<u32> = triangles.iter().copied().collect();
    let mut by_patch: BTreeMap<u32, (f64, usize)> = BTreeMap::new();
    for &f in triangles {
        let p = patches.of_triangle[f as usize];
        let e = by_patch.entry(p).or_insert((0.0, 0));
        e.1 += 1;
    }
    let mut best: Option<(f64, f64, u32)> = None;
    for (&p, &(_, count)) in &by_patch {
        let patch = &patches.patches[p as usize];
        // The cap must be wholly inside the region, planar and parallel to the host.
        if count != patch.triangles.len() || !patch.planar || dot(patch.normal, n) < 0.99 {
            continue;
        }
        debug_assert!(patch.triangles.iter().all(|f| region.contains(f)));
        let mut vs = BTreeSet::new();
        for &f in &patch.triangles {
            for &v in &mesh.triangles[f as usize] {
                vs.insert(v);
            }
        }
        let hs: Vec<f64> = vs
            .iter()
            .map(|&v| sign * (dot(n, mesh.positions[v as usize]) - d0))
            .collect();
        let h = hs.iter().sum::<f64>() / hs.len() as f64;
        let rms = (hs.iter().map(|x| (x - h).powi(2)).sum::<f64>() / hs.len() as f64).sqrt();
        if best.is_none_or(|(b, _, _)| h > b) {
            best = Some((h, rms, p));
        }
    }
    let extent = offsets.iter().map(|o| sign * o).fold(0.0, f64::max);
    match best {
        // The cap is the tip only when nothing of the feature lies beyond it: past the cap's
        // own noise (4 RMS) and 5% of the extent (a chamfered or filleted top lies below its
        // cap, noise above it by a few RMS). Otherwise the flat bit is a ledge on the way up
        // (a smooth bump 8 high on a plate read 0.23 from a flat fragment at its foot) and the
        // height is the extent of the feature's surface (report-v1).
        Some((h, rms, p)) if extent <= h + (4.0 * rms).max(0.05 * extent) => (h, Some(p)),
        _ => (extent, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exactly_one_of_two_opposite_normals_is_canonical() {
        use std::f64::consts::FRAC_1_SQRT_2;
        for n in [
            [-2e-6, 3e-7, 1.0],
            [2e-6, -3e-7, 1.0],
            [0.0, 0.0, 1.0],
            [FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0],
            [FRAC_1_SQRT_2, -FRAC_1_SQRT_2, 0.0],
            [0.3, -0.4, 0.866],
        ] {
            let m = [-n[0], -n[1], -n[2]];
            assert_ne!(canonical(n), canonical(m), "{n:?}");
        }
    }

    #[test]
    fn a_rim_that_runs_back_loses_the_back_steps_only() {
        let n = [0.0, 0.0, 1.0];
        // A 10 x 4 rectangle's loop, every 1 along its sides, with one vertex of its long
        // side run back (6.0 then 5.2 then 7.0) and one a little off the side (not back).
        let mut p = Vec::new();
        for x in 0..10 {
            p.push([x as f64, 0.0, 0.0]);
        }
        for y in 0..4 {
            p.push([10.0, y as f64, 0.0]);
        }
        for x in (1..=10).rev() {
            p.push([x as f64, 4.0, 0.0]);
        }
        for y in (1..=4).rev() {
            p.push([0.0, y as f64, 0.0]);
        }
        p[3][1] = 0.1;
        p.insert(7, [5.2, 0.05, 0.0]);
        let out = despiked(p.clone(), n);
        assert_eq!(out.len(), p.len() - 1);
        assert!(!out.contains(&[5.2, 0.05, 0.0]) || !out.contains(&[6.0, 0.0, 0.0]));
        assert!(out.contains(&[3.0, 0.1, 0.0]));
        let again = despiked(out.clone(), n);
        assert_eq!(again, out);
    }

    #[test]
    fn a_staircase_rim_is_jagged_and_a_machined_outline_is_not() {
        // A circle of radius 3 sampled every 15 degrees, an L, and the circle's staircase
        // along a 0.85 grid (each vertex snapped to the grid, steps of 90 degrees).
        let circle: Vec<[f64; 2]> = (0..24)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / 12.0;
                [3.0 * a.cos(), 3.0 * a.sin()]
            })
            .collect();
        assert!(!jagged(&circle));
        assert!(!jagged(&super::profile::tests::L_PROFILE));
        let mut stairs: Vec<[f64; 2]> = Vec::new();
        for q in &circle {
            let g = q.map(|x| (x / 0.85).round() * 0.85);
            if let Some(&last) = stairs.last() {
                let last: [f64; 2] = last;
                if last != g {
                    // Step along x first, then y: a staircase, not a diagonal.
                    if last[0] != g[0] && last[1] != g[1] {
                        stairs.push([g[0], last[1]]);
                    }
                    stairs.push(g);
                }
            } else {
                stairs.push(g);
            }
        }
        assert!(jagged(&stairs), "{stairs:?}");
    }
}
