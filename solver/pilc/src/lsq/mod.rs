//! The least squares of eq. (23b), theta = argmin ||b - A theta||_2 with A = S_n P_n Psi and
//! b = S_n P_n f~, optionally with box bounds on theta, and its diagnostics.
//!
//! The columns are scaled to unit 2-norm (and b to unit norm) and the scaled A is reduced by one
//! Householder QR to the p x p problem ||R y - c||: O(N p^2) time, O(N p) memory. The unbounded
//! solution solves R y = c (never the normal equations); the bounded one is a p-variable QP
//! (Clarabel, see `bounded`). Condition number and rank come from the singular values of R,
//! which are those of the scaled A.

mod bounded;
#[cfg(test)]
mod tests;

use nalgebra::{DMatrix, DVector, SVD};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Scaled 2-norm condition number above which the regressor counts as rank deficient.
pub const MAX_COND: f64 = 1e12;

/// Box bounds on theta (original units); +-inf for "no bound".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Bounds {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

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
    Lower,
    Upper,
    /// lower == upper: the component is fixed.
    Fixed,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Estimate {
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
    /// "qr", or "clarabel: <status>" (", polished" when the active set was re-solved exactly).
    pub solver: String,
}

#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    #[error("non-finite value in {what} at row {row}")]
    NonFinite { what: String, row: usize },
    #[error("rank-deficient regressor: {msg}")]
    RankDeficient {
        /// Columns involved (0-based): the zero column, or those in the near-null direction.
        columns: Vec<usize>,
        cond: f64,
        msg: String,
    },
    #[error("infeasible bounds on {name}: lower {lower} > upper {upper}")]
    InfeasibleBounds {
        index: usize,
        name: String,
        lower: f64,
        upper: f64,
    },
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

/// Solves eq. (23b): theta = argmin ||b - A theta||_2, A given by its columns, with the
/// options' row mask and box bounds.
pub fn least_squares(
    cols: &[Vec<f64>],
    b: &[f64],
    opts: &LsOptions,
) -> Result<Estimate, EstimateError> {
    let p = cols.len();
    if p == 0 {
        return Err(EstimateError::Dimension("no columns".into()));
    }
    let n = b.len();
    if let Some((i, c)) = cols.iter().enumerate().find(|(_, c)| c.len() != n) {
        return Err(EstimateError::Dimension(format!(
            "{} has {} rows, b has {n}",
            name(&opts.names, i),
            c.len()
        )));
    }
    let rows: Vec<usize> = match &opts.rows {
        None => (0..n).collect(),
        Some(mask) if mask.len() == n => (0..n).filter(|&k| mask[k]).collect(),
        Some(mask) => {
            return Err(EstimateError::Dimension(format!(
                "row mask has {} entries, b has {n}",
                mask.len()
            )))
        }
    };
    let m = rows.len();
    if m < p {
        return Err(EstimateError::RankDeficient {
            columns: (0..p).collect(),
            cond: f64::INFINITY,
            msg: format!("{m} rows used for {p} columns"),
        });
    }

    // Column-scaled A and scaled b over the rows used.
    let mut a = DMatrix::<f64>::zeros(m, p);
    let mut bv = DVector::<f64>::zeros(m);
    for (j, &k) in rows.iter().enumerate() {
        if !b[k].is_finite() {
            return Err(EstimateError::NonFinite {
                what: "b".into(),
                row: k,
            });
        }
        bv[j] = b[k];
        for (i, c) in cols.iter().enumerate() {
            if !c[k].is_finite() {
                return Err(EstimateError::NonFinite {
                    what: name(&opts.names, i),
                    row: k,
                });
            }
            a[(j, i)] = c[k];
        }
    }
    let col_norm: Vec<f64> = (0..p).map(|i| a.column(i).norm()).collect();
    let zero: Vec<usize> = (0..p).filter(|&i| col_norm[i] == 0.0).collect();
    if !zero.is_empty() {
        let list: Vec<String> = zero.iter().map(|&i| name(&opts.names, i)).collect();
        return Err(EstimateError::RankDeficient {
            columns: zero,
            cond: f64::INFINITY,
            msg: format!("{} is zero on the rows used", list.join(", ")),
        });
    }
    for (i, nrm) in col_norm.iter().enumerate() {
        a.column_mut(i).unscale_mut(*nrm);
    }
    let b_norm = bv.norm();
    let b_norm = if b_norm > 0.0 { b_norm } else { 1.0 };
    bv.unscale_mut(b_norm);

    let qr = a.qr();
    qr.q_tr_mul(&mut bv);
    let red = Reduced {
        r: qr.r(),
        c: bv.rows(0, p).into_owned(),
        col_norm,
        b_norm,
    };
    drop(qr);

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
    let residual_norm = rows
        .iter()
        .map(|&k| {
            let fit: f64 = cols.iter().zip(&theta).map(|(c, t)| c[k] * t).sum();
            (b[k] - fit).powi(2)
        })
        .sum::<f64>()
        .sqrt();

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
