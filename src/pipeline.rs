//! The whole method, mesh in, report out: the one entry point that the command line, the C ABI
//! and the FreeCAD add-on call.
//!
//! [`Params`] holds the user-facing parameters, flat and named as in the report's `params`
//! object, the command-line flags and the C setters; each stage's own parameter struct is
//! derived from it.

use crate::features::patches::Patches;
use crate::features::{FeatureParams, centroid, rims};
use crate::io::ReadError;
use crate::laplacian::OperatorError;
use crate::mesh::{Mesh, MeshError};
use crate::report::{CrossSection, Feature, InputInfo, Report, SCHEMA};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// When to refine the mesh before the heat stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Features bounded by rims on planar host faces, measured from the part's faces; the
    /// heat stages' islands confirm them (the confidence). The default: see the README's table.
    #[default]
    Rims,
    /// The paper as written: the islands of the multiscale filtering are the features, the
    /// axis is the SVD line through their clusters' centroids, the height the extent along it.
    Paper,
}

/// User-facing parameters of the recognition, with the paper's defaults where it gives them.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Params {
    /// Number of smallest eigenpairs of the heat kernel. Default 300 (the paper's).
    pub eigenpairs: usize,
    /// Relative residual tolerance of the eigenpairs (see [`crate::spectrum`]). Default 1e-6,
    /// looser than the solver's own 1e-8 because the retention does not need more: on the
    /// 20.5k-vertex two_pockets_boss part (`cargo bench --bench stages -- --accuracy`), 1e-6
    /// against a 1e-10 spectrum changed no retention level, the retention values by at most
    /// 2.9e-9 (relative) and the eigenvalues by 1.6e-14, and saved a restart (896 instead of
    /// 1040 solves, about 0.3 s of 3). 1e-4 still changed no level (values 2.9e-7) but saved
    /// nothing more.
    pub eigen_tol: f64,
    /// First time of the retention record, at unit surface area. Default 0.001 (the paper's).
    pub t_min: f64,
    /// Last time of the retention record, at unit surface area. Default 1.0 (the paper's).
    pub t_max: f64,
    /// Time step of the record (the paper's tau). Default 0.001.
    pub t_step: f64,
    /// Retention threshold mu: the retention level of a vertex is the first time its retained
    /// heat drops below `mu` times its share at equilibrium. Default 4 (the paper gives none).
    pub mu: f64,
    /// Similarity of the persistence clustering at which features are reported, in (0, 1].
    /// Default 0.85 (the paper's).
    pub similarity: f64,
    /// Similarity levels scanned by the multiscale filtering. Default 0.70, 0.75, ..., 0.95
    /// (the paper's range).
    pub similarity_levels: Vec<f64>,
    /// When to refine the mesh first. Default [`Refine::Auto`].
    pub refine: Refine,
    /// Target edge length of the refinement, in mesh units; `None` picks 1/50 of the bounding
    /// box diagonal (about 2 mm on a 100 mm part, the paper's mesh size).
    pub edge_length: Option<f64>,
    /// Flip to the intrinsic Delaunay triangulation before building the operator (robust on
    /// skinny triangles). Default true.
    pub intrinsic_delaunay: bool,
    /// Seed of the eigen solver's random start block. Default 0x5EED.
    pub seed: u64,
    /// Only these input vertices are analysed (a user's selection); `None` for all.
    pub region: Option<Vec<u32>>,
    /// How features are formed from the clusters. Default [`Method::Rims`].
    pub method: Method,
    /// Skip the heat stages (1 to 4): features from the part's faces alone, in milliseconds
    /// instead of seconds. Default false. Ignored by [`Method::Paper`], which needs them.
    pub skip_heat: bool,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            eigenpairs: 300,
            eigen_tol: 1e-6,
            t_min: 0.001,
            t_max: 1.0,
            t_step: 0.001,
            mu: 4.0,
            similarity: 0.85,
            similarity_levels: vec![0.70, 0.75, 0.80, 0.85, 0.90, 0.95],
            refine: Refine::Auto,
            edge_length: None,
            intrinsic_delaunay: true,
            seed: 0x5EED,
            region: None,
            method: Method::Rims,
            skip_heat: false,
        }
    }
}

