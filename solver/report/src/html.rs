//! `report.html` of a run folder: the settings, a table per trial per method and the figures
//! (SVG beside the page in `figures/`, with a PNG of each), all built from the folder's files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::figures::{figures, method_label};
use crate::plot::{render_png, render_svg, Figure};
use crate::ReportError;
use pilc::design::Design;
use pilc::run_folder::write_atomic;
use pilc::run_folder::RunFolder;

/// Folder of the figures, relative to the run folder.
pub const FIGURES_DIR: &str = "figures";

/// What [`write_report`] wrote.
#[derive(Debug)]
pub struct ReportFiles {
    pub html: PathBuf,
    /// Every SVG and PNG file, in the order of the page.
    pub images: Vec<PathBuf>,
    pub seconds: f64,
}

/// Renders every figure of the run in `dir` and writes `dir/report.html` (last, so a page never
/// points to a figure that is not there yet).
pub fn write_report(dir: &Path) -> Result<ReportFiles, ReportError> {
    let start = Instant::now();
    let rec = RunFolder::open(dir)?;
    let figs = figures(&rec)?;
    let fig_dir = dir.join(FIGURES_DIR);
    let mut images = Vec::new();
    let write = |path: &Path, bytes: &[u8]| {
        write_atomic(path, bytes).map_err(|source| ReportError::Write {
            path: path.to_path_buf(),
            source,
        })
    };
    for fig in &figs {
        let svg_path = fig_dir.join(format!("{}.svg", fig.id));
        let png_path = fig_dir.join(format!("{}.png", fig.id));
        let plot_err = |source| ReportError::Plot {
            figure: fig.id.clone(),
            source,
        };
        write(&svg_path, render_svg(fig).map_err(plot_err)?.as_bytes())?;
        write(&png_path, &render_png(fig).map_err(plot_err)?)?;
        images.push(svg_path);
        images.push(png_path);
    }
    let html = dir.join("report.html");
    write(&html, page(&rec, &figs).as_bytes())?;
    Ok(ReportFiles {
        html,
        images,
        seconds: start.elapsed().as_secs_f64(),
    })
}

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

const STYLE: &str = "body{font-family:sans-serif;max-width:1600px;margin:2em auto;padding:0 1em;\
color:#222}table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;\
padding:.25em .6em;text-align:right}th{background:#f2f2f2}td.l,th.l{text-align:left}\
pre{background:#f7f7f7;padding:.8em;overflow-x:auto}figure{margin:2em 0}img{max-width:100%;\
border:1px solid #ddd}.cut{background:#fde2e1;border:1px solid #d62728;padding:.8em}\
.ok{background:#e3f4e3;border:1px solid #2ca02c;padding:.8em}";

fn theta_cell(theta: &Option<Vec<f64>>) -> String {
    theta.as_ref().map_or("-".into(), |t| {
        t.iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    })
}

