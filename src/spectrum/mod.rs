//! Stage 1b: the `K` smallest eigenpairs of the generalized problem `W phi = lambda M phi`.
//!
//! `W` is the sparse symmetric positive semi-definite cotangent stiffness matrix and `M` the
//! diagonal positive mass (vertex areas), both from [`crate::laplacian`]. Eigenvectors are
//! returned `M`-orthonormal (`Phi^T M Phi = I`), which is what the heat kernel
//! `k_t(x, x) = sum_k exp(-lambda_k t) phi_k(x)^2` needs.
//!
//! # Method
//!
//! With `D = M^{1/2}` the problem is the standard symmetric one `A y = lambda y`,
//! `A = D^{-1} W D^{-1}`, `y = D phi`. We never form `A`: we iterate on the shift-inverted
//! operator
//!
//! ```text
//! Op = (A - sigma I)^{-1} = D (W - sigma M)^{-1} D,      theta = 1 / (lambda - sigma)
//! ```
//!
//! whose largest eigenvalues `theta` are the smallest `lambda`. `W - sigma M` is factorised once
//! with faer's sparse Cholesky (`L L^T`, AMD ordering); each application of `Op` to a block of
//! vectors is one blocked pair of triangular solves. The shift is `sigma = shift / area`
//! (`area = sum(M)`, default `shift = -1`): negative, so `W - sigma M` is positive definite even
//! though `W` is singular (the constant vector is a zero mode), and scaled with the mesh, so at
//! unit area it is `-1`. A shift of `-1e-8` at unit area turns the zero mode into a `1e8`
//! outlier of `Op` and costs digits (issue 2); `-1` keeps all of them.
//!
//! The eigensolver is a thick-restart block Lanczos method (the symmetric form of block
//! Krylov-Schur): the basis `V` grows by blocks of `block` vectors, each new block is
//! orthogonalised against the blocks it couples to, then against the whole basis with one pass
//! of blocked classical Gram-Schmidt (matrix-matrix products, BLAS-3; a second full pass only
//! when the first removed much), then within itself by Cholesky QR twice; when the basis reaches `subspace`
//! vectors the Rayleigh-Ritz problem `T = V^T Op V` is solved densely and the basis is
//! compressed to the best `keep` Ritz vectors plus the residual block, which keeps the Krylov
//! relation `Op V = V T + Q R E^T` exact. A block method finds eigenvalues of multiplicity up
//! to `block` as reliably as simple ones (a vector Lanczos sees one vector per eigenspace), and
//! the start block is random (seeded, reproducible).
//!
//! The basis is stored twice, by columns (`V`) and by rows (`V^T`): `V^T w` is fastest from
//! the first, `w -= V h` from the second (faer packs the left operand, and packing `V` for a
//! 16-column product costs more than the product). On the 20k-vertex benchmark torus
//! Gram-Schmidt takes 1.04-1.15 s with the row copy and 1.35-1.45 s without it; the copy costs
//! `8 n subspace` bytes (97 MB there, 389 MB at 80k vertices).
//!
//! # Convergence
//!
//! A pair `(lambda, phi)` with `phi^T M phi = 1` is converged when its relative residual
//!
//! ```text
//! rho = || W phi - lambda M phi ||_{M^{-1}} / (|lambda| + 1 / area)
//! ```
//!
//! is at most `tol`. The `M^{-1}` norm is the natural one: `|lambda - lambda_true| <= rho
//! (|lambda| + 1/area)` for an isolated eigenvalue, and the `1 / area` term (the eigenvalue unit
//! of the mesh, far below the first non-zero eigenvalue `~ 8 pi / area` of a sphere) keeps the
//! zero mode's test meaningful. The Lanczos loop uses the cheap Krylov estimate of the residual
//! and every pair it accepts is then checked with the true residual above; if one fails, the
//! estimate's threshold is tightened and the iteration goes on.
//!
//! Small problems (`n <= dense_below`, or whenever the subspace would not be smaller than `n`)
//! are solved densely: faer's self-adjoint eigendecomposition of `A`.
//!
//! # Nothing skipped: the inertia check
//!
//! A Krylov method can skip an eigenvalue (one whose multiplicity exceeds the block, or whose
//! vector the start block barely touches) and still converge every pair it returns. After a
//! sparse solve, [`count_below`] factorises `W - s M = L D L^T` at a point `s` in a wide gap
//! near the top of the found eigenvalues: by Sylvester's law the negative entries of `D`
//! count the eigenvalues below `s`, which must equal the number found there. If not, the
//! solve is repeated with a block twice as large and another start, up to twice, and then
//! fails with [`SpectrumError::Missed`]. The check costs one factorisation (about 0.05 to
//! 0.1 s at 17k vertices). A test makes a block of one vector skip sphere eigenvalues and
//! sees the retries fix it.

