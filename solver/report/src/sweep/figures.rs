//! The figures of a sweep: the RMS error against each varied setting, and heat maps over two.

use std::collections::{BTreeMap, BTreeSet};

use pilc::config::Method;

use super::table::{median, ordered, SweepTable};
use crate::axis;
use crate::figures::{method_colour, method_label, method_marker};
use crate::plot::{Axis, Colour, Figure, HeatMap, Palette, Panel, Series};

/// One panel of an RMS figure, and one heat map.
const PANEL: (u32, u32) = (520, 430);
const HEAT_PANEL: (u32, u32) = (520, 480);
const GREY: Colour = Colour(110, 110, 110);

/// A setting's axis: its values times a power of 1000 that brings them between 1e-3 and 1e4,
/// labelled with the setting's unit (`x_region [µm]`, `T_c [N m]`, `J [×10⁻³ kg m²]`), on a log
/// scale when they span a factor 30 or more or are evenly spaced in their logarithm (and not
/// linearly).
struct SettingAxis {
    label: String,
    factor: f64,
    log: bool,
}

impl SettingAxis {
    fn of(name: &str, levels: &[f64], unit: Option<&str>) -> Self {
        let big = levels.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let k = if big > 0.0 && !(1e-3..1e4).contains(&big) {
            3 * (big.log10() / 3.0).floor() as i32
        } else {
            0
        };
        let unit = unit.map(crate::page::unit_text);
        let prefixed = unit.as_deref().and_then(|u| prefixed_unit(k, u));
        let label = match (k, unit, prefixed) {
            (_, _, Some(p)) => format!("{name} [{p}]"),
            (0, Some(u), None) => format!("{name} [{u}]"),
            (0, None, None) => name.to_string(),
            (k, Some(u), None) => format!("{name} [×{} {u}]", axis::log_label(10f64.powi(k))),
            (k, None, None) => format!("{name} [×{}]", axis::log_label(10f64.powi(k))),
        };
        let positive = levels.first().is_some_and(|&lo| lo > 0.0);
        let logs: Vec<f64> = levels.iter().map(|v| v.log10()).collect();
        let wide = positive && levels[levels.len() - 1] / levels[0] >= 30.0;
        let log = positive && (wide || (even(&logs) && !even(levels)));
        Self {
            label,
            factor: 10f64.powi(-k),
            log,
        }
    }

    fn axis(&self) -> Axis {
        let a = Axis::new(self.label.clone());
        if self.log {
            a.log()
        } else {
            a
        }
    }

    /// The axis of a heat map over `levels`: one equally wide cell per level, its tick at the
    /// cell's centre labelled with the level.
    fn cells(&self, levels: &[f64]) -> Axis {
        let labels = levels
            .iter()
            .map(|v| level_label(v * self.factor))
            .collect();
        Axis::categories(self.label.clone(), labels)
    }
}

/// `unit` scaled by 10^k with an SI prefix, for a unit that is one symbol (`m`, `s`, `A`,
/// `Hz`): `µm` for k = -6.
fn prefixed_unit(k: i32, unit: &str) -> Option<String> {
    if !matches!(unit, "m" | "s" | "A" | "Hz") {
        return None;
    }
    let prefix = match k {
        -9 => "n",
        -6 => "\u{b5}",
        -3 => "m",
        3 => "k",
        6 => "M",
        _ => return None,
    };
    Some(format!("{prefix}{unit}"))
}

/// The axis of the `k`-th varied setting of `t` over `levels`.
fn setting_axis(t: &SweepTable, k: usize, levels: &[f64]) -> SettingAxis {
    let name = &t.record.varied[k];
    SettingAxis::of(name, levels, t.record.units.get(name).map(String::as_str))
}

/// A grid value as its tick shows it: at most six significant digits, without trailing zeros
/// (`1.6`, `20`, `0.0015`).
fn level_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (5 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    s.replace('-', "\u{2212}")
}

/// Whether at least three values are evenly spaced (within 1 % of their mean step).
fn even(v: &[f64]) -> bool {
    let steps: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = steps.iter().sum::<f64>() / steps.len().max(1) as f64;
    steps.len() >= 2 && steps.iter().all(|d| (d - mean).abs() <= 0.01 * mean.abs())
}

/// A file stem from a setting's name.
fn stem(name: &str) -> String {
    let keep = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.';
    name.chars()
        .map(|c| if keep(c) { c } else { '_' })
        .collect()
}

/// How the RMS against one setting is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Shape {
    /// The only varied setting: one curve per method.
    Curve,
    /// On a grid of several settings: the median over the others, and their worst dashed.
    MedianWorst,
    /// Every run its own value (random samples): a scatter.
    Scatter,
}

