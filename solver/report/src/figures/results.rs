//! The per-trial figures: RMS and maximum error (Fig. 12(a), (b) / 13(b), (c)) and the
//! estimated theta (Fig. 12(g)-(i)).

use super::{method_colour, method_label, method_marker, Context, Kind, BLACK};
use crate::plot::{Axis, Figure, Panel, Rule, Series};
use pilc::basis::Basis;
use pilc::config::Method;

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

pub(super) fn theta(ctx: &Context) -> Figure {
    let names = Basis::Proposed.parameter_names();
    let units = Basis::Proposed.parameter_units();
    let tags = ["(g)", "(h)", "(i)"];
    let summary = &ctx.rec.summary;
    let panels = (0..3)
        .map(|k| Panel {
            title: format!("{} θ{} = {}", tags[k], ['₁', '₂', '₃'][k], names[k]),
            x: trial_axis(ctx, "trial j (estimated from trial j)"),
            y: Axis::new(format!("{} [{}]", names[k], pretty_unit(units[k]))),
            series: summary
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
                        Series::line(method_label(*m), method_colour(*m), pts)
                            .with_marker(method_marker(*m))
                    })
                })
                .collect(),
            h_rules: summary
                .theta_true
                .map(|th| Rule {
                    value: th[k],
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
        "theta estimated after each trial (applied in the next) by conventional and proposed \
         P-ILC; the dashed black line is the plant's true value, the dashed grey line the \
         reference change. Conventional P-ILC has no theta₃."
            .into(),
        panels,
    )
}
