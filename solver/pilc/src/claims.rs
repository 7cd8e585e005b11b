//! The paper's claims 1-3 (docs/protocol.md section 7) evaluated on one run's summary, with the
//! protocol's thresholds: for a sweep's rows. `before` is the last trial on the first reference,
//! `after` the first on the new one, `last` the last trial (5, 6, 10 in Cases 1 and 2).

use crate::method::Method;
use crate::run_folder::Summary;

/// Trials a claim looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClaimTrials {
    /// The last trial before the first reference change.
    pub before: usize,
    /// The first trial after it.
    pub after: usize,
    /// The last trial of the schedule.
    pub last: usize,
}

impl ClaimTrials {
    /// From the run's schedule: around its first reference change, and its last trial.
    pub fn of(summary: &Summary) -> Self {
        let (before, after) = summary.settings.before_after();
        Self {
            before,
            after,
            last: summary.settings.total_trials(),
        }
    }
}

fn rms(s: &Summary, m: Method, j: usize) -> Option<f64> {
    s.trial(m, j).map(|t| t.rms_m)
}

fn max(s: &Summary, m: Method, j: usize) -> Option<f64> {
    s.trial(m, j).map(|t| t.max_m)
}

/// Claim 1: Prop. P-ILC's RMS and max error at `before` and `last` at least 3x below Conv.'s.
/// None when a method or trial is missing.
pub fn claim_1(s: &Summary, t: ClaimTrials) -> Option<bool> {
    let (p, c) = (Method::PropPilc, Method::ConvPilc);
    let mut ok = true;
    for j in [t.before, t.last] {
        ok &= 3.0 * rms(s, p, j)? <= rms(s, c, j)?;
        ok &= 3.0 * max(s, p, j)? <= max(s, c, j)?;
    }
    Some(ok)
}

/// Claim 2: at `after`, Prop. P-ILC's RMS and max at most 2x its `before` level, while S-ILC's
/// RMS is at least 3x its own.
pub fn claim_2(s: &Summary, t: ClaimTrials) -> Option<bool> {
    let (p, i) = (Method::PropPilc, Method::SIlc);
    Some(
        rms(s, p, t.after)? <= 2.0 * rms(s, p, t.before)?
            && max(s, p, t.after)? <= 2.0 * max(s, p, t.before)?
            && rms(s, i, t.after)? >= 3.0 * rms(s, i, t.before)?,
    )
}

/// Claim 3: at `before` (a repeated reference) S-ILC's RMS and max are below Prop. P-ILC's.
pub fn claim_3(s: &Summary, t: ClaimTrials) -> Option<bool> {
    let (p, i) = (Method::PropPilc, Method::SIlc);
    Some(rms(s, i, t.before)? < rms(s, p, t.before)? && max(s, i, t.before)? < max(s, p, t.before)?)
}
