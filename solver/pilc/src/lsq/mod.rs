//! The least squares of eq. (23b), theta = argmin ||b - A theta||_2 with A = S_n P_n Psi and
//! b = S_n P_n f~, optionally with box bounds on theta, and its diagnostics.
//!
//! [A | b] is reduced by a Householder QR taken a block of rows at a time (TSQR, `tsqr`) to the
//! (p+1) x (p+1) triangle R; dividing R's columns by their norms gives the problem with unit-norm
//! columns (and b), ||R y - c||: O(N p^2) time, O(p^2) memory besides the input. The unbounded
//! solution solves R y = c (never the normal equations); the bounded one is a p-variable QP
//! (Clarabel, see `bounded`). Condition number and rank come from the singular values of R,
//! which are those of the scaled A.

mod bounded;
#[cfg(test)]
mod tests;
mod tsqr;

use nalgebra::{DMatrix, DVector, SVD};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Scaled 2-norm condition number above which the regressor counts as rank deficient.
pub const MAX_COND: f64 = 1e12;

/// Box bounds on theta (original units); +-inf for "no bound".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Bounds {
    /// Lower bound of each component.
    pub lower: Vec<f64>,
    /// Upper bound of each component.
    pub upper: Vec<f64>,
}

/// What a least squares solves beyond min ||A theta - b||: a row subset, bounds, names.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LsOptions {
    /// Row mask (length = rows): use only the rows marked true. None: all rows.
    pub rows: Option<Vec<bool>>,
    /// Box bounds: solve the bounded least squares (Clarabel).
    pub bounds: Option<Bounds>,
    /// Column names for messages, e.g. `Basis::parameter_names()`. None: "column i".
    pub names: Option<Vec<String>>,
}

/// Which bound a component of theta ends on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BoundSide {
    /// On its lower bound.
    Lower,
    /// On its upper bound.
    Upper,
    /// lower == upper: the component is fixed.
    Fixed,
}

/// A least-squares estimate of theta with its diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Estimate {
    /// The estimate (original units).
    pub theta: Vec<f64>,
    /// 2-norm condition number of A with its columns scaled to unit norm.
    pub cond: f64,
    /// Singular values of the column-scaled A, descending.
    pub singular_values: Vec<f64>,
    /// Cosines between the columns of A (the scaled A^T A).
    pub correlation: Vec<Vec<f64>>,
    /// Share of each column in the fit: ||A_i theta_i|| / sum_k ||A_k theta_k|| (0 if theta = 0).
    pub shares: Vec<f64>,
    /// Per component: the bound it is on, if any (always None without bounds).
    pub active_bounds: Vec<Option<BoundSide>>,
    /// ||b - A theta||_2 over the rows used.
    pub residual_norm: f64,
    /// Number of rows used.
    pub rows_used: usize,
    /// `qr`, or `clarabel: <status>` (`, polished` when the active set was re-solved exactly).
    pub solver: String,
}

/// Why no estimate could be computed.
#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    /// Columns, b, row mask or bounds of different lengths (what differs).
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A NaN or infinite value in A or b.
    #[error("non-finite value in {what} at row {row}")]
    NonFinite {
        /// `b` or the column's name.
        what: String,
        /// The row (0-based).
        row: usize,
    },
    /// A (near-)rank-deficient regressor: theta is not determined.
    #[error("rank-deficient regressor: {msg}")]
    RankDeficient {
        /// Columns involved (0-based): the zero column, or those in the near-null direction.
        columns: Vec<usize>,
        /// Scaled 2-norm condition number.
        cond: f64,
        /// What is degenerate, in words.
        msg: String,
    },
    /// A lower bound above its upper bound.
    #[error("infeasible bounds on {name}: lower {lower} > upper {upper}")]
    InfeasibleBounds {
        /// The component (0-based).
        index: usize,
        /// Its name.
        name: String,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// Clarabel found no solution (its status).
    #[error("bounded least squares failed: {0}")]
    Solver(String),
}

/// The scaled problem min ||R y - c|| with theta_i = y_i * b_norm / col_norm_i.
pub(crate) struct Reduced {
    pub r: DMatrix<f64>,
    pub c: DVector<f64>,
    pub col_norm: Vec<f64>,
    pub b_norm: f64,
}

impl Reduced {
    fn to_theta(&self, y: &[f64]) -> Vec<f64> {
        y.iter()
            .zip(&self.col_norm)
            .map(|(yi, n)| yi * self.b_norm / n)
            .collect()
    }

    fn to_scaled(&self, i: usize, theta_i: f64) -> f64 {
        theta_i * self.col_norm[i] / self.b_norm
    }
}

fn name(names: &Option<Vec<String>>, i: usize) -> String {
    match names.as_ref().and_then(|n| n.get(i)) {
        Some(s) => format!("column {i} ({s})"),
        None => format!("column {i}"),
    }
}

