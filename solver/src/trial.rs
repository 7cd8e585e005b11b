//! One trial: the feedback loop closed at Ts through a [`Plant`] (PROTOCOL.md section 2).

use crate::design::Design;
use crate::plant::{Plant, PlantError};

/// Signals of one trial, N+1 samples each.
#[derive(Clone, Debug, Default)]
pub struct TrialSignals {
    pub x: Vec<f64>,
    pub e: Vec<f64>,
    /// Applied current i = C(e) + f [A].
    pub i: Vec<f64>,
    /// Plant friction torque [N m] (NaN where the plant does not report it).
    pub t_f: Vec<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum TrialError {
    #[error(transparent)]
    Plant(#[from] PlantError),
    #[error("the tracking error {error:.3e} m exceeds the divergence bound {bound:.3e} m at t = {time:.3} s")]
    Diverged { error: f64, bound: f64, time: f64 },
    #[error("the plant returned a non-finite position at t = {time:.3} s")]
    NonFinite { time: f64 },
}

/// Runs one trial from the plant's initial state: per sample k, read x[k], e[k] = r[k] - x[k],
/// i[k] = C(e)[k] + f[k], hold i[k] over [k Ts, (k+1) Ts).
pub fn run(
    plant: &mut dyn Plant,
    design: &Design,
    r: &[f64],
    f: &[f64],
    divergence_bound: f64,
) -> Result<TrialSignals, TrialError> {
    assert_eq!(r.len(), f.len(), "reference and feedforward lengths differ");
    let ts = design.settings.ts;
    let n1 = r.len();
    plant.reset()?;
    let mut controller = design.controller_state();
    let mut s = TrialSignals {
        x: Vec::with_capacity(n1),
        e: Vec::with_capacity(n1),
        i: Vec::with_capacity(n1),
        t_f: Vec::with_capacity(n1),
    };
    for k in 0..n1 {
        let t = k as f64 * ts;
        let out = plant.outputs()?;
        if !out.x.is_finite() {
            return Err(TrialError::NonFinite { time: t });
        }
        let e = r[k] - out.x;
        if e.abs() > divergence_bound {
            return Err(TrialError::Diverged {
                error: e.abs(),
                bound: divergence_bound,
                time: t,
            });
        }
        let i = controller.step(e) + f[k];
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
