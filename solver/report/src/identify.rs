//! The page of `pilc identify`: Fig. 4 (frequency response from current to position, measured
//! and fitted) and Fig. 5 (rolling friction against displacement), each as `<id>.svg` and
//! `.png` beside `report.html` in the identification folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use pilc::identify::fit::{continuous_response, zoh_response};
use pilc::identify::friction::REGION_END;
use pilc::identify::resonance;
use pilc::identify::{nominal_toml, IdentifyRun};
use pilc::run_folder::write_atomic;

use crate::page::esc;
use crate::plot::{Axis, Colour, Figure, Marker, Panel, Rule, Series};
use crate::render::{render_png, render_svg, PNG_SCALE};
use crate::{ReportError, ReportFiles};

const PANEL: (u32, u32) = (900, 400);
const MEASURED: Colour = Colour(31, 119, 180);
const MODEL: Colour = Colour(214, 39, 40);
const CONTINUOUS: Colour = Colour(120, 120, 120);
const MODE: Colour = Colour(44, 160, 44);
const LEVEL: Colour = Colour(20, 20, 20);
/// Markers on each curve of the reversals in Fig. 5.
const REVERSAL_MARKERS: usize = 12;
/// One colour per reversal in Fig. 5(b).
const REVERSALS: [Colour; 4] = [
    Colour(31, 119, 180),
    Colour(255, 127, 14),
    Colour(44, 160, 44),
    Colour(148, 103, 189),
];

/// `n` frequencies spaced logarithmically over [lo, hi].
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// Phases [deg] made continuous along the list (steps of more than 180 deg are wrapped).
fn unwrap_deg(phases: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for p in phases {
        let p = match out.last() {
            Some(&last) => p - 360.0 * ((p - last) / 360.0).round(),
            None => p,
        };
        out.push(p);
    }
    out
}

