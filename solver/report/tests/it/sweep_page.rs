//! The sweep's summary page from real sweep folders (Case 1 on the embedded plant): heat maps
//! that hold the table's values, RMS figures per varied setting drawn as the sweep's shape asks,
//! failed runs listed with their error, an interrupted sweep said so, the page and its figures
//! replaced whole, and a heat map's cells painted where and as they should be.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use pilc::config::{Config, Method};
use pilc::plant::EmbeddedPlant;
use pilc::run_folder::Summary;
use pilc::schedule::run_schedule;
use pilc::sweep::{Runner, Sweep, SweepSpec};
use pilc_report::heat::NO_VALUE;
use pilc_report::plot::{Axis, Figure, HeatMap, Palette, Panel, Series, Stroke};
use pilc_report::sweep::{sweep_figures, write_sweep_page, SweepPageError, SweepTable};

use crate::{find, png_image};

/// A runner from a function of the config (no state kept between runs).
struct FnRunner<F>(F);

impl<F: Fn(&Config) -> Result<Summary, std::io::Error> + Sync> Runner for FnRunner<F> {
    type Worker = ();
    type Error = std::io::Error;
    fn worker(&self) {}
    fn run(&self, _: &mut (), config: &Config) -> Result<Summary, std::io::Error> {
        (self.0)(config)
    }
}

/// Case 1 varied as `vary` (TOML), run into `dir`; runs whose T_c is `fail_at` fail with an
/// error; the sweep stops taking runs after `stop_after` of them.
fn sweep(dir: &Path, vary: &str, fail_at: Option<f64>, stop_after: Option<usize>) {
    let spec_path = dir.with_extension("toml");
    std::fs::write(&spec_path, format!("case = 1\n{vary}")).unwrap();
    let sweep = Sweep::new(&SweepSpec::from_file(&spec_path).unwrap()).unwrap();
    let stop = AtomicBool::new(false);
    let started = AtomicUsize::new(0);
    let runner = FnRunner(|c: &Config| {
        if stop_after.is_some_and(|n| started.fetch_add(1, Ordering::SeqCst) + 1 >= n) {
            stop.store(true, Ordering::SeqCst);
        }
        if fail_at.is_some_and(|t| c.plant.t_c == Some(t)) {
            return Err(std::io::Error::other(
                "plant: fmi2DoStep <failed> at t = 0.5 s",
            ));
        }
        let mut plant = EmbeddedPlant::new(&c.plant).map_err(std::io::Error::other)?;
        run_schedule(c, &mut plant, |_| {})
            .map(|r| r.summary)
            .map_err(std::io::Error::other)
    });
    // One thread: `stop_after` then stops at a known run.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| sweep.execute(dir, None, false, &runner, &stop, &|_, _| {}))
        .unwrap();
}

fn heat(f: &Figure, panel: usize) -> &HeatMap {
    f.panels[panel].series[0].heat.as_ref().expect("a heat map")
}

const GRID: &str = "[vary]\nT_c = [2.0, 3.2, 4.8]\nx_region = [6e-6, 14e-6]\n";

