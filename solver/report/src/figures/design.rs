//! The figures drawn from the settings alone: Fig. 9 (gains of the learning filters), the
//! references (Fig. 10 / 13(a)) and the basis functions (Fig. 11).

use super::{reference_label, Context, Kind, BLACK};
use crate::plot::{Axis, Colour, Figure, Panel, Rule, Series};
use crate::ReportError;
use pilc::basis::b_rf;
use pilc::design::Design;
use pilc::reference::RefSignal;

/// Colours of successive references in the schedule.
const REFERENCE_COLOURS: [Colour; 4] = [
    Colour(20, 20, 20),
    Colour(214, 39, 40),
    Colour(148, 103, 189),
    Colour(140, 86, 75),
];
/// Fig. 9 draws |Q(1 - S_n P_n L)| down to this far below the lowest |1 - S_n P_n L| (Q reaches
/// 0, minus infinity in dB, at the Nyquist frequency).
const GAIN_FLOOR_BELOW_DB: f64 = 40.0;

/// `v` with `decimals` decimals and a true minus sign.
fn minus(v: f64, decimals: usize) -> String {
    format!("{v:.decimals$}").replace('-', "\u{2212}")
}

fn db(gain: f64) -> f64 {
    20.0 * gain.log10()
}

/// Fig. 9 from this frequency [Hz] (a trial of a few seconds has nothing below it) up to the
/// Nyquist frequency, at this many log-spaced frequencies.
const GAIN_FROM_HZ: f64 = 0.1;
const GAIN_POINTS: usize = 600;

/// Frequencies \[Hz\] of Fig. 9 and the gains there: (f, |1 - S_n P_n L|, |Q(1 - S_n P_n L)|).
pub fn gain_curves(design: &Design, ts: f64) -> Vec<(f64, f64, f64)> {
    let nyquist = 0.5 / ts;
    let lo = GAIN_FROM_HZ.min(nyquist / 100.0);
    (0..GAIN_POINTS)
        .map(|k| {
            let f = lo * (nyquist / lo).powf(k as f64 / (GAIN_POINTS - 1) as f64);
            let w = 2.0 * std::f64::consts::PI * f * ts;
            let spl = design.sp_freq_response(w) * design.l_freq_response(w);
            let e = (1.0 - spl.re).hypot(spl.im); // |1 - S_n P_n L|
            (f, e, design.q_freq_response(w).abs() * e)
        })
        .collect()
}

/// Fig. 9: Bode magnitude of 1 - S_n P_n L and Q(1 - S_n P_n L) [dB] over frequency [Hz].
pub(super) fn gain(ctx: &Context) -> Figure {
    let s = &ctx.rec.summary.settings;
    let design = ctx.design;
    let curves = gain_curves(design, s.design.ts);
    let plain: Vec<(f64, f64)> = curves.iter().map(|c| (c.0, db(c.1))).collect();
    let lowest = plain.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let floor = ((lowest - GAIN_FLOOR_BELOW_DB) / 20.0).floor() * 20.0;
    let filtered: Vec<(f64, f64)> = curves
        .iter()
        .map(|c| (c.0, db(c.2)))
        .filter(|p| p.1 >= floor)
        .collect();
    let max_db = db(design.max_gain);
    let f_lo = curves.first().map_or(GAIN_FROM_HZ, |c| c.0);
    let nyquist = 0.5 / s.design.ts;
    let panel = Panel {
        title: format!("N_Q = {}, Ts = {} ms", s.design.n_q, s.design.ts * 1e3),
        x: Axis::new("frequency [Hz]").log().range(f_lo..nyquist),
        y: Axis::new("gain [dB]"),
        // The dashed curve last, so that it shows where the two coincide.
        series: vec![
            Series::line("|Q(1 − SₙPₙL)|", Colour(214, 39, 40), filtered),
            Series::line("|1 − SₙPₙL|", Colour(31, 119, 180), plain).dashed(),
        ],
        h_rules: vec![
            Rule {
                value: 0.0,
                label: "0 dB".into(),
                colour: BLACK,
            },
            Rule {
                value: max_db,
                label: format!("eq. (12): max |Q(1 − SₙPₙL)| = {} dB", minus(max_db, 1)),
                colour: Colour(214, 39, 40),
            },
        ],
        ..Panel::default()
    };
    let verdict = if design.max_gain < 1.0 {
        "below 0 dB: the learning converges"
    } else {
        "not below 0 dB: eq. (12) does not guarantee convergence"
    };
    ctx.figure(
        Kind::Gain,
        "gain of 1 − SₙPₙL and Q(1 − SₙPₙL)",
        format!(
            "Bode magnitude. Eq. (12): max |Q(1 − SₙPₙL)| = {:.6} ({} dB), {verdict} \
             (N_Q = {}, Ts = {} s, up to the Nyquist frequency {nyquist} Hz; \
             |Q(1 − SₙPₙL)| drawn down to {} dB).",
            design.max_gain,
            minus(max_db, 1),
            s.design.n_q,
            s.design.ts,
            minus(floor, 0)
        ),
        vec![panel],
    )
}

