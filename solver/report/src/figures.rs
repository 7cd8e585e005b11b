//! The paper's figures (Fig. 9 to 12) of one run folder, as [`Figure`] data.

use crate::plot::{Colour, Figure, Panel, Rule, Series};
use pilc::basis::{b_rf, Basis};
use pilc::config::Method;
use pilc::design::Design;
use pilc::reference::RefSignal;
use pilc::run_folder::{RunFolder, TrialSeries};
use pilc::truth;

use crate::ReportError;

const PANEL: (u32, u32) = (760, 420);
/// Fig. 9 leaves out gains below this (Q reaches 0 at Nyquist, which a log axis cannot show).
const GAIN_FLOOR: f64 = 1e-9;
const BLACK: Colour = Colour(20, 20, 20);
const GREY: Colour = Colour(120, 120, 120);
/// Colours of successive references in the schedule.
const REFERENCE_COLOURS: [Colour; 4] = [
    Colour(20, 20, 20),
    Colour(214, 39, 40),
    Colour(148, 103, 189),
    Colour(140, 86, 75),
];

/// The colour of a method in every figure.
pub fn method_colour(m: Method) -> Colour {
    match m {
        Method::SIlc => Colour(31, 119, 180),
        Method::ConvPilc => Colour(255, 127, 14),
        Method::PropPilc => Colour(44, 160, 44),
    }
}

/// How a method is named in legends.
pub fn method_label(m: Method) -> &'static str {
    match m {
        Method::SIlc => "S-ILC",
        Method::ConvPilc => "Conv. P-ILC",
        Method::PropPilc => "Prop. P-ILC",
    }
}

fn figure(id: &str, title: String, caption: String, panels: Vec<Panel>, columns: usize) -> Figure {
    Figure {
        id: id.into(),
        title,
        caption,
        panels,
        columns,
        panel_size: PANEL,
    }
}

/// Every figure of the report, in the paper's order.
pub fn figures(rec: &RunFolder) -> Result<Vec<Figure>, ReportError> {
    let (before, after) = rec.summary.settings.before_after();
    let load = |m: Method, j: usize| rec.load_series(m, j);
    let mut pairs = Vec::new();
    for (m, _) in &rec.summary.method_trials() {
        pairs.push((*m, load(*m, before)?, load(*m, after)?));
    }
    let mut out = vec![fig9(rec)?, fig10(rec)?, fig11(rec)?];
    out.push(fig12_trials(rec, "fig12a", "(a)", "RMS error", |t| t.rms_m));
    out.push(fig12_trials(rec, "fig12b", "(b)", "maximum error", |t| {
        t.max_m
    }));
    out.push(fig12_signals((before, after), &pairs));
    out.push(fig12_theta(rec));
    out.push(fig12_friction(rec, (before, after), &pairs));
    Ok(out)
}

/// Vertical rules at the reference changes on a trial axis.
fn change_rules(rec: &RunFolder) -> Vec<Rule> {
    rec.summary
        .settings
        .reference_changes()
        .into_iter()
        .map(|(j, name)| Rule {
            value: j as f64 - 0.5,
            label: format!("reference change: {name} from trial {j}"),
            colour: GREY,
        })
        .collect()
}

fn fig9(rec: &RunFolder) -> Result<Figure, ReportError> {
    let s = &rec.summary.settings;
    let design = Design::new(&s.nominal, &s.design)?;
    let curves = design.gain_curves();
    let panel = Panel {
        title: format!("N_Q = {}", s.design.n_q),
        x_label: "frequency [Hz]".into(),
        y_label: "gain [-]".into(),
        log_x: true,
        log_y: true,
        series: vec![
            Series::line(
                "|1 - S_n P_n L|",
                Colour(31, 119, 180),
                curves.iter().map(|c| (c.0, c.1)).collect(),
            ),
            Series::line(
                "|Q (1 - S_n P_n L)|",
                Colour(214, 39, 40),
                curves
                    .iter()
                    .filter(|c| c.2 >= GAIN_FLOOR)
                    .map(|c| (c.0, c.2))
                    .collect(),
            ),
        ],
        h_rules: vec![Rule {
            value: 1.0,
            label: "1".into(),
            colour: BLACK,
        }],
        ..Panel::default()
    };
    let verdict = if design.max_gain < 1.0 {
        "< 1: the learning converges"
    } else {
        ">= 1: eq. (12) does not guarantee convergence"
    };
    Ok(figure(
        "fig09",
        "Fig. 9: gain of 1 - S_n P_n L and Q(1 - S_n P_n L)".into(),
        format!(
            "Eq. (12): max |Q(1 - S_n P_n L)| = {:.6} {verdict} (N_Q = {}, Ts = {} s; \
             |Q(1 - S_n P_n L)| drawn down to {GAIN_FLOOR:.0e}).",
            design.max_gain, s.design.n_q, s.design.ts
        ),
        vec![panel],
        1,
    ))
}

