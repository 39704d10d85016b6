//! The parameter tree of the recognition: one struct per stage, each the stage's own parameter
//! struct, gathered in [`Params`].
//!
//! Every consumer reads and writes the same tree: the report's `params` object is its serde
//! serialisation ([`Params::to_json`]), the command line's `--param NAME=VALUE`, the C ABI's
//! `st_params_set_json` and the Python binding's keywords all go through
//! [`Params::set_json`], and the defaults exist once, in the `Default` impls below and in the
//! stages'. In JSON the tree is flat, one unique name a parameter (`eigenpairs`, `t_min`,
//! `similarity`, ...): the names of report-v1's `params` object, which the stages' structs
//! take through `serde(rename)` and `serde(flatten)`.

use crate::features::FeatureParams;
use crate::filtering::FilterParams;
use crate::heat::HeatParams;
use crate::laplacian::OperatorParams;
use crate::spectrum::SpectrumParams;
use serde::{Deserialize, Serialize};

/// When to refine the mesh before the heat stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Refine {
    /// Refine when the mesh is too coarse or too irregular to carry a heat signature (a raw CAD
    /// tessellation): median edge length above twice the target, or edge lengths spread over
    /// more than a factor of 8 between the 5th and 95th percentile.
    #[default]
    Auto,
    /// Always remesh to the target edge length.
    Always,
    /// Never: analyse the mesh as given (the paper's behaviour).
    Never,
}

/// Which stage 5 turns the heat clusters into features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Features bounded by rims on planar host faces, measured from the part's faces; the
    /// heat stages' islands confirm them (the confidence). The default: see the README's table.
    #[default]
    Rims,
    /// The paper as written: the islands of the multiscale filtering are the features, the
    /// axis is the SVD line through their clusters' centroids, the height the extent along it.
    Paper,
}

/// When the rims method runs the heat stages (1 to 4). The paper's method always runs them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeatStages {
    /// Only where the part's geometry leaves its features open: surface that no fitted face
    /// and no recognized feature explains, wider than a blend strip
    /// ([`crate::features::ambiguity`]). The default: on every fixture, scans included, no
    /// such surface exists, the heat stages could only confirm the rims (the README's
    /// ablation table: the same features and measures with and without them) and cost 98%
    /// of the run.
    #[default]
    Auto,
    /// On every part (each feature's confidence then includes the heat islands' support).
    Always,
    /// Never (as `skip_heat`).
    Never,
}

/// The unit of the mesh's coordinates, and so of every length in the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Units {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
    /// Inches.
    In,
}

impl Units {
    /// The name report-v1 gives it (`input.units`): `"mm"`, `"cm"`, `"m"` or `"in"`.
    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::M => "m",
            Units::In => "in",
        }
    }

    /// Millimetres in one unit.
    pub fn in_mm(self) -> f64 {
        match self {
            Units::Mm => 1.0,
            Units::Cm => 10.0,
            Units::M => 1000.0,
            Units::In => 25.4,
        }
    }
}

/// Parameters of the refinement that runs before the heat stages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct RefineParams {
    /// When to refine. Default [`Refine::Auto`].
    #[serde(rename = "refine")]
    pub mode: Refine,
    /// Target edge length, in mesh units; `None` picks 1/50 of the bounding box diagonal (about
    /// 2 mm on a 100 mm part, the paper's mesh size).
    pub edge_length: Option<f64>,
    /// Largest vertex count the heat stages run on with [`Refine::Auto`] (0: no limit). A
    /// finer part (a dense export, a scan) gets a proxy: a copy remeshed to about this many
    /// vertices, its retention carried back to every vertex of the part; the geometry (faces,
    /// rims, measures) stays at full resolution. Default 6000.
    ///
    /// Why a proxy loses nothing: the record starts at t = 0.001 of the unit-area time, a
    /// diffusion length sqrt(t) of 3% of the part's scale, 20 edges of a 6000-vertex mesh;
    /// and the solve is 95% of the run and grows faster than the vertex count (measured on
    /// this 2-core machine: 0.75 s at 5k, 2.4 s at 20k, 9.0 s at 80k vertices).
    #[serde(rename = "proxy_vertices")]
    pub max_vertices: usize,
}

