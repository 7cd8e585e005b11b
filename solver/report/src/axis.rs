//! Axes of a chart: ranges fitted to the data, tick positions at 1, 2, 5 x 10^k steps (linear) or
//! at 1, 2, 5 x 10^k and decades (log), and tick labels. Written here because plotters' own log
//! axis leaves ranges shorter than about a decade unlabelled and its linear axis can put ticks
//! at half trials or label one axis with different numbers of decimals.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// The range of the finite (and, on a log axis, positive) values, widened by `pad` of its span
/// on each side (a log axis: by that share of its decades). None when there is no such value.
pub fn fit(values: impl Iterator<Item = f64>, log: bool, pad: f64) -> Option<Range<f64>> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    Some(if log {
        // At least a factor 2 so that a flat curve still gets ticks.
        let (lo, hi) = if hi / lo < 2.0 {
            let m = (hi * lo).sqrt();
            (m / 2f64.sqrt(), m * 2f64.sqrt())
        } else {
            (lo, hi)
        };
        let k = (hi / lo).powf(pad);
        lo / k..hi * k
    } else {
        if hi > lo {
            let span = hi - lo;
            lo - pad * span..hi + pad * span
        } else {
            // A constant: 5 % of its size either side (or +-1 about zero).
            let half = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
            lo - half..hi + half
        }
    })
}

/// The tick step of a linear axis: the smallest 1, 2 or 5 x 10^k (at least 1 on an integer axis)
/// that puts at most `max` ticks in `r`.
pub fn linear_step(r: &Range<f64>, max: usize, integer: bool) -> f64 {
    let span = (r.end - r.start).abs().max(f64::MIN_POSITIVE);
    let raw = span / max.max(2) as f64;
    let mut k = 10f64.powf(raw.log10().floor());
    loop {
        for m in [1.0, 2.0, 5.0] {
            let step = m * k;
            if (!integer || step >= 1.0) && linear_ticks(r, step).len() <= max.max(2) {
                return step;
            }
        }
        k *= 10.0;
    }
}

/// Ticks of a linear axis: multiples of `step` inside `r`, zero exactly zero.
pub fn linear_ticks(r: &Range<f64>, step: f64) -> Vec<f64> {
    let first = (r.start / step).ceil() as i64;
    let last = (r.end / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label with the decimals the step needs: `0.5, 1.0, 1.5` for a step of 0.5. Negative
/// numbers get a true minus sign.
pub fn linear_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 9.0) as usize;
    let s = format!(
        "{:.*}",
        decimals,
        if v.abs() < step * 1e-6 { 0.0 } else { v }
    );
    s.replace('-', "\u{2212}")
}

/// A linear axis with [`linear_step`] ticks.
#[derive(Clone)]
pub struct Linear {
    /// The values the axis spans.
    pub range: Range<f64>,
    /// Ticks at whole numbers only.
    pub integer: bool,
}

impl Ranged for Linear {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let f = (v - self.range.start) / (self.range.end - self.range.start);
        limit.0 + (f * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            return Vec::new(); // grid lines at the labelled ticks only
        }
        let step = linear_step(&self.range, hint.max_num_points(), self.integer);
        linear_ticks(&self.range, step)
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

/// A logarithmic axis over a positive range, labelled as densely as fits: at 1, 1.5, 2, 3, 5,
/// 7 x 10^k on a short range, 1, 2, 3, 5 or 1, 2, 5 x 10^k on longer ones, at decades or every
/// few decades on the longest, with light lines at 1..9 x 10^k.
#[derive(Clone)]
pub struct Log(pub Range<f64>);

impl Log {
    /// Candidates `m x 10^k` inside the range.
    fn ticks(&self, mantissas: &[f64], decade_step: i32) -> Vec<f64> {
        let (lo, hi) = (self.0.start, self.0.end);
        let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let mut out = Vec::new();
        for k in (k0..=k1).filter(|k| k.rem_euclid(decade_step) == 0) {
            for m in mantissas {
                // Divided for negative k: 0.3 is 3 / 10, where 3 * 0.1 is 0.30000000000000004.
                let v = if k < 0 {
                    m / 10f64.powi(-k)
                } else {
                    m * 10f64.powi(k)
                };
                if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                    out.push(v);
                }
            }
        }
        out
    }

    /// The labelled ticks for at most `max` labels (and never more than [`Log::MAX_LABELS`]): the
    /// densest set of mantissas that fits, so that a value can be read off between two labels.
    pub fn labelled(&self, max: usize) -> Vec<f64> {
        let max = max.clamp(2, Self::MAX_LABELS);
        let sets: [(&[f64], i32); 6] = [
            (&[1.0, 1.5, 2.0, 3.0, 5.0, 7.0], 1),
            (&[1.0, 2.0, 3.0, 5.0], 1),
            (&[1.0, 2.0, 5.0], 1),
            (&[1.0, 3.0], 1),
            (&[1.0], 1),
            (&[1.0], 2),
        ];
        for (m, step) in sets {
            let t = self.ticks(m, step);
            if t.len() >= 2 && t.len() <= max {
                return t;
            }
        }
        self.ticks(&[1.0], 3)
    }

