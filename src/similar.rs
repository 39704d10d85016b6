//! How alike two parts are by their features: a signature of each part's recognized features
//! that does not change when the part is moved (rotated, translated), its features renumbered
//! or its surface remeshed, and a distance between two signatures in [0, 1].
//!
//! A part's signature is the list of its features, each described by what a machinist would
//! read off a drawing, none of it tied to the pose:
//!
//! - its kind and whether it goes through, its profile's shape;
//! - its measures: height, `sqrt(area)` of the profile, and the profile's dimensions sorted by
//!   value (`radius`; `width`, `length`; `sides`), the in-plane `angle_deg` left out (it is
//!   measured against the host's axes, so it turns with the part);
//! - its draft and blends (edge, kind, size);
//! - its *context*: the angles between its direction and every other feature's (folded to
//!   [0, 90] degrees when either goes through, whose direction has no sign) and its distances
//!   to every other feature's base point, each list sorted.
//!
//! The cost of pairing feature `f` of one part with feature `g` of another is 1 when their kind
//! or `through` differ, else
//!
//! ```text
//! c(f, g) = min(1, 0.5 [shape differs] + mean_k rel(m_k(f), m_k(g))
//!                  + 0.25 blends(f, g) + |draft(f) - draft(g)| / 20 deg
//!                  + 0.5 context(f, g))
//! ```
//!
//! with `rel(a, b) = min(1, |a - b| / max(|a|, |b|))` over the measures (a measure one feature
//! has and the other lacks counts 1), `blends` the share of blends that find no partner of the
//! same edge and kind (plus the relative size differences of those that do; a pair or a blend
//! left alone is one unit), and `context` the
//! mean over the sorted lists of `(min(1, |angle difference| / 90 deg) + rel(distances)) / 2`
//! (an entry with no counterpart counts 1).
//!
//! The distance between two parts is the cheapest one-to-one pairing of their features (the
//! Hungarian method), a feature left without a partner costing 1, divided by the larger count:
//!
//! ```text
//! D(A, B) = min over pairings of (sum of c(f, g) over pairs + unpaired) / max(|A|, |B|)
//! ```
//!
//! 0 for the same features in any pose and numbering, 1 for parts that share nothing (two parts
//! with no feature at all are at 0: nothing tells them apart). It compares features only: two
//! blocks of different size with the same hole are at 0.

use crate::report::{Feature, Report};

/// One feature, as the signature sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureSignature {
    /// `"protrusion"` or `"pocket"`.
    pub kind: String,
    /// Whether it goes through.
    pub through: bool,
    /// The profile's shape.
    pub shape: String,
    /// Height, `sqrt(area)`, then the profile's dimensions (all but `angle_deg`) ascending.
    pub measures: Vec<f64>,
    /// Wall taper in degrees (0 when not reported).
    pub draft_deg: f64,
    /// Blends as (edge, kind, size), sorted.
    pub blends: Vec<(String, String, f64)>,
    /// Angles in degrees to every other feature's direction, ascending.
    pub angles: Vec<f64>,
    /// Distances to every other feature's base point, ascending.
    pub distances: Vec<f64>,
}

/// A part's signature: its features, in no particular order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signature {
    /// The features.
    pub features: Vec<FeatureSignature>,
}

