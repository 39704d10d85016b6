//! Classification and measures of a feature's profile: a closed polygon in its host plane.
//!
//! Rules, in order (angles are the turning angles at the polygon's vertices, after dropping
//! segments shorter than a quarter of the median; a *corner* is a vertex turning by more than
//! 40 degrees or a short run of smaller turns adding up to more):
//! - no vertex turning 40 degrees or more, and the vertices fit a circle to 2% of its radius
//!   in the mean and 6% at worst: `circle` (`radius`), area `pi r^2` (exact for the inscribed
//!   polygon of a tessellation, whose vertices lie on the circle, unlike the polygon's own area);
//! - convex, no vertex turning 60 degrees or more, and the area of the obround of the
//!   minimum-area rectangle's width and length to 3%: `slot` (`width`, `length`, `angle_deg`);
//! - four corners of 90 +- 20 degrees filling their minimum-area rectangle to 97%: `rectangle`
//!   (`width <= length`, `angle_deg` of the long side from the plane's `u` axis, in [0, 180));
//! - six corners of 60 +- 20 degrees, convex: `hexagon` (`side`, `across_flats`,
//!   `across_corners`);
//! - six corners, five of +90 and one of -90 degrees: `L` (`width`, `length`, `angle_deg` of its
//!   bounding rectangle);
//! - otherwise `polygon` with its `sides` when it has 3 corners or more, else `other`.
//!
//! "Convex" tolerates inward turns of up to 20 degrees (vertex noise). Measured on the fixtures:
//! these tolerances take the noisy variant's profile accuracy from 87% to 95% with no loss on
//! the others (100% on uniform 2 mm, raw, OpenSCAD and uniform 1 mm).

use std::collections::BTreeMap;
use std::f64::consts::PI;

/// A classified profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The report's shape name.
    pub shape: &'static str,
    /// Area, in squared mesh units.
    pub area: f64,
    /// The shape's measures, in mesh units and degrees.
    pub dimensions: BTreeMap<String, f64>,
    /// Area centroid of the polygon, in plane coordinates.
    pub centroid: [f64; 2],
}

/// Signed area (positive counter-clockwise) and area centroid of a closed polygon.
pub fn area_centroid(p: &[[f64; 2]]) -> (f64, [f64; 2]) {
    let n = p.len();
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    // Relative to the first vertex, for precision far from the origin.
    let o = p[0];
    for i in 0..n {
        let (x0, y0) = (p[i][0] - o[0], p[i][1] - o[1]);
        let j = (i + 1) % n;
        let (x1, y1) = (p[j][0] - o[0], p[j][1] - o[1]);
        let c = x0 * y1 - x1 * y0;
        a += c;
        cx += (x0 + x1) * c;
        cy += (y0 + y1) * c;
    }
    a *= 0.5;
    if a.abs() < 1e-300 {
        return (0.0, o);
    }
    (a, [o[0] + cx / (6.0 * a), o[1] + cy / (6.0 * a)])
}

/// Least-squares (Kasa) circle through `p`: centre and radius.
pub fn fit_circle(p: &[[f64; 2]]) -> Option<([f64; 2], f64)> {
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q[0]).sum::<f64>() / n,
        p.iter().map(|q| q[1]).sum::<f64>() / n,
    );
    // Solve for centre (a, b) in centred coordinates: [Suu Suv; Suv Svv] [a b] = 1/2 [Suuu+Suvv; Svvv+Svuu].
    let (mut suu, mut suv, mut svv, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for q in p {
        let (u, v) = (q[0] - mx, q[1] - my);
        suu += u * u;
        suv += u * v;
        svv += v * v;
        r1 += 0.5 * u * (u * u + v * v);
        r2 += 0.5 * v * (u * u + v * v);
    }
    let det = suu * svv - suv * suv;
    if det.abs() < 1e-300 {
        return None;
    }
    let a = (r1 * svv - r2 * suv) / det;
    let b = (suu * r2 - suv * r1) / det;
    let r = (a * a + b * b + (suu + svv) / n).sqrt();
    Some(([a + mx, b + my], r))
}