impl Default for RefineParams {
    fn default() -> Self {
        Self {
            mode: Refine::Auto,
            edge_length: None,
            max_vertices: 6000,
        }
    }
}

/// Every parameter of the recognition, one field per stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Params {
    /// Stage 1, the operator. Default: mixed Voronoi mass, intrinsic Delaunay flips on (robust
    /// on the skinny triangles of CAD tessellations; the operator's own default is off, the
    /// paper's plain operator).
    #[serde(flatten)]
    pub operator: OperatorParams,
    /// Stage 1, the smallest eigenpairs. Defaults as the solver's, except:
    /// - tolerance 1e-6 (the solver's own is 1e-8): on the 20.5k-vertex two_pockets_boss part
    ///   (`cargo bench --bench stages -- --accuracy`), 1e-6 against a 1e-10 spectrum changes no
    ///   retention level and the retention values by at most 2.9e-9 (relative), in 896 solves
    ///   instead of 1040; 1e-4 changes no level either but saves no more solves;
    /// - seed 0x5EED.
    #[serde(flatten)]
    pub spectrum: SpectrumParams,
    /// Stage 2, the heat retention (times at unit area, threshold, cell weight).
    #[serde(flatten)]
    pub heat: HeatParams,
    /// Stages 3 and 4: the persistence clustering (its floor) and the multiscale filtering
    /// (similarity levels, the reported level, candidate thresholds).
    #[serde(flatten)]
    pub filtering: FilterParams,
    /// Stage 5, faces and rims.
    #[serde(flatten)]
    pub features: FeatureParams,
    /// The refinement before the heat stages.
    #[serde(flatten)]
    pub refine: RefineParams,
    /// How features are formed. Default [`Method::Rims`].
    pub method: Method,
    /// Skip the heat stages (1 to 4): features from the part's faces alone, in milliseconds
    /// instead of seconds. Default false. Ignored by [`Method::Paper`], which needs them.
    /// True is [`HeatStages::Never`], whatever `heat_stages` says.
    pub skip_heat: bool,
    /// When the rims method runs the heat stages. Default [`HeatStages::Auto`].
    pub heat_stages: HeatStages,
    /// The unit of the mesh's coordinates, reported as `input.units` (every length of the
    /// report is in it; no stage depends on it, as every tolerance is relative to the part's
    /// size). `None` (the default) detects it: a part whose bounding-box diagonal is under 1
    /// is read as metres (with a warning), anything else as millimetres.
    pub units: Option<Units>,
    /// Only these input vertices are analysed (a user's selection); `None` for all. Not part
    /// of the JSON tree (the report gives its size as `region_vertices`).
    #[serde(skip)]
    pub region: Option<Vec<u32>>,
}

impl Default for Params {
    fn default() -> Self {
        let mut operator = OperatorParams::default();
        operator.intrinsic_delaunay = true;
        let mut spectrum = SpectrumParams::default();
        spectrum.tol = 1e-6;
        spectrum.seed = 0x5EED;
        Self {
            operator,
            spectrum,
            heat: HeatParams::default(),
            filtering: FilterParams::default(),
            features: FeatureParams::default(),
            refine: RefineParams::default(),
            method: Method::Rims,
            skip_heat: false,
            heat_stages: HeatStages::Auto,
            units: None,
            region: None,
        }
    }
}

/// A parameter is out of its domain, unknown, or of the wrong type; the message names it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ParamError(pub String);

