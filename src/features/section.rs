//! Sections of a feature by planes parallel to its host, and what they tell: the profile at
//! mid-height, the wall's draft, and the blends (fillets, chamfers) at its base, rim, top or
//! floor.
//!
//! The rim of a feature lies where its host face ends, which for a blended edge is the blend's
//! far tangent line, not the wall: the rim polygon of an r8 boss with an r3 base fillet is an
//! r11 circle. So the walls are read from sections instead. Each section through the feature's
//! triangles at height `h` above the host (depth for a pocket) is a closed polygon of area
//! `A(h)` and perimeter `P(h)`; two sections of one wall differ by an *offset* `delta` (the
//! distance the outline moved outward), which for the offset curves of a convex outline
//! satisfies `A' = A + P delta + pi delta^2`, exact for a circle and within 2% of `delta` for
//! the mitred corners of the rectangles here.
//! - Draft: offsets at 9 heights from 30% to 70% of the height, fitted by a line, give the
//!   wall's slope, `atan(d delta / d h)`; three times the slope's standard error is the least
//!   draft reported.
//! - Base (boss) or rim (pocket) blend: the rim's offset beyond the wall extrapolated to the
//!   host plane, `s`. A fillet of radius `r` between perpendicular faces gives `s = r`, a
//!   45-degree chamfer of leg `c` gives `s = c`. The kind is not read from sections (between
//!   vertex rows they read the mesh's chords; that misread the fillets of 2 mm meshes as
//!   chamfers) but from the band's facets: a chamfer's all lean at one angle to the host, a
//!   fillet's spread over its turn. A band with no vertex row inside it is one row of facets,
//!   the same bevel for both kinds; it reads by its edge, a fillet on a concave edge (base,
//!   floor: a cutter's corner radius), a chamfer on a convex one (top, rim: deburring).
//! - Top (boss) or floor (pocket) blend: the same between the cap face (its area and perimeter)
//!   and the wall extrapolated to the cap's height.

use crate::geom::{dot, norm, sub};
use crate::mesh::Mesh;
use crate::report::{Blend, BlendEdge, BlendKind};

/// One section: its outline (closed, in plane coordinates), area and perimeter.
#[derive(Debug, Clone)]
pub struct Section {
    /// The largest closed loop of the section, in the plane's `(u, v)` coordinates.
    pub outline: Vec<[f64; 2]>,
    /// Area enclosed by all the section's loops, squared mesh units (absolute).
    pub area: f64,
    /// Total length of the section, mesh units.
    pub perimeter: f64,
}

