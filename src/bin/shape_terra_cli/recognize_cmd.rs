//! `shape-terra recognize`: the whole method, writing the report (report-v1).

use crate::common::{CliError, read_options, refuse_overwrite, write_output};
use crate::params_args::ParamArgs;
use crate::progress_bars::Bars;
use shape_terra::Params;
use shape_terra::io::{PlyProperty as Property, write_ply};
use std::path::{Path, PathBuf};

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
    /// Also write the heat retention that recognition used as a PLY, the same file
    /// `shape-terra heat --out` writes for these parameters. Asking for it runs the heat
    /// stages (`--heat-stages always`) unless `--heat-stages` or `--skip-heat` says otherwise
    /// (then nothing is written when they do not run).
    #[arg(long, value_name = "OUT.ply")]
    pub heat: Option<PathBuf>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Analyse only these input vertices: a file of vertex indices separated by white space.
    #[arg(long, value_name = "FILE")]
    pub region: Option<PathBuf>,
    #[arg(
        long,
        value_name = "METHOD",
        help = "How stage 5 forms features: `rims` (rims of \
          planar host faces, confirmed by the heat islands) or `paper` (the heat islands as they \
          are, SVD axis through cluster centroids) [default: rims]"
    )]
    pub method: Option<String>,
    /// Skip the heat stages 1 to 4 (features from the part's faces alone; `rims` only).
    #[arg(long)]
    pub skip_heat: bool,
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
        self.params.apply(&mut p)?;
        if let Some(m) = &self.method {
            p.set_text("method", m).map_err(|e| CliError::Params(e.0))?;
        }
        if self.skip_heat {
            p.skip_heat = true;
        }
        if self.heat.is_some() && self.params.heat_stages.is_none() {
            p.heat_stages = shape_terra::params::HeatStages::Always;
        }
        p.region = match &self.region {
            Some(f) => Some(read_region(f)?),
            None => None,
        };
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
    for out in [&args.colored, &args.heat].into_iter().flatten() {
        refuse_overwrite(&args.mesh, out)?;
    }
    let params = args.params()?;
    let (mesh, recognized) =
        shape_terra::pipeline::read_and_recognize(&args.mesh, &read_options(), &params, bars)
            .map_err(|e| CliError::from_pipeline(&args.mesh, e))?;
    bars.finish();
    let report = recognized.report;
    if let (Some(out), Some(signature)) = (&args.heat, &recognized.signature) {
        crate::heat_cmd::write_heat_ply(
            out,
            &mesh,
            &recognized.working,
            signature,
            crate::heat_cmd::QualityArg::Level,
        )?;
    }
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
        write_output(out, |w| write_ply(w, &mesh, &props))?;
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
