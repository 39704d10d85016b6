//! The dense path for small problems: faer's self-adjoint eigendecomposition of the whole
//! `A = D^{-1} W D^{-1}`, `O(n^3)` time and `O(n^2)` memory.

use super::SpectrumError;
use faer::sparse::SparseColMatRef;
use faer::{Mat, Side};

/// Dense solve: eigendecomposition of `A = D^{-1} W D^{-1}`.
pub(super) fn dense_smallest(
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

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use std::f64::consts::PI;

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
}
