//! What a machinist calls each feature (report-v1 `class`, `open_ends`, `hole`, `triangles`):
//! one classifier over every finder's features, after they are measured and resolved.
//!
//! - Pockets: through ones (open on two opposite faces of their host) are holes when round and
//!   passages otherwise. For the others, the stock's sides around the feature's direction
//!   ([`Stock::sides_around`]) say where it breaks out. None: a `hole` when round, else a `passage` (through) or a `pocket`.
//!   Two opposite sides and no other: a `slot` open at both ends (a channel). Three or four
//!   sides, or two adjacent ones (a corner notch): a `step` (material taken along an edge). One
//!   side: a `slot` open at one end (a U of three walls).
//!   `open_ends` counts the ends of its length that break out.
//! - Protrusions: round, a `boss`; thin (width under a quarter of its length and under its
//!   height), a `rib`; otherwise a `pad`.
//! - Features the heat stages found on open surface are smooth, without walls: `dimple` and
//!   `bump`. Edge treatments keep their kind as their class.
//! - Holes: the innermost of a compound hole carries `hole`: a counterbore when it lies in the
//!   floor of a wider round pocket with a flat floor, a counterdrill when that floor is a cone,
//!   a countersink when its rim is chamfered, else simple; with its standard size where one
//!   matches within the measuring error.

use super::stock::Stock;
use super::tolerances::Tolerances;
use crate::geom::dot;
use crate::mesh::Mesh;
use crate::report::{
    BlendEdge, BlendKind, Counterbore, Countersink, Feature, FeatureClass, FeatureKind, Hole,
    HoleBottom, HoleType, TrianglesByRole,
};

/// A triangle faces along the direction (a floor or a cap) within this many degrees, and
/// stands across it (a wall) within this many degrees of a right angle. 20 degrees: above the
/// scan's facet scatter on a flat floor (under 10) and the fixtures' largest draft (10), well
/// below a 45-degree chamfer's lean.
pub const ROLE_DEG: f64 = 20.0;

/// A rib is thinner than this fraction of its length (report-v1).
pub const RIB_LENGTH_RATIO: f64 = 0.25;

/// The triangles of a feature by role, in the numbering of `triangles` (the working mesh's).
/// A triangle facing along `direction` is floor (pocket) or cap (protrusion); one across it is
/// wall; one between is blend when the feature has blends (a fillet's or chamfer's band) and
/// wall otherwise (a V-groove's flank, a drafted or conical wall). An edge treatment is all
/// blend.
pub fn roles(
    mesh: &Mesh,
    triangles: &[u32],
    kind: FeatureKind,
    direction: [f64; 3],
    has_blends: bool,
) -> TrianglesByRole {
    let mut out = TrianglesByRole::default();
    let (cos_along, sin_across) = (ROLE_DEG.to_radians().cos(), ROLE_DEG.to_radians().sin());
    for &t in triangles {
        if matches!(kind, FeatureKind::Chamfer | FeatureKind::Fillet) {
            out.blend.push(t);
            continue;
        }
        let c = dot(mesh.face_normal(t as usize), direction);
        if c >= cos_along {
            match kind {
                FeatureKind::Protrusion => out.cap.push(t),
                _ => out.floor.push(t),
            }
        } else if c.abs() <= sin_across || !has_blends {
            out.wall.push(t);
        } else {
            out.blend.push(t);
        }
    }
    out
}

/// Where a pocket breaks out through the stock: for each stock side around its direction,
/// whether the feature reaches it, and the feature's extent along that side's axis (none: a
/// through pocket, or a part without a stock).
#[derive(Default)]
struct Openings {
    /// `(axis index among the sides' axes, +1/-1, open)`.
    sides: Vec<(usize, i8, bool)>,
    /// The feature's extent along each of the sides' axes, mesh units.
    extent: Vec<f64>,
}

fn openings(positions: &[[f64; 3]], f: &Feature, stock: &Stock, tol: &Tolerances) -> Openings {
    let sides = stock.sides_around(f.direction);
    let mut out = Openings {
        sides: Vec::new(),
        extent: Vec::new(),
    };
    for (i, pair) in sides.chunks(2).enumerate() {
        let (n, hi) = pair[0];
        let lo = -pair[1].1;
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in &f.vertices {
            let x = dot(n, positions[v as usize]);
            a = a.min(x);
            b = b.max(x);
        }
        out.sides.push((i, 1, tol.level(b, hi) || b > hi));
        out.sides.push((i, -1, tol.level(a, lo) || a < lo));
        out.extent.push(b - a);
    }
    out
}

