//! Features that repeat (report-v1 `patterns`): a row of holes at one pitch, a bolt circle.
//!
//! Members share kind, class, profile shape and measures (each within [`SAME_FRACTION`]), and
//! direction. Among such a group, a *polar* pattern is three or more whose base points lie on
//! one circle about an axis along their direction, at equal angles all round; a *linear*
//! pattern is two or more on one line at equal steps. A group is read as polar first (a bolt circle of four is
//! also two rows of two). What a machinist reads as "6x M6 clearance on a 58 bolt circle".

use crate::geom::{add, cross, dot, norm, normalize, scale, sub};
use crate::report::{Feature, Pattern};

/// Members' measures (height, area, every profile dimension) agree within this fraction, and
/// their steps (pitch, angle) too: report-v1's 1%.
pub const SAME_FRACTION: f64 = 0.01;

/// A measure of a noisy mesh strays by about its noise: lengths agree within [`SAME_FRACTION`]
/// plus this many noise sigmas (the noisy PartDesign plate's three r 2.5 pockets read 1.3%
/// apart in depth at 0.05 mm noise).
pub const NOISE_SIGMAS: f64 = 3.0;

/// Two features are alike: one kind, class, shape, through-ness and direction, and measures
/// within [`SAME_FRACTION`] (lengths: plus `slack`, mesh units; areas compared by their square
/// roots, as lengths).
fn alike(a: &Feature, b: &Feature, slack: f64) -> bool {
    let near =
        |x: f64, y: f64| (x - y).abs() <= SAME_FRACTION * x.abs().max(y.abs()).max(1e-12) + slack;
    a.kind == b.kind
        && a.class == b.class
        && a.through == b.through
        && a.cross_section.shape == b.cross_section.shape
        && dot(a.direction, b.direction) > 0.9998
        && near(a.height, b.height)
        && near(a.cross_section.area.sqrt(), b.cross_section.area.sqrt())
        && a.cross_section.dimensions.len() == b.cross_section.dimensions.len()
        && a.cross_section.dimensions.iter().all(|(k, &v)| {
            match (k.as_str(), b.cross_section.dimensions.get(k)) {
                // The in-plane angle of a rotated copy differs by its step.
                ("angle_deg", Some(_)) => true,
                ("sides", Some(&w)) => v == w,
                (_, Some(&w)) => near(v, w),
                _ => false,
            }
        })
}

/// The patterns among `features` (ids as given). `scale`: the part's size (its bounding-box
/// diagonal), below 1e-6 of which two base points coincide; `noise`: the mesh's vertex noise
/// (mesh units, 0 on CAD meshes), by [`NOISE_SIGMAS`] of which measures and steps may stray.
pub fn find(features: &[Feature], scale: f64, noise: f64) -> Vec<Pattern> {
    let eps = 1e-6 * scale.max(f64::MIN_POSITIVE);
    let slack = NOISE_SIGMAS * noise;
    let mut used = vec![false; features.len()];
    let mut out = Vec::new();
    for i in 0..features.len() {
        if used[i] || features[i].class.is_none() {
            continue;
        }
        let group: Vec<usize> = (i..features.len())
            .filter(|&j| !used[j] && alike(&features[i], &features[j], slack))
            .collect();
        if group.len() < 2 {
            continue;
        }
        // The alike features are one pattern as a whole or none: three alike holes at unequal
        // steps are no pattern, nor is any pair of them.
        for &j in &group {
            used[j] = true;
        }
        let members: Vec<&Feature> = group.iter().map(|&j| &features[j]).collect();
        if let Some(p) = polar(&members, eps, slack).or_else(|| linear(&members, eps, slack)) {
            out.push(p);
        }
    }
    out
}

/// The members as a polar pattern about an axis along their direction, if they lie on one
/// circle at equal angles.
fn polar(members: &[&Feature], eps: f64, slack: f64) -> Option<Pattern> {
    if members.len() < 3 {
        return None;
    }
    let axis = normalize(members[0].direction);
    let (u, v) = crate::geom::plane_basis(axis);
    let pts: Vec<[f64; 2]> = members
        .iter()
        .map(|f| [dot(f.base_point, u), dot(f.base_point, v)])
        .collect();
    let (c, r) = super::profile::fit_circle(&pts)?;
    if !(r > eps) {
        return None;
    }
    if pts.iter().any(|p| {
        let d = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt();
        (d - r).abs() > SAME_FRACTION * r + slack
    }) {
        return None;
    }
    let mut order: Vec<(f64, usize)> = pts
        .iter()
        .enumerate()
        .map(|(k, p)| ((p[1] - c[1]).atan2(p[0] - c[0]), k))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = order.len();
    let steps: Vec<f64> = (0..n)
        .map(|k| {
            let a = order[k].0;
            let b = order[(k + 1) % n].0
                + if k + 1 == n {
                    std::f64::consts::TAU
                } else {
                    0.0
                };
            b - a
        })
        .collect();
    // Equal steps all round: a full circle. (Any three points lie on a circle, and three
    // corners of a square would read as an arc of 90-degree steps: arcs are not taken.)
    let step = std::f64::consts::TAU / n as f64;
    if steps
        .iter()
        .any(|&s| (s - step).abs() > SAME_FRACTION * step)
    {
        return None;
    }
    let level = dot(members[0].base_point, axis);
    let center = add(add(scale(u, c[0]), scale(v, c[1])), scale(axis, level));
    Some(Pattern {
        kind: "polar".into(),
        features: order.iter().map(|&(_, k)| members[k].id).collect(),
        count: n,
        pitch: None,
        angle_deg: Some(step.to_degrees()),
        center: Some(center),
        axis: Some(axis),
        radius: Some(r),
    })
}

