//! The figures of one trial before and one after a reference change: tracking error and
//! feedforward (Fig. 12(c)-(f)), friction and its compensation (Fig. 12(j), (k)).

use super::{method_colour, method_label, Context, Kind, BLACK};
use crate::plot::{Axis, Figure, Panel, Series};
use pilc::config::Method;
use pilc::run_folder::TrialSeries;
use pilc::truth;

fn zip(t: &[f64], v: &[f64], scale: f64) -> Vec<(f64, f64)> {
    t.iter().zip(v).map(|(t, v)| (*t, v * scale)).collect()
}

/// What the pair of trials is: "trial 5 (before) and trial 6 (after the change to Ref. 2)".
fn pair_text(ctx: &Context, k: usize) -> (usize, usize, String) {
    let (before, after) = ctx.changes[k];
    let changes = ctx.rec.summary.settings.reference_changes();
    let text = match changes.get(k) {
        Some((_, name)) => format!(
            "trial {before} (before) and trial {after} (after the change to {})",
            super::reference_label(name)
        ),
        None => format!("trial {before} and trial {after} (the reference does not change)"),
    };
    (before, after, text)
}

/// A panel title, saying when the trial did not run (a run cut short).
fn titled(ctx: &Context, tag: &str, what: &str, trial: usize) -> String {
    let ran = ctx
        .rec
        .summary
        .methods
        .values()
        .any(|m| m.trials.iter().any(|t| t.trial == trial));
    if ran {
        format!("{tag} {what}, trial {trial}")
    } else {
        format!("{tag} {what}, trial {trial}: not run")
    }
}

pub(super) fn signals(ctx: &Context, k: usize) -> Figure {
    let (before, after, text) = pair_text(ctx, k);
    let time = || Axis::new("time [s]").range(0.0..ctx.rec.summary.settings.trial_length);
    let panel =
        |tag: &str, what: &str, y: &str, j: usize, f: fn(&TrialSeries) -> Vec<(f64, f64)>| Panel {
            title: titled(ctx, tag, what, j),
            x: time(),
            y: Axis::new(y),
            series: ctx
                .rec
                .summary
                .settings
                .methods
                .iter()
                .filter_map(|&m| {
                    let s = ctx.series(m, j)?;
                    Some(Series::line(method_label(m), method_colour(m), f(s)))
                })
                .collect(),
            ..Panel::default()
        };
    let e = |s: &TrialSeries| zip(&s.t, &s.e, 1e6);
    let f = |s: &TrialSeries| zip(&s.t, &s.f, 1.0);
    ctx.grid(
        Kind::Signals(k + 1),
        &format!("tracking error and feedforward, trials {before} and {after}"),
        format!("Tracking error e and feedforward f of {text}, for each method."),
        vec![
            panel("(c)", "tracking error", "e [µm]", before, e),
            panel("(d)", "tracking error", "e [µm]", after, e),
            panel("(e)", "feedforward", "f [A]", before, f),
            panel("(f)", "feedforward", "f [A]", after, f),
        ],
    )
}

pub(super) fn friction(ctx: &Context, k: usize) -> Figure {
    let (before, after, text) = pair_text(ctx, k);
    let summary = &ctx.rec.summary;
    // The plant's friction in A needs its K_T: only where the truth is known.
    let k_t =
        truth::truth_of(&summary.plant_parameters, summary.settings.truth.as_ref()).map(|t| t.k_t);
    let panel = |tag: &str, j: usize| {
        let mut series = Vec::new();
        if let Some(s) = ctx.series(Method::PropPilc, j) {
            if let Some(k_t) = k_t {
                series.push(Series::line(
                    "rolling friction T_f/K_T (plant)",
                    BLACK,
                    zip(&s.t, &s.t_f, 1.0 / k_t),
                ));
            }
            if let Some(c) = &s.compensation {
                series.push(
                    Series::line(
                        "compensation θ₃ b_rf (Prop. P-ILC)",
                        method_colour(Method::PropPilc),
                        zip(&s.t, c, 1.0),
                    )
                    .dashed(),
                );
            }
        }
        Panel {
            title: titled(ctx, tag, "friction and compensation", j),
            x: Axis::new("time [s]").range(0.0..summary.settings.trial_length),
            y: Axis::new("current equivalent [A]"),
            series,
            ..Panel::default()
        }
    };
    let prop = summary.settings.methods.contains(&Method::PropPilc);
    ctx.figure(
        Kind::Friction(k + 1),
        &format!("rolling friction and its compensation, trials {before} and {after}"),
        format!(
            "{} in {text}.{}",
            match k_t {
                Some(k_t) => format!(
                    "The friction the plant produced (T_f/K_T, K_T = {k_t} N m/A) and proposed \
                     P-ILC's compensation θ₃ b_rf"
                ),
                None => "Proposed P-ILC's compensation θ₃ b_rf (the plant's own friction is not \
                         drawn: its K_T is not known; [truth] gives it)"
                    .into(),
            },
            if prop {
                ""
            } else {
                " Proposed P-ILC did not run, so there is no compensation to show."
            }
        ),
        vec![panel("(j)", before), panel("(k)", after)],
    )
}
