//! `shape-terra heat`: each vertex's retention level and value, as a PLY to look at in MeshLab.
//! The retention is the library's `heat_signature`, the one `recognize` uses: same refinement,
//! components, operator, spectrum and parameters, so the PLY shows what recognition saw.

use crate::common::{CliError, is_stdout, read, refuse_overwrite, write_output};
use crate::params_args::ParamArgs;
use crate::progress_bars::Bars;
use shape_terra::Mesh;
use shape_terra::Params;
use shape_terra::heat::{Record, write_npy_header};
use shape_terra::io::{PlyProperty as Property, write_ply};
use shape_terra::pipeline::{Signature, Upto, WorkingMesh, heat_signature, working_mesh};
use std::path::Path;
use std::path::PathBuf;

/// Value written for vertices that are not analysed: used by no triangle of positive area, or
/// in a component of fewer than 4 vertices.
pub const NOT_ANALYSED: f32 = -1.0;

/// Which retention quantity the PLY's `quality` property copies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum QualityArg {
    /// The retention level.
    Level,
    /// The retention value.
    Value,
}

/// Arguments of `heat`.
#[derive(Debug, clap::Args)]
pub struct HeatArgs {
    /// The mesh (STL, PLY, OBJ, OFF or Nastran bulk data).
    pub mesh: PathBuf,
    /// The output PLY (binary little-endian): the input mesh with per-vertex
    /// `retention_level`, `retention_value` and `quality` (a copy of one of them, see
    /// --quality). A vertex of a refined part carries the retention of the refined vertex
    /// standing for it, as recognition reads it. Vertices not analysed get -1.
    #[arg(long, value_name = "OUT.ply")]
    pub out: PathBuf,
    /// What the `quality` property copies. MeshLab shows `quality` (Colorize by vertex
    /// quality) but, as of MeshLab 2025.07, does not load other PLY properties.
    #[arg(long, value_enum, default_value_t = QualityArg::Level)]
    pub quality: QualityArg,
    /// Also write the full record R_x(t) as a NumPy .npy file (float32): a row per input
    /// vertex (that of its stand-in when refined; NaN for vertices not analysed), a column per
    /// recorded time.
    #[arg(long, value_name = "RECORD.npy")]
    pub npy: Option<PathBuf>,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// Runs `heat`.
pub fn run(args: &HeatArgs, bars: &mut Bars) -> Result<(), CliError> {
    refuse_overwrite(&args.mesh, &args.out)?;
    if let Some(npy) = &args.npy {
        refuse_overwrite(&args.mesh, npy)?;
    }
    let mut params = Params::default();
    args.params.apply(&mut params)?;
    bars.set("read", 0.0);
    let mesh = read(&args.mesh)?;
    let fail = |e| CliError::from_pipeline(&args.mesh, e);
    let work = working_mesh(&mesh, None).map_err(fail)?;
    let signature = heat_signature(&work, &params, Upto::Retention, bars).map_err(fail)?;
    for c in &signature.components {
        let r = c.retention.as_ref().expect("asked for the retention");
        let used = c.spectrum.values.len();
        if !c.complete {
            eprintln!(
                "warning: {}: only {used} of {} eigenpairs converged; the retention uses those",
                args.mesh.display(),
                c.asked
            );
        }
        if params.heat.t_min < r.first_usable_time {
            eprintln!(
                "warning: t_min {} is below {:.4}, the first time {used} eigenpairs represent the \
                 heat kernel to 1e-4: {} recorded times are truncated (raise --eigenpairs or \
                 --t-min)",
                params.heat.t_min, r.first_usable_time, r.truncated_times
            );
        }
        if r.never_dropped > 0 {
            eprintln!(
                "note: {} vertices stayed above the threshold until t_max (their level is censored)",
                r.never_dropped
            );
        }
    }
    write_heat_ply(&args.out, &mesh, &work, &signature, args.quality)?;
    let n = mesh.n_vertices();
    if let Some(npy) = &args.npy {
        // For each input vertex, the record and the row standing for it.
        let mut rows: Vec<Option<(usize, usize)>> = vec![None; n];
        let mut records = Vec::new();
        for (i, c) in signature.components.iter().enumerate() {
            let s = &c.spectrum;
            let record = Record::new(
                &c.operator.mass,
                &s.values,
                s.vectors.as_ref(),
                &params.heat,
            )
            .map_err(|e| CliError::stage(&args.mesh, "heat", e))?;
            records.push(record);
            for (v, &w) in c.to_work.iter().enumerate() {
                rows[work.to_input[w as usize] as usize] = Some((i, c.stand_in[v] as usize));
            }
        }
        for (v, &r) in work.representative.iter().enumerate() {
            rows[v] = rows[r as usize];
        }
        let n_times = params.heat.times().len();
        if rows.iter().any(Option::is_none) && !is_stdout(npy) {
            eprintln!(
                "note: {} of the {n} rows of the record are NaN (vertices not analysed)",
                rows.iter().filter(|r| r.is_none()).count()
            );
        }
        write_output(npy, |w| {
            write_npy_header(w, n, n_times)?;
            let mut row = vec![f64::NAN; n_times];
            let mut bytes = Vec::with_capacity(4 * n_times);
            for r in &rows {
                match r {
                    Some((i, x)) => records[*i].row(*x, &mut row),
                    None => row.iter_mut().for_each(|r| *r = f64::NAN),
                }
                bytes.clear();
                for &x in &row {
                    bytes.extend_from_slice(&(x as f32).to_le_bytes());
                }
                w.write_all(&bytes)?;
            }
            Ok(())
        })?;
    }
    bars.finish();
    Ok(())
}

/// Writes `mesh` with the retention of `signature` (computed on `work`) per input vertex as a
/// PLY: `retention_level`, `retention_value` and `quality` (a copy of one of them).
pub fn write_heat_ply(
    out: &Path,
    mesh: &Mesh,
    work: &WorkingMesh,
    signature: &Signature,
    quality: QualityArg,
) -> Result<(), CliError> {
    let n = mesh.n_vertices();
    let (work_level, work_value) = signature.per_working_vertex(work.mesh.n_vertices());
    let mut level = vec![NOT_ANALYSED; n];
    let mut value = vec![NOT_ANALYSED; n];
    for (w, &v) in work.to_input.iter().enumerate() {
        if work_level[w].is_finite() {
            level[v as usize] = work_level[w] as f32;
            value[v as usize] = work_value[w] as f32;
        }
    }
    // The copies of a welded soup's vertex take its values.
    for (v, &r) in work.representative.iter().enumerate() {
        level[v] = level[r as usize];
        value[v] = value[r as usize];
    }
    let props = [
        Property::Float("retention_level", &level),
        Property::Float("retention_value", &value),
        Property::Float(
            "quality",
            match quality {
                QualityArg::Level => &level,
                QualityArg::Value => &value,
            },
        ),
    ];
    write_output(out, |w| write_ply(w, mesh, &props))
}
