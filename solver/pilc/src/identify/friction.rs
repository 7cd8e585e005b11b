//! Rolling friction from the ultra-low-speed back-and-forth test (Fig. 5): the current needed
//! with the fitted rigid model removed, `T_f/K_T ~ i - m x_ddot - c x_dot` \[A\], against
//! position; the Coulomb level `T_c/K_T` from the second half of each stroke, and the width of
//! region 1 as the travel from a reversal to 95 % of the Coulomb level.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::excitation::{stroke_sign, BackAndForth};
use crate::config::FrictionSettings;

/// Share of the Coulomb level that ends region 1 (docs/protocol.md: the Dahl truth reaches
/// 95 % of T_c after x_region).
pub const REGION_END: f64 = 0.95;

/// A reversal of the measured motion and the region-1 width after it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Reversal {
    /// Sample of the position's extremum.
    pub sample: usize,
    /// Its time \[s\].
    pub t_s: f64,
    /// Position there \[m\].
    pub x_m: f64,
    /// Direction of the motion after it: +1 or -1.
    pub direction: f64,
    /// Travel from the reversal to 95 % of the Coulomb level \[m\].
    pub width_m: f64,
}

/// The friction level of one stroke.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StrokeLevel {
    /// +1 forward, -1 back.
    pub direction: f64,
    /// Mean of the friction estimate over the second half of the stroke \[A\].
    pub level_a: f64,
    /// Samples averaged.
    pub samples: usize,
}

/// What the test gives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FrictionAnalysis {
    /// T_c/K_T \[A\]: half the difference of the forward and backward levels.
    pub coulomb_a: f64,
    /// Its standard error over the strokes \[A\].
    pub coulomb_std_a: f64,
    /// Mean of the two levels \[A\] (a load or an offset of the current; 0 for a level axis).
    pub offset_a: f64,
    /// Width of region 1 \[m\]: the mean over the reversals.
    pub x_region_m: f64,
    /// Its standard error over the reversals \[m\].
    pub x_region_std_m: f64,
    /// Each reversal, in time order.
    pub reversals: Vec<Reversal>,
    /// Each stroke's level, in time order.
    pub strokes: Vec<StrokeLevel>,
    /// The friction estimate per sample \[A\] (NaN at the first and last sample).
    #[serde(skip)]
    pub friction_a: Vec<f64>,
    /// What the user should know about the analysis.
    pub warnings: Vec<String>,
}

/// Why the friction test gives no Coulomb level or no region 1.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrictionError {
    /// The record ends before the test's last reversal.
    #[error("the record ends at t = {end:.3} s, before the test's last reversal at {t:.3} s")]
    Short {
        /// End of the record \[s\].
        end: f64,
        /// The last reversal \[s\].
        t: f64,
    },
    /// A stroke without a sample at constant speed in its second half.
    #[error("stroke {stroke} has no sample in its second half at constant speed")]
    NoPlateau {
        /// The stroke (0-based).
        stroke: usize,
    },
    /// The two levels do not differ: no Coulomb friction.
    #[error(
        "the forward and backward friction levels ({forward:.4e} A, {backward:.4e} A) do not \
         differ: no Coulomb friction to identify"
    )]
    NoCoulomb {
        /// Forward level \[A\].
        forward: f64,
        /// Backward level \[A\].
        backward: f64,
    },
    /// Region 1 does not end within the first half of a stroke.
    #[error(
        "after the reversal at t = {t:.3} s the friction does not reach 95 % of the Coulomb \
         level within the first half of the stroke: raise identify.friction.stroke"
    )]
    RegionTooWide {
        /// The reversal \[s\].
        t: f64,
    },
}