    /// More labels than this crowd an axis whatever its length.
    pub const MAX_LABELS: usize = 10;
}

impl Ranged for Log {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = (self.0.start.log10(), self.0.end.log10());
        let f = (v.max(f64::MIN_POSITIVE).log10() - a) / (b - a);
        limit.0 + (f * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            let all = self.ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1);
            return if all.len() <= hint.max_num_points() {
                all
            } else {
                self.ticks(&[1.0], 1)
            };
        }
        self.labelled(hint.max_num_points())
    }

    fn range(&self) -> Range<f64> {
        self.0.clone()
    }
}

const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

/// A log-axis label: a plain decimal between 1e-3 and 1e4 (`0.2`, `0.15`, `50`), else `10⁻⁸`
/// for a decade and `2×10⁻⁸` otherwise.
pub fn log_label(v: f64) -> String {
    let k = v.log10().floor() as i32;
    let m = (v / 10f64.powi(k) * 1e6).round() / 1e6;
    if (-3..4).contains(&k) {
        // One more decimal for a mantissa such as 1.5.
        let fraction_digits = i32::from(m.fract() != 0.0);
        let decimals = (fraction_digits - k).max(0) as usize;
        return format!("{v:.decimals$}");
    }
    let exp: String = k
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => SUPERSCRIPT[d.to_digit(10).unwrap_or(0) as usize],
        })
        .collect();
    if (m - 1.0).abs() < 1e-9 {
        format!("10{exp}")
    } else {
        format!("{m}×10{exp}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_ranges_hug_the_data() {
        let r = fit([1.0, f64::NAN, 3.0].into_iter(), false, 0.05).unwrap();
        assert!((r.start - 0.9).abs() < 1e-12 && (r.end - 3.1).abs() < 1e-12);
        let r = fit([-1.0, 0.0, 1e-3, 10.0].into_iter(), true, 0.0).unwrap();
        assert_eq!(r, 1e-3..10.0);
        assert!(fit(std::iter::empty(), true, 0.0).is_none());
        let r = fit([5.0, 5.0].into_iter(), false, 0.0).unwrap();
        assert!(r.start < 5.0 && r.end > 5.0, "a flat line gets a span");
    }

    #[test]
    fn linear_ticks_are_round_and_labelled_alike() {
        let r = 0.0..3.0;
        let step = linear_step(&r, 8, false);
        assert_eq!(step, 0.5);
        assert_eq!(
            linear_ticks(&r, step),
            vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
        );
        assert_eq!(linear_label(1.0, step), "1.0");
        assert_eq!(linear_label(-0.5, step), "\u{2212}0.5");
        assert_eq!(linear_label(-1e-17, step), "0.0");
        // Trials: whole numbers only.
        let r = 0.5..3.5;
        assert_eq!(linear_step(&r, 12, true), 1.0);
        assert_eq!(linear_ticks(&r, 1.0), vec![1.0, 2.0, 3.0]);
        assert_eq!(linear_label(20.0, 10.0), "20");
    }

    #[test]
    fn log_ticks_label_short_and_long_ranges() {
        let axis = Log(0.2..4.4);
        assert_eq!(
            axis.labelled(10),
            vec![0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0]
        );
        assert_eq!(axis.labelled(6), vec![0.2, 0.3, 0.5, 1.0, 2.0, 3.0]);
        assert_eq!(axis.labelled(4), vec![0.2, 0.5, 1.0, 2.0]);
        // The RMS axis of Case 1 (0.14 um to 3.8 um): a value reads off between close labels.
        let rms = Log(0.14..3.8);
        assert_eq!(
            rms.labelled(10),
            vec![0.15, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0]
        );
        assert_eq!(rms.labelled(8), vec![0.2, 0.3, 0.5, 1.0, 2.0, 3.0]);
        assert_eq!(log_label(0.15), "0.15");
        assert_eq!(log_label(1.5), "1.5");
        assert_eq!(log_label(15.0), "15");
        assert_eq!(log_label(1.5e-6), "1.5×10⁻⁶");
        let wide = Log(1e-9..2.0);
        let t = wide.labelled(12);
        assert!(
            t.len() <= 12 && t.contains(&1.0) && t.contains(&1e-8),
            "{t:?}"
        );
        assert_eq!(axis.map(&0.2, (0, 100)), 0);
        assert_eq!(axis.map(&4.4, (0, 100)), 100);
        assert_eq!(log_label(0.2), "0.2");
        assert_eq!(log_label(50.0), "50");
        assert_eq!(log_label(1e-8), "10⁻⁸");
        assert_eq!(log_label(2e5), "2×10⁵");
    }
}