/// The section of `triangles` by the plane `dot(n, p) = d`, with `(u, v)` the in-plane basis.
/// `None` when the plane cuts no triangle or no loop closes.
pub fn section(
    mesh: &Mesh,
    triangles: &[u32],
    n: [f64; 3],
    d: f64,
    (u, v): ([f64; 3], [f64; 3]),
) -> Option<Section> {
    use std::collections::HashMap;
    // A vertex on the plane counts as above it, so every crossing edge has one end strictly
    // below: each cut triangle yields one segment between two edge crossings.
    let side = |p: [f64; 3]| dot(n, p) - d;
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let cross = |a: u32, b: u32| -> [f64; 2] {
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        let (sa, sb) = (side(pa), side(pb));
        let t = sa / (sa - sb);
        let p = [
            pa[0] + t * (pb[0] - pa[0]),
            pa[1] + t * (pb[1] - pa[1]),
            pa[2] + t * (pb[2] - pa[2]),
        ];
        [dot(p, u), dot(p, v)]
    };
    // Segments oriented as (entering edge, leaving edge) so that loops run one way.
    let mut next: HashMap<(u32, u32), (u32, u32)> = HashMap::new();
    let mut point: HashMap<(u32, u32), [f64; 2]> = HashMap::new();
    let (mut area2, mut perimeter) = (0.0, 0.0);
    for &f in triangles {
        let t = mesh.triangles[f as usize];
        let below = t.map(|x| side(mesh.positions[x as usize]) < 0.0);
        let mut exits = Vec::with_capacity(2);
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if below[k] != below[(k + 1) % 3] {
                // Walking the triangle counter-clockwise, the edge going from below to above
                // is where the section leaves it, the other where it enters.
                exits.push((key(a, b), below[k]));
            }
        }
        if exits.len() != 2 {
            continue;
        }
        let (from, to) = if exits[0].1 {
            (exits[1].0, exits[0].0)
        } else {
            (exits[0].0, exits[1].0)
        };
        let pf = *point.entry(from).or_insert_with(|| cross(from.0, from.1));
        let pt = *point.entry(to).or_insert_with(|| cross(to.0, to.1));
        area2 += pf[0] * pt[1] - pt[0] * pf[1];
        perimeter += ((pt[0] - pf[0]).powi(2) + (pt[1] - pf[1]).powi(2)).sqrt();
        next.insert(from, to);
    }
    // Chain the segments; keep the longest closed loop as the outline.
    let mut best: Vec<[f64; 2]> = Vec::new();
    let mut used = std::collections::HashSet::new();
    let mut starts: Vec<(u32, u32)> = next.keys().copied().collect();
    starts.sort_unstable();
    for s in starts {
        if used.contains(&s) {
            continue;
        }
        let mut lp = Vec::new();
        let mut cur = s;
        let closed = loop {
            if !used.insert(cur) {
                break cur == s;
            }
            lp.push(point[&cur]);
            match next.get(&cur) {
                Some(&n) => cur = n,
                None => break false,
            }
        };
        if closed && lp.len() >= 3 && lp.len() > best.len() {
            best = lp;
        }
    }
    if best.is_empty() {
        return None;
    }
    Some(Section {
        outline: best,
        area: 0.5 * area2.abs(),
        perimeter,
    })
}

/// The closed polygon `p` simplified by Douglas-Peucker to within `eps`: a section crosses
/// every edge of the mesh, so on a noisy mesh its points wiggle by the noise between the
/// corners; the simplified polygon keeps the corners and the straight runs between them.
pub fn simplify(p: &[[f64; 2]], eps: f64) -> Vec<[f64; 2]> {
    let n = p.len();
    if n < 4 {
        return p.to_vec();
    }
    let dist2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    // Split the closed polygon at its first point and the point farthest from it.
    let far = (1..n)
        .max_by(|&i, &j| dist2(p[0], p[i]).total_cmp(&dist2(p[0], p[j])))
        .unwrap_or(n / 2);
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[far] = true;
    let mut stack = vec![(0usize, far), (far, n)];
    while let Some((i, j)) = stack.pop() {
        let (a, b) = (p[i], p[j % n]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = (dx * dx + dy * dy).sqrt();
        let mut best = (0.0, i);
        for k in i + 1..j {
            let q = p[k];
            let d = if l > 0.0 {
                ((q[0] - a[0]) * dy - (q[1] - a[1]) * dx).abs() / l
            } else {
                dist2(q, a).sqrt()
            };
            if d > best.0 {
                best = (d, k);
            }
        }
        if best.0 > eps {
            keep[best.1] = true;
            stack.push((i, best.1));
            stack.push((best.1, j));
        }
    }
    (0..n).filter(|&i| keep[i]).map(|i| p[i]).collect()
}

/// The outward offset that takes an outline of perimeter `p` and area `a` to area `a2`:
/// the root of `pi delta^2 + p delta = a2 - a` (negative when `a2 < a`).
pub fn offset(a: f64, p: f64, a2: f64) -> f64 {
    let disc = p * p + 4.0 * std::f64::consts::PI * (a2 - a);
    if disc <= 0.0 {
        return -p / (2.0 * std::f64::consts::PI);
    }
    (disc.sqrt() - p) / (2.0 * std::f64::consts::PI)
}

/// What the sections of a feature show.
#[derive(Debug, Clone)]
pub struct Walls {
    /// The section at mid-height.
    pub mid: Section,
    /// Wall taper in degrees, positive when the feature narrows toward its tip or floor.
    pub draft_deg: f64,
    /// The smallest taper the sections resolve, in degrees: three standard errors of the
    /// fitted slope (see [`walls`]).
    pub resolution_deg: f64,
    /// Blends found at the base or rim and at the top or floor.
    pub blends: Vec<Blend>,
}

/// Where a feature is: its triangles, host plane (`n`, offset `d0`), which way it goes from
/// the host (`sign` +1 for a protrusion, -1 for a pocket), its height, the rim polygon's area
/// and perimeter, and its cap face's area and perimeter (tip or floor) when it has one.
pub struct FeatureShape<'a> {
    /// The feature's triangles.
    pub triangles: &'a [u32],
    /// The host's unit normal.
    pub n: [f64; 3],
    /// The host plane's offset, `dot(n, p)`.
    pub d0: f64,
    /// +1 for a protrusion (above the host), -1 for a pocket (below).
    pub sign: f64,
    /// Height or depth, mesh units.
    pub height: f64,
    /// Area and perimeter of the rim polygon.
    pub rim: (f64, f64),
    /// Area and perimeter of the cap (tip or floor face), if any.
    pub cap: Option<(f64, f64)>,
    /// Whether the feature is a through hole (no floor).
    pub through: bool,
    /// The mesh's vertex noise, mesh units (see [`super::patches::Patches::noise`]).
    pub noise: f64,
}

