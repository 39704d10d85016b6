//! `shape-terra recognize`: the whole method, writing the report (report-v1).

use crate::bars::Bars;
use crate::common::{CliError, read, refuse_overwrite, write_output};
use crate::ply::{self, Property};
use shape_terra::pipeline::{Error, Params, Refine};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// When to refine the mesh first, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RefineArg {
    /// When the mesh is too coarse or too irregular for a heat signature.
    Auto,
    /// Always remesh to the target edge length.
    Always,
    /// Never: analyse the mesh as given (the paper's behaviour).
    Never,
}

fn default_refine() -> RefineArg {
    match Params::default().refine {
        Refine::Always => RefineArg::Always,
        Refine::Never => RefineArg::Never,
        _ => RefineArg::Auto,
    }
}

/// A comma-separated list of similarity levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels(pub Vec<f64>);

impl std::str::FromStr for Levels {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        s.split(',')
            .map(|w| {
                w.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("{w:?} is not a number"))
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Levels)
    }
}

impl std::fmt::Display for Levels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let words: Vec<String> = self.0.iter().map(|x| x.to_string()).collect();
        write!(f, "{}", words.join(","))
    }
}

/// Arguments of `recognize`.
#[derive(Debug, clap::Args)]
pub struct RecognizeArgs {
    /// The mesh (STL, PLY, OBJ, OFF or Nastran bulk data).
    pub mesh: PathBuf,
    /// Where to write the report (report-v1 JSON); `-` for standard output.
    #[arg(long, value_name = "OUT")]
    pub json: PathBuf,
    /// Also write the mesh coloured by feature (per-vertex red, green, blue; grey for
    /// leftover vertices; `feature` holds the feature id, -1 for leftover) as a PLY.
    #[arg(long, value_name = "OUT.ply")]
    pub colored: Option<PathBuf>,
    /// Number of smallest eigenpairs of the heat kernel.
    #[arg(long, default_value_t = Params::default().eigenpairs)]
    pub eigenpairs: usize,
    /// Relative residual tolerance of the eigenpairs.
    #[arg(long, default_value_t = Params::default().eigen_tol)]
    pub eigen_tol: f64,
    /// First time of the retention record, at unit surface area.
    #[arg(long, default_value_t = Params::default().t_min)]
    pub t_min: f64,
    /// Last time of the retention record, at unit surface area.
    #[arg(long, default_value_t = Params::default().t_max)]
    pub t_max: f64,
    /// Time step of the record.
    #[arg(long, default_value_t = Params::default().t_step)]
    pub t_step: f64,
    /// Retention threshold, a multiple of the mean cell's equilibrium share 1/N.
    #[arg(long, default_value_t = Params::default().mu)]
    pub mu: f64,
    /// Similarity of the persistence clustering at which features are reported, in (0, 1].
    #[arg(long, default_value_t = Params::default().similarity)]
    pub similarity: f64,
    /// Similarity levels scanned by the multiscale filtering, comma separated.
    #[arg(long, value_name = "S1,S2,...", default_value_t = Levels(Params::default().similarity_levels))]
    pub levels: Levels,
    /// When to refine the mesh before the heat stage.
    #[arg(long, value_enum, default_value_t = default_refine())]
    pub refine: RefineArg,
    /// Target edge length of the refinement, in mesh units [default: 1/50 of the bounding box
    /// diagonal].
    #[arg(long, value_name = "LENGTH")]
    pub edge_length: Option<f64>,
    /// Build the operator on the mesh as given, without intrinsic Delaunay flips.
    #[arg(long)]
    pub no_intrinsic_delaunay: bool,
    /// Seed of the eigen solver's random start block.
    #[arg(long, default_value_t = Params::default().seed)]
    pub seed: u64,
    /// Analyse only these input vertices: a file of vertex indices separated by white space.
    #[arg(long, value_name = "FILE")]
    pub region: Option<PathBuf>,
    /// How stage 5 forms features: `rims` (rims of planar host faces, confirmed by the heat
    /// islands) or `paper` (the heat islands as they are, SVD axis through cluster centroids).
    #[arg(long, value_enum, default_value_t = MethodArg::Rims)]
    pub method: MethodArg,
    /// Skip the heat stages 1 to 4 (features from the part's faces alone; `rims` only).
    #[arg(long)]
    pub skip_heat: bool,
}

/// `--method` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Rims of planar host faces (default).
    Rims,
    /// The paper's stage 5.
    Paper,
}

