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
//! 16-column product costs more than the product). That made Gram-Schmidt 1.35-1.45 s ->
//! 1.04-1.15 s on the 20k-vertex benchmark torus, for `8 n subspace` more bytes (97 MB there,
//! 389 MB at 80k vertices).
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

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::reborrow::{IntoConst, Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};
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
    /// Larger blocks make the triangular solves and products more efficient but need more
    /// vectors: on a 20k-vertex torus, 300 pairs took 1040 solves at 16 and 1376 at 32 (3.1 s
    /// against 3.7 s when measured, before the row copy of the basis; README). Default 16.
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

/// Why [`smallest_eigenpairs`] failed.
#[derive(Debug, thiserror::Error)]
pub enum SpectrumError {
    /// The iteration cap was reached before every wanted pair converged; `partial` holds the
    /// best pairs found (the first `converged` of them meet the tolerance).
    #[error(
        "eigensolver did not converge: {converged} of {wanted} eigenpairs after {iterations} \
         restarts (worst relative residual {worst_residual:.3e}); raise max_iter or subspace"
    )]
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

/// Dense solve: eigendecomposition of `A = D^{-1} W D^{-1}`.
fn dense_smallest(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    nev: usize,
) -> Result<(Vec<f64>, Mat<f64>), SpectrumError> {
    let n = mass.len();
    let mut a = Mat::<f64>::zeros(n, n);
    let inv: Vec<f64> = mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    for j in 0..n {
        let range = stiffness.col_range(j);
        for (&i, &v) in stiffness.row_idx()[range.clone()]
            .iter()
            .zip(&stiffness.val()[range])
        {
            // Lower triangle only, mirrored: a non-symmetric input cannot leak in.
            if i >= j {
                let s = v * inv[i] * inv[j];
                a[(i, j)] += s;
                if i != j {
                    a[(j, i)] += s;
                }
            }
        }
    }
    let eig = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| SpectrumError::Dense {
            reason: format!("{e:?}"),
        })?;
    let s = eig.S();
    let u = eig.U();
    let values: Vec<f64> = (0..nev).map(|j| s[j]).collect();
    let x = Mat::from_fn(n, nev, |i, j| u[(i, j)] * inv[i]);
    Ok((values, x))
}

/// Lanczos runs repeated with a doubled block when the inertia check fails.
const MISS_RETRIES: usize = 2;

/// The inertia check of a sparse solve: picks a point `s` in the widest relative gap among
/// the top tenth of the found eigenvalues `lambda` (any order) and returns
/// `(s, count_below(s), found below s)`, or `None` with fewer than 2 eigenvalues. A gap
/// there is wide compared with the eigenvalues' accuracy, so rounding cannot move one across
/// `s`; the top tenth is covered by the count at `s` only for what lies below `s`.
fn inertia_check(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    unit: f64,
    lambda: &[f64],
    tol: f64,
    par: Par,
) -> Result<Option<(f64, usize, usize)>, SpectrumError> {
    let mut sorted = lambda.to_vec();
    sorted.sort_by(f64::total_cmp);
    let k = sorted.len();
    if k < 2 {
        return Ok(None);
    }
    let from = (k * 9 / 10).saturating_sub(1).min(k - 2);
    let gap = |j: usize| (sorted[j + 1] - sorted[j]) / (sorted[j + 1].abs() + unit);
    let j = (from..k - 1)
        .max_by(|&a, &b| gap(a).total_cmp(&gap(b)))
        .expect("k >= 2");
    if gap(j) < 1e3 * tol {
        // Only clustered eigenvalues at the top: a count between them would be a guess.
        return Ok(None);
    }
    let point = 0.5 * (sorted[j] + sorted[j + 1]);
    let counted = count_below(stiffness, mass, point, par)?;
    Ok(Some((point, counted, j + 1)))
}

/// How many eigenvalues of `W phi = lambda M phi` lie below `s`: the number of negative
/// pivots of the `LDL^T` factorisation of `W - s M` (Sylvester's law of inertia: congruent
/// matrices have the same numbers of negative, zero and positive eigenvalues). `stiffness` as
/// for [`smallest_eigenpairs`]. The factorisation does not pivot; it fails only on an exact
/// zero pivot, then `s` is nudged by one part in 1e10 and the count taken again.
pub fn count_below(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    s: f64,
    par: Par,
) -> Result<usize, SpectrumError> {
    let n = mass.len();
    if stiffness.nrows() != n || stiffness.ncols() != n || !s.is_finite() {
        return Err(invalid(format!(
            "count_below: {} x {} stiffness, {n} masses, point {s}",
            stiffness.nrows(),
            stiffness.ncols()
        )));
    }
    let mut point = s;
    for _ in 0..4 {
        let fail = |reason: String| SpectrumError::Factorization {
            sigma: point,
            reason,
        };
        let (shifted, symbolic) = analyse_shifted(stiffness, mass, point)?;
        let mut values = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default());
        let mut mem = MemBuffer::try_new(req).map_err(|_| fail("out of memory".into()))?;
        let ok = symbolic
            .factorize_numeric_ldlt(
                &mut values,
                shifted.as_ref(),
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .is_ok();
        if !ok {
            point += (point.abs() + 1e-300) * 1e-10;
            continue;
        }
        let mut negative = 0usize;
        match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(sym) => {
                let (cp, ri) = (sym.col_ptr(), sym.row_idx());
                for j in 0..n {
                    for p in cp[j]..cp[j + 1] {
                        if ri[p] == j && values[p] < 0.0 {
                            negative += 1;
                        }
                    }
                }
            }
            SymbolicCholeskyRaw::Supernodal(sym) => {
                let l = SupernodalLdltRef::new(sym, &values);
                for k in 0..sym.n_supernodes() {
                    let d = l.supernode(k).val();
                    negative += (0..d.ncols()).filter(|&j| d[(j, j)] < 0.0).count();
                }
            }
        }
        return Ok(negative);
    }
    Err(SpectrumError::Factorization {
        sigma: s,
        reason: "zero pivot in LDL^T at every nudged point".into(),
    })
}