/// Fig. 4: magnitude and phase of X/I, the lines measured and the fitted ZOH model (with the
/// continuous model (1) of the same m and c for comparison). None without an FRF.
pub fn frequency_response_figure(run: &IdentifyRun) -> Option<Figure> {
    let frf = run.summary.frf.as_ref()?;
    let h = &frf.response;
    let ts = run.summary.ts;
    let measured_mag: Vec<(f64, f64)> = (0..h.len())
        .map(|l| (h.freq_hz[l], h.value(l).norm()))
        .collect();
    let mut magnitude = Panel {
        title: "magnitude".into(),
        x: Axis::new("frequency [Hz]").log(),
        y: Axis::new("|x/i| [m/A]").log(),
        series: vec![Series::line("measured", MEASURED, measured_mag).with_marker(Marker::Circle)],
        ..Panel::default()
    };
    let mut phase = Panel {
        title: "phase".into(),
        x: Axis::new("frequency [Hz]").log(),
        y: Axis::new("phase [deg]"),
        ..Panel::default()
    };
    let nyquist = 0.5 / ts;
    let grid = log_grid(0.5 * h.freq_hz[0], 0.98 * nyquist, 400);
    match &frf.fit {
        Some(fit) => {
            let zoh = zoh_response(fit.m, fit.c, ts, &grid);
            let cont = continuous_response(fit.m, fit.c, &grid);
            let zoh_phase = unwrap_deg(zoh.iter().map(|p| p.arg().to_degrees()));
            let cont_phase = unwrap_deg(cont.iter().map(|p| p.arg().to_degrees()));
            let label = format!("ZOH model of (1): m = {:.4}, c = {:.4}", fit.m, fit.c);
            magnitude.series.push(Series::line(
                label.clone(),
                MODEL,
                grid.iter().zip(&zoh).map(|(f, p)| (*f, p.norm())).collect(),
            ));
            magnitude.series.push(
                Series::line(
                    "continuous (1), same m and c",
                    CONTINUOUS,
                    grid.iter()
                        .zip(&cont)
                        .map(|(f, p)| (*f, p.norm()))
                        .collect(),
                )
                .dashed(),
            );
            // Each measured phase on the branch of the model's at its frequency.
            let at_lines = zoh_response(fit.m, fit.c, ts, &h.freq_hz);
            let line_phase = unwrap_deg(at_lines.iter().map(|p| p.arg().to_degrees()));
            let measured: Vec<(f64, f64)> = (0..h.len())
                .map(|l| {
                    let residual = (h.value(l) / at_lines[l]).arg().to_degrees();
                    (h.freq_hz[l], line_phase[l] + residual)
                })
                .collect();
            phase.series = vec![
                Series::line("measured", MEASURED, measured).with_marker(Marker::Circle),
                Series::line(label, MODEL, grid.iter().copied().zip(zoh_phase).collect()),
                Series::line(
                    "continuous (1), same m and c",
                    CONTINUOUS,
                    grid.iter().copied().zip(cont_phase).collect(),
                )
                .dashed(),
            ];
        }
        None => {
            let p = unwrap_deg((0..h.len()).map(|l| h.value(l).arg().to_degrees()));
            phase.series = vec![Series::line(
                "measured",
                MEASURED,
                h.freq_hz.iter().copied().zip(p).collect(),
            )
            .with_marker(Marker::Circle)];
        }
    }
    if let Some(mode) = &run.summary.resonance {
        let p = resonance::zoh_response(
            mode.m,
            mode.c,
            mode.frequency_hz,
            mode.damping_ratio,
            ts,
            &grid,
        );
        let label = format!(
            "with a mode at {:.1} Hz, damping ratio {:.3}",
            mode.frequency_hz, mode.damping_ratio
        );
        magnitude.series.push(Series::line(
            label.clone(),
            MODE,
            grid.iter().zip(&p).map(|(f, p)| (*f, p.norm())).collect(),
        ));
        let phase_deg = unwrap_deg(p.iter().map(|p| p.arg().to_degrees()));
        phase.series.push(Series::line(
            label,
            MODE,
            grid.iter().copied().zip(phase_deg).collect(),
        ));
    }
    let nyquist_rule = Rule {
        value: nyquist,
        label: format!("Nyquist frequency {nyquist} Hz"),
        colour: CONTINUOUS,
    };
    magnitude.v_rules.push(nyquist_rule.clone());
    phase.v_rules.push(nyquist_rule);
    Some(Figure {
        id: "fig04".into(),
        title: "Fig. 4: frequency response from current i [A] to position x [m]".into(),
        caption: format!(
            "Measured in closed loop at {} lines ({} periods averaged) on a ramp of {} m/s, so \
             the motion never reverses; the model fitted is the zero-order-hold discretisation \
             of (1) at Ts = {} s (the grey dashed line is (1) itself; the dashed vertical line \
             is the Nyquist frequency){}.",
            h.len(),
            run.summary.settings.frf.periods,
            run.summary.settings.frf.bias_velocity,
            ts,
            if run.summary.resonance.is_some() {
                "; in green, the ZOH model of (1) in series with the vibration mode fitted to \
                 every line (m and c fitted with it)"
            } else {
                ""
            }
        ),
        panels: vec![magnitude, phase],
        columns: 1,
        panel_size: PANEL,
    })
}

