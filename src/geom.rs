//! Small geometry on `[f64; 3]` shared by every stage: vector arithmetic, closest points on
//! segments and triangles, a canonical plane basis, and the one definition of a sharp edge.

/// `a - b`.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `a + b`.
#[inline]
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `s * a`.
#[inline]
pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// Dot product.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// Cross product.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// Euclidean length.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
/// The mean of `points` (the origin for none).
pub fn mean(points: &[[f64; 3]]) -> [f64; 3] {
    let s = points.iter().fold([0.0; 3], |s, &p| add(s, p));
    scale(s, 1.0 / points.len().max(1) as f64)
}

/// `a / |a|`, or zero when `|a|` is zero.
#[inline]
pub fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    if n > 0.0 { scale(a, 1.0 / n) } else { [0.0; 3] }
}

/// Nearest point to `p` on segment `ab`.
pub fn closest_on_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    if l2 == 0.0 {
        return a;
    }
    let t = (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0);
    if t == 0.0 {
        a
    } else if t == 1.0 {
        b
    } else {
        add(a, scale(ab, t))
    }
}

/// Nearest point to `p` on triangle `abc`, by the Voronoi region of the triangle that `p`
/// falls in (three corners, three edges, the interior). A point in the interior region is
/// written `a + v ab + w ac`, so a triangle in an axis-aligned plane returns that plane's
/// coordinate exactly.
pub fn closest_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return closest_on_segment(p, a, b);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return closest_on_segment(p, a, c);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return closest_on_segment(p, b, c);
    }
    let denom = va + vb + vc;
    if denom <= 0.0 {
        // Degenerate triangle: fall back on its edges.
        let cands = [
            closest_on_segment(p, a, b),
            closest_on_segment(p, b, c),
            closest_on_segment(p, a, c),
        ];
        return cands
            .into_iter()
            .min_by(|x, y| {
                let dx = sub(*x, p);
                let dy = sub(*y, p);
                dot(dx, dx).total_cmp(&dot(dy, dy))
            })
            .unwrap_or(a);
    }
    let v = vb / denom;
    let w = vc / denom;
    add(a, add(scale(ab, v), scale(ac, w)))
}

/// An orthonormal basis `(u, v)` of the plane normal to `n`, chosen canonically: `u` is the
/// projection of the world axis least aligned with `n` (x before y before z on ties), so that
/// in-plane angles of parts that are not rotated are measured from the x (or y) axis.
pub fn plane_basis(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut best = 0;
    for k in 1..3 {
        if n[k].abs() < n[best].abs() - 1e-9 {
            best = k;
        }
    }
    let a = axes[best];
    let u = normalize(sub(a, scale(n, dot(a, n))));
    let v = cross(n, u);
    (u, v)
}

/// The one test of a sharp edge: the unit normals of the two triangles on it turn by more than
/// an angle. Every stage that splits a surface at its edges asks this, each with its own angle
/// and its own normals, for reasons of its own:
/// - the feature stage's faces ([`crate::features::patches`]): 35 degrees between bilaterally
///   filtered normals (`FeatureParams::smooth_angle_deg`), which noise does not reach;
/// - the refinement before the heat stages ([`crate::mesh::remesh`]): 40 degrees between raw
///   normals (`RemeshParams::sharp_angle_deg`), which keeps a 45-degree chamfer and lets the
///   facets of a cylinder of 10 or more segments (36 degrees apart at most) be remeshed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SharpAngle {
    cos: f64,
}

impl SharpAngle {
    /// Edges whose normals turn by more than `degrees` are sharp.
    pub fn new(degrees: f64) -> Self {
        Self {
            cos: degrees.to_radians().cos(),
        }
    }

    /// Whether unit normals `a` and `b` turn by more than the angle.
    #[inline]
    pub fn is_sharp(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        dot(a, b) < self.cos
    }

    /// The cosine of the angle, for tests on unnormalised vectors (`dot(a, b) < cos |a| |b|`).
    pub fn cos(&self) -> f64 {
        self.cos
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_basis_is_orthonormal_and_canonical() {
        let (u, v) = plane_basis([0.0, 0.0, 1.0]);
        assert_eq!(u, [1.0, 0.0, 0.0]);
        assert!((v[1] - 1.0).abs() < 1e-15);
        let n = normalize([0.3, -0.4, 0.8]);
        let (u, v) = plane_basis(n);
        assert!(dot(u, n).abs() < 1e-12 && dot(v, n).abs() < 1e-12 && dot(u, v).abs() < 1e-12);
    }

    #[test]
    fn sharp_is_a_turn_beyond_the_angle() {
        let s = SharpAngle::new(40.0);
        let a = [0.0, 0.0, 1.0];
        let turn = |deg: f64| [deg.to_radians().sin(), 0.0, deg.to_radians().cos()];
        assert!(!s.is_sharp(a, turn(39.9)));
        assert!(s.is_sharp(a, turn(40.1)));
        assert!(s.is_sharp(a, [0.0, 0.0, -1.0]));
    }
}
