//! The recognition report, version 1 (`shared/spec/report-v1.md`): the one format that the
//! command line writes, the C ABI returns and the FreeCAD add-on reads.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The schema tag of this version.
pub const SCHEMA: &str = "shape-terra/report/v1";

/// A whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// What was analysed.
    pub input: InputInfo,
    /// The parameters used, by name (eigenpairs, t_min, t_max, t_step, ...).
    pub params: serde_json::Map<String, serde_json::Value>,
    /// The recognized features.
    pub features: Vec<Feature>,
    /// Vertices that belong to no recognized feature, ascending.
    pub leftover: Vec<u32>,
    /// Wall time of each stage, in milliseconds.
    pub timings_ms: BTreeMap<String, u64>,
    /// What the tool assumed or repaired that a user should know, one sentence each (empty
    /// when nothing). Optional in report-v1: a report without it reads as empty.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The stock the features are cut from or stand on (report-v1 "Machining class, surfaces
    /// and base"); absent when no stock could be read (no planar faces to frame it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<Base>,
    /// Features that repeat on a line or a circle (report-v1 `patterns`); not written when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub patterns: Vec<Pattern>,
}

/// What was analysed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputInfo {
    /// The file, as given (empty for a mesh passed as arrays).
    pub path: String,
    /// Number of vertices of the input (its own numbering).
    pub vertices: usize,
    /// Number of triangles of the input.
    pub faces: usize,
    /// Length unit of the coordinates (`"mm"` unless told otherwise; meshes carry none).
    pub units: String,
}

/// Kind of a feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureKind {
    /// Material added on a host face: boss, pad, rib.
    Protrusion,
    /// Material removed: pocket, blind or through hole, slot.
    Pocket,
    /// A bevelled edge of the part that is no feature's own blend (its `blend` holds the
    /// measures).
    Chamfer,
    /// A rounded edge of the part that is no feature's own blend.
    Fillet,
}

impl FeatureKind {
    /// The report's string for this kind.
    pub fn as_str(self) -> &'static str {
        match self {
            FeatureKind::Protrusion => "protrusion",
            FeatureKind::Pocket => "pocket",
            FeatureKind::Chamfer => "chamfer",
            FeatureKind::Fillet => "fillet",
        }
    }
}

/// What a machinist or a CAM system calls a feature (report-v1 `class`). One closed set,
/// serialized to the report's strings here and nowhere else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureClass {
    /// A round pocket: straight or tapered walls, blind or through.
    Hole,
    /// A closed through pocket that is not round.
    Passage,
    /// A closed blind pocket that is not round.
    Pocket,
    /// A channel: both long walls present, open through the stock at one or both ends.
    Slot,
    /// Material taken away along an edge of the stock: open through the stock on a long side.
    Step,
    /// A cut around a turned surface's axis.
    Groove,
    /// A round protrusion.
    Boss,
    /// A protrusion that is not round.
    Pad,
    /// A thin wall: width under a quarter of its length and under its height.
    Rib,
    /// A shallow smooth depression without walls.
    Dimple,
    /// A raised smooth cap without walls.
    Bump,
    /// A bevelled edge of the part.
    Chamfer,
    /// A rounded edge of the part.
    Fillet,
    /// Anything else.
    Other,
}

impl FeatureClass {
    /// Every class, in the order of report-v1's list.
    pub const ALL: [FeatureClass; 14] = [
        FeatureClass::Hole,
        FeatureClass::Passage,
        FeatureClass::Pocket,
        FeatureClass::Slot,
        FeatureClass::Step,
        FeatureClass::Groove,
        FeatureClass::Boss,
        FeatureClass::Pad,
        FeatureClass::Rib,
        FeatureClass::Dimple,
        FeatureClass::Bump,
        FeatureClass::Chamfer,
        FeatureClass::Fillet,
        FeatureClass::Other,
    ];

    /// The report's string for this class.
    pub fn as_str(self) -> &'static str {
        match self {
            FeatureClass::Hole => "hole",
            FeatureClass::Passage => "passage",
            FeatureClass::Pocket => "pocket",
            FeatureClass::Slot => "slot",
            FeatureClass::Step => "step",
            FeatureClass::Groove => "groove",
            FeatureClass::Boss => "boss",
            FeatureClass::Pad => "pad",
            FeatureClass::Rib => "rib",
            FeatureClass::Dimple => "dimple",
            FeatureClass::Bump => "bump",
            FeatureClass::Chamfer => "chamfer",
            FeatureClass::Fillet => "fillet",
            FeatureClass::Other => "other",
        }
    }

    /// The class named by the report's string, if any.
    pub fn parse(s: &str) -> Option<FeatureClass> {
        Self::ALL.into_iter().find(|c| c.as_str() == s)
    }
}

