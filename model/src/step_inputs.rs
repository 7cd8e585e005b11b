//! The current sequences the cost of a step is measured on (the model's criterion bench, the
//! `step_cost` example of `ballscrew-stage`, `pilc bench`): one current \[A\] per 1 ms
//! communication step, each meant to be applied from [`crate::State::initial`] with the default
//! [`crate::Params`] and no external torque.
//!
//! Sliding keeps the Dahl friction saturated, where its law is a constant; the sine and the
//! micro-motion keep reversing the stage and holding it in pre-sliding (|K_T i| below T_c), where
//! every sub-step evaluates the exponential of the law: the regime of positioning and of Case 3.

use crate::Params;
use std::f64::consts::PI;

/// The communication step of every sequence \[s\].
pub const STEP: f64 = 1e-3;

/// Steps of [`micro_motion`]: a 3 s trial.
pub const MICRO_MOTION_STEPS: usize = 3000;

/// A constant 5 A: K_T i = 3.58 N m against T_c = 3.2 N m, so the stage accelerates to a
/// steady 3.8 rad/s with the friction saturated after its first 0.06 rad of travel.
pub fn sliding(n: usize) -> Vec<f64> {
    vec![5.0; n]
}

/// `6 A sin(2 pi 1 Hz t)` at `t = k STEP`: K_T i peaks at 4.29 N m, so the stage slides near
/// the peaks, and reverses and sticks in pre-sliding for the 54 % of each cycle where
/// |i| < T_c / K_T = 4.48 A.
pub fn sine(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| 6.0 * (2.0 * PI * k as f64 * STEP).sin())
        .collect()
}

/// A Case 3 like micro-motion trial: the currents the protocol's feedback controller (30 Hz
/// PID with its derivative filter, Tustin at 1 ms: docs/protocol.md section 2) commands while
/// it tracks Ref 5 (20 um (1 - cos(2 pi t)) on [0, 2] s, then 0, over 3 s) on the default
/// plant, without feedforward: Case 3's first trial. The friction feedforward the learner adds
/// in later trials is left out, since it lives in the `pilc` crate. Replayed from the initial
/// state, the sequence moves the stage exactly as the loop did (the plant is deterministic).
pub fn micro_motion() -> Vec<f64> {
    let p = Params::default();
    let mut plant = crate::Plant::new(p).expect("the default parameters are valid");
    let mut pid = Pid::protocol(&p, STEP);
    (0..MICRO_MOTION_STEPS)
        .map(|k| {
            let t = k as f64 * STEP;
            let r = if t <= 2.0 + 1e-9 {
                20e-6 * (1.0 - (2.0 * PI * t).cos())
            } else {
                0.0
            };
            let i = pid.step(r - plant.x());
            plant
                .advance(i, 0.0, STEP)
                .expect("a bounded current keeps the default plant finite");
            i
        })
        .collect()
}

/// `C(s) = (b2 s^2 + b1 s + b0) / (s (tau s + 1))` by pole placement at 30 Hz, by Tustin:
/// `i[k] = n0 e[k] + n1 e[k-1] + n2 e[k-2] - d1 i[k-1] - d2 i[k-2]`.
struct Pid {
    n: [f64; 3],
    d: [f64; 2],
    e: [f64; 2],
    i: [f64; 2],
}

impl Pid {
    fn protocol(p: &Params, ts: f64) -> Self {
        let w = 2.0 * PI * 30.0;
        let tau = p.j / (4.0 * w * p.j - p.d);
        let g = p.r * p.k_t;
        let b2 = (6.0 * w * w * p.j * tau - p.d) / g;
        let b1 = 4.0 * w.powi(3) * p.j * tau / g;
        let b0 = w.powi(4) * p.j * tau / g;
        // s = c (z - 1)/(z + 1), both polynomials times (z + 1)^2, coefficients of z^2, z, 1.
        let c = 2.0 / ts;
        let num = [
            b2 * c * c + b1 * c + b0,
            2.0 * (b0 - b2 * c * c),
            b2 * c * c - b1 * c + b0,
        ];
        let den = [tau * c * c + c, -2.0 * tau * c * c, tau * c * c - c];
        Pid {
            n: num.map(|v| v / den[0]),
            d: [den[1] / den[0], den[2] / den[0]],
            e: [0.0; 2],
            i: [0.0; 2],
        }
    }

    fn step(&mut self, e: f64) -> f64 {
        let i = self.n[0] * e + self.n[1] * self.e[0] + self.n[2] * self.e[1]
            - self.d[0] * self.i[0]
            - self.d[1] * self.i[1];
        self.e = [e, self.e[0]];
        self.i = [i, self.i[0]];
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Plant;

    /// Replaying each sequence from rest reverses the stage as described: sliding never (from
    /// rest it only starts), the sine and the micro-motion again and again (93 and 12 times in
    /// 3 s); the micro-motion's peak is within 5 um of its reference's 40 um (the loop tracks
    /// it), and its currents stay below the 10 A current limit.
    #[test]
    fn sequences_reverse_as_described() {
        let reversals = |currents: &[f64]| {
            let mut plant = Plant::new(Params::default()).unwrap();
            let (mut n, mut dir, mut x_max) = (0, 0.0, 0.0f64);
            for &i in currents {
                plant.advance(i, 0.0, STEP).unwrap();
                let d = plant.state().branch.dir;
                if d != dir && dir != 0.0 {
                    n += 1;
                }
                dir = d;
                x_max = x_max.max(plant.x().abs());
            }
            (n, x_max)
        };
        assert_eq!(reversals(&sliding(3000)).0, 0);
        let (n_sine, _) = reversals(&sine(3000));
        assert!(n_sine >= 6, "sine: {n_sine} reversals in 3 s");
        let micro = micro_motion();
        assert_eq!(micro.len(), MICRO_MOTION_STEPS);
        assert!(micro.iter().all(|i| i.abs() < 10.0));
        let (n_micro, x_max) = reversals(&micro);
        assert!(n_micro >= 2, "micro-motion: {n_micro} reversals");
        assert!(
            (35e-6..45e-6).contains(&x_max),
            "micro-motion peak {x_max:e} m"
        );
    }
}
