//! The report of a run: every figure as a valid SVG of the size its layout asks for and a PNG of
//! twice that by default, in the methods' colours, and a page that lists the settings and trials
//! and links only files that exist. Built from the run folder alone, so `pilc report DIR` gives
//! the same files.

use std::path::Path;

use pilc::config::{Config, Method, Phase};
use pilc::plant::EmbeddedPlant;
use pilc::run_folder::RunFolder;
use pilc::schedule::{run_schedule, RunOutput};
use pilc_report::figures::{figures, method_colour};
use pilc_report::render::PNG_SCALE;
use pilc_report::{write_report, write_report_with, ReportOptions, FIGURES_DIR};

/// The paper's figures in the paper's order.
const FIGURE_IDS: [&str; 8] = [
    "fig09", "fig10", "fig11", "fig12a", "fig12b", "fig12c-f", "fig12g-i", "fig12j-k",
];

/// Case 1 cut to 2 trials on ref1 and 1 on ref2 (a reference change, few trials).
fn short_config() -> Config {
    let mut c = Config::case(1).unwrap();
    c.schedule = vec![
        Phase {
            reference: "ref1".into(),
            trials: 2,
        },
        Phase {
            reference: "ref2".into(),
            trials: 1,
        },
    ];
    c
}

fn short_run(dir: &Path) -> RunOutput {
    let config = short_config();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let outcome = run_schedule(&config, &mut plant, |_| {}).unwrap();
    outcome.write(dir).unwrap();
    outcome
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "PNG too short");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "IHDR first");
    let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    (be(16), be(20))
}

/// Value of attribute `name` in the first tag of an SVG document.
fn svg_attr(svg: &str, name: &str) -> String {
    let tag_end = svg.find('>').expect("a first tag");
    let tag = &svg[..tag_end];
    assert!(tag.starts_with("<svg"), "root element is svg: {tag}");
    let key = format!(" {name}=\"");
    let at = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    tag[at..].split('"').next().unwrap().to_string()
}

fn has_colour(img: &image::RgbImage, c: plotters::style::RGBColor) -> bool {
    img.pixels().any(|p| p.0 == [c.0, c.1, c.2])
}

/// Every `src="..."` and `href="..."` of the page.
fn links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(at) = rest.find(key) {
            rest = &rest[at + key.len()..];
            out.push(rest.split('"').next().unwrap().to_string());
        }
    }
    out
}

#[test]
fn every_figure_is_a_valid_png_and_svg_of_its_size() {
    let d = tempfile::tempdir().unwrap();
    short_run(d.path());
    let files = write_report(d.path()).unwrap();
    let rec = RunFolder::open(d.path()).unwrap();
    let figs = figures(&rec).unwrap();
    let ids: Vec<&str> = figs.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, FIGURE_IDS);
    assert_eq!(files.images.len(), 2 * FIGURE_IDS.len());

    assert_eq!(PNG_SCALE, 2, "PNGs at twice the figure's size by default");
    for fig in &figs {
        let (w, h) = fig.size();
        let (pw, ph) = (w * PNG_SCALE, h * PNG_SCALE);
        let png_path = d.path().join(FIGURES_DIR).join(format!("{}.png", fig.id));
        let png = std::fs::read(&png_path).unwrap();
        assert_eq!(png_size(&png), (pw, ph), "{}", fig.id);
        let img = image::load_from_memory(&png)
            .unwrap_or_else(|e| panic!("{} does not decode: {e}", fig.id))
            .to_rgb8();
        assert_eq!(img.dimensions(), (pw, ph));
        let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        // Axes, grid, text and curves: far more than a blank or nearly blank image.
        assert!(
            ink > (pw * ph / 50) as usize,
            "{}: only {ink} non-white pixels",
            fig.id
        );

        let svg =
            std::fs::read_to_string(d.path().join(FIGURES_DIR).join(format!("{}.svg", fig.id)))
                .unwrap();
        assert_eq!(svg_attr(&svg, "width"), w.to_string(), "{}", fig.id);
        assert_eq!(svg_attr(&svg, "height"), h.to_string(), "{}", fig.id);
        assert!(svg.trim_end().ends_with("</svg>"), "{}: complete", fig.id);
        assert!(svg.contains(&fig.title), "{}: title drawn", fig.id);
        for p in &fig.panels {
            assert!(
                svg.contains(&p.x.label),
                "{}: x label {}",
                fig.id,
                p.x.label
            );
            assert!(
                svg.contains(&p.y.label),
                "{}: y label {}",
                fig.id,
                p.y.label
            );
        }
        let curves = fig.panels.iter().map(|p| p.series.len()).sum::<usize>();
        assert!(
            svg.matches("<polyline").count() >= curves,
            "{}: {curves} curves drawn",
            fig.id
        );
    }
}