mod dense;
mod inertia;
mod kernels;
mod lanczos;
mod orthogonalize;
mod rng;
mod shift_invert;
#[cfg(test)]
mod test_support;

pub use inertia::count_below;

use dense::dense_smallest;
use faer::sparse::SparseColMatRef;
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::{Accum, Mat, MatRef, Par};
use inertia::inertia_check;
use lanczos::Lanczos;
use shift_invert::ShiftInvert;
use std::time::Instant;

/// Parameters of [`smallest_eigenpairs`]. In the parameter tree of the recognition
/// ([`crate::params::Params`]) the fields go by the names given in `serde(rename)`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct SpectrumParams {
    /// Number of eigenpairs wanted, smallest first. Default 300 (the paper's `K`). A mesh with
    /// fewer vertices gets all of its `n` pairs.
    #[serde(rename = "eigenpairs")]
    pub k: usize,
    /// Relative residual tolerance `rho` (see the module docs). Default `1e-8`.
    #[serde(rename = "eigen_tol")]
    pub tol: f64,
    /// Cap on Lanczos restarts; beyond it the solve fails with
    /// [`SpectrumError::NotConverged`] (which still carries what did converge). Default 200.
    #[serde(rename = "eigen_max_restarts")]
    pub max_iter: usize,
    /// Seed of the random start block, so that runs are reproducible. Default 0.
    pub seed: u64,
    /// Problems with at most this many unknowns are solved densely (`O(n^3)` time, `O(n^2)`
    /// memory). Default 1500.
    #[serde(rename = "eigen_dense_below")]
    pub dense_below: usize,
    /// Block size of the block Lanczos method: larger than the largest eigenvalue multiplicity
    /// that must be found reliably (a sphere has 1, 3, 5, 7, ...; meshed parts rarely exceed 8).
    /// Larger blocks make the triangular solves and products more efficient per vector but
    /// need more vectors: on a 20k-vertex torus, 300 pairs need 1040 solves at 16 and 1376 at
    /// 32, and the solve at 32 is the slower one. Default 16.
    #[serde(rename = "eigen_block")]
    pub block: usize,
    /// Largest basis size of the restarted Lanczos method; 0 picks `max(2 k, k + 4 block)`
    /// rounded up to whole blocks. Larger bases restart less but orthogonalise more. Default 0.
    #[serde(rename = "eigen_subspace")]
    pub subspace: usize,
    /// The shift in units of `1 / area` (`area = sum(mass)`): `sigma = shift / area`. Must be
    /// negative (then `W - sigma M` is positive definite). Default `-1`.
    #[serde(rename = "eigen_shift")]
    pub shift: f64,
    /// Threads for the factorisation, solves and products: 1 runs sequentially, 0 uses rayon's
    /// global pool (all cores). Default 0.
    pub threads: usize,
}

impl Default for SpectrumParams {
    fn default() -> Self {
        Self {
            k: 300,
            tol: 1e-8,
            max_iter: 200,
            seed: 0,
            dense_below: 1500,
            block: 16,
            subspace: 0,
            shift: -1.0,
            threads: 0,
        }
    }
}

