//! Pockets that break out through a wall: found from their floor, as they have no closed rim.
//!
//! A pocket cut at the edge of a face (a notch through a side wall, a slot across a boss's tip
//! that opens at both of the boss's walls) leaves no inner loop on its host face: its rim runs
//! into the host's outline, so [`super::rims::find`] never sees it. Its floor says what it is:
//! a planar face whose outline is mostly concave edges (walls rising from it, as around any
//! pocket floor) and partly convex ones (where the pocket broke out: the floor ends at a wall
//! of the part, which falls away below it), with every wall rising to one host plane parallel
//! to the floor, meeting it at a convex edge. Measured on the PartDesign fixtures: a notch
//! 12 x 14 through the side of a plate and a 5 mm slot across a boss's tip were missed on every
//! mesh (F1 0.962 on uniform2, raw and noisy); nothing else in the fixtures has such a floor.
//!
//! A floor whose outline is all concave is a closed pocket's (the rims find it); one that is
//! mostly convex is a step or a tip. The pocket is the floor and its walls; its direction the
//! floor's outward normal, its depth the floor's distance below the host plane, its profile
//! the floor's outline. A protrusion whose region held the pocket (the boss the slot crosses)
//! gives the pocket's faces up, as it does a nested feature with a closed rim, and its walls
//! are read again without them.

use super::patches::{NO_TWIN, Patches, endpoints, opposite};
use super::profile;
use super::rims::{RimFeature, lift, next_border, plane_points, reported_draft, wall_profile};
use super::section::{self, FeatureShape};
use super::surfaces::Surface;
use crate::geom::{dot, norm, sub};
use crate::mesh::Mesh;
use crate::report::{BlendEdge, FeatureKind};
use std::collections::{BTreeMap, BTreeSet};

/// The floor's outline is at least this fraction concave (by length): the notch's is 0.77,
/// the slot's 0.74; a step cut at a part's corner, one wall of four sides, is about 0.3.
const MIN_CONCAVE_FRACTION: f64 = 0.5;

/// ... and at least this fraction convex: a closed pocket's floor has none (a mesh's stray
/// convex edge is one edge of hundreds).
const MIN_CONVEX_FRACTION: f64 = 0.05;

/// Faces are parallel when their normals are within this many degrees.
const PARALLEL_DEG: f64 = 10.0;

/// Every wall reaches the host plane within this fraction of the depth (and no wall stands
/// beyond it or sinks below the floor by more).
const LEVEL_FRACTION: f64 = 0.05;

