//! Features that open through the stock: steps, slots and grooves cut across or along the
//! block's edges, and the block's own chamfered or filleted edges.
//!
//! These have no closed rim on any host face (the rims never see them) and often no floor with
//! walls on most of its outline (the open pockets miss them too): a through step is a floor and
//! one wall, a V-groove two slanted walls, a chamfer one bevel. What they share is that they
//! are surface of the part that is neither a face of the [`Stock`] nor in a feature found
//! before. That surface is split into faces; faces meeting at a *concave* edge (the tool's
//! corner: a step's floor and wall, a groove's two flanks) belong to one cut, faces meeting only
//! at convex edges are cuts of their own. A cut all of whose edges are convex is an edge
//! treatment: a chamfer (planar) or a fillet (a cylinder) on an edge of the stock.
//!
//! A cut's direction is the tool's approach: of the block's axes and the cut's own face
//! normals, the direction that every face of the cut looks along (no face turns away from the
//! tool) and that sees the most of its area (the floor's normal for a step or a slot; the
//! block's face for a V-groove, whose flanks it sees alike). Its depth is the block's extent
//! along that direction down to the cut's lowest point, and its profile is the outline of the
//! cut seen along it. Whether it is a slot or a step is the classifier's
//! ([`super::classify`]), from which of the block's sides it opens on.
//!
//! Measured on the 150 MFCAD parts (`../shared/data/mfcad-dev`): see `docs/accuracy.md`.

use super::patches::{NO_TWIN, Patches, endpoints, opposite};
use super::profile;
use super::rims::{RimFeature, lift, plane_points};
use super::stock::Stock;
use super::surfaces::Surface;
use super::tolerances::Tolerances;
use crate::geom::{SharpAngle, add, cross, dot, norm, normalize, scale, sub};
use crate::mesh::Mesh;
use crate::mesh::union_find::UnionFind;
use crate::report::{EdgeBlend, FeatureKind};
use std::collections::BTreeMap;

/// A patch more than this fraction of whose area lies in features found before belongs to
/// them.
const CLAIMED_FRACTION: f64 = 0.5;

/// An edge treatment joins two faces at an angle between this and 180 minus this, in degrees.
const MIN_EDGE_DEG: f64 = 30.0;

/// An edge treatment's leg takes at most this fraction of a face across its edge.
const MAX_LEG_FRACTION: f64 = 0.5;

/// An edge treatment is larger than this many times the least size ([`Tolerances::least_size`]).
/// A scan rounds every edge of the block, and a part of each rounding fits a plane: a bevel of
/// 0.49 to 0.75 mm on every block edge of the 20 fixture scans, whose least sizes (1.5 times
/// the unexplained strips' thickness, or 6 noise sigmas) are 0.47 to 1.21 mm; the smallest
/// ratio is 1.2. Twice the least size leaves them all to the mesh; CAD meshes (least size a
/// micron) are not touched.
const TREATMENT_OVER_LEAST: f64 = 2.0;

/// A planar face whose smooth border (see [`Shared::smooth`]) is more than this fraction of its
/// border is not a cut's.
const MAX_SMOOTH_BORDER: f64 = 0.1;

/// What one patch is to this finder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// A face of the stock, or the host of a protrusion (the face the stock leaves around it).
    Stock,
    /// In a feature found before.
    Claimed,
    /// Neither: surface a cut left.
    Free,
}

/// The edges between two patches, by turn: concave and convex lengths, mesh units.
#[derive(Debug, Clone, Copy, Default)]
struct Shared {
    concave: f64,
    convex: f64,
    /// Edges that turn by less than a machined edge does (the `sharp` angle of [`find`]):
    /// where the flat-part splitter cut a smooth surface into faces, or where a fillet runs
    /// into its faces.
    smooth: f64,
}