/// Reads draft and blends from the sections of a feature. `None` when the mid-height section
/// or more than 4 of the 9 between 30% and 70% of the height have no closed outline (a feature
/// too short for its mesh).
pub fn walls(mesh: &Mesh, f: &FeatureShape) -> Option<Walls> {
    let basis = crate::geom::plane_basis(f.n);
    let at = |h: f64| section(mesh, f.triangles, f.n, f.d0 + f.sign * h, basis);
    let h = f.height;
    let mid = at(0.5 * h)?;
    let (am, pm) = (mid.area, mid.perimeter);
    // The wall's offset from the mid section at 9 heights from 30% to 70%, fitted by a line:
    // its slope is the draft, and the scatter about it says how well the mesh resolves one.
    // A section's points lie on the mesh's chords, which cut inside a curved wall; where the
    // rings of vertices are not aligned (the 2 mm meshes) the cut changes from section to
    // section and reads as a slope (measured: 0.68 degrees of false draft on the r10, 5 mm deep
    // counterbore of the chamfer family from two sections), while the aligned rings of a CAD
    // tessellation give none.
    let samples: Vec<(f64, f64)> = (0..9)
        .filter_map(|k| {
            let x = h * (0.3 + 0.05 * k as f64);
            at(x).map(|s| (x, offset(am, pm, s.area)))
        })
        .collect();
    if samples.len() < 5 {
        return None;
    }
    let m = samples.len() as f64;
    let xm = samples.iter().map(|p| p.0).sum::<f64>() / m;
    let ym = samples.iter().map(|p| p.1).sum::<f64>() / m;
    let sxx: f64 = samples.iter().map(|p| (p.0 - xm).powi(2)).sum();
    let sxy: f64 = samples.iter().map(|p| (p.0 - xm) * (p.1 - ym)).sum();
    let b = sxy / sxx;
    let rss: f64 = samples
        .iter()
        .map(|p| (p.1 - ym - b * (p.0 - xm)).powi(2))
        .sum();
    let slope_error = (rss / (m - 2.0) / sxx).sqrt();
    // Narrowing upward (a boss) or downward (a pocket) is a positive draft: the offset falls
    // with the distance from the host.
    let slope = -b;
    let wall_at = |x: f64| ym + b * (x - xm);
    let draft_deg = slope.atan().to_degrees();
    // Nor a taper that moves the wall, over the whole height, by less than twice the vertex
    // noise: on a short wall few rows of vertices cross the sampled heights, the sections
    // between them follow the noise of those rows, and the fit's scatter does not show it
    // (an r 10 boss 3.5 high on a noisy 2 mm mesh read -1.2 degrees; scans' 4 to 6 mm
    // walls -1.1 to -2.2).
    let noise_slope = 2.0 * f.noise / h;
    let resolution_deg = (3.0 * slope_error).max(noise_slope).atan().to_degrees();
    // A blend smaller than 1.5% of the section's size is below what the mesh resolves.
    let least = 0.015 * am.sqrt();
    // The feature's vertices by height above the host (into the feature, mesh units).
    let heights = vertex_heights(mesh, f);
    let mut blends = Vec::new();
    let mut blend = |size: f64, edge: BlendEdge, mid_height: f64| {
        if size <= least || size >= 0.45 * h {
            return;
        }
        let kind = if !band_resolved(&heights, mid_height, size) {
            // One row of facets spans the band: the mesh holds its two border lines and
            // nothing between, so it is a bevel whatever the designed edge was (a 2 mm mesh
            // of an r 0.5 fillet is exactly a 45 degree chamfer of leg 0.5). No section can
            // tell the kinds apart; where the edge is reads the kind instead. A concave edge
            // (a boss's base, a pocket's floor) is where a cutter's corner radius leaves a
            // fillet, and an inside chamfer needs a form tool; a convex edge (a boss's top, a
            // pocket's rim) is where deburring leaves a chamfer.
            match edge {
                BlendEdge::Base | BlendEdge::Floor => BlendKind::Fillet,
                BlendEdge::Top | BlendEdge::Rim => BlendKind::Chamfer,
            }
        } else {
            // A chamfer is one plane (a cone round a circle): its facets all lean at one
            // angle to the host. A fillet turns through the blend's 90 degrees, so its facets
            // lean at angles spread over that turn: two rows of facets on an r 1 fillet lean
            // at 37 and 82 degrees (spread 17), a CAD tessellation's at 0 to 90 (spread 26),
            // a chamfer's at 45 give or take the noise (3 degrees at sigma 0.05 over a 1.4 mm
            // band). The sections cannot say it: between vertex rows they read the chords.
            if tilt_spread_deg(mesh, f, mid_height - 0.5 * size, mid_height + 0.5 * size)
                .is_some_and(|spread| spread < MAX_CHAMFER_SPREAD_DEG)
            {
                BlendKind::Chamfer
            } else {
                BlendKind::Fillet
            }
        };
        blends.push(Blend { edge, kind, size });
    };
    let (ar, _) = f.rim;
    let s_base = offset(am, pm, ar) - wall_at(0.0);
    let base_edge = if f.sign > 0.0 {
        BlendEdge::Base
    } else {
        BlendEdge::Rim
    };
    blend(s_base, base_edge, 0.5 * s_base);
    if let (Some((ac, _)), false) = (f.cap, f.through) {
        let s_top = wall_at(h) - offset(am, pm, ac);
        let top_edge = if f.sign > 0.0 {
            BlendEdge::Top
        } else {
            BlendEdge::Floor
        };
        blend(s_top, top_edge, h - 0.5 * s_top);
    }
    Some(Walls {
        mid,
        draft_deg,
        resolution_deg,
        blends,
    })
}

