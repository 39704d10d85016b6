//! The inertia count: how many eigenvalues lie below a point, from the signs of the pivots of
//! an `LDL^T` factorisation (Sylvester's law of inertia), and the check of a sparse solve
//! built on it (module docs of [`crate::spectrum`]).

use super::shift_invert::analyse_shifted;
use super::{SpectrumError, invalid};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SparseColMatRef;
use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef;
use faer::{Par, Side};

/// The inertia check of a sparse solve: picks a point `s` in the widest relative gap among
/// the top tenth of the found eigenvalues `lambda` (any order) and returns
/// `(s, count_below(s), found below s)`, or `None` with fewer than 2 eigenvalues. A gap
/// there is wide compared with the eigenvalues' accuracy, so rounding cannot move one across
/// `s`; the top tenth is covered by the count at `s` only for what lies below `s`.
pub(super) fn inertia_check(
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
/// for [`smallest_eigenpairs`](super::smallest_eigenpairs). The factorisation does not pivot;
/// it fails only on an exact zero pivot, then `s` is nudged by one part in 1e10 and the count
/// taken again.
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

#[cfg(test)]
mod tests {
    use super::super::dense::dense_smallest;
    use super::super::test_support::*;
    use super::*;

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
}