fn settings_section(out: &mut String, rec: &RunFolder) {
    let s = &rec.summary.settings;
    let _ = writeln!(out, "<h2>Settings</h2><table>");
    let mut row = |k: &str, v: String| {
        let _ = writeln!(
            out,
            "<tr><th class=l>{}</th><td class=l>{v}</td></tr>",
            esc(k)
        );
    };
    row("plant", esc(&rec.summary.plant.description));
    if !rec.summary.plant_parameters.is_empty() {
        let p: Vec<String> = rec
            .summary
            .plant_parameters
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        row("plant parameters", esc(&p.join(", ")));
    }
    if let Some(th) = rec.summary.theta_true {
        row(
            "true theta [J/(R K_T), D/(R K_T), T_c/K_T]",
            format!("{:.4} A s^2/m, {:.4} A s/m, {:.4} A", th[0], th[1], th[2]),
        );
    }
    row(
        "convergence figure, eq. (12)",
        format!(
            "max |Q(1 - S_n P_n L)| = {:.6} (N_Q = {})",
            rec.summary.convergence.max_gain, rec.summary.convergence.n_q
        ),
    );
    row(
        "trial",
        format!(
            "{} s, Ts = {} s, N = {}",
            s.trial_length,
            s.design.ts,
            s.n_samples()
        ),
    );
    let methods: Vec<&str> = s.methods.iter().map(|m| method_label(*m)).collect();
    row("methods", esc(&methods.join(", ")));
    row("x_mu of b_rf", format!("{} um", s.x_mu * 1e6));
    let mut first = 1;
    let phases: Vec<String> = s
        .schedule
        .iter()
        .map(|p| {
            let last = first + p.trials.max(1) - 1;
            let text = format!("trials {first}-{last}: {}", p.reference);
            first += p.trials;
            text
        })
        .collect();
    row("case schedule", esc(&phases.join("; ")));
    row("estimator", esc(&s.estimator.label()));
    let _ = writeln!(out, "</table>");
    match Design::new(&s.nominal, &s.design) {
        Ok(d) => {
            let _ = writeln!(
                out,
                "<h3>Controller and learning filters</h3><pre>{}</pre>",
                esc(&d.describe())
            );
        }
        Err(e) => {
            let _ = writeln!(out, "<p>design: {}</p>", esc(&e.to_string()));
        }
    }
    let config = s.to_toml();
    let _ = writeln!(
        out,
        "<details><summary>All settings as a config file (<code>pilc run --config</code>)\
         </summary><pre>{}</pre></details>",
        esc(&config)
    );
}

fn trial_table(out: &mut String, rec: &RunFolder) {
    let _ = writeln!(
        out,
        "<h2>Trials</h2><table><tr><th>trial</th><th class=l>reference</th>"
    );
    for (m, _) in &rec.summary.method_trials() {
        let theta = if *m == pilc::config::Method::SIlc {
            ""
        } else {
            "<th>theta for the next trial</th>"
        };
        let _ = write!(
            out,
            "<th>{0} RMS [um]</th><th>{0} max [um]</th>{theta}",
            method_label(*m)
        );
    }
    let _ = writeln!(out, "</tr>");
    for j in 1..=rec.summary.trials_done() {
        let name = rec
            .summary
            .method_trials()
            .iter()
            .find_map(|(_, t)| t.iter().find(|t| t.trial == j))
            .map_or("", |t| t.reference.as_str());
        let _ = write!(out, "<tr><td>{j}</td><td class=l>{}</td>", esc(name));
        for (m, trials) in &rec.summary.method_trials() {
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
            if *m != pilc::config::Method::SIlc {
                let _ = write!(
                    out,
                    "<td>{}</td>",
                    t.map_or("-".into(), |t| theta_cell(&t.theta_next))
                );
            }
        }
        let _ = writeln!(out, "</tr>");
    }
    let _ = writeln!(out, "</table>");
    let warnings: Vec<String> = rec
        .summary
        .method_trials()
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

/// The page; figures are referenced as `figures/<id>.svg` and `.png`.
pub fn page(rec: &RunFolder, figs: &[Figure]) -> String {
    let mut out = String::new();
    let title = format!("pilc report: {}", rec.summary.case);
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8><title>{0}</title>\
         <style>{STYLE}</style></head><body><h1>{0}</h1>",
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
    settings_section(&mut out, rec);
    trial_table(&mut out, rec);
    let _ = writeln!(out, "<h2>Figures</h2>");
    for f in figs {
        let id = esc(&f.id);
        let _ = writeln!(
            out,
            "<figure id=\"{id}\"><img src=\"{FIGURES_DIR}/{id}.svg\" alt=\"{}\">\
             <figcaption><b>{}</b> {} (<a href=\"{FIGURES_DIR}/{id}.png\">PNG</a>, \
             <a href=\"{FIGURES_DIR}/{id}.svg\">SVG</a>)</figcaption></figure>",
            esc(&f.title),
            esc(&f.title),
            esc(&f.caption)
        );
    }
    let _ = writeln!(
        out,
        "<hr><p>Written by pilc {} from the summary.json and the per-trial CSV files beside \
         this page; <code>pilc report DIR</code> rebuilds it.</p></body></html>",
        env!("CARGO_PKG_VERSION"),
    );
    out
}