/// The pockets of `mesh` that break out through a wall, given the features found from closed
/// rims (`found`, whose protrusions give up the faces of a pocket they held). `max_area`: a
/// region larger than this is not a feature (as for the rims).
pub fn find(
    mesh: &Mesh,
    patches: &Patches,
    found: &mut [RimFeature],
    max_area: f64,
) -> Vec<RimFeature> {
    let in_pocket: BTreeSet<u32> = found
        .iter()
        .filter(|f| f.kind == FeatureKind::Pocket)
        .flat_map(|f| f.triangles.iter().copied())
        .collect();
    let mut candidates: Vec<(f64, RimFeature)> = Vec::new();
    for (p, patch) in patches.patches.iter().enumerate() {
        let Some(Surface::Plane { normal: n, offset }) = patch.surface else {
            continue;
        };
        if patch.triangles.iter().any(|t| in_pocket.contains(t)) {
            continue;
        }
        if let Some(f) = from_floor(mesh, patches, p as u32, n, offset, max_area) {
            candidates.push((patch.area, f));
        }
    }
    // A notch through a wall reads as a pocket from either face it opens on: its floor below
    // the top, or its back wall behind the side (the notch's floor becomes a wall, the top a
    // breakout). Both give the same faces; the larger floor wins, which is the larger opening
    // on the host (the notch's: 168 mm^2 on the top against 60 on the side).
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut taken: BTreeSet<u32> = BTreeSet::new();
    let mut out = Vec::new();
    for (_, f) in candidates {
        if f.triangles.iter().any(|t| taken.contains(t)) {
            continue;
        }
        taken.extend(f.triangles.iter().copied());
        out.push(f);
    }
    // A protrusion that held a pocket gives up the pocket's triangles (its rim vertices stay
    // shared, as with a nested feature).
    for f in found
        .iter_mut()
        .filter(|f| f.kind == FeatureKind::Protrusion)
    {
        let held: BTreeSet<u32> = out
            .iter()
            .filter(|o| f.triangles.binary_search(&o.triangles[0]).is_ok())
            .flat_map(|o| o.triangles.iter().copied())
            .collect();
        if held.is_empty() {
            continue;
        }
        f.triangles.retain(|t| !held.contains(t));
        f.vertices = mesh.vertices_of(&f.triangles);
        // Its walls read again without the pocket's faces, and no top blend: the sections
        // that crossed the slot read its notch as a taper (14.7 degrees on the noisy slotted
        // pad of the PartDesign fixtures) and its cap, a part of the tip now, is not a whole
        // face (read as a top fillet of 1.7 mm on every mesh), as for a cap with a feature of
        // its own in the rims.
        if let Surface::Plane { .. } = f.host {
            let shape = FeatureShape {
                triangles: &f.triangles,
                n: f.direction,
                d0: dot(f.direction, f.base_point),
                sign: 1.0,
                height: f.height,
                rim: (0.0, 0.0),
                cap: None,
                through: false,
                noise: patches.noise,
            };
            f.draft_deg = section::walls(mesh, &shape).as_ref().map(reported_draft);
            if let Some(b) = f.blends.as_mut() {
                b.retain(|b| b.edge != BlendEdge::Top);
            }
        }
    }
    out
}