/// The members as a linear pattern, if they lie on one line at equal steps.
fn linear(members: &[&Feature], eps: f64, slack: f64) -> Option<Pattern> {
    let first = members[0].base_point;
    let far = members
        .iter()
        .map(|f| f.base_point)
        .max_by(|a, b| norm(sub(*a, first)).total_cmp(&norm(sub(*b, first))))?;
    let span = sub(far, first);
    if !(norm(span) > eps) {
        return None;
    }
    let line = normalize(span);
    let mut along: Vec<(f64, usize)> = Vec::new();
    for (k, f) in members.iter().enumerate() {
        let w = sub(f.base_point, first);
        let t = dot(w, line);
        if norm(cross(w, line)) > SAME_FRACTION * norm(span) + slack {
            return None;
        }
        along.push((t, k));
    }
    along.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = along.len();
    let pitch = (along[n - 1].0 - along[0].0) / (n - 1) as f64;
    if !(pitch > eps)
        || along
            .windows(2)
            .any(|w| ((w[1].0 - w[0].0) - pitch).abs() > SAME_FRACTION * pitch + slack)
    {
        return None;
    }
    Some(Pattern {
        kind: "linear".into(),
        features: along.iter().map(|&(_, k)| members[k].id).collect(),
        count: n,
        pitch: Some(pitch),
        angle_deg: None,
        center: None,
        axis: Some(line),
        radius: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{CrossSection, FeatureClass, FeatureKind};

    fn hole(id: usize, p: [f64; 3], r: f64) -> Feature {
        let cs = CrossSection::of("circle", std::f64::consts::PI * r * r, &[("radius", r)]);
        let mut f = Feature::new(FeatureKind::Pocket, [0.0, 0.0, 1.0], 10.0, p, cs);
        f.id = id;
        f.through = true;
        f.class = Some(FeatureClass::Hole);
        f
    }

    #[test]
    fn a_bolt_circle_is_one_polar_pattern_and_a_row_one_linear() {
        let mut f: Vec<Feature> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 6.0 + 0.3;
                hole(k, [5.0 + 29.0 * a.cos(), -2.0 + 29.0 * a.sin(), 10.0], 3.0)
            })
            .collect();
        // A row of three smaller holes, and a lone bigger one.
        for k in 0..3 {
            f.push(hole(6 + k, [60.0 + 20.0 * k as f64, 8.0, 10.0], 2.5));
        }
        f.push(hole(9, [0.0, 0.0, 10.0], 6.0));
        let p = find(&f, 100.0, 0.0);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!((p[0].kind.as_str(), p[0].count), ("polar", 6));
        assert!((p[0].angle_deg.unwrap() - 60.0).abs() < 1e-9);
        assert!((p[0].radius.unwrap() - 29.0).abs() < 1e-9);
        let c = p[0].center.unwrap();
        assert!((c[0] - 5.0).abs() < 1e-9 && (c[1] + 2.0).abs() < 1e-9);
        assert_eq!((p[1].kind.as_str(), p[1].count), ("linear", 3));
        assert!((p[1].pitch.unwrap() - 20.0).abs() < 1e-9);
        assert_eq!(p[1].features, vec![6, 7, 8]);
    }

    #[test]
    fn unequal_steps_or_sizes_are_no_pattern() {
        let f = vec![
            hole(0, [0.0, 0.0, 0.0], 3.0),
            hole(1, [10.0, 0.0, 0.0], 3.0),
            hole(2, [25.0, 0.0, 0.0], 3.0),
        ];
        assert!(find(&f, 100.0, 0.0).is_empty());
        let g = vec![
            hole(0, [0.0, 0.0, 0.0], 3.0),
            hole(1, [10.0, 0.0, 0.0], 3.2),
        ];
        assert!(find(&g, 100.0, 0.0).is_empty());
    }
}