/// The features of `mesh` that open through its stock and the stock's edge treatments, given
/// the features found before (`found`, whose triangles are not looked at again). `max_area`: a
/// cut larger than this is not a feature (as for the rims).
///
/// `sharp`: the least turn of a machined edge, between the two triangles on it. The faces are
/// split at a larger angle between filtered normals, but a machined edge can turn less (MFCAD's
/// 2-sided steps: 28 degrees, kept apart by the flat-part splitter); where the splitter cut a
/// smooth surface, the triangles on either side of the seam turn by a few degrees only. The
/// planar tolerance ([`super::FeatureParams::planar_tolerance_deg`], 12) is that angle.
pub fn find(
    mesh: &Mesh,
    patches: &Patches,
    stock: &Stock,
    tol: &Tolerances,
    found: &[RimFeature],
    max_area: f64,
    sharp: SharpAngle,
) -> Vec<RimFeature> {
    let np = patches.patches.len();
    let mut held = vec![0.0f64; np];
    for f in found {
        for &t in &f.triangles {
            held[patches.of_triangle[t as usize] as usize] += mesh.face_area(t as usize);
        }
    }
    let mut role: Vec<Role> = (0..np)
        .map(|p| {
            let patch = &patches.patches[p];
            if stock.face_of[p].is_some() {
                Role::Stock
            } else if held[p] > CLAIMED_FRACTION * patch.area {
                Role::Claimed
            } else {
                Role::Free
            }
        })
        .collect();
    for f in found.iter().filter(|f| f.kind == FeatureKind::Protrusion) {
        role[f.host_patch as usize] = Role::Stock;
    }
    // Only faces whose surface is known can be measured: planes (cuts, chamfers) and
    // cylinders (fillets). Anything else stays unexplained (the heat stages' business), and so
    // does a face smaller than a square of the least size (a noisy mesh's sliver between two
    // fitted faces: 0.1 to 0.9 mm^2 on the scans, whose least size is 1.1 mm).
    let least = tol.least_size();
    for (p, r) in role.iter_mut().enumerate() {
        let patch = &patches.patches[p];
        if *r == Role::Free && (patch.surface.is_none() || patch.area < least * least) {
            *r = Role::Claimed;
        }
    }
    let shared = shared_edges(mesh, patches, sharp);
    let adjacent = adjacency(np, &shared);
    // A planar face that runs smoothly into another (more than a tenth of its border) is a
    // piece of a smooth surface the flat-part splitter cut up (a freeform top): the heat
    // stages' business, not a cut's. Fillets run smoothly into their faces by design.
    for (p, r) in role.iter_mut().enumerate() {
        if *r != Role::Free || !matches!(patches.patches[p].surface, Some(Surface::Plane { .. })) {
            continue;
        }
        let (mut smooth, mut all) = (0.0, 0.0);
        for (_, e) in neighbours(&adjacent, p as u32) {
            smooth += e.smooth;
            all += e.smooth + e.concave + e.convex;
        }
        if smooth > MAX_SMOOTH_BORDER * all {
            *r = Role::Claimed;
        }
    }
    // Free faces joined at concave edges are one cut.
    let mut cut_of = UnionFind::new(np);
    for (&(a, b), s) in &shared {
        if role[a as usize] == Role::Free && role[b as usize] == Role::Free && s.concave > 0.0 {
            cut_of.union(a, b);
        }
    }
    let mut groups: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for p in 0..np as u32 {
        if role[p as usize] == Role::Free {
            groups.entry(cut_of.find(p)).or_default().push(p);
        }
    }
    // Edge treatments: free faces with no concave edge at all. Two of them that meet (the bevel
    // of a block's corner, where the chamfers of its three edges meet) are one.
    let concave_at = |p: u32| neighbours(&adjacent, p).any(|(_, s)| s.concave > 0.0);
    let treatment: Vec<bool> = (0..np)
        .map(|p| role[p] == Role::Free && !concave_at(p as u32))
        .collect();
    let mut treatment_of = UnionFind::new(np);
    for &(a, b) in shared.keys() {
        if treatment[a as usize] && treatment[b as usize] {
            treatment_of.union(a, b);
        }
    }
    let mut out = Vec::new();
    let mut treatments: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for faces in groups.into_values() {
        if faces.len() == 1 && treatment[faces[0] as usize] {
            treatments
                .entry(treatment_of.find(faces[0]))
                .or_default()
                .push(faces[0]);
            continue;
        }
        let ctx = Context {
            mesh,
            patches,
            stock,
            tol,
            adjacent: &adjacent,
            role: &role,
            max_area,
        };
        out.extend(cuts(&ctx, faces));
    }
    for faces in treatments.into_values() {
        if let Some(f) = edge_treatment(mesh, patches, tol, &faces, &adjacent, &role) {
            out.push(f);
        }
    }
    out
}