/// A hole's type (report-v1 `hole.type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HoleType {
    /// One diameter.
    Simple,
    /// Under a wider flat-bottomed hole of its own (the counterbore, its `parent`).
    Counterbore,
    /// With a conical rim chamfer (a `rim` chamfer blend).
    Countersink,
    /// Under a wider hole whose floor is a cone down to it (a counterdrill, its `parent`).
    Counterdrill,
}

/// How a hole ends (report-v1 `hole.bottom`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HoleBottom {
    /// A flat floor.
    Flat,
    /// A drill point.
    Cone,
    /// Open on both ends.
    Through,
}

/// A counterbore's or counterdrill's measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Counterbore {
    /// Its diameter, in the report's units.
    pub diameter: f64,
    /// Its depth below the host, in the report's units.
    pub depth: f64,
}

/// A countersink's measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Countersink {
    /// Its diameter at the host, in the report's units.
    pub diameter: f64,
    /// Its included angle, in degrees (90 for a 45-degree chamfer).
    pub angle_deg: f64,
}

/// A hole's machining measures (report-v1 `hole`), on the innermost hole of a compound hole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hole {
    /// Simple, counterbore, countersink or counterdrill.
    #[serde(rename = "type")]
    pub hole_type: HoleType,
    /// The hole's own diameter, in the report's units.
    pub diameter: f64,
    /// Its depth from its host (its `height`), in the report's units.
    pub depth: f64,
    /// Flat, cone (a drill point) or through.
    pub bottom: HoleBottom,
    /// A drill point's included angle, in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_angle_deg: Option<f64>,
    /// The counterbore (or counterdrill) it lies under.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counterbore: Option<Counterbore>,
    /// Its countersink.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub countersink: Option<Countersink>,
    /// The nearest standard size within the measuring error, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub standard: Option<String>,
}

/// An edge treatment reported as a feature of its own (kinds `chamfer`, `fillet`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeBlend {
    /// Chamfer leg or fillet radius, in the report's units.
    pub size: f64,
    /// Its length along the edge, in the report's units.
    pub length: f64,
    /// The angle between the two faces it joins, in degrees (90 on a block's edge).
    pub angle_deg: f64,
}

/// A feature's input triangles by role (report-v1 `triangles`), each list ascending.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrianglesByRole {
    /// Walls: the sides between host and floor or tip.
    #[serde(default)]
    pub wall: Vec<u32>,
    /// A pocket's floor.
    #[serde(default)]
    pub floor: Vec<u32>,
    /// A protrusion's tip.
    #[serde(default)]
    pub cap: Vec<u32>,
    /// The feature's own fillets and chamfers (and an edge treatment's band).
    #[serde(default)]
    pub blend: Vec<u32>,
}

/// How the stock is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BaseKind {
    /// A profile swept along `direction` (a block, a plate).
    Extrusion,
    /// A profile turned about `direction` (a shaft, a flange).
    Revolution,
    /// Neither.
    Other,
}

/// The stock's triangles by role.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BaseTriangles {
    /// On the stock's sides (parallel to, or around, its direction).
    pub side: Vec<u32>,
    /// On its two ends (normal to its direction).
    pub end: Vec<u32>,
}

/// The stock the features are cut from or stand on (report-v1 `base`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Base {
    /// Extrusion, revolution or other.
    pub kind: BaseKind,
    /// The extrusion direction or the turning axis (unit).
    pub direction: [f64; 3],
    /// Its extent along `direction`, in the report's units.
    pub height: f64,
    /// Its profile normal to `direction`, with the features filled back in.
    pub cross_section: CrossSection,
    /// Its triangles by role (input triangle indices, ascending).
    pub triangles: BaseTriangles,
}

