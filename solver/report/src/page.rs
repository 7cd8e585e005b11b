//! `report.html` of a run folder: the settings in words, a table per trial per method and the
//! figures (SVG beside the page in `figures/`, with a PNG of each), all built from the folder's
//! files. The page fits a 1280 px window: wide tables scroll inside their own box.

use std::fmt::Write as _;

use crate::figures::{method_label, reference_label};
use crate::plot::Figure;
use crate::FIGURES_DIR;
use pilc::basis::BasisSet;
use pilc::config::Method;
use pilc::design::Design;
use pilc::estimator::{BoundsSpec, EstimatorSettings};
use pilc::run_folder::{RunFolder, SignalFormat};

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

pub(crate) const STYLE: &str = "body{font-family:'DejaVu Sans',sans-serif;max-width:1560px;margin:2em auto;\
padding:0 1em;color:#222;line-height:1.4}table{border-collapse:collapse;margin:.5em 0 1.5em}\
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right;vertical-align:top}\
th{background:#f2f2f2}th[colspan]{text-align:center}td.l,th.l{text-align:left}.wide{overflow-x:auto;max-width:100%}\
pre{background:#f7f7f7;padding:.8em;white-space:pre-wrap;overflow-wrap:anywhere}\
figure{margin:2em 0}img{max-width:100%;height:auto;border:1px solid #ddd}\
.cut{background:#fde2e1;border:1px solid #d62728;padding:.8em}\
.ok{background:#e3f4e3;border:1px solid #2ca02c;padding:.8em}";