/// What a solve did, to report and to tune.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct SolveInfo {
    /// Rayleigh-Ritz cycles of the Lanczos method, i.e. restarts + 1 (0 for a dense solve).
    pub iterations: usize,
    /// Sparse Cholesky factorisations (numeric) performed.
    pub factorizations: usize,
    /// Vectors passed through the shift-inverted operator (each one a pair of triangular solves).
    pub solves: usize,
    /// Wall-clock time of the whole call, seconds.
    pub seconds: f64,
    /// Of which in the sparse factorisation (symbolic and numeric), seconds.
    pub factor_seconds: f64,
    /// Of which in the triangular solves, seconds.
    pub solve_seconds: f64,
    /// Of which in Gram-Schmidt orthogonalisation, seconds.
    pub ortho_seconds: f64,
    /// Of which in Rayleigh-Ritz, residual checks and restarts, seconds.
    pub restart_seconds: f64,
    /// Whether the dense solver was used.
    pub dense: bool,
    /// The shift `sigma` actually used, in the matrix's own units.
    pub sigma: f64,
    /// Largest relative residual `rho` among the returned pairs.
    pub max_residual: f64,
    /// Basis size of the Lanczos method (0 for a dense solve).
    pub subspace: usize,
    /// Block size of the Lanczos method (0 for a dense solve).
    pub block: usize,
    /// Where the inertia check counted the eigenvalues below it (module docs; 0 when it did
    /// not run: dense solve, or fewer than 2 pairs).
    pub inertia_point: f64,
    /// How many eigenvalues lie below [`Self::inertia_point`] by the signs of an `LDL^T`
    /// factorisation of `W - point M`; equal to how many of the returned ones do.
    pub inertia_count: usize,
    /// Lanczos runs repeated (with a doubled block) because the inertia count found a
    /// skipped eigenvalue.
    pub retries: usize,
}

/// The smallest eigenpairs of `W phi = lambda M phi`.
#[derive(Clone, Debug)]
pub struct Spectrum {
    /// Eigenvalues, ascending, in the units of `W / M` (1 / length^2 for a Laplacian).
    pub values: Vec<f64>,
    /// Eigenvectors as columns (`n x values.len()`), `M`-orthonormal: `V^T M V = I`. The sign
    /// of each is fixed so that its entry of largest magnitude is positive.
    pub vectors: Mat<f64>,
    /// How many of the returned pairs meet the tolerance (all of them on success).
    pub converged: usize,
    /// Relative residual `rho` of each pair (module docs), in the order of `values`.
    pub residuals: Vec<f64>,
    /// What the solve did.
    pub info: SolveInfo,
}

/// The message of [`SpectrumError::NotConverged`]: how many pairs converged (saying so
/// plainly when none did) and which parameters to change, by the names `--param` and
/// `st_params_set_json` take.
fn not_converged(converged: usize, wanted: usize, iterations: usize, worst: f64) -> String {
    let what = if converged == 0 {
        format!("no eigenpair converged (0 of {wanted})")
    } else {
        format!("only {converged} of {wanted} eigenpairs converged")
    };
    if iterations == 0 {
        // The dense solver: its pairs are exact up to rounding, so a residual above the
        // tolerance says the operator itself is ill-conditioned.
        format!(
            "{what} in the dense solve (worst relative residual {worst:.3e}): \
             the operator is ill-conditioned (degenerate or non-manifold triangles?); raise \
             eigen_tol, or refine the mesh (refine=always)"
        )
    } else {
        format!(
            "{what} after {iterations} restarts (worst relative residual \
             {worst:.3e}); raise eigen_max_restarts, eigen_subspace (the basis size) or \
             eigen_block, or lower eigenpairs (each a parameter: --param NAME=VALUE)"
        )
    }
}