/// The rows of [A | b], produced a block at a time (for example filtered on the fly), so that
/// the least squares never holds A whole: see [`least_squares_rows`].
pub trait RowSource {
    /// Number of columns of A.
    fn columns(&self) -> usize;
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Writes rows `start..start + len` of [A | b] column-major into `out`: column j (j =
    /// `columns()` is b) at `out[j * stride..j * stride + len]`. Called for consecutive blocks
    /// from row 0 to the last.
    fn fill(&mut self, start: usize, len: usize, out: &mut [f64], stride: usize);
}

/// [A | b] given as whole columns.
struct SliceRows<'a> {
    cols: &'a [Vec<f64>],
    b: &'a [f64],
}

impl RowSource for SliceRows<'_> {
    fn columns(&self) -> usize {
        self.cols.len()
    }

    fn rows(&self) -> usize {
        self.b.len()
    }

    fn fill(&mut self, start: usize, len: usize, out: &mut [f64], stride: usize) {
        let all = self.cols.iter().map(Vec::as_slice).chain([self.b]);
        for (j, c) in all.enumerate() {
            out[j * stride..j * stride + len].copy_from_slice(&c[start..start + len]);
        }
    }
}

/// Solves eq. (23b): theta = argmin ||b - A theta||_2, A given by its columns, with the
/// options' row mask and box bounds.
pub fn least_squares(
    cols: &[Vec<f64>],
    b: &[f64],
    opts: &LsOptions,
) -> Result<Estimate, EstimateError> {
    let n = b.len();
    if let Some((i, c)) = cols.iter().enumerate().find(|(_, c)| c.len() != n) {
        return Err(EstimateError::Dimension(format!(
            "{} has {} rows, b has {n}",
            name(&opts.names, i),
            c.len()
        )));
    }
    least_squares_rows(&mut SliceRows { cols, b }, opts)
}

/// [`least_squares`] of the rows of `source`, reduced block by block (TSQR, see `tsqr`): the
/// rows are read once and never stored.
pub fn least_squares_rows(
    source: &mut dyn RowSource,
    opts: &LsOptions,
) -> Result<Estimate, EstimateError> {
    let p = source.columns();
    if p == 0 {
        return Err(EstimateError::Dimension("no columns".into()));
    }
    let n = source.rows();
    let mask = match &opts.rows {
        Some(mask) if mask.len() != n => {
            return Err(EstimateError::Dimension(format!(
                "row mask has {} entries, b has {n}",
                mask.len()
            )))
        }
        mask => mask.as_deref(),
    };
    let m = mask.map_or(n, |mask| mask.iter().filter(|&&u| u).count());
    if m < p {
        return Err(EstimateError::RankDeficient {
            columns: (0..p).collect(),
            cond: f64::INFINITY,
            msg: format!("{m} rows used for {p} columns"),
        });
    }

    // R of the unscaled [A | b] over the rows used. Householder QR is invariant to column
    // scaling up to rounding, so the scaled problem's R is this one with its columns divided
    // by their norms (a column's norm in R is its norm in A).
    let k = p + 1;
    let mut qr = tsqr::Tsqr::new(k);
    let mut block = vec![0.0; k * tsqr::BLOCK];
    let mut start = 0;
    while start < n {
        let len = tsqr::BLOCK.min(n - start);
        source.fill(start, len, &mut block, tsqr::BLOCK);
        let used = match mask {
            None => len,
            Some(mask) => compact_rows(&mut block, tsqr::BLOCK, len, &mask[start..start + len]),
        };
        if let Some((row, j)) = first_non_finite(&block, tsqr::BLOCK, used, k) {
            let row = match mask {
                None => start + row,
                Some(mask) => (start..start + len)
                    .filter(|&r| mask[r])
                    .nth(row)
                    .unwrap_or(row),
            };
            let what = if j == p {
                "b".to_string()
            } else {
                name(&opts.names, j)
            };
            return Err(EstimateError::NonFinite { what, row });
        }
        qr.push(&mut block, tsqr::BLOCK, used);
        start += len;
    }
    let col_norm_of = |j: usize| (0..=j).map(|i| qr.r(i, j).powi(2)).sum::<f64>().sqrt();
    let col_norm: Vec<f64> = (0..p).map(col_norm_of).collect();
    let zero: Vec<usize> = (0..p).filter(|&i| col_norm[i] == 0.0).collect();
    if !zero.is_empty() {
        let list: Vec<String> = zero.iter().map(|&i| name(&opts.names, i)).collect();
        return Err(EstimateError::RankDeficient {
            columns: zero,
            cond: f64::INFINITY,
            msg: format!("{} is zero on the rows used", list.join(", ")),
        });
    }
    let b_norm = col_norm_of(p);
    let b_norm = if b_norm > 0.0 { b_norm } else { 1.0 };
    let red = Reduced {
        r: DMatrix::from_fn(p, p, |i, j| qr.r(i, j) / col_norm[j]),
        c: DVector::from_fn(p, |i, _| qr.r(i, p) / b_norm),
        col_norm,
        b_norm,
    };
    // The scaled residual ||b - A theta|| / b_norm that no theta removes.
    let rho = qr.r(p, p) / b_norm;

    // Diagnostics of the scaled A: singular values, condition number, cosines.
    let svd = SVD::new(red.r.clone(), false, true);
    let mut order: Vec<usize> = (0..p).collect();
    order.sort_by(|&x, &y| svd.singular_values[y].total_cmp(&svd.singular_values[x]));
    let singular_values: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let cond = singular_values[0] / singular_values[p - 1];
    if cond.is_nan() || cond > MAX_COND {
        let v_t = svd.v_t.as_ref().expect("v_t requested");
        let v = v_t.row(order[p - 1]);
        let columns: Vec<usize> = (0..p).filter(|&i| v[i].abs() >= 0.1).collect();
        let list: Vec<String> = columns.iter().map(|&i| name(&opts.names, i)).collect();
        return Err(EstimateError::RankDeficient {
            columns,
            cond,
            msg: format!(
                "scaled condition number {cond:.3e} > {MAX_COND:e}: {} are (nearly) linearly \
                 dependent",
                list.join(", ")
            ),
        });
    }
    let gram = red.r.transpose() * &red.r;
    let correlation: Vec<Vec<f64>> = (0..p)
        .map(|i| (0..p).map(|j| gram[(i, j)]).collect())
        .collect();

    let (y, active_bounds, solver) = match &opts.bounds {
        None => (solve_free(&red)?, vec![None; p], "qr".to_string()),
        Some(bounds) => bounded::solve(&red, bounds, &opts.names)?,
    };
    let mut theta = red.to_theta(&y);
    if let Some(bounds) = &opts.bounds {
        // Exactly on the bound, without the rounding of the unscaling.
        for (i, side) in active_bounds.iter().enumerate() {
            match side {
                Some(BoundSide::Lower | BoundSide::Fixed) => theta[i] = bounds.lower[i],
                Some(BoundSide::Upper) => theta[i] = bounds.upper[i],
                None => {}
            }
        }
    }

    let weights: Vec<f64> = (0..p).map(|i| theta[i].abs() * red.col_norm[i]).collect();
    let total: f64 = weights.iter().sum();
    let shares = weights
        .iter()
        .map(|w| if total > 0.0 { w / total } else { 0.0 })
        .collect();
    // ||b - A theta||^2 = ||R_s y - c||^2 + rho^2 in scaled units (Q is orthogonal).
    let y: Vec<f64> = (0..p).map(|i| red.to_scaled(i, theta[i])).collect();
    let fit_sq: f64 = (0..p)
        .map(|i| ((i..p).map(|j| red.r[(i, j)] * y[j]).sum::<f64>() - red.c[i]).powi(2))
        .sum();
    let residual_norm = red.b_norm * (fit_sq + rho * rho).sqrt();

    Ok(Estimate {
        theta,
        cond,
        singular_values,
        correlation,
        shares,
        active_bounds,
        residual_norm,
        rows_used: m,
        solver,
    })
}

