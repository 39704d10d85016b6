//! The whole method, mesh in, report out: the one entry point that the command line, the C ABI
//! and the FreeCAD add-on call, and [`heat_signature`], stages 1 and 2 as recognition runs
//! them, which `shape-terra heat` and `shape-terra spectrum` call too.
//!
//! The parameters are the tree of [`crate::params`]: each stage takes its own part of it.

use crate::features::patches::Patches;
use crate::features::stock::Stock;
use crate::features::tolerances::Tolerances;
use crate::features::{ambiguity, breakout, centroid, classify, rims};
use crate::filtering::filter;
use crate::heat::{HeatError, Retention, retention};
use crate::io::{ReadError, ReadOptions};
use crate::laplacian::{Operator, OperatorError};
use crate::mesh::remesh::{RemeshError, Remeshed};
use crate::mesh::{Mesh, MeshError};
use crate::report::{CrossSection, Feature, InputInfo, Report, SCHEMA};
use crate::spectrum::{Spectrum, SpectrumError, smallest_eigenpairs};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

pub use crate::params::{HeatStages, Method, ParamError, Params, Refine, RefineParams};

/// Why a recognition failed. Each variant keeps the stage's own error, so a host can tell a
/// non-manifold input ([`Error::Remesh`], [`Error::Mesh`]) from a solver failure
/// ([`Error::Spectrum`]); [`Error::is_invalid_mesh`] sorts them.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The mesh file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The mesh cannot be analysed.
    #[error("invalid mesh: {0}")]
    Mesh(#[from] MeshError),
    /// The refinement before the heat stages refused the mesh (non-manifold edges or
    /// vertices, inconsistent orientation: vertex indices are the input's) or its parameters.
    #[error("refinement: {0}")]
    Remesh(#[from] RemeshError),
    /// The operator could not be built.
    #[error("operator: {0}")]
    Operator(#[from] OperatorError),
    /// The eigen solver failed (no pair converged, a factorisation failed, an eigenvalue was
    /// skipped).
    #[error("eigen solver: {0}")]
    Spectrum(SpectrumError),
    /// The heat stage failed.
    #[error("heat: {0}")]
    Heat(#[from] HeatError),
    /// A parameter is out of range.
    #[error("invalid parameter: {0}")]
    InvalidParams(String),
    /// The progress callback asked to stop.
    #[error("cancelled")]
    Cancelled,
}

impl From<SpectrumError> for Error {
    fn from(e: SpectrumError) -> Self {
        match e {
            SpectrumError::Cancelled => Error::Cancelled,
            e => Error::Spectrum(e),
        }
    }
}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Error::InvalidParams(e.0)
    }
}

impl Error {
    /// Whether the input mesh itself is at fault (as opposed to a parameter, a solver or the
    /// reader): invalid geometry or indices, or a topology the refinement cannot take.
    pub fn is_invalid_mesh(&self) -> bool {
        match self {
            Error::Mesh(_) | Error::Operator(_) => true,
            Error::Remesh(e) => matches!(
                e,
                RemeshError::Mesh(_)
                    | RemeshError::NonManifoldEdge { .. }
                    | RemeshError::NonManifoldVertex { .. }
                    | RemeshError::InconsistentOrientation { .. }
            ),
            _ => false,
        }
    }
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
    recognize_file_with(path, &ReadOptions::default(), params, progress)
}

/// Reads `path` with `options` (e.g. a weld tolerance) and recognizes its features; the
/// report's `input.path` and `timings_ms.read` are filled.
pub fn recognize_file_with(
    path: &Path,
    options: &ReadOptions,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<Report, Error> {
    read_and_recognize(path, options, params, progress).map(|(_, r)| r.report)
}

/// [`recognize_file_with`], also returning the mesh read and the heat signature used (for
/// outputs drawn on them: the command line's coloured and heat PLYs).
pub fn read_and_recognize(
    path: &Path,
    options: &ReadOptions,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<(Mesh, Recognized), Error> {
    params.check()?;
    if !progress.update("read", 0.0) {
        return Err(Error::Cancelled);
    }
    let t = Instant::now();
    let crate::io::MeshRead { mesh, warnings } = crate::io::read_mesh_warned(path, options)?;
    let read_ms = t.elapsed().as_millis() as u64;
    let mut recognized = recognize_with_signature(&mesh, params, progress)?;
    let report = &mut recognized.report;
    // What the reader skipped or assumed comes first.
    report.warnings.splice(0..0, warnings);
    report.input.path = path.display().to_string();
    report.timings_ms.insert("read".into(), read_ms);
    Ok((mesh, recognized))
}

/// Recognizes the features of `mesh`.
pub fn recognize(
    mesh: &Mesh,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<Report, Error> {
    recognize_with_signature(mesh, params, progress).map(|r| r.report)
}

/// What [`recognize_with_signature`] gives: the report, and the heat signature it used.
pub struct Recognized {
    /// The report.
    pub report: Report,
    /// The working mesh the stages analysed.
    pub working: WorkingMesh,
    /// Stages 1 and 2 as recognition computed them; `None` when the heat stages were skipped.
    pub signature: Option<Signature>,
}

/// [`recognize`], also returning the heat signature it used (to write it out, e.g. the
/// command line's `recognize --heat`, as `shape-terra heat` does).
pub fn recognize_with_signature(
    mesh: &Mesh,
    params: &Params,
    progress: &mut dyn Progress,
) -> Result<Recognized, Error> {
    recognize_ordered(mesh, params, progress, SPATIAL_ORDER_MIN_VERTICES)
}

/// [`recognize_with_signature`] with the working mesh renumbered along a space-filling curve
/// from `order_min` vertices on ([`SPATIAL_ORDER_MIN_VERTICES`]).
fn recognize_ordered(
    mesh: &Mesh,
    params: &Params,
    progress: &mut dyn Progress,
    order_min: usize,
) -> Result<Recognized, Error> {
    params.check()?;
    let mut timer = Timer::new();
    let working = working_mesh_ordered(mesh, params.region.as_deref(), order_min)?;
    let (work, to_input) = (&working.mesh, &working.to_input);
    timer.lap("read");
    let mut warnings = working.warnings.clone();
    let (units, units_warning) = units_of(work, params);
    warnings.extend(units_warning);
    // The rims method reads the part's faces first: whether the heat stages can change its
    // answer depends on what the faces leave open.
    let rim_features = (params.method == Method::Rims).then(|| {
        let fp = &params.features;
        let patches = Patches::new(work, fp.smooth_angle_deg, fp.planar_tolerance_deg);
        let edge = crate::mesh::adjacency::EdgeLengths::of(work).median();
        let diagonal = work.bbox().map_or(0.0, |b| b.diagonal());
        let tol = Tolerances::new(patches.noise, edge, diagonal);
        let stock = Stock::of(work, &patches, &tol);
        let mut found = rims::find(work, &patches, fp, working.part_area);
        let unexplained = |found: &[rims::RimFeature]| {
            let regions = ambiguity::unexplained_regions(work, &patches, found);
            let open: Vec<ambiguity::Region> =
                ambiguity::open_regions(&regions, &fp.ambiguity, edge, working.part_area)
                    .cloned()
                    .collect();
            // The rounding the mesh gives every edge: strips no face or feature explains.
            let rounding = ambiguity::edge_rounding(regions.iter(), &open);
            (regions, open, rounding)
        };
        let (mut regions, mut open, rounding) = unexplained(&found);
        let tol = tol.with_rounding(rounding);
        // What the stock's faces and the rims leave: cuts through the stock, edge treatments.
        if let Some(stock) = &stock {
            let cuts = breakout::find(
                work,
                &patches,
                stock,
                &tol,
                &found,
                fp.max_area_fraction * working.part_area,
                crate::geom::SharpAngle::new(fp.planar_tolerance_deg),
            );
            if !cuts.is_empty() {
                found.extend(cuts);
                rims::set_parents(&patches, &mut found);
                (regions, open, _) = unexplained(&found);
            }
        }
        // Blends no larger than the rounding the mesh gives every edge are that rounding.
        if rounding > 0.0 {
            for f in found.iter_mut() {
                if let Some(b) = f.blends.as_mut() {
                    b.retain(|b| b.size > ambiguity::MIN_BLEND_OVER_ROUNDING * rounding);
                }
            }
        }
        let unexplained: f64 = regions.iter().map(|r| r.area).sum();
        (found, open, unexplained, patches, stock, tol)
    });
    timer.lap("features");
    let stages = if params.skip_heat {
        HeatStages::Never
    } else {
        params.heat_stages
    };
    let skip_reason = match (&rim_features, stages) {
        (None, _) | (Some(_), HeatStages::Always) => None,
        (Some(_), HeatStages::Never) => Some(
            "the heat stages did not run (skip_heat or heat_stages never): each feature's \
             confidence is its rim's agreement alone"
                .to_string(),
        ),
        (Some((_, open, unexplained, ..)), HeatStages::Auto) => open.is_empty().then(|| {
            let share = 100.0 * unexplained / working.part_area.max(f64::MIN_POSITIVE);
            let rest = if share >= 0.005 {
                format!(", but for {share:.2}% of its area in strips too narrow to hold one")
            } else {
                String::new()
            };
            format!(
                "the heat stages did not run (heat_stages auto): every triangle of the part \
                 lies on a fitted plane, cylinder or sphere or in a recognized feature{rest}, \
                 so they could not change the features; each feature's confidence is its \
                 rim's agreement alone (heat_stages always runs them)"
            )
        }),
    };
    let signature = if let Some(reason) = skip_reason {
        warnings.push(reason);
        None
    } else {
        match heat_signature(&working, params, Upto::Retention, progress) {
            Ok(s) => Some(s),
            // The rims method needs the heat stages for its confidence only: a part they
            // cannot take (a vertex where the part touches itself, which the refinement
            // refuses; a solver that converges on nothing) is still recognized, and the
            // report says why the confidence lacks them. The paper's method needs them.
            Err(e)
                if params.method == Method::Rims
                    && !matches!(e, Error::Cancelled | Error::InvalidParams(_)) =>
            {
                warnings.push(format!(
                    "the heat stages failed ({e}): each feature's confidence is its rim's \
                     agreement alone"
                ));
                None
            }
            Err(e) => return Err(e),
        }
    };
    let heat = match &signature {
        Some(signature) => {
            for (stage, ms) in &signature.timings_ms {
                *timer.timings.entry(stage.clone()).or_insert(0) += ms;
            }
            if !progress.update("cluster", 0.0) {
                return Err(Error::Cancelled);
            }
            timer.start = Instant::now();
            let h = islands(work, signature, params);
            timer.lap("cluster");
            Some(h)
        }
        None => None,
    };
    if !progress.update("features", 0.0) {
        return Err(Error::Cancelled);
    }
    let mut base = None;
    let mut classified: Option<(Option<Stock>, Tolerances)> = None;
    let mut features: Vec<Feature> = match params.method {
        Method::Rims => {
            let (found, open, _, patches, stock, tol) =
                rim_features.expect("the rims method read its faces");
            let triangle_map = working.triangle_map(mesh);
            // The stock: the faces no feature holds.
            let mut claimed = vec![false; patches.patches.len()];
            for f in &found {
                for &t in &f.triangles {
                    claimed[patches.of_triangle[t as usize] as usize] = true;
                }
            }
            if let Some(s) = &stock {
                let mut b = s.base(work, &patches, &claimed, &tol);
                b.triangles.side = triangle_map.input(work, &b.triangles.side);
                b.triangles.end = triangle_map.input(work, &b.triangles.end);
                base = Some(b);
            }
            classified = Some((stock, tol));
            let mut out: Vec<Feature> = found
                .into_iter()
                .map(|f| {
                    let support = heat.as_ref().map(|h| h.support(&f.vertices));
                    to_report_feature(work, f, support, to_input, &triangle_map)
                })
                .collect();
            // Surface the faces leave open: the heat islands propose, the region measures.
            if let (Some(sig), false) = (&signature, open.is_empty()) {
                let (_, retention) = sig.per_working_vertex(work.n_vertices());
                for region in &open {
                    if let Some(f) = ambiguity::propose(work, &patches, region, &retention) {
                        warnings.push(format!(
                            "a {} was found by the heat signature on surface no fitted face or \
                             rim explains (its retention differs from its rim's by {:.0}%); \
                             its direction is the normal of the plane through its rim, its \
                             height the surface's extent from that plane",
                            f.kind.as_str(),
                            100.0 * f.contrast,
                        ));
                        out.push(open_report_feature(work, f, to_input));
                    }
                }
            }
            out
        }
        Method::Paper => {
            let h = heat
                .as_ref()
                .expect("the paper's method runs the heat stages");
            h.candidates
                .iter()
                .filter_map(|c| crate::features::paper::feature(work, c, to_input))
                .collect()
        }
    };
    for f in features.iter_mut() {
        f.vertices = working.input_vertices(&f.vertices);
    }
    let scale = work.bbox().map_or(1.0, |b| b.diagonal());
    drop_unmeasured(&mut features, scale, &mut warnings);
    sort_features(&mut features, scale);
    let mut patterns = Vec::new();
    if let Some((stock, tol)) = &classified {
        classify::classify(
            &mut features,
            &mesh.positions,
            stock.as_ref(),
            tol,
            units == crate::params::Units::Mm,
        );
        patterns = crate::features::patterns::find(&features, scale, tol.noise);
    }
    timer.lap("features");
    let mut in_feature = vec![false; mesh.n_vertices()];
    for f in &features {
        for &v in &f.vertices {
            in_feature[v as usize] = true;
        }
    }
    let leftover = working
        .input_vertices(to_input)
        .into_iter()
        .filter(|&v| !in_feature[v as usize])
        .collect();
    if let Some(sig) = &signature {
        for c in sig.components.iter().filter(|c| c.refined) {
            let (n_heat, n_part) = (c.heat_mesh.n_vertices(), c.to_work.len());
            let what = if n_heat < n_part {
                "a proxy mesh"
            } else {
                "a refined copy"
            };
            warnings.push(format!(
                "the heat stages ran on {what} of a part ({n_heat} vertices for its \
                 {n_part}): each vertex takes the retention of the vertex standing for it; \
                 faces, rims and measures use the part itself"
            ));
        }
        if sig.skipped > 0 {
            warnings.push(format!(
                "{} connected components under a thousandth of the part's area carry no heat \
                 signature (too small to be worth their solve)",
                sig.skipped
            ));
        }
        for c in sig.components.iter().filter(|c| !c.complete) {
            warnings.push(format!(
                "only {} of {} eigenpairs converged on a part; its heat kernel uses those",
                c.spectrum.values.len(),
                c.asked
            ));
        }
    }
    let report = Report {
        schema: SCHEMA.to_string(),
        input: InputInfo {
            path: String::new(),
            vertices: mesh.n_vertices(),
            faces: mesh.n_faces(),
            units: units.name().into(),
        },
        params: params.to_json(),
        features,
        leftover,
        timings_ms: timer.timings,
        warnings,
        base,
        patterns,
    };
    Ok(Recognized {
        report,
        working,
        signature,
    })
}

/// Working-mesh vertices as the input's, ascending.
fn input_ids(vertices: &[u32], to_input: &[u32]) -> Vec<u32> {
    let mut out: Vec<u32> = vertices.iter().map(|&v| to_input[v as usize]).collect();
    out.sort_unstable();
    out
}

/// A measured profile and its outline (on the host) as the report's cross-section.
fn cross_section(
    profile: crate::features::profile::Profile,
    outline: Vec<[f64; 3]>,
) -> CrossSection {
    CrossSection {
        shape: profile.shape.to_string(),
        area: profile.area,
        dimensions: profile.dimensions,
        outline,
    }
}

/// A feature on open surface ([`ambiguity::propose`]) as a report feature over the input's
/// vertices.
fn open_report_feature(work: &Mesh, f: ambiguity::OpenFeature, to_input: &[u32]) -> Feature {
    Feature {
        id: 0,
        kind: f.kind,
        through: false,
        direction: f.direction,
        height: f.height,
        centroid: centroid(work, &f.vertices),
        base_point: f.base_point,
        cross_section: cross_section(f.profile, f.outline),
        vertices: input_ids(&f.vertices, to_input),
        // The heat contrast that proposed it, over twice the least one that would (so 0.5 at
        // the threshold, 1 from twice it).
        confidence: (f.contrast / (2.0 * ambiguity::MIN_HEAT_CONTRAST)).clamp(0.0, 1.0),
        host: Some(crate::report::Host {
            shape: "plane".into(),
            ..Default::default()
        }),
        draft_deg: None,
        blends: None,
        parent: None,
        // Smooth, without walls or a sharp rim: what the faces could not explain.
        class: Some(match f.kind {
            crate::report::FeatureKind::Protrusion => crate::report::FeatureClass::Bump,
            _ => crate::report::FeatureClass::Dimple,
        }),
        open_ends: None,
        hole: None,
        blend: None,
        triangles: None,
    }
}

/// A rim feature of the working mesh as a report feature over the input's vertices.
fn to_report_feature(
    work: &Mesh,
    f: rims::RimFeature,
    heat_support: Option<f64>,
    to_input: &[u32],
    triangle_map: &TriangleMap,
) -> Feature {
    let c = centroid(work, &f.vertices);
    let vertices = input_ids(&f.vertices, to_input);
    let mut direction = f.direction;
    if f.through && !rims::canonical(direction) {
        direction = [-direction[0], -direction[1], -direction[2]];
    }
    let has_blends = f.blends.as_ref().is_some_and(|b| !b.is_empty());
    let mut roles = classify::roles(work, &f.triangles, f.kind, direction, has_blends);
    for list in [
        &mut roles.wall,
        &mut roles.floor,
        &mut roles.cap,
        &mut roles.blend,
    ] {
        *list = triangle_map.input(work, list);
    }
    Feature {
        id: 0,
        kind: f.kind,
        through: f.through,
        direction,
        height: f.height,
        centroid: c,
        base_point: f.base_point,
        cross_section: cross_section(f.profile, f.outline),
        vertices,
        // The rim's agreement with the kind, weighed down by a quarter when the heat
        // islands do not cover the feature.
        confidence: f.rim_agreement * heat_support.map_or(1.0, |s| 0.75 + 0.25 * s),
        host: Some(report_host(&f.host, f.base_point)),
        draft_deg: f.draft_deg,
        blends: f.blends,
        // An index into the rim features for now; `sort_features` makes it an id.
        parent: f.parent,
        class: None,
        open_ends: None,
        hole: None,
        blend: f.edge_blend,
        triangles: Some(roles),
    }
}

/// A feature's host surface as the report gives it: its shape, and its axis and radius where
/// it has them; a cone's radius is the one at the feature's `base_point` (its mean radius over
/// the fitted face is a property of the face, not of the feature), with its apex and
/// half-angle.
fn report_host(
    host: &crate::features::surfaces::Surface,
    base_point: [f64; 3],
) -> crate::report::Host {
    use crate::features::surfaces::Surface;
    let (axis, radius, apex, half_angle_deg) = match *host {
        Surface::Cylinder { axis, radius, .. } => (Some(axis), Some(radius), None, None),
        Surface::Cone {
            apex,
            axis,
            half_angle,
            ..
        } => (
            Some(axis),
            host.radius_at(base_point),
            Some(apex),
            Some(half_angle.to_degrees()),
        ),
        _ => (None, host.radius(), None, None),
    };
    crate::report::Host {
        shape: host.name().into(),
        axis,
        radius,
        apex,
        half_angle_deg,
    }
}

/// The units of the report: the user's, or detected from the part's size (a bounding-box
/// diagonal under 1 reads as metres, with a warning: a machined part under 1 mm across is
/// implausible, one under 1 m is the common case; anything else as millimetres, the CAD
/// exporters' default, as centimetres and inches cannot be told from millimetres by size).
fn units_of(work: &Mesh, params: &Params) -> (crate::params::Units, Option<String>) {
    use crate::params::Units;
    if let Some(u) = params.units {
        return (u, None);
    }
    let diag = work.bbox().map_or(0.0, |b| b.diagonal());
    if diag > 0.0 && diag < 1.0 {
        (
            Units::M,
            Some(format!(
                "units not given: the part's bounding-box diagonal is {diag:.4}, under 1, so its \
                 coordinates are read as metres (a part under 1 mm across is implausible, one \
                 under 1 m common); every length in this report is in m (give units to say \
                 otherwise)"
            )),
        )
    } else {
        (Units::Mm, None)
    }
}

/// Drops a feature whose height is not above 1e-9 of the part's bounding-box diagonal (no
/// feature at all: a rim whose cap lies in its host), named in `warnings`. No fixture gives
/// one, in any units; the guard keeps an unforeseen degenerate rim out of the report.
fn drop_unmeasured(features: &mut Vec<Feature>, scale: f64, warnings: &mut Vec<String>) {
    features.retain(|f| {
        let flat = !(f.height > 1e-9 * scale);
        if flat {
            warnings.push(format!(
                "a {} at {:?} was dropped: its height {:e} is not positive at the part's scale",
                f.kind.as_str(),
                f.base_point,
                f.height
            ));
        }
        !flat
    });
}

/// Orders features independently of the mesh's numbering (by kind, then base point rounded to
/// 1e-6 of `scale`, the part's bounding-box diagonal, so that the order does not depend on the
/// units) and numbers them; `parent`, an index into the list as given, becomes the parent's
/// id.
fn sort_features(features: &mut [Feature], scale: f64) {
    let unit = 1e-6 * if scale > 0.0 { scale } else { 1.0 };
    let key = |f: &Feature| {
        let r = |x: f64| (x / unit).round() as i64;
        (
            f.kind.as_str(),
            r(f.base_point[0]),
            r(f.base_point[1]),
            r(f.base_point[2]),
            r(f.height),
        )
    };
    for (i, f) in features.iter_mut().enumerate() {
        f.id = i;
    }
    features.sort_by(|a, b| key(a).cmp(&key(b)));
    let mut new_id = vec![0; features.len()];
    for (i, f) in features.iter().enumerate() {
        new_id[f.id] = i;
    }
    for (i, f) in features.iter_mut().enumerate() {
        f.id = i;
        f.parent = f.parent.map(|p| new_id[p]);
    }
}

/// The mesh that the stages analyse: the input welded when it is an unwelded soup, with
/// degenerate and duplicate triangles dropped, restricted to the region of interest, unused
/// vertices removed, and its non-manifold edges and vertices split
/// ([`crate::mesh::manifold`]).
pub struct WorkingMesh {
    /// The mesh analysed.
    pub mesh: Mesh,
    /// For each vertex of [`Self::mesh`], its index in the input (for a welded vertex, the
    /// first input vertex of its weld; several working vertices stand for one input vertex
    /// where a non-manifold vertex was split).
    pub to_input: Vec<u32>,
    /// For each input vertex, the input vertex standing for it in [`Self::to_input`]: itself,
    /// or the first vertex of its weld ([`crate::mesh::weld::weld_soup`]).
    pub representative: Vec<u32>,
    /// Area of the whole input without its degenerate and duplicate triangles (not only the
    /// region's), in square mesh units: the scale of
    /// [`crate::features::FeatureParams::max_area_fraction`].
    pub part_area: f64,
    /// What was repaired to make the working mesh (a weld, split vertices and edges), for the
    /// report's `warnings`.
    pub warnings: Vec<String>,
}

/// Working-mesh triangles to the input's: each input triangle by its corners' weld
/// representatives ([`WorkingMesh::representative`]), which is what a working triangle's
/// corners map to ([`WorkingMesh::to_input`]).
pub struct TriangleMap {
    by_corners: std::collections::HashMap<[u32; 3], u32>,
    to_input: Vec<u32>,
}

impl TriangleMap {
    /// The input triangles of working triangles `triangles`, ascending; a working triangle with
    /// no input counterpart (none: repairs drop triangles, they do not make them) is left out.
    pub fn input(&self, work: &Mesh, triangles: &[u32]) -> Vec<u32> {
        let mut out: Vec<u32> = triangles
            .iter()
            .filter_map(|&t| {
                let mut k = work.triangles[t as usize].map(|v| self.to_input[v as usize]);
                k.sort_unstable();
                self.by_corners.get(&k).copied()
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

impl WorkingMesh {
    /// The map from this mesh's triangles to those of `input`, the mesh it was made from.
    pub fn triangle_map(&self, input: &Mesh) -> TriangleMap {
        let mut by_corners = std::collections::HashMap::with_capacity(input.n_faces());
        for (t, tri) in input.triangles.iter().enumerate().rev() {
            let mut k = tri.map(|v| self.representative[v as usize]);
            k.sort_unstable();
            by_corners.insert(k, t as u32);
        }
        TriangleMap {
            by_corners,
            to_input: self.to_input.clone(),
        }
    }

    /// Every input vertex that `vertices` (input vertices, as [`Self::to_input`] gives them)
    /// stand for, ascending and without repeats: a welded vertex brings every copy of it.
    pub fn input_vertices(&self, vertices: &[u32]) -> Vec<u32> {
        let mut picked = vec![false; self.representative.len()];
        for &v in vertices {
            picked[v as usize] = true;
        }
        (0..self.representative.len() as u32)
            .filter(|&v| picked[self.representative[v as usize] as usize])
            .collect()
    }
}

/// Meshes of at least this many vertices are renumbered along a space-filling curve before
/// analysis ([`crate::mesh::reorder`]): their arrays outgrow the caches, and a scattered
/// numbering (the remesher's, a merge of several exports) makes every neighbourhood walk a
/// chain of cache misses (a 1M-vertex part: 50.9 s as numbered by the remesher, 16.5 s
/// renumbered). Below it the input's order is kept, so results on small meshes are exactly
/// those of their own numbering; the stages' results do not depend on it beyond rounding
/// (tested on a fixture with the threshold at 0).
pub const SPATIAL_ORDER_MIN_VERTICES: usize = 100_000;

/// Validates `mesh` and builds the [`WorkingMesh`] of `region` (`None`: the whole mesh).
pub fn working_mesh(mesh: &Mesh, region: Option<&[u32]>) -> Result<WorkingMesh, Error> {
    working_mesh_ordered(mesh, region, SPATIAL_ORDER_MIN_VERTICES)
}

/// [`working_mesh`], renumbering along a space-filling curve from `order_min` vertices on.
fn working_mesh_ordered(
    mesh: &Mesh,
    region: Option<&[u32]>,
    order_min: usize,
) -> Result<WorkingMesh, Error> {
    crate::mesh::check(mesh)?;
    if let Some(region) = region {
        if let Some(&v) = region.iter().find(|&&v| v as usize >= mesh.n_vertices()) {
            return Err(Error::InvalidParams(format!(
                "region names vertex {v}, but the mesh has {} vertices",
                mesh.n_vertices()
            )));
        }
    }
    // `src` is the mesh the repairs work on: the input, or the input renumbered;
    // `input_to_src` takes an input vertex there.
    let ordered =
        (mesh.n_vertices() >= order_min).then(|| crate::mesh::reorder::spatially_ordered(mesh));
    let (src, input_to_src): (&Mesh, Vec<u32>) = match &ordered {
        Some(r) => {
            let mut inv = vec![0u32; mesh.n_vertices()];
            for (i, &v) in r.to_original.iter().enumerate() {
                inv[v as usize] = i as u32;
            }
            (&r.mesh, inv)
        }
        None => (mesh, (0..mesh.n_vertices() as u32).collect()),
    };
    let mut warnings = Vec::new();
    // An unwelded soup: welded at its coordinates' precision. `base` is the mesh welded (or
    // `src`), `to_base` each input vertex's vertex there, `base_to_input` the first input
    // vertex of each.
    let welded = crate::mesh::weld::weld_soup(src);
    let (base, src_to_base): (std::borrow::Cow<Mesh>, Option<Vec<u32>>) = match welded {
        Some(w) => {
            warnings.push(w.warning(mesh.n_vertices()));
            (std::borrow::Cow::Owned(w.mesh), Some(w.map))
        }
        None => (std::borrow::Cow::Borrowed(src), None),
    };
    let to_base: Vec<u32> = match &src_to_base {
        Some(map) => input_to_src.iter().map(|&s| map[s as usize]).collect(),
        None => input_to_src,
    };
    let mut base_to_input = vec![u32::MAX; base.n_vertices()];
    for (v, &b) in to_base.iter().enumerate().rev() {
        base_to_input[b as usize] = v as u32;
    }
    let representative: Vec<u32> = to_base.iter().map(|&b| base_to_input[b as usize]).collect();
    let cleaned = crate::mesh::validate::cleaned(&base);
    let mut keep = vec![region.is_none(); base.n_vertices()];
    for &v in region.unwrap_or(&[]) {
        keep[to_base[v as usize] as usize] = true;
    }
    let (work, to_cleaned) = cleaned.submesh(&keep);
    if work.n_faces() == 0 {
        return Err(Error::InvalidParams(
            "the region of interest holds no whole triangle".into(),
        ));
    }
    let split = crate::mesh::manifold::split_non_manifold(&work);
    if split.split_edges > 0 {
        let cut = if split.unpaired > 0 {
            format!(
                "; {} of their triangles had no partner of opposite orientation and were cut \
                 open along them",
                split.unpaired
            )
        } else {
            String::new()
        };
        warnings.push(format!(
            "{} non-manifold edges (used by more than two triangles) were split for analysis, \
             the triangles around each paired by orientation, each pair bounding one wedge of \
             material{cut}",
            split.split_edges
        ));
    }
    if split.copies > 0 {
        warnings.push(format!(
            "{} non-manifold vertices (where the part touches itself, or at the ends of split \
             edges) were split for analysis into {} copies, one per fan of triangles; results \
             are reported on the input's vertices",
            split.split_vertices,
            split.split_vertices + split.copies
        ));
    }
    let to_input = split
        .to_original
        .iter()
        .map(|&v| base_to_input[to_cleaned[v as usize] as usize])
        .collect();
    Ok(WorkingMesh {
        mesh: split.mesh,
        to_input,
        representative,
        part_area: cleaned.area(),
        warnings,
    })
}

/// How far [`heat_signature`] goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Upto {
    /// Stage 1: the operator and its smallest eigenpairs.
    Spectrum,
    /// Stages 1 and 2: also the retention level and value of every vertex.
    Retention,
}

/// Stages 1 and 2 on one connected component of the working mesh.
pub struct ComponentSignature {
    /// For each vertex of the component, its working-mesh vertex.
    pub to_work: Vec<u32>,
    /// The mesh the operator was built on: the component itself, or its refinement when
    /// [`Params::refine`] asked for one.
    pub heat_mesh: Mesh,
    /// Whether [`Self::heat_mesh`] is a refinement.
    pub refined: bool,
    /// For each vertex of the component, the vertex of [`Self::heat_mesh`] standing for it
    /// (itself when not refined).
    pub stand_in: Vec<u32>,
    /// The unit-area operator of [`Self::heat_mesh`].
    pub operator: Operator,
    /// The eigenpairs used: only those that converged when the solver stopped at its restart
    /// cap ([`Self::complete`] false).
    pub spectrum: Spectrum,
    /// How many eigenpairs were asked for (the parameter, capped at the vertex count).
    pub asked: usize,
    /// False when the solver stopped at its cap and fewer pairs converged than were asked.
    pub complete: bool,
    /// Stage 2 on [`Self::heat_mesh`]'s vertices, when asked for ([`Upto::Retention`]).
    pub retention: Option<Retention>,
}

/// What [`heat_signature`] computed, one entry per connected component of at least 4
/// vertices and a thousandth of the mesh's area (smaller ones carry no signature worth its
/// cost and are left out: each would be refined to thousands of vertices and solved on its
/// own, a second per stray piece, minutes on a soup).
pub struct Signature {
    /// The components analysed.
    pub components: Vec<ComponentSignature>,
    /// Components left out for their size (at least 4 vertices but under a thousandth of
    /// the mesh's area).
    pub skipped: usize,
    /// Milliseconds per stage ("refine", "laplacian", "eigen", "heat").
    pub timings_ms: BTreeMap<String, u64>,
}

impl Signature {
    /// The retention level and value of every working vertex through its stand-in; NaN for
    /// vertices of components left out. Needs [`Upto::Retention`].
    pub fn per_working_vertex(&self, n_work: usize) -> (Vec<f64>, Vec<f64>) {
        let mut level = vec![f64::NAN; n_work];
        let mut value = vec![f64::NAN; n_work];
        for c in &self.components {
            let Some(r) = &c.retention else { continue };
            for (v, &w) in c.to_work.iter().enumerate() {
                let s = c.stand_in[v] as usize;
                level[w as usize] = r.level[s];
                value[w as usize] = r.value[s];
            }
        }
        (level, value)
    }
}

/// Stages 1 and 2 of the method on each connected component of the working mesh, exactly as
/// [`recognize`] runs them: the component is refined when [`Params::refine`] says so, its
/// operator built ([`Params::operator`]), its smallest eigenpairs solved
/// ([`Params::spectrum`]) and, with [`Upto::Retention`], its retention computed
/// ([`Params::heat`]). Components are analysed separately, each at its own unit area, as a
/// disconnected operator would mix their time scales. `shape-terra heat` and `shape-terra
/// spectrum` call this too, so what they show is what recognition used.
///
/// A solver that stops at its restart cap with some converged pairs is not an error: those
/// pairs are used ([`ComponentSignature::complete`] is false; the heat kernel then starts
/// later, see [`Retention::first_usable_time`]). A refinement error names the input's own
/// vertices.
pub fn heat_signature(
    working: &WorkingMesh,
    params: &Params,
    upto: Upto,
    progress: &mut dyn Progress,
) -> Result<Signature, Error> {
    components_signature(&working.mesh, params, upto, progress).map_err(|e| match e {
        Error::Remesh(r) => Error::Remesh(renumbered(r, &working.to_input)),
        other => other,
    })
}

/// [`heat_signature`] with errors in the numbering of `work`.
fn components_signature(
    work: &Mesh,
    params: &Params,
    upto: Upto,
    progress: &mut dyn Progress,
) -> Result<Signature, Error> {
    params.check()?;
    let mut timer = Timer::new();
    let (comp, n_comp) = crate::mesh::components(work);
    let mut components = Vec::new();
    let total_area = work.area();
    let mut skipped = 0;
    for c in 0..n_comp as u32 {
        let keep: Vec<bool> = comp.iter().map(|&x| x == c).collect();
        let (part, to_work) = work.submesh(&keep);
        if part.n_vertices() < 4 {
            continue;
        }
        if n_comp > 1 && part.area() < 1e-3 * total_area {
            skipped += 1;
            continue;
        }
        let refined = refine(&part, params).map_err(|e| Error::Remesh(renumbered(e, &to_work)))?;
        timer.lap("refine");
        let (heat_mesh, stand_in, is_refined) = match refined {
            Some(r) => (r.mesh, r.input_to_output, true),
            None => {
                let identity = (0..part.n_vertices() as u32).collect();
                (part, identity, false)
            }
        };
        let operator = Operator::new(&heat_mesh, &params.operator)?;
        timer.lap("laplacian");
        let mut sp = params.spectrum.clone();
        sp.k = sp.k.min(heat_mesh.n_vertices());
        let base = c as f64 / n_comp as f64;
        // A stop asked for at any progress call counts, also at the solver's last one.
        let mut stop = false;
        let solved =
            smallest_eigenpairs(operator.stiffness.as_ref(), &operator.mass, &sp, &mut |f| {
                stop |= !progress.update("eigen", base + f / n_comp as f64);
                !stop
            });
        if stop {
            return Err(Error::Cancelled);
        }
        let (spectrum, complete) = match solved {
            Ok(s) => (s, true),
            Err(SpectrumError::NotConverged { partial, .. }) if partial.converged > 0 => {
                let mut s = *partial;
                let k = s.converged;
                s.values.truncate(k);
                s.vectors = s.vectors.as_ref().subcols(0, k).to_owned();
                s.residuals.truncate(k);
                (s, false)
            }
            Err(e) => return Err(Error::from(e)),
        };
        timer.lap("eigen");
        let retention = match upto {
            Upto::Spectrum => None,
            Upto::Retention => {
                if !progress.update("heat", base) {
                    return Err(Error::Cancelled);
                }
                let r = retention(
                    &operator.mass,
                    &spectrum.values,
                    spectrum.vectors.as_ref(),
                    &params.heat,
                )?;
                timer.lap("heat");
                Some(r)
            }
        };
        components.push(ComponentSignature {
            to_work,
            heat_mesh,
            refined: is_refined,
            stand_in,
            operator,
            spectrum,
            asked: sp.k,
            complete,
            retention,
        });
    }
    Ok(Signature {
        components,
        skipped,
        timings_ms: timer.timings,
    })
}

/// A refinement error with its vertex indices taken through `to_outer` (component to working
/// mesh, working mesh to input).
fn renumbered(e: RemeshError, to_outer: &[u32]) -> RemeshError {
    let m = |v: u32| to_outer.get(v as usize).copied().unwrap_or(v);
    match e {
        RemeshError::NonManifoldEdge { a, b, faces } => RemeshError::NonManifoldEdge {
            a: m(a),
            b: m(b),
            faces,
        },
        RemeshError::InconsistentOrientation { a, b } => {
            RemeshError::InconsistentOrientation { a: m(a), b: m(b) }
        }
        RemeshError::NonManifoldVertex { vertex } => {
            RemeshError::NonManifoldVertex { vertex: m(vertex) }
        }
        other => other,
    }
}

/// What stages 3 and 4 give the feature stage.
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

/// Stages 3 and 4 on each component of a signature: persistence clustering and multiscale
/// filtering on the heat mesh, the islands taken back to the working mesh.
fn islands(work: &Mesh, signature: &Signature, params: &Params) -> HeatResult {
    let mut candidates = Vec::new();
    let mut in_island = vec![false; work.n_vertices()];
    for c in &signature.components {
        let Some(r) = &c.retention else { continue };
        let sub = &c.heat_mesh;
        let adj = crate::mesh::Adjacency::new(sub);
        // Back to the working mesh: a component vertex belongs to an island (or a cluster)
        // when the heat-mesh vertex standing for it does.
        let mut member = vec![u32::MAX; sub.n_vertices()];
        let mut tag = 0u32;
        let mut to_work = |set: &[u32]| -> Vec<u32> {
            tag += 1;
            for &v in set {
                member[v as usize] = tag;
            }
            (0..c.to_work.len())
                .filter(|&v| member[c.stand_in[v] as usize] == tag)
                .map(|v| c.to_work[v])
                .collect()
        };
        for mut cand in filter(&adj, &sub.positions, &r.value, &params.filtering).0 {
            cand.vertices = to_work(&cand.vertices);
            for cl in cand.clusters.iter_mut() {
                *cl = to_work(cl);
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
    }
    HeatResult {
        candidates,
        in_island,
    }
}

/// The working vertex of `set` nearest to `p` (`u32::MAX` for an empty set).
fn nearest(work: &Mesh, set: &[u32], p: [f64; 3]) -> u32 {
    set.iter()
        .copied()
        .min_by(|&a, &b| {
            let da = crate::geom::norm(crate::geom::sub(work.positions[a as usize], p));
            let db = crate::geom::norm(crate::geom::sub(work.positions[b as usize], p));
            da.total_cmp(&db)
        })
        .unwrap_or(u32::MAX)
}

/// Target edge length of the refinement: the user's, or 1/50 of the bounding-box diagonal.
fn target_edge(mesh: &Mesh, params: &Params) -> f64 {
    params
        .refine
        .edge_length
        .unwrap_or_else(|| mesh.bbox().map_or(1.0, |b| b.diagonal()) / 50.0)
}

/// The mesh the heat stages run on for `part`, when it is not `part` itself: a refinement of
/// a part too coarse or too irregular to carry a heat signature, or a proxy of a part finer
/// than [`RefineParams::max_vertices`] (see there why the proxy loses nothing); `None` keeps
/// `part`.
fn refine(part: &Mesh, params: &Params) -> Result<Option<Remeshed>, RemeshError> {
    use crate::mesh::remesh::{EdgeLength, Pinning, RemeshParams, remesh};
    let mut target = target_edge(part, params);
    let cap = params.refine.max_vertices;
    let mut rp = RemeshParams::default();
    match params.refine.mode {
        Refine::Never => return Ok(None),
        Refine::Always => {}
        Refine::Auto => {
            // The edge that gives about `cap` vertices: an equilateral mesh of edge h has
            // 2 A / (sqrt(3) h^2) vertices, and the remesher's edges come out about 8% shorter
            // than its target (measured in the stages bench).
            let capped =
                (cap > 0).then(|| 1.08 * (2.0 * part.area() / (3f64.sqrt() * cap as f64)).sqrt());
            if cap > 0 && part.n_vertices() > cap {
                // A proxy: coarser than the part. Only corners are pinned, so the feature
                // lines of a dense mesh may be coarsened too.
                target = target.max(capped.unwrap_or(target));
                rp.pin = Pinning::Corners;
            } else {
                let q = crate::mesh::EdgeLengths::of(part);
                let coarse = q.quantile(0.5) > 2.0 * target;
                let irregular = q.quantile(0.95) > 8.0 * q.quantile(0.05);
                if !(coarse || irregular) {
                    return Ok(None);
                }
                if let Some(h) = capped {
                    target = target.max(h);
                }
            }
        }
    }
    rp.target_edge = EdgeLength::Absolute(target);
    remesh(part, &rp).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heat::{HeatParams, Retention, retention};
    use crate::laplacian::{Operator, OperatorParams};
    use crate::mesh::remesh::{EdgeLength, RemeshParams, remesh};
    use crate::spectrum::{SpectrumParams, smallest_eigenpairs};

    /// Largest difference between two JSON values' numbers at the same place (keys and
    /// array lengths must agree, other values be equal), and where; `skip` keys are left out.
    fn json_diff(
        a: &serde_json::Value,
        b: &serde_json::Value,
        skip: &[&str],
        at: &str,
    ) -> (f64, String) {
        use serde_json::Value;
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                (
                    (x - y).abs() / x.abs().max(y.abs()).max(1.0),
                    at.to_string(),
                )
            }
            (Value::Array(x), Value::Array(y)) => {
                assert_eq!(x.len(), y.len(), "length at {at}");
                x.iter()
                    .zip(y)
                    .enumerate()
                    .map(|(i, (x, y))| json_diff(x, y, skip, &format!("{at}[{i}]")))
                    .fold((0.0, String::new()), |m, d| if d.0 > m.0 { d } else { m })
            }
            (Value::Object(x), Value::Object(y)) => {
                let keys = |o: &serde_json::Map<String, Value>| {
                    o.keys()
                        .filter(|k| !skip.contains(&k.as_str()))
                        .cloned()
                        .collect::<Vec<_>>()
                };
                assert_eq!(keys(x), keys(y), "keys at {at}");
                keys(x)
                    .iter()
                    .map(|k| json_diff(&x[k], &y[k], skip, &format!("{at}.{k}")))
                    .fold((0.0, String::new()), |m, d| if d.0 > m.0 { d } else { m })
            }
            _ => {
                assert_eq!(a, b, "at {at}");
                (0.0, String::new())
            }
        }
    }

    /// Renumbering the working mesh along a space-filling curve (which meshes from
    /// [`SPATIAL_ORDER_MIN_VERTICES`] on get) changes no feature: on a 17k-vertex fixture,
    /// whose heat stages run on a proxy, recognized with the renumbering forced and without,
    /// the features have the same kinds, vertices and measures (to rounding). The confidence
    /// comes from the proxy, which the remesher builds in the order of its input, and may move
    /// a little.
    #[test]
    fn renumbering_the_working_mesh_changes_no_feature() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/fixtures/combo/two_pockets_boss.uniform1.ply"
        );
        let part = crate::read_mesh(std::path::Path::new(path)).expect("fixture");
        assert!(part.n_vertices() > Params::default().refine.max_vertices);
        let run = |order_min: usize| {
            let r = recognize_ordered(&part, &Params::default(), &mut Silent, order_min)
                .expect("recognize");
            (r.report, r.working.to_input)
        };
        let (plain, plain_order) = run(usize::MAX);
        let (ordered, new_order) = run(0);
        assert_ne!(plain_order, new_order, "the renumbering changed nothing");
        assert!(!plain.features.is_empty());
        let a = serde_json::to_value(&plain.features).unwrap();
        let b = serde_json::to_value(&ordered.features).unwrap();
        let (d, at) = json_diff(&a, &b, &["confidence", "outline"], "features");
        assert!(d < 1e-9, "features differ by {d:e} at {at}");
        // An outline is a closed polygon: the same points in the same cyclic order, from
        // whichever vertex the walk around the rim started at.
        let near = |p: [f64; 3], q: [f64; 3]| crate::geom::norm(crate::geom::sub(p, q)) < 1e-9;
        for (x, y) in plain.features.iter().zip(&ordered.features) {
            let (p, q) = (&x.cross_section.outline, &y.cross_section.outline);
            assert_eq!(p.len(), q.len());
            let n = p.len();
            let same = (0..n.max(1)).any(|r| (0..n).all(|i| near(p[i], q[(i + r) % n])));
            assert!(same, "outline of feature {} differs", x.id);
            assert!(
                (x.confidence - y.confidence).abs() < 0.1,
                "confidence {} vs {}",
                x.confidence,
                y.confidence
            );
        }
        assert_eq!(plain.leftover, ordered.leftover);
    }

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
        let (dv, dl) = retention_change(&heat(Params::default().spectrum.tol), &tight);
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
