//! Test problems and checks shared by the unit tests of the spectrum submodules.

use super::{Spectrum, SpectrumParams, smallest_eigenpairs};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, MatRef};

/// Path-graph Laplacian with free (Neumann) ends: eigenvalues `2 - 2 cos(k pi / n)`.
pub(super) fn path(n: usize) -> SparseColMat<usize, f64> {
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
pub(super) fn grid_graph(nx: usize, ny: usize) -> SparseColMat<usize, f64> {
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

pub(super) fn params(k: usize) -> SpectrumParams {
    SpectrumParams {
        k,
        ..SpectrumParams::default()
    }
}

pub(super) fn solve(w: &SparseColMat<usize, f64>, m: &[f64], p: &SpectrumParams) -> Spectrum {
    smallest_eigenpairs(w.as_ref(), m, p, &mut |_| true).unwrap()
}

/// `max |V^T M V - I|`.
pub(super) fn m_orthonormality_error(v: MatRef<'_, f64>, m: &[f64]) -> f64 {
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
pub(super) fn max_residual(w: &SparseColMat<usize, f64>, m: &[f64], s: &Spectrum) -> f64 {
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