/// `Op = D (W - sigma M)^{-1} D` through a sparse Cholesky factor.
struct ShiftInvert {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    sqrt_mass: Vec<f64>,
    /// One scratch buffer per solving thread.
    stacks: Vec<MemBuffer>,
    solves: usize,
    seconds: f64,
}

impl ShiftInvert {
    fn new(
        stiffness: SparseColMatRef<'_, usize, f64>,
        mass: &[f64],
        sigma: f64,
        par: Par,
        block: usize,
        threads: usize,
        info: &mut SolveInfo,
    ) -> Result<Self, SpectrumError> {
        let t0 = Instant::now();
        let fail = |reason: String| SpectrumError::Factorization { sigma, reason };
        let (shifted, symbolic) = analyse_shifted(stiffness, mass, sigma)?;
        let mut values = vec![0.0; symbolic.len_val()];
        {
            let req = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
            let mut mem = MemBuffer::try_new(req).map_err(|_| fail("out of memory".into()))?;
            symbolic
                .factorize_numeric_llt(
                    &mut values,
                    shifted.as_ref(),
                    Side::Lower,
                    Default::default(),
                    par,
                    MemStack::new(&mut mem),
                    Default::default(),
                )
                .map_err(|e| fail(format!("{e:?}")))?;
        }
        info.factorizations += 1;
        let threads = threads.clamp(1, block);
        let req = symbolic.solve_in_place_scratch::<f64>(block.div_ceil(threads), Par::Seq);
        let stacks = (0..threads)
            .map(|_| MemBuffer::try_new(req))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| fail("out of memory".into()))?;
        info.factor_seconds += t0.elapsed().as_secs_f64();
        Ok(Self {
            symbolic,
            values,
            sqrt_mass: mass.iter().map(|m| m.sqrt()).collect(),
            stacks,
            solves: 0,
            seconds: 0.0,
        })
    }

    /// `x <- Op x` for a block of at most `block` columns.
    fn apply(&mut self, mut x: MatMut<'_, f64>) {
        let t0 = Instant::now();
        let n = x.nrows();
        for j in 0..x.ncols() {
            for i in 0..n {
                x[(i, j)] *= self.sqrt_mass[i];
            }
        }
        // Each thread solves its share of the columns sequentially. faer's own parallel
        // triangular solve (Par::rayon) was 5.6 times slower than one sequential solve of the
        // whole block on a 20k-vertex torus (4.4 s against 0.79 s for 1376 vectors on 2
        // cores): its tasks are far too small for rayon's overhead.
        let llt = LltRef::new(&self.symbolic, &self.values);
        let per = x.ncols().div_ceil(self.stacks.len()).max(1);
        if self.stacks.len() == 1 || x.ncols() <= per {
            llt.solve_in_place_with_conj(
                Conj::No,
                x.rb_mut(),
                Par::Seq,
                MemStack::new(&mut self.stacks[0]),
            );
        } else {
            std::thread::scope(|scope| {
                let mut rest = x.rb_mut();
                for stack in self.stacks.iter_mut() {
                    let c = per.min(rest.ncols());
                    if c == 0 {
                        break;
                    }
                    let (part, tail) = rest.split_at_col_mut(c);
                    rest = tail;
                    scope.spawn(move || {
                        llt.solve_in_place_with_conj(Conj::No, part, Par::Seq, MemStack::new(stack))
                    });
                }
            });
        }
        for j in 0..x.ncols() {
            for i in 0..n {
                x[(i, j)] *= self.sqrt_mass[i];
            }
        }
        self.solves += x.ncols();
        self.seconds += t0.elapsed().as_secs_f64();
    }
}

/// `W - sigma M` (lower triangle) and its symbolic factorisation (AMD ordering), shared by
/// the shift-invert factor and the inertia count.
fn analyse_shifted(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    sigma: f64,
) -> Result<(SparseColMat<usize, f64>, SymbolicCholesky<usize>), SpectrumError> {
    let fail = |reason: String| SpectrumError::Factorization { sigma, reason };
    let shifted = shifted_lower(stiffness, mass, sigma).map_err(fail)?;
    let symbolic = factorize_symbolic_cholesky(
        shifted.symbolic(),
        Side::Lower,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams::default(),
    )
    .map_err(|e| fail(format!("symbolic analysis: {e:?}")))?;
    Ok((shifted, symbolic))
}

