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
}

impl FeatureKind {
    /// The report's string for this kind.
    pub fn as_str(self) -> &'static str {
        match self {
            FeatureKind::Protrusion => "protrusion",
            FeatureKind::Pocket => "pocket",
        }
    }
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
    /// The shape's measures: `radius`; `width`, `length`, `angle_deg`; `sides`, ...
    pub dimensions: BTreeMap<String, f64>,
    /// The profile's outline, in the host face's plane, in mesh coordinates.
    pub outline: Vec<[f64; 3]>,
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
}
