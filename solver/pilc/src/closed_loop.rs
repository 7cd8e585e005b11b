//! One trial: the feedback loop closed at Ts through a [`Plant`] (docs/protocol.md section 2).

use crate::design::Design;
use crate::plant::{Plant, PlantError};
use crate::run_folder::TrialSeries;

/// Why a closed-loop trial stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum TrialError {
    /// The plant failed.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// |e| passed the divergence bound.
    #[error("the tracking error {error:.3e} m exceeds the divergence bound {bound:.3e} m at t = {time:.3} s")]
    Diverged {
        /// |e| there \[m\].
        error: f64,
        /// `divergence_bound` \[m\].
        bound: f64,
        /// The time \[s\].
        time: f64,
    },
    /// The plant gave a NaN or infinite position.
    #[error("the plant returned a non-finite position at t = {time:.3} s")]
    NonFinite {
        /// The time \[s\].
        time: f64,
    },
}

/// Runs one trial from the plant's initial state: per sample k, read x\[k\], e\[k\] = r\[k\] - x\[k\],
/// i\[k\] = C(e)\[k\] + f\[k\], hold i\[k\] over [k Ts, (k+1) Ts). Returns every signal but the
/// compensation (the learner's to fill).
pub fn run_closed_loop(
    plant: &mut dyn Plant,
    design: &Design,
    r: &[f64],
    f: Vec<f64>,
    divergence_bound: f64,
) -> Result<TrialSeries, TrialError> {
    assert_eq!(r.len(), f.len(), "reference and feedforward lengths differ");
    let ts = design.settings.ts;
    let n1 = r.len();
    plant.reset()?;
    let mut controller = design.controller_state();
    let mut s = TrialSeries {
        t: Vec::with_capacity(n1),
        r: r.to_vec(),
        x: Vec::with_capacity(n1),
        e: Vec::with_capacity(n1),
        f,
        i: Vec::with_capacity(n1),
        t_f: Vec::with_capacity(n1),
        compensation: None,
    };
    for (k, &r_k) in r.iter().enumerate() {
        let t = k as f64 * ts;
        let out = plant.outputs()?;
        if !out.x.is_finite() {
            return Err(TrialError::NonFinite { time: t });
        }
        let e = r_k - out.x;
        if e.abs() > divergence_bound {
            return Err(TrialError::Diverged {
                error: e.abs(),
                bound: divergence_bound,
                time: t,
            });
        }
        let i = controller.step(e) + s.f[k];
        s.t.push(t);
        s.x.push(out.x);
        s.e.push(e);
        s.i.push(i);
        s.t_f.push(out.t_f);
        if k + 1 < n1 {
            plant.step(t, ts, i)?;
        }
    }
    Ok(s)
}
