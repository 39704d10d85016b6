//! The shift-inverted operator `Op = D (W - sigma M)^{-1} D` of the Lanczos method: the
//! lower triangle of `W - sigma M`, its sparse Cholesky factor and the blocked triangular
//! solves.

use super::{SolveInfo, SpectrumError};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::reborrow::ReborrowMut;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;

/// `Op = D (W - sigma M)^{-1} D` through a sparse Cholesky factor.
pub(super) struct ShiftInvert {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    sqrt_mass: Vec<f64>,
    /// One scratch buffer per solving thread.
    stacks: Vec<MemBuffer>,
    pub(super) solves: usize,
    pub(super) seconds: f64,
}

impl ShiftInvert {
    pub(super) fn new(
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
    pub(super) fn apply(&mut self, mut x: MatMut<'_, f64>) {
        let t0 = Instant::now();
        let n = x.nrows();
        for j in 0..x.ncols() {
            for i in 0..n {
                x[(i, j)] *= self.sqrt_mass[i];
            }
        }
        // Each thread solves its share of the columns sequentially. faer's own parallel
        // triangular solve (Par::rayon) is 5.6 times slower here than one sequential solve of
        // the whole block, measured on a 20k-vertex torus (4.4 s against 0.79 s for 1376
        // vectors on 2 cores): its tasks are far too small for rayon's overhead.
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
pub(super) fn analyse_shifted(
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
    for (j, &m) in mass.iter().enumerate() {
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
        col.push((j, -sigma * m));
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

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::super::*;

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
}