impl Params {
    /// Checks every parameter; the message names the parameter and what it must be.
    pub fn check(&self) -> Result<(), ParamError> {
        let bad = |m: String| Err(ParamError(m));
        let sp = &self.spectrum;
        if sp.k == 0 {
            return bad("eigenpairs must be at least 1".into());
        }
        if !(sp.tol > 0.0 && sp.tol < 1.0) {
            return bad(format!("eigen_tol must be in (0, 1) (got {})", sp.tol));
        }
        if sp.max_iter == 0 {
            return bad("eigen_max_restarts must be at least 1".into());
        }
        if sp.block == 0 {
            return bad("eigen_block must be at least 1".into());
        }
        if !(sp.shift < 0.0 && sp.shift.is_finite()) {
            return bad(format!("eigen_shift must be negative (got {})", sp.shift));
        }
        let h = &self.heat;
        let ordered = h.t_min > 0.0 && h.t_step > 0.0 && h.t_max > h.t_min;
        let finite = h.t_min.is_finite() && h.t_max.is_finite() && h.t_step.is_finite();
        if !(ordered && finite) {
            return bad(format!(
                "time range must satisfy 0 < t_min < t_max with t_step > 0 (got t_min {}, t_max {}, t_step {})",
                h.t_min, h.t_max, h.t_step
            ));
        }
        if (h.t_max - h.t_min) / h.t_step > 1e7 {
            return bad("time range holds more than 10 million steps".into());
        }
        if !(h.mu > 0.0 && h.mu.is_finite()) {
            return bad(format!("mu must be positive (got {})", h.mu));
        }
        let f = &self.filtering;
        for &s in std::iter::once(&f.report_level).chain(&f.levels) {
            if !(s > 0.0 && s <= 1.0) {
                return bad(format!("similarity must be in (0, 1] (got {s})"));
            }
        }
        for (name, x) in [
            ("max_island_fraction", f.max_island_fraction),
            ("base_overlap", f.base_overlap),
            ("min_hot_contrast", f.min_hot_contrast),
            ("min_cold_contrast", f.min_cold_contrast),
            ("min_cold_fraction", f.min_cold_fraction),
            ("max_area_fraction", self.features.max_area_fraction),
            (
                "open_min_thickness_edges",
                self.features.ambiguity.min_thickness,
            ),
            (
                "open_min_area_fraction",
                self.features.ambiguity.min_area_fraction,
            ),
        ] {
            if !(x >= 0.0 && x.is_finite()) {
                return bad(format!("{name} must be a non-negative number (got {x})"));
            }
        }
        for (name, deg) in [
            ("smooth_angle_deg", self.features.smooth_angle_deg),
            ("planar_tolerance_deg", self.features.planar_tolerance_deg),
        ] {
            if !(deg > 0.0 && deg < 180.0) {
                return bad(format!("{name} must be in (0, 180) degrees (got {deg})"));
            }
        }
        if let Some(l) = self.refine.edge_length {
            if !(l > 0.0 && l.is_finite()) {
                return bad(format!("edge_length must be positive (got {l})"));
            }
        }
        Ok(())
    }

