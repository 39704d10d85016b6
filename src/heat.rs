//! Stages 1b and 2: the heat retention of every vertex, its retention level and value.
//!
//! With the `M`-orthonormal eigenpairs `(lambda_k, phi_k)` of the unit-area operator
//! ([`crate::laplacian`]), the heat kernel's diagonal is
//!
//! ```text
//! H_t(x, x) = sum_k exp(-lambda_k t) phi_k(x)^2          (unit area, so H -> 1 as t -> inf)
//! R_x(t)    = c_x H_t(x, x)                               (heat kept in the vertex's cell)
//! ```
//!
//! where the paper takes `c_x = S_x`, the vertex's Voronoi area. `R_x` is the fraction of a
//! unit of heat put at `x` that is still in its cell at time `t`; at equilibrium it is `c_x`.
//!
//! **Time.** Times are those of the surface scaled to unit area ([`crate::laplacian`]), so a
//! part and its copy at another scale have the same record; a physical time is `t * area`.
//!
//! **Truncation.** With `K` eigenpairs the terms left out weigh at most `exp(-lambda_K t)`;
//! below `t_usable = 4 ln 10 / lambda_K` they weigh more than 1e-4 and the record is truncated
//! (at unit area `lambda_300` is about 3700 on a closed part, so `t_usable` is about 0.0025).
//! [`Retention::first_usable_time`] says it and [`Retention::truncated_times`] how many
//! requested times lie below it.
//!
//! **Cell weight (a change from the paper, measured).** The literal `c_x = S_x` makes the
//! retention follow the mesh's cell sizes, which vary 3.5x on a 2 mm CAD mesh: the clusters
//! then trace the mesh, not the part. [`CellWeight::Mean`] (the default) uses the mean cell
//! `1 / N` for every vertex; [`CellWeight::Voronoi`] keeps the paper's.
//!
//! **Level and value.** The threshold `mu` is a multiple of the mean cell's equilibrium share
//! `1 / N`: the retention level is `t_i / tau` where `t_i` is the first time of the grid at which
//! `R_x(t_i) < mu / N` (with the mean cell: `H_t(x, x) < mu`), and the value is
//! `N * integral_0^{t_i} R_x(t) dt`, integrated exactly term by term
//! (`phi_k(x)^2 (1 - exp(-lambda_k t_i)) / lambda_k`) instead of by quadrature. Since every term
//! of `H` decreases with `t`, `t_i` is found by bisection over the grid: `O(N K log T)` instead
//! of the `O(N K T)` of scanning the whole record.

use faer::MatRef;
use std::io::Write;

/// Which cell weight `c_x` multiplies the heat kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellWeight {
    /// `c_x = 1 / N`, the mean cell (default; see the module docs for why).
    #[default]
    Mean,
    /// `c_x = S_x`, the vertex's Voronoi area at unit total area (the paper's, literal).
    Voronoi,
}

/// Parameters of the heat stage.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct HeatParams {
    /// First recorded time, at unit area. Default 0.001 (the paper's).
    pub t_min: f64,
    /// Last recorded time, at unit area. Default 1.0 (the paper's).
    pub t_max: f64,
    /// Time step tau. Default 0.001 (the paper's).
    pub t_step: f64,
    /// Threshold, as a multiple of the mean cell's equilibrium share `1 / N`. Default 4.
    pub mu: f64,
    /// The cell weight. Default [`CellWeight::Mean`].
    pub cell: CellWeight,
}

impl Default for HeatParams {
    fn default() -> Self {
        Self {
            t_min: 0.001,
            t_max: 1.0,
            t_step: 0.001,
            mu: 4.0,
            cell: CellWeight::Mean,
        }
    }
}

impl HeatParams {
    /// The recorded times `t_min, t_min + tau, ..., <= t_max` (with a 1e-9 tau allowance).
    pub fn times(&self) -> Vec<f64> {
        let n = ((self.t_max - self.t_min) / self.t_step + 1e-9).floor() as usize + 1;
        (0..n)
            .map(|i| self.t_min + i as f64 * self.t_step)
            .collect()
    }
}