/// The open pocket whose floor is patch `p` (fitted normal `n` and offset `floor_offset`), if
/// it is one.
fn from_floor(
    mesh: &Mesh,
    patches: &Patches,
    p: u32,
    n: [f64; 3],
    floor_offset: f64,
    max_area: f64,
) -> Option<RimFeature> {
    let outline = outer_loop(mesh, patches, p, n)?;
    // The outline's edges: concave (the neighbour rises above the floor: a wall) or convex.
    let (mut concave, mut convex) = (0.0, 0.0);
    let mut walls: BTreeSet<u32> = BTreeSet::new();
    for &h in &outline {
        let t = patches.halfedges.twin[h as usize];
        if t == NO_TWIN {
            return None;
        }
        let (a, b) = endpoints(mesh, h);
        let len = norm(sub(mesh.positions[b as usize], mesh.positions[a as usize]));
        let o = mesh.positions[opposite(mesh, t) as usize];
        if dot(n, sub(o, mesh.positions[a as usize])) > 0.0 {
            concave += len;
            walls.insert(patches.of_triangle[(t / 3) as usize]);
        } else {
            convex += len;
        }
    }
    let total = concave + convex;
    if total <= 0.0
        || concave < MIN_CONCAVE_FRACTION * total
        || convex < MIN_CONVEX_FRACTION * total
    {
        return None;
    }
    // Each wall rises to a host plane parallel to the floor, above it, met at a convex edge.
    // Levels are read along the floor's normal from the vertices of those edges (the rim), as
    // the rims do: the host's own fitted normal differs by a tenth of a degree on the noisy
    // meshes, which 75 mm from the origin is 0.13 mm of a 5 mm depth.
    let cos_par = PARALLEL_DEG.to_radians().cos();
    let mut levels: Vec<(f64, u32)> = Vec::new();
    for &w in &walls {
        // Per host patch this wall reaches: the sum and count of its rim vertices' levels.
        let mut reached: BTreeMap<u32, (f64, usize)> = BTreeMap::new();
        for &f in &patches.patches[w as usize].triangles {
            for k in 0..3 {
                let h = 3 * f + k;
                if !patches.is_patch_border(h) {
                    continue;
                }
                let t = patches.halfedges.twin[h as usize];
                if t == NO_TWIN {
                    return None;
                }
                let q = patches.of_triangle[(t / 3) as usize];
                if q == p {
                    continue;
                }
                let Some(Surface::Plane { normal, offset }) = patches.patches[q as usize].surface
                else {
                    continue;
                };
                let (a, b) = endpoints(mesh, h);
                let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
                let o = mesh.positions[opposite(mesh, t) as usize];
                // Convex: the host falls away behind the wall (its far vertex lies on the
                // wall's inner side).
                let convex = dot(patches.normals[f as usize], sub(o, pa)) < 0.0;
                if dot(normal, n) > cos_par && offset > floor_offset && convex {
                    let e = reached.entry(q).or_insert((0.0, 0));
                    e.0 += dot(n, pa) + dot(n, pb);
                    e.1 += 2;
                }
            }
        }
        let top = reached
            .iter()
            .map(|(&q, &(sum, count))| (sum / count as f64, q))
            .max_by(|a, b| a.0.total_cmp(&b.0))?;
        levels.push(top);
    }
    // One host level for every wall.
    let d_floor = patch_level(mesh, &patches.patches[p as usize].triangles, n);
    let d_host = levels.iter().map(|l| l.0).sum::<f64>() / levels.len() as f64;
    let depth = d_host - d_floor;
    if depth <= 0.0
        || levels
            .iter()
            .any(|l| (l.0 - d_host).abs() > LEVEL_FRACTION * depth)
    {
        return None;
    }
    let mut triangles: Vec<u32> = patches.patches[p as usize].triangles.clone();
    for &w in &walls {
        triangles.extend_from_slice(&patches.patches[w as usize].triangles);
    }
    triangles.sort_unstable();
    triangles.dedup();
    let vertices = mesh.vertices_of(&triangles);
    let tol = LEVEL_FRACTION * depth;
    if vertices.iter().any(|&v| {
        let d = dot(n, mesh.positions[v as usize]);
        d < d_floor - tol || d > d_host + tol
    }) {
        return None;
    }
    let area: f64 = triangles.iter().map(|&f| mesh.face_area(f as usize)).sum();
    if area > max_area {
        return None;
    }
    // The profile: the floor's outline, seen along the direction (walls straight).
    let pts: Vec<[f64; 3]> = outline
        .iter()
        .map(|&h| mesh.positions[endpoints(mesh, h).0 as usize])
        .collect();
    let pts2 = plane_points(&pts, n);
    let mut prof = profile::classify(&pts2);
    if let Some(walled) = wall_profile(mesh, patches, &triangles, n, &prof) {
        prof = walled;
    }
    let host_patch = levels
        .iter()
        .min_by(|a, b| (a.0 - d_host).abs().total_cmp(&(b.0 - d_host).abs()))?
        .1;
    Some(RimFeature {
        kind: FeatureKind::Pocket,
        through: false,
        direction: n,
        height: depth,
        base_point: lift(prof.centroid, n, d_host),
        outline: pts2.iter().map(|&q| lift(q, n, d_host)).collect(),
        profile: prof,
        vertices,
        triangles,
        rim_agreement: concave / total,
        host_patch,
        host: patches.patches[host_patch as usize].surface?,
        draft_deg: None,
        blends: None,
        parent: None,
        edge_blend: None,
    })
}

/// Mean level along `n` of the vertices of `triangles`.
fn patch_level(mesh: &Mesh, triangles: &[u32], n: [f64; 3]) -> f64 {
    let vs = mesh.vertices_of(triangles);
    vs.iter()
        .map(|&v| dot(n, mesh.positions[v as usize]))
        .sum::<f64>()
        / vs.len().max(1) as f64
}

