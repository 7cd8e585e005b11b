//! The per-trial figures: RMS and maximum error (Fig. 12(a), (b) / 13(b), (c)) and the
//! estimated theta (Fig. 12(g)-(i)).

use super::{method_colour, method_label, method_marker, Context, Kind, BLACK};
use crate::plot::{Axis, Figure, Panel, Rule, Series};

/// Plain-text units (`A s^2/m`) as figures print them (`A s²/m`).
fn pretty_unit(u: &str) -> String {
    u.replace("^2", "²")
}

fn trial_axis(ctx: &Context, label: &str) -> Axis {
    Axis::trials(label, 1, ctx.last_trial())
}

pub(super) fn errors(ctx: &Context, kind: Kind) -> Figure {
    let (what, short, value): (&str, &str, fn(&pilc::run_folder::TrialRecord) -> f64) = match kind {
        Kind::Rms => ("RMS error against trial", "RMS error", |t| t.rms_m),
        _ => ("maximum error against trial", "maximum error", |t| t.max_m),
    };
    let series = ctx
        .rec
        .summary
        .method_trials()
        .iter()
        .map(|(m, trials)| {
            let pts = trials.iter().map(|t| (t.trial as f64, value(t) * 1e6));
            Series::line(method_label(*m), method_colour(*m), pts.collect())
                .with_marker(method_marker(*m))
        })
        .collect();
    let tag = if kind == Kind::Rms { "RMS" } else { "max |e|" };
    ctx.figure(
        kind,
        what,
        format!(
            "{tag} of the tracking error e over each trial, log scale; dashed grey lines mark \
             the reference changes."
        ),
        vec![Panel {
            title: format!("{short} of trial j"),
            x: trial_axis(ctx, "trial j"),
            y: Axis::new(format!("{short} [µm]")).log(),
            series,
            v_rules: ctx.change_rules(),
            ..Panel::default()
        }],
    )
}

/// The theta components of the run's P-ILC methods, one panel each: by name, in the order of
/// the lists (a name two methods share, as J/(R K_T) of both presets, is one panel), with the
/// physical index of its true value.
fn theta_components(ctx: &Context) -> Vec<(String, String, Option<usize>)> {
    let settings = &ctx.rec.summary.settings;
    let mut out: Vec<(String, String, Option<usize>)> = Vec::new();
    for set in settings
        .methods
        .iter()
        .filter_map(|&m| settings.bases.of(m))
    {
        let truth = set.physical_indices();
        for ((name, unit), t) in set
            .parameter_names()
            .into_iter()
            .zip(set.parameter_units())
            .zip(truth)
        {
            if !out.iter().any(|(n, _, _)| *n == name) {
                out.push((name, unit, t));
            }
        }
    }
    out
}

/// Panel tags after Fig. 12's (g), (h), (i).
fn panel_tag(k: usize) -> String {
    format!("({})", char::from(b'g' + (k % 20) as u8))
}

/// θ with a subscript index.
fn theta_symbol(k: usize) -> String {
    let sub: String = (k + 1)
        .to_string()
        .chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect();
    format!("θ{sub}")
}

pub(super) fn theta(ctx: &Context) -> Figure {
    let summary = &ctx.rec.summary;
    let settings = &summary.settings;
    let panels = theta_components(ctx)
        .into_iter()
        .enumerate()
        .map(|(k, (name, unit, truth))| Panel {
            title: format!("{} {} = {}", panel_tag(k), theta_symbol(k), name),
            x: trial_axis(ctx, "trial j (estimated from trial j)"),
            y: Axis::new(format!("{} [{}]", name, pretty_unit(&unit))),
            series: summary
                .method_trials()
                .iter()
                .filter_map(|(m, trials)| {
                    let i = settings
                        .bases
                        .of(*m)?
                        .parameter_names()
                        .iter()
                        .position(|n| *n == name)?;
                    let pts: Vec<(f64, f64)> = trials
                        .iter()
                        .filter_map(|t| {
                            let th = t.theta_next.as_ref()?;
                            th.get(i).map(|v| (t.trial as f64, *v))
                        })
                        .collect();
                    (!pts.is_empty()).then(|| {
                        Series::line(method_label(*m), method_colour(*m), pts)
                            .with_marker(method_marker(*m))
                    })
                })
                .collect(),
            h_rules: summary
                .theta_true
                .zip(truth)
                .map(|(th, i)| Rule {
                    value: th[i],
                    label: "true value".into(),
                    colour: BLACK,
                })
                .into_iter()
                .collect(),
            v_rules: ctx.change_rules(),
        })
        .collect();
    ctx.figure(
        Kind::Theta,
        "estimated theta against trial",
        format!(
            "theta estimated after each trial (applied in the next) by conventional and \
             proposed P-ILC, one panel per component of their basis lists; the dashed black \
             line is the plant's true value (J/(R K_T), D/(R K_T), T_c/K_T only), the dashed \
             grey line the reference change. {}",
            if settings.bases == pilc::basis::Bases::default() {
                "Conventional P-ILC has no theta₃.".to_string()
            } else {
                settings
                    .methods
                    .iter()
                    .filter_map(|&m| settings.bases.of(m).map(|b| (m, b)))
                    .map(|(m, b)| format!("{}: Psi = [{}].", method_label(m), b.describe()))
                    .collect::<Vec<_>>()
                    .join(" ")
            }
        ),
        panels,
    )
}
