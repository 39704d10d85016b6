//! The operator and the spectrum of a prepared mesh, shared by `spectrum` and `heat`.

use crate::bars::Bars;
use crate::common::{CliError, Prepared};
use shape_terra::laplacian::{MassKind, Operator, OperatorParams};
use shape_terra::spectrum::{Spectrum, SpectrumError, SpectrumParams, smallest_eigenpairs};
use std::path::Path;
use std::time::Instant;

/// The vertex area used as the mass, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MassArg {
    /// Mixed Voronoi area (Meyer et al. 2003), the paper's.
    MixedVoronoi,
    /// A third of each incident triangle's area.
    Barycentric,
    /// No area (`M = I / n`), for comparison only.
    Identity,
}

impl MassArg {
    /// The library's kind.
    pub fn kind(self) -> MassKind {
        match self {
            MassArg::MixedVoronoi => MassKind::MixedVoronoi,
            MassArg::Barycentric => MassKind::Barycentric,
            MassArg::Identity => MassKind::Identity,
        }
    }
    /// The command line's name.
    pub fn name(self) -> &'static str {
        match self {
            MassArg::MixedVoronoi => "mixed-voronoi",
            MassArg::Barycentric => "barycentric",
            MassArg::Identity => "identity",
        }
    }
}

/// What [`operator_and_spectrum`] computed.
pub struct Solved {
    /// The unit-area operator of the prepared mesh.
    pub operator: Operator,
    /// The eigenpairs (possibly fewer converged than asked, see `complete`).
    pub spectrum: Spectrum,
    /// False when the solver hit its iteration cap: `spectrum` then holds its best pairs.
    pub complete: bool,
    /// Time to build the operator, milliseconds.
    pub laplacian_ms: u64,
    /// Time of the eigen solve, milliseconds.
    pub eigen_ms: u64,
}

/// Builds the operator of `prepared` and solves for its smallest eigenpairs, driving `bars`.
/// A solve that stops at its iteration cap is not an error: its converged pairs are returned
/// with `complete == false`, and the caller warns.
pub fn operator_and_spectrum(
    path: &Path,
    prepared: &Prepared,
    mass: MassArg,
    intrinsic_delaunay: bool,
    spectrum_params: &SpectrumParams,
    bars: &mut Bars,
) -> Result<Solved, CliError> {
    let t = Instant::now();
    bars.set("laplacian", 0.0);
    let mut op_params = OperatorParams::default();
    op_params.mass = mass.kind();
    op_params.intrinsic_delaunay = intrinsic_delaunay;
    let operator = Operator::new(&prepared.mesh, &op_params)
        .map_err(|e| CliError::stage(path, "laplacian", e))?;
    let laplacian_ms = t.elapsed().as_millis() as u64;
    let t = Instant::now();
    bars.set("eigen", 0.0);
    let result = smallest_eigenpairs(
        operator.stiffness.as_ref(),
        &operator.mass,
        spectrum_params,
        &mut |f| bars.set("eigen", f),
    );
    let eigen_ms = t.elapsed().as_millis() as u64;
    bars.finish();
    let (spectrum, complete) = match result {
        Ok(s) => (s, true),
        Err(SpectrumError::NotConverged { partial, .. }) => (*partial, false),
        Err(e) => return Err(CliError::stage(path, "eigen", e)),
    };
    Ok(Solved {
        operator,
        spectrum,
        complete,
        laplacian_ms,
        eigen_ms,
    })
}