#[test]
fn a_method_has_the_same_colour_in_every_figure() {
    let d = tempfile::tempdir().unwrap();
    short_run(d.path());
    write_report(d.path()).unwrap();
    let load = |id: &str| {
        image::open(d.path().join(FIGURES_DIR).join(format!("{id}.png")))
            .unwrap()
            .to_rgb8()
    };
    for id in ["fig12a", "fig12b", "fig12c-f"] {
        let img = load(id);
        for m in Method::PAPER {
            assert!(has_colour(&img, method_colour(m)), "{id}: {m:?}");
        }
    }
    let theta = load("fig12g-i");
    assert!(has_colour(&theta, method_colour(Method::ConvPilc)));
    assert!(has_colour(&theta, method_colour(Method::PropPilc)));
    assert!(
        !has_colour(&theta, method_colour(Method::SIlc)),
        "S-ILC has no theta"
    );
    assert!(has_colour(
        &load("fig12j-k"),
        method_colour(Method::PropPilc)
    ));
}

#[test]
fn the_page_lists_settings_trials_and_links_only_existing_files() {
    let d = tempfile::tempdir().unwrap();
    let outcome = short_run(d.path());
    let files = write_report(d.path()).unwrap();
    let html = std::fs::read_to_string(&files.html).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));

    let linked = links(&html);
    assert!(linked.len() >= 3 * FIGURE_IDS.len(), "{linked:?}");
    for l in &linked {
        assert!(!l.contains("://"), "offline page links {l}");
        assert!(d.path().join(l).is_file(), "{l} does not exist");
    }
    // The figures appear in the paper's order.
    let at: Vec<usize> = FIGURE_IDS
        .iter()
        .map(|id| html.find(&format!("id=\"{id}\"")).expect(id))
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{at:?}");

    for needle in [
        "embedded model crate",
        "N_Q = 16",
        &format!("{:.6}", outcome.summary.convergence.max_gain),
        "trials 1-2: Ref. 1; trial 3: Ref. 2",
        "paper&#39;s least squares, eq. (23b)",
        "Ts = 0.001 s",
        "Controller",
        "The run completed",
    ] {
        assert!(html.contains(needle), "`{needle}` missing");
    }
    // Settings in words, not serialised data.
    let settings = &html[html.find("<h2>Settings").unwrap()..html.find("<h3>").unwrap()];
    assert!(
        !settings.contains('{') && !settings.contains("&quot;"),
        "{settings}"
    );
    // One row per trial with each method's RMS in um.
    for t in outcome.summary.methods.values().flat_map(|m| &m.trials) {
        let cell = format!("<td>{:.4}</td>", t.rms_m * 1e6);
        assert!(
            html.contains(&cell),
            "trial {} {:?}: {cell}",
            t.trial,
            t.method
        );
    }
    assert_eq!(html.matches("<tr><td>").count(), 3, "three trial rows");
}

#[test]
fn a_cut_short_run_says_so() {
    let d = tempfile::tempdir().unwrap();
    let config = short_config();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let mut outcome = run_schedule(&config, &mut plant, |_| {}).unwrap();
    // As run_schedule leaves it when trial 3 fails: trials 1 and 2 kept, the reason recorded.
    for m in outcome.summary.methods.values_mut() {
        m.trials.retain(|t| t.trial < 3);
    }
    outcome.series.retain(|(_, j), _| *j < 3);
    outcome.summary.completed = false;
    outcome.summary.error = Some("trial 3, t = 1.234 s: fmi2DoStep returned Discard".into());
    outcome.write(d.path()).unwrap();
    let files = write_report(d.path()).unwrap();
    let html = std::fs::read_to_string(files.html).unwrap();
    assert!(html.contains("The run was cut short"), "banner");
    assert!(html.contains("after 2 of 3 trials"));
    assert!(html.contains("trial 3, t = 1.234 s: fmi2DoStep returned Discard"));
    assert!(!html.contains("The run completed"));
    assert_eq!(
        html.matches("<tr><td>").count(),
        2,
        "only the finished trials"
    );
}

#[test]
fn the_png_scale_is_an_option_and_a_rebuild_leaves_no_stale_figure() {
    let d = tempfile::tempdir().unwrap();
    short_run(d.path());
    let stale = d.path().join(FIGURES_DIR).join("fig99.png");
    std::fs::create_dir_all(stale.parent().unwrap()).unwrap();
    std::fs::write(&stale, b"from an older report").unwrap();
    let opts = ReportOptions {
        png_scale: 3,
        threads: 1,
    };
    write_report_with(d.path(), &opts).unwrap();
    assert!(!stale.exists(), "figures/ holds this report's files only");
    let rec = RunFolder::open(d.path()).unwrap();
    let fig = &figures(&rec).unwrap()[0];
    let png = std::fs::read(d.path().join(FIGURES_DIR).join(format!("{}.png", fig.id))).unwrap();
    let (w, h) = fig.size();
    assert_eq!(png_size(&png), (3 * w, 3 * h));
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| !n.starts_with('.')),
        "no temporary folder left: {names:?}"
    );
}