/// The RMS error after each reported trial against varied setting `k`, per method.
fn rms_figure(t: &SweepTable, k: usize, id: String) -> Figure {
    let name = &t.record.varied[k];
    let levels = t.levels(k);
    let ax = setting_axis(t, k, &levels);
    let runs: BTreeSet<usize> = t.rows.iter().map(|r| r.run).collect();
    let shape = if t.record.varied.len() == 1 {
        Shape::Curve
    } else if levels.len() < runs.len() {
        Shape::MedianWorst
    } else {
        Shape::Scatter
    };
    let panels = t
        .record
        .report_trials
        .iter()
        .enumerate()
        .map(|(ti, j)| {
            let mut series = Vec::new();
            for &m in &t.record.methods {
                let pts = t.per_run(m, |r| r.rms[ti]);
                let (c, mk) = (method_colour(m), method_marker(m));
                let at = |v: &[f64]| v[k] * ax.factor;
                match shape {
                    Shape::Curve | Shape::Scatter => {
                        let mut p: Vec<(f64, f64)> =
                            pts.iter().map(|(v, y)| (at(v), y * 1e6)).collect();
                        p.sort_by(|a, b| a.0.total_cmp(&b.0));
                        let s = Series::line(method_label(m), c, p);
                        series.push(if shape == Shape::Curve {
                            s.with_marker(mk)
                        } else {
                            s.scatter(mk)
                        });
                    }
                    Shape::MedianWorst => {
                        let mut by: BTreeMap<u64, (f64, Vec<f64>)> = BTreeMap::new();
                        for (v, y) in &pts {
                            let e = by.entry(ordered(v[k])).or_insert((at(v), Vec::new()));
                            e.1.push(y * 1e6);
                        }
                        let mut med = Vec::new();
                        let mut worst = Vec::new();
                        for (x, ys) in by.into_values() {
                            worst.push((x, ys.iter().copied().fold(f64::MIN, f64::max)));
                            med.push((x, median(ys).unwrap_or(f64::NAN)));
                        }
                        med.sort_by(|a, b| a.0.total_cmp(&b.0));
                        worst.sort_by(|a, b| a.0.total_cmp(&b.0));
                        series.push(Series::line(method_label(m), c, med).with_marker(mk));
                        series.push(Series::line("", c, worst).dashed());
                    }
                }
            }
            if shape == Shape::MedianWorst {
                let key = "dashed: the worst over the other settings";
                series.push(Series::line(key, GREY, Vec::new()).dashed());
            }
            Panel {
                title: format!("after trial {j}"),
                x: ax.axis(),
                y: Axis::new("RMS error [µm]").log(),
                series,
                ..Panel::default()
            }
        })
        .collect::<Vec<_>>();
    let others: Vec<&str> = (t.record.varied.iter().enumerate())
        .filter(|(i, _)| *i != k)
        .map(|(_, n)| n.as_str())
        .collect();
    let caption = match shape {
        Shape::Curve => format!("RMS tracking error of each run against {name}, log scale."),
        Shape::MedianWorst => format!(
            "RMS tracking error against {name}, log scale: the solid line is the median over \
             the runs that share a value of {name}, whatever the other varied setting{} ({}), \
             the dashed line the worst of them.",
            if others.len() == 1 { "" } else { "s" },
            others.join(", ")
        ),
        Shape::Scatter => format!(
            "RMS tracking error of every run against {name}, log scale (the other settings \
             vary too: each point is one run)."
        ),
    };
    Figure {
        id,
        title: format!("RMS error against {name}"),
        caption: format!(
            "{caption} Runs that failed have no point. {}",
            trials_note(&t.record.report_trials)
        ),
        columns: panels.len().min(3),
        panels,
        panel_size: PANEL,
    }
}