    /// The parameters as the report's `params` object: the JSON tree, plus `region_vertices`
    /// (the size of the region of interest, or null).
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = self.tree();
        m.insert(
            "region_vertices".into(),
            self.region
                .as_ref()
                .map_or(serde_json::Value::Null, |r| r.len().into()),
        );
        m
    }

    /// The JSON tree: every parameter by its name.
    fn tree(&self) -> serde_json::Map<String, serde_json::Value> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m,
            // Plain numbers, strings and lists: serialisation cannot fail.
            _ => unreachable!("the parameter tree serialises to a JSON object"),
        }
    }

    /// The names of every parameter, as [`Self::set_json`] takes them.
    pub fn names() -> Vec<String> {
        Params::default().tree().keys().cloned().collect()
    }

    /// Sets the parameters named in `changes` (a JSON object of names and values; names as in
    /// the report's `params`), leaving the others as they are. The whole set is checked
    /// ([`Self::check`]); on any error (an unknown name, a value of the wrong type, a value
    /// out of range) `self` is unchanged and the message names the parameter.
    pub fn set_json(&mut self, changes: &serde_json::Value) -> Result<(), ParamError> {
        let serde_json::Value::Object(changes) = changes else {
            return Err(ParamError(format!(
                "parameters must be a JSON object of names and values (got {changes})"
            )));
        };
        let mut tree = self.tree();
        for (name, value) in changes {
            let Some(slot) = tree.get_mut(name) else {
                return Err(ParamError(format!(
                    "unknown parameter {name:?}; known: {}",
                    Params::names().join(", ")
                )));
            };
            *slot = value.clone();
        }
        let mut next: Params = match serde_json::from_value(serde_json::Value::Object(tree)) {
            Ok(p) => p,
            // Flattened fields lose their names in serde's messages: find the change that
            // does not take, alone, and name it.
            Err(e) => {
                let base = self.tree();
                for (name, value) in changes {
                    let mut one = base.clone();
                    one.insert(name.clone(), value.clone());
                    if let Err(e) = serde_json::from_value::<Params>(serde_json::Value::Object(one))
                    {
                        return Err(ParamError(format!("{name}: {e}")));
                    }
                }
                return Err(ParamError(format!("invalid parameters: {e}")));
            }
        };
        next.region = self.region.clone();
        next.check()?;
        *self = next;
        Ok(())
    }

    /// Sets one parameter from text, as the command line gives it: `value` is read as JSON
    /// (`300`, `1e-4`, `true`, `[0.7, 0.8]`, `"never"`), and when it is not JSON, as a string
    /// (so `refine=never` needs no quotes).
    pub fn set_text(&mut self, name: &str, value: &str) -> Result<(), ParamError> {
        let v = serde_json::from_str::<serde_json::Value>(value)
            .unwrap_or_else(|_| serde_json::Value::String(value.to_string()));
        let mut one = serde_json::Map::new();
        one.insert(name.to_string(), v);
        self.set_json(&serde_json::Value::Object(one))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_json_tree_has_the_report_names_and_round_trips() {
        let p = Params::default();
        let m = p.to_json();
        // report-v1's example names.
        assert_eq!(m["eigenpairs"], 300);
        assert_eq!(m["t_min"], 0.001);
        assert_eq!(m["t_max"], 1.0);
        assert_eq!(m["t_step"], 0.001);
        assert_eq!(m["eigen_tol"], 1e-6);
        assert_eq!(m["similarity"], 0.85);
        assert_eq!(m["refine"], "auto");
        assert_eq!(m["method"], "rims");
        assert_eq!(m["heat_stages"], "auto");
        assert_eq!(m["seed"], 0x5EED);
        assert_eq!(m["region_vertices"], serde_json::Value::Null);
        assert_eq!(m["units"], serde_json::Value::Null);
        let back: Params = serde_json::from_value(serde_json::to_value(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        // One name a parameter: flattening did not let two stages claim one name.
        let names = Params::names();
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
    }

    #[test]
    fn set_json_changes_only_what_it_names_and_refuses_bad_values_whole() {
        let mut p = Params::default();
        p.set_json(&serde_json::json!({"eigenpairs": 40, "refine": "never", "mu": 3}))
            .unwrap();
        assert_eq!(p.spectrum.k, 40);
        assert_eq!(p.refine.mode, Refine::Never);
        assert_eq!(p.heat.mu, 3.0);
        assert_eq!(p.heat.t_min, 0.001);
        assert_eq!(p.spectrum.tol, 1e-6);
        let before = p.clone();
        for (bad, named) in [
            (
                serde_json::json!({"eigenpairs": 10, "similarity": 1.5}),
                "similarity",
            ),
            (serde_json::json!({"eigen_toll": 1e-3}), "eigen_toll"),
            (serde_json::json!({"refine": "sometimes"}), "sometimes"),
            (serde_json::json!({"eigenpairs": -1}), "-1"),
            (serde_json::json!({"t_min": 2.0}), "t_min"),
            (serde_json::json!([1, 2]), "object"),
        ] {
            let e = p.set_json(&bad).unwrap_err();
            assert!(e.0.contains(named), "{bad}: {e}");
            assert_eq!(p, before, "{bad} changed the parameters");
        }
        p.set_text("units", "m").unwrap();
        assert_eq!(p.units, Some(Units::M));
        assert!(
            p.set_text("units", "furlong")
                .unwrap_err()
                .0
                .contains("units")
        );
        p.set_text("refine", "always").unwrap();
        p.set_text("similarity_levels", "[0.8, 0.9]").unwrap();
        assert_eq!(p.refine.mode, Refine::Always);
        assert_eq!(p.filtering.levels, vec![0.8, 0.9]);
    }
}