fn norm(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 && n.is_finite() {
        [v[0] / n, v[1] / n, v[2] / n]
    } else {
        [0.0, 0.0, 0.0]
    }
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

impl Signature {
    /// The signature of a report's features.
    pub fn from_report(report: &Report) -> Self {
        Self::from_features(&report.features)
    }

    /// The signature of a list of features.
    pub fn from_features(features: &[Feature]) -> Self {
        let dirs: Vec<[f64; 3]> = features.iter().map(|f| norm(f.direction)).collect();
        let out = features
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let mut measures = vec![f.height, f.cross_section.area.max(0.0).sqrt()];
                measures.extend(sorted(
                    f.cross_section
                        .dimensions
                        .iter()
                        .filter(|(k, _)| k.as_str() != "angle_deg")
                        .map(|(_, &v)| v)
                        .collect(),
                ));
                let mut blends: Vec<(String, String, f64)> = f
                    .blends
                    .iter()
                    .flatten()
                    .map(|b| {
                        let edge = serde_json::to_value(b.edge).ok();
                        let kind = serde_json::to_value(b.kind).ok();
                        let s = |v: Option<serde_json::Value>| {
                            v.and_then(|v| v.as_str().map(str::to_string))
                                .unwrap_or_default()
                        };
                        (s(edge), s(kind), b.size)
                    })
                    .collect();
                blends.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)).then(a.2.total_cmp(&b.2)));
                let mut angles = Vec::new();
                let mut distances = Vec::new();
                for (j, g) in features.iter().enumerate() {
                    if j == i {
                        continue;
                    }
                    let d = &dirs[i];
                    let e = &dirs[j];
                    let cos = (d[0] * e[0] + d[1] * e[1] + d[2] * e[2]).clamp(-1.0, 1.0);
                    let mut a = cos.acos().to_degrees();
                    if f.through || g.through {
                        a = a.min(180.0 - a);
                    }
                    angles.push(a);
                    let p = f.base_point;
                    let q = g.base_point;
                    distances.push(
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                            .sqrt(),
                    );
                }
                FeatureSignature {
                    kind: f.kind.as_str().to_string(),
                    through: f.through,
                    shape: f.cross_section.shape.clone(),
                    measures,
                    draft_deg: f.draft_deg.unwrap_or(0.0),
                    blends,
                    angles: sorted(angles),
                    distances: sorted(distances),
                }
            })
            .collect();
        Signature { features: out }
    }

    /// The distance to `other`, in [0, 1] (module docs).
    pub fn distance(&self, other: &Signature) -> f64 {
        let (a, b) = (&self.features, &other.features);
        let n = a.len().max(b.len());
        if n == 0 {
            return 0.0;
        }
        let mut cost = vec![vec![1.0; n]; n];
        for (i, f) in a.iter().enumerate() {
            for (j, g) in b.iter().enumerate() {
                cost[i][j] = feature_cost(f, g);
            }
        }
        let total: f64 = hungarian(&cost)
            .iter()
            .enumerate()
            .map(|(i, &j)| cost[i][j])
            .sum();
        (total / n as f64).clamp(0.0, 1.0)
    }
}

/// `min(1, |a - b| / max(|a|, |b|))`, 0 when both are 0.
fn rel(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        return 0.0;
    }
    let r = (a - b).abs() / m;
    if r.is_finite() { r.min(1.0) } else { 1.0 }
}

/// Mean of `each(x, y)` over two lists paired in order, an entry without a partner counting 1;
/// 0 for two empty lists.
fn mean_paired(x: &[f64], y: &[f64], each: impl Fn(f64, f64) -> f64) -> f64 {
    let n = x.len().max(y.len());
    if n == 0 {
        return 0.0;
    }
    let paired: f64 = x.iter().zip(y).map(|(&a, &b)| each(a, b)).sum();
    (paired + (n - x.len().min(y.len())) as f64) / n as f64
}

/// The cost of pairing two features, in [0, 1] (module docs).
pub fn feature_cost(f: &FeatureSignature, g: &FeatureSignature) -> f64 {
    if f.kind != g.kind || f.through != g.through {
        return 1.0;
    }
    let shape = if f.shape == g.shape { 0.0 } else { 0.5 };
    let measures = mean_paired(&f.measures, &g.measures, rel);
    let blends = {
        let n = f.blends.len().max(g.blends.len());
        if n == 0 {
            0.0
        } else {
            // Each pair and each blend left alone is one unit.
            let mut used = vec![false; g.blends.len()];
            let mut c = 0.0;
            let mut units = 0usize;
            for b in &f.blends {
                units += 1;
                let partner = g
                    .blends
                    .iter()
                    .enumerate()
                    .find(|(j, h)| !used[*j] && h.0 == b.0 && h.1 == b.1);
                match partner {
                    Some((j, h)) => {
                        used[j] = true;
                        c += rel(b.2, h.2);
                    }
                    None => c += 1.0,
                }
            }
            let alone = used.iter().filter(|u| !**u).count();
            c += alone as f64;
            c / (units + alone) as f64
        }
    };
    let draft = (f.draft_deg - g.draft_deg).abs() / 20.0;
    let angles = mean_paired(&f.angles, &g.angles, |a, b| ((a - b).abs() / 90.0).min(1.0));
    let distances = mean_paired(&f.distances, &g.distances, rel);
    let context = (angles + distances) / 2.0;
    let c = shape + measures + 0.25 * blends + draft + 0.5 * context;
    if c.is_finite() { c.min(1.0) } else { 1.0 }
}