/// Why [`smallest_eigenpairs`] failed.
#[derive(Debug, thiserror::Error)]
pub enum SpectrumError {
    /// The iteration cap was reached before every wanted pair converged; `partial` holds the
    /// best pairs found (the first `converged` of them meet the tolerance).
    #[error("{}", not_converged(*converged, *wanted, *iterations, *worst_residual))]
    NotConverged {
        /// Pairs that met the tolerance.
        converged: usize,
        /// Pairs asked for.
        wanted: usize,
        /// Restarts performed.
        iterations: usize,
        /// Largest relative residual among the wanted pairs.
        worst_residual: f64,
        /// The pairs found so far.
        partial: Box<Spectrum>,
    },
    /// `W - sigma M` could not be factorised: it is not positive definite (so `W` is not
    /// positive semi-definite, or `shift` is not negative) or memory ran out.
    #[error("sparse Cholesky factorisation of W - sigma M (sigma = {sigma:e}) failed: {reason}")]
    Factorization {
        /// The shift used.
        sigma: f64,
        /// What faer reported (a non-positive pivot and its index, or out of memory).
        reason: String,
    },
    /// The inertia count says eigenvalues were skipped, even after retries with larger
    /// blocks (not seen on any mesh; it would take an eigenvalue of multiplicity above
    /// `block << 2`).
    #[error(
        "eigensolver skipped eigenvalues: {counted} lie below {point:e} by the inertia of \
         W - point M, but only {found} were found; raise block"
    )]
    Missed {
        /// The check point.
        point: f64,
        /// Eigenvalues below it by the inertia count.
        counted: usize,
        /// Eigenvalues below it found by the solver.
        found: usize,
    },
    /// The progress callback asked to stop.
    #[error("eigensolver cancelled")]
    Cancelled,
    /// The input or parameters are unusable; the message says which.
    #[error("invalid eigenproblem input: {reason}")]
    InvalidInput {
        /// What is wrong.
        reason: String,
    },
    /// The dense eigensolver failed to converge (not expected for symmetric matrices).
    #[error("dense symmetric eigensolver failed: {reason}")]
    Dense {
        /// What faer reported.
        reason: String,
    },
}

fn invalid(reason: impl Into<String>) -> SpectrumError {
    SpectrumError::InvalidInput {
        reason: reason.into(),
    }
}