/// The class of a pocket from where it breaks out, with its open ends (slots and steps).
fn pocket_class(f: &Feature, o: &Openings) -> (FeatureClass, Option<u8>) {
    let open: Vec<(usize, i8)> = o.sides.iter().filter(|s| s.2).map(|s| (s.0, s.1)).collect();
    let round = f.cross_section.shape == "circle";
    match open.len() {
        0 => (
            if round {
                FeatureClass::Hole
            } else if f.through {
                FeatureClass::Passage
            } else {
                FeatureClass::Pocket
            },
            None,
        ),
        // One open side: a U of three walls, a slot that runs out through its end. Its length
        // is the way it runs, toward the opening (the cutter's path), so its two long walls are
        // the two beside the opening, whatever its aspect: MFCAD's blind slots are such U's,
        // some wider than deep (2.9 x 3.3 mm, 0-0-9-10-12-23).
        1 => (FeatureClass::Slot, Some(1)),
        n => {
            let axes: Vec<usize> = open.iter().map(|s| s.0).collect();
            let both = |k: usize| axes.iter().filter(|&&a| a == k).count() == 2;
            if n == 2 && both(axes[0]) {
                (FeatureClass::Slot, Some(2))
            } else if n == 2 {
                (FeatureClass::Step, Some(1))
            } else {
                (FeatureClass::Step, Some(2))
            }
        }
    }
}

/// A protrusion's class from its profile and height.
fn protrusion_class(f: &Feature) -> FeatureClass {
    let cs = &f.cross_section;
    if cs.shape == "circle" {
        return FeatureClass::Boss;
    }
    if let (Some(&w), Some(&l)) = (cs.dimensions.get("width"), cs.dimensions.get("length")) {
        if w < RIB_LENGTH_RATIO * l && w < f.height {
            return FeatureClass::Rib;
        }
    }
    FeatureClass::Pad
}

/// Sets `class`, `open_ends` and `hole` on every feature. `positions`: the input's vertex
/// positions (the features' `vertices` index them); `stock`: the part's stock, when it has one
/// (without it pockets are classed by profile alone). A class already set is kept: the finder
/// of smooth features on open surface (the heat stages) names its dimples and bumps itself.
/// `units_mm`: whether lengths are millimetres (standard sizes are looked up only then).
pub fn classify(
    features: &mut [Feature],
    positions: &[[f64; 3]],
    stock: Option<&Stock>,
    tol: &Tolerances,
    units_mm: bool,
) {
    for f in features.iter_mut() {
        if f.class.is_some() {
            continue;
        }
        // A blind pocket by its rims that reaches the stock's far face along its direction
        // opens there too: through (a passage whose far end breaks out through a chamfer or a
        // step has no rim there; MFCAD: 59 passage faces read as pockets).
        if let (FeatureKind::Pocket, false, Some(s)) = (f.kind, f.through, stock) {
            let far = -s.support_of_positions(positions, [0, 1, 2].map(|k| -f.direction[k]), tol);
            let low = f
                .vertices
                .iter()
                .map(|&v| dot(f.direction, positions[v as usize]))
                .fold(f64::INFINITY, f64::min);
            if f.open_ends.is_none() && tol.level(low, far) {
                f.through = true;
            }
        }
        let (class, open_ends) = match f.kind {
            FeatureKind::Chamfer => (FeatureClass::Chamfer, None),
            FeatureKind::Fillet => (FeatureClass::Fillet, None),
            FeatureKind::Protrusion => (protrusion_class(f), None),
            // A pocket that opens on two opposite faces of its host (through its thickness)
            // is a hole or a passage wherever else it breaks out: MFCAD's crossing passages
            // (one along y through one along z) reach the block's sides through each other.
            FeatureKind::Pocket if f.through => pocket_class(f, &Openings::default()),
            FeatureKind::Pocket => match stock {
                Some(s) => pocket_class(f, &openings(positions, f, s, tol)),
                None => pocket_class(f, &Openings::default()),
            },
        };
        f.class = Some(class);
        f.open_ends = open_ends;
    }
    let holes: Vec<Option<Hole>> = (0..features.len())
        .map(|i| hole_of(features, i, units_mm))
        .collect();
    for (f, h) in features.iter_mut().zip(holes) {
        f.hole = h;
    }
}

fn radius(f: &Feature) -> Option<f64> {
    (f.cross_section.shape == "circle")
        .then(|| f.cross_section.dimensions.get("radius").copied())
        .flatten()
}

