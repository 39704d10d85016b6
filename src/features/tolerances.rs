//! One place where "parallel", "opposite", "perpendicular" and "on the same level" are decided
//! for a part, built once from its noise, edge length and size.
//!
//! The older finders ([`super::rims`], [`super::open_pockets`], [`super::curved`]) still carry
//! their own named constants; the finders written since ([`super::stock`],
//! [`super::breakout`], [`super::classify`]) ask this value instead, and the older ones move to
//! it as they are touched.

use crate::geom::dot;

/// The tolerances of one part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// The vertex noise, mesh units ([`super::patches::Patches::noise`]; 0 on CAD meshes).
    pub noise: f64,
    /// The median edge length, mesh units.
    pub edge: f64,
    /// The bounding-box diagonal, mesh units.
    pub diagonal: f64,
    /// The rounding the mesh gives every edge of the part, mesh units: 0 on CAD meshes, the
    /// reconstruction's radius on a scan ([`super::ambiguity::edge_rounding`]). Nothing at or
    /// below [`super::ambiguity::MIN_BLEND_OVER_ROUNDING`] times it is the part's.
    pub rounding: f64,
    /// Cosine of the largest angle between two directions called parallel.
    cos_parallel: f64,
    /// Sine of the largest angle off 90 degrees between two directions called perpendicular.
    sin_perpendicular: f64,
}

/// Two directions are parallel within this many degrees. A planar face's fitted normal on the
/// noisy fixtures (vertex sigma 5% of a 2 mm edge) is within 0.3 degrees of the true one; a
/// slanted step floor in MFCAD is 5 to 7 degrees off its stock face and must not be read as
/// parallel to it: 2 degrees keeps both apart.
pub const PARALLEL_DEG: f64 = 2.0;

/// A feature reaches a surface (the stock's face, its host) when it comes within this many
/// noise sigmas of it: six sigmas, as a feature must stand off its host by more
/// ([`super::curved::MIN_REACH_OF_NOISE`]).
pub const REACH_SIGMAS: f64 = 6.0;

/// ... or within this fraction of the part's diagonal, where the mesh has no noise (a CAD
/// tessellation's vertices lie on the surface to rounding): 1e-4 of a 17 mm MFCAD block is
/// 1.7 microns, far below any machined feature and far above double rounding.
pub const REACH_OF_DIAGONAL: f64 = 1e-4;

impl Tolerances {
    /// The tolerances of a part with vertex `noise`, median `edge` length and bounding-box
    /// `diagonal` (all mesh units).
    pub fn new(noise: f64, edge: f64, diagonal: f64) -> Self {
        Self {
            noise,
            edge,
            diagonal,
            rounding: 0.0,
            cos_parallel: PARALLEL_DEG.to_radians().cos(),
            sin_perpendicular: PARALLEL_DEG.to_radians().sin(),
        }
    }

    /// These tolerances on a mesh that rounds every edge by `rounding` (mesh units).
    pub fn with_rounding(self, rounding: f64) -> Self {
        Self { rounding, ..self }
    }

    /// The least size (a blend's, a cut's width or depth) that is the part's and not the mesh's:
    /// over the reach of the noise and over the mesh's own edge rounding.
    pub fn least_size(&self) -> f64 {
        self.reach()
            .max(super::ambiguity::MIN_BLEND_OVER_ROUNDING * self.rounding)
    }

    /// Whether unit directions `a` and `b` point the same way.
    pub fn parallel(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        dot(a, b) >= self.cos_parallel
    }

    /// Whether unit directions `a` and `b` point opposite ways.
    pub fn opposite(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        dot(a, b) <= -self.cos_parallel
    }

    /// Whether unit directions `a` and `b` are at right angles (a wall to its floor).
    pub fn perpendicular(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        dot(a, b).abs() <= self.sin_perpendicular
    }

    /// Whether `a` faces no farther away from `d` than a right angle allows (a face a tool
    /// coming along `-d` can reach: its normal has no component against `d`).
    pub fn faces_along(&self, a: [f64; 3], d: [f64; 3]) -> bool {
        dot(a, d) >= -self.sin_perpendicular
    }

    /// The distance within which a point lies on a surface, mesh units.
    pub fn reach(&self) -> f64 {
        (REACH_SIGMAS * self.noise).max(REACH_OF_DIAGONAL * self.diagonal)
    }

    /// Whether two levels (offsets along one direction) are the same within [`Self::reach`].
    pub fn level(&self, a: f64, b: f64) -> bool {
        (a - b).abs() <= self.reach()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::normalize;

    #[test]
    fn a_slanted_floor_is_not_parallel_to_its_stock_face() {
        let t = Tolerances::new(0.0, 1.0, 17.0);
        // MFCAD 0-0-0-8-8-23: a slanted step floor 6.8 degrees off the top.
        let floor = normalize([0.0, -0.118, 0.993]);
        assert!(!t.parallel(floor, [0.0, 0.0, 1.0]));
        assert!(t.parallel(normalize([0.0, 0.01, 1.0]), [0.0, 0.0, 1.0]));
        assert!(t.opposite([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]));
        assert!(t.perpendicular([1.0, 0.0, 0.0], floor));
        assert!(!t.perpendicular(floor, [0.0, 0.0, 1.0]));
        assert!(t.faces_along([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]));
        assert!(!t.faces_along([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]));
    }

    #[test]
    fn reach_follows_the_noise_or_the_size() {
        assert!((Tolerances::new(0.0, 1.0, 17.0).reach() - 1.7e-3).abs() < 1e-12);
        assert!((Tolerances::new(0.1, 1.0, 17.0).reach() - 0.6).abs() < 1e-12);
        let t = Tolerances::new(0.1, 1.0, 17.0);
        assert!(t.level(10.0, 10.5));
        assert!(!t.level(10.0, 10.7));
    }
}