/// The `min(k, n)` smallest eigenpairs of `W phi = lambda M phi` (module docs for the method and
/// the meaning of `tol`).
///
/// `stiffness` is `W`, `n x n`, symmetric positive semi-definite, stored with both triangles
/// (only the lower one is read); `mass` the `n` positive diagonal entries of `M`. `progress` is
/// called now and then with the fraction of pairs converged so far (`0..=1`); returning `false`
/// cancels the solve ([`SpectrumError::Cancelled`]).
pub fn smallest_eigenpairs(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    params: &SpectrumParams,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Spectrum, SpectrumError> {
    let start = Instant::now();
    let n = mass.len();
    if stiffness.nrows() != n || stiffness.ncols() != n {
        return Err(invalid(format!(
            "stiffness is {} x {} but there are {} masses",
            stiffness.nrows(),
            stiffness.ncols(),
            n
        )));
    }
    if n == 0 {
        return Err(invalid("empty problem (no vertices)"));
    }
    if let Some(i) = mass.iter().position(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(invalid(format!(
            "mass[{i}] = {} is not positive and finite",
            mass[i]
        )));
    }
    if let Some(v) = stiffness.val().iter().find(|v| !v.is_finite()) {
        return Err(invalid(format!("stiffness has a non-finite entry {v}")));
    }
    if params.k == 0 {
        return Err(invalid("k must be at least 1"));
    }
    if !(params.tol > 0.0 && params.tol < 1.0) {
        return Err(invalid(format!("tol = {} must be in (0, 1)", params.tol)));
    }
    if !(params.shift < 0.0 && params.shift.is_finite()) {
        return Err(invalid(format!(
            "shift = {} must be negative and finite",
            params.shift
        )));
    }
    if params.block == 0 {
        return Err(invalid("block must be at least 1"));
    }
    let par = match params.threads {
        1 => Par::Seq,
        t => Par::rayon(t),
    };
    let area: f64 = mass.iter().sum();
    let unit = 1.0 / area;
    let nev = params.k.min(n);
    let block = params.block.min(nev.max(1));
    let mut subspace = if params.subspace == 0 {
        (2 * nev).max(nev + 4 * block)
    } else {
        params.subspace.max(nev + 2 * block)
    };
    subspace = subspace.div_ceil(block) * block;

    let mut info = SolveInfo {
        sigma: params.shift * unit,
        ..SolveInfo::default()
    };
    let (values, vectors, iterations) = if n <= params.dense_below || subspace + block >= n {
        info.dense = true;
        let (v, x) = dense_smallest(stiffness, mass, nev)?;
        (v, x, 0)
    } else {
        let threads = match params.threads {
            0 => std::thread::available_parallelism().map_or(1, |t| t.get()),
            t => t,
        };
        let largest_block = (block << MISS_RETRIES).min(nev);
        let mut op = ShiftInvert::new(
            stiffness,
            mass,
            info.sigma,
            par,
            largest_block,
            threads,
            &mut info,
        )?;
        let mut attempt = 0usize;
        loop {
            let block = (block << attempt).min(nev);
            let lanczos = Lanczos {
                n,
                nev,
                block,
                subspace: subspace.div_ceil(block) * block,
                tol: params.tol,
                max_iter: params.max_iter,
                seed: params.seed.wrapping_add(attempt as u64),
                par,
                threads,
            };
            let check = |y: MatRef<'_, f64>, theta: &[f64]| {
                let lambda: Vec<f64> = theta.iter().map(|t| info.sigma + 1.0 / t).collect();
                let x = scale_rows_inv_sqrt(y, mass);
                relative_residuals(stiffness, mass, unit, &lambda, x.as_ref(), par)
            };
            let out = lanczos.run(&mut op, check, progress)?;
            info.solves = op.solves;
            info.solve_seconds = op.seconds;
            info.ortho_seconds += out.ortho_seconds;
            info.restart_seconds += out.restart_seconds;
            info.block = block;
            info.subspace = lanczos.subspace;
            let lambda: Vec<f64> = out.theta.iter().map(|t| info.sigma + 1.0 / t).collect();
            // Sylvester's law of inertia: no eigenvalue below the check point was skipped.
            let t0 = Instant::now();
            let verdict = if out.iterations < params.max_iter {
                info.factorizations += 1;
                inertia_check(stiffness, mass, unit, &lambda, params.tol, par)?
            } else {
                None // not converged: the caller reports that first
            };
            info.factor_seconds += t0.elapsed().as_secs_f64();
            if let Some((point, counted, found)) = verdict {
                info.inertia_point = point;
                info.inertia_count = counted;
                if counted != found {
                    if attempt < MISS_RETRIES {
                        // A block Lanczos can skip an eigenvalue whose multiplicity exceeds the
                        // block: try again with a block twice as large and another start.
                        attempt += 1;
                        info.retries = attempt;
                        continue;
                    }
                    return Err(SpectrumError::Missed {
                        point,
                        counted,
                        found,
                    });
                }
            }
            let x = scale_rows_inv_sqrt(out.y.as_ref(), mass);
            break (lambda, x, out.iterations);
        }
    };
    info.iterations = iterations;
    let mut spectrum = finish(
        stiffness, mass, unit, values, vectors, params.tol, par, info,
    );
    spectrum.info.seconds = start.elapsed().as_secs_f64();
    if spectrum.converged < nev {
        let worst = spectrum.info.max_residual;
        return Err(SpectrumError::NotConverged {
            converged: spectrum.converged,
            wanted: nev,
            iterations,
            worst_residual: worst,
            partial: Box::new(spectrum),
        });
    }
    progress(1.0);
    Ok(spectrum)
}