/// Unbounded solution of R y = c.
fn solve_free(red: &Reduced) -> Result<Vec<f64>, EstimateError> {
    red.r
        .solve_upper_triangular(&red.c)
        .map(|y| y.iter().copied().collect())
        .ok_or_else(|| EstimateError::Solver("singular R".into()))
}

/// Moves the rows of the block marked in `mask` to its front (order kept); returns how many.
fn compact_rows(block: &mut [f64], stride: usize, len: usize, mask: &[bool]) -> usize {
    let k = block.len() / stride;
    let mut used = 0;
    for (r, _) in mask.iter().enumerate().take(len).filter(|(_, &u)| u) {
        if used != r {
            for j in 0..k {
                block[j * stride + used] = block[j * stride + r];
            }
        }
        used += 1;
    }
    used
}

/// The first (row, column) of the block's `m` rows holding a NaN or an infinity, b (column
/// k - 1) before the columns of A in each row, as the rows were checked before.
fn first_non_finite(block: &[f64], stride: usize, m: usize, k: usize) -> Option<(usize, usize)> {
    let clean = (0..k).all(|j| all_finite(&block[j * stride..j * stride + m]));
    if clean {
        return None;
    }
    (0..m).find_map(|r| {
        std::iter::once(k - 1)
            .chain(0..k - 1)
            .find(|&j| !block[j * stride + r].is_finite())
            .map(|j| (r, j))
    })
}

/// Whether every value is finite: x * 0 is 0 for finite x and NaN otherwise, summed in
/// independent lanes (vectorises; a running sum would be one long dependency chain).
fn all_finite(v: &[f64]) -> bool {
    const LANES: usize = 8;
    let mut acc = [0.0f64; LANES];
    let mut chunks = v.chunks_exact(LANES);
    for c in &mut chunks {
        for l in 0..LANES {
            acc[l] += c[l] * 0.0;
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|x| x * 0.0).sum();
    acc.iter().sum::<f64>() + tail == 0.0
}