#[test]
fn a_grid_gets_heat_maps_holding_the_tables_values() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("grid");
    sweep(&dir, GRID, None, None);
    let files = write_sweep_page(&dir).unwrap();
    let table = SweepTable::read(&dir).unwrap();
    assert_eq!(table.rows.len(), 6 * 3, "6 runs x 3 methods");
    let figs = sweep_figures(&table);
    let ids: Vec<&str> = figs.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["heatmap", "rms-T_c", "rms-x_region"]);

    // The table's values, by (method, T_c, x_region): RMS [m] after trials 5, 6, 10.
    let mut rms: BTreeMap<(Method, u64, u64), Vec<Option<f64>>> = BTreeMap::new();
    for r in &table.rows {
        let key = (r.method, r.values[0].to_bits(), r.values[1].to_bits());
        rms.insert(key, r.rms.clone());
    }
    let at = |m, tc: f64, xr: f64, k: usize| rms[&(m, tc.to_bits(), xr.to_bits())][k].unwrap();
    let map = find(&figs, "heatmap");
    assert_eq!(map.panels.len(), 3);
    let prop = heat(map, 0);
    assert_eq!(prop.xs, vec![2.0, 3.2, 4.8]);
    // x_region shown in units of 1e-6 m.
    assert!((prop.ys[0] - 6.0).abs() < 1e-12 && (prop.ys[1] - 14.0).abs() < 1e-12);
    assert!(
        map.panels[0].y.label.contains("×10⁻⁶"),
        "{}",
        map.panels[0].y.label
    );
    assert_eq!(prop.palette, Palette::Sequential);
    let (silc, conv) = (heat(map, 1), heat(map, 2));
    assert_eq!(silc.palette, Palette::Diverging { centre: 1.0 });
    for (row, &xr) in [6e-6, 14e-6].iter().enumerate() {
        for (col, &tc) in [2.0, 3.2, 4.8].iter().enumerate() {
            let p10 = at(Method::PropPilc, tc, xr, 2);
            // One run per cell: the values themselves, bitwise (x 1e6 for um).
            assert_eq!(prop.values[row][col], Some(p10 * 1e6));
            let r6 = at(Method::PropPilc, tc, xr, 1) / at(Method::SIlc, tc, xr, 1);
            assert_eq!(silc.values[row][col], Some(r6));
            let r10 = p10 / at(Method::ConvPilc, tc, xr, 2);
            assert_eq!(conv.values[row][col], Some(r10));
        }
    }
    // On a 2 x 3 grid each value of T_c has two runs: the median and the worst of them.
    let f = find(&figs, "rms-T_c");
    assert_eq!(f.panels.len(), 3);
    let after10 = &f.panels[2];
    let prop_med = after10
        .series
        .iter()
        .find(|s| s.label == "Prop. P-ILC")
        .unwrap();
    let (a, b) = (
        at(Method::PropPilc, 3.2, 6e-6, 2),
        at(Method::PropPilc, 3.2, 14e-6, 2),
    );
    assert_eq!(prop_med.points[1].0, 3.2);
    let median = 0.5 * (a * 1e6 + b * 1e6);
    assert!((prop_med.points[1].1 - median).abs() <= 1e-12 * median);
    let worst: Vec<&Series> = (after10.series.iter())
        .filter(|s| s.label.is_empty() && s.stroke == Stroke::Dashed)
        .collect();
    assert_eq!(worst.len(), 3, "a dashed worst curve per method");
    assert!(worst
        .iter()
        .any(|s| s.points[1].1 == (a * 1e6).max(b * 1e6)));

    // Every figure as SVG and PNG at twice its size, the page pointing at each.
    let html = std::fs::read_to_string(&files.html).unwrap();
    assert_eq!(files.images.len(), 6);
    for f in &figs {
        assert!(html.contains(&format!("figures/{}.svg", f.id)), "{}", f.id);
        let png = dir.join("figures").join(format!("{}.png", f.id));
        let img = image::open(&png).unwrap();
        let (w, h) = f.size();
        assert_eq!((img.width(), img.height()), (2 * w, 2 * h), "{}", f.id);
        let svg = std::fs::read_to_string(dir.join("figures").join(format!("{}.svg", f.id)));
        assert!(svg.unwrap().starts_with("<svg"), "{}", f.id);
    }
    assert!(html.contains("Every run of this folder finished"));
    assert!(html.contains("None: every run finished"));
}

#[test]
fn failed_runs_are_listed_with_their_error_and_left_grey() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("failing");
    sweep(&dir, GRID, Some(3.2), None);
    let files = write_sweep_page(&dir).unwrap();
    let html = std::fs::read_to_string(&files.html).unwrap();
    let section = &html[html.find("id=failed").unwrap()..];
    // Runs 2 and 3 (T_c = 3.2 with each x_region), with the error escaped for HTML.
    assert!(section.contains("2 runs"), "{section}");
    for run in ["<td>2</td>", "<td>3</td>"] {
        assert!(section.contains(run), "{run} in {section}");
    }
    assert_eq!(
        section
            .matches("plant: fmi2DoStep &lt;failed&gt; at t = 0.5 s")
            .count(),
        2
    );
    assert!(!html.contains("<failed>"));
    let figs = sweep_figures(&SweepTable::read(&dir).unwrap());
    let map = find(&figs, "heatmap");
    for panel in 0..3 {
        let h = heat(map, panel);
        for row in 0..2 {
            assert_eq!(h.values[row][1], None, "T_c = 3.2 failed");
            assert!(h.values[row][0].is_some() && h.values[row][2].is_some());
        }
    }
    // No point for a failed run in the RMS figures.
    let f = find(&figs, "rms-x_region");
    for s in &f.panels[0].series {
        assert!(s.points.iter().all(|p| p.1.is_finite()), "{}", s.label);
    }
}