/// Convex hull (counter-clockwise, Andrew's monotone chain).
pub fn convex_hull(p: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = p.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Minimum-area enclosing rectangle: (width, length, angle of the long side in degrees in
/// [0, 180)).
pub fn min_rectangle(p: &[[f64; 2]]) -> (f64, f64, f64) {
    let h = convex_hull(p);
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for i in 0..h.len() {
        let j = (i + 1) % h.len();
        let (dx, dy) = (h[j][0] - h[i][0], h[j][1] - h[i][1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            continue;
        }
        let (ux, uy) = (dx / len, dy / len);
        let (mut a0, mut a1, mut b0, mut b1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for q in &h {
            let a = q[0] * ux + q[1] * uy;
            let b = -q[0] * uy + q[1] * ux;
            a0 = a0.min(a);
            a1 = a1.max(a);
            b0 = b0.min(b);
            b1 = b1.max(b);
        }
        let (ea, eb) = (a1 - a0, b1 - b0);
        if ea * eb < best.0 - 1e-12 * ea * eb {
            let ang = uy.atan2(ux);
            best = (ea * eb, ea, eb, ang);
        }
    }
    let (_, ea, eb, ang) = best;
    let (w, l, mut angle) = if ea >= eb {
        (eb, ea, ang)
    } else {
        (ea, eb, ang + PI / 2.0)
    };
    angle = angle.to_degrees().rem_euclid(180.0);
    if angle > 180.0 - 1e-6 {
        angle = 0.0;
    }
    (w, l, angle)
}

/// RMS and largest distance of the vertices `p` to the obround (a slot's outline) of width `w`
/// and length `l` whose long side runs at `angle_deg`, centred on the vertices' extent along
/// and across it (their minimum rectangle's centre).
fn obround_deviation(p: &[[f64; 2]], w: f64, l: f64, angle_deg: f64) -> (f64, f64) {
    let (ux, uy) = (angle_deg.to_radians().cos(), angle_deg.to_radians().sin());
    let along = |q: &[f64; 2]| q[0] * ux + q[1] * uy;
    let across = |q: &[f64; 2]| -q[0] * uy + q[1] * ux;
    let span = |f: &dyn Fn(&[f64; 2]) -> f64| {
        let (lo, hi) = p
            .iter()
            .map(f)
            .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)));
        0.5 * (lo + hi)
    };
    let (ca, cb) = (span(&along), span(&across));
    let half = 0.5 * (l - w).max(0.0);
    let devs: Vec<f64> = p
        .iter()
        .map(|q| {
            let a = (along(q) - ca).clamp(-half, half);
            let (da, db) = (along(q) - ca - a, across(q) - cb);
            ((da * da + db * db).sqrt() - 0.5 * w).abs()
        })
        .collect();
    let rms = (devs.iter().map(|d| d * d).sum::<f64>() / devs.len().max(1) as f64).sqrt();
    (rms, devs.iter().cloned().fold(0.0, f64::max))
}

/// Turning angles (radians, positive left) at each vertex of a counter-clockwise polygon,
/// after dropping vertices closer than `1e-9` of the perimeter to their predecessor.
pub(super) fn turning(p: &[[f64; 2]]) -> Vec<f64> {
    let n = p.len();
    (0..n)
        .map(|i| {
            let a = p[(i + n - 1) % n];
            let b = p[i];
            let c = p[(i + 1) % n];
            let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
            let (vx, vy) = (c[0] - b[0], c[1] - b[1]);
            (ux * vy - uy * vx).atan2(ux * vx + uy * vy)
        })
        .collect()
}

/// The corners of a polygon, as their total turns. A bend is a group of vertices turning by
/// more than 10 degrees the same way, each within [`BEND_GAP`] of the perimeter of the previous
/// one; it is a corner when it turns by more than 40 degrees in all (the small turns between
/// its vertices included) within a span shorter than 15% of the perimeter.
///
/// Why gaps and not runs of consecutive vertices: on a scan a 90-degree corner rounded by the
/// reconstruction (0.4 mm, 0.85 mm cells) turns over four to six vertices, 10 to 35 degrees
/// each with a few degrees between them, and no run of consecutive vertices reached 40 (a
/// rectangle read as a polygon of 2 to 6 sides). A hexagon's corners lie 17% of the perimeter
/// apart, a coarse 8-segment circle's 12%, a 13-segment one's 8% (each of its turns, 28
/// degrees, stays under the corner angle).
fn corners(p: &[[f64; 2]], turns: &[f64]) -> Vec<f64> {
    let n = p.len();
    let seg = |i: usize| {
        let (a, b) = (p[i], p[(i + 1) % n]);
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    };
    let perimeter: f64 = (0..n).map(seg).sum();
    if n < 3 || perimeter <= 0.0 {
        return Vec::new();
    }
    let mut at = vec![0.0; n];
    for i in 1..n {
        at[i] = at[i - 1] + seg(i - 1);
    }
    // Arc length from vertex a forward to vertex b.
    let dist = |a: usize, b: usize| (at[b] - at[a]).rem_euclid(perimeter);
    let small = 10f64.to_radians();
    let corner = 40f64.to_radians();
    let gap = BEND_GAP * perimeter;
    let sig: Vec<usize> = (0..n).filter(|&i| turns[i].abs() > small).collect();
    let m = sig.len();
    if m == 0 {
        return Vec::new();
    }
    // Start at a vertex that begins a bend (its predecessor far or turning the other way), so
    // no bend wraps around the start; none means every vertex bends with its neighbours.
    let begins = |k: usize| {
        let (prev, cur) = (sig[(k + m - 1) % m], sig[k]);
        m == 1 || dist(prev, cur) >= gap || turns[prev].signum() != turns[cur].signum()
    };
    let Some(start) = (0..m).find(|&k| begins(k)) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut k = 0;
    while k < m {
        let first = sig[(start + k) % m];
        let sign = turns[first].signum();
        let mut last = first;
        let mut j = k + 1;
        while j < m {
            let cur = sig[(start + j) % m];
            if turns[cur].signum() != sign || dist(last, cur) >= gap {
                break;
            }
            last = cur;
            j += 1;
        }
        // The bend's shoulders: the lesser turns of the same sign just before and after it
        // (a 90-degree corner of radius 6 on a 2 mm mesh turns 9, 18, 18, 18, 18, 9).
        let shoulder = |i: usize| turns[i].signum() == sign && turns[i].abs() > 2f64.to_radians();
        // Only the vertex right before and right after, and only within the bend gap.
        let (core_first, core_last) = (first, last);
        let (mut first, mut last) = (first, last);
        let before = (first + n - 1) % n;
        if before != last && shoulder(before) && dist(before, core_first) < gap {
            first = before;
        }
        let after = (last + 1) % n;
        if after != first && shoulder(after) && dist(core_last, after) < gap {
            last = after;
        }
        let span = dist(first, last);
        let mut total = 0.0;
        let mut i = first;
        loop {
            total += turns[i];
            if i == last {
                break;
            }
            i = (i + 1) % n;
        }
        if total.abs() > corner && span < 0.15 * perimeter {
            out.push(total);
        }
        k = j;
    }
    out
}

/// Vertices of one bend lie closer than this fraction of the perimeter (see [`corners`]).
const BEND_GAP: f64 = 0.04;

/// An outline whose corners (see [`corners`]) turn by more than this fraction of 360 degrees
/// is a polygon, whatever its vertices fit (see [`classify`]).
const CORNER_SHARE: f64 = 0.85;

/// The median length of the closed polygon's segments.
fn median_segment(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    let mut lens: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
        })
        .collect();
    if lens.is_empty() {
        return 0.0;
    }
    lens.sort_by(f64::total_cmp);
    lens[n / 2]
}