/// For each pair of patches that share edges (smaller id first), their lengths by turn. An
/// edge is concave when the far triangle's free corner lies above the near triangle's plane
/// (the surface turns up: a wall rising from a floor).
fn shared_edges(mesh: &Mesh, patches: &Patches, sharp: SharpAngle) -> BTreeMap<(u32, u32), Shared> {
    let mut out: BTreeMap<(u32, u32), Shared> = BTreeMap::new();
    for h in 0..3 * mesh.n_faces() as u32 {
        let t = patches.halfedges.twin[h as usize];
        if t == NO_TWIN || t < h || !patches.is_patch_border(h) {
            continue;
        }
        let (a, b) = endpoints(mesh, h);
        let pa = mesh.positions[a as usize];
        let len = norm(sub(mesh.positions[b as usize], pa));
        let o = mesh.positions[opposite(mesh, t) as usize];
        let concave = dot(patches.normals[(h / 3) as usize], sub(o, pa)) > 0.0;
        let (p, q) = (
            patches.of_triangle[(h / 3) as usize],
            patches.of_triangle[(t / 3) as usize],
        );
        let e = out.entry((p.min(q), p.max(q))).or_default();
        if !sharp.is_sharp(
            mesh.face_normal((h / 3) as usize),
            mesh.face_normal((t / 3) as usize),
        ) {
            e.smooth += len;
        } else if concave {
            e.concave += len;
        } else {
            e.convex += len;
        }
    }
    out
}

/// For each patch, the patches it shares edges with (ascending) and the shared lengths: the
/// pairs of [`shared_edges`] listed from both ends, built once for the neighbour walks.
fn adjacency(np: usize, shared: &BTreeMap<(u32, u32), Shared>) -> Vec<Vec<(u32, Shared)>> {
    let mut out = vec![Vec::new(); np];
    for (&(a, b), &s) in shared {
        out[a as usize].push((b, s));
        out[b as usize].push((a, s));
    }
    for list in out.iter_mut() {
        list.sort_by_key(|&(q, _)| q);
    }
    out
}

/// The patches sharing edges with `p`, with the shared lengths.
fn neighbours(adjacent: &[Vec<(u32, Shared)>], p: u32) -> impl Iterator<Item = (u32, Shared)> + '_ {
    adjacent[p as usize].iter().copied()
}

/// The unit normal of a planar patch.
fn plane_normal(patches: &Patches, p: u32) -> Option<[f64; 3]> {
    match patches.patches[p as usize].surface {
        Some(Surface::Plane { normal, .. }) => Some(normal),
        _ => None,
    }
}

/// What the cuts of one part are measured against.
struct Context<'a> {
    mesh: &'a Mesh,
    patches: &'a Patches,
    stock: &'a Stock,
    tol: &'a Tolerances,
    adjacent: &'a [Vec<(u32, Shared)>],
    role: &'a [Role],
    max_area: f64,
}

