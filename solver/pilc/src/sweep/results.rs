//! A sweep's table: one row per run and method, the same columns whatever the machine, thread
//! count or shard that produced it.

use crate::claims::{self, ClaimTrials};
use crate::method::Method;
use crate::run_folder::Summary;

use super::spec::RunPoint;

/// Outcome of one run for one method.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The run's index.
    pub run: usize,
    /// Its varied values, in the order of the spec.
    pub values: Vec<f64>,
    /// The method.
    pub method: Method,
    /// `ok`, `stopped` (the run ended early: some columns empty) or `error` (it never ran).
    pub status: &'static str,
    /// (RMS, max) \[m\] at each reported trial.
    pub errors: Vec<Option<(f64, f64)>>,
    /// theta estimated after the last reported trial.
    pub theta: Vec<Option<f64>>,
    /// Relative error of each component of `theta` to the truth, where the truth is known.
    pub theta_error: Vec<Option<f64>>,
    /// Whether the paper's claims 1-3 hold (None where a claim does not apply or the run stopped).
    pub claims: [Option<bool>; 3],
    /// Warnings of the run.
    pub warnings: usize,
    /// Why the run stopped or never ran (empty when it finished).
    pub error: String,
}

/// The header of results.csv.
pub fn header(varied: &[String], report_trials: &[usize]) -> Vec<String> {
    let mut h = vec!["run".to_string()];
    h.extend(varied.iter().cloned());
    h.extend(["method".into(), "status".into()]);
    for j in report_trials {
        h.push(format!("rms_m_{j}"));
        h.push(format!("max_m_{j}"));
    }
    for k in 1..=3 {
        h.push(format!("theta_{k}"));
    }
    for k in 1..=3 {
        h.push(format!("theta_rel_error_{k}"));
    }
    h.extend(
        ["claim_1", "claim_2", "claim_3", "warnings", "error"]
            .iter()
            .map(|s| s.to_string()),
    );
    h
}

/// The rows of a run that finished (possibly cut short): one per method.
pub fn rows_of(
    point: &RunPoint,
    methods: &[Method],
    report_trials: &[usize],
    s: &Summary,
) -> Vec<Row> {
    let t = ClaimTrials::of(s);
    let claims = [
        claims::claim_1(s, t),
        claims::claim_2(s, t),
        claims::claim_3(s, t),
    ];
    let last = report_trials.iter().copied().max().unwrap_or(0);
    methods
        .iter()
        .map(|&m| {
            let errors: Vec<_> = report_trials
                .iter()
                .map(|&j| s.trial(m, j).map(|r| (r.rms_m, r.max_m)))
                .collect();
            let theta: Vec<Option<f64>> = (0..3)
                .map(|k| {
                    s.trial(m, last)
                        .and_then(|r| r.theta_next.as_ref())
                        .and_then(|th| th.get(k).copied())
                })
                .collect();
            let theta_error = theta
                .iter()
                .enumerate()
                .map(|(k, th)| Some((th.as_ref()? - s.theta_true?[k]) / s.theta_true?[k]))
                .collect();
            let warnings =
                s.trials(m).iter().map(|r| r.warnings.len()).sum::<usize>() + s.warnings.len();
            Row {
                run: point.index,
                values: point.values.iter().map(|(_, v)| *v).collect(),
                method: m,
                status: if s.completed { "ok" } else { "stopped" },
                errors,
                theta,
                theta_error,
                claims,
                warnings,
                error: s.error.clone().unwrap_or_default(),
            }
        })
        .collect()
}

/// The rows of a run that failed before its first trial (bad parameters, say).
pub fn failed_rows(
    point: &RunPoint,
    methods: &[Method],
    report_trials: &[usize],
    error: String,
) -> Vec<Row> {
    methods
        .iter()
        .map(|&m| Row {
            run: point.index,
            values: point.values.iter().map(|(_, v)| *v).collect(),
            method: m,
            status: "error",
            errors: vec![None; report_trials.len()],
            theta: vec![None; 3],
            theta_error: vec![None; 3],
            claims: [None; 3],
            warnings: 0,
            error: error.clone(),
        })
        .collect()
}

/// `rows` as CSV records (no header), numbers in their shortest round-trip form.
pub fn csv_records(rows: &[Row]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut buf = zmij::Buffer::new();
    let mut num = |v: Option<f64>| v.map_or_else(String::new, |v| buf.format(v).to_string());
    for r in rows {
        let mut rec = vec![r.run.to_string()];
        rec.extend(r.values.iter().map(|v| num(Some(*v))));
        rec.push(r.method.name().to_string());
        rec.push(r.status.to_string());
        for e in &r.errors {
            rec.push(num(e.map(|e| e.0)));
            rec.push(num(e.map(|e| e.1)));
        }
        rec.extend(r.theta.iter().map(|v| num(*v)));
        rec.extend(r.theta_error.iter().map(|v| num(*v)));
        rec.extend(
            r.claims
                .iter()
                .map(|c| c.map_or_else(String::new, |c| c.to_string())),
        );
        rec.push(r.warnings.to_string());
        rec.push(r.error.clone());
        w.write_record(&rec)
            .expect("writing CSV into memory cannot fail");
    }
    w.into_inner().expect("in memory")
}
