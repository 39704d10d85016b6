//! The tall-skinny dense kernels of the Lanczos method: products with the basis, its row copy
//! and the Ritz rotation, split by rows over scoped threads.

use faer::linalg::matmul::matmul;
use faer::reborrow::{IntoConst, Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// Rows per sequential kernel call in the tall-skinny products: the panel of `V` stays in
/// cache while it is used.
const PANEL: usize = 2048;

/// `h = V^T w` (`V` is `n x m`, `w` is `n x b`, `b` small), split by rows over `threads`
/// threads. faer's general matmul is several times slower on this shape (a tiny output and a
/// huge inner dimension) than on `w^T V` computed panel by panel, which is what this does.
pub(super) fn inner_product(
    mut h: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    threads: usize,
) {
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
/// with `V` by columns (measured on a 2-core machine at 20k x 600, 16 columns), and the
/// two copies of a 20k x 16 block are small beside the product.
pub(super) fn subtract_product_t(
    w: MatMut<'_, f64>,
    vt: MatRef<'_, f64>,
    h: MatRef<'_, f64>,
    threads: usize,
) {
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
pub(super) fn sync_rows(
    vt: MatMut<'_, f64>,
    v: MatRef<'_, f64>,
    c0: usize,
    k: usize,
    threads: usize,
) {
    let src = v.subcols(c0, k);
    // Vertices are the rows of `dst^T` (`n x k`), so the split is by rows there too.
    let dst = vt.subrows_mut(c0, k).transpose_mut();
    for_row_chunks(dst, threads, |mut d, r0| {
        d.copy_from(src.subrows(r0, d.nrows()));
    });
}

/// `V[:, 0..k] <- V S` for `V` of `n x m` and `S` of `m x k` (`k <= m`), one panel of rows at
/// a time (each panel's product goes through a small buffer), rows split over `threads`.
pub(super) fn rotate_in_place(v: MatMut<'_, f64>, s: MatRef<'_, f64>, threads: usize) {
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

/// Column `i` (read) and column `j > i` (write) of one matrix.
pub(super) fn split_cols<'a>(
    w: MatMut<'a, f64>,
    i: usize,
    j: usize,
) -> (faer::ColRef<'a, f64>, faer::ColMut<'a, f64>) {
    debug_assert!(i < j);
    let (left, right) = w.split_at_col_mut(j);
    (left.into_const().col(i), right.col_mut(0))
}