/// Each distinct reference of the schedule, in order, sampled as the learner samples it.
fn sampled(ctx: &Context) -> Result<Vec<(String, RefSignal)>, ReportError> {
    let s = &ctx.rec.summary.settings;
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

/// One curve per reference: solid, dashed, solid, ... in the references' colours.
fn per_reference(
    refs: &[(String, RefSignal)],
    ts: f64,
    f: &dyn Fn(&RefSignal) -> Vec<f64>,
) -> Vec<Series> {
    refs.iter()
        .enumerate()
        .map(|(k, (name, sig))| {
            let pts = f(sig)
                .into_iter()
                .enumerate()
                .map(|(i, v)| (i as f64 * ts, v))
                .collect();
            let s = Series::line(reference_label(name), REFERENCE_COLOURS[k % 4], pts);
            if k % 2 == 1 {
                s.dashed()
            } else {
                s
            }
        })
        .collect()
}

fn time_axis(ctx: &Context) -> Axis {
    Axis::new("time [s]").range(0.0..ctx.rec.summary.settings.trial_length)
}

/// The references (Fig. 10 / 13(a)) and the basis functions (Fig. 11), from one sampling.
pub(super) fn references_and_basis(ctx: &Context) -> Result<(Figure, Figure), ReportError> {
    let refs = sampled(ctx)?;
    Ok((references(ctx, &refs), basis(ctx, &refs)))
}

fn references(ctx: &Context, refs: &[(String, RefSignal)]) -> Figure {
    let ts = ctx.rec.summary.settings.design.ts;
    let names: Vec<String> = refs.iter().map(|(n, _)| reference_label(n)).collect();
    ctx.figure(
        Kind::References,
        "position references",
        format!(
            "The references of the schedule, in its order: {}.",
            names.join(", ")
        ),
        vec![Panel {
            title: "position reference r".into(),
            x: time_axis(ctx),
            y: Axis::new("r [mm]"),
            series: per_reference(refs, ts, &|g| g.r.iter().map(|v| v * 1e3).collect()),
            ..Panel::default()
        }],
    )
}

fn basis(ctx: &Context, refs: &[(String, RefSignal)]) -> Figure {
    let s = &ctx.rec.summary.settings;
    let panel = |title: &str, y: &str, f: &dyn Fn(&RefSignal) -> Vec<f64>| Panel {
        title: title.into(),
        x: time_axis(ctx),
        y: Axis::new(y),
        series: per_reference(refs, s.design.ts, f),
        ..Panel::default()
    };
    let names = pilc::basis::BasisSet::proposed().parameter_names();
    ctx.figure(
        Kind::Basis,
        "basis functions of P-ILC",
        format!(
            "Psi(r) = [d²r/dt², dr/dt, b_rf] (eqs. 16, 18, 19) with x_mu = {} µm; \
             theta = [{}].",
            s.x_mu * 1e6,
            names.join(", ")
        ),
        vec![
            panel("(a) acceleration d²r/dt²", "d²r/dt² [m/s²]", &|g| {
                g.r_ddot.clone()
            }),
            panel("(b) velocity dr/dt", "dr/dt [mm/s]", &|g| {
                g.r_dot.iter().map(|v| v * 1e3).collect()
            }),
            panel("(c) rolling-friction basis b_rf", "b_rf [−]", &|g| {
                b_rf(&g.r, &g.r_dot, s.x_mu)
            }),
        ],
    )
}