/// The lower triangle of `W - sigma M`, with every diagonal entry present and rows sorted.
fn shifted_lower(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: &[f64],
    sigma: f64,
) -> Result<SparseColMat<usize, f64>, String> {
    let n = mass.len();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut val = Vec::new();
    let mut col: Vec<(usize, f64)> = Vec::new();
    col_ptr.push(0usize);
    for j in 0..n {
        col.clear();
        let range = stiffness.col_range(j);
        for (&i, &v) in stiffness.row_idx()[range.clone()]
            .iter()
            .zip(&stiffness.val()[range])
        {
            if i >= j {
                col.push((i, v));
            }
        }
        col.push((j, -sigma * mass[j]));
        col.sort_unstable_by_key(|e| e.0);
        let mut last = usize::MAX;
        for &(i, v) in &col {
            if i == last {
                *val.last_mut().expect("pushed before") += v;
            } else {
                row_idx.push(i);
                val.push(v);
                last = i;
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    Ok(SparseColMat::new(symbolic, val))
}

/// A small reproducible generator (SplitMix64) for the random start block: no dependency, and
/// the same seed gives the same spectrum on every platform.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `(0, 1]`.
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

struct Lanczos {
    n: usize,
    nev: usize,
    block: usize,
    subspace: usize,
    tol: f64,
    max_iter: usize,
    seed: u64,
    par: Par,
    /// Threads for the tall-skinny Gram-Schmidt products.
    threads: usize,
}

struct LanczosOut {
    /// Ritz values of `Op`, descending (so `lambda` ascending).
    theta: Vec<f64>,
    /// Ritz vectors of `Op` (orthonormal columns).
    y: Mat<f64>,
    iterations: usize,
    /// Seconds in Gram-Schmidt.
    ortho_seconds: f64,
    /// Seconds in Rayleigh-Ritz, residual checks and restarts.
    restart_seconds: f64,
}

impl Lanczos {
    /// Thick-restart block Lanczos with locking for the `nev` largest eigenvalues of the
    /// symmetric positive definite `op`. `check` returns the true relative residuals of
    /// candidate Ritz pairs (Ritz vectors of `Op`, Ritz values `theta`).
    ///
    /// Columns `0..nlock` of the basis hold locked (converged, checked) Ritz vectors: every new
    /// block is still orthogonalised against them, but they leave the Rayleigh-Ritz problem and
    /// the restart products, which then shrink as pairs converge.
    fn run(
        &self,
        op: &mut ShiftInvert,
        check: impl Fn(MatRef<'_, f64>, &[f64]) -> Vec<f64>,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<LanczosOut, SpectrumError> {
        let (n, b, m, nev, par) = (self.n, self.block, self.subspace, self.nev, self.par);
        let mut rng = SplitMix(self.seed ^ 0x5348_4150_455F_5445);
        let mut v = Mat::<f64>::zeros(n, m);
        // The same basis stored by rows (`vt = V^T`, `m x n`), kept in step with `v`: faer's
        // kernels subtract `V h` from a 16-column block about twice as fast from this layout
        // as from `V` itself, and form `V^T w` fastest from `V` (see `subtract_product_t`).
        let mut vt = Mat::<f64>::zeros(m, n);
        let mut t = Mat::<f64>::zeros(m, m);
        let mut w = Mat::<f64>::zeros(n, b);
        let mut r = Mat::<f64>::zeros(b, b);
        let (mut ortho, mut restart) = (0.0f64, 0.0f64);

        // Start block: random, orthonormalised.
        for j in 0..b {
            for i in 0..n {
                w[(i, j)] = rng.normal();
            }
        }
        orthonormalize_block(
            v.as_ref().subcols(0, 0),
            w.as_mut(),
            r.as_mut(),
            &mut rng,
            self.threads,
            par,
        );
        v.as_mut().subcols_mut(0, b).copy_from(&w);
        sync_rows(vt.as_mut(), v.as_ref(), 0, b, self.threads);
        let mut nlock = 0usize; // locked columns 0..nlock
        let mut locked_theta: Vec<f64> = Vec::new();
        let mut p = 0usize; // first column of the active block
        // First column the new block couples to in exact arithmetic: the previous block, or
        // after a restart the kept Ritz vectors (the arrow of T).
        let mut local_from = 0usize;
        let mut filled = b; // columns of V in use
        // Threshold on the Krylov residual estimate ||r|| / theta; tightened whenever the true
        // residual check rejects a pair the estimate accepted.
        let mut est_tol = self.tol;
        let mut iterations = 0usize;
        loop {
            // Expand the basis block by block until it is full.
            loop {
                w.copy_from(v.as_ref().subcols(p, b));
                op.apply(w.as_mut());
                let t0 = Instant::now();
                let vb = v.as_ref().subcols(0, filled);
                let h =
                    self.orthogonalize(vb, vt.as_ref().subrows(0, filled), local_from, w.as_mut());
                // Coefficients against locked vectors are dropped (they are residual-sized).
                for j in 0..b {
                    for i in nlock..filled {
                        t[(i, p + j)] = h[(i, j)];
                        t[(p + j, i)] = h[(i, j)];
                    }
                }
                // Symmetrise the diagonal block (rounding makes H_pp slightly asymmetric).
                for j in 0..b {
                    for i in 0..j {
                        let s = 0.5 * (t[(p + i, p + j)] + t[(p + j, p + i)]);
                        t[(p + i, p + j)] = s;
                        t[(p + j, p + i)] = s;
                    }
                }
                orthonormalize_block(vb, w.as_mut(), r.as_mut(), &mut rng, self.threads, par);
                ortho += t0.elapsed().as_secs_f64();
                if filled + b > m {
                    break;
                }
                v.as_mut().subcols_mut(filled, b).copy_from(&w);
                sync_rows(vt.as_mut(), v.as_ref(), filled, b, self.threads);
                for j in 0..b {
                    for i in 0..b {
                        t[(filled + i, p + j)] = r[(i, j)];
                        t[(p + j, filled + i)] = r[(i, j)];
                    }
                }
                local_from = p;
                p = filled;
                filled += b;
                if !progress(0.99 * nlock as f64 / nev as f64) {
                    return Err(SpectrumError::Cancelled);
                }
            }
            if !progress(0.99 * nlock as f64 / nev as f64) {
                return Err(SpectrumError::Cancelled);
            }
            // Rayleigh-Ritz on the active part of T; W, R hold the residual block.
            let t0 = Instant::now();
            let o = nlock;
            let na = filled - o;
            let eig = t
                .as_ref()
                .submatrix(o, o, na, na)
                .self_adjoint_eigen(Side::Lower)
                .map_err(|e| SpectrumError::Dense {
                    reason: format!("Rayleigh-Ritz: {e:?}"),
                })?;
            // Descending theta.
            let theta: Vec<f64> = (0..na).rev().map(|j| eig.S()[j]).collect();
            let s = Mat::from_fn(na, na, |i, j| eig.U()[(i, na - 1 - j)]);
            // Residual estimates ||R s_last|| / theta for each Ritz pair.
            let mut rs = Mat::<f64>::zeros(b, na);
            matmul(
                rs.as_mut(),
                Accum::Replace,
                r.as_ref(),
                s.as_ref().subrows(p - o, b),
                1.0,
                par,
            );
            let est: Vec<f64> = (0..na)
                .map(|j| rs.col(j).norm_l2() / theta[j].abs())
                .collect();
            iterations += 1;
            let remaining = nev - nlock;
            // Candidates to lock: the leading run accepted by the estimate, then confirmed by
            // the true residual.
            let cand = est
                .iter()
                .take(remaining)
                .take_while(|e| **e <= est_tol)
                .count();
            let keep = (remaining + (m - nev) / 2)
                .max(cand)
                .min(m - nlock - 2 * b)
                .min(na);
            // Ritz vectors to form: the kept ones, the lock candidates, and (for the early exit)
            // all the still wanted ones.
            let kk = keep.max(cand).max(remaining.min(na));
            // In place, panel by panel: no second n x kk buffer.
            let vact = v.as_mut().subcols_mut(o, na);
            rotate_in_place(vact, s.as_ref().subcols(0, kk), self.threads);
            let mut lock = 0;
            if cand > 0 {
                let res = check(v.as_ref().subcols(o, cand), &theta[..cand]);
                lock = res.iter().take_while(|x| **x <= self.tol).count();
                if lock < cand {
                    let worst = res[lock];
                    est_tol = (est_tol * 0.5).min(est_tol * self.tol / worst).max(1e-15);
                }
            }
            locked_theta.extend_from_slice(&theta[..lock]);
            nlock += lock;
            let done = nlock >= nev;
            if done || iterations >= self.max_iter {
                // Done, or out of iterations: the locked pairs then the best active Ritz pairs
                // (the caller reports how many converged).
                let mut th = locked_theta;
                th.extend_from_slice(&theta[lock..lock + (nev - nlock)]);
                let cols = nev.min(o + kk);
                restart += t0.elapsed().as_secs_f64();
                return Ok(LanczosOut {
                    theta: th[..cols].to_vec(),
                    y: v.as_ref().subcols(0, cols).to_owned(),
                    iterations,
                    ortho_seconds: ortho,
                    restart_seconds: restart,
                });
            }
            // Thick restart: active = the kept, unlocked Ritz vectors, then the residual block.
            let keep = keep.max(lock);
            t.fill(0.0);
            for j in lock..keep {
                t[(o + j, o + j)] = theta[j];
                for i in 0..b {
                    t[(o + keep + i, o + j)] = rs[(i, j)];
                    t[(o + j, o + keep + i)] = rs[(i, j)];
                }
            }
            p = o + keep;
            local_from = o;
            filled = p + b;
            v.as_mut().subcols_mut(p, b).copy_from(&w);
            sync_rows(vt.as_mut(), v.as_ref(), o, keep + b, self.threads);
            restart += t0.elapsed().as_secs_f64();
        }
    }
}

impl Lanczos {
    /// Orthogonalises the new block `w = Op V_p` against the basis `vb` and returns the
    /// coefficients `h` (`vb.ncols() x b`) with `w_in = vb h + w_out`.
    ///
    /// In exact arithmetic `w` only has components on the columns `local_from..` (the block
    /// recurrence: the previous and the current block, or after a restart the kept Ritz
    /// vectors), so the first pass projects on those alone and one full classical Gram-Schmidt
    /// pass then removes what rounding left on the rest (the full reorthogonalisation). A
    /// third, full pass runs only when the full pass removed a sizeable part of a column
    /// (its norm fell below `1 / sqrt 2` of what it was: the test of Daniel, Gragg, Kaufman
    /// and Stewart), which is when one pass is not enough. Two full passes every time, as
    /// before, cost about 1.8 times as much (measured in the README's figures) for no digit.
    fn orthogonalize(
        &self,
        vb: MatRef<'_, f64>,
        vbt: MatRef<'_, f64>,
        local_from: usize,
        mut w: MatMut<'_, f64>,
    ) -> Mat<f64> {
        let (filled, b) = (vb.ncols(), w.ncols());
        let mut h = Mat::<f64>::zeros(filled, b);
        let local = vb.subcols(local_from, filled - local_from);
        let mut h1 = Mat::<f64>::zeros(filled - local_from, b);
        inner_product(h1.as_mut(), local, w.rb(), self.threads);
        subtract_product_t(
            w.rb_mut(),
            vbt.subrows(local_from, filled - local_from),
            h1.as_ref(),
            self.threads,
        );
        h.as_mut()
            .subrows_mut(local_from, filled - local_from)
            .copy_from(&h1);
        let mut h2 = Mat::<f64>::zeros(filled, b);
        for pass in 0..2 {
            let before: Vec<f64> = (0..b).map(|j| col_norm(w.rb().col(j))).collect();
            inner_product(h2.as_mut(), vb, w.rb(), self.threads);
            subtract_product_t(w.rb_mut(), vbt, h2.as_ref(), self.threads);
            h += &h2;
            let again = (0..b).any(|j| {
                let after = col_norm(w.rb().col(j));
                after < std::f64::consts::FRAC_1_SQRT_2 * before[j]
            });
            if pass == 1 || !again {
                break;
            }
        }
        h
    }
}

/// Rows per sequential kernel call in the tall-skinny products: the panel of `V` stays in
/// cache while it is used.
const PANEL: usize = 2048;

/// `h = V^T w` (`V` is `n x m`, `w` is `n x b`, `b` small), split by rows over `threads`
/// threads. faer's general matmul is several times slower on this shape (a tiny output and a
/// huge inner dimension) than on `w^T V` computed panel by panel, which is what this does.
fn inner_product(mut h: MatMut<'_, f64>, v: MatRef<'_, f64>, w: MatRef<'_, f64>, threads: usize) {
    let (n, m, b) = (v.nrows(), v.ncols(), w.ncols());
    let part = |r0: usize, r1: usize| -> Mat<f64> {
        let mut ht = Mat::<f64>::zeros(b, m);
        let mut r = r0;
        while r < r1 {
            let c = PANEL.min(r1 - r);
            matmul(
                ht.as_mut(),
                Accum::Add,
                w.subrows(r, c).transpose(),
                v.subrows(r, c),
                1.0,
                Par::Seq,
            );
            r += c;
        }
        ht
    };
    let threads = threads.clamp(1, n.div_ceil(PANEL).max(1));
    let total = if threads == 1 {
        part(0, n)
    } else {
        let step = n.div_ceil(threads);
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|k| {
                    let (r0, r1) = ((k * step).min(n), ((k + 1) * step).min(n));
                    scope.spawn(move || part(r0, r1))
                })
                .collect();
            let mut sum = Mat::<f64>::zeros(b, m);
            for hd in handles {
                sum += hd.join().expect("Gram-Schmidt worker panicked");
            }
            sum
        })
    };
    h.copy_from(total.transpose());
}

/// `w -= V h` from the basis stored by rows (`vt = V^T`, `k x n`), split by rows over
/// `threads` threads. Each thread copies its rows of `w` into a `b x rows` buffer, subtracts
/// `h^T V^T` panel by panel and copies back. faer's kernels run this shape (a 16-row output,
/// `V^T` as the unpacked right operand) at 35 to 48 GFlop/s against 15 to 30 for `w -= V h`
/// with `V` by columns (measured on this 2-core machine at 20k x 600, 16 columns), and the
/// two copies of a 20k x 16 block are small beside the product.
fn subtract_product_t(w: MatMut<'_, f64>, vt: MatRef<'_, f64>, h: MatRef<'_, f64>, threads: usize) {
    let ht = h.transpose();
    for_row_chunks(w, threads, |mut w, r0| {
        let rows = w.nrows();
        let vt = vt.subcols(r0, rows);
        let mut wt = w.rb().transpose().to_owned();
        let mut r = 0;
        while r < rows {
            let c = PANEL.min(rows - r);
            matmul(
                wt.as_mut().subcols_mut(r, c),
                Accum::Add,
                ht,
                vt.subcols(r, c),
                -1.0,
                Par::Seq,
            );
            r += c;
        }
        w.copy_from(wt.transpose());
    });
}

/// `vt[c0..c0 + k, :] <- V[:, c0..c0 + k]^T`: keeps the row-stored copy of the basis in step,
/// split by vertices over `threads` threads.
fn sync_rows(vt: MatMut<'_, f64>, v: MatRef<'_, f64>, c0: usize, k: usize, threads: usize) {
    let src = v.subcols(c0, k);
    // Vertices are the rows of `dst^T` (`n x k`), so the split is by rows there too.
    let dst = vt.subrows_mut(c0, k).transpose_mut();
    for_row_chunks(dst, threads, |mut d, r0| {
        d.copy_from(src.subrows(r0, d.nrows()));
    });
}

/// `V[:, 0..k] <- V S` for `V` of `n x m` and `S` of `m x k` (`k <= m`), one panel of rows at
/// a time (each panel's product goes through a small buffer), rows split over `threads`.
fn rotate_in_place(v: MatMut<'_, f64>, s: MatRef<'_, f64>, threads: usize) {
    let k = s.ncols();
    for_row_chunks(v, threads, |mut v, _| {
        let rows = v.nrows();
        let mut buf = Mat::<f64>::zeros(PANEL.min(rows), k);
        let mut r = 0;
        while r < rows {
            let c = PANEL.min(rows - r);
            let mut out = buf.as_mut().subrows_mut(0, c);
            matmul(
                out.rb_mut(),
                Accum::Replace,
                v.rb().subrows(r, c),
                s,
                1.0,
                Par::Seq,
            );
            v.rb_mut().submatrix_mut(r, 0, c, k).copy_from(out.rb());
            r += c;
        }
    });
}

/// Runs `f(chunk, first_row)` on consecutive row chunks of `m`, one chunk per thread (at most
/// `threads`, and no more than one per [`PANEL`] rows), on scoped threads; sequentially when
/// one thread is left.
fn for_row_chunks(m: MatMut<'_, f64>, threads: usize, f: impl Fn(MatMut<'_, f64>, usize) + Sync) {
    let n = m.nrows();
    let threads = threads.clamp(1, n.div_ceil(PANEL).max(1));
    if threads == 1 {
        f(m, 0);
        return;
    }
    let step = n.div_ceil(threads);
    let f = &f;
    std::thread::scope(|scope| {
        let mut rest = m;
        let mut r0 = 0;
        for _ in 0..threads {
            let c = step.min(rest.nrows());
            let (a, b) = rest.split_at_row_mut(c);
            scope.spawn(move || f(a, r0));
            rest = b;
            r0 += c;
        }
    });
}