/// The `hole` of feature `i`, when it is a hole and the innermost of its compound hole.
fn hole_of(features: &[Feature], i: usize, units_mm: bool) -> Option<Hole> {
    let f = &features[i];
    if f.class != Some(FeatureClass::Hole) {
        return None;
    }
    let r = radius(f)?;
    // A hole with a hole in its floor is that hole's counterbore, not a hole of its own.
    if features
        .iter()
        .any(|g| g.parent == Some(f.id) && g.class == Some(FeatureClass::Hole))
    {
        return None;
    }
    let parent = f
        .parent
        .and_then(|p| features.iter().find(|g| g.id == p))
        .filter(|g| g.class == Some(FeatureClass::Hole) && radius(g).is_some_and(|rp| rp > r));
    let rim_chamfer = f.blends.as_ref().and_then(|b| {
        b.iter()
            .find(|b| b.edge == BlendEdge::Rim && b.kind == BlendKind::Chamfer)
    });
    let (hole_type, counterbore, countersink) = if let Some(p) = parent {
        let flat = p.triangles.as_ref().is_none_or(|t| !t.floor.is_empty());
        (
            if flat {
                HoleType::Counterbore
            } else {
                HoleType::Counterdrill
            },
            Some(Counterbore {
                diameter: 2.0 * radius(p).unwrap_or(r),
                depth: p.height,
            }),
            None,
        )
    } else if let Some(c) = rim_chamfer {
        // A 45-degree chamfer of leg s widens the hole by 2 s at its host, and its cone's
        // included angle is 90 degrees.
        (
            HoleType::Countersink,
            None,
            Some(Countersink {
                diameter: 2.0 * (r + c.size),
                angle_deg: 90.0,
            }),
        )
    } else {
        (HoleType::Simple, None, None)
    };
    let bottom = if f.through {
        HoleBottom::Through
    } else if f.triangles.as_ref().is_some_and(|t| t.floor.is_empty()) {
        HoleBottom::Cone
    } else {
        HoleBottom::Flat
    };
    let standard = if units_mm {
        standard_size(
            2.0 * r,
            hole_type,
            counterbore.map(|c| c.diameter),
            f.through,
        )
    } else {
        None
    };
    Some(Hole {
        hole_type,
        diameter: 2.0 * r,
        depth: f.height,
        bottom,
        tip_angle_deg: None,
        counterbore,
        countersink,
        standard,
    })
}

/// ISO metric sizes, mm: thread, tap drill (ISO 261 coarse pitch: nominal minus pitch),
/// clearance holes fine / medium / coarse (ISO 273), and the counterbore for a socket head cap
/// screw (ISO 4762, as DIN 974-1 gives it).
const METRIC: [(&str, f64, f64, f64, f64, f64); 11] = [
    ("M3", 2.5, 3.2, 3.4, 3.6, 6.5),
    ("M4", 3.3, 4.3, 4.5, 4.8, 8.0),
    ("M5", 4.2, 5.3, 5.5, 5.8, 10.0),
    ("M6", 5.0, 6.4, 6.6, 7.0, 11.0),
    ("M8", 6.8, 8.4, 9.0, 10.0, 15.0),
    ("M10", 8.5, 10.5, 11.0, 12.0, 18.0),
    ("M12", 10.2, 13.0, 13.5, 14.5, 20.0),
    ("M14", 12.0, 15.0, 15.5, 16.5, 24.0),
    ("M16", 14.0, 17.0, 17.5, 18.5, 26.0),
    ("M20", 17.5, 21.0, 22.0, 24.0, 33.0),
    ("M24", 21.0, 25.0, 26.0, 28.0, 40.0),
];

/// A standard size matches a measured diameter within this fraction (0.5%: a tessellated
/// circle's fitted radius is exact on CAD meshes and within 0.3% on the noisy fixtures; the
/// closest two sizes of the table that mean different things, 6.4 and 6.6, are 3% apart).
pub const STANDARD_FRACTION: f64 = 0.005;