/// The outer boundary loop of patch `p` (normal `n`): its halfedges in order, the patch on
/// their left, turning counter-clockwise seen from outside; the one of largest area.
fn outer_loop(mesh: &Mesh, patches: &Patches, p: u32, n: [f64; 3]) -> Option<Vec<u32>> {
    let mut border: Vec<u32> = Vec::new();
    for &f in &patches.patches[p as usize].triangles {
        for k in 0..3 {
            if patches.is_patch_border(3 * f + k) {
                border.push(3 * f + k);
            }
        }
    }
    let mut used: BTreeSet<u32> = BTreeSet::new();
    let mut best: Option<(f64, Vec<u32>)> = None;
    for &start in &border {
        if used.contains(&start) {
            continue;
        }
        used.insert(start);
        let (mut lp, mut cur, mut closed) = (vec![start], start, false);
        while let Some(nx) = next_border(patches, cur) {
            if nx == start {
                closed = true;
                break;
            }
            if !used.insert(nx) {
                break;
            }
            lp.push(nx);
            cur = nx;
        }
        if !closed || lp.len() < 3 {
            continue;
        }
        let pts: Vec<[f64; 3]> = lp
            .iter()
            .map(|&h| mesh.positions[endpoints(mesh, h).0 as usize])
            .collect();
        let (a, _) = profile::area_centroid(&plane_points(&pts, n));
        if a > 0.0 && best.as_ref().is_none_or(|(ba, _)| a > *ba) {
            best = Some((a, lp));
        }
    }
    best.map(|(_, lp)| lp)
}

#[cfg(test)]
mod tests {
    use super::super::{FeatureParams, rims};
    use super::*;
    use std::collections::HashMap;

    /// The closed surface of the union of unit cubes `(i, j, k)` (mm) for which `solid` holds,
    /// in `0..n` on each axis: every face between a solid and an empty cell, two triangles,
    /// counter-clockwise seen from outside. The shapes here have no cubes touching along an
    /// edge only, so the surface is a 2-manifold.
    fn voxels(n: [i32; 3], solid: impl Fn(i32, i32, i32) -> bool) -> Mesh {
        let inside =
            |c: [i32; 3]| (0..3).all(|a| c[a] >= 0 && c[a] < n[a]) && solid(c[0], c[1], c[2]);
        let mut index: HashMap<[i32; 3], u32> = HashMap::new();
        let (mut positions, mut triangles) = (Vec::new(), Vec::new());
        let mut vertex = |p: [i32; 3]| {
            *index.entry(p).or_insert_with(|| {
                positions.push([p[0] as f64, p[1] as f64, p[2] as f64]);
                positions.len() as u32 - 1
            })
        };
        for i in 0..n[0] {
            for j in 0..n[1] {
                for k in 0..n[2] {
                    let c = [i, j, k];
                    if !inside(c) {
                        continue;
                    }
                    for a in 0..3 {
                        let (b, d) = ((a + 1) % 3, (a + 2) % 3);
                        for s in [1, -1] {
                            let mut nb = c;
                            nb[a] += s;
                            if inside(nb) {
                                continue;
                            }
                            // The face's corners in the (b, d) plane at the cube's side s.
                            let corner = |u: i32, v: i32| {
                                let mut p = c;
                                p[a] += i32::from(s > 0);
                                p[b] += u;
                                p[d] += v;
                                p
                            };
                            let mut q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                            if s < 0 {
                                q.reverse();
                            }
                            let q = q.map(&mut vertex);
                            triangles.push([q[0], q[1], q[2]]);
                            triangles.push([q[0], q[2], q[3]]);
                        }
                    }
                }
            }
        }
        Mesh::new(positions, triangles)
    }

    fn recognize(mesh: &Mesh) -> Vec<RimFeature> {
        let fp = FeatureParams::default();
        let patches = Patches::new(mesh, fp.smooth_angle_deg, fp.planar_tolerance_deg);
        rims::find(mesh, &patches, &fp, mesh.area())
    }