/// The polygon without the vertices that end a segment shorter than a quarter of the median
/// segment: on a noisy scan such a segment's direction is mostly noise, and its turn would read
/// as a corner.
fn drop_short_segments(p: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let n = p.len();
    if n < 8 {
        return p.to_vec();
    }
    let len = |i: usize| {
        let (a, b) = (p[i], p[(i + 1) % n]);
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    };
    let mut lens: Vec<f64> = (0..n).map(len).collect();
    lens.sort_by(f64::total_cmp);
    let cut = 0.25 * lens[n / 2];
    let mut out = vec![p[0]];
    for &q in &p[1..] {
        let last = *out.last().unwrap();
        if ((q[0] - last[0]).powi(2) + (q[1] - last[1]).powi(2)).sqrt() >= cut {
            out.push(q);
        }
    }
    out
}

/// Classifies and measures the closed polygon `p` (plane coordinates, either orientation).
pub fn classify(p: &[[f64; 2]]) -> Profile {
    let mut p = drop_short_segments(p);
    let (signed, centroid) = area_centroid(&p);
    if signed < 0.0 {
        p.reverse();
    }
    let area = signed.abs();
    let mut dims = BTreeMap::new();
    let n = p.len();
    let turns = turning(&p);
    // Noise on the rim tilts single segments: tolerate small inward turns as convex.
    let convex = turns.iter().all(|&t| t > -20f64.to_radians());
    let (w, l, angle) = min_rectangle(&p);
    let sharp = corners(&p, &turns);
    // The sharpest single turn: a tessellated circle turns by at most 29 degrees a vertex
    // (0.5 rad angular deflection), an octagon by 45, a rectangle by 90.
    let max_turn = turns
        .iter()
        .fold(0.0f64, |m, t| m.max(t.abs()))
        .to_degrees();
    let out = |shape, area, dims| Profile {
        shape,
        area,
        dimensions: dims,
        centroid,
    };
    // Whether the outline's turning is held by its corners: a polygon with rounded corners
    // turns (nearly) all of its 360 degrees there and runs straight between them. Such an
    // outline is not a circle even when its vertices fit one: a scan's section of a hexagon
    // boss (circumradius 9) has 18 vertices, three at each rounded corner and none along the
    // flats, and they fit a circle to 1.3% RMS. A circle's turning is spread along it: where
    // noise groups its turns into a few bends, those held 50% of the 360 degrees on the scans.
    let corner_turn: f64 = sharp.iter().sum::<f64>().abs();
    let turning_at_corners = sharp.len() >= 3 && corner_turn > CORNER_SHARE * 2.0 * PI;
    // A circle: the vertices fit one to 2% of its radius in the mean and 6% at worst
    // (inscribed polygons fit exactly; the slack is for vertex noise of 0.05 mm on a 4 mm hole).
    if n >= 8 && max_turn < 40.0 && !turning_at_corners {
        if let Some((c, r)) = fit_circle(&p) {
            let devs: Vec<f64> = p
                .iter()
                .map(|q| (((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2)).sqrt() - r).abs())
                .collect();
            let rms = (devs.iter().map(|d| d * d).sum::<f64>() / devs.len() as f64).sqrt();
            let worst = devs.iter().cloned().fold(0.0, f64::max);
            if rms < 0.02 * r && worst < 0.06 * r {
                dims.insert("radius".into(), r);
                return Profile {
                    shape: "circle",
                    area: PI * r * r,
                    dimensions: dims,
                    centroid: c,
                };
            }
        }
    }
    // A slot: convex, no vertex turning by 60 degrees or more, with the area of the obround of its
    // minimum-area rectangle, or its vertices on that obround (RMS under 4% of its radius, none
    // past 10%), as the circle's are on their circle: a section's vertices lie on the surface
    // while its chords cut the round ends short, and the noisy keyways' sections (2 mm mesh, ends
    // of r 3) held 3.6% and 4.0% less area than their obrounds, their vertices 2.1% RMS off them.
    //
    // Where the ends are small against the mesh, a section's points on the diagonal edges lie
    // on chords up to a chord's sagitta inside the surface (the outline's median segment is the
    // chord): an r 2.2 end cut by 1.8 mm chords lies up to 0.2 mm, 9% of r, inside its circle,
    // which with 0.05 mm of noise passed 10%. The sagitta is added to both bounds.
    let obround = w * l - w * w * (1.0 - PI / 4.0);
    let on_obround = || {
        let (rms, worst) = obround_deviation(&p, w, l, angle);
        let r = 0.5 * w;
        let sag = r - (r * r - (0.5 * median_segment(&p)).powi(2)).max(0.0).sqrt();
        rms < 0.04 * r + 0.5 * sag && worst < 0.1 * r + sag
    };
    if n >= 8
        && convex
        && max_turn < 60.0
        && w < 0.95 * l
        && ((area - obround).abs() < 0.03 * obround || on_obround())
    {
        dims.insert("width".into(), w);
        dims.insert("length".into(), l);
        dims.insert("angle_deg".into(), angle);
        return out("slot", obround, dims);
    }
    if sharp.is_empty() {
        return out("other", area, dims);
    }
    let near = |t: f64, deg: f64| (t.to_degrees() - deg).abs() < 15.0;
    // Filling its minimum rectangle: to 97% of its area, or short of it by a band along the
    // sides no wider than 1.5% of the short side. Noise pushes a few vertices out of each side
    // and the minimum rectangle holds them, so its shortfall is a band of the noise's width
    // whatever the size, not a share of the area: a 4.3 x 6.7 noisy pocket (sigma 0.05 mm)
    // filled 96.2% of its rectangle, a band of 0.051 mm (1.2% of 4.3).
    let fills_rectangle =
        area > 0.97 * w * l || (w * l - area) / (2.0 * (w + l)) < 0.015 * w.min(l);
    if sharp.len() == 4 && convex && sharp.iter().all(|&t| near(t, 90.0)) && fills_rectangle {
        dims.insert("width".into(), w);
        dims.insert("length".into(), l);
        dims.insert("angle_deg".into(), angle);
        return out("rectangle", area, dims);
    }
    // A regular hexagon's measures: 3/4 of its minimum rectangle (sqrt(3) s by 2 s), whose
    // sides are in the ratio sqrt(3)/2. Where they hold, a corner may turn 25 degrees off 60:
    // a noisy 2 mm mesh's hexagon boss turned 57 to 75 at its six corners (its area 0.748 of
    // the rectangle's, sides 0.873).
    let regular_hexagon =
        (area / (w * l) - 0.75).abs() < 0.03 && (w / l - 3f64.sqrt() / 2.0).abs() < 0.03;
    let hexagon_corner =
        |t: f64| near(t, 60.0) || regular_hexagon && (t.to_degrees() - 60.0).abs() < 25.0;
    if sharp.len() == 6 && convex && sharp.iter().all(|&t| hexagon_corner(t)) {
        // Regular hexagon: area = 3 sqrt(3) / 2 s^2.
        let s = (2.0 * area / (3.0 * 3f64.sqrt())).sqrt();
        dims.insert("side".into(), s);
        dims.insert("across_flats".into(), 3f64.sqrt() * s);
        dims.insert("across_corners".into(), 2.0 * s);
        return out("hexagon", area, dims);
    }
    if sharp.len() == 6
        && sharp.iter().filter(|&&t| near(t, 90.0)).count() == 5
        && sharp.iter().filter(|&&t| near(t, -90.0)).count() == 1
    {
        dims.insert("width".into(), w);
        dims.insert("length".into(), l);
        dims.insert("angle_deg".into(), angle);
        return out("L", area, dims);
    }
    // A polygon has at least 3 corners: one or two sharp turns are a rounded outline with
    // a kink (a scanned pocket's rounded rectangle, a noisy rim), not a 2-gon.
    if sharp.len() >= 3 {
        dims.insert("sides".into(), sharp.len() as f64);
        return out("polygon", area, dims);
    }
    out("other", area, dims)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The corners of a 20 x 15 L with arms 6 wide, counter-clockwise.
    pub(crate) const L_PROFILE: [[f64; 2]; 6] = [
        [0.0, 0.0],
        [20.0, 0.0],
        [20.0, 6.0],
        [6.0, 6.0],
        [6.0, 15.0],
        [0.0, 15.0],
    ];

    fn resample(corners: &[[f64; 2]], step: f64) -> Vec<[f64; 2]> {
        let mut out = Vec::new();
        for i in 0..corners.len() {
            let a = corners[i];
            let b = corners[(i + 1) % corners.len()];
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let k = (len / step).ceil().max(1.0) as usize;
            for j in 0..k {
                let t = j as f64 / k as f64;
                out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        out
    }

    fn rotate(p: &[[f64; 2]], deg: f64, shift: [f64; 2]) -> Vec<[f64; 2]> {
        let (s, c) = deg.to_radians().sin_cos();
        p.iter()
            .map(|q| {
                [
                    c * q[0] - s * q[1] + shift[0],
                    s * q[0] + c * q[1] + shift[1],
                ]
            })
            .collect()
    }

    #[test]
    fn circle_from_a_coarse_and_a_fine_tessellation() {
        for n in [13, 40] {
            let p: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let a = 2.0 * PI * i as f64 / n as f64;
                    [20.0 + 8.0 * a.cos(), -5.0 + 8.0 * a.sin()]
                })
                .collect();
            let pr = classify(&p);
            assert_eq!(pr.shape, "circle");
            assert!((pr.dimensions["radius"] - 8.0).abs() < 1e-9);
            assert!((pr.area - PI * 64.0).abs() < 1e-6);
        }
    }

    #[test]
    fn rotated_rectangle_with_sides_sampled_at_2mm() {
        let rect = [[0.0, 0.0], [30.0, 0.0], [30.0, 12.0], [0.0, 12.0]];
        let p = rotate(&resample(&rect, 2.0), 30.0, [5.0, 7.0]);
        let pr = classify(&p);
        assert_eq!(pr.shape, "rectangle");
        assert!((pr.dimensions["width"] - 12.0).abs() < 1e-9);
        assert!((pr.dimensions["length"] - 30.0).abs() < 1e-9);
        assert!((pr.dimensions["angle_deg"] - 30.0).abs() < 1e-9);
        assert!((pr.area - 360.0).abs() < 1e-9);
    }

    /// A 26 x 16 rectangle whose corners a scan's reconstruction rounded (radius 0.4, each
    /// corner's arc sampled at 5 points with a wobble of 0.02), sides sampled every 0.85: a
    /// rectangle of those sides, not a polygon.
    #[test]
    fn a_rectangle_with_rounded_wobbly_corners_is_a_rectangle() {
        let (w, h, r) = (26.0, 16.0, 0.4);
        let centres = [[w - r, r], [w - r, h - r], [r, h - r], [r, r]];
        let mut p: Vec<[f64; 2]> = Vec::new();
        for (k, c) in centres.iter().enumerate() {
            let a0 = -PI / 2.0 + k as f64 * PI / 2.0;
            for j in 0..5 {
                let a = a0 + (j as f64 / 4.0) * PI / 2.0;
                let wobble = if j % 2 == 0 { 0.02 } else { -0.02 };
                p.push([c[0] + (r + wobble) * a.cos(), c[1] + (r + wobble) * a.sin()]);
            }
            // The straight side to the next corner.
            let next = centres[(k + 1) % 4];
            let a1 = a0 + PI / 2.0;
            let (s, e) = (
                [c[0] + r * a1.cos(), c[1] + r * a1.sin()],
                [next[0] + r * a1.cos(), next[1] + r * a1.sin()],
            );
            let len = ((e[0] - s[0]).powi(2) + (e[1] - s[1]).powi(2)).sqrt();
            let m = (len / 0.85).ceil() as usize;
            for i in 1..m {
                let t = i as f64 / m as f64;
                p.push([s[0] + t * (e[0] - s[0]), s[1] + t * (e[1] - s[1])]);
            }
        }
        let pr = classify(&p);
        assert_eq!(pr.shape, "rectangle", "{:?}", pr.dimensions);
        assert!((pr.dimensions["length"] - w).abs() < 0.05);
        assert!((pr.dimensions["width"] - h).abs() < 0.05);
    }

    /// A hexagon (circumradius 9) whose corners a scan rounded (radius 1), sampled the way
    /// the scan's mid-height section samples it: three vertices on each corner's arc and none
    /// along the flats. The vertices fit a circle to 1.5% RMS, but the turning is all at six
    /// 60-degree corners: a hexagon, as is a regular octagon (eight 45-degree corners) sampled
    /// the same way; a 24-gon circle with a wobble of 2% stays a circle.
    #[test]
    fn rounded_polygons_sampled_at_their_corners_are_not_circles() {
        let rounded = |sides: usize, circumradius: f64, r: f64| -> Vec<[f64; 2]> {
            let half = PI / sides as f64; // half the exterior turn at a corner
            // The corner arc's centre lies r / cos(half) inside the polygon's corner.
            let centre_at = circumradius - r / half.cos();
            let mut p = Vec::new();
            for k in 0..sides {
                let a = 2.0 * PI * k as f64 / sides as f64;
                let c = [centre_at * a.cos(), centre_at * a.sin()];
                for j in [-1.0, 0.0, 1.0] {
                    let b = a + j * half;
                    p.push([c[0] + r * b.cos(), c[1] + r * b.sin()]);
                }
            }
            p
        };
        let hex = classify(&rounded(6, 9.0, 1.0));
        assert_eq!(hex.shape, "hexagon", "{:?}", hex.dimensions);
        let oct = classify(&rounded(8, 6.0, 0.8));
        assert_eq!(oct.shape, "polygon", "{:?}", oct.dimensions);
        assert_eq!(oct.dimensions["sides"], 8.0);
        let circle: Vec<[f64; 2]> = (0..24)
            .map(|i| {
                let a = 2.0 * PI * i as f64 / 24.0;
                let r = 5.0 * (1.0 + if i % 3 == 0 { 0.02 } else { -0.01 });
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        assert_eq!(classify(&circle).shape, "circle");
    }

    /// A regular hexagon (circumradius 10) with its sides sampled every 1.0 and a kink of
    /// noise next to one corner (the sample after it pushed 0.3 outward): that corner's bend
    /// turns more than 15 degrees off 60, as on the noisy hexagon boss, but the outline's
    /// measures are a regular hexagon's, so it is one.
    #[test]
    fn a_noisy_regular_hexagon_is_a_hexagon() {
        let corner = |k: usize| {
            let a = PI / 3.0 * k as f64;
            [10.0 * a.cos(), 10.0 * a.sin()]
        };
        let mut p = Vec::new();
        for k in 0..6 {
            let (a, b) = (corner(k), corner(k + 1));
            for i in 0..10 {
                let t = i as f64 / 10.0;
                let mut q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                if k == 0 && i == 1 {
                    // Outward: the side's right-hand normal (counter-clockwise outline).
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let len = (dx * dx + dy * dy).sqrt();
                    q = [q[0] + 0.3 * dy / len, q[1] - 0.3 * dx / len];
                }
                p.push(q);
            }
        }
        let turns = turning(&p);
        let sharp = corners(&p, &turns);
        assert_eq!(sharp.len(), 6, "{sharp:?}");
        assert!(
            sharp.iter().any(|t| (t.to_degrees() - 60.0).abs() > 15.0),
            "every corner within 15 degrees of 60: {:?}",
            sharp.iter().map(|t| t.to_degrees()).collect::<Vec<_>>()
        );
        let (w, l, _) = min_rectangle(&p);
        let (area, _) = area_centroid(&p);
        assert_eq!(
            classify(&p).shape,
            "hexagon",
            "{:?} area/wl {} w/l {}",
            sharp.iter().map(|t| t.to_degrees()).collect::<Vec<_>>(),
            area / (w * l),
            w / l
        );
    }

    /// A slot 6 wide and 22 long as a noisy 2 mm section samples it: each round end by 5
    /// chords (36 degrees, vertices on the arc), the sides every 2 mm, every vertex 0.08 off
    /// the outline (alternating in and out). The chords and the noise leave it more than 3%
    /// short of the obround's area, but its vertices lie on the obround: a slot.
    /// A 4.4 x 15.6 slot whose r 2.2 ends are cut by four chords each, about as long as the
    /// mesh's edges (1.7 mm, as a 2 mm mesh's section of a small slot), sides sampled every
    /// 1.87, vertices up to 0.1 mm off (noise of sigma 0.05). Its vertices lie 4.7% of r RMS off
    /// its obround (the minimum rectangle holds the noise), past the 4% a finely cut end gets.
    #[test]
    fn a_small_slot_cut_by_coarse_chords_is_a_slot() {
        let (r, half) = (2.2, 5.6);
        let mut p: Vec<[f64; 2]> = Vec::new();
        for (c, a0) in [(half, -PI / 2.0), (-half, PI / 2.0)] {
            for k in 0..4 {
                let a = a0 + PI * k as f64 / 4.0;
                p.push([c + r * a.cos(), r * a.sin()]);
            }
            let y = if c > 0.0 { r } else { -r };
            let mut x = c;
            while (x - c).abs() < 2.0 * half - 1e-9 {
                p.push([x, y]);
                x -= 2.0 * half / 6.0 * c.signum();
            }
        }
        for (i, q) in p.iter_mut().enumerate() {
            let e = [0.1, -0.08, 0.02, -0.06, 0.05, -0.04][i % 6];
            let d = (q[0].clamp(-half, half) - q[0], -q[1]);
            let len = (d.0 * d.0 + d.1 * d.1).sqrt();
            q[0] -= e * d.0 / len;
            q[1] -= e * d.1 / len;
        }
        let (area, _) = area_centroid(&p);
        let (w, l, angle) = min_rectangle(&p);
        let obround = w * l - w * w * (1.0 - PI / 4.0);
        assert!(area.abs() < 0.97 * obround, "{} of {obround}", area.abs());
        let (rms, _) = obround_deviation(&p, w, l, angle);
        assert!(rms > 0.04 * 0.5 * w, "{rms}");
        let pr = classify(&p);
        assert_eq!(pr.shape, "slot", "{:?}", pr.dimensions);
        assert!(
            (pr.dimensions["width"] - 4.4).abs() < 0.2,
            "{:?}",
            pr.dimensions
        );
        assert!(
            (pr.dimensions["length"] - 15.6).abs() < 0.2,
            "{:?}",
            pr.dimensions
        );
    }

    /// A 4.3 x 6.7 rectangle sampled every 1.7 mm, its vertices 0.05 mm off its sides (out and
    /// in): it fills 96% of its minimum rectangle, short by a band of the noise's width.
    #[test]
    fn a_small_noisy_rectangle_is_a_rectangle() {
        let corners = [[0.0, 0.0], [6.7, 0.0], [6.7, 4.3], [0.0, 4.3]];
        let mut p = Vec::new();
        let mut k = 0;
        for i in 0..4 {
            let (a, b): ([f64; 2], [f64; 2]) = (corners[i], corners[(i + 1) % 4]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let m = (len / 1.7).ceil() as usize;
            let (nx, ny) = ((b[1] - a[1]) / len, -(b[0] - a[0]) / len);
            for j in 0..m {
                let t = j as f64 / m as f64;
                let e = [0.05, -0.05, 0.02, -0.04, 0.05, -0.03][k % 6];
                k += 1;
                p.push([
                    a[0] + t * (b[0] - a[0]) + e * nx,
                    a[1] + t * (b[1] - a[1]) + e * ny,
                ]);
            }
        }
        let (area, _) = area_centroid(&p);
        let (w, l, _) = min_rectangle(&p);
        assert!(area.abs() < 0.97 * w * l, "{} of {}", area.abs(), w * l);
        let pr = classify(&p);
        assert_eq!(pr.shape, "rectangle", "{:?}", pr.dimensions);
        assert!(
            (pr.dimensions["width"] - 4.3).abs() < 0.15,
            "{:?}",
            pr.dimensions
        );
    }

    #[test]
    fn a_coarse_noisy_slot_is_a_slot() {
        let (r, half) = (3.0, 8.0);
        let mut p: Vec<[f64; 2]> = Vec::new();
        for (c, a0) in [(half, -PI / 2.0), (-half, PI / 2.0)] {
            for k in 0..5 {
                let a = a0 + PI * k as f64 / 5.0;
                p.push([c + r * a.cos(), r * a.sin()]);
            }
            // The straight side from this end to the other, every 2 mm.
            let y = if c > 0.0 { r } else { -r };
            let mut x = c;
            while (x - c).abs() < 2.0 * half - 1e-9 {
                p.push([x, y]);
                x -= 2.0 * c.signum();
            }
        }
        for (i, q) in p.iter_mut().enumerate() {
            let e = if i % 2 == 0 { 0.08 } else { -0.08 };
            let d = (q[0].clamp(-half, half) - q[0], -q[1]);
            let len = (d.0 * d.0 + d.1 * d.1).sqrt();
            q[0] -= e * d.0 / len;
            q[1] -= e * d.1 / len;
        }
        let (area, _) = area_centroid(&p);
        let (w, l, _) = min_rectangle(&p);
        let obround = w * l - w * w * (1.0 - PI / 4.0);
        assert!(area.abs() < 0.97 * obround, "{} of {obround}", area.abs());
        let pr = classify(&p);
        assert_eq!(pr.shape, "slot", "{:?}", pr.dimensions);
        assert!((pr.dimensions["width"] - 6.0).abs() < 0.3);
        assert!((pr.dimensions["length"] - 22.0).abs() < 0.3);
    }

    #[test]
    fn polygons_given_by_their_corners_only() {
        let rect = rotate(
            &[[0.0, 0.0], [30.0, 0.0], [30.0, 12.0], [0.0, 12.0]],
            30.0,
            [1.0, 2.0],
        );
        let pr = classify(&rect);
        assert_eq!(pr.shape, "rectangle");
        assert!((pr.dimensions["angle_deg"] - 30.0).abs() < 1e-9);
        let hex: Vec<[f64; 2]> = (0..6)
            .map(|i| {
                [
                    5.0 * (PI / 3.0 * i as f64).cos(),
                    5.0 * (PI / 3.0 * i as f64).sin(),
                ]
            })
            .collect();
        assert_eq!(classify(&hex).shape, "hexagon");
        let pent: Vec<[f64; 2]> = (0..5)
            .map(|i| {
                [
                    5.0 * (0.4 * PI * i as f64).cos(),
                    5.0 * (0.4 * PI * i as f64).sin(),
                ]
            })
            .collect();
        let pr = classify(&pent);
        assert_eq!(pr.shape, "polygon");
        assert_eq!(pr.dimensions["sides"], 5.0);
        let l = L_PROFILE;
        assert_eq!(classify(&l).shape, "L");
    }

    #[test]
    fn hexagon_l_and_slot() {
        let hex: Vec<[f64; 2]> = (0..6)
            .map(|i| {
                let a = PI / 3.0 * i as f64;
                [6.0 * a.cos(), 6.0 * a.sin()]
            })
            .collect();
        let pr = classify(&resample(&hex, 1.5));
        assert_eq!(pr.shape, "hexagon");
        assert!((pr.dimensions["side"] - 6.0).abs() < 1e-9);
        let l = L_PROFILE;
        let pr = classify(&resample(&l, 2.0));
        assert_eq!(pr.shape, "L");
        assert!((pr.area - (20.0 * 6.0 + 6.0 * 9.0)).abs() < 1e-9);
        // Obround: width 8, length 24 (centres 16 apart), arcs sampled every 15 degrees.
        let mut slot = Vec::new();
        for (cx, a0) in [(16.0, -PI / 2.0), (0.0, PI / 2.0)] {
            for i in 0..=12 {
                let a = a0 + PI * i as f64 / 12.0;
                slot.push([cx + 4.0 * a.cos(), 4.0 * a.sin()]);
            }
        }
        let pr = classify(&slot);
        assert_eq!(pr.shape, "slot");
        assert!((pr.dimensions["width"] - 8.0).abs() < 0.05);
        assert!((pr.dimensions["length"] - 24.0).abs() < 0.05);
    }
}
