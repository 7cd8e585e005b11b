//! Shared drivers for the integration tests.

use ballscrew_model::{FrictionModel, Params, Plant};
use std::f64::consts::PI;

pub const TS: f64 = 1e-3;
pub const N: usize = 3000;

pub fn params(friction: FrictionModel, max_substep: f64) -> Params {
    Params {
        friction,
        max_substep,
        ..Params::default()
    }
}

/// Open loop: `i = 6 A sin(2 pi 1.5 t)` (reverses the motion several times). Returns x at every 1 ms.
pub fn sine_run(p: Params) -> Vec<f64> {
    let mut plant = Plant::new(p).unwrap();
    let mut xs = vec![plant.x()];
    for k in 0..N {
        let t = k as f64 * TS;
        plant
            .advance(6.0 * (2.0 * PI * 1.5 * t).sin(), 0.0, TS)
            .unwrap();
        xs.push(plant.x());
    }
    xs
}

/// Reference 1 of the protocol: 5 mm (1 - cos(2 pi t)) on [0, 2] s, then 0.
pub fn ref1(t: f64) -> f64 {
    if t <= 2.0 + 1e-9 {
        5e-3 * (1.0 - (2.0 * PI * t).cos())
    } else {
        0.0
    }
}

/// Reference 5 of the protocol (micro-motion): 20 um (1 - cos(2 pi t)) on [0, 2] s, then 0.
pub fn ref5(t: f64) -> f64 {
    ref1(t) * 20e-6 / 5e-3
}

/// Closed loop: a PD law (about 20 Hz, damping 0.7) computed once per 1 ms step tracks `ref1`
/// and brings the stage to rest at the end. Returns x at every 1 ms.
pub fn pd_run(p: Params) -> Vec<f64> {
    pd_track(p, ref1)
}

/// As [`pd_run`] for any reference.
pub fn pd_track(p: Params, r: fn(f64) -> f64) -> Vec<f64> {
    let mut plant = Plant::new(p).unwrap();
    let m = p.j / (p.r * p.k_t);
    let wn = 2.0 * PI * 20.0;
    let (kp, kd) = (m * wn * wn, 2.0 * 0.7 * wn * m);
    let mut xs = vec![plant.x()];
    let mut e_prev = 0.0;
    for k in 0..N {
        let t = k as f64 * TS;
        let e = r(t) - plant.x();
        let i = kp * e + kd * (e - e_prev) / TS;
        e_prev = e;
        plant.advance(i, 0.0, TS).unwrap();
        xs.push(plant.x());
    }
    xs
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