fn mean_std_error(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// The friction estimate `(i[k-1] + i[k])/2 - m a[k] - c v[k]` with central differences of x:
/// under a zero-order hold, the centred second difference of x answers the mean of the two
/// currents around sample k.
pub fn friction_estimate(x: &[f64], i: &[f64], ts: f64, m: f64, c: f64) -> Vec<f64> {
    let n = x.len().min(i.len());
    let mut d = vec![f64::NAN; n];
    for k in 1..n.saturating_sub(1) {
        let v = (x[k + 1] - x[k - 1]) / (2.0 * ts);
        let a = (x[k + 1] - 2.0 * x[k] + x[k - 1]) / (ts * ts);
        d[k] = 0.5 * (i[k - 1] + i[k]) - m * a - c * v;
    }
    d
}

/// Analyses the record `x`, `i` (sampled at `ts`) of the reference `test` with settings `s`,
/// using the fitted rigid model `m`, `c`.
pub fn analyse(
    x: &[f64],
    i: &[f64],
    ts: f64,
    m: f64,
    c: f64,
    test: &BackAndForth,
    s: &FrictionSettings,
) -> Result<FrictionAnalysis, FrictionError> {
    let n = x.len().min(i.len());
    let end_t = n.saturating_sub(1) as f64 * ts;
    let finish = s.strokes as f64 * test.stroke_time;
    if end_t < finish {
        return Err(FrictionError::Short {
            end: end_t,
            t: finish,
        });
    }
    let d = friction_estimate(x, i, ts, m, c);
    let sample = |t: f64| ((t / ts).round() as usize).min(n - 1);
    let direction = stroke_sign;
    // Reversals: the extremum of x within half a stroke of each reference reversal.
    let half = 0.5 * test.stroke_time;
    let mut reversal_samples = Vec::new();
    for (j, &t) in test.reversals.iter().enumerate() {
        let window = sample(t - half)..=sample(t + half);
        let before = direction(j);
        let k = window
            .max_by(|&a, &b| (before * x[a]).total_cmp(&(before * x[b])))
            .expect("a non-empty window");
        reversal_samples.push(k);
    }
    let mut warnings = Vec::new();
    // Levels over the second half of each stroke, at constant speed.
    let mut strokes = Vec::new();
    for j in 0..s.strokes {
        let dir = direction(j);
        let (k0, x0) = if j == 0 {
            (0, x[0])
        } else {
            let k = reversal_samples[j - 1];
            (k, x[k])
        };
        let t_end = (j + 1) as f64 * test.stroke_time - 0.5 * s.turn_time;
        let k_end = sample(t_end).min(reversal_samples.get(j).copied().unwrap_or(n - 1));
        let plateau: Vec<f64> = (k0 + 1..k_end)
            .filter(|&k| dir * (x[k] - x0) >= 0.5 * s.stroke && d[k].is_finite())
            .map(|k| d[k])
            .collect();
        if plateau.is_empty() {
            return Err(FrictionError::NoPlateau { stroke: j + 1 });
        }
        // Motion against the stroke between its turnarounds mixes friction branches.
        let t_start = j as f64 * test.stroke_time + 0.5 * s.turn_time;
        let backwards = (sample(t_start)..k_end)
            .filter(|&k| dir * (x[k + 1] - x[k]) < 0.0)
            .count();
        if backwards > 0 {
            warnings.push(format!(
                "stroke {} moves against its direction in {backwards} samples between its \
                 turnarounds (stick-slip?): its friction curve mixes branches",
                j + 1
            ));
        }
        let (level, _) = mean_std_error(&plateau);
        strokes.push(StrokeLevel {
            direction: dir,
            level_a: level,
            samples: plateau.len(),
        });
    }
    let level_of = |dir: f64| {
        let v: Vec<f64> = strokes
            .iter()
            .filter(|l| l.direction == dir)
            .map(|l| l.level_a)
            .collect();
        mean_std_error(&v).0
    };
    let (forward, backward) = (level_of(1.0), level_of(-1.0));
    let coulomb = 0.5 * (forward - backward);
    let offset = 0.5 * (forward + backward);
    if coulomb.is_nan() || coulomb <= 0.0 {
        return Err(FrictionError::NoCoulomb { forward, backward });
    }
    let per_stroke: Vec<f64> = strokes
        .iter()
        .map(|l| l.direction * (l.level_a - offset))
        .collect();
    let (_, coulomb_std) = mean_std_error(&per_stroke);
    // Region 1 after each reversal.
    let mut reversals = Vec::new();
    for (j, &k_rev) in reversal_samples.iter().enumerate() {
        let dir = direction(j + 1);
        let x_rev = x[k_rev];
        let threshold = offset + dir * REGION_END * coulomb;
        let t_rev = k_rev as f64 * ts;
        let limit = k_rev + ((0.5 * s.stroke / s.speed) / ts) as usize;
        let mut width = None;
        for k in k_rev.max(1) + 1..limit.min(n - 1) {
            if dir * (d[k] - threshold) >= 0.0 {
                let (t0, t1) = (dir * (x[k - 1] - x_rev), dir * (x[k] - x_rev));
                let (d0, d1) = (dir * (d[k - 1] - threshold), dir * (d[k] - threshold));
                let w = if d1 != d0 {
                    t0 + (t1 - t0) * (-d0) / (d1 - d0)
                } else {
                    t1
                };
                width = Some(w.max(0.0));
                break;
            }
        }
        let width = width.ok_or(FrictionError::RegionTooWide { t: t_rev })?;
        reversals.push(Reversal {
            sample: k_rev,
            t_s: t_rev,
            x_m: x_rev,
            direction: dir,
            width_m: width,
        });
    }
    let widths: Vec<f64> = reversals.iter().map(|r| r.width_m).collect();
    let (x_region, x_region_std) = mean_std_error(&widths);
    if x_region > 0.25 * s.stroke {
        warnings.push(format!(
            "region 1 ({:.3e} m) is more than a quarter of the stroke ({:.3e} m): the Coulomb \
             level may include part of it; raise identify.friction.stroke",
            x_region, s.stroke
        ));
    }
    Ok(FrictionAnalysis {
        coulomb_a: coulomb,
        coulomb_std_a: coulomb_std,
        offset_a: offset,
        x_region_m: x_region,
        x_region_std_m: x_region_std,
        reversals,
        strokes,
        friction_a: d,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::excitation::back_and_forth;

    /// A synthetic record: the reference itself as the position, and a current of exactly the
    /// rigid model plus a Dahl-like friction of width 10 um. The analysis must give the
    /// Coulomb level and the width back (to the sampling of the travel, 10 nm per sample
    /// at 10 um/s, well under 1 %).
    #[test]
    fn recovers_level_and_width_of_a_known_friction() {
        let s = FrictionSettings::default();
        let ts = 1e-3;
        let test = back_and_forth(&s, ts);
        let x = test.r.clone();
        let (m, c, tc, width, offset) = (11.0, 73.0, 4.5, 10e-6, 0.2);
        let k = (40f64).ln() / width;
        let mut i = vec![0.0; x.len()];
        let (mut branch_x, mut branch_f, mut dir) = (0.0, 0.0, 1.0);
        for n in 1..x.len() {
            let dx = x[n] - x[n - 1];
            if dx * dir < 0.0 {
                dir = -dir;
                branch_x = x[n - 1];
                branch_f = i[n - 1] - offset;
            }
            let f = dir * tc + (branch_f - dir * tc) * (-k * (x[n] - branch_x).abs()).exp();
            i[n] = f + offset;
        }
        // Add the rigid model's current so that analysis has to remove it.
        let d0 = friction_estimate(&x, &vec![0.0; x.len()], ts, m, c);
        let i: Vec<f64> = i
            .iter()
            .zip(&d0)
            .map(|(a, b)| if b.is_finite() { a - b } else { *a })
            .collect();
        let a = analyse(&x, &i, ts, m, c, &test, &s).unwrap();
        assert!((a.coulomb_a - tc).abs() < 1e-6 * tc, "{}", a.coulomb_a);
        assert!((a.offset_a - offset).abs() < 1e-6, "{}", a.offset_a);
        assert_eq!(a.reversals.len(), s.strokes - 1);
        for r in &a.reversals {
            assert!((r.width_m - width).abs() < 0.01 * width, "{r:?}");
        }
    }
}