fn trials_note(trials: &[usize]) -> String {
    format!(
        "Reported trials: {} (by default the last trial before the first reference change, \
         the first after it, and the last).",
        trials
            .iter()
            .map(|j| j.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The heat maps over the first two varied settings, when the runs form a grid over them (more
/// than half of its cells have a run): Prop. P-ILC's RMS after the last reported trial and its
/// ratio to S-ILC's and Conv. P-ILC's; without Prop. P-ILC, each method's RMS.
fn heat_figure(t: &SweepTable) -> Option<Figure> {
    if t.record.varied.len() < 2 {
        return None;
    }
    let (xs, ys) = (t.levels(0), t.levels(1));
    let pairs: BTreeSet<(u64, u64)> = t
        .rows
        .iter()
        .map(|r| (ordered(r.values[0]), ordered(r.values[1])))
        .collect();
    if 2 * pairs.len() <= xs.len() * ys.len() {
        return None;
    }
    let (ax, ay) = (setting_axis(t, 0, &xs), setting_axis(t, 1, &ys));
    let trials = &t.record.report_trials;
    let (last, after) = (trials.len() - 1, 1.min(trials.len() - 1));
    let grid = |pts: Vec<(&[f64], f64)>, scale: f64, palette: Palette| {
        let mut cells: BTreeMap<(u64, u64), Vec<f64>> = BTreeMap::new();
        for (v, y) in pts {
            let key = (ordered(v[0]), ordered(v[1]));
            cells.entry(key).or_default().push(y * scale);
        }
        let values = ys
            .iter()
            .map(|&y| {
                let row = xs.iter().map(|&x| cells.get(&(ordered(x), ordered(y))));
                row.map(|c| c.and_then(|c| median(c.clone()))).collect()
            })
            .collect();
        HeatMap {
            xs: xs.iter().map(|x| x * ax.factor).collect(),
            ys: ys.iter().map(|y| y * ay.factor).collect(),
            values,
            palette,
            log: true,
            annotate: true,
        }
    };
    let panel = |title: String, label: &str, map: HeatMap| Panel {
        title,
        x: ax.cells(&xs),
        y: ay.cells(&ys),
        series: vec![Series::heat_map(label, map)],
        ..Panel::default()
    };
    let has = |m| t.record.methods.contains(&m);
    let (prop, silc, conv) = (Method::PropPilc, Method::SIlc, Method::ConvPilc);
    let ratio = Palette::Diverging { centre: 1.0 };
    let mut panels = Vec::new();
    let mut what = Vec::new();
    if has(prop) {
        let j = trials[last];
        panels.push(panel(
            format!("Prop. P-ILC RMS after trial {j}"),
            "RMS [µm]",
            grid(t.per_run(prop, |r| r.rms[last]), 1e6, Palette::Sequential),
        ));
        what.push(format!("Prop. P-ILC's RMS error after trial {j}"));
        for (other, ti) in [(silc, after), (conv, last)] {
            if has(other) {
                let j = trials[ti];
                let name = method_label(other);
                panels.push(panel(
                    format!("Prop. P-ILC / {name} RMS after trial {j}"),
                    "ratio",
                    grid(t.ratio(prop, other, ti), 1.0, ratio),
                ));
                what.push(format!("its ratio to {name}'s RMS after trial {j}"));
            }
        }
    } else {
        for &m in &t.record.methods {
            let j = trials[last];
            panels.push(panel(
                format!("{} RMS after trial {j}", method_label(m)),
                "RMS [µm]",
                grid(t.per_run(m, |r| r.rms[last]), 1e6, Palette::Sequential),
            ));
            what.push(format!("{}'s RMS error after trial {j}", method_label(m)));
        }
    }
    let more = t.record.varied.len() > 2;
    Some(Figure {
        id: "heatmap".into(),
        title: format!(
            "RMS error over {} and {}",
            t.record.varied[0], t.record.varied[1]
        ),
        caption: format!(
            "{}, over the grid of {} and {}{}, each cell's value printed in it; log colour \
             scales, a ratio below 1 (blue) where Prop. P-ILC is better. Grey: no finished run. \
             {}",
            join_and(&what),
            t.record.varied[0],
            t.record.varied[1],
            if more {
                " (the median over the other varied settings)"
            } else {
                ""
            },
            trials_note(trials)
        ),
        columns: panels.len().min(3),
        panels,
        panel_size: HEAT_PANEL,
    })
}

/// `a`, `a and b`, `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// Every figure of the page, in its order: the heat maps, then the RMS against each setting
/// that takes more than one value.
pub fn sweep_figures(t: &SweepTable) -> Vec<Figure> {
    let mut figs: Vec<Figure> = heat_figure(t).into_iter().collect();
    let mut ids = BTreeSet::new();
    for k in 0..t.record.varied.len() {
        if t.levels(k).len() < 2 || t.record.report_trials.is_empty() {
            continue;
        }
        let mut id = format!("rms-{}", stem(&t.record.varied[k]));
        if !ids.insert(id.clone()) {
            id = format!("{id}-{k}");
        }
        figs.push(rms_figure(t, k, id));
    }
    figs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_values_are_labelled_short() {
        assert_eq!(level_label(1.6), "1.6");
        assert_eq!(level_label(6e-6 * 1e6), "6");
        assert_eq!(level_label(20.0), "20");
        assert_eq!(level_label(0.0015), "0.0015");
        assert_eq!(level_label(-2.5), "\u{2212}2.5");
        let ax = SettingAxis::of("x_region", &[5e-6, 1e-5], Some("m"));
        let cells = ax.cells(&[5e-6, 1e-5]);
        assert_eq!(
            cells.categories,
            Some(vec!["5".to_string(), "10".to_string()])
        );
    }

    #[test]
    fn setting_axes_name_their_units() {
        let label = |name, levels: &[f64], unit| SettingAxis::of(name, levels, unit).label;
        assert_eq!(
            label("x_region", &[5e-6, 2e-5], Some("m")),
            "x_region [\u{b5}m]"
        );
        assert_eq!(label("T_c", &[1.6, 6.4], Some("N.m")), "T_c [N m]");
        assert_eq!(
            label("nominal.J", &[1e-4, 3e-4], Some("kg.m2")),
            "nominal.J [\u{d7}10\u{207b}\u{2076} kg m\u{b2}]"
        );
        assert_eq!(label("design.n_q", &[4.0, 8.0], None), "design.n_q");
        assert_eq!(
            label("q", &[5e-6, 2e-5], None),
            "q [\u{d7}10\u{207b}\u{2076}]"
        );
    }
}