/// Orthonormalises the columns of `w` (already orthogonal to `basis`) among themselves,
/// writing `w_in = w_out R` into `r` (upper triangular).
///
/// First by Cholesky QR twice on the column-scaled block ([`cholesky_qr2`]): three
/// matrix-matrix passes over `w`, where modified Gram-Schmidt is `b^2` vector passes (it was
/// 0.94 s of a 3.8 s solve at 17k vertices). When the block is too close to rank deficient
/// for that, by [`gram_schmidt_block`].
fn orthonormalize_block(
    basis: MatRef<'_, f64>,
    mut w: MatMut<'_, f64>,
    mut r: MatMut<'_, f64>,
    rng: &mut SplitMix,
    threads: usize,
    par: Par,
) {
    let saved = w.rb().to_owned();
    if let Some(rr) = cholesky_qr2(w.rb_mut(), threads) {
        r.copy_from(&rr);
        return;
    }
    w.copy_from(&saved);
    gram_schmidt_block(basis, w, r, rng, par);
}

/// Cholesky QR, twice, of `w` (`n x b`, `b` small) with its columns scaled to unit norm
/// first: `G = W^T W = L L^T`, `W <- W L^{-T}`, repeated once (the second pass restores
/// orthogonality to rounding level, "CholeskyQR2"). Returns `R` with `w_in = w_out R`, or
/// `None` (leaving `w` modified) when the scaled block's Gram matrix is not safely positive
/// definite: its condition number must stay below about `1 / sqrt(eps)` for the method to be
/// accurate, and the test on the pivots of `L` asks for a margin below that.
fn cholesky_qr2(mut w: MatMut<'_, f64>, threads: usize) -> Option<Mat<f64>> {
    let b = w.ncols();
    let norms: Vec<f64> = (0..b).map(|j| col_norm(w.rb().col(j))).collect();
    if norms.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return None;
    }
    let smallest = norms.iter().cloned().fold(f64::INFINITY, f64::min);
    let largest = norms.iter().cloned().fold(0.0, f64::max);
    if smallest < 1e-300 * largest.max(1.0) {
        return None;
    }
    for (j, d) in norms.iter().enumerate() {
        let inv = 1.0 / d;
        for x in w.rb_mut().col_mut(j).iter_mut() {
            *x *= inv;
        }
    }
    let mut r = Mat::<f64>::from_fn(b, b, |i, j| if i == j { norms[j] } else { 0.0 });
    for pass in 0..2 {
        let mut g = Mat::<f64>::zeros(b, b);
        inner_product(g.as_mut(), w.rb(), w.rb(), threads);
        let llt = g.llt(Side::Lower).ok()?;
        let l = llt.L();
        // Pivots of L are the norms of the columns after projecting out the previous ones:
        // the first pass needs them away from zero (cond(W) below ~1e6), the second pass
        // near one.
        let floor = if pass == 0 { 1e-6 } else { 0.5 };
        if (0..b).any(|j| !(l[(j, j)] > floor)) {
            return None;
        }
        let mut linv = Mat::<f64>::identity(b, b);
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, linv.as_mut(), Par::Seq);
        // W <- W L^{-T};  R <- L^T R.
        rotate_in_place(w.rb_mut(), linv.transpose(), threads);
        r = l.transpose() * &r;
    }
    Some(r)
}

