//! What the figures show: Fig. 9 as a Bode magnitude in dB over Hz, axes fitted to the data,
//! the paper's figure numbers per case, a signals and a friction figure for every reference
//! change, legend swatches with the curves' line style, and only characters the font has.

use std::path::Path;

use pilc::config::{Config, Method, Phase};
use pilc::design::Design;
use pilc::plant::EmbeddedPlant;
use pilc::run_folder::RunFolder;
use pilc::schedule::run_schedule;
use pilc_report::axis;
use pilc_report::chart::ranges;
use pilc_report::figures::figures;
use pilc_report::plot::{Axis, Colour, Figure, Panel, Series};
use pilc_report::text::has_glyph;

use crate::{find, ids, png_image};

fn schedule(case: u32, phases: &[(&str, usize)]) -> Config {
    let mut c = Config::case(case).unwrap();
    c.schedule = phases
        .iter()
        .map(|(r, n)| Phase {
            reference: r.to_string(),
            trials: *n,
        })
        .collect();
    c
}

fn run(dir: &Path, config: &Config) -> Vec<Figure> {
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    run_schedule(config, &mut plant, |_| {})
        .unwrap()
        .write(dir)
        .unwrap();
    figures(&RunFolder::open(dir).unwrap()).unwrap()
}

#[test]
fn fig9_is_a_bode_magnitude_in_db_over_hz() {
    let d = tempfile::tempdir().unwrap();
    let config = schedule(1, &[("ref1", 1)]);
    let figs = run(d.path(), &config);
    let fig = find(&figs, "fig09");
    assert!(fig.title.starts_with("Fig. 9:"), "{}", fig.title);
    let p = &fig.panels[0];
    assert!(p.x.log && !p.y.log, "log frequency, linear dB");
    assert_eq!(p.x.label, "frequency [Hz]");
    assert_eq!(p.y.label, "gain [dB]");
    let design = Design::new(&config.nominal, &config.design).unwrap();
    let nyquist = 0.5 / config.design.ts;
    let x = p.x.range.as_ref().unwrap();
    assert_eq!((x.start, x.end), (0.1, nyquist), "0.1 Hz up to Nyquist");
    // |1 - SPL| and |Q(1 - SPL)| in dB at the figure's frequencies, from the design's own
    // frequency responses (the same formula: equal to the last bit).
    let plain = p.series.iter().find(|s| s.label == "|1 − SₙPₙL|").unwrap();
    let with_q = p
        .series
        .iter()
        .find(|s| s.label == "|Q(1 − SₙPₙL)|")
        .unwrap();
    let gain = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f * config.design.ts;
        let spl = design.sp_freq_response(w) * design.l_freq_response(w);
        let e = (1.0 - spl.re).hypot(spl.im);
        (
            20.0 * e.log10(),
            20.0 * (design.q_freq_response(w).abs() * e).log10(),
        )
    };
    assert!(
        plain.points.len() >= 500,
        "{} frequencies",
        plain.points.len()
    );
    for &(f, db) in &plain.points {
        assert_eq!(db, gain(f).0, "|1 - SPL| at {f} Hz");
    }
    for &(f, db) in &with_q.points {
        assert_eq!(db, gain(f).1, "|Q(1 - SPL)| at {f} Hz");
    }
    // Log-spaced, from the first frequency to Nyquist.
    let f: Vec<f64> = plain.points.iter().map(|q| q.0).collect();
    assert!((f[0] - 0.1).abs() < 1e-12 && (f[f.len() - 1] - nyquist).abs() < 1e-9);
    let ratio = f[1] / f[0];
    assert!(f.windows(2).all(|w| (w[1] / w[0] - ratio).abs() < 1e-9));
    let rules: Vec<f64> = p.h_rules.iter().map(|r| r.value).collect();
    assert_eq!(rules, vec![0.0, 20.0 * design.max_gain.log10()]);
    // Eq. (12) holds for the defaults: the maximum is below 0 dB (-33 dB, docs/protocol.md).
    assert!(rules[1] < -30.0 && rules[1] > -36.0, "{rules:?}");
}