/// The cheapest assignment of rows to columns of a square cost matrix (the Hungarian method
/// with potentials, O(n^3)): `result[row] = column`.
pub fn hungarian(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    // 1-based arrays, column 0 a sentinel (the classic e-maxx formulation).
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![0; n];
    for j in 1..=n {
        if p[j] > 0 {
            out[p[j] - 1] = j - 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{CrossSection, FeatureKind};

    fn feature(kind: FeatureKind, shape: &str, dims: &[(&str, f64)], dir: [f64; 3]) -> Feature {
        let base = [dir[0] * 20.0, dir[1] * 20.0, dir[2] * 20.0];
        let mut f = Feature::new(kind, dir, 10.0, base, CrossSection::of(shape, 50.0, dims));
        f.centroid = [0.0; 3];
        f
    }

    /// Rotation by `deg` about the unit axis `k` (Rodrigues).
    fn rotate(v: [f64; 3], k: [f64; 3], deg: f64) -> [f64; 3] {
        let (s, c) = deg.to_radians().sin_cos();
        let dot = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
        let cross = [
            k[1] * v[2] - k[2] * v[1],
            k[2] * v[0] - k[0] * v[2],
            k[0] * v[1] - k[1] * v[0],
        ];
        [0, 1, 2].map(|i| v[i] * c + cross[i] * s + k[i] * dot * (1.0 - c))
    }

    fn part() -> Vec<Feature> {
        vec![
            feature(
                FeatureKind::Pocket,
                "circle",
                &[("radius", 4.0)],
                [0.0, 0.0, 1.0],
            ),
            feature(
                FeatureKind::Protrusion,
                "rectangle",
                &[("width", 6.0), ("length", 9.0), ("angle_deg", 0.0)],
                [1.0, 0.0, 0.0],
            ),
            feature(
                FeatureKind::Pocket,
                "slot",
                &[("width", 3.0)],
                [0.0, -1.0, 0.0],
            ),
        ]
    }

    #[test]
    fn a_moved_renumbered_part_is_at_zero() {
        let a = Signature::from_features(&part());
        let k = norm([1.0, 2.0, 3.0]);
        let mut moved: Vec<Feature> = part()
            .into_iter()
            .map(|mut f| {
                f.direction = rotate(f.direction, k, 37.0);
                let b = rotate(f.base_point, k, 37.0);
                f.base_point = [b[0] + 5.0, b[1] - 3.0, b[2] + 7.0];
                if f.cross_section.shape == "rectangle" {
                    f.cross_section.dimensions.insert("angle_deg".into(), 37.0);
                }
                f
            })
            .collect();
        moved.reverse();
        let b = Signature::from_features(&moved);
        assert!(a.distance(&b) < 1e-9, "{}", a.distance(&b));
        assert!(b.distance(&a) < 1e-9);
    }

    #[test]
    fn distances_grow_with_what_differs() {
        let a = Signature::from_features(&part());
        // One radius 10% larger: a little.
        let mut p = part();
        p[0].cross_section.dimensions.insert("radius".into(), 4.4);
        let d_radius = a.distance(&Signature::from_features(&p));
        // One feature of the other kind: a third at least.
        let mut q = part();
        q[2].kind = FeatureKind::Protrusion;
        let d_kind = a.distance(&Signature::from_features(&q));
        // One feature fewer.
        let r = Signature::from_features(&part()[..2]);
        let d_fewer = a.distance(&r);
        assert!(d_radius > 0.0 && d_radius < 0.05, "{d_radius}");
        assert!((1.0 / 3.0..=1.0).contains(&d_kind), "{d_kind}");
        assert!(d_fewer >= 1.0 / 3.0, "{d_fewer}");
        // Nothing in common.
        let s = Signature::from_features(&[feature(
            FeatureKind::Protrusion,
            "hexagon",
            &[],
            [0.0, 0.0, 1.0],
        )]);
        let t = Signature::from_features(&[feature(
            FeatureKind::Pocket,
            "hexagon",
            &[],
            [0.0, 0.0, 1.0],
        )]);
        assert_eq!(s.distance(&t), 1.0);
        assert_eq!(Signature::default().distance(&Signature::default()), 0.0);
        assert_eq!(Signature::default().distance(&s), 1.0);
    }

    #[test]
    fn hungarian_finds_the_cheapest_assignment() {
        let c = vec![
            vec![4.0, 1.0, 3.0],
            vec![2.0, 0.0, 5.0],
            vec![3.0, 2.0, 2.0],
        ];
        let a = hungarian(&c);
        let total: f64 = a.iter().enumerate().map(|(i, &j)| c[i][j]).sum();
        assert_eq!(total, 5.0);
        let mut cols = a.clone();
        cols.sort();
        assert_eq!(cols, vec![0, 1, 2]);
    }
}