/// The cuts made of the free `faces` joined at concave edges: one cut when one approach sees
/// them all; otherwise two cuts or more that meet (a 2-sided step running into a triangular
/// corner step: their faces meet at a concave edge, but no tool direction sees both). They are
/// taken apart greedily: the approach that sees the most area takes the faces it sees that are
/// joined to its best-seen face, and the rest is cut again. Measured on MFCAD: without this,
/// every cut that met another was lost.
fn cuts(ctx: &Context, faces: Vec<u32>) -> Vec<RimFeature> {
    if let Some(f) = cut(
        ctx.mesh,
        ctx.patches,
        ctx.stock,
        ctx.tol,
        &faces,
        ctx.adjacent,
        ctx.role,
        ctx.max_area,
    ) {
        return vec![f];
    }
    if faces.len() < 2 {
        return Vec::new();
    }
    let normal = |p: u32| plane_normal(ctx.patches, p);
    let area = |p: u32| ctx.patches.patches[p as usize].area;
    let candidates = approaches(ctx.stock, faces.iter().filter_map(|&p| normal(p)));
    // The faces seen along d and joined (at concave edges, among themselves) to the face it
    // sees best, with the area it sees of them.
    let seen_part = |d: [f64; 3]| -> Option<(Vec<u32>, f64)> {
        let sees = |p: u32| normal(p).is_some_and(|n| ctx.tol.faces_along(n, d));
        let best = faces
            .iter()
            .copied()
            .filter(|&p| sees(p))
            .max_by(|&a, &b| {
                let s = |p: u32| area(p) * normal(p).map_or(0.0, |n| dot(n, d));
                s(a).total_cmp(&s(b))
            })?;
        let mut part = vec![best];
        let mut k = 0;
        while k < part.len() {
            let p = part[k];
            for (q, e) in neighbours(ctx.adjacent, p) {
                if e.concave > 0.0 && faces.contains(&q) && !part.contains(&q) && sees(q) {
                    part.push(q);
                }
            }
            k += 1;
        }
        let seen: f64 = part
            .iter()
            .map(|&p| area(p) * normal(p).map_or(0.0, |n| dot(n, d).max(0.0)))
            .sum();
        Some((part, seen))
    };
    let Some((part, _)) = candidates
        .into_iter()
        .filter_map(seen_part)
        .filter(|(part, _)| part.len() < faces.len())
        .max_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return Vec::new();
    };
    let rest: Vec<u32> = faces
        .iter()
        .copied()
        .filter(|p| !part.contains(p))
        .collect();
    let mut out = cuts(ctx, part);
    // The rest, as the pieces it falls into once the part is gone.
    let mut left = rest;
    while let Some(&start) = left.first() {
        let mut piece = vec![start];
        let mut k = 0;
        while k < piece.len() {
            let p = piece[k];
            for (q, e) in neighbours(ctx.adjacent, p) {
                if e.concave > 0.0 && left.contains(&q) && !piece.contains(&q) {
                    piece.push(q);
                }
            }
            k += 1;
        }
        left.retain(|p| !piece.contains(p));
        piece.sort_unstable();
        out.extend(cuts(ctx, piece));
    }
    out
}

/// The directions a tool may come from to make a cut: the block's six axis directions first
/// (they keep ties), then the cut's own face normals.
fn approaches(stock: &Stock, normals: impl Iterator<Item = [f64; 3]>) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = Vec::new();
    for k in 0..3 {
        out.push(stock.axes[k]);
        out.push(scale(stock.axes[k], -1.0));
    }
    out.extend(normals);
    out
}