    #[test]
    fn a_notch_through_a_side_wall_is_a_pocket_from_its_floor() {
        // A block 10 x 8 x 4 with a notch x 3..6, y 4..8 (open at the +Y wall), z 2..4.
        let notch = |i, j, k| (3..6).contains(&i) && j >= 4 && k >= 2;
        let m = voxels([10, 8, 4], |i, j, k| !notch(i, j, k));
        let found = recognize(&m);
        assert_eq!(found.len(), 1, "{found:?}");
        let f = &found[0];
        assert_eq!(f.kind, FeatureKind::Pocket);
        assert!(!f.through);
        assert!(dot(f.direction, [0.0, 0.0, 1.0]) > 1.0 - 1e-12);
        assert!((f.height - 2.0).abs() < 1e-12, "{}", f.height);
        assert_eq!(f.profile.shape, "rectangle");
        assert!((f.profile.area - 12.0).abs() < 1e-9, "{}", f.profile.area);
        assert!((f.base_point[0] - 4.5).abs() < 1e-9 && (f.base_point[1] - 6.0).abs() < 1e-9);
        assert!((f.base_point[2] - 4.0).abs() < 1e-12);
        // Its vertices: the floor's and the three walls', nothing beyond.
        let want: Vec<u32> = (0..m.n_vertices() as u32)
            .filter(|&v| {
                let p = m.positions[v as usize];
                (3.0..=6.0).contains(&p[0])
                    && p[1] >= 4.0
                    && p[2] >= 2.0
                    && (p[2] == 2.0 || p[0] == 3.0 || p[0] == 6.0 || p[1] == 4.0)
            })
            .collect();
        assert_eq!(f.vertices, want);
        assert_eq!(f.parent, None);
    }

    #[test]
    fn a_slot_across_a_boss_tip_is_a_pocket_in_the_boss() {
        // A plate 10 x 10 x 2, a boss x 3..7, y 3..7 up to z 6, a slot x 4..6 across the whole
        // boss (open at both of its walls) 2 deep.
        let boss = |i, j| (3..7).contains(&i) && (3..7).contains(&j);
        let slot = |i, k| (4..6).contains(&i) && k >= 4;
        let m = voxels([10, 10, 6], |i, j, k| k < 2 || (boss(i, j) && !slot(i, k)));
        let found = recognize(&m);
        assert_eq!(found.len(), 2, "{found:?}");
        let b = found
            .iter()
            .position(|f| f.kind == FeatureKind::Protrusion)
            .unwrap();
        let s = 1 - b;
        assert!((found[b].height - 4.0).abs() < 1e-12);
        let f = &found[s];
        assert_eq!(f.kind, FeatureKind::Pocket);
        assert!((f.height - 2.0).abs() < 1e-12, "{}", f.height);
        assert!((f.profile.area - 8.0).abs() < 1e-9, "{}", f.profile.area);
        assert_eq!(f.parent, Some(b));
        // The boss gave the slot's floor and walls up: it keeps only their rims.
        let shared: Vec<u32> = f
            .vertices
            .iter()
            .copied()
            .filter(|v| found[b].vertices.binary_search(v).is_ok())
            .collect();
        assert!(shared.iter().all(|&v| {
            let p = m.positions[v as usize];
            p[2] == 6.0 || p[1] == 3.0 || p[1] == 7.0
        }));
        assert!(
            found[b]
                .triangles
                .iter()
                .all(|t| f.triangles.binary_search(t).is_err())
        );
    }

    #[test]
    fn a_step_and_a_closed_pocket_are_not_open_pockets() {
        // A step: the block lowered to z 2 over x 6..10 across its whole width (one wall of
        // the low face's four sides): no feature.
        let m = voxels([10, 8, 4], |i, _, k| i < 6 || k < 2);
        assert!(recognize(&m).is_empty());
        // A closed pocket x 3..6, y 3..6, z 2..4: found once, from its rim.
        let m = voxels([10, 8, 4], |i, j, k| {
            !((3..6).contains(&i) && (3..6).contains(&j) && k >= 2)
        });
        let found = recognize(&m);
        assert_eq!(found.len(), 1);
        assert!((found[0].height - 2.0).abs() < 1e-12);
        assert!((found[0].rim_agreement - 1.0).abs() < 1e-12);
    }
}