/// Sorts the pairs ascending, fixes signs, computes the true residuals.
#[allow(clippy::too_many_arguments)]
fn finish(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    unit: f64,
    values: Vec<f64>,
    vectors: Mat<f64>,
    tol: f64,
    par: Par,
    mut info: SolveInfo,
) -> Spectrum {
    let n = vectors.nrows();
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let values: Vec<f64> = order.iter().map(|&i| values[i]).collect();
    let mut sorted = Mat::<f64>::zeros(n, values.len());
    for (j, &i) in order.iter().enumerate() {
        let col = vectors.col(i);
        let mut big = 0.0f64;
        for r in 0..n {
            if col[r].abs() > big.abs() {
                big = col[r];
            }
        }
        let s = if big < 0.0 { -1.0 } else { 1.0 };
        for r in 0..n {
            sorted[(r, j)] = s * col[r];
        }
    }
    let residuals = relative_residuals(stiffness, mass, unit, &values, sorted.as_ref(), par);
    // Converged = the leading run of pairs that meet the tolerance.
    let converged = residuals.iter().take_while(|r| **r <= tol).count();
    info.max_residual = residuals.iter().cloned().fold(0.0, f64::max);
    Spectrum {
        values,
        vectors: sorted,
        converged,
        residuals,
        info,
    }
}

/// `rho_j = ||W x_j - lambda_j M x_j||_{M^{-1}} / ((|lambda_j| + unit) ||x_j||_M)`.
fn relative_residuals(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    unit: f64,
    lambda: &[f64],
    x: MatRef<'_, f64>,
    par: Par,
) -> Vec<f64> {
    let n = x.nrows();
    let mut wx = Mat::<f64>::zeros(n, x.ncols());
    sparse_dense_matmul(wx.as_mut(), Accum::Replace, stiffness, x, 1.0, par);
    (0..x.ncols())
        .map(|j| {
            let (mut r2, mut x2) = (0.0, 0.0);
            for i in 0..n {
                let xi = x[(i, j)];
                let r = wx[(i, j)] - lambda[j] * mass[i] * xi;
                r2 += r * r / mass[i];
                x2 += xi * xi * mass[i];
            }
            r2.sqrt() / ((lambda[j].abs() + unit) * x2.sqrt())
        })
        .collect()
}

/// `D^{-1} y` row by row, `D = M^{1/2}`.
fn scale_rows_inv_sqrt(y: MatRef<'_, f64>, mass: &[f64]) -> Mat<f64> {
    Mat::from_fn(y.nrows(), y.ncols(), |i, j| y[(i, j)] / mass[i].sqrt())
}

/// Lanczos runs repeated with a doubled block when the inertia check fails.
const MISS_RETRIES: usize = 2;

#[cfg(test)]
mod tests {
    #[test]
    fn no_converged_pair_is_said_plainly() {
        let m = super::not_converged(0, 300, 0, 0.5);
        assert!(m.starts_with("no eigenpair converged (0 of 300)"), "{m}");
        assert!(m.contains("eigen_tol"), "{m}");
        let m = super::not_converged(0, 300, 12, 0.5);
        assert!(m.contains("after 12 restarts"), "{m}");
        assert!(m.contains("eigen_max_restarts"), "{m}");
        let m = super::not_converged(7, 300, 200, 0.5);
        assert!(m.starts_with("only 7 of 300 eigenpairs converged"), "{m}");
    }

    use super::test_support::*;
    use super::*;
    use crate::spectrum::rng::SplitMix;
    use std::f64::consts::PI;

    #[test]
    fn a_block_too_small_for_a_multiplicity_is_caught_and_retried() {
        // The sphere's l = 2 .. 4 eigenvalues have multiplicity 5, 7, 9 (exactly, under
        // icosahedral symmetry only partly: they split into close clusters). A block of one
        // vector sees one direction per eigenspace in exact arithmetic; whatever it misses,
        // the inertia count must catch and the retries fix, so the result equals the dense one.
        let op = operator(&crate::mesh::primitives::icosphere(1.0, 4));
        let dense = solve(
            &op.stiffness,
            &op.mass,
            &SpectrumParams {
                k: 30,
                dense_below: 3000,
                ..SpectrumParams::default()
            },
        );
        assert!(dense.info.dense);
        let p = SpectrumParams {
            k: 30,
            block: 1,
            dense_below: 0,
            ..SpectrumParams::default()
        };
        let s = solve(&op.stiffness, &op.mass, &p);
        assert!(!s.info.dense);
        for (a, b) in s.values.iter().zip(&dense.values) {
            assert!((a - b).abs() <= 1e-7 * (b.abs() + 1.0), "{a} vs {b}");
        }
        let below = s
            .values
            .iter()
            .filter(|&&l| l < s.info.inertia_point)
            .count();
        assert_eq!(s.info.inertia_count, below);
        // (Measured: block 1 and block 2 each skipped eigenvalues; block 4 found them all.)
        assert!(
            s.info.retries >= 1 && s.info.block > 1,
            "nothing was caught"
        );
    }