/// A cut made of the free `faces` (joined at concave edges), measured along the tool's
/// approach; `None` when no direction sees all of it, or it is too large or too shallow.
#[allow(clippy::too_many_arguments)]
fn cut(
    mesh: &Mesh,
    patches: &Patches,
    stock: &Stock,
    tol: &Tolerances,
    faces: &[u32],
    adjacent: &[Vec<(u32, Shared)>],
    role: &[Role],
    max_area: f64,
) -> Option<RimFeature> {
    let normals: Vec<([f64; 3], f64)> = faces
        .iter()
        .map(|&p| Some((plane_normal(patches, p)?, patches.patches[p as usize].area)))
        .collect::<Option<_>>()?;
    let area: f64 = normals.iter().map(|n| n.1).sum();
    if area > max_area {
        return None;
    }
    // Candidate approaches: the block's six axis directions, then the faces' own normals; the
    // one that sees the most area, every face looking along it, that a tool can come from (the
    // cut reaches the block's surface along it).
    let candidates = approaches(stock, normals.iter().map(|n| n.0));
    let mut triangles: Vec<u32> = faces
        .iter()
        .flat_map(|&p| patches.patches[p as usize].triangles.iter().copied())
        .collect();
    triangles.sort_unstable();
    let vertices = mesh.vertices_of(&triangles);
    let mut best: Option<([f64; 3], f64)> = None;
    for d in candidates {
        if !normals.iter().all(|&(n, _)| tol.faces_along(n, d)) {
            continue;
        }
        let top = vertices
            .iter()
            .map(|&v| dot(d, mesh.positions[v as usize]))
            .fold(f64::NEG_INFINITY, f64::max);
        if !tol.level(top, stock.support(mesh, d, tol)) {
            continue;
        }
        let seen: f64 = normals.iter().map(|&(n, a)| a * dot(n, d).max(0.0)).sum();
        // A later candidate wins only by a clear margin (1e-6 of the area): the block's axes,
        // listed first, keep ties (a square step's floor and wall).
        if best.is_none_or(|(_, s)| seen > s + 1e-6 * area) {
            best = Some((d, seen));
        }
    }
    let (d, _) = best?;
    let support = stock.support(mesh, d, tol);
    let bottom = vertices
        .iter()
        .map(|&v| dot(d, mesh.positions[v as usize]))
        .fold(f64::INFINITY, f64::min);
    let height = support - bottom;
    if !(height > tol.least_size()) {
        return None;
    }
    // The face the approach sees most of (a step's floor, a groove's flank) lies below the
    // block's surface by more than the least size at its mean: a face of the block's own shape
    // (a wedge's slope, a scan's flattened edge band) lies on it, whatever fragment beside it
    // reaches deeper (0.36 mm on the noisy wedge, 0.53 on a scan's band).
    let floor = faces
        .iter()
        .zip(&normals)
        .max_by(|a, b| (a.1.1 * dot(a.1.0, d)).total_cmp(&(b.1.1 * dot(b.1.0, d))))
        .map(|(&p, _)| p)?;
    let floor_vertices = mesh.vertices_of(&patches.patches[floor as usize].triangles);
    let floor_level = floor_vertices
        .iter()
        .map(|&v| dot(d, mesh.positions[v as usize]))
        .sum::<f64>()
        / floor_vertices.len().max(1) as f64;
    if !(support - floor_level > tol.least_size()) {
        return None;
    }
    // The outline seen along the approach: the convex hull of the cut's vertices (a step's
    // floor, a groove's mouth). A tool has to fit in it: it is wider than twice the least size.
    let pts3: Vec<[f64; 3]> = vertices
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let hull = profile::convex_hull(&plane_points(&pts3, d));
    if hull.len() < 3 || profile::min_rectangle(&hull).0 < 2.0 * tol.least_size() {
        return None;
    }
    let prof = profile::classify(&hull);
    // Its host: the stock face beside it that faces the approach (where the tool enters), or
    // failing that the neighbour it shares the most edge with.
    let mut host: Option<(u32, f64)> = None;
    for &p in faces {
        for (q, s) in neighbours(adjacent, p) {
            if role[q as usize] != Role::Stock {
                continue;
            }
            let along = plane_normal(patches, q).map_or(0.0, |n| dot(n, d));
            let score = along * (s.convex + s.concave);
            if host.is_none_or(|(_, b)| score > b) {
                host = Some((q, score));
            }
        }
    }
    let host_patch = host.map(|h| h.0).unwrap_or(faces[0]);
    // Confidence: the share of the cut's border to other faces that turns convex (where the
    // cut leaves the block), as a rim's agreement.
    let (mut convex, mut all) = (0.0, 0.0);
    for &p in faces {
        for (q, s) in neighbours(adjacent, p) {
            if !faces.contains(&q) {
                convex += s.convex;
                all += s.convex + s.concave;
            }
        }
    }
    Some(RimFeature {
        kind: FeatureKind::Pocket,
        through: false,
        direction: d,
        height,
        base_point: lift(prof.centroid, d, support),
        outline: hull.iter().map(|&q| lift(q, d, support)).collect(),
        profile: prof,
        vertices,
        triangles,
        rim_agreement: if all > 0.0 { convex / all } else { 0.0 },
        host_patch,
        host: Surface::Plane {
            normal: d,
            offset: support,
        },
        draft_deg: None,
        blends: None,
        parent: None,
        edge_blend: None,
    })
}

