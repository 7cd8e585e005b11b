//! The per-trial table and the estimator diagnostics on the terminal.

use pilc::config::Method;
use pilc::lsq::Estimate;
use pilc::run_folder::TrialRecord;

fn fmt_theta(theta: &Option<Vec<f64>>) -> String {
    match theta {
        None => "-".into(),
        Some(t) => t
            .iter()
            .map(|v| format!("{v:9.4}"))
            .collect::<Vec<_>>()
            .join(" "),
    }
}

/// The header of the per-trial table.
pub fn header() -> String {
    format!(
        "{:>5}  {:<6} {:<10} {:>10} {:>10}  {}",
        "trial", "ref", "method", "RMS [um]", "max [um]", "theta estimated for next trial"
    )
}

/// One row of the per-trial table.
pub fn row(t: &TrialRecord) -> String {
    format!(
        "{:>5}  {:<6} {:<10} {:>10.4} {:>10.4}  {}",
        t.trial,
        t.reference,
        t.method.name(),
        t.rms_m * 1e6,
        t.max_m * 1e6,
        fmt_theta(&t.theta_next)
    )
}

/// One line of estimator diagnostics (`pilc run --verbose`).
pub fn diagnostics(trial: usize, method: Method, est: &Estimate) -> String {
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let corr: Vec<String> = est
        .correlation
        .iter()
        .map(|r| format!("[{}]", fmt(r)))
        .collect();
    let active: Vec<String> = est
        .active_bounds
        .iter()
        .map(|a| a.map_or("-".to_string(), |s| format!("{s:?}").to_lowercase()))
        .collect();
    format!(
        "       {trial:>3} {:<10} cond {:.2}  shares [{}]  correlation {}  active bounds [{}]  ({})",
        method.name(),
        est.cond,
        fmt(&est.shares),
        corr.join(""),
        active.join(" "),
        est.solver
    )
}