impl Params {
    /// Checks every parameter; the message names the parameter and what it must be.
    pub fn check(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::InvalidParams(m));
        if self.eigenpairs == 0 {
            return bad("eigenpairs must be at least 1".into());
        }
        if !(self.eigen_tol > 0.0 && self.eigen_tol < 1.0) {
            return bad(format!(
                "eigen_tol must be in (0, 1) (got {})",
                self.eigen_tol
            ));
        }
        if !(self.t_min > 0.0 && self.t_step > 0.0 && self.t_max > self.t_min)
            || !(self.t_min.is_finite() && self.t_max.is_finite() && self.t_step.is_finite())
        {
            return bad(format!(
                "time range must satisfy 0 < t_min < t_max with t_step > 0 (got t_min {}, t_max {}, t_step {})",
                self.t_min, self.t_max, self.t_step
            ));
        }
        if (self.t_max - self.t_min) / self.t_step > 1e7 {
            return bad("time range holds more than 10 million steps".into());
        }
        if !(self.mu > 0.0 && self.mu.is_finite()) {
            return bad(format!("mu must be positive (got {})", self.mu));
        }
        for &s in std::iter::once(&self.similarity).chain(&self.similarity_levels) {
            if !(s > 0.0 && s <= 1.0) {
                return bad(format!("similarity must be in (0, 1] (got {s})"));
            }
        }
        if let Some(l) = self.edge_length {
            if !(l > 0.0 && l.is_finite()) {
                return bad(format!("edge_length must be positive (got {l})"));
            }
        }
        Ok(())
    }

    /// The parameters as the report's `params` object.
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        let mut put = |k: &str, v: serde_json::Value| {
            m.insert(k.to_string(), v);
        };
        put("eigenpairs", self.eigenpairs.into());
        put("eigen_tol", self.eigen_tol.into());
        put("t_min", self.t_min.into());
        put("t_max", self.t_max.into());
        put("t_step", self.t_step.into());
        put("mu", self.mu.into());
        put("similarity", self.similarity.into());
        put("similarity_levels", self.similarity_levels.clone().into());
        put(
            "refine",
            match self.refine {
                Refine::Auto => "auto",
                Refine::Always => "always",
                Refine::Never => "never",
            }
            .into(),
        );
        put(
            "edge_length",
            self.edge_length
                .map_or(serde_json::Value::Null, |l| l.into()),
        );
        put("intrinsic_delaunay", self.intrinsic_delaunay.into());
        put("seed", self.seed.into());
        put(
            "method",
            match self.method {
                Method::Rims => "rims",
                Method::Paper => "paper",
            }
            .into(),
        );
        put("skip_heat", self.skip_heat.into());
        put(
            "region_vertices",
            self.region
                .as_ref()
                .map_or(serde_json::Value::Null, |r| r.len().into()),
        );
        m
    }
}

