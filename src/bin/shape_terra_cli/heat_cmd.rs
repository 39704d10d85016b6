//! `shape-terra heat`: each vertex's retention level and value, as a PLY to look at in MeshLab.

use crate::bars::Bars;
use crate::common::{CliError, is_stdout, prepare, read, refuse_overwrite, write_output};
use crate::numerics::{MassArg, operator_and_spectrum};
use crate::ply::{self, Property};
use shape_terra::heat::{CellWeight, HeatParams, retention, write_record_npy};
use shape_terra::spectrum::SpectrumParams;
use std::path::PathBuf;

/// Value written for vertices that no triangle of positive area uses (they are not analysed).
pub const NOT_ANALYSED: f32 = -1.0;

/// The cell weight of the retention, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CellArg {
    /// The mean cell `1 / N` for every vertex (default; see `shape_terra::heat`).
    Mean,
    /// The vertex's own Voronoi area (the paper's, literal).
    Voronoi,
}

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
    /// The output PLY (binary little-endian) with per-vertex `retention_level`,
    /// `retention_value` and `quality` (a copy of one of them, see --quality). Vertices used by
    /// no triangle of positive area get -1.
    #[arg(long, value_name = "OUT.ply")]
    pub out: PathBuf,
    /// What the `quality` property copies. MeshLab shows `quality` (Colorize by vertex
    /// quality) but, as of MeshLab 2025.07, does not load other PLY properties.
    #[arg(long, value_enum, default_value_t = QualityArg::Level)]
    pub quality: QualityArg,
    /// Also write the full record R_x(t) (rows: analysed vertices, columns: times, float32) as
    /// a NumPy .npy file.
    #[arg(long, value_name = "RECORD.npy")]
    pub npy: Option<PathBuf>,
    /// Number of smallest eigenpairs of the heat kernel.
    #[arg(long, default_value_t = shape_terra::Params::default().eigenpairs)]
    pub k: usize,
    /// Relative residual tolerance of the eigenpairs (the retention needs no more than the
    /// default; see `shape-terra spectrum --tol` for tighter spectra).
    #[arg(long, default_value_t = shape_terra::Params::default().eigen_tol)]
    pub tol: f64,
    /// First recorded time, at unit surface area.
    #[arg(long, default_value_t = shape_terra::Params::default().t_min)]
    pub t_min: f64,
    /// Last recorded time, at unit surface area.
    #[arg(long, default_value_t = shape_terra::Params::default().t_max)]
    pub t_max: f64,
    /// Time step of the record.
    #[arg(long, default_value_t = shape_terra::Params::default().t_step)]
    pub t_step: f64,
    /// Retention threshold, a multiple of the mean cell's equilibrium share 1/N.
    #[arg(long, default_value_t = shape_terra::Params::default().mu)]
    pub mu: f64,
    /// Cell weight of the retention.
    #[arg(long, value_enum, default_value_t = CellArg::Mean)]
    pub cell: CellArg,
    /// Vertex area used as the mass.
    #[arg(long, value_enum, default_value_t = MassArg::MixedVoronoi)]
    pub mass: MassArg,
    /// Build the operator on the mesh as given, without intrinsic Delaunay flips.
    #[arg(long)]
    pub no_intrinsic_delaunay: bool,
    /// Seed of the eigen solver's random start block.
    #[arg(long, default_value_t = shape_terra::Params::default().seed)]
    pub seed: u64,
}

/// Runs `heat`.
pub fn run(args: &HeatArgs, bars: &mut Bars) -> Result<(), CliError> {
    refuse_overwrite(&args.mesh, &args.out)?;
    if let Some(npy) = &args.npy {
        refuse_overwrite(&args.mesh, npy)?;
    }
    let mut check = shape_terra::Params::default();
    check.eigenpairs = args.k;
    check.eigen_tol = args.tol;
    check.t_min = args.t_min;
    check.t_max = args.t_max;
    check.t_step = args.t_step;
    check.mu = args.mu;
    check
        .check()
        .map_err(|e| CliError::Params(e.to_string().replace("invalid parameter: ", "")))?;
    bars.set("read", 0.0);
    let mesh = read(&args.mesh)?;
    let prepared = prepare(&args.mesh, &mesh)?;
    let mut sp = SpectrumParams::default();
    sp.k = args.k;
    sp.seed = args.seed;
    sp.tol = args.tol;
    let solved = operator_and_spectrum(
        &args.mesh,
        &prepared,
        args.mass,
        !args.no_intrinsic_delaunay,
        &sp,
        bars,
    )?;
    let s = &solved.spectrum;
    let used = if solved.complete {
        s.values.len()
    } else {
        s.converged
    };
    if used == 0 {
        return Err(CliError::stage(
            &args.mesh,
            "eigen",
            "no eigenpair converged",
        ));
    }
    if !solved.complete {
        eprintln!(
            "warning: {}: only {used} of {} eigenpairs converged; the retention uses those",
            args.mesh.display(),
            args.k
        );
    }
    let values = &s.values[..used];
    let vectors = s.vectors.as_ref().subcols(0, used);
    let mut hp = HeatParams::default();
    hp.t_min = args.t_min;
    hp.t_max = args.t_max;
    hp.t_step = args.t_step;
    hp.mu = args.mu;
    hp.cell = match args.cell {
        CellArg::Mean => CellWeight::Mean,
        CellArg::Voronoi => CellWeight::Voronoi,
    };
    bars.set("heat", 0.0);
    let r = retention(&solved.operator.mass, values, vectors, &hp)
        .map_err(|e| CliError::stage(&args.mesh, "heat", e))?;
    if args.t_min < r.first_usable_time {
        eprintln!(
            "warning: t_min {} is below {:.4}, the first time {used} eigenpairs represent the heat \
             kernel to 1e-4: {} recorded times are truncated (raise --k or --t-min)",
            args.t_min, r.first_usable_time, r.truncated_times
        );
    }
    if r.never_dropped > 0 {
        eprintln!(
            "note: {} vertices stayed above the threshold until t_max (their level is censored)",
            r.never_dropped
        );
    }
    let n = mesh.n_vertices();
    let mut level = vec![NOT_ANALYSED; n];
    let mut value = vec![NOT_ANALYSED; n];
    for (i, &v) in prepared.input_index.iter().enumerate() {
        level[v as usize] = r.level[i] as f32;
        value[v as usize] = r.value[i] as f32;
    }
    bars.set("write", 0.0);
    let props = [
        Property::Float("retention_level", &level),
        Property::Float("retention_value", &value),
        Property::Float(
            "quality",
            match args.quality {
                QualityArg::Level => &level,
                QualityArg::Value => &value,
            },
        ),
    ];
    write_output(&args.out, |w| ply::write(w, &mesh, &props))?;
    if let Some(npy) = &args.npy {
        if prepared.mesh.n_vertices() != n && !is_stdout(npy) {
            eprintln!(
                "note: the record's {} rows are the analysed vertices ({} of the input's {n} are \
                 used by no triangle of positive area)",
                prepared.mesh.n_vertices(),
                n - prepared.mesh.n_vertices()
            );
        }
        write_output(npy, |w| {
            write_record_npy(w, &solved.operator.mass, values, vectors, &hp)
        })?;
    }
    bars.finish();
    Ok(())
}