/// Modified Gram-Schmidt with one reorthogonalisation, writing `w_in = w_out R` into `r`.
/// A column that vanishes (the block is rank deficient: the Krylov space has an invariant
/// subspace) is replaced by a random vector orthogonal to `basis` and to the previous columns,
/// with a zero in `R` so the Krylov relation stays exact.
fn gram_schmidt_block(
    basis: MatRef<'_, f64>,
    mut w: MatMut<'_, f64>,
    mut r: MatMut<'_, f64>,
    rng: &mut SplitMix,
    par: Par,
) {
    let (n, b) = (w.nrows(), w.ncols());
    r.fill(0.0);
    for j in 0..b {
        let before = col_norm(w.rb().col(j));
        for _ in 0..2 {
            for i in 0..j {
                let c = w.rb().col(i).transpose() * w.rb().col(j);
                r[(i, j)] += c;
                let (qi, mut wj) = split_cols(w.rb_mut(), i, j);
                wj -= c * qi;
            }
        }
        let mut nrm = col_norm(w.rb().col(j));
        if nrm <= 1e-10 * before || nrm == 0.0 {
            // Breakdown: replace with a random direction orthogonal to everything so far.
            for i in 0..n {
                w[(i, j)] = rng.normal();
            }
            for _ in 0..2 {
                if basis.ncols() > 0 {
                    let mut c = Mat::<f64>::zeros(basis.ncols(), 1);
                    matmul(
                        c.as_mut(),
                        Accum::Replace,
                        basis.transpose(),
                        w.rb().subcols(j, 1),
                        1.0,
                        par,
                    );
                    matmul(
                        w.rb_mut().subcols_mut(j, 1),
                        Accum::Add,
                        basis,
                        c.as_ref(),
                        -1.0,
                        par,
                    );
                }
                for i in 0..j {
                    let c = w.rb().col(i).transpose() * w.rb().col(j);
                    let (qi, mut wj) = split_cols(w.rb_mut(), i, j);
                    wj -= c * qi;
                }
            }
            nrm = col_norm(w.rb().col(j));
            r[(j, j)] = 0.0;
        } else {
            r[(j, j)] = nrm;
        }
        let inv = 1.0 / nrm;
        for i in 0..n {
            w[(i, j)] *= inv;
        }
    }
}