/// Reads a region file: vertex indices separated by white space; `#` starts a comment.
pub fn read_region(path: &Path) -> Result<Vec<u32>, CliError> {
    let err = |message: String| CliError::Region {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|e| err(format!("not text: {e}")))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for word in line.split_whitespace() {
            let v = word.parse::<u32>().map_err(|_| {
                err(format!(
                    "line {}: {word:?} is not a vertex index (a whole number from 0)",
                    i + 1
                ))
            })?;
            out.push(v);
        }
    }
    if out.is_empty() {
        return Err(err("no vertex index in the region file".into()));
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

impl RecognizeArgs {
    /// The pipeline's parameters from the flags.
    pub fn params(&self) -> Result<Params, CliError> {
        let mut p = Params::default();
        p.eigenpairs = self.eigenpairs;
        p.eigen_tol = self.eigen_tol;
        p.t_min = self.t_min;
        p.t_max = self.t_max;
        p.t_step = self.t_step;
        p.mu = self.mu;
        p.similarity = self.similarity;
        p.similarity_levels = self.levels.0.clone();
        p.refine = match self.refine {
            RefineArg::Auto => Refine::Auto,
            RefineArg::Always => Refine::Always,
            RefineArg::Never => Refine::Never,
        };
        p.edge_length = self.edge_length;
        p.intrinsic_delaunay = !self.no_intrinsic_delaunay;
        p.seed = self.seed;
        p.method = match self.method {
            MethodArg::Rims => shape_terra::pipeline::Method::Rims,
            MethodArg::Paper => shape_terra::pipeline::Method::Paper,
        };
        p.skip_heat = self.skip_heat;
        p.region = match &self.region {
            Some(f) => Some(read_region(f)?),
            None => None,
        };
        p.check()
            .map_err(|e| CliError::Params(e.to_string().replace("invalid parameter: ", "")))?;
        Ok(p)
    }
}

/// A distinct, saturated colour for feature `id` (hues spaced by the golden angle).
fn feature_colour(id: usize) -> [u8; 3] {
    let h = (id as f64 * 0.618_033_988_75).fract() * 6.0;
    let (s, v) = (0.75, 0.95);
    let c = v * s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let m = v - c;
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let q = |u: f64| ((u + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    [q(r), q(g), q(b)]
}

/// Colour of leftover vertices.
const GREY: [u8; 3] = [170, 170, 170];

/// Runs `recognize`.
pub fn run(args: &RecognizeArgs, bars: &mut Bars) -> Result<(), CliError> {
    refuse_overwrite(&args.mesh, &args.json)?;
    if let Some(c) = &args.colored {
        refuse_overwrite(&args.mesh, c)?;
    }
    let params = args.params()?;
    let t = Instant::now();
    bars.set("read", 0.0);
    let mesh = read(&args.mesh)?;
    let read_ms = t.elapsed().as_millis() as u64;
    let mut report = shape_terra::recognize(&mesh, &params, bars).map_err(|e| match e {
        Error::Read(e) => CliError::Read(e),
        Error::Mesh(source) => CliError::InvalidMesh {
            path: args.mesh.clone(),
            source,
        },
        Error::InvalidParams(m) => CliError::Params(m),
        Error::Operator(e) => CliError::stage(&args.mesh, "laplacian", e),
        other => CliError::stage(&args.mesh, "recognize", other),
    })?;
    bars.finish();
    report.input.path = args.mesh.display().to_string();
    report.timings_ms.insert("read".into(), read_ms);
    let body = report.to_json();
    write_output(&args.json, |w| writeln!(w, "{body}"))?;
    if let Some(out) = &args.colored {
        let n = mesh.n_vertices();
        let mut rgb = [vec![GREY[0]; n], vec![GREY[1]; n], vec![GREY[2]; n]];
        let mut id = vec![-1f32; n];
        for f in &report.features {
            let c = feature_colour(f.id);
            for &v in f.vertices.iter().filter(|&&v| (v as usize) < n) {
                for k in 0..3 {
                    rgb[k][v as usize] = c[k];
                }
                id[v as usize] = f.id as f32;
            }
        }
        let props = [
            Property::Uchar("red", &rgb[0]),
            Property::Uchar("green", &rgb[1]),
            Property::Uchar("blue", &rgb[2]),
            Property::Float("feature", &id),
        ];
        write_output(out, |w| ply::write(w, &mesh, &props))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feature_colours_are_distinct_and_not_grey() {
        let c: Vec<[u8; 3]> = (0..8).map(feature_colour).collect();
        for i in 0..c.len() {
            assert_ne!(c[i], GREY);
            for j in 0..i {
                assert_ne!(c[i], c[j], "features {i} and {j} share a colour");
            }
        }
    }
}