/// Features that repeat on a line or a circle (report-v1 `patterns`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pattern {
    /// `"linear"` or `"polar"`.
    pub kind: String,
    /// The members' ids, in order along the line or around the circle.
    pub features: Vec<usize>,
    /// How many.
    pub count: usize,
    /// A linear pattern's step, in the report's units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<f64>,
    /// A polar pattern's step, in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    /// A polar pattern's centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    /// A polar pattern's axis (unit), or a linear one's direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// A polar pattern's radius (the bolt circle's), in the report's units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// One recognized feature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feature {
    /// Index in the report's feature list.
    pub id: usize,
    /// Protrusion or pocket.
    pub kind: FeatureKind,
    /// True when the feature opens on both ends (a through hole); `direction` is then
    /// defined only up to sign.
    pub through: bool,
    /// Unit vector: the host face's outward normal (base to tip, floor to opening).
    pub direction: [f64; 3],
    /// Height or depth along `direction`, in mesh units.
    pub height: f64,
    /// Centroid of the feature's vertices.
    pub centroid: [f64; 3],
    /// Where the axis meets the host face.
    pub base_point: [f64; 3],
    /// The profile normal to `direction`.
    pub cross_section: CrossSection,
    /// Indices of the input vertices on the feature's surface, ascending.
    pub vertices: Vec<u32>,
    /// How sure the recognizer is, in [0, 1].
    pub confidence: f64,
    /// The surface the feature stands on or is cut into (report-v1 optional field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host: Option<Host>,
    /// Wall taper in degrees, positive when the feature narrows toward its tip (protrusion)
    /// or floor (pocket); 0 for straight walls (report-v1 optional field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draft_deg: Option<f64>,
    /// Edge treatments that belong to the feature (report-v1 optional field); `None` when not
    /// looked for, empty when looked for and none found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blends: Option<Vec<Blend>>,
    /// Id of the feature this one lies inside or on (a counterbore's hole, a boss on a pocket
    /// floor). Absent or null: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<usize>,
    /// What a machinist calls it (report-v1 `class`).
    #[serde(rename = "class", default, skip_serializing_if = "Option::is_none")]
    pub class: Option<FeatureClass>,
    /// Slots and steps: how many ends of the feature's length break out through the stock.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub open_ends: Option<u8>,
    /// Holes: type, diameter, depth, bottom, counterbore and countersink.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hole: Option<Hole>,
    /// Kinds `chamfer` and `fillet`: the edge treatment's measures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blend: Option<EdgeBlend>,
    /// The feature's input triangles by role.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triangles: Option<TrianglesByRole>,
}

impl Feature {
    /// A feature of `kind` along unit `direction`, `height` high or deep, based at
    /// `base_point` (also its centroid until its vertices are known), with its profile;
    /// blind, id 0, no vertices, confidence 1 and none of the optional fields. The finders and
    /// tests fill in the rest.
    pub fn new(
        kind: FeatureKind,
        direction: [f64; 3],
        height: f64,
        base_point: [f64; 3],
        cross_section: CrossSection,
    ) -> Feature {
        Feature {
            id: 0,
            kind,
            through: false,
            direction,
            height,
            centroid: base_point,
            base_point,
            cross_section,
            vertices: Vec::new(),
            confidence: 1.0,
            host: None,
            draft_deg: None,
            blends: None,
            parent: None,
            class: None,
            open_ends: None,
            hole: None,
            blend: None,
            triangles: None,
        }
    }
}

impl CrossSection {
    /// A profile of `shape` with `area` and its measures by name, without an outline.
    pub fn of(shape: &str, area: f64, dimensions: &[(&str, f64)]) -> CrossSection {
        CrossSection {
            shape: shape.into(),
            area,
            dimensions: dimensions
                .iter()
                .map(|(k, v)| (k.to_string(), *v))
                .collect(),
            outline: Vec::new(),
        }
    }
}

/// The surface a feature stands on or is cut into.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Host {
    /// `"plane"`, `"cylinder"`, `"cone"`, `"sphere"`, `"torus"` or `"other"`.
    pub shape: String,
    /// The host's axis (unit), where its shape has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// The host's radius, in mesh units, where its shape has one (a cone's where the
    /// feature's axis meets it: at `base_point`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A cone's apex (its `axis` then points from the apex into the cone: the radius grows
    /// along it). Not written to the JSON report: report-v1's `host` holds `shape`, `axis` and
    /// `radius` only; the C ABI gives it (`st_report_feature_host_apex`).
    #[serde(skip)]
    pub apex: Option<[f64; 3]>,
    /// A cone's half-angle, between its axis and its surface, in degrees (C ABI only, as
    /// `apex`).
    #[serde(skip)]
    pub half_angle_deg: Option<f64>,
}