    #[test]
    fn random_mass_dense_and_sparse_agree() {
        let (nx, ny) = (40, 25);
        let w = grid_graph(nx, ny);
        let mut rng = SplitMix(7);
        let m: Vec<f64> = (0..nx * ny).map(|_| 0.5 + rng.uniform()).collect();
        let dense = solve(&w, &m, &params(50));
        let sparse = solve(
            &w,
            &m,
            &SpectrumParams {
                k: 50,
                dense_below: 0,
                block: 8,
                ..SpectrumParams::default()
            },
        );
        assert!(dense.info.dense && !sparse.info.dense);
        for k in 0..50 {
            let (a, b) = (dense.values[k], sparse.values[k]);
            assert!(
                (a - b).abs() <= 1e-9 * (a.abs() + 1e-3),
                "k={k}: {a} vs {b}"
            );
        }
        assert!(m_orthonormality_error(sparse.vectors.as_ref(), &m) < 1e-8);
        assert!(max_residual(&w, &m, &sparse) <= 1e-8);
        assert!(max_residual(&w, &m, &dense) <= 1e-8);
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let w = path(10);
        let bad_mass = vec![1.0; 9];
        let r = smallest_eigenpairs(w.as_ref(), &bad_mass, &params(3), &mut |_| true);
        assert!(matches!(r, Err(SpectrumError::InvalidInput { .. })));
        let mut m = vec![1.0; 10];
        m[4] = 0.0;
        let r = smallest_eigenpairs(w.as_ref(), &m, &params(3), &mut |_| true);
        assert!(matches!(r, Err(SpectrumError::InvalidInput { .. })));
        let m = vec![1.0; 10];
        let p = SpectrumParams {
            shift: 1.0,
            ..params(3)
        };
        let r = smallest_eigenpairs(w.as_ref(), &m, &p, &mut |_| true);
        assert!(matches!(r, Err(SpectrumError::InvalidInput { .. })));
    }

    fn operator(mesh: &crate::mesh::Mesh) -> crate::laplacian::Operator {
        crate::laplacian::Operator::new(mesh, &crate::laplacian::OperatorParams::default()).unwrap()
    }

    /// Sphere at unit area: `lambda = 4 pi l (l + 1)` with multiplicity `2 l + 1`.
    fn sphere_truth(count: usize) -> Vec<f64> {
        let mut v = Vec::new();
        let mut l = 0usize;
        while v.len() < count {
            for _ in 0..2 * l + 1 {
                v.push(4.0 * PI * (l * (l + 1)) as f64);
            }
            l += 1;
        }
        v.truncate(count);
        v
    }

    fn max_rel_error(values: &[f64], truth: &[f64]) -> f64 {
        values
            .iter()
            .zip(truth)
            .skip(1)
            .map(|(a, b)| (a - b).abs() / b)
            .fold(0.0, f64::max)
    }

