//! The recognition's parameters on the command line, shared by `recognize`, `heat` and
//! `spectrum`: a flag for each common parameter and `--param NAME=VALUE` for every one. All of
//! them go through the library's `Params::set_json`, so names, checks and defaults are the
//! library's (the help text reads its defaults from `Params::default()`).

use crate::common::CliError;
use shape_terra::Params;

/// `"{text} [default: {the library's default of name}]"`, for the help text.
fn with_default(text: &str, name: &str) -> String {
    let value = Params::default().to_json().remove(name);
    let shown = match value {
        Some(serde_json::Value::Null) | None => "chosen from the mesh".to_string(),
        Some(v) => show(&v),
    };
    format!("{text} [default: {shown}]")
}

/// A JSON value as a user types it: `4` not `4.0`, lists comma separated, strings bare.
fn show(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => x.to_string(),
            _ => n.to_string(),
        },
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Array(a) => a.iter().map(show).collect::<Vec<_>>().join(","),
        other => other.to_string(),
    }
}

/// The parameter flags.
#[derive(Debug, Clone, clap::Args)]
pub struct ParamArgs {
    #[arg(long, visible_alias = "k", value_name = "N",
          help = with_default("Number of smallest eigenpairs of the heat kernel", "eigenpairs"))]
    pub eigenpairs: Option<usize>,
    #[arg(long, visible_alias = "tol", value_name = "TOL",
          help = with_default("Relative residual tolerance of the eigenpairs", "eigen_tol"))]
    pub eigen_tol: Option<f64>,
    #[arg(long, value_name = "T",
          help = with_default("First time of the retention record, at unit surface area", "t_min"))]
    pub t_min: Option<f64>,
    #[arg(long, value_name = "T",
          help = with_default("Last time of the retention record, at unit surface area", "t_max"))]
    pub t_max: Option<f64>,
    #[arg(long, value_name = "T", help = with_default("Time step of the record", "t_step"))]
    pub t_step: Option<f64>,
    #[arg(long, value_name = "MU",
          help = with_default("Retention threshold, a multiple of the mean cell's equilibrium share 1/N", "mu"))]
    pub mu: Option<f64>,
    #[arg(long, value_name = "S",
          help = with_default("Similarity of the persistence clustering at which features are reported, in (0, 1]", "similarity"))]
    pub similarity: Option<f64>,
    #[arg(long, value_name = "S1,S2,...", value_delimiter = ',',
          help = with_default("Similarity levels scanned by the multiscale filtering, comma separated", "similarity_levels"))]
    pub levels: Option<Vec<f64>>,
    #[arg(long, value_name = "WHEN",
          help = with_default("When to refine the mesh before the heat stages: auto, always or never", "refine"))]
    pub refine: Option<String>,
    #[arg(long, value_name = "WHEN", value_parser = ["auto", "always", "never"],
          help = with_default("When the rims method runs the heat stages: auto (only where the part's faces leave surface open that could hold a feature), always or never", "heat_stages"))]
    pub heat_stages: Option<String>,
    #[arg(long, value_name = "LENGTH",
          help = with_default("Target edge length of the refinement, in mesh units (1/50 of the bounding box diagonal when chosen from the mesh)", "edge_length"))]
    pub edge_length: Option<f64>,
    /// Unit of the mesh's coordinates and of every length in the report (`input.units`)
    /// [default: detected: a bounding-box diagonal under 1 reads as m, with a warning; else mm].
    #[arg(long, value_name = "UNIT", value_parser = ["mm", "cm", "m", "in"])]
    pub units: Option<String>,
    /// Build the operator on the mesh as given, without intrinsic Delaunay flips.
    #[arg(long)]
    pub no_intrinsic_delaunay: bool,
    #[arg(long, value_name = "KIND",
          help = with_default("Vertex area used as the mass: mixed_voronoi, barycentric or identity", "mass"))]
    pub mass: Option<String>,
    #[arg(long, value_name = "WEIGHT",
          help = with_default("Cell weight of the retention: mean or voronoi (the paper's)", "cell"))]
    pub cell: Option<String>,
    #[arg(long, value_name = "N",
          help = with_default("Seed of the eigen solver's random start block", "seed"))]
    pub seed: Option<u64>,
    #[arg(long, value_name = "N",
          help = with_default("Threads of the eigen solver (0: all cores)", "threads"))]
    pub threads: Option<usize>,
    /// Any parameter by its name in the report's `params` (repeatable), e.g.
    /// `--param eigen_block=8 --param min_cold_fraction=0.02`; `shape-terra params` lists them.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub param: Vec<String>,
}

impl ParamArgs {
    /// Applies the flags given to `params` through `Params::set_json`, flags first, then each
    /// `--param` in order.
    pub fn apply(&self, params: &mut Params) -> Result<(), CliError> {
        let mut m = serde_json::Map::new();
        let mut put = |k: &str, v: serde_json::Value| {
            m.insert(k.to_string(), v);
        };
        if let Some(v) = self.eigenpairs {
            put("eigenpairs", v.into());
        }
        if let Some(v) = self.eigen_tol {
            put("eigen_tol", v.into());
        }
        for (name, v) in [
            ("t_min", self.t_min),
            ("t_max", self.t_max),
            ("t_step", self.t_step),
            ("mu", self.mu),
            ("similarity", self.similarity),
            ("edge_length", self.edge_length),
        ] {
            if let Some(v) = v {
                put(name, v.into());
            }
        }
        if let Some(v) = &self.levels {
            put("similarity_levels", v.clone().into());
        }
        for (name, v) in [
            ("refine", &self.refine),
            ("heat_stages", &self.heat_stages),
            ("mass", &self.mass),
            ("cell", &self.cell),
            ("units", &self.units),
        ] {
            if let Some(v) = v {
                put(name, v.clone().into());
            }
        }
        if self.no_intrinsic_delaunay {
            put("intrinsic_delaunay", false.into());
        }
        if let Some(v) = self.seed {
            put("seed", v.into());
        }
        if let Some(v) = self.threads {
            put("threads", v.into());
        }
        let err = |e: shape_terra::params::ParamError| CliError::Params(e.0);
        params
            .set_json(&serde_json::Value::Object(m))
            .map_err(err)?;
        for p in &self.param {
            let Some((name, value)) = p.split_once('=') else {
                return Err(CliError::Params(format!(
                    "--param {p:?}: expected NAME=VALUE"
                )));
            };
            params.set_text(name.trim(), value.trim()).map_err(err)?;
        }
        Ok(())
    }
}

/// Arguments of `params`.
#[derive(Debug, clap::Args)]
pub struct ParamsArgs {
    #[command(flatten)]
    pub params: ParamArgs,
}

/// Runs `params`: prints the parameter tree (the defaults, with any flags applied) as JSON,
/// the `params` object a report would carry.
pub fn run(args: &ParamsArgs) -> Result<(), CliError> {
    let mut p = Params::default();
    args.params.apply(&mut p)?;
    let mut m = p.to_json();
    m.remove("region_vertices");
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(m)).unwrap_or_default();
    crate::common::print_stdout(&format!("{text}\n"))
}
