//! Box-bounded least squares on the reduced scaled problem min ||R y - c||, lo <= y <= hi:
//! the QP min 1/2 y^T R^T R y - (R^T c)^T y with [I; -I] y <= [hi; -lo] (finite rows only),
//! solved by Clarabel. Its active set (dual > slack) is then re-solved exactly by QR
//! ("polished") and kept when it satisfies the KKT conditions.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT::NonnegativeConeT,
};
use nalgebra::{DMatrix, DVector};

use super::{name, BoundSide, Bounds, EstimateError, Reduced};

type Solved = (Vec<f64>, Vec<Option<BoundSide>>, String);

/// Relative tolerance of the feasibility and KKT checks of a polished solution.
const KKT_TOL: f64 = 1e-9;

pub(super) fn solve(
    red: &Reduced,
    bounds: &Bounds,
    names: &Option<Vec<String>>,
) -> Result<Solved, EstimateError> {
    let p = red.col_norm.len();
    if bounds.lower.len() != p || bounds.upper.len() != p {
        return Err(EstimateError::Dimension(format!(
            "bounds have {} lower and {} upper entries for {p} parameters",
            bounds.lower.len(),
            bounds.upper.len()
        )));
    }
    let mut lo = vec![0.0; p];
    let mut hi = vec![0.0; p];
    for i in 0..p {
        let (l, u) = (bounds.lower[i], bounds.upper[i]);
        // NaN, l > u, l = +inf or u = -inf leave no feasible value.
        if !(l <= u && l < f64::INFINITY && u > f64::NEG_INFINITY) {
            return Err(EstimateError::InfeasibleBounds {
                index: i,
                name: name(names, i),
                lower: l,
                upper: u,
            });
        }
        lo[i] = red.to_scaled(i, l);
        hi[i] = red.to_scaled(i, u);
    }
    // Fixed components (lo == hi) are eliminated; the QP is over the free ones.
    let fixed: Vec<Option<f64>> = (0..p).map(|i| (lo[i] == hi[i]).then_some(lo[i])).collect();
    let free: Vec<usize> = (0..p).filter(|&i| fixed[i].is_none()).collect();
    let sides = |assign: &[Option<f64>]| -> Vec<Option<BoundSide>> {
        (0..p)
            .map(|i| match (fixed[i], assign[i]) {
                (Some(_), _) => Some(BoundSide::Fixed),
                (None, Some(v)) if v == lo[i] => Some(BoundSide::Lower),
                (None, Some(_)) => Some(BoundSide::Upper),
                (None, None) => None,
            })
            .collect()
    };
    let no_finite = free
        .iter()
        .all(|&i| lo[i].is_infinite() && hi[i].is_infinite());
    if no_finite {
        let y = ls_with_fixed(red, &fixed);
        return Ok((y, sides(&fixed), "qr (no finite bounds)".into()));
    }

    // The QP in the free variables: c_F = c - R_X y_X.
    let mut c_f = red.c.clone();
    for (i, v) in fixed.iter().enumerate() {
        if let Some(v) = v {
            c_f -= red.r.column(i) * *v;
        }
    }
    let r_f = red.r.select_columns(&free);
    let g = r_f.transpose() * &r_f;
    let q: Vec<f64> = (r_f.transpose() * &c_f).iter().map(|v| -v).collect();
    let nf = free.len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..nf {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(g[(i, j)]);
        }
        colptr.push(rowval.len());
    }
    let p_csc = CscMatrix::new(nf, nf, colptr, rowval, nzval);
    // Constraint rows (free variable, is upper): y_j <= hi_j or -y_j <= -lo_j.
    let mut rows: Vec<(usize, bool)> = Vec::new();
    let mut rhs = Vec::new();
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for (j, &i) in free.iter().enumerate() {
        for (upper, bound, sign) in [(true, hi[i], 1.0), (false, lo[i], -1.0)] {
            if bound.is_finite() {
                rowval.push(rows.len());
                nzval.push(sign);
                rhs.push(sign * bound);
                rows.push((j, upper));
            }
        }
        colptr.push(rowval.len());
    }
    let a_csc = CscMatrix::new(rows.len(), nf, colptr, rowval, nzval);
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let cones = [NonnegativeConeT(rows.len())];
    let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &rhs, &cones, settings)
        .map_err(|e| EstimateError::Solver(format!("clarabel setup: {e}")))?;
    solver.solve();
    let sol = &solver.solution;
    let status = sol.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(EstimateError::Solver(format!("clarabel: {status}")));
    }

    // Active set: a bound is active where its multiplier exceeds its slack.
    let mut assign = fixed.clone();
    for (row, &(j, upper)) in rows.iter().enumerate() {
        if sol.z[row] > sol.s[row] {
            let i = free[j];
            assign[i] = Some(if upper { hi[i] } else { lo[i] });
        }
    }
    let y = ls_with_fixed(red, &assign);
    if satisfies_kkt(red, &y, &assign, &lo, &hi) {
        let y = clamp(&y, &lo, &hi);
        return Ok((y, sides(&assign), format!("clarabel: {status}, polished")));
    }
    if status != SolverStatus::Solved {
        return Err(EstimateError::Solver(format!(
            "clarabel: {status}, and its active set fails the KKT check"
        )));
    }
    // Keep Clarabel's solution; report the bounds it is on to a relative 1e-7.
    let mut y = fixed
        .clone()
        .into_iter()
        .map(|v| v.unwrap_or(0.0))
        .collect::<Vec<_>>();
    for (j, &i) in free.iter().enumerate() {
        y[i] = sol.x[j];
    }
    let y = clamp(&y, &lo, &hi);
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-7 * b.abs().max(1.0);
    let on: Vec<Option<f64>> = (0..p)
        .map(|i| {
            fixed[i].or_else(|| {
                [lo[i], hi[i]]
                    .into_iter()
                    .find(|&bd| bd.is_finite() && near(y[i], bd))
            })
        })
        .collect();
    Ok((y, sides(&on), format!("clarabel: {status}")))
}

