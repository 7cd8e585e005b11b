//! One identification experiment: the loop of `closed_loop::run_closed_loop` (read x\[k\],
//! e = r - x, i = C(e) + f, hold i over a sample), written again here because an experiment
//! that fails must keep every sample measured before it did, and may be stopped between
//! samples.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::closed_loop::TrialError;
use crate::design::Design;
use crate::plant::Plant;
use crate::run_folder::TrialSeries;

/// How an experiment ended early, with what it measured until then.
#[derive(Debug)]
pub struct Stopped {
    /// The samples until it stopped.
    pub record: TrialSeries,
    /// Why it stopped.
    pub reason: StopCause,
}

/// Why an experiment stopped.
#[derive(Debug, thiserror::Error)]
pub enum StopCause {
    /// The closed loop failed.
    #[error(transparent)]
    Trial(#[from] TrialError),
    /// An interrupt, at this time \[s\].
    #[error("interrupted at t = {0:.3} s (SIGINT or SIGTERM)")]
    Interrupted(f64),
}

/// Runs reference `r` with feedforward `f` from the plant's initial state through the feedback
/// controller of `design`. `bound` is the divergence bound on |e| \[m\].
pub fn run(
    plant: &mut dyn Plant,
    design: &Design,
    r: &[f64],
    f: &[f64],
    bound: f64,
    stop: &AtomicBool,
) -> Result<TrialSeries, Box<Stopped>> {
    assert_eq!(r.len(), f.len(), "reference and feedforward lengths differ");
    let ts = design.settings.ts;
    let n1 = r.len();
    let mut s = TrialSeries {
        t: Vec::with_capacity(n1),
        r: Vec::with_capacity(n1),
        x: Vec::with_capacity(n1),
        e: Vec::with_capacity(n1),
        f: Vec::with_capacity(n1),
        i: Vec::with_capacity(n1),
        t_f: Vec::with_capacity(n1),
        compensation: None,
    };
    let fail = |s: TrialSeries, reason: StopCause| Box::new(Stopped { record: s, reason });
    if let Err(e) = plant.reset() {
        return Err(fail(s, TrialError::Plant(e).into()));
    }
    let mut controller = design.controller_state();
    for k in 0..n1 {
        let t = k as f64 * ts;
        if stop.load(Ordering::Relaxed) {
            return Err(fail(s, StopCause::Interrupted(t)));
        }
        let out = match plant.outputs() {
            Ok(o) => o,
            Err(e) => return Err(fail(s, TrialError::Plant(e).into())),
        };
        if !out.x.is_finite() {
            return Err(fail(s, TrialError::NonFinite { time: t }.into()));
        }
        let e = r[k] - out.x;
        let i = controller.step(e) + f[k];
        s.t.push(t);
        s.r.push(r[k]);
        s.x.push(out.x);
        s.e.push(e);
        s.f.push(f[k]);
        s.i.push(i);
        s.t_f.push(out.t_f);
        if e.abs() > bound {
            let diverged = TrialError::Diverged {
                error: e.abs(),
                bound,
                time: t,
            };
            return Err(fail(s, diverged.into()));
        }
        if k + 1 < n1 {
            if let Err(e) = plant.step(t, ts, i) {
                return Err(fail(s, TrialError::Plant(e).into()));
            }
        }
    }
    Ok(s)
}