/// Fig. 5: the friction estimate against position, and against the travel from each reversal
/// (normalised by the Coulomb level) with the 95 % line and the region-1 width. None without
/// a friction analysis.
pub fn friction_figure(run: &IdentifyRun) -> Option<Figure> {
    let analysis = run.summary.friction.as_ref()?;
    let rec = run.friction_record.as_ref()?;
    let d = run.friction_estimate.as_ref()?;
    let (tc, offset) = (analysis.coulomb_a, analysis.offset_a);
    let points: Vec<(f64, f64)> = (0..rec.len())
        .filter(|&k| d[k].is_finite())
        .map(|k| (rec.x[k] * 1e6, d[k]))
        .collect();
    let loop_panel = Panel {
        title: "friction against position".into(),
        x: Axis::new("position x [µm]"),
        y: Axis::new("T_f/K_T ≈ i − m x'' − c x' [A]"),
        series: vec![Series::line("estimated from the current", MEASURED, points)],
        h_rules: vec![
            Rule {
                value: offset + tc,
                label: format!("Coulomb level \u{b1}{tc:.4} A"),
                colour: LEVEL,
            },
            Rule {
                value: offset - tc,
                label: String::new(),
                colour: LEVEL,
            },
        ],
        ..Panel::default()
    };
    let span = (4.0 * analysis.x_region_m).min(run.summary.settings.friction.stroke);
    let mut series = Vec::new();
    for (n, r) in analysis.reversals.iter().enumerate() {
        let end = analysis
            .reversals
            .get(n + 1)
            .map_or(rec.len(), |next| next.sample);
        let pts: Vec<(f64, f64)> = (r.sample..end)
            .filter(|&k| d[k].is_finite())
            .map(|k| {
                (
                    r.direction * (rec.x[k] - r.x_m),
                    r.direction * (d[k] - offset) / tc,
                )
            })
            .take_while(|(travel, _)| *travel <= span)
            .map(|(travel, g)| (travel * 1e6, g))
            .collect();
        // The reversals overlap where the law is the same: each its marker, every other dashed.
        let marker = [Marker::Circle, Marker::Square, Marker::Triangle][n % 3];
        let curve = Series::line(
            format!(
                "after the reversal at {:.1} s ({})",
                r.t_s,
                if r.direction > 0.0 { "forward" } else { "back" }
            ),
            REVERSALS[n % REVERSALS.len()],
            pts,
        )
        .with_sparse_marker(marker, REVERSAL_MARKERS);
        series.push(if n % 2 == 1 { curve.dashed() } else { curve });
    }
    let region_panel = Panel {
        title: "after each reversal".into(),
        x: Axis::new("travel from the reversal [µm]"),
        y: Axis::new("friction / Coulomb level [-]"),
        series,
        h_rules: vec![Rule {
            value: REGION_END,
            label: "95 % of the Coulomb level".into(),
            colour: LEVEL,
        }],
        v_rules: vec![Rule {
            value: analysis.x_region_m * 1e6,
            label: format!("region 1: {:.3} µm", analysis.x_region_m * 1e6),
            colour: MODEL,
        }],
    };
    Some(Figure {
        id: "fig05".into(),
        title: "Fig. 5: rolling friction from the ultra-low-speed test".into(),
        caption: format!(
            "Back and forth at {} m/s over {} m; the friction is the current with the fitted \
             rigid model removed. Coulomb level T_c/K_T = {:.4} A (second half of each stroke), \
             region 1 = travel from a reversal to 95 % of it.",
            run.summary.settings.friction.speed, run.summary.settings.friction.stroke, tc
        ),
        panels: vec![loop_panel, region_panel],
        columns: 1,
        panel_size: PANEL,
    })
}

fn value_cell(v: Option<f64>, std: Option<f64>, unit: &str, scale: f64) -> String {
    match v {
        Some(v) => match std {
            Some(s) if s.is_finite() => {
                format!("{:.6} &plusmn; {:.2e} {unit}", v * scale, s * scale)
            }
            _ => format!("{:.6} {unit}", v * scale),
        },
        None => "-".into(),
    }
}