/// Share of the axis that the values span (log axes in decades).
fn fill(values: &[f64], r: &std::ops::Range<f64>, log: bool) -> f64 {
    let t = |v: f64| if log { v.log10() } else { v };
    let vals: Vec<f64> = values
        .iter()
        .copied()
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .map(t)
        .collect();
    let (lo, hi) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    assert!(
        lo >= t(r.start) - 1e-9 && hi <= t(r.end) + 1e-9,
        "data [{lo}, {hi}] outside the axis {r:?}"
    );
    (hi - lo) / (t(r.end) - t(r.start))
}

#[test]
fn axes_are_fitted_to_the_data() {
    let d = tempfile::tempdir().unwrap();
    let figs = run(d.path(), &schedule(1, &[("ref1", 2), ("ref2", 2)]));
    for fig in &figs {
        for p in &fig.panels {
            let (xs, ys) = ranges(p);
            let y: Vec<f64> = p
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.1))
                .chain(p.h_rules.iter().map(|r| r.value))
                .collect();
            if y.is_empty() {
                continue;
            }
            // 5 % padding either side leaves the data 1 / 1.1 = 91 % of a fitted axis; a
            // flat curve (theta after convergence) is the exception a 2x log span allows.
            let share = fill(&y, &ys, p.y.log);
            assert!(
                share > 0.9 || (p.y.log && share > 0.4),
                "{} / {}: the data fill {:.0} % of the y axis {ys:?}",
                fig.id,
                p.title,
                share * 100.0
            );
            let x: Vec<f64> = p
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.0))
                .collect();
            let share = fill(&x, &xs, p.x.log);
            assert!(share > 0.7, "{} / {}: x share {share}", fig.id, p.title);
        }
    }
}

#[test]
fn case_2_carries_the_papers_fig_13_numbers() {
    let d = tempfile::tempdir().unwrap();
    let figs = run(d.path(), &schedule(2, &[("ref3", 2), ("ref4", 1)]));
    assert_eq!(
        ids(&figs),
        [
            "fig09",
            "fig13a",
            "basis",
            "fig13b",
            "fig13c",
            "signals-1",
            "theta",
            "friction-1"
        ]
    );
    assert_eq!(
        find(&figs, "fig13b").title,
        "Fig. 13(b): RMS error against trial (Case 2)"
    );
    assert!(find(&figs, "fig13a").title.starts_with("Fig. 13(a):"));
    assert!(find(&figs, "fig13c").title.starts_with("Fig. 13(c):"));
    for f in &figs {
        assert!(
            !f.title.starts_with("Fig. 12") && !f.title.starts_with("Fig. 10"),
            "{}",
            f.title
        );
    }
    assert!(find(&figs, "signals-1")
        .title
        .ends_with("(Case 2; drawn as Fig. 12(c)-(f))"));
}

#[test]
fn every_reference_change_gets_its_signals_and_friction_figures() {
    let d = tempfile::tempdir().unwrap();
    let config = schedule(1, &[("ref1", 2), ("ref2", 1), ("ref1", 1)]);
    let figs = run(d.path(), &config);
    assert_eq!(
        ids(&figs),
        [
            "fig09",
            "references",
            "basis",
            "rms",
            "max-error",
            "signals-1",
            "signals-2",
            "theta",
            "friction-1",
            "friction-2"
        ],
        "back to ref1: not the paper's Case 1"
    );
    for (id, before, after) in [("signals-1", 2, 3), ("signals-2", 3, 4)] {
        let f = find(&figs, id);
        assert!(
            f.title.contains(&format!("trials {before} and {after}")),
            "{}",
            f.title
        );
        let trials = [before, after, before, after];
        for (p, j) in f.panels.iter().zip(trials) {
            assert!(p.title.ends_with(&format!("trial {j}")), "{}", p.title);
            assert_eq!(p.series.len(), Method::PAPER.len(), "{}", p.title);
        }
    }
    let f = find(&figs, "friction-2");
    assert!(f.panels[1].title.ends_with("trial 4"));
    assert_eq!(f.panels[1].series.len(), 2, "friction and compensation");
    let rules: Vec<f64> = find(&figs, "rms").panels[0]
        .v_rules
        .iter()
        .map(|r| r.value)
        .collect();
    assert_eq!(rules, vec![2.5, 3.5]);
}

/// Columns of row `y` holding colour `c`, as runs (start, length).
fn runs(img: &image::RgbImage, y: u32, c: Colour) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = Vec::new();
    for x in 0..img.width() {
        if img.get_pixel(x, y).0 == [c.0, c.1, c.2] {
            match out.last_mut() {
                Some((s, n)) if *s + *n == x => *n += 1,
                _ => out.push((x, 1)),
            }
        }
    }
    out
}

