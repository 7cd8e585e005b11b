//! The signals of the two experiments: a multisine current on a constant-velocity ramp (FRF)
//! and an ultra-low-speed back-and-forth reference (friction).

use std::f64::consts::PI;

use crate::config::{FrfSettings, FrictionSettings};

/// Harmonics of 1/period to excite: `lines` of them, spaced logarithmically from 1 to
/// floor(f_max period), each at least one above the last (so the low end is dense).
pub fn harmonics(s: &FrfSettings) -> Vec<usize> {
    let top = (s.f_max_hz * s.period).floor().max(1.0) as usize;
    let n = s.lines.min(top);
    let mut out: Vec<usize> = Vec::with_capacity(n);
    for l in 0..n {
        let geometric = (top as f64).powf(l as f64 / (n - 1).max(1) as f64).round() as usize;
        let low = out.last().map_or(1, |&h| h + 1);
        // Leave room for the lines still to come below `top`.
        let high = top - (n - 1 - l);
        out.push(geometric.clamp(low, high));
    }
    out
}

/// A 0 -> 1 raised-cosine fade over [0, width] (1 after).
fn fade_in(t: f64, width: f64) -> f64 {
    if t >= width {
        1.0
    } else {
        0.5 * (1.0 - (PI * t / width).cos())
    }
}

/// The multisine `sum_l cos(2 pi h_l k / M + phi_l)` with Schroeder phases
/// `phi_l = -pi l (l - 1) / L` (a low crest factor), unit amplitude per line, faded in over the
/// first period. `n` samples, period `m` samples.
pub fn multisine(harmonics: &[usize], m: usize, n: usize) -> Vec<f64> {
    let lines = harmonics.len() as f64;
    let phases: Vec<f64> = (1..=harmonics.len())
        .map(|l| -PI * (l * (l - 1)) as f64 / lines)
        .collect();
    (0..n)
        .map(|k| {
            let sum: f64 = harmonics
                .iter()
                .zip(&phases)
                .map(|(&h, &phi)| {
                    // k h mod M keeps the argument small and exactly periodic.
                    let arg = 2.0 * PI * ((k * h) % m) as f64 / m as f64;
                    (arg + phi).cos()
                })
                .sum();
            sum * fade_in(k as f64, m as f64)
        })
        .collect()
}

/// The ramp the FRF experiment follows: speed `v` reached by a raised-cosine over the first
/// `ramp` seconds, then constant. Returns r \[m\] at t = k ts, k < n.
pub fn ramp(v: f64, ramp: f64, ts: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let t = k as f64 * ts;
            if t < ramp {
                // Integral of v (1 - cos(pi t / ramp)) / 2.
                0.5 * v * (t - ramp / PI * (PI * t / ramp).sin())
            } else {
                v * (t - 0.5 * ramp)
            }
        })
        .collect()
}

/// Direction of stroke `j` (0-based) of the friction test: forward first, then alternating.
pub fn stroke_sign(j: usize) -> f64 {
    if j.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}

/// The back-and-forth reference of the friction test, sampled at `ts`.
#[derive(Clone, Debug, PartialEq)]
pub struct BackAndForth {
    /// r \[m\].
    pub r: Vec<f64>,
    /// Time \[s\] of each turnaround's middle (where the reference reverses).
    pub reversals: Vec<f64>,
    /// Length of one stroke \[s\] between reversal middles.
    pub stroke_time: f64,
}

/// Strokes of constant speed, alternately forward and back, joined by turnarounds in which the
/// velocity follows a cosine from +speed to -speed over `turn_time`; it starts and ends at rest
/// (half turnarounds) and rests `turn_time` at the end. The stroke time is chosen so that the
/// travel between reversals is `stroke`. The position is the velocity integrated by the
/// trapezoidal rule.
pub fn back_and_forth(s: &FrictionSettings, ts: f64) -> BackAndForth {
    let tt = s.turn_time;
    // A cosine turnaround covers 2 tt / pi of travel where a sharp reversal would cover tt.
    let stroke_time = s.stroke / s.speed + tt * (1.0 - 2.0 / PI);
    let end = s.strokes as f64 * stroke_time;
    let total = end + tt;
    let n = (total / ts).ceil() as usize + 1;
    let velocity = |t: f64| -> f64 {
        let stroke = ((t / stroke_time).floor() as usize).min(s.strokes - 1);
        let sign = stroke_sign(stroke);
        if t <= 0.5 * tt {
            return s.speed * (PI * t / tt).sin();
        }
        if t >= end {
            return 0.0;
        }
        if t >= end - 0.5 * tt {
            return stroke_sign(s.strokes - 1) * s.speed * (PI * (t - end + 0.5 * tt) / tt).cos();
        }
        // Distance to the nearest inner reversal.
        let nearest = (t / stroke_time).round();
        if nearest >= 1.0 && nearest < s.strokes as f64 {
            let d = t - nearest * stroke_time;
            if d.abs() < 0.5 * tt {
                // From the sign before the reversal to the one after.
                let before = stroke_sign(nearest as usize - 1);
                return before * s.speed * (PI * (d + 0.5 * tt) / tt).cos();
            }
        }
        sign * s.speed
    };
    let mut r = Vec::with_capacity(n);
    let mut x = 0.0;
    let mut v_prev = velocity(0.0);
    r.push(0.0);
    for k in 1..n {
        let v = velocity(k as f64 * ts);
        x += 0.5 * ts * (v + v_prev);
        v_prev = v;
        r.push(x);
    }
    BackAndForth {
        r,
        reversals: (1..s.strokes).map(|j| j as f64 * stroke_time).collect(),
        stroke_time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonics_are_distinct_increasing_and_in_range() {
        let s = FrfSettings::default();
        let h = harmonics(&s);
        assert_eq!(h.len(), s.lines);
        assert_eq!(h[0], 1);
        assert_eq!(*h.last().unwrap(), 500);
        assert!(h.windows(2).all(|w| w[0] < w[1]), "{h:?}");
    }

    #[test]
    fn multisine_is_periodic_after_the_fade() {
        let m = 200;
        let x = multisine(&[1, 3, 7], m, 3 * m);
        for k in m..2 * m {
            assert!((x[k] - x[k + m]).abs() < 1e-12, "sample {k}");
        }
        assert_eq!(x[0], 0.0);
    }

    #[test]
    fn back_and_forth_reaches_the_stroke_and_returns() {
        let s = FrictionSettings::default();
        let ts = 1e-3;
        let bf = back_and_forth(&s, ts);
        let max = bf.r.iter().cloned().fold(f64::MIN, f64::max);
        let min_after = bf.r[(bf.stroke_time * 1.5 / ts) as usize..]
            .iter()
            .cloned()
            .fold(f64::MAX, f64::min);
        // Travel between reversals is the stroke within the trapezoidal rule's error.
        assert!(
            ((max - min_after) - s.stroke).abs() < 1e-3 * s.stroke,
            "{max} {min_after}"
        );
        // Ends at rest: the last two samples are equal.
        let n = bf.r.len();
        assert!((bf.r[n - 1] - bf.r[n - 2]).abs() < 1e-15);
        assert_eq!(bf.reversals.len(), s.strokes - 1);
    }
}