/// Why the heat stage failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HeatError {
    /// The spectrum and the mass disagree in size.
    #[error("spectrum has {vectors} rows but the mesh has {vertices} vertices")]
    SizeMismatch {
        /// Rows of the eigenvector matrix.
        vectors: usize,
        /// Vertices (mass entries).
        vertices: usize,
    },
    /// No eigenpair was given.
    #[error("no eigenpairs")]
    NoEigenpairs,
    /// The time grid is empty or not increasing.
    #[error("invalid time grid: t_min {t_min}, t_max {t_max}, t_step {t_step}")]
    BadTimes {
        /// First time.
        t_min: f64,
        /// Last time.
        t_max: f64,
        /// Step.
        t_step: f64,
    },
}

/// The retention of every vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Retention {
    /// Retention level `t_i / tau` per vertex (dimensionless).
    pub level: Vec<f64>,
    /// Retention value `N * integral_0^{t_i} R_x dt` per vertex (unit-area time).
    pub value: Vec<f64>,
    /// Vertices whose retention never dropped below the threshold by `t_max` (their level is
    /// `t_max / tau`, censored).
    pub never_dropped: usize,
    /// First time at which the `K` eigenpairs represent the kernel to 1e-4.
    pub first_usable_time: f64,
    /// Recorded times below [`Self::first_usable_time`].
    pub truncated_times: usize,
}

/// `integral_0^t H_s(x, x) ds`, term by term, from the decays `e_k = exp(-lambda_k t)`:
/// `phi_k^2 (1 - e_k) / lambda_k`, or its series `phi_k^2 t (1 - lambda_k t / 2)` where
/// `lambda_k t < 1e-6` (there `1 - e_k` would lose digits; above it the relative error is
/// at most about 2e-10).
#[inline]
fn integral_from_decay(phi_sq: &[f64], values: &[f64], decay: &[f64], t: f64) -> f64 {
    phi_sq
        .iter()
        .zip(values)
        .zip(decay)
        .map(|((p, &l), e)| {
            let l = l.max(0.0);
            let x = l * t;
            if x < 1e-6 {
                p * t * (1.0 - 0.5 * x)
            } else {
                p * (1.0 - e) / l
            }
        })
        .sum()
}

/// `integral_0^t H_s(x, x) ds`, term by term with `exp_m1` (the reference the tests hold
/// [`integral_from_decay`] to).
#[cfg(test)]
fn kernel_integral(phi_sq: &[f64], values: &[f64], t: f64) -> f64 {
    phi_sq
        .iter()
        .zip(values)
        .map(|(p, &l)| {
            let l = l.max(0.0);
            if l * t < 1e-12 {
                p * t
            } else {
                p * (-(-l * t).exp_m1()) / l
            }
        })
        .sum()
}

fn check(
    mass: &[f64],
    values: &[f64],
    vectors: MatRef<'_, f64>,
    params: &HeatParams,
) -> Result<Vec<f64>, HeatError> {
    if vectors.nrows() != mass.len() {
        return Err(HeatError::SizeMismatch {
            vectors: vectors.nrows(),
            vertices: mass.len(),
        });
    }
    if values.is_empty() || vectors.ncols() < values.len() {
        return Err(HeatError::NoEigenpairs);
    }
    let ok = params.t_min > 0.0 && params.t_step > 0.0 && params.t_max >= params.t_min;
    if !(ok && params.t_min.is_finite() && params.t_max.is_finite()) {
        return Err(HeatError::BadTimes {
            t_min: params.t_min,
            t_max: params.t_max,
            t_step: params.t_step,
        });
    }
    Ok(params.times())
}

/// The per-vertex multiplier `N c_x` of `H` in the threshold test and the value.
fn cell_factor(mass: &[f64], cell: CellWeight) -> Vec<f64> {
    let n = mass.len() as f64;
    match cell {
        CellWeight::Mean => vec![1.0; mass.len()],
        CellWeight::Voronoi => {
            let total: f64 = mass.iter().sum();
            mass.iter().map(|m| n * m / total).collect()
        }
    }
}