/// Heights of a feature's vertices above its host plane, measured into the feature (up a
/// boss, down a pocket), sorted.
fn vertex_heights(mesh: &Mesh, f: &FeatureShape) -> Vec<f64> {
    let mut seen = std::collections::HashSet::new();
    let mut out: Vec<f64> = f
        .triangles
        .iter()
        .flat_map(|&t| mesh.triangles[t as usize])
        .filter(|&v| seen.insert(v))
        .map(|v| f.sign * (dot(f.n, mesh.positions[v as usize]) - f.d0))
        .collect();
    out.sort_by(f64::total_cmp);
    out
}

/// Area-weighted standard deviation of the lean of a blend band's facets (degrees from the
/// host plane) below which the band is a chamfer: 10 (see [`walls`]).
const MAX_CHAMFER_SPREAD_DEG: f64 = 10.0;

/// The area-weighted standard deviation, in degrees, of the angle between the host's normal
/// and the normals of the feature's facets lying in the band of heights `lo..hi` (every corner
/// within a tenth of the band's width of it, not all on one of its border lines), leaving out
/// facets flat to the host or parallel to the walls (under 3 or over 87 degrees: the cap and
/// the wall rows next to the band). `None` when no facet qualifies.
fn tilt_spread_deg(mesh: &Mesh, f: &FeatureShape, lo: f64, hi: f64) -> Option<f64> {
    let tol = 0.1 * (hi - lo);
    let height = |v: u32| f.sign * (dot(f.n, mesh.positions[v as usize]) - f.d0);
    let (mut w, mut sum, mut sum2) = (0.0, 0.0, 0.0);
    for &t in f.triangles {
        let hs = mesh.triangles[t as usize].map(height);
        if hs.iter().any(|&y| y < lo - tol || y > hi + tol)
            || hs.iter().all(|&y| (y - lo).abs() <= tol)
            || hs.iter().all(|&y| (y - hi).abs() <= tol)
        {
            continue;
        }
        let area = mesh.face_area(t as usize);
        if area <= 0.0 {
            continue;
        }
        let lean = dot(mesh.face_normal(t as usize), f.n)
            .abs()
            .min(1.0)
            .acos()
            .to_degrees();
        if !(3.0..=87.0).contains(&lean) {
            continue;
        }
        w += area;
        sum += area * lean;
        sum2 += area * lean * lean;
    }
    (w > 0.0).then(|| (sum2 / w - (sum / w).powi(2)).max(0.0).sqrt())
}