/// Which edge of a feature a blend rounds or bevels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BlendEdge {
    /// Where a protrusion meets its host.
    Base,
    /// A protrusion's tip edge.
    Top,
    /// Where a pocket meets its host.
    Rim,
    /// A pocket's floor edge.
    Floor,
}

/// Fillet or chamfer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BlendKind {
    /// A rounded edge of constant radius.
    Fillet,
    /// A bevelled edge: a narrow planar (or conical) band.
    Chamfer,
}

/// An edge treatment of a feature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Blend {
    /// The edge.
    pub edge: BlendEdge,
    /// Fillet or chamfer.
    pub kind: BlendKind,
    /// Fillet radius or chamfer leg, in the report's units.
    pub size: f64,
}

/// A feature's profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossSection {
    /// `circle`, `rectangle`, `hexagon`, `slot`, `polygon`, `L` or `other`.
    pub shape: String,
    /// Area of the profile, in squared mesh units.
    pub area: f64,
    /// The shape's measures: `radius`; `width`, `length`, `angle_deg`; `sides`, ... A count
    /// (`sides`) is written as a JSON integer (`"sides": 3`), as a reader compares it with one.
    #[serde(serialize_with = "counts_as_integers")]
    pub dimensions: BTreeMap<String, f64>,
    /// The profile's outline, in the host face's plane, in mesh coordinates.
    pub outline: Vec<[f64; 3]>,
}

/// The measures that count things rather than measure lengths or angles.
const COUNT_DIMENSIONS: [&str; 1] = ["sides"];

/// Serializes `dimensions` with its counts ([`COUNT_DIMENSIONS`]) as integers when they are
/// whole, every other measure as a float.
fn counts_as_integers<S: serde::Serializer>(
    dims: &BTreeMap<String, f64>,
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(dims.len()))?;
    for (k, &v) in dims {
        if COUNT_DIMENSIONS.contains(&k.as_str()) && v.fract() == 0.0 && (0.0..1e15).contains(&v) {
            m.serialize_entry(k, &(v as u64))?;
        } else {
            m.serialize_entry(k, &v)?;
        }
    }
    m.end()
}

impl Report {
    /// The report as pretty JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report always serializes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_of_the_spec_round_trips() {
        let text = r#"{
          "schema": "shape-terra/report/v1",
          "input":  { "path": "part.obj", "vertices": 4012, "faces": 8020, "units": "mm" },
          "params": { "eigenpairs": 300, "t_min": 0.001, "t_max": 1.0, "t_step": 0.001 },
          "features": [
            {
              "id": 0, "kind": "protrusion", "through": false,
              "direction": [0.0, 0.0, 1.0], "height": 15.0,
              "centroid": [20.0, 20.0, 27.5], "base_point": [20.0, 20.0, 20.0],
              "cross_section": {
                "shape": "circle", "area": 201.06, "dimensions": { "radius": 8.0 },
                "outline": [[28.0, 20.0, 20.0], [27.9, 21.2, 20.0]]
              },
              "vertices": [17, 18, 19], "confidence": 0.93
            }
          ],
          "leftover": [0, 1, 2],
          "timings_ms": { "read": 3, "laplacian": 12, "eigen": 840, "heat": 95, "cluster": 20, "features": 4 }
        }"#;
        let r: Report = serde_json::from_str(text).unwrap();
        assert_eq!(r.features[0].kind, FeatureKind::Protrusion);
        assert_eq!(r.features[0].cross_section.dimensions["radius"], 8.0);
        let mut back: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
        let orig: serde_json::Value = serde_json::from_str(text).unwrap();
        // The optional `warnings` list is always written, empty when there is none; the other
        // optional fields only when known.
        assert_eq!(back["warnings"], serde_json::json!([]));
        back.as_object_mut().unwrap().remove("warnings");
        assert_eq!(back, orig);
    }

    #[test]
    fn a_count_of_sides_is_an_integer_in_the_json() {
        let cs = CrossSection {
            shape: "polygon".into(),
            area: 10.0,
            dimensions: [("sides".to_string(), 3.0), ("radius".to_string(), 2.0)]
                .into_iter()
                .collect(),
            outline: vec![],
        };
        let v: serde_json::Value = serde_json::to_value(&cs).unwrap();
        assert!(v["dimensions"]["sides"].is_u64(), "{v}");
        assert!(v["dimensions"]["radius"].is_f64(), "{v}");
        let back: CrossSection = serde_json::from_value(v).unwrap();
        assert_eq!(back, cs);
    }
}