/// min ||R y - c|| with the components in `fixed` held at their values (QR of the free columns).
fn ls_with_fixed(red: &Reduced, fixed: &[Option<f64>]) -> Vec<f64> {
    let p = fixed.len();
    let free: Vec<usize> = (0..p).filter(|&i| fixed[i].is_none()).collect();
    let mut y: Vec<f64> = fixed.iter().map(|v| v.unwrap_or(0.0)).collect();
    if free.is_empty() {
        return y;
    }
    let mut c: DVector<f64> = red.c.clone();
    for (i, v) in fixed.iter().enumerate() {
        if let Some(v) = v {
            c -= red.r.column(i) * *v;
        }
    }
    let r_f: DMatrix<f64> = red.r.select_columns(&free);
    let qr = r_f.qr();
    qr.q_tr_mul(&mut c);
    let nf = free.len();
    let yf = qr
        .r()
        .solve_upper_triangular(&c.rows(0, nf).into_owned())
        .expect("full-rank R has full-rank column subsets");
    for (j, &i) in free.iter().enumerate() {
        y[i] = yf[j];
    }
    y
}

/// Feasible within the box and the gradient R^T (R y - c) has the right sign on active bounds.
fn satisfies_kkt(red: &Reduced, y: &[f64], assign: &[Option<f64>], lo: &[f64], hi: &[f64]) -> bool {
    let yv = DVector::from_column_slice(y);
    let rty = red.r.transpose() * (&red.r * &yv);
    let rtc = red.r.transpose() * &red.c;
    let grad = &rty - &rtc;
    let tol_g = KKT_TOL * (1.0 + rty.amax() + rtc.amax());
    (0..y.len()).all(|i| {
        let tol_y = KKT_TOL * y[i].abs().max(1.0);
        let feasible = y[i] >= lo[i] - tol_y && y[i] <= hi[i] + tol_y;
        let kkt = match assign[i] {
            None => true,
            Some(_) if lo[i] == hi[i] => true,
            Some(v) if v == lo[i] => grad[i] >= -tol_g,
            Some(_) => grad[i] <= tol_g,
        };
        feasible && kkt
    })
}

fn clamp(y: &[f64], lo: &[f64], hi: &[f64]) -> Vec<f64> {
    (0..y.len()).map(|i| y[i].clamp(lo[i], hi[i])).collect()
}
