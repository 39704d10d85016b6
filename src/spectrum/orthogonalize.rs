//! Orthogonalisation of a new Lanczos block: against the basis by blocked classical
//! Gram-Schmidt, then within itself by Cholesky QR twice (modified Gram-Schmidt when the block
//! is nearly rank deficient).

use super::kernels::{inner_product, rotate_in_place, split_cols, subtract_product_t};
use super::rng::SplitMix;
use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// Orthogonalises the new block `w = Op V_p` against the basis `vb` (`vbt` is the same basis
/// stored by rows, `vb^T`) and returns the coefficients `h` (`vb.ncols() x b`) with
/// `w_in = vb h + w_out`. The products are split over `threads` threads.
///
/// In exact arithmetic `w` only has components on the columns `local_from..` (the block
/// recurrence: the previous and the current block, or after a restart the kept Ritz
/// vectors), so the first pass projects on those alone and one full classical Gram-Schmidt
/// pass then removes what rounding left on the rest (the full reorthogonalisation). A
/// third, full pass runs only when the full pass removed a sizeable part of a column
/// (its norm fell below `1 / sqrt 2` of what it was: the test of Daniel, Gragg, Kaufman
/// and Stewart), which is when one pass is not enough. Two full passes every time cost about
/// 1.8 times as much Gram-Schmidt time and gain no digit (measured; README).
pub(super) fn orthogonalize(
    vb: MatRef<'_, f64>,
    vbt: MatRef<'_, f64>,
    local_from: usize,
    mut w: MatMut<'_, f64>,
    threads: usize,
) -> Mat<f64> {
    let (filled, b) = (vb.ncols(), w.ncols());
    let mut h = Mat::<f64>::zeros(filled, b);
    let local = vb.subcols(local_from, filled - local_from);
    let mut h1 = Mat::<f64>::zeros(filled - local_from, b);
    inner_product(h1.as_mut(), local, w.rb(), threads);
    subtract_product_t(
        w.rb_mut(),
        vbt.subrows(local_from, filled - local_from),
        h1.as_ref(),
        threads,
    );
    h.as_mut()
        .subrows_mut(local_from, filled - local_from)
        .copy_from(&h1);
    let mut h2 = Mat::<f64>::zeros(filled, b);
    for pass in 0..2 {
        let before: Vec<f64> = (0..b).map(|j| col_norm(w.rb().col(j))).collect();
        inner_product(h2.as_mut(), vb, w.rb(), threads);
        subtract_product_t(w.rb_mut(), vbt, h2.as_ref(), threads);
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

/// Orthonormalises the columns of `w` (already orthogonal to `basis`) among themselves,
/// writing `w_in = w_out R` into `r` (upper triangular).
///
/// First by Cholesky QR twice on the column-scaled block ([`cholesky_qr2`]): three
/// matrix-matrix passes over `w`, where modified Gram-Schmidt is `b^2` vector passes (0.94 s
/// of a 3.8 s solve at 17k vertices, measured). When the block is too close to rank deficient
/// for that, by [`gram_schmidt_block`].
pub(super) fn orthonormalize_block(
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
        if !(0..b).all(|j| l[(j, j)] > floor) {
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
/// costs 0.4 s of a 3.6 s solve at 20k vertices (about 3000 norms of 20k entries), the plain
/// sum 0.02 s. The plain sum is kept when it is a normal number well inside the range of
/// `f64`, faer's guarded norm is used otherwise.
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

#[cfg(test)]
mod tests {
    use super::super::rng::SplitMix;
    use super::*;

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
}
