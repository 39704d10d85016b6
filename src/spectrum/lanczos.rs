//! The thick-restart block Lanczos method with locking (module docs of [`crate::spectrum`]).

use super::SpectrumError;
use super::kernels::{rotate_in_place, sync_rows};
use super::orthogonalize::{orthogonalize, orthonormalize_block};
use super::rng::SplitMix;
use super::shift_invert::ShiftInvert;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};
use std::time::Instant;

pub(super) struct Lanczos {
    pub(super) n: usize,
    pub(super) nev: usize,
    pub(super) block: usize,
    pub(super) subspace: usize,
    pub(super) tol: f64,
    pub(super) max_iter: usize,
    pub(super) seed: u64,
    pub(super) par: Par,
    /// Threads for the tall-skinny Gram-Schmidt products.
    pub(super) threads: usize,
}

pub(super) struct LanczosOut {
    /// Ritz values of `Op`, descending (so `lambda` ascending).
    pub(super) theta: Vec<f64>,
    /// Ritz vectors of `Op` (orthonormal columns).
    pub(super) y: Mat<f64>,
    pub(super) iterations: usize,
    /// Seconds in Gram-Schmidt.
    pub(super) ortho_seconds: f64,
    /// Seconds in Rayleigh-Ritz, residual checks and restarts.
    pub(super) restart_seconds: f64,
}

impl Lanczos {
    /// Thick-restart block Lanczos with locking for the `nev` largest eigenvalues of the
    /// symmetric positive definite `op`. `check` returns the true relative residuals of
    /// candidate Ritz pairs (Ritz vectors of `Op`, Ritz values `theta`).
    ///
    /// Columns `0..nlock` of the basis hold locked (converged, checked) Ritz vectors: every new
    /// block is still orthogonalised against them, but they leave the Rayleigh-Ritz problem and
    /// the restart products, which then shrink as pairs converge.
    pub(super) fn run(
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
                let h = orthogonalize(
                    vb,
                    vt.as_ref().subrows(0, filled),
                    local_from,
                    w.as_mut(),
                    self.threads,
                );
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

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::super::*;
    use std::f64::consts::PI;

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
        for (k, &e) in exact.iter().enumerate().take(60) {
            assert!(
                (s.values[k] - e).abs() <= 1e-9 * (e + 1e-3),
                "k={k}: {} vs {e}",
                s.values[k]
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
        let r = smallest_eigenpairs(w.as_ref(), &m, &p, &mut |_| true);
        let msg = r.as_ref().err().map(|e| e.to_string()).unwrap_or_default();
        // The message names the parameters to change as a user sets them.
        for name in [
            "eigen_max_restarts",
            "eigen_subspace",
            "eigen_block",
            "--param",
        ] {
            assert!(msg.contains(name), "{msg}");
        }
        match r {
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
}
