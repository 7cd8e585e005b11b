//! The integration tests of pilc-report, in one binary: the figures of a run ([`figures`]), its
//! report files and page ([`report`]), a sweep's page ([`sweep_page`]) and the text set in the
//! PNGs ([`text`]).

mod figures;
mod report;
mod sweep_page;
mod text;

use pilc_report::plot::Figure;
use pilc_report::render::{render_png, PNG_SCALE};

/// The file stems of `figs`, in their order.
fn ids(figs: &[Figure]) -> Vec<&str> {
    figs.iter().map(|f| f.id.as_str()).collect()
}

/// The figure of file stem `id`; a missing one fails the test, naming those there are.
fn find<'a>(figs: &'a [Figure], id: &str) -> &'a Figure {
    figs.iter()
        .find(|f| f.id == id)
        .unwrap_or_else(|| panic!("no figure {id} in {:?}", ids(figs)))
}

/// `fig` drawn as the report's PNG (at the default scale), decoded.
fn png_image(fig: &Figure) -> image::RgbImage {
    image::load_from_memory(&render_png(fig, PNG_SCALE).unwrap())
        .unwrap()
        .to_rgb8()
}