/// Retention level and value of every vertex from the eigenpairs (`values` ascending, the
/// columns of `vectors` `M`-orthonormal) and the unit-area mass.
pub fn retention(
    mass: &[f64],
    values: &[f64],
    vectors: MatRef<'_, f64>,
    params: &HeatParams,
) -> Result<Retention, HeatError> {
    let times = check(mass, values, vectors, params)?;
    let k = values.len();
    let n = mass.len();
    let factor = cell_factor(mass, params.cell);
    let lambda_k = values.iter().cloned().fold(0.0, f64::max);
    let first_usable_time = if lambda_k > 0.0 {
        4.0 * 10f64.ln() / lambda_k
    } else {
        f64::INFINITY
    };
    let truncated_times = times.iter().filter(|&&t| t < first_usable_time).count();
    let mut level = vec![0.0; n];
    let mut value = vec![0.0; n];
    let mut never_dropped = 0;
    // exp(-lambda_k t_i) for the grid times the bisections visit, computed once each: every
    // vertex's bisection starts at the same midpoints, so a handful of rows serve most tests
    // and the kernel becomes a dot product (0.38 s -> see the README for 17k vertices).
    let mut decay: Vec<Option<Vec<f64>>> = vec![None; times.len()];
    // The squared eigenvector entries of a chunk of vertices, row by row (the eigenvectors
    // are stored by column: reading a row of them directly strides over n entries).
    const CHUNK: usize = 512;
    let mut sq = vec![0.0; CHUNK * k];
    for x0 in (0..n).step_by(CHUNK) {
        let rows = CHUNK.min(n - x0);
        for j in 0..k {
            let col = vectors.col(j);
            for r in 0..rows {
                let v = col[x0 + r];
                sq[r * k + j] = v * v;
            }
        }
        for r in 0..rows {
            let x = x0 + r;
            let phi_sq = &sq[r * k..(r + 1) * k];
            // Retained (relative to the mean cell's share): N c_x H_t(x, x), decreasing in t.
            let mut below = |i: usize| {
                let e = decay[i].get_or_insert_with(|| {
                    values
                        .iter()
                        .map(|l| (-l.max(0.0) * times[i]).exp())
                        .collect()
                });
                let h: f64 = phi_sq.iter().zip(e.iter()).map(|(p, e)| p * e).sum();
                factor[x] * h < params.mu
            };
            // First grid index where the retention is below mu (bisection on a monotone test).
            let idx = if below(0) {
                0
            } else if !below(times.len() - 1) {
                never_dropped += 1;
                times.len() - 1
            } else {
                let (mut lo, mut hi) = (0, times.len() - 1); // !below(lo), below(hi)
                while hi - lo > 1 {
                    let mid = (lo + hi) / 2;
                    if below(mid) { hi = mid } else { lo = mid }
                }
                hi
            };
            let t_i = times[idx];
            level[x] = t_i / params.t_step;
            let e = decay[idx]
                .get_or_insert_with(|| values.iter().map(|l| (-l.max(0.0) * t_i).exp()).collect());
            value[x] = factor[x] * integral_from_decay(phi_sq, values, e, t_i);
        }
    }
    Ok(Retention {
        level,
        value,
        never_dropped,
        first_usable_time,
        truncated_times,
    })
}

/// The full record `R_x(t)` of stage 2, row by row: the heat a vertex keeps in its cell at
/// each recorded time, `c_x sum_k exp(-lambda_k t) phi_k(x)^2`. A row costs `O(K T)`; the
/// decays `exp(-lambda_k t)` of all times are computed once (`K T` values).
pub struct Record<'a> {
    /// Cell weight `c_x` of each vertex.
    cell: Vec<f64>,
    /// `decay[k * T + i] = exp(-lambda_k t_i)`.
    decay: Vec<f64>,
    times: usize,
    vectors: MatRef<'a, f64>,
}

impl<'a> Record<'a> {
    /// The record of the spectrum `values`/`vectors` (mass `mass`) at the times of `params`.
    pub fn new(
        mass: &[f64],
        values: &[f64],
        vectors: MatRef<'a, f64>,
        params: &HeatParams,
    ) -> Result<Self, HeatError> {
        let times = check(mass, values, vectors, params)?;
        let n = mass.len();
        let cell = match params.cell {
            CellWeight::Mean => vec![1.0 / n as f64; n],
            CellWeight::Voronoi => {
                let total: f64 = mass.iter().sum();
                mass.iter().map(|m| m / total).collect()
            }
        };
        let decay = values
            .iter()
            .flat_map(|&l| {
                let l = l.max(0.0);
                times.iter().map(move |&t| (-l * t).exp())
            })
            .collect();
        Ok(Self {
            cell,
            decay,
            times: times.len(),
            vectors,
        })
    }