    #[test]
    fn icosphere_spectrum_converges_to_spherical_harmonics() {
        // l = 0..5: 36 eigenvalues. Level 3 (642 vertices) takes the dense path, level 4
        // (2562) the sparse one.
        let truth = sphere_truth(36);
        let mut errors = Vec::new();
        for level in [3, 4] {
            let op = operator(&crate::mesh::primitives::icosphere(1.0, level));
            let p = SpectrumParams {
                k: 36,
                dense_below: 1000,
                ..SpectrumParams::default()
            };
            let s = solve(&op.stiffness, &op.mass, &p);
            assert_eq!(s.info.dense, level == 3);
            assert_eq!(s.converged, 36);
            assert!(s.values[0].abs() < 1e-8, "zero mode {}", s.values[0]);
            let e = max_rel_error(&s.values, &truth);
            errors.push(e);
            assert!(m_orthonormality_error(s.vectors.as_ref(), &op.mass) < 1e-8);
            assert!(max_residual(&op.stiffness, &op.mass, &s) <= p.tol);
            // l = 1 and l = 2 are exact triple and quintuple eigenvalues under icosahedral
            // symmetry: their eigenvectors must span full-rank blocks (orthonormality above),
            // and the values must agree to the tolerance.
            for (lo, hi) in [(1, 4), (4, 9)] {
                let spread = s.values[hi - 1] - s.values[lo];
                assert!(
                    spread.abs() < 1e-6 * s.values[lo],
                    "multiplet {lo}..{hi} split by {spread}"
                );
            }
        }
        // Stated tolerance (l <= 5): 6% at level 3 (measured 4.9%), and refinement must reduce it
        // (O(h^2): ~4x per level).
        assert!(errors[0] < 0.06, "level 3 error {}", errors[0]);
        assert!(
            errors[1] < 0.5 * errors[0],
            "errors {errors:?} do not shrink"
        );
    }

    #[test]
    fn free_rectangle_spectrum() {
        // 2 x 1 rectangle at unit area (area 2): lambda = 2 pi^2 (i^2 / 4 + j^2).
        let (w, h) = (2.0, 1.0);
        let mut truth = Vec::new();
        for i in 0..20 {
            for j in 0..10 {
                truth.push(
                    PI * PI * (i as f64 * i as f64 / (w * w) + (j * j) as f64 / (h * h)) * w * h,
                );
            }
        }
        truth.sort_by(f64::total_cmp);
        let mut errors = Vec::new();
        for (nx, ny) in [(40, 20), (80, 40)] {
            let op = operator(&crate::mesh::primitives::grid(w, h, nx, ny));
            let p = SpectrumParams {
                k: 30,
                dense_below: 0,
                ..SpectrumParams::default()
            };
            let s = solve(&op.stiffness, &op.mass, &p);
            assert_eq!(s.converged, 30);
            assert!(max_residual(&op.stiffness, &op.mass, &s) <= p.tol);
            errors.push(max_rel_error(&s.values, &truth[..30]));
        }
        // Stated tolerance: 5% on the first 30 at 40 x 20 cells (measured 3.2%).
        assert!(errors[0] < 0.05, "coarse error {}", errors[0]);
        assert!(
            errors[1] < 0.5 * errors[0],
            "errors {errors:?} do not shrink"
        );
    }

    #[test]
    fn dense_and_sparse_agree_on_a_1000_vertex_mesh() {
        let op = operator(&crate::mesh::primitives::grid(1.3, 1.0, 31, 31));
        assert_eq!(op.mass.len(), 1024);
        let base = SpectrumParams {
            k: 120,
            ..SpectrumParams::default()
        };
        let dense = solve(
            &op.stiffness,
            &op.mass,
            &SpectrumParams {
                dense_below: 2000,
                ..base.clone()
            },
        );
        let sparse = solve(
            &op.stiffness,
            &op.mass,
            &SpectrumParams {
                dense_below: 0,
                subspace: 0,
                ..base
            },
        );
        assert!(dense.info.dense && !sparse.info.dense);
        for k in 0..120 {
            let (a, b) = (dense.values[k], sparse.values[k]);
            assert!((a - b).abs() <= 1e-8 * (a.abs() + 1.0), "k={k}: {a} vs {b}");
        }
        // The eigenspaces agree too: |<v_dense, M v_sparse>| = 1 for simple eigenvalues.
        for k in 1..20 {
            let simple = (dense.values[k] - dense.values[k - 1]).abs() > 1e-3 * dense.values[k]
                && (dense.values[k + 1] - dense.values[k]).abs() > 1e-3 * dense.values[k];
            if simple {
                let c: f64 = (0..1024)
                    .map(|i| dense.vectors[(i, k)] * op.mass[i] * sparse.vectors[(i, k)])
                    .sum();
                assert!((c.abs() - 1.0).abs() < 1e-7, "k={k}: overlap {c}");
            }
        }
    }
}