#[test]
fn legend_swatches_show_the_line_style() {
    let (solid, dashed) = (Colour(0, 90, 200), Colour(200, 40, 0));
    let flat = |y: f64| (0..50).map(|k| (k as f64, y)).collect::<Vec<_>>();
    let fig = Figure {
        id: "legend".into(),
        title: "legend".into(),
        caption: String::new(),
        panels: vec![Panel {
            title: "two lines".into(),
            x: Axis::new("x"),
            y: Axis::new("y"),
            series: vec![
                Series::line("solid", solid, flat(0.0)),
                Series::line("dashed", dashed, flat(1.0)).dashed(),
            ],
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (700, 360),
    };
    let img = png_image(&fig);
    // The legend rows: rows where the colour spans a short stretch (the curves cross the plot).
    let swatch = |c: Colour| {
        (0..img.height())
            .map(|y| runs(&img, y, c))
            .filter(|r| !r.is_empty())
            .find(|r| {
                let span = r.last().map_or(0, |(s, n)| s + n) - r[0].0;
                span < 120
            })
            .unwrap_or_else(|| panic!("no legend swatch of {c:?}"))
    };
    let s = swatch(solid);
    assert_eq!(s.len(), 1, "a solid swatch is one stroke: {s:?}");
    let d = swatch(dashed);
    assert_eq!(d.len(), 3, "a dashed swatch shows three dashes: {d:?}");
    // The curves themselves: the dashed one is broken along the plot, the solid one is not.
    let longest = |c: Colour| {
        (0..img.height())
            .map(|y| runs(&img, y, c).into_iter().map(|r| r.1).max().unwrap_or(0))
            .max()
            .unwrap()
    };
    assert!(longest(solid) > 1000, "solid curve across the plot");
    assert!(longest(dashed) < 40, "dashes of 8 px at 1x");
}

#[test]
fn every_character_of_the_figures_is_in_the_font() {
    let d = tempfile::tempdir().unwrap();
    let mut texts: Vec<String> = Vec::new();
    for (case, phases) in [
        (1, vec![("ref1", 2), ("ref2", 1)]),
        (2, vec![("ref3", 1), ("ref4", 1)]),
        (3, vec![("ref5", 1), ("ref6", 1)]),
    ] {
        let dir = d.path().join(format!("case{case}"));
        for f in run(&dir, &schedule(case, &phases)) {
            texts.push(f.title.clone());
            for p in &f.panels {
                texts.extend([p.title.clone(), p.x.label.clone(), p.y.label.clone()]);
                texts.extend(p.series.iter().map(|s| s.label.clone()));
                texts.extend(p.v_rules.iter().chain(&p.h_rules).map(|r| r.label.clone()));
            }
        }
    }
    // Tick labels: minus signs, decimals, exponents.
    for v in [-12.5, 0.0, 3.0, 1e-8, 2e-5, 5e6, 0.2] {
        texts.push(axis::linear_label(v, 0.5));
        texts.push(axis::log_label(v.abs().max(1e-9)));
    }
    for t in &texts {
        for c in t.chars().filter(|c| *c != ' ') {
            assert!(
                has_glyph(c),
                "`{c}` ({:?}) of `{t}` is not in DejaVu Sans",
                c as u32
            );
        }
    }
}

#[test]
fn a_run_without_signals_gets_no_empty_signal_figures() {
    let d = tempfile::tempdir().unwrap();
    let config = schedule(1, &[("ref1", 2), ("ref2", 1)]);
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    run_schedule(&config, &mut plant, |_| {})
        .unwrap()
        .write_as(d.path(), pilc::run_folder::SignalFormat::None)
        .unwrap();
    let rec = RunFolder::open(d.path()).unwrap();
    let figs = figures(&rec).unwrap();
    assert_eq!(
        ids(&figs),
        ["fig09", "fig10", "fig11", "fig12a", "fig12b", "fig12g-i"]
    );
    pilc_report::write_report(d.path()).unwrap();
    let html = std::fs::read_to_string(d.path().join("report.html")).unwrap();
    assert!(html.contains("--signals none"), "the page says why");
}