/// The standard size a hole of diameter `d` (mm) matches: a counterbore's screw size, else a
/// clearance hole (preferred on through holes, where a screw passes) or a tap drill (preferred
/// on blind ones, which are tapped).
pub fn standard_size(
    d: f64,
    hole_type: HoleType,
    counterbore: Option<f64>,
    through: bool,
) -> Option<String> {
    let near = |a: f64, b: f64| (a - b).abs() <= STANDARD_FRACTION * b;
    if hole_type == HoleType::Counterbore {
        if let Some(cb) = counterbore {
            if let Some(m) = METRIC.iter().find(|m| near(cb, m.5) && near(d, m.3)) {
                return Some(format!("{} counterbore (ISO 4762)", m.0));
            }
        }
    }
    let clearance = METRIC.iter().find_map(|m| {
        [(m.2, "fine"), (m.3, "medium"), (m.4, "coarse")]
            .iter()
            .find(|(s, _)| near(d, *s))
            .map(|(_, fit)| format!("{} clearance ({fit})", m.0))
    });
    let tap = METRIC
        .iter()
        .find(|m| near(d, m.1))
        .map(|m| format!("{} tap drill", m.0));
    if through {
        clearance.or(tap)
    } else {
        tap.or(clearance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::CrossSection;

    fn pocket(shape: &str, dims: &[(&str, f64)], through: bool, vertices: Vec<u32>) -> Feature {
        let mut f = Feature::new(
            FeatureKind::Pocket,
            [0.0, 0.0, 1.0],
            3.0,
            [0.0; 3],
            CrossSection::of(shape, 1.0, dims),
        );
        f.through = through;
        f.vertices = vertices;
        f
    }

    /// A 10 mm cube's stock and the corners of axis-aligned feature boxes as vertices.
    fn setup() -> (Stock, Tolerances) {
        let m = crate::mesh::primitives::box_mesh([0.0; 3], [10.0; 3]);
        let p = super::super::patches::Patches::new(&m, 35.0, 12.0);
        let tol = Tolerances::new(0.0, 1.0, 17.3);
        (Stock::of(&m, &p, &tol).unwrap(), tol)
    }

    fn class_of(lo: [f64; 3], hi: [f64; 3], shape: &str) -> (Option<FeatureClass>, Option<u8>) {
        let (stock, tol) = setup();
        let positions: Vec<[f64; 3]> = (0..8)
            .map(|i| [0, 1, 2].map(|k| if i & (1 << k) == 0 { lo[k] } else { hi[k] }))
            .collect();
        let mut f = vec![pocket(shape, &[], false, (0..8).collect())];
        classify(&mut f, &positions, Some(&stock), &tol, true);
        (f[0].class, f[0].open_ends)
    }

    #[test]
    fn where_a_cut_breaks_out_names_it() {
        // Inside the block: a pocket; round: a hole.
        assert_eq!(
            class_of([2.0, 2.0, 7.0], [5.0, 6.0, 10.0], "rectangle"),
            (Some(FeatureClass::Pocket), None)
        );
        // Down to the block's far face: through, a passage.
        assert_eq!(
            class_of([2.0, 2.0, 0.0], [5.0, 6.0, 10.0], "rectangle"),
            (Some(FeatureClass::Passage), None)
        );
        assert_eq!(
            class_of([2.0, 2.0, 7.0], [5.0, 6.0, 10.0], "circle").0,
            Some(FeatureClass::Hole)
        );
        // Across the block along y: a through slot.
        assert_eq!(
            class_of([4.0, 0.0, 7.0], [6.0, 10.0, 10.0], "rectangle"),
            (Some(FeatureClass::Slot), Some(2))
        );
        // Along the +x edge, through along y: a through step.
        assert_eq!(
            class_of([7.0, 0.0, 7.0], [10.0, 10.0, 10.0], "rectangle"),
            (Some(FeatureClass::Step), Some(2))
        );
        // Open at one side: a blind slot, however wide.
        assert_eq!(
            class_of([4.0, 0.0, 7.0], [6.0, 6.0, 10.0], "rectangle"),
            (Some(FeatureClass::Slot), Some(1))
        );
        assert_eq!(
            class_of([7.0, 2.0, 7.0], [10.0, 8.0, 10.0], "rectangle"),
            (Some(FeatureClass::Slot), Some(1))
        );
        // At a corner: a step open at one end.
        assert_eq!(
            class_of([7.0, 0.0, 7.0], [10.0, 4.0, 10.0], "polygon"),
            (Some(FeatureClass::Step), Some(1))
        );
    }

    #[test]
    fn standard_sizes_read_as_a_machinist_does() {
        assert_eq!(
            standard_size(6.6, HoleType::Simple, None, true).as_deref(),
            Some("M6 clearance (medium)")
        );
        assert_eq!(
            standard_size(6.8, HoleType::Simple, None, false).as_deref(),
            Some("M8 tap drill")
        );
        // 17.5 is M16's medium clearance and M20's tap drill: through reads the first.
        assert_eq!(
            standard_size(17.5, HoleType::Simple, None, true).as_deref(),
            Some("M16 clearance (medium)")
        );
        assert_eq!(
            standard_size(17.5, HoleType::Simple, None, false).as_deref(),
            Some("M20 tap drill")
        );
        assert_eq!(
            standard_size(6.6, HoleType::Counterbore, Some(11.0), true).as_deref(),
            Some("M6 counterbore (ISO 4762)")
        );
        assert_eq!(standard_size(7.7, HoleType::Simple, None, true), None);
    }
}
