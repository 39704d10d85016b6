//! `shape-terra spectrum`: the smallest eigenvalues of the unit-area operator.

use crate::bars::Bars;
use crate::common::{CliError, prepare, print_stdout, read, refuse_overwrite, write_output};
use crate::numerics::{MassArg, operator_and_spectrum};
use shape_terra::spectrum::SpectrumParams;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `spectrum`.
#[derive(Debug, clap::Args)]
pub struct SpectrumArgs {
    /// The mesh (STL, PLY, OBJ, OFF or Nastran bulk data).
    pub mesh: PathBuf,
    /// Number of smallest eigenpairs (a mesh with fewer vertices gets all of them).
    #[arg(long, default_value_t = SpectrumParams::default().k)]
    pub k: usize,
    /// Write the result as JSON to this file (`-` for standard output); without it the
    /// eigenvalues are printed one a line.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Vertex area used as the mass.
    #[arg(long, value_enum, default_value_t = MassArg::MixedVoronoi)]
    pub mass: MassArg,
    /// Flip to the intrinsic Delaunay triangulation first (off: the paper's operator).
    #[arg(long)]
    pub intrinsic_delaunay: bool,
    /// Relative residual tolerance of each eigenpair.
    #[arg(long, default_value_t = SpectrumParams::default().tol)]
    pub tol: f64,
    /// Seed of the solver's random start block.
    #[arg(long, default_value_t = SpectrumParams::default().seed)]
    pub seed: u64,
    /// Threads (0: all cores).
    #[arg(long, default_value_t = SpectrumParams::default().threads)]
    pub threads: usize,
}

/// Runs `spectrum`.
pub fn run(args: &SpectrumArgs, bars: &mut Bars) -> Result<(), CliError> {
    if let Some(out) = &args.json {
        refuse_overwrite(&args.mesh, out)?;
    }
    if args.k == 0 {
        return Err(CliError::Params("--k must be at least 1".into()));
    }
    let t = Instant::now();
    bars.set("read", 0.0);
    let mesh = read(&args.mesh)?;
    let prepared = prepare(&args.mesh, &mesh)?;
    let read_ms = t.elapsed().as_millis() as u64;
    let mut params = SpectrumParams::default();
    params.k = args.k;
    params.tol = args.tol;
    params.seed = args.seed;
    params.threads = args.threads;
    let solved = operator_and_spectrum(
        &args.mesh,
        &prepared,
        args.mass,
        args.intrinsic_delaunay,
        &params,
        bars,
    )?;
    let s = &solved.spectrum;
    if !solved.complete {
        eprintln!(
            "warning: {}: only {} of {} eigenpairs converged (worst relative residual {:.2e})",
            args.mesh.display(),
            s.converged,
            s.values.len(),
            s.info.max_residual
        );
    }
    let Some(out) = &args.json else {
        let text: String = s.values.iter().map(|v| format!("{v:.12e}\n")).collect();
        return print_stdout(&text);
    };
    let info = &s.info;
    let op = &solved.operator.info;
    let doc = serde_json::json!({
        "path": args.mesh.display().to_string(),
        "eigenvalues": s.values,
        "converged": s.converged,
        "k": args.k,
        "vertices": prepared.mesh.n_vertices(),
        "input_vertices": mesh.n_vertices(),
        "faces": prepared.mesh.n_faces(),
        "area": solved.operator.area,
        "seconds": info.seconds,
        "mass": args.mass.name(),
        "intrinsic_delaunay": args.intrinsic_delaunay,
        "flips": op.flips,
        "negative_weights": op.negative_weights,
        "residuals": s.residuals,
        "solver": {
            "dense": info.dense,
            "iterations": info.iterations,
            "factorizations": info.factorizations,
            "solves": info.solves,
            "sigma": info.sigma,
            "max_residual": info.max_residual,
            "block": info.block,
            "subspace": info.subspace,
            "inertia_point": info.inertia_point,
            "inertia_count": info.inertia_count,
            "retries": info.retries,
            "factor_seconds": info.factor_seconds,
            "solve_seconds": info.solve_seconds,
            "ortho_seconds": info.ortho_seconds,
        },
        "timings_ms": {
            "read": read_ms, "laplacian": solved.laplacian_ms, "eigen": solved.eigen_ms,
        },
    });
    let body = serde_json::to_string_pretty(&doc).unwrap_or_default();
    write_output(out, |w| writeln!(w, "{body}"))
}