#[test]
fn random_samples_are_scattered_and_one_setting_is_a_curve() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("random");
    let vary = "samples = 4\nseed = 7\n[vary]\nT_c = { uniform = [2.0, 4.0] }\n\
                x_region = { uniform = [5e-6, 20e-6] }\n";
    sweep(&dir, vary, None, None);
    let figs = sweep_figures(&SweepTable::read(&dir).unwrap());
    let ids: Vec<&str> = figs.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["rms-T_c", "rms-x_region"], "4 draws are no grid");
    for f in &figs {
        for s in &f.panels[0].series {
            assert_eq!(s.stroke, Stroke::None, "{}: markers only", s.label);
            assert_eq!(s.points.len(), 4);
            assert!(s.points.windows(2).all(|w| w[0].0 <= w[1].0));
        }
    }
    let dir = tmp.path().join("one");
    sweep(&dir, "[vary]\nx_mu = [3e-6, 5e-6, 7e-6]\n", None, None);
    let figs = sweep_figures(&SweepTable::read(&dir).unwrap());
    let ids: Vec<&str> = figs.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["rms-x_mu"]);
    let s = &figs[0].panels[0].series;
    assert_eq!(s.len(), 3, "one curve per method, no worst curves");
    assert!(s
        .iter()
        .all(|s| s.stroke == Stroke::Solid && s.points.len() == 3));
}

#[test]
fn an_interrupted_sweep_says_so_and_a_second_page_replaces_the_first_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cut");
    sweep(&dir, GRID, None, Some(2));
    let html = std::fs::read_to_string(write_sweep_page(&dir).unwrap().html).unwrap();
    assert!(html.contains("Incomplete:</b> 2 runs"), "{html}");
    // A file of an earlier page goes; no scratch folder or temporary file stays.
    let stale = dir.join("figures").join("rms-old.svg");
    std::fs::write(&stale, "<svg/>").unwrap();
    write_sweep_page(&dir).unwrap();
    assert!(!stale.exists());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["figures", "index.html", "results.csv", "runs", "sweep.json"]
    );
}

#[test]
fn a_table_without_its_columns_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("grid");
    sweep(&dir, "[vary]\nT_c = [2.0, 3.2]\n", None, None);
    let csv = dir.join("results.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&csv, text.replacen("rms_m_6", "rms_6", 1)).unwrap();
    let e = write_sweep_page(&dir).unwrap_err();
    assert!(
        matches!(&e, SweepPageError::Format { message, .. } if message.contains("`rms_m_6`")),
        "{e}"
    );
    assert!(!dir.join("index.html").exists());
    std::fs::remove_file(dir.join("sweep.json")).unwrap();
    let e = write_sweep_page(&dir).unwrap_err();
    assert!(e.to_string().contains("sweep.json"), "{e}");
}

#[test]
fn a_heat_map_paints_each_cell_its_colour_with_y_upwards() {
    let map = HeatMap {
        xs: vec![1.0, 2.0],
        ys: vec![10.0, 20.0],
        // Bottom row (y = 10): 1 and 100; top row (y = 20): 10 and none.
        values: vec![vec![Some(1.0), Some(100.0)], vec![Some(10.0), None]],
        palette: Palette::Sequential,
        log: true,
        annotate: false,
    };
    let range = map.colour_range().unwrap();
    let colours = [
        map.colour_of(Some(1.0), Some(&range)),
        map.colour_of(Some(100.0), Some(&range)),
        map.colour_of(Some(10.0), Some(&range)),
        NO_VALUE,
    ];
    let fig = Figure {
        id: "heat".into(),
        title: "heat".into(),
        caption: String::new(),
        panels: vec![Panel {
            title: "cells".into(),
            x: Axis::new("x"),
            y: Axis::new("y"),
            series: vec![Series::heat_map("value", map)],
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (600, 500),
    };
    let img = png_image(&fig);
    // Each cell's colour: its pixels' count and centre.
    let centre = |c: pilc_report::plot::Colour| {
        let (mut n, mut sx, mut sy) = (0u64, 0u64, 0u64);
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 == [c.0, c.1, c.2] {
                n += 1;
                sx += u64::from(x);
                sy += u64::from(y);
            }
        }
        assert!(n > 20_000, "{c:?}: {n} pixels");
        (sx / n, sy / n)
    };
    let hues = |y: u32| {
        let mut seen: Vec<[u8; 3]> = (0..img.width())
            .map(|x| img.get_pixel(x, y).0)
            .filter(|p| p[0] != p[1] || p[1] != p[2])
            .collect();
        seen.sort();
        seen.dedup();
        seen.len()
    };
    let [low, high, mid, none] = colours.map(centre);
    assert!(
        hues(low.1 as u32) <= 3,
        "a row through the cells: their colours alone"
    );
    // Columns by x, rows with y upwards (the top row higher in the image).
    assert!(
        low.0 < high.0 && mid.0 < none.0,
        "{low:?} {high:?} {mid:?} {none:?}"
    );
    assert!(
        low.1 > mid.1 && high.1 > none.1,
        "{low:?} {high:?} {mid:?} {none:?}"
    );
    // The colour bar: above the top row of cells, a row of many colours (the palette), where
    // a row through the cells holds two colours.
    assert!(
        (0..mid.1 as u32).any(|y| hues(y) >= 100),
        "no colour bar above the cells"
    );
}