/// Why a recognition failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The mesh file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The mesh cannot be analysed.
    #[error("invalid mesh: {0}")]
    Mesh(#[from] MeshError),
    /// The operator could not be built.
    #[error("operator: {0}")]
    Operator(#[from] OperatorError),
    /// A numerical stage failed (the eigen solver did not converge, a factorisation failed).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A parameter is out of range.
    #[error("invalid parameter: {0}")]
    InvalidParams(String),
    /// The progress callback asked to stop.
    #[error("cancelled")]
    Cancelled,
}

/// Receives progress and may cancel: `update` returns false to stop the run, which then ends
/// with [`Error::Cancelled`] within a fraction of a second.
pub trait Progress {
    /// `stage` names the stage ("read", "laplacian", "eigen", "heat", "cluster", "features"),
    /// `fraction` in [0, 1] is how far it is.
    fn update(&mut self, stage: &str, fraction: f64) -> bool;
}

impl<F: FnMut(&str, f64) -> bool> Progress for F {
    fn update(&mut self, stage: &str, fraction: f64) -> bool {
        self(stage, fraction)
    }
}

/// A [`Progress`] that never cancels and shows nothing.
pub struct Silent;

impl Progress for Silent {
    fn update(&mut self, _: &str, _: f64) -> bool {
        true
    }
}

/// Stage timings, filled as the run goes.
struct Timer {
    timings: BTreeMap<String, u64>,
    start: Instant,
}

impl Timer {
    fn new() -> Self {
        Self {
            timings: BTreeMap::new(),
            start: Instant::now(),
        }
    }
    fn lap(&mut self, stage: &str) {
        let ms = self.start.elapsed().as_millis() as u64;
        *self.timings.entry(stage.to_string()).or_insert(0) += ms;
        self.start = Instant::now();
    }
}

/// Reads `path` and recognizes its features.
pub fn recognize_file(
    path: &Path,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<Report, Error> {
    let t = Instant::now();
    let mesh = crate::io::read_mesh(path)?;
    let read_ms = t.elapsed().as_millis() as u64;
    let mut report = recognize(&mesh, params, progress)?;
    report.input.path = path.display().to_string();
    report.timings_ms.insert("read".into(), read_ms);
    Ok(report)
}

/// Recognizes the features of `mesh`.
pub fn recognize(
    mesh: &Mesh,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<Report, Error> {
    params.check()?;
    let mut timer = Timer::new();
    crate::mesh::validate(mesh)?;
    if let Some(region) = &params.region {
        if let Some(&v) = region.iter().find(|&&v| v as usize >= mesh.n_vertices()) {
            return Err(Error::InvalidParams(format!(
                "region names vertex {v}, but the mesh has {} vertices",
                mesh.n_vertices()
            )));
        }
    }
    // Work on the triangles that can be analysed: degenerate and duplicate ones dropped,
    // restricted to the region of interest; `to_input` maps working vertices back.
    let cleaned = crate::mesh::validate::cleaned(mesh);
    let mut keep = vec![params.region.is_none(); mesh.n_vertices()];
    if let Some(region) = &params.region {
        for &v in region {
            keep[v as usize] = true;
        }
    }
    let (work, to_input) = cleaned.submesh(&keep);
    if work.n_faces() == 0 {
        return Err(Error::InvalidParams(
            "the region of interest holds no whole triangle".into(),
        ));
    }
    timer.lap("read");
    let heat = if params.skip_heat && params.method == Method::Rims {
        None
    } else {
        Some(heat_stages(&work, params, progress, &mut timer)?)
    };
    if !progress.update("features", 0.0) {
        return Err(Error::Cancelled);
    }
    let mut features: Vec<Feature> = match params.method {
        Method::Rims => {
            let fp = FeatureParams::default();
            let patches = Patches::new(&work, fp.smooth_angle_deg, fp.planar_tolerance_deg);
            rims::find(&work, &patches, &fp, cleaned.area())
                .into_iter()
                .map(|f| {
                    let support = heat.as_ref().map(|h| h.support(&f.vertices));
                    to_report_feature(&work, f, support, &to_input)
                })
                .collect()
        }
        Method::Paper => {
            let h = heat
                .as_ref()
                .expect("the paper's method runs the heat stages");
            h.candidates
                .iter()
                .filter_map(|c| crate::features::paper::feature(&work, c, &to_input))
                .collect()
        }
    };
    sort_features(&mut features);
    timer.lap("features");
    let mut in_feature = vec![false; mesh.n_vertices()];
    for f in &features {
        for &v in &f.vertices {
            in_feature[v as usize] = true;
        }
    }
    let leftover = to_input
        .iter()
        .copied()
        .filter(|&v| !in_feature[v as usize])
        .collect::<std::collections::BTreeSet<u32>>()
        .into_iter()
        .collect();
    Ok(Report {
        schema: SCHEMA.to_string(),
        input: InputInfo {
            path: String::new(),
            vertices: mesh.n_vertices(),
            faces: mesh.n_faces(),
            units: "mm".into(),
        },
        params: params.to_json(),
        features,
        leftover,
        timings_ms: timer.timings,
    })
}

/// A rim feature of the working mesh as a report feature over the input's vertices.
fn to_report_feature(
    work: &Mesh,
    f: rims::RimFeature,
    heat_support: Option<f64>,
    to_input: &[u32],
) -> Feature {
    let c = centroid(work, &f.vertices);
    let mut vertices: Vec<u32> = f.vertices.iter().map(|&v| to_input[v as usize]).collect();
    vertices.sort_unstable();
    let mut direction = f.direction;
    if f.through && !rims::canonical(direction) {
        direction = [-direction[0], -direction[1], -direction[2]];
    }
    Feature {
        id: 0,
        kind: f.kind,
        through: f.through,
        direction,
        height: f.height,
        centroid: c,
        base_point: f.base_point,
        cross_section: CrossSection {
            shape: f.profile.shape.to_string(),
            area: f.profile.area,
            dimensions: f.profile.dimensions,
            outline: f.outline,
        },
        vertices,
        // The rim's agreement with the kind, weighed down by a quarter when the heat
        // islands do not cover the feature.
        confidence: f.rim_agreement * heat_support.map_or(1.0, |s| 0.75 + 0.25 * s),
    }
}

/// Orders features independently of the mesh's numbering (by kind, then base point rounded to
/// 1e-6 of the coordinates' scale) and numbers them.
fn sort_features(features: &mut [Feature]) {
    let key = |f: &Feature| {
        let r = |x: f64| (x * 1e6).round() as i64;
        (
            f.kind.as_str(),
            r(f.base_point[0]),
            r(f.base_point[1]),
            r(f.base_point[2]),
            r(f.height),
        )
    };
    features.sort_by(|a, b| key(a).cmp(&key(b)));
    for (i, f) in features.iter_mut().enumerate() {
        f.id = i;
    }
}

/// What stages 1 to 4 give the feature stage.
struct HeatResult {
    /// Candidate islands of the multiscale filtering, over the working mesh's vertices.
    candidates: Vec<crate::filtering::Candidate>,
    /// For each working vertex, whether some candidate island holds it.
    in_island: Vec<bool>,
}

impl HeatResult {
    /// Fraction of `vertices` that lie in a heat island.
    fn support(&self, vertices: &[u32]) -> f64 {
        if vertices.is_empty() {
            return 0.0;
        }
        let k = vertices
            .iter()
            .filter(|&&v| self.in_island[v as usize])
            .count();
        k as f64 / vertices.len() as f64
    }
}

/// Stages 1 to 4 on each connected component of `work`: operator, spectrum, heat retention,
/// persistence clustering and multiscale filtering. Components are analysed separately (each
/// at its own unit area), as a disconnected operator would mix their time scales.
fn heat_stages(
    work: &Mesh,
    params: &Params,
    progress: &mut dyn Progress,
    timer: &mut Timer,
) -> Result<HeatResult, Error> {
    use crate::filtering::{FilterParams, filter};
    use crate::heat::{HeatParams, retention};
    use crate::laplacian::{Operator, OperatorParams};
    use crate::spectrum::{SpectrumError, SpectrumParams, smallest_eigenpairs};
    let (comp, n_comp) = crate::mesh::components(work);
    let mut candidates = Vec::new();
    let mut in_island = vec![false; work.n_vertices()];
    for c in 0..n_comp as u32 {
        let keep: Vec<bool> = comp.iter().map(|&x| x == c).collect();
        let (part, part_to_work) = work.submesh(&keep);
        if part.n_vertices() < 4 {
            continue;
        }
        // The heat runs on a refined copy when the part's mesh is too coarse or irregular to
        // carry a signature; `of_part[v]` is the refined vertex standing for part vertex v.
        let refined = refine(&part, params)?;
        timer.lap("refine");
        let (sub, of_part) = match &refined {
            Some(r) => (&r.mesh, r.input_to_output.clone()),
            None => (&part, (0..part.n_vertices() as u32).collect()),
        };
        let mut op_params = OperatorParams::default();
        op_params.intrinsic_delaunay = params.intrinsic_delaunay;
        let op = Operator::new(sub, &op_params)?;
        timer.lap("laplacian");
        let mut sp = SpectrumParams::default();
        sp.k = params.eigenpairs.min(sub.n_vertices());
        sp.seed = params.seed;
        sp.tol = params.eigen_tol;
        let base = c as f64 / n_comp as f64;
        // A stop asked for at any progress call counts, also at the solver's last one.
        let mut stop = false;
        let solved = smallest_eigenpairs(op.stiffness.as_ref(), &op.mass, &sp, &mut |f| {
            stop |= !progress.update("eigen", base + f / n_comp as f64);
            !stop
        });
        if stop {
            return Err(Error::Cancelled);
        }
        let spectrum = match solved {
            Ok(s) => s,
            Err(SpectrumError::Cancelled) => return Err(Error::Cancelled),
            Err(SpectrumError::NotConverged { partial, .. }) if partial.converged > 0 => {
                // Use the pairs that did converge: the heat kernel then starts later
                // (Retention::first_usable_time), which the report's timings show.
                let mut s = *partial;
                let k = s.converged;
                s.values.truncate(k);
                s
            }
            Err(e) => return Err(Error::Numerical(e.to_string())),
        };
        timer.lap("eigen");
        if !progress.update("heat", base) {
            return Err(Error::Cancelled);
        }
        let k = spectrum.values.len();
        let mut hp = HeatParams::default();
        hp.t_min = params.t_min;
        hp.t_max = params.t_max;
        hp.t_step = params.t_step;
        hp.mu = params.mu;
        let r = retention(
            &op.mass,
            &spectrum.values,
            spectrum.vectors.as_ref().subcols(0, k),
            &hp,
        )
        .map_err(|e| Error::Numerical(e.to_string()))?;
        timer.lap("heat");
        if !progress.update("cluster", base) {
            return Err(Error::Cancelled);
        }
        let adj = crate::mesh::Adjacency::new(sub);
        let mut fp = FilterParams::default();
        fp.levels = params.similarity_levels.clone();
        fp.report_level = params.similarity;
        // Back to the working mesh: a part vertex belongs to an island (or a cluster) when
        // the refined vertex standing for it does.
        let mut member = vec![u32::MAX; sub.n_vertices()];
        let mut tag = 0u32;
        let mut to_part = |set: &[u32]| -> Vec<u32> {
            tag += 1;
            for &v in set {
                member[v as usize] = tag;
            }
            (0..part.n_vertices())
                .filter(|&v| member[of_part[v] as usize] == tag)
                .map(|v| part_to_work[v])
                .collect()
        };
        for mut cand in filter(&adj, &sub.positions, &r.value, &fp).0 {
            cand.vertices = to_part(&cand.vertices);
            for cl in cand.clusters.iter_mut() {
                *cl = to_part(cl);
            }
            cand.tip = nearest(work, &cand.vertices, sub.positions[cand.tip as usize]);
            if cand.vertices.is_empty() {
                continue;
            }
            for &v in &cand.vertices {
                in_island[v as usize] = true;
            }
            candidates.push(cand);
        }
        timer.lap("cluster");
    }
    Ok(HeatResult {
        candidates,
        in_island,
    })
}

/// The working vertex of `set` nearest to `p` (`u32::MAX` for an empty set).
fn nearest(work: &Mesh, set: &[u32], p: [f64; 3]) -> u32 {
    set.iter()
        .copied()
        .min_by(|&a, &b| {
            let da = crate::mesh::norm(crate::mesh::sub(work.positions[a as usize], p));
            let db = crate::mesh::norm(crate::mesh::sub(work.positions[b as usize], p));
            da.total_cmp(&db)
        })
        .unwrap_or(u32::MAX)
}

/// Target edge length of the refinement: the user's, or 1/50 of the bounding-box diagonal.
fn target_edge(mesh: &Mesh, params: &Params) -> f64 {
    params
        .edge_length
        .unwrap_or_else(|| mesh.bbox().map_or(1.0, |b| b.diagonal()) / 50.0)
}

/// Refines `part` for the heat stages when [`Params::refine`] says so; `None` keeps it.
fn refine(part: &Mesh, params: &Params) -> Result<Option<crate::mesh::remesh::Remeshed>, Error> {
    use crate::mesh::remesh::{EdgeLength, RemeshParams, remesh};
    let target = target_edge(part, params);
    let needed = match params.refine {
        Refine::Never => false,
        Refine::Always => true,
        Refine::Auto => {
            let mut lengths: Vec<f64> = crate::mesh::Adjacency::new(part)
                .edges
                .iter()
                .map(|e| {
                    crate::mesh::norm(crate::mesh::sub(
                        part.positions[e[0] as usize],
                        part.positions[e[1] as usize],
                    ))
                })
                .collect();
            lengths.sort_by(f64::total_cmp);
            let q = |f: f64| lengths[((lengths.len() - 1) as f64 * f) as usize];
            q(0.5) > 2.0 * target || q(0.95) > 8.0 * q(0.05)
        }
    };
    if !needed {
        return Ok(None);
    }
    let mut rp = RemeshParams::default();
    rp.target_edge = EdgeLength::Absolute(target);
    remesh(part, &rp)
        .map(Some)
        .map_err(|e| Error::Numerical(format!("refinement failed: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heat::{HeatParams, Retention, retention};
    use crate::laplacian::{Operator, OperatorParams};
    use crate::mesh::remesh::{EdgeLength, RemeshParams, remesh};
    use crate::spectrum::{SpectrumParams, smallest_eigenpairs};

    /// Largest relative change of the retention values and the number of vertices whose
    /// retention level changed.
    fn retention_change(a: &Retention, b: &Retention) -> (f64, usize) {
        let dv = a
            .value
            .iter()
            .zip(&b.value)
            .map(|(x, y)| (x - y).abs() / y.abs().max(1e-300))
            .fold(0.0, f64::max);
        let dl = a.level.iter().zip(&b.level).filter(|(x, y)| x != y).count();
        (dv, dl)
    }

    /// The default eigen tolerance is loose for the solver but exact for stage 2: on a part
    /// with pockets and a boss, remeshed to about 3,000 vertices, the retention it gives
    /// matches the one from a spectrum converged to 1e-10 (no level moves, values to 1e-6),
    /// while a tolerance of 1e-1 visibly does not (so the comparison can tell).
    #[test]
    fn the_default_eigen_tolerance_gives_the_retention_of_a_tight_spectrum() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/fixtures/combo/two_pockets_boss.raw.ply"
        );
        let part = crate::read_mesh(std::path::Path::new(path)).expect("fixture");
        let mut rp = RemeshParams::default();
        rp.target_edge = EdgeLength::Absolute(2.1);
        let fine = remesh(&part, &rp).expect("remesh").mesh;
        assert!(
            (2000..5000).contains(&fine.n_vertices()),
            "{}",
            fine.n_vertices()
        );
        let op = Operator::new(&fine, &OperatorParams::default()).expect("operator");
        let heat = |tol: f64| {
            let mut sp = SpectrumParams::default();
            sp.tol = tol;
            let s = smallest_eigenpairs(op.stiffness.as_ref(), &op.mass, &sp, &mut |_| true)
                .expect("eigenpairs");
            assert_eq!(s.converged, 300);
            retention(
                &op.mass,
                &s.values,
                s.vectors.as_ref(),
                &HeatParams::default(),
            )
            .expect("retention")
        };
        let tight = heat(1e-10);
        let (dv, dl) = retention_change(&heat(Params::default().eigen_tol), &tight);
        assert!(
            dv < 1e-6 && dl == 0,
            "value change {dv:e}, {dl} levels changed"
        );
        let (dv, _) = retention_change(&heat(1e-1), &tight);
        assert!(
            dv > 1e-6,
            "a 1e-1 spectrum changed the values by only {dv:e}"
        );
    }
}