fn page(run: &IdentifyRun, figs: &[Figure]) -> String {
    let s = &run.summary;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8><title>pilc identify</title>\
         <style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;\
         color:#222}}table{{border-collapse:collapse;margin:.5em 0 1.5em}}td,th{{border:1px \
         solid #ccc;padding:.25em .6em;text-align:left}}th{{background:#f2f2f2}}pre{{background:\
         #f7f7f7;padding:.8em;overflow-x:auto}}img{{max-width:100%;border:1px solid #ddd}}\
         .cut{{background:#fde2e1;border:1px solid #d62728;padding:.8em}}.ok{{background:\
         #e3f4e3;border:1px solid #2ca02c;padding:.8em}}</style></head><body>\
         <h1>pilc identify</h1><p>{}</p>",
        esc(&s.plant.description)
    );
    match &s.error {
        None => {
            let _ = writeln!(
                out,
                "<p class=ok>Both experiments ran; the model is identified.</p>"
            );
        }
        Some(e) => {
            let _ = writeln!(
                out,
                "<p class=cut><b>The identification stopped early:</b> {}. What was measured \
                 and identified until then is below.</p>",
                esc(e)
            );
        }
    }
    let _ = writeln!(
        out,
        "<table><tr><th>quantity</th><th>identified &plusmn; standard error</th></tr>"
    );
    for (name, v, std, unit, scale) in [
        ("m = J/(R K_T)", s.m, s.m_std, "A s^2/m", 1.0),
        ("c = D/(R K_T)", s.c, s.c_std, "A s/m", 1.0),
        ("T_c/K_T", s.coulomb, s.coulomb_std, "A", 1.0),
        ("region 1", s.x_region_m, s.x_region_std_m, "um", 1e6),
        ("x_mu (region 1 / 2)", s.x_mu_m, None, "um", 1e6),
    ] {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td></tr>",
            esc(name),
            value_cell(v, std, unit, scale)
        );
    }
    if let Some(mode) = &s.resonance {
        let _ = writeln!(
            out,
            "<tr><td>vibration mode</td><td>{:.2} Hz, damping ratio {:.4} (RMS misfit {:.2e}, \
             rigid model {:.2e})</td></tr>",
            mode.frequency_hz,
            mode.damping_ratio,
            mode.rms_relative_misfit,
            mode.rigid_rms_relative_misfit
        );
    }
    if let Some(m) = &s.convergence_measured {
        let _ = writeln!(
            out,
            "<tr><td>eq. (12) on the measured lines</td><td>max|Q(1 - S P L)| = {:.4} at {:.1} Hz \
             (learning design on the identified model; {} lines up to {:.1} Hz)</td></tr>",
            m.max_gain, m.max_gain_freq_hz, m.lines, m.highest_line_hz
        );
    }
    let _ = writeln!(out, "</table>");
    if !s.warnings.is_empty() {
        let _ = writeln!(out, "<h2>Warnings</h2><ul>");
        for w in &s.warnings {
            let _ = writeln!(out, "<li>{}</li>", esc(w));
        }
        let _ = writeln!(out, "</ul>");
    }
    if let Some(text) = nominal_toml(run) {
        let _ = writeln!(
            out,
            "<h2>nominal.toml</h2><p>For <code>pilc run --config nominal.toml</code>:</p><pre>{}</pre>",
            esc(&text)
        );
    }
    for f in figs {
        let id = esc(&f.id);
        let _ = writeln!(
            out,
            "<figure id=\"{id}\"><img src=\"{id}.svg\" alt=\"{0}\"><figcaption><b>{0}</b> {1} \
             (<a href=\"{id}.png\">PNG</a>, <a href=\"{id}.svg\">SVG</a>)</figcaption></figure>",
            esc(&f.title),
            esc(&f.caption)
        );
    }
    let _ = writeln!(
        out,
        "<hr><p>Written by pilc {} with identified.json, frf.csv, friction.csv and the \
         experiments' samples beside this page.</p></body></html>",
        s.pilc_version
    );
    out
}

/// Draws Fig. 4 and Fig. 5 (those the identification got to) as SVG and PNG into `dir`, then
/// writes `dir/report.html`.
pub fn write_identify_report(dir: &Path, run: &IdentifyRun) -> Result<ReportFiles, ReportError> {
    let start = Instant::now();
    let figs: Vec<Figure> = [frequency_response_figure(run), friction_figure(run)]
        .into_iter()
        .flatten()
        .collect();
    let write = |path: PathBuf, bytes: &[u8]| {
        write_atomic(&path, bytes)
            .map_err(|source| ReportError::Write {
                path: path.clone(),
                source,
            })
            .map(|()| path)
    };
    let mut images = Vec::new();
    for fig in &figs {
        let render_err = |source| ReportError::Render {
            figure: fig.id.clone(),
            source,
        };
        images.push(write(
            dir.join(format!("{}.svg", fig.id)),
            render_svg(fig).map_err(render_err)?.as_bytes(),
        )?);
        images.push(write(
            dir.join(format!("{}.png", fig.id)),
            &render_png(fig, PNG_SCALE).map_err(render_err)?,
        )?);
    }
    let html = write(dir.join("report.html"), page(run, &figs).as_bytes())?;
    Ok(ReportFiles {
        html,
        images,
        seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapping_removes_jumps_of_360() {
        let p = unwrap_deg([-170.0, -179.0, 179.0, 170.0]);
        assert_eq!(p, vec![-170.0, -179.0, -181.0, -190.0]);
    }
}