    /// Number of recorded times (columns).
    pub fn n_times(&self) -> usize {
        self.times
    }

    /// Writes vertex `x`'s row into `row` (length [`Self::n_times`]).
    pub fn row(&self, x: usize, row: &mut [f64]) {
        row.iter_mut().for_each(|r| *r = 0.0);
        for j in 0..self.vectors.ncols() {
            let p = self.vectors[(x, j)] * self.vectors[(x, j)];
            let e = &self.decay[j * self.times..(j + 1) * self.times];
            for (r, &ei) in row.iter_mut().zip(e) {
                *r += p * ei;
            }
        }
        row.iter_mut().for_each(|r| *r *= self.cell[x]);
    }
}

/// Writes the header of a NumPy `.npy` file of `rows` x `cols` little-endian `f32` in C
/// order; the caller writes the `rows * cols` values after it.
pub fn write_npy_header(out: &mut dyn Write, rows: usize, cols: usize) -> std::io::Result<()> {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // Magic (6) + version (2) + header length (2) + header, padded to 64 bytes with '\n'.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    out.write_all(b"\x93NUMPY\x01\x00")?;
    out.write_all(&(header.len() as u16).to_le_bytes())?;
    out.write_all(header.as_bytes())
}

/// Writes the full record `R_x(t)` (rows: vertices, columns: times, as `f32`, C order) as a
/// NumPy `.npy` file, one row at a time, so memory stays `O(N K + K T)` even when the record
/// itself is large.
pub fn write_record_npy(
    out: &mut dyn Write,
    mass: &[f64],
    values: &[f64],
    vectors: MatRef<'_, f64>,
    params: &HeatParams,
) -> Result<(), std::io::Error> {
    let record = Record::new(mass, values, vectors, params)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()))?;
    write_npy_header(out, mass.len(), record.n_times())?;
    let mut row = vec![0f64; record.n_times()];
    let mut bytes = Vec::with_capacity(4 * row.len());
    for x in 0..mass.len() {
        record.row(x, &mut row);
        bytes.clear();
        for &r in &row {
            bytes.extend_from_slice(&(r as f32).to_le_bytes());
        }
        out.write_all(&bytes)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// A unit circle of circumference 1 discretised as a ring of `n` equal cells: the exact
    /// eigenpairs of the path-graph Laplacian with periodic ends, so `H_t(x, x)` is the same at
    /// every vertex and known in closed form.
    fn ring(n: usize) -> (Vec<f64>, Vec<f64>, Mat<f64>) {
        let h = 1.0 / n as f64;
        let mass = vec![h; n];
        // W = (1/h) * (2 I - shift - shift^T); eigenvalues (2 - 2 cos(2 pi m / n)) / h^2.
        let mut values = Vec::new();
        let mut vecs = Vec::new();
        values.push(0.0);
        vecs.push(vec![1.0; n]);
        for m in 1..n / 2 {
            let l =
                (2.0 - 2.0 * (2.0 * std::f64::consts::PI * m as f64 / n as f64).cos()) / (h * h);
            for trig in [f64::cos, f64::sin] {
                values.push(l);
                vecs.push(
                    (0..n)
                        .map(|x| {
                            2f64.sqrt()
                                * trig(2.0 * std::f64::consts::PI * (m * x) as f64 / n as f64)
                        })
                        .collect(),
                );
            }
        }
        let mut v = Mat::zeros(n, values.len());
        for (j, col) in vecs.iter().enumerate() {
            for x in 0..n {
                v[(x, j)] = col[x];
            }
        }
        (mass, values, v)
    }

    #[test]
    fn level_and_value_match_the_closed_form_on_a_ring() {
        let (mass, values, v) = ring(64);
        let p = HeatParams {
            mu: 1.5,
            ..Default::default()
        };
        let r = retention(&mass, &values, v.as_ref(), &p).unwrap();
        // Every vertex is alike. phi_0^2 = 1, and each (cos, sin) pair of eigenvalue l adds
        // 2 (cos^2 + sin^2) exp(-l t) = 2 exp(-l t), so H_t = 1 + sum_{k >= 1} exp(-l_k t).
        let h = |t: f64| 1.0 + values[1..].iter().map(|l| (-l * t).exp()).sum::<f64>();
        let times = p.times();
        let i = times.iter().position(|&t| h(t) < 1.5).unwrap();
        for x in 0..64 {
            assert_eq!(r.level[x], (times[i] / p.t_step).round());
        }
        // Value: integral of h from 0 to t_i, exact.
        let t_i = times[i];
        let exact = t_i
            + values[1..]
                .iter()
                .map(|l| (1.0 - (-l * t_i).exp()) / l)
                .sum::<f64>();
        assert!((r.value[0] - exact).abs() < 1e-12 * exact);
        assert_eq!(r.never_dropped, 0);
    }

    #[test]
    fn bisection_agrees_with_a_full_scan_and_the_record() {
        let (mass, values, v) = ring(40);
        // Make vertices differ: scale the mass unevenly and use the Voronoi cell weight.
        let mut m2 = mass.clone();
        for (i, m) in m2.iter_mut().enumerate() {
            *m *= 1.0 + 0.5 * ((i as f64) * 0.7).sin();
        }
        let p = HeatParams {
            mu: 2.0,
            cell: CellWeight::Voronoi,
            t_max: 0.05,
            t_step: 0.0005,
            t_min: 0.0005,
        };
        let r = retention(&m2, &values, v.as_ref(), &p).unwrap();
        let mut npy = Vec::new();
        write_record_npy(&mut npy, &m2, &values, v.as_ref(), &p).unwrap();
        let header_len = u16::from_le_bytes([npy[8], npy[9]]) as usize;
        let data = &npy[10 + header_len..];
        let nt = p.times().len();
        assert_eq!(data.len(), 4 * 40 * nt);
        let n = 40.0;
        for x in 0..40 {
            let rec: Vec<f64> = (0..nt)
                .map(|i| {
                    let o = 4 * (x * nt + i);
                    f32::from_le_bytes(data[o..o + 4].try_into().unwrap()) as f64
                })
                .collect();
            // Scan the record for the first time below mu / N.
            let scan = rec.iter().position(|&r| r < p.mu / n).unwrap_or(nt - 1);
            let want = p.times()[scan] / p.t_step;
            assert!(
                (r.level[x] - want).abs() < 1.5,
                "vertex {x}: {} vs {want}",
                r.level[x]
            );
        }
    }

    #[test]
    fn the_integral_from_decays_matches_exp_m1() {
        // Eigenvalues from 0 (the constant mode) through tiny to large, times over the grid.
        let values = [0.0, 1e-9, 1e-4, 0.3, 17.0, 420.0, 3700.0];
        let phi_sq = [1.0, 0.5, 2.0, 0.25, 3.0, 0.75, 1.5];
        for t in [1e-6, 1e-3, 0.0025, 0.1, 1.0] {
            let decay: Vec<f64> = values.iter().map(|l: &f64| (-l * t).exp()).collect();
            let a = integral_from_decay(&phi_sq, &values, &decay, t);
            let b = kernel_integral(&phi_sq, &values, t);
            assert!((a - b).abs() <= 1e-9 * b.abs(), "t = {t}: {a} vs {b}");
        }
    }

    #[test]
    fn truncation_time_follows_the_largest_eigenvalue() {
        let (mass, values, v) = ring(32);
        let r = retention(&mass, &values, v.as_ref(), &HeatParams::default()).unwrap();
        let lk = values.iter().cloned().fold(0.0, f64::max);
        assert!((r.first_usable_time - 4.0 * 10f64.ln() / lk).abs() < 1e-15);
        let expect = HeatParams::default()
            .times()
            .iter()
            .filter(|&&t| t < r.first_usable_time)
            .count();
        assert_eq!(r.truncated_times, expect);
    }
}