/// A number as written by hand: shortest round-trip digits (`0.015`, `1e-5`).
fn num(v: f64) -> String {
    let (plain, sci) = (format!("{v}"), format!("{v:e}"));
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

/// theta's components with their units: `J/(R K_T) = 10.9838 A s^2/m`.
fn theta_text(theta: &[f64]) -> String {
    let names = BasisSet::proposed().parameter_names();
    let units = BasisSet::proposed().parameter_units();
    theta
        .iter()
        .zip(names.iter().zip(units))
        .map(|(v, (n, u))| format!("{n} = {v:.4} {u}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The estimator in words; `set` names the components of explicit bounds (the bases list of
/// the run's P-ILC, which explicit bounds fit entry by entry).
pub fn estimator_text(e: &EstimatorSettings, set: &BasisSet) -> String {
    let mut parts = Vec::new();
    if !e.motion_rows && !e.filtered && e.bounds.is_none() {
        return "the paper's least squares, eq. (23b): every sample, unfiltered regressor, \
                no bounds"
            .into();
    }
    parts.push(if e.filtered {
        "least squares on the regressor filtered by Q, as the S-ILC update".to_string()
    } else {
        "least squares of eq. (23b)".to_string()
    });
    if e.motion_rows {
        parts.push("only the samples where the reference moves".into());
    }
    parts.push(match &e.bounds {
        None => "no bounds".into(),
        Some(BoundsSpec::Preset(p)) if p == "physical" => {
            "bounds: the components of r_ddot, r_dot, b_rf and sign_r_dot >= 0 (physical), the \
             others free"
                .into()
        }
        Some(BoundsSpec::Preset(p)) => match p.strip_prefix("nominal:") {
            Some(pct) => format!(
                "bounds: the components of r_ddot and r_dot within +-{pct} % of the nominal \
                 model's, those of b_rf and sign_r_dot >= 0, the others free"
            ),
            None => format!("bounds: {p}"),
        },
        Some(BoundsSpec::Explicit { lower, upper }) => {
            let (names, units) = (set.parameter_names(), set.parameter_units());
            let each: Vec<String> = lower
                .iter()
                .zip(upper)
                .enumerate()
                .map(|(k, (l, u))| match (names.get(k), units.get(k)) {
                    (Some(n), Some(unit)) => {
                        format!("{} <= {n} <= {} {unit}", num(*l), num(*u))
                    }
                    _ => format!("{} <= theta_{} <= {}", num(*l), k + 1, num(*u)),
                })
                .collect();
            format!("bounds: {}", each.join(", "))
        }
    });
    parts.join("; ")
}

/// The schedule in words: `trials 1-5: Ref. 1; trials 6-10: Ref. 2`.
fn schedule_text(rec: &RunFolder) -> String {
    let mut first = 1;
    let mut out = Vec::new();
    for p in rec
        .summary
        .settings
        .schedule
        .iter()
        .filter(|p| p.trials > 0)
    {
        let last = first + p.trials - 1;
        let trials = if last == first {
            format!("trial {first}")
        } else {
            format!("trials {first}-{last}")
        };
        out.push(format!("{trials}: {}", reference_label(&p.reference)));
        first = last + 1;
    }
    out.join("; ")
}

/// The plant's parameters with their units, the friction model by its name.
fn parameters_text(rec: &RunFolder) -> String {
    let units = &rec.summary.plant.units;
    rec.summary
        .plant_parameters
        .iter()
        .map(|(k, v)| {
            if k == "friction_model" {
                let name = match *v as i64 {
                    0 => "none",
                    1 => "dahl",
                    2 => "approx",
                    _ => "unknown",
                };
                format!("{k} = {name} ({v})")
            } else {
                match units.get(k) {
                    Some(u) => format!("{k} = {} {}", num(*v), unit_text(u)),
                    None => format!("{k} = {}", num(*v)),
                }
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A unit as FMI names it (`kg.m2`, `N.m.s/rad`), as people write it (`kg m²`, `N m s/rad`).
pub(crate) fn unit_text(unit: &str) -> String {
    let mut out = String::new();
    for part in unit.split('.') {
        if !out.is_empty() {
            out.push(' ');
        }
        // A trailing exponent digit of a factor (`m2`, `s-2`) as a superscript.
        let split = part.trim_end_matches(|c: char| c.is_ascii_digit() || c == '-');
        let exponent = &part[split.len()..];
        out.push_str(split);
        if !split.is_empty() && !exponent.is_empty() && !split.ends_with('/') {
            out.extend(exponent.chars().map(|c| match c {
                '-' => '\u{207b}',
                '1' => '\u{b9}',
                '2' => '\u{b2}',
                '3' => '\u{b3}',
                d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or(d),
            }));
        } else {
            out.push_str(exponent);
        }
    }
    out
}

fn settings_section(out: &mut String, rec: &RunFolder, design: &Design) {
    let s = &rec.summary.settings;
    let _ = writeln!(out, "<h2>Settings</h2><div class=wide><table>");
    let mut row = |k: &str, v: &str| {
        let _ = writeln!(
            out,
            "<tr><th class=l>{}</th><td class=l>{}</td></tr>",
            esc(k),
            esc(v)
        );
    };
    row("plant", &rec.summary.plant.description);
    if !rec.summary.plant_parameters.is_empty() {
        row("plant parameters", &parameters_text(rec));
    }
    if let Some(th) = rec.summary.theta_true {
        row("true theta", &theta_text(&th));
    }
    row(
        "convergence figure, eq. (12)",
        &format!(
            "max |Q(1 - S_n P_n L)| = {:.6} (N_Q = {}); {}",
            rec.summary.convergence.max_gain,
            rec.summary.convergence.n_q,
            if rec.summary.convergence.max_gain < 1.0 {
                "below 1: the learning converges"
            } else {
                "not below 1: convergence is not guaranteed"
            }
        ),
    );
    row(
        "trial",
        &format!(
            "{} s, Ts = {} s, N = {} samples after the first",
            s.trial_length,
            s.design.ts,
            s.n_samples()
        ),
    );
    let methods: Vec<&str> = s.methods.iter().map(|m| method_label(*m)).collect();
    row("methods", &methods.join(", "));
    row("x_mu of b_rf", &format!("{} µm", s.x_mu * 1e6));
    for &m in &s.methods {
        if let Some(set) = s.bases.of(m) {
            row(
                &format!("basis functions of {}", method_label(m)),
                &format!("Psi = [{}]", set.describe()),
            );
        }
    }
    row("schedule", &schedule_text(rec));
    // Explicit bounds fit every P-ILC list: name them by the last configured one.
    let last_list = s.methods.iter().rev().find_map(|&m| s.bases.of(m));
    let default_list = BasisSet::proposed();
    row(
        "estimator of theta (P-ILC)",
        &estimator_text(&s.estimator, last_list.unwrap_or(&default_list)),
    );
    let _ = writeln!(out, "</table></div>");
    let _ = writeln!(
        out,
        "<h3>Controller and learning filters</h3><pre>{}</pre>",
        esc(&design.describe())
    );
    let _ = writeln!(
        out,
        "<details><summary>All settings as a config file (<code>pilc run --config</code>)\
         </summary><pre>{}</pre></details>",
        esc(&s.to_toml())
    );
}

/// Names and units of the theta components a method estimates (none for S-ILC).
fn theta_columns(rec: &RunFolder, m: Method) -> Vec<(String, String)> {
    rec.summary.settings.bases.of(m).map_or(Vec::new(), |set| {
        set.parameter_names()
            .into_iter()
            .zip(set.parameter_units())
            .collect()
    })
}

fn trial_table(out: &mut String, rec: &RunFolder) {
    let methods = rec.summary.method_trials();
    let _ = writeln!(
        out,
        "<h2>Trials</h2><p>RMS and maximum of the tracking error, and theta as estimated from \
         the trial (applied in the next).</p><div class=wide><table>\
         <tr><th rowspan=2>trial</th><th rowspan=2 class=l>reference</th>"
    );
    for (m, _) in &methods {
        let _ = write!(
            out,
            "<th colspan={}>{}</th>",
            2 + theta_columns(rec, *m).len(),
            method_label(*m)
        );
    }
    let _ = write!(out, "</tr><tr>");
    for (m, _) in &methods {
        out.push_str("<th>RMS [µm]</th><th>max [µm]</th>");
        for (name, unit) in theta_columns(rec, *m) {
            let _ = write!(out, "<th>{} [{}]</th>", esc(&name), esc(&unit));
        }
    }
    let _ = writeln!(out, "</tr>");
    for j in 1..=rec.summary.trials_done() {
        let name = methods
            .iter()
            .find_map(|(_, t)| t.iter().find(|t| t.trial == j))
            .map_or(String::new(), |t| reference_label(&t.reference));
        let _ = write!(out, "<tr><td>{j}</td><td class=l>{}</td>", esc(&name));
        for (m, trials) in &methods {
            let t = trials.iter().find(|t| t.trial == j);
            match t {
                Some(t) => {
                    let _ = write!(
                        out,
                        "<td>{:.4}</td><td>{:.4}</td>",
                        t.rms_m * 1e6,
                        t.max_m * 1e6
                    );
                }
                None => out.push_str("<td>-</td><td>-</td>"),
            }
            let theta = t.and_then(|t| t.theta_next.as_deref()).unwrap_or(&[]);
            for k in 0..theta_columns(rec, *m).len() {
                match theta.get(k) {
                    Some(v) => {
                        let _ = write!(out, "<td>{v:.4}</td>");
                    }
                    None => out.push_str("<td>-</td>"),
                }
            }
        }
        let _ = writeln!(out, "</tr>");
    }
    let _ = writeln!(out, "</table></div>");
    let warnings: Vec<String> = methods
        .iter()
        .flat_map(|(m, trials)| {
            trials.iter().flat_map(move |t| {
                t.warnings
                    .iter()
                    .map(move |w| format!("trial {} {}: {w}", t.trial, method_label(*m)))
            })
        })
        .collect();
    if !warnings.is_empty() {
        let _ = writeln!(out, "<h3>Warnings</h3><ul>");
        for w in warnings {
            let _ = writeln!(out, "<li>{}</li>", esc(&w));
        }
        let _ = writeln!(out, "</ul>");
    }
}

/// The page of the run with its design; figures are referenced as `figures/<id>.svg` and `.png`.
pub fn page(rec: &RunFolder, design: &Design, figs: &[Figure]) -> String {
    let mut out = String::new();
    let title = format!("pilc report: {}", rec.summary.case);
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8>\
         <meta name=viewport content=\"width=device-width, initial-scale=1\">\
         <title>{0}</title><style>{STYLE}</style></head><body><h1>{0}</h1>",
        esc(&title)
    );
    if rec.summary.completed {
        let _ = writeln!(
            out,
            "<p class=ok>The run completed: {} trials of {} methods.</p>",
            rec.summary.trials_done(),
            rec.summary.settings.methods.len()
        );
    } else {
        let _ = writeln!(
            out,
            "<p class=cut><b>The run was cut short</b> after {} of {} trials: {}. \
             The trials below are the ones that finished.</p>",
            rec.summary.trials_done(),
            rec.summary.settings.total_trials(),
            esc(rec.summary.error.as_deref().unwrap_or("no reason recorded"))
        );
    }
    settings_section(&mut out, rec, design);
    trial_table(&mut out, rec);
    let _ = writeln!(out, "<h2>Figures</h2>");
    let signals = rec.summary.signals;
    if signals == SignalFormat::None {
        let _ = writeln!(
            out,
            "<p>The run kept no trial signals (<code>--signals none</code>), so the figures of \
             tracking error, feedforward and friction over time are left out.</p>"
        );
    }
    for f in figs {
        let id = esc(&f.id);
        let (w, h) = f.size();
        let _ = writeln!(
            out,
            "<figure id=\"{id}\"><img src=\"{FIGURES_DIR}/{id}.svg\" width={w} height={h} \
             alt=\"{}\"><figcaption><b>{}</b> {} (<a href=\"{FIGURES_DIR}/{id}.png\">PNG</a>, \
             <a href=\"{FIGURES_DIR}/{id}.svg\">SVG</a>)</figcaption></figure>",
            esc(&f.title),
            esc(&f.title),
            esc(&f.caption)
        );
    }
    let _ = writeln!(
        out,
        "<hr><p>Written by pilc {} from the summary.json{} beside this page; \
         <code>pilc report DIR</code> rebuilds it.</p></body></html>",
        env!("CARGO_PKG_VERSION"),
        match signals {
            SignalFormat::Csv => " and the per-trial CSV files",
            SignalFormat::Parquet => " and the per-trial Parquet files",
            SignalFormat::None => "",
        }
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_written_as_people_write_them() {
        assert_eq!(unit_text("kg.m2"), "kg m\u{b2}");
        assert_eq!(unit_text("N.m.s/rad"), "N m s/rad");
        assert_eq!(unit_text("N.m/A"), "N m/A");
        assert_eq!(unit_text("m.s-2"), "m s\u{207b}\u{b2}");
        assert_eq!(unit_text("Hz"), "Hz");
        assert_eq!(unit_text("1"), "1");
    }

    #[test]
    fn estimators_are_described_in_words() {
        let mut e = EstimatorSettings::default();
        assert!(estimator_text(&e, &BasisSet::proposed())
            .starts_with("the paper's least squares, eq. (23b)"));
        e.motion_rows = true;
        e.filtered = true;
        e.bounds = Some(BoundsSpec::Preset("nominal:30".into()));
        assert_eq!(
            estimator_text(&e, &BasisSet::proposed()),
            "least squares on the regressor filtered by Q, as the S-ILC update; only the \
             samples where the reference moves; bounds: the components of r_ddot and r_dot \
             within +-30 % of the nominal model's, those of b_rf and sign_r_dot >= 0, the others \
             free"
        );
        e.bounds = Some(BoundsSpec::Explicit {
            lower: vec![0.0, 0.0, 0.0],
            upper: vec![20.0, 1e6, 10.0],
        });
        let t = estimator_text(&e, &BasisSet::proposed());
        assert!(t.ends_with("0 <= T_c/K_T <= 10 A"), "{t}");
        assert!(t.contains("0 <= D/(R K_T) <= 1e6 A s/m"), "{t}");
        assert!(!t.contains('{') && !t.contains('"'), "no JSON: {t}");
    }

    #[test]
    fn numbers_are_written_short() {
        assert_eq!(num(0.015), "0.015");
        assert_eq!(num(5e-6), "5e-6");
        assert_eq!(num(1e6), "1e6");
        assert_eq!(num(3.2), "3.2");
    }
}