/// A chamfer (planar faces) or a fillet (a cylinder) on an edge of the stock, made of the free
/// `faces` that meet other faces at convex edges only. Its measures come from the two faces it
/// joins: those it shares the most edge with.
fn edge_treatment(
    mesh: &Mesh,
    patches: &Patches,
    tol: &Tolerances,
    faces: &[u32],
    adjacent: &[Vec<(u32, Shared)>],
    role: &[Role],
) -> Option<RimFeature> {
    let mut triangles: Vec<u32> = faces
        .iter()
        .flat_map(|&p| patches.patches[p as usize].triangles.iter().copied())
        .collect();
    triangles.sort_unstable();
    let vertices = mesh.vertices_of(&triangles);
    // The largest face of the treatment is measured; the others (a corner's bevels) come with it.
    let main = *faces.iter().max_by(|&&a, &&b| {
        patches.patches[a as usize]
            .area
            .total_cmp(&patches.patches[b as usize].area)
    })?;
    let surface = patches.patches[main as usize].surface?;
    let mut joined: Vec<(u32, f64)> = neighbours(adjacent, main)
        .filter(|(q, _)| !faces.contains(q) && role[*q as usize] != Role::Free)
        .filter_map(|(q, s)| plane_normal(patches, q).map(|_| (q, s.convex)))
        .collect();
    joined.sort_by(|a, b| b.1.total_cmp(&a.1));
    if joined.len() < 2 {
        return None;
    }
    let (pa, pb) = (joined[0].0, joined[1].0);
    let (Some(Surface::Plane { normal: na, .. }), Some(Surface::Plane { normal: nb, .. })) = (
        patches.patches[pa as usize].surface,
        patches.patches[pb as usize].surface,
    ) else {
        return None;
    };
    // The angle between the two faces (90 on a block's edge): a treatment bevels or rounds an
    // edge, which two parallel faces (a disk's top and bottom around its rim) do not make.
    let angle = std::f64::consts::PI - dot(na, nb).clamp(-1.0, 1.0).acos();
    if !(MIN_EDGE_DEG..=180.0 - MIN_EDGE_DEG).contains(&angle.to_degrees()) {
        return None;
    }
    let along = normalize(cross(na, nb));
    let direction = normalize(add(na, nb));
    let (lo, hi) = vertices
        .iter()
        .map(|&v| dot(along, mesh.positions[v as usize]))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        });
    let length = hi - lo;
    if !(length > tol.reach()) {
        return None;
    }
    // Each leg: how far the treatment reaches into a face from the edge the two faces would
    // meet at. For a planar band of mean width w (its area over its length) leaning by
    // `turn_a` from face A and `turn_b` from face B, the triangle of the edge and the band's two
    // borders gives leg_a = w sin(turn_b) / sin(angle) and leg_b = w sin(turn_a) / sin(angle)
    // (PartDesign's wedge: 24 and 18 from a 29.7 mm band, as modelled). The band's width is a
    // mean over its whole area, which a scan's ragged borders do not sway as they do its
    // farthest vertices (1.07 against 0.71 on the scans' rounded block edges).
    let width = patches.patches[main as usize].area / length;
    let (leg_a, leg_b) = match surface {
        Surface::Plane { normal: nc, .. } => {
            let turn = |n: [f64; 3]| dot(n, nc).clamp(-1.0, 1.0).acos();
            (
                width * turn(nb).sin() / angle.sin(),
                width * turn(na).sin() / angle.sin(),
            )
        }
        Surface::Cylinder { radius, .. } => (radius, radius),
        _ => return None,
    };
    // A bevel that takes more than half of a face across its edge is the stock's shape (a wedge:
    // PartDesign's fixture bevels 18 of a 30 mm side), not a treatment of its edge; MFCAD's
    // largest stock chamfer takes 3.2 of 10. A face's extent across the edge is its own
    // vertices' plus the leg the treatment took from it.
    let across = |p: u32, n: [f64; 3]| {
        let w = normalize(cross(along, n));
        let (lo, hi) = mesh
            .vertices_of(&patches.patches[p as usize].triangles)
            .iter()
            .map(|&v| dot(w, mesh.positions[v as usize]))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(x), h.max(x))
            });
        hi - lo
    };
    if leg_a > MAX_LEG_FRACTION * (across(pa, na) + leg_a)
        || leg_b > MAX_LEG_FRACTION * (across(pb, nb) + leg_b)
    {
        return None;
    }
    let (kind, size) = match surface {
        // A chamfer's size is its leg: the mean of the two (equal on a symmetric bevel).
        Surface::Plane { .. } => (FeatureKind::Chamfer, 0.5 * (leg_a + leg_b)),
        Surface::Cylinder { outward, .. } if outward > 0.0 => (FeatureKind::Fillet, leg_a),
        _ => return None,
    };
    if !(size > TREATMENT_OVER_LEAST * tol.least_size()) {
        return None;
    }
    // The profile: the treatment's band seen along its bisector.
    let pts3: Vec<[f64; 3]> = vertices
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let top = pts3
        .iter()
        .map(|&p| dot(direction, p))
        .fold(f64::NEG_INFINITY, f64::max);
    let hull = profile::convex_hull(&plane_points(&pts3, direction));
    if hull.len() < 3 {
        return None;
    }
    let prof = profile::classify(&hull);
    Some(RimFeature {
        kind,
        through: false,
        direction,
        height: size,
        base_point: lift(prof.centroid, direction, top),
        outline: hull.iter().map(|&q| lift(q, direction, top)).collect(),
        profile: prof,
        vertices,
        triangles,
        rim_agreement: 1.0,
        host_patch: joined[0].0,
        host: patches.patches[joined[0].0 as usize].surface?,
        draft_deg: None,
        blends: None,
        parent: None,
        edge_blend: Some(EdgeBlend {
            size,
            length,
            angle_deg: angle.to_degrees(),
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;

    /// A block 0..10 x 0..10 x 0..10 with a through step along y: x from 6 to 10, z from 7 to
    /// 10 removed (an L-shaped extrusion along y).
    fn stepped_block() -> Mesh {
        // The L profile in the xz plane, counter-clockwise seen from -y (so that extruding to
        // +y gives outward faces).
        let prof = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 7.0],
            [6.0, 7.0],
            [6.0, 10.0],
            [0.0, 10.0],
        ];
        extruded_y(&prof, 10.0)
    }

    /// A prism: the xz polygon `prof` (counter-clockwise in (x, z)) swept along y from 0 to
    /// `len`, capped at both ends by a fan from vertex 0 (the polygon must be star-shaped from
    /// it).
    fn extruded_y(prof: &[[f64; 2]], len: f64) -> Mesh {
        let n = prof.len() as u32;
        let mut positions = Vec::new();
        for y in [0.0, len] {
            for q in prof {
                positions.push([q[0], y, q[1]]);
            }
        }
        let mut triangles = Vec::new();
        for i in 0..n {
            let j = (i + 1) % n;
            // Side quad (i, j) at y=0 and y=len; outward for a counter-clockwise (x, z) polygon
            // seen from -y.
            triangles.push([i, n + i, n + j]);
            triangles.push([i, n + j, j]);
        }
        for i in 1..n - 1 {
            triangles.push([0, i, i + 1]); // y = 0 end, normal -y
            triangles.push([n, n + i + 1, n + i]); // y = len end, normal +y
        }
        Mesh::new(positions, triangles)
    }

    fn run(m: &Mesh) -> Vec<RimFeature> {
        let patches = Patches::new(m, 35.0, 12.0);
        let tol = Tolerances::new(patches.noise, 1.0, m.bbox().unwrap().diagonal());
        let stock = Stock::of(m, &patches, &tol).unwrap();
        find(
            m,
            &patches,
            &stock,
            &tol,
            &[],
            0.5 * m.area(),
            SharpAngle::new(35.0),
        )
    }

    #[test]
    fn the_prism_helper_is_closed_and_outward() {
        let m = stepped_block();
        // The L's area times the length.
        assert!((m.signed_volume() - (100.0 - 12.0) * 10.0).abs() < 1e-9);
    }

    #[test]
    fn a_through_step_is_one_cut_along_its_floor_normal() {
        let found = run(&stepped_block());
        assert_eq!(found.len(), 1, "{found:?}");
        let f = &found[0];
        assert_eq!(f.kind, FeatureKind::Pocket);
        // Floor 4 x 10 (area 40) against wall 3 x 10 (30): the floor's normal, +z.
        assert!(
            dot(f.direction, [0.0, 0.0, 1.0]) > 1.0 - 1e-12,
            "{:?}",
            f.direction
        );
        assert!((f.height - 3.0).abs() < 1e-9, "{}", f.height);
        assert_eq!(f.profile.shape, "rectangle");
        assert!((f.profile.area - 40.0).abs() < 1e-9);
    }

    #[test]
    fn a_v_groove_is_seen_from_the_face_it_is_cut_into() {
        // A 90-degree V, 2 deep, across the top of a 10 x 10 x 10 block along y.
        let prof = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [7.0, 10.0],
            [5.0, 8.0],
            [3.0, 10.0],
            [0.0, 10.0],
        ];
        let found = run(&extruded_y(&prof, 10.0));
        assert_eq!(found.len(), 1, "{found:?}");
        let f = &found[0];
        assert!(
            dot(f.direction, [0.0, 0.0, 1.0]) > 1.0 - 1e-12,
            "{:?}",
            f.direction
        );
        assert!((f.height - 2.0).abs() < 1e-9);
        assert!((f.profile.area - 40.0).abs() < 1e-9, "{}", f.profile.area);
    }

    #[test]
    fn a_chamfered_edge_is_an_edge_treatment_with_its_leg() {
        // The top +x edge bevelled with 2 mm legs.
        let prof = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 8.0],
            [8.0, 10.0],
            [0.0, 10.0],
        ];
        let found = run(&extruded_y(&prof, 10.0));
        assert_eq!(found.len(), 1, "{found:?}");
        let f = &found[0];
        assert_eq!(f.kind, FeatureKind::Chamfer);
        let b = f.edge_blend.unwrap();
        assert!((b.size - 2.0).abs() < 1e-9, "{b:?}");
        assert!((b.length - 10.0).abs() < 1e-9);
        assert!((b.angle_deg - 90.0).abs() < 1e-9);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!(dot(f.direction, [s, 0.0, s]) > 1.0 - 1e-12);
    }

    #[test]
    fn a_plain_block_has_no_cut() {
        let m = crate::mesh::primitives::box_mesh([0.0; 3], [10.0, 20.0, 5.0]);
        assert!(run(&m).is_empty());
    }
}