/// Each distinct reference of the schedule, in order, sampled as the learner samples it.
fn references(rec: &RunFolder) -> Result<Vec<(String, RefSignal)>, ReportError> {
    let s = &rec.summary.settings;
    let mut out: Vec<(String, RefSignal)> = Vec::new();
    for p in &s.schedule {
        if out.iter().any(|(n, _)| *n == p.reference) {
            continue;
        }
        let r = s
            .reference(&p.reference)
            .ok_or_else(|| ReportError::UnknownReference(p.reference.clone()))?;
        let sig =
            r.sample(s.design.ts, s.n_samples())
                .map_err(|source| ReportError::Reference {
                    name: p.reference.clone(),
                    source,
                })?;
        out.push((p.reference.clone(), sig));
    }
    Ok(out)
}

fn time_series(ts: f64, v: &[f64], scale: f64) -> Vec<(f64, f64)> {
    v.iter()
        .enumerate()
        .map(|(k, y)| (k as f64 * ts, y * scale))
        .collect()
}

fn fig10(rec: &RunFolder) -> Result<Figure, ReportError> {
    let ts = rec.summary.settings.design.ts;
    let series = references(rec)?
        .iter()
        .enumerate()
        .map(|(k, (name, sig))| {
            Series::line(
                name.clone(),
                REFERENCE_COLOURS[k % 4],
                time_series(ts, &sig.r, 1e3),
            )
        })
        .collect();
    Ok(figure(
        "fig10",
        "Fig. 10 / 13(a): position references".into(),
        format!(
            "The references of {}, in the order of the schedule.",
            rec.summary.case
        ),
        vec![Panel {
            title: "position reference r".into(),
            x_label: "time [s]".into(),
            y_label: "r [mm]".into(),
            series,
            ..Panel::default()
        }],
        1,
    ))
}

fn fig11(rec: &RunFolder) -> Result<Figure, ReportError> {
    let s = &rec.summary.settings;
    let refs = references(rec)?;
    let panel =
        |title: &str, y_label: &str, f: &dyn Fn(&pilc::reference::RefSignal) -> Vec<f64>| Panel {
            title: title.into(),
            x_label: "time [s]".into(),
            y_label: y_label.into(),
            series: refs
                .iter()
                .enumerate()
                .map(|(k, (name, sig))| {
                    Series::line(
                        name.clone(),
                        REFERENCE_COLOURS[k % 4],
                        time_series(s.design.ts, &f(sig), 1.0),
                    )
                })
                .collect(),
            ..Panel::default()
        };
    let names = Basis::Proposed.parameter_names();
    Ok(figure(
        "fig11",
        "Fig. 11: basis functions of P-ILC".into(),
        format!(
            "Psi(r) = [r_ddot, r_dot, b_rf] with x_mu = {} um; theta = [{}].",
            s.x_mu * 1e6,
            names.join(", ")
        ),
        vec![
            panel("(a) r_ddot", "r_ddot [m/s^2]", &|g| g.r_ddot.clone()),
            panel("(b) r_dot", "r_dot [mm/s]", &|g| {
                g.r_dot.iter().map(|v| v * 1e3).collect()
            }),
            panel("(c) b_rf", "b_rf [-]", &|g| b_rf(&g.r, &g.r_dot, s.x_mu)),
        ],
        1,
    ))
}

fn fig12_trials(
    rec: &RunFolder,
    id: &str,
    tag: &str,
    what: &str,
    value: fn(&pilc::run_folder::TrialRecord) -> f64,
) -> Figure {
    let series = rec
        .summary
        .method_trials()
        .iter()
        .map(|(m, trials)| {
            Series::line(
                method_label(*m),
                method_colour(*m),
                trials
                    .iter()
                    .map(|t| (t.trial as f64, value(t) * 1e6))
                    .collect(),
            )
            .with_markers()
        })
        .collect();
    figure(
        id,
        format!("Fig. 12{tag}: {what} against trial"),
        format!(
            "{what} of e over each trial, log scale; the dashed line marks the reference change."
        ),
        vec![Panel {
            title: format!("{} ({})", what, rec.summary.case),
            x_label: "trial j".into(),
            y_label: format!("{what} [um]"),
            log_y: true,
            series,
            v_rules: change_rules(rec),
            ..Panel::default()
        }],
        1,
    )
}

type Pair = (Method, Option<TrialSeries>, Option<TrialSeries>);

fn signal_panel(
    title: String,
    y_label: &str,
    pairs: &[Pair],
    after: bool,
    f: fn(&TrialSeries) -> Vec<(f64, f64)>,
) -> Panel {
    Panel {
        title,
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        series: pairs
            .iter()
            .filter_map(|(m, b, a)| {
                let s = if after { a } else { b };
                s.as_ref()
                    .map(|s| Series::line(method_label(*m), method_colour(*m), f(s)))
            })
            .collect(),
        ..Panel::default()
    }
}