/// Whether the mesh has vertex rows inside a blend band of width `size` centred at height
/// `mid` (its middle 60%): at least a quarter as many vertices as lie on the band's two border
/// lines (within 15% of the size from each). Without them one row of facets spans the band;
/// noise moves a border vertex inside now and then, hence a ratio rather than any vertex.
fn band_resolved(heights: &[f64], mid: f64, size: f64) -> bool {
    let count = |lo: f64, hi: f64| {
        let a = heights.partition_point(|&x| x < lo);
        heights.partition_point(|&x| x <= hi).saturating_sub(a)
    };
    let half = 0.5 * size;
    let inner = count(mid - 0.3 * size, mid + 0.3 * size);
    let borders = count(mid - half - 0.15 * size, mid - half + 0.15 * size)
        + count(mid + half - 0.15 * size, mid + half + 0.15 * size);
    inner > 0 && 4 * inner >= borders
}

/// Area and perimeter of a set of triangles projected on the plane normal to `n`, the
/// perimeter being the length of the set's border edges.
pub fn cap_measures(mesh: &Mesh, triangles: &[u32], n: [f64; 3]) -> (f64, f64) {
    use std::collections::HashMap;
    let mut area = 0.0;
    let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
    for &f in triangles {
        let [a, b, c] = mesh.triangles[f as usize];
        let (pa, pb, pc) = (
            mesh.positions[a as usize],
            mesh.positions[b as usize],
            mesh.positions[c as usize],
        );
        area += 0.5 * dot(crate::geom::cross(sub(pb, pa), sub(pc, pa)), n).abs();
        for (x, y) in [(a, b), (b, c), (c, a)] {
            *edges.entry((x.min(y), x.max(y))).or_insert(0) += 1;
        }
    }
    let perimeter = edges
        .iter()
        .filter(|&(_, &k)| k == 1)
        .map(|(&(x, y), _)| {
            let d = sub(mesh.positions[x as usize], mesh.positions[y as usize]);
            norm(sub(d, crate::geom::scale(n, dot(d, n))))
        })
        .sum();
    (area, perimeter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_of_circles_are_exact() {
        let (r, d) = (8.0f64, 3.0);
        let pi = std::f64::consts::PI;
        let got = offset(pi * r * r, 2.0 * pi * r, pi * (r + d) * (r + d));
        assert!((got - d).abs() < 1e-12, "{got}");
        let back = offset(pi * r * r, 2.0 * pi * r, pi * (r - 1.5) * (r - 1.5));
        assert!((back + 1.5).abs() < 1e-12, "{back}");
    }

    #[test]
    fn simplifying_keeps_corners_and_drops_wiggles() {
        // A 12 x 20 rectangle sampled every 0.5 with a +-0.03 zigzag across its sides.
        let mut p = Vec::new();
        let corners = [[0.0, 0.0], [20.0, 0.0], [20.0, 12.0], [0.0, 12.0]];
        for k in 0..4 {
            let (a, b): ([f64; 2], [f64; 2]) = (corners[k], corners[(k + 1) % 4]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let m = (len / 0.5) as usize;
            let (nx, ny) = ((b[1] - a[1]) / len, -(b[0] - a[0]) / len);
            for i in 0..m {
                let t = i as f64 / m as f64;
                let w = if i == 0 {
                    0.0
                } else if i % 2 == 0 {
                    0.03
                } else {
                    -0.03
                };
                p.push([
                    a[0] + t * (b[0] - a[0]) + w * nx,
                    a[1] + t * (b[1] - a[1]) + w * ny,
                ]);
            }
        }
        let s = simplify(&p, 0.07);
        assert_eq!(s.len(), 4, "{s:?}");
        for c in corners {
            assert!(
                s.iter()
                    .any(|q| (q[0] - c[0]).abs() + (q[1] - c[1]).abs() < 1e-12)
            );
        }
    }

    #[test]
    fn a_cylinder_section_is_its_circle() {
        // A closed cylinder of radius 5, axis z, from 0 to 10, 64 segments.
        let m = 64;
        let mut positions = Vec::new();
        for z in [0.0, 10.0] {
            for i in 0..m {
                let a = 2.0 * std::f64::consts::PI * i as f64 / m as f64;
                positions.push([5.0 * a.cos(), 5.0 * a.sin(), z]);
            }
        }
        let mut triangles = Vec::new();
        for i in 0..m as u32 {
            let j = (i + 1) % m as u32;
            triangles.push([i, j, m as u32 + j]);
            triangles.push([i, m as u32 + j, m as u32 + i]);
        }
        let mesh = Mesh {
            positions,
            triangles,
        };
        let all: Vec<u32> = (0..mesh.n_faces() as u32).collect();
        let n = [0.0, 0.0, 1.0];
        let s = section(&mesh, &all, n, 4.0, crate::geom::plane_basis(n)).unwrap();
        // Every vertical and every diagonal edge is cut; a diagonal's point lies on the chord
        // of its two columns, so the section is the 64-gon.
        assert_eq!(s.outline.len(), 2 * m);
        let poly = 0.5 * m as f64 * 25.0 * (2.0 * std::f64::consts::PI / m as f64).sin();
        assert!((s.area - poly).abs() < 1e-9 * poly, "{} vs {poly}", s.area);
        assert!(section(&mesh, &all, n, 11.0, crate::geom::plane_basis(n)).is_none());
    }

    /// A closed surface of revolution about z: rings of `m` vertices at the profile's (radius,
    /// height) points from the base (z = 0) up, closed by a fan at the top; and the blends
    /// `walls` reads on it as a boss, its rim the base ring's polygon and its cap the top's.
    fn revolved_blends(profile: &[(f64, f64)], m: usize) -> Vec<Blend> {
        let mut positions = Vec::new();
        for &(r, z) in profile {
            for i in 0..m {
                let a = 2.0 * std::f64::consts::PI * i as f64 / m as f64;
                positions.push([r * a.cos(), r * a.sin(), z]);
            }
        }
        let top = profile.last().unwrap().1;
        positions.push([0.0, 0.0, top]);
        let (m32, centre) = (m as u32, (positions.len() - 1) as u32);
        let mut triangles = Vec::new();
        for ring in 0..profile.len() as u32 - 1 {
            for i in 0..m32 {
                let (a, b) = (ring * m32 + i, ring * m32 + (i + 1) % m32);
                triangles.push([a, b, b + m32]);
                triangles.push([a, b + m32, a + m32]);
            }
        }
        let last = (profile.len() as u32 - 1) * m32;
        for i in 0..m32 {
            triangles.push([last + i, last + (i + 1) % m32, centre]);
        }
        let mesh = Mesh {
            positions,
            triangles,
        };
        let all: Vec<u32> = (0..mesh.n_faces() as u32).collect();
        let polygon = |r: f64| {
            let t = 2.0 * std::f64::consts::PI / m as f64;
            (
                0.5 * m as f64 * r * r * t.sin(),
                2.0 * m as f64 * r * (0.5 * t).sin(),
            )
        };
        let shape = FeatureShape {
            triangles: &all,
            n: [0.0, 0.0, 1.0],
            d0: 0.0,
            sign: 1.0,
            height: top,
            rim: polygon(profile[0].0),
            cap: Some(polygon(profile.last().unwrap().0)),
            through: false,
            noise: 0.0,
        };
        walls(&mesh, &shape).expect("sections").blends
    }

    /// An r 8 boss 10 high: a base blend of size `sb` in `kb` facet rows (fillet or chamfer),
    /// wall rings every 1, a top blend of size `st` in `kt` rows; the blends `walls` reads.
    fn boss_blends(base: (bool, f64, usize), top: (bool, f64, usize)) -> Vec<Blend> {
        let quarter = std::f64::consts::FRAC_PI_2;
        // Points across a blend of size s from its outer end (u = 0) to the wall (u = 1), as
        // (offset out of the wall, distance from the outer end).
        let across = |fillet: bool, s: f64, k: usize| -> Vec<(f64, f64)> {
            (0..=k)
                .map(|i| {
                    let u = i as f64 / k as f64;
                    if fillet {
                        let a = u * quarter;
                        (s * (1.0 - a.sin()), s * (1.0 - a.cos()))
                    } else {
                        (s * (1.0 - u), s * u)
                    }
                })
                .collect()
        };
        let mut profile: Vec<(f64, f64)> = across(base.0, base.1, base.2)
            .into_iter()
            .map(|(o, y)| (8.0 + o, y))
            .collect();
        let mut z = base.1.ceil();
        while z < 10.0 - top.1 - 0.5 {
            profile.push((8.0, z));
            z += 1.0;
        }
        let mut t = across(top.0, top.1, top.2);
        t.reverse();
        profile.extend(t.into_iter().map(|(o, y)| (8.0 - o, 10.0 - y)));
        revolved_blends(&profile, 96)
    }

    fn kinds(blends: &[Blend]) -> Vec<(BlendEdge, BlendKind)> {
        blends.iter().map(|b| (b.edge, b.kind)).collect()
    }

    #[test]
    fn resolved_blends_are_told_apart_by_the_lean_of_their_facets() {
        use BlendEdge::{Base, Top};
        use BlendKind::{Chamfer, Fillet};
        // Base fillet r 2 in 6 rows, top chamfer 1.5 in 3 rows; then the other way round.
        let b = boss_blends((true, 2.0, 6), (false, 1.5, 3));
        assert_eq!(kinds(&b), [(Base, Fillet), (Top, Chamfer)], "{b:?}");
        for x in &b {
            let want = if x.edge == Base { 2.0 } else { 1.5 };
            assert!((x.size - want).abs() < 0.05 * want, "{x:?}");
        }
        let b = boss_blends((false, 2.0, 4), (true, 1.5, 6));
        assert_eq!(kinds(&b), [(Base, Chamfer), (Top, Fillet)], "{b:?}");
        // Two rows on an r 1 fillet, the inner row near the wall (as a 2 mm mesher puts it):
        // its sections between rows read a chamfer, its facets lean at 37 and 82 degrees.
        let b = boss_blends((true, 1.0, 2), (false, 1.0, 2));
        assert_eq!(kinds(&b), [(Base, Fillet), (Top, Chamfer)], "{b:?}");
    }

    #[test]
    fn a_blend_one_facet_row_spans_reads_by_its_edge() {
        use BlendEdge::{Base, Top};
        use BlendKind::{Chamfer, Fillet};
        // One row of facets is the same bevel for a fillet and a chamfer: the concave base
        // reads as a fillet, the convex top as a chamfer, whatever was designed.
        for (fb, ft) in [(true, true), (false, false), (true, false), (false, true)] {
            let b = boss_blends((fb, 1.0, 1), (ft, 1.0, 1));
            assert_eq!(
                kinds(&b),
                [(Base, Fillet), (Top, Chamfer)],
                "{fb} {ft}: {b:?}"
            );
        }
    }
}
