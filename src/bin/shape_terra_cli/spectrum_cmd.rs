//! `shape-terra spectrum`: the smallest eigenvalues of the unit-area operator, computed by the
//! library's `heat_signature` as recognition computes them (same refinement, components,
//! operator and solver parameters), or of the paper's plain operator on the mesh as given
//! (`--paper-operator`).

use crate::common::{CliError, print_stdout, read, refuse_overwrite, write_output};
use crate::params_args::ParamArgs;
use crate::progress_bars::Bars;
use shape_terra::Params;
use shape_terra::pipeline::{ComponentSignature, Upto, heat_signature, working_mesh};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `spectrum`.
#[derive(Debug, clap::Args)]
pub struct SpectrumArgs {
    /// The mesh (STL, PLY, OBJ, OFF or Nastran bulk data).
    pub mesh: PathBuf,
    /// Write the result as JSON to this file (`-` for standard output); without it the
    /// eigenvalues are printed one a line (of each connected component in turn).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// The paper's plain operator: cotangent weights on the mesh as given, no refinement and
    /// no intrinsic Delaunay flips (what an analytic spectrum is compared against).
    #[arg(long)]
    pub paper_operator: bool,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// The JSON of one component's spectrum.
fn component_json(c: &ComponentSignature) -> serde_json::Value {
    let s = &c.spectrum;
    let info = &s.info;
    let op = &c.operator.info;
    serde_json::json!({
        "eigenvalues": s.values,
        "converged": s.converged,
        "k": c.asked,
        "vertices": c.heat_mesh.n_vertices(),
        "faces": c.heat_mesh.n_faces(),
        "component_vertices": c.to_work.len(),
        "refined": c.refined,
        "area": c.operator.area,
        "seconds": info.seconds,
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
    })
}

/// Runs `spectrum`.
pub fn run(args: &SpectrumArgs, bars: &mut Bars) -> Result<(), CliError> {
    if let Some(out) = &args.json {
        refuse_overwrite(&args.mesh, out)?;
    }
    let mut params = Params::default();
    if args.paper_operator {
        params.refine.mode = shape_terra::params::Refine::Never;
        params.operator.intrinsic_delaunay = false;
    }
    args.params.apply(&mut params)?;
    let t = Instant::now();
    bars.set("read", 0.0);
    let mesh = read(&args.mesh)?;
    let fail = |e| CliError::from_pipeline(&args.mesh, e);
    let work = working_mesh(&mesh, None).map_err(fail)?;
    let read_ms = t.elapsed().as_millis() as u64;
    let signature = heat_signature(&work, &params, Upto::Spectrum, bars).map_err(fail)?;
    bars.finish();
    if signature.components.is_empty() {
        return Err(CliError::stage(
            &args.mesh,
            "eigen",
            "no connected component has 4 or more vertices",
        ));
    }
    for c in signature.components.iter().filter(|c| !c.complete) {
        eprintln!(
            "warning: {}: only {} of {} eigenpairs converged (worst relative residual {:.2e})",
            args.mesh.display(),
            c.spectrum.converged,
            c.asked,
            c.spectrum.info.max_residual
        );
    }
    let Some(out) = &args.json else {
        let text: String = signature
            .components
            .iter()
            .flat_map(|c| c.spectrum.values.iter().map(|v| format!("{v:.12e}\n")))
            .collect();
        return print_stdout(&text);
    };
    // The top level describes the largest component (the whole mesh, usually); every
    // component is listed under `components`.
    let largest = signature
        .components
        .iter()
        .max_by_key(|c| c.to_work.len())
        .expect("at least one component");
    let mut doc = component_json(largest);
    let components: Vec<serde_json::Value> =
        signature.components.iter().map(component_json).collect();
    let m = doc.as_object_mut().expect("an object");
    m.insert("path".into(), args.mesh.display().to_string().into());
    m.insert("input_vertices".into(), mesh.n_vertices().into());
    m.insert("params".into(), serde_json::Value::Object(params.to_json()));
    m.insert("components".into(), components.into());
    let mut timings = serde_json::Map::new();
    timings.insert("read".into(), read_ms.into());
    for (k, v) in &signature.timings_ms {
        timings.insert(k.clone(), (*v).into());
    }
    m.insert("timings_ms".into(), timings.into());
    let body = serde_json::to_string_pretty(&doc).unwrap_or_default();
    write_output(out, |w| writeln!(w, "{body}"))
}