fn zip(t: &[f64], v: &[f64], scale: f64) -> Vec<(f64, f64)> {
    t.iter().zip(v).map(|(t, v)| (*t, v * scale)).collect()
}

fn fig12_signals((before, after): (usize, usize), pairs: &[Pair]) -> Figure {
    let e = |s: &TrialSeries| zip(&s.t, &s.e, 1e6);
    let f = |s: &TrialSeries| zip(&s.t, &s.f, 1.0);
    figure(
        "fig12c-f",
        format!("Fig. 12(c)-(f): trial {before} (before) and trial {after} (after the change)"),
        "Tracking error e and feedforward f of the trial before and the trial after the \
         reference change, for each method."
            .into(),
        vec![
            signal_panel(
                format!("(c) tracking error, trial {before}"),
                "e [um]",
                pairs,
                false,
                e,
            ),
            signal_panel(
                format!("(d) tracking error, trial {after}"),
                "e [um]",
                pairs,
                true,
                e,
            ),
            signal_panel(
                format!("(e) feedforward, trial {before}"),
                "f [A]",
                pairs,
                false,
                f,
            ),
            signal_panel(
                format!("(f) feedforward, trial {after}"),
                "f [A]",
                pairs,
                true,
                f,
            ),
        ],
        2,
    )
}

fn fig12_theta(rec: &RunFolder) -> Figure {
    let names = Basis::Proposed.parameter_names();
    let units = Basis::Proposed.parameter_units();
    let tags = ["(g)", "(h)", "(i)"];
    let panels = (0..3)
        .map(|k| Panel {
            title: format!("{} estimated {}", tags[k], names[k]),
            x_label: "trial j (estimate from trial j)".into(),
            y_label: format!("{} [{}]", names[k], units[k]),
            series: rec
                .summary
                .method_trials()
                .iter()
                .filter(|(m, _)| *m != Method::SIlc)
                .filter_map(|(m, trials)| {
                    let pts: Vec<(f64, f64)> = trials
                        .iter()
                        .filter_map(|t| {
                            let th = t.theta_next.as_ref()?;
                            th.get(k).map(|v| (t.trial as f64, *v))
                        })
                        .collect();
                    (!pts.is_empty()).then(|| {
                        Series::line(method_label(*m), method_colour(*m), pts).with_markers()
                    })
                })
                .collect(),
            h_rules: rec
                .summary
                .theta_true
                .map(|th| Rule {
                    value: th[k],
                    label: "true value".into(),
                    colour: BLACK,
                })
                .into_iter()
                .collect(),
            v_rules: change_rules(rec),
            ..Panel::default()
        })
        .collect();
    figure(
        "fig12g-i",
        "Fig. 12(g)-(i): estimated theta against trial".into(),
        "theta estimated after each trial (applied in the next) by conventional and proposed \
         P-ILC; the dashed black line is the plant's true value."
            .into(),
        panels,
        1,
    )
}

fn fig12_friction(rec: &RunFolder, (before, after): (usize, usize), pairs: &[Pair]) -> Figure {
    // The plant's friction in A needs its K_T: only where the truth is known.
    let k_t = truth::truth_of(
        &rec.summary.plant_parameters,
        rec.summary.settings.truth.as_ref(),
    )
    .map(|t| t.k_t);
    let prop = pairs.iter().find(|(m, _, _)| *m == Method::PropPilc);
    let panel = |tag: &str, j: usize, s: Option<&TrialSeries>| {
        let mut series = Vec::new();
        if let Some(s) = s {
            if let Some(k_t) = k_t {
                series.push(Series::line(
                    "rolling friction T_f / K_T (plant)",
                    BLACK,
                    zip(&s.t, &s.t_f, 1.0 / k_t),
                ));
            }
            if let Some(c) = &s.compensation {
                series.push(Series::line(
                    "compensation theta_3 b_rf",
                    method_colour(Method::PropPilc),
                    zip(&s.t, c, 1.0),
                ));
            }
        }
        Panel {
            title: format!("{tag} friction and compensation, trial {j}"),
            x_label: "time [s]".into(),
            y_label: "[A]".into(),
            series,
            ..Panel::default()
        }
    };
    figure(
        "fig12j-k",
        "Fig. 12(j), (k): rolling friction and its compensation by proposed P-ILC".into(),
        match k_t {
            Some(k_t) => format!(
                "The friction the plant produced (T_f / K_T, K_T = {k_t} N m/A) and the proposed \
                 P-ILC's compensation theta_3 b_rf, before and after the reference change."
            ),
            None => "The proposed P-ILC's compensation theta_3 b_rf, before and after the \
                     reference change (the plant's own friction is not drawn: its K_T is not \
                     known; [truth] gives it)."
                .into(),
        },
        vec![
            panel("(j)", before, prop.and_then(|p| p.1.as_ref())),
            panel("(k)", after, prop.and_then(|p| p.2.as_ref())),
        ],
        1,
    )
}