/// Euclidean norm of a column, by a plain sum of squares in eight lanes.
///
/// faer's `norm_l2` guards against overflow and underflow with scaled, pairwise sums; on the
/// Lanczos vectors (entries of order `1 / sqrt n`, far from the limits of `f64`) that guard
/// cost 0.4 s of a 3.6 s solve at 20k vertices (about 3000 norms of 20k entries; 0.02 s
/// now). The plain sum is kept when it is a normal number well inside the range of `f64`,
/// faer's guarded norm is used otherwise.
fn col_norm(c: faer::ColRef<'_, f64>) -> f64 {
    let Some(contiguous) = c.try_as_col_major() else {
        return c.norm_l2();
    };
    let x = contiguous.as_slice();
    let mut acc = [0.0f64; 8];
    let mut chunks = x.chunks_exact(8);
    for ch in &mut chunks {
        for (a, v) in acc.iter_mut().zip(ch) {
            *a += v * v;
        }
    }
    let sum: f64 = acc.iter().sum::<f64>() + chunks.remainder().iter().map(|v| v * v).sum::<f64>();
    if sum.is_normal() && sum > 1e-280 && sum < 1e280 {
        sum.sqrt()
    } else {
        c.norm_l2()
    }
}

/// Column `i` (read) and column `j > i` (write) of one matrix.
fn split_cols<'a>(
    w: MatMut<'a, f64>,
    i: usize,
    j: usize,
) -> (faer::ColRef<'a, f64>, faer::ColMut<'a, f64>) {
    debug_assert!(i < j);
    let (left, right) = w.split_at_col_mut(j);
    (left.into_const().col(i), right.col_mut(0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;
    use std::f64::consts::PI;

    /// Path-graph Laplacian with free (Neumann) ends: eigenvalues `2 - 2 cos(k pi / n)`.
    fn path(n: usize) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for i in 0..n {
            let deg = if i == 0 || i == n - 1 { 1.0 } else { 2.0 };
            t.push(Triplet::new(i, i, deg));
            if i + 1 < n {
                t.push(Triplet::new(i, i + 1, -1.0));
                t.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    /// Grid graph Laplacian `nx x ny` (Kronecker sum of two paths): eigenvalues
    /// `(2 - 2 cos(i pi / nx)) + (2 - 2 cos(j pi / ny))`, with repeated values when nx = ny.
    fn grid_graph(nx: usize, ny: usize) -> SparseColMat<usize, f64> {
        let id = |i: usize, j: usize| j * nx + i;
        let mut t = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let mut deg = 0.0;
                let mut nb = |a: usize, t: &mut Vec<Triplet<usize, usize, f64>>| {
                    t.push(Triplet::new(id(i, j), a, -1.0));
                    deg += 1.0;
                };
                if i > 0 {
                    nb(id(i - 1, j), &mut t);
                }
                if i + 1 < nx {
                    nb(id(i + 1, j), &mut t);
                }
                if j > 0 {
                    nb(id(i, j - 1), &mut t);
                }
                if j + 1 < ny {
                    nb(id(i, j + 1), &mut t);
                }
                t.push(Triplet::new(id(i, j), id(i, j), deg));
            }
        }
        SparseColMat::try_new_from_triplets(nx * ny, nx * ny, &t).unwrap()
    }

    fn grid_graph_spectrum(nx: usize, ny: usize) -> Vec<f64> {
        let mut v = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                v.push(
                    2.0 - 2.0 * (i as f64 * PI / nx as f64).cos() + 2.0
                        - 2.0 * (j as f64 * PI / ny as f64).cos(),
                );
            }
        }
        v.sort_by(f64::total_cmp);
        v
    }

    fn params(k: usize) -> SpectrumParams {
        SpectrumParams {
            k,
            ..SpectrumParams::default()
        }
    }

    fn solve(w: &SparseColMat<usize, f64>, m: &[f64], p: &SpectrumParams) -> Spectrum {
        smallest_eigenpairs(w.as_ref(), m, p, &mut |_| true).unwrap()
    }

    /// `max |V^T M V - I|`.
    fn m_orthonormality_error(v: MatRef<'_, f64>, m: &[f64]) -> f64 {
        let mv = Mat::from_fn(v.nrows(), v.ncols(), |i, j| m[i] * v[(i, j)]);
        let g = v.transpose() * &mv;
        let mut e = 0.0f64;
        for j in 0..g.ncols() {
            for i in 0..g.nrows() {
                let id = if i == j { 1.0 } else { 0.0 };
                e = e.max((g[(i, j)] - id).abs());
            }
        }
        e
    }

    /// Relative residuals recomputed here, independently of the solver's bookkeeping.
    fn max_residual(w: &SparseColMat<usize, f64>, m: &[f64], s: &Spectrum) -> f64 {
        let wv = w * &s.vectors;
        let mut worst = 0.0f64;
        for j in 0..s.values.len() {
            let mut r2 = 0.0;
            for i in 0..m.len() {
                let r = wv[(i, j)] - s.values[j] * m[i] * s.vectors[(i, j)];
                r2 += r * r / m[i];
            }
            let area: f64 = m.iter().sum();
            worst = worst.max(r2.sqrt() / (s.values[j].abs() + 1.0 / area));
        }
        worst
    }

    #[test]
    fn path_graph_sparse_matches_closed_form() {
        let n = 3000;
        let w = path(n);
        let m = vec![1.0; n];
        let p = SpectrumParams {
            k: 40,
            dense_below: 0,
            ..SpectrumParams::default()
        };
        let s = solve(&w, &m, &p);
        assert!(!s.info.dense);
        assert_eq!(s.converged, 40);
        for (k, &l) in s.values.iter().enumerate() {
            let exact = 2.0 - 2.0 * (k as f64 * PI / n as f64).cos();
            assert!(
                (l - exact).abs() <= 1e-9 * (exact + 1e-3),
                "k={k}: {l} vs {exact}"
            );
        }
        assert!(m_orthonormality_error(s.vectors.as_ref(), &m) < 1e-8);
        assert!(max_residual(&w, &m, &s) <= p.tol);
        // The inertia check ran in the top tenth of the spectrum and agreed.
        let point = s.info.inertia_point;
        assert!(
            point > s.values[30] && point < s.values[39],
            "point {point}"
        );
        let below = s.values.iter().filter(|&&l| l < point).count();
        assert_eq!(s.info.inertia_count, below);
        assert_eq!(s.info.retries, 0);
    }

    #[test]
    fn inertia_counts_the_eigenvalues_below_a_point() {
        // Path graph with a non-uniform mass: the count must match the dense eigenvalues at
        // points between them, on both sides of zero and past the top.
        let n = 400;
        let w = path(n);
        let m: Vec<f64> = (0..n).map(|i| 0.5 + (i % 7) as f64 * 0.25).collect();
        let all = dense_smallest(w.as_ref(), &m, n).unwrap().0;
        for j in [0, 1, 17, 200, 398] {
            let point = 0.5 * (all[j] + all[j + 1]);
            let counted = count_below(w.as_ref(), &m, point, Par::Seq).unwrap();
            assert_eq!(counted, j + 1, "between eigenvalues {j} and {}", j + 1);
        }
        assert_eq!(count_below(w.as_ref(), &m, -1e-3, Par::Seq).unwrap(), 0);
        assert_eq!(count_below(w.as_ref(), &m, 1e3, Par::Seq).unwrap(), n);
    }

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
    fn path_graph_dense_matches_closed_form() {
        let n = 200;
        let w = path(n);
        let m = vec![0.5; n];
        let s = solve(&w, &m, &params(30));
        assert!(s.info.dense);
        for (k, &l) in s.values.iter().enumerate() {
            // M = 0.5 I doubles the eigenvalues.
            let exact = 2.0 * (2.0 - 2.0 * (k as f64 * PI / n as f64).cos());
            assert!(
                (l - exact).abs() <= 1e-10 * (exact + 1.0),
                "k={k}: {l} vs {exact}"
            );
        }
        assert!(m_orthonormality_error(s.vectors.as_ref(), &m) < 1e-10);
    }

    #[test]
    fn fewer_vertices_than_k_gives_all_pairs() {
        let n = 50;
        let w = path(n);
        let m = vec![1.0; n];
        let s = solve(&w, &m, &params(300));
        assert_eq!(s.values.len(), n);
        assert_eq!(s.converged, n);
        let top = 2.0 - 2.0 * ((n - 1) as f64 * PI / n as f64).cos();
        assert!((s.values[n - 1] - top).abs() < 1e-10);
    }

    #[test]
    fn repeated_eigenvalues_have_independent_vectors() {
        // Square grid: lambda(i, j) = lambda(j, i), so most eigenvalues are double.
        let (nx, ny) = (60, 60);
        let w = grid_graph(nx, ny);
        let m = vec![1.0; nx * ny];
        let p = SpectrumParams {
            k: 60,
            dense_below: 0,
            ..SpectrumParams::default()
        };
        let s = solve(&w, &m, &p);
        let exact = grid_graph_spectrum(nx, ny);
        for k in 0..60 {
            assert!(
                (s.values[k] - exact[k]).abs() <= 1e-9 * (exact[k] + 1e-3),
                "k={k}: {} vs {}",
                s.values[k],
                exact[k]
            );
        }
        // Independence: V^T M V = I implies full rank of every eigenspace block.
        assert!(m_orthonormality_error(s.vectors.as_ref(), &m) < 1e-8);
        // Rank of the block for the double eigenvalue at positions 1, 2 via its Gram matrix.
        assert!((s.values[1] - s.values[2]).abs() < 1e-10);
        let b = s.vectors.as_ref().subcols(1, 2);
        let g = b.transpose() * b;
        let det = g[(0, 0)] * g[(1, 1)] - g[(0, 1)] * g[(1, 0)];
        assert!(
            det > 0.5 * g[(0, 0)] * g[(1, 1)],
            "eigenspace block is rank deficient"
        );
        assert!(max_residual(&w, &m, &s) <= p.tol);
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
    fn column_norm_matches_faer_and_survives_extreme_scales() {
        let mut rng = SplitMix(7);
        for n in [0usize, 1, 7, 8, 9, 1003] {
            let x = Mat::<f64>::from_fn(n, 2, |_, _| rng.normal());
            let (ours, theirs) = (col_norm(x.col(1)), x.col(1).norm_l2());
            assert!((ours - theirs).abs() <= 1e-14 * theirs.max(1e-300), "n {n}");
            // Entries whose squares under- or overflow go to the guarded norm.
            for scale in [1e-200, 1e200] {
                let y = &x * scale;
                let (ours, theirs) = (col_norm(y.col(1)), y.col(1).norm_l2());
                assert!(ours.is_finite() && (ours - theirs).abs() <= 1e-13 * theirs.max(1e-300));
                if n > 0 {
                    assert!(ours > 0.0);
                }
            }
        }
        // A strided column (a row of a matrix seen as a column) is also right.
        let m = Mat::<f64>::from_fn(5, 9, |i, j| (i * 9 + j) as f64);
        let row = m.row(3).transpose();
        assert!((col_norm(row) - row.norm_l2()).abs() < 1e-12);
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

    #[test]
    fn indefinite_stiffness_is_a_factorization_error() {
        // -W is negative semi-definite: W' - sigma M is not positive definite.
        let n = 2000;
        let mut w = path(n);
        for v in w.val_mut() {
            *v = -*v;
        }
        let m = vec![1.0; n];
        let p = SpectrumParams {
            k: 10,
            dense_below: 0,
            ..SpectrumParams::default()
        };
        let r = smallest_eigenpairs(w.as_ref(), &m, &p, &mut |_| true);
        assert!(
            matches!(r, Err(SpectrumError::Factorization { .. })),
            "{r:?}"
        );
    }

    #[test]
    fn cancel_stops_the_solve() {
        let n = 3000;
        let w = path(n);
        let m = vec![1.0; n];
        let p = SpectrumParams {
            k: 20,
            dense_below: 0,
            ..SpectrumParams::default()
        };
        let r = smallest_eigenpairs(w.as_ref(), &m, &p, &mut |_| false);
        assert!(matches!(r, Err(SpectrumError::Cancelled)));
    }

    #[test]
    fn iteration_cap_reports_partial_convergence() {
        let n = 3000;
        let w = path(n);
        let m = vec![1.0; n];
        let p = SpectrumParams {
            k: 40,
            dense_below: 0,
            max_iter: 1,
            subspace: 48,
            block: 4,
            ..SpectrumParams::default()
        };
        match smallest_eigenpairs(w.as_ref(), &m, &p, &mut |_| true) {
            Err(SpectrumError::NotConverged {
                converged,
                wanted,
                partial,
                ..
            }) => {
                assert_eq!(wanted, 40);
                assert!(converged < 40);
                assert_eq!(partial.values.len(), 40);
            }
            other => panic!("expected NotConverged, got {other:?}"),
        }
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
