//! Figures as data ([`Figure`], [`Panel`], [`Series`]) and their rendering to SVG and PNG. Both
//! files come from one drawing ([`crate::chart`]) on two canvases: plotters' SVG backend and the
//! anti-aliased RGB canvas of [`crate::raster`], with the text of [`crate::text`].

use std::ops::Range;
use std::sync::OnceLock;

use image::ImageEncoder;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub use crate::heat::{HeatMap, Palette};
use crate::raster::Raster;
use crate::svg::{self, Svg, SVG_PRECISION};
use crate::text;

/// Colour of a method or a signal, the same in every figure.
pub use plotters::style::RGBColor as Colour;

/// How a curve is stroked (the legend shows the same).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    Dashed,
    /// No line: the markers alone (a scatter).
    None,
}

/// A marker drawn at every point of a curve (per-trial curves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub colour: Colour,
    pub stroke: Stroke,
    pub marker: Option<Marker>,
    pub points: Vec<(f64, f64)>,
    /// Some: the series is this heat map (cells and a colour bar titled `label`), not a curve.
    pub heat: Option<HeatMap>,
}

impl Series {
    pub fn line(label: impl Into<String>, colour: Colour, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            colour,
            stroke: Stroke::Solid,
            marker: None,
            points,
            heat: None,
        }
    }

    /// A heat map with its colour bar titled `label`.
    pub fn heat_map(label: impl Into<String>, map: HeatMap) -> Self {
        Self {
            heat: Some(map),
            ..Self::line(label, Colour(20, 20, 20), Vec::new())
        }
    }

    pub fn dashed(mut self) -> Self {
        self.stroke = Stroke::Dashed;
        self
    }

    pub fn with_marker(mut self, m: Marker) -> Self {
        self.marker = Some(m);
        self
    }

    /// The markers alone, no line.
    pub fn scatter(mut self, m: Marker) -> Self {
        self.stroke = Stroke::None;
        self.marker = Some(m);
        self
    }
}

/// A dashed line across the panel at a fixed value, with a legend label.
#[derive(Clone, Debug)]
pub struct Rule {
    pub value: f64,
    pub label: String,
    pub colour: Colour,
}

/// One axis of a panel.
#[derive(Clone, Debug, Default)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    /// Ticks at whole numbers only (trials).
    pub integer: bool,
    /// The range; None: fitted to the data and the rules.
    pub range: Option<Range<f64>>,
}

impl Axis {
    pub fn new(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            ..Self::default()
        }
    }

    pub fn log(mut self) -> Self {
        self.log = true;
        self
    }

    /// Whole-number ticks over `first - 0.5 ..= last + 0.5` (a trial axis).
    pub fn trials(label: impl Into<String>, first: usize, last: usize) -> Self {
        Self {
            label: label.into(),
            integer: true,
            range: Some(first as f64 - 0.5..last.max(first) as f64 + 0.5),
            ..Self::default()
        }
    }

    pub fn range(mut self, r: Range<f64>) -> Self {
        self.range = Some(r);
        self
    }
}

/// One chart: axes, curves and rules.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    /// Vertical lines (e.g. the trial where the reference changes).
    pub v_rules: Vec<Rule>,
    /// Horizontal lines (e.g. the true value, the bound 0 dB).
    pub h_rules: Vec<Rule>,
}

/// A figure of one or more panels laid out in a grid; rendered to `<id>.svg` and `<id>.png`.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem, e.g. `fig12a`.
    pub id: String,
    /// Title, e.g. `Fig. 12(a): RMS error against trial`.
    pub title: String,
    /// Caption under the figure in the report.
    pub caption: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
    /// Size of one panel [px].
    pub panel_size: (u32, u32),
}

/// Height of the figure title band [px at 1x].
pub const TITLE_HEIGHT: u32 = 36;

/// PNG pixels per figure pixel by default (the SVG has the figure's own size).
pub const PNG_SCALE: u32 = 2;

/// Drawing units per device pixel of both canvases (SVG and PNG): plotters works in whole
/// numbers, and a quarter pixel keeps curves smooth.
pub const SUBPIXEL: u32 = 4;

impl Figure {
    /// Size of the whole image [px] (the SVG's size; a PNG is this times its scale).
    pub fn size(&self) -> (u32, u32) {
        let (cols, rows) = self.grid();
        (
            self.panel_size.0 * cols as u32,
            self.panel_size.1 * rows as u32 + TITLE_HEIGHT,
        )
    }

    /// Columns and rows of the panel grid.
    pub fn grid(&self) -> (usize, usize) {
        let cols = self.columns.clamp(1, self.panels.len().max(1));
        (cols, self.panels.len().div_ceil(cols).max(1))
    }
}

/// plotters looks fonts up by family even where the report's canvases set the text themselves.
fn register_fonts() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bad = |_| "embedded DejaVu Sans is not a valid font".to_string();
            let (regular, bold) = (dejavu::sans::regular(), dejavu::sans::bold());
            plotters::style::register_font(text::FAMILY, FontStyle::Normal, regular)
                .map_err(bad)?;
            plotters::style::register_font(text::FAMILY, FontStyle::Bold, bold).map_err(bad)
        })
        .clone()
        .map_err(PlotError)
}

/// A figure that could not be drawn, and why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

/// The figure as an SVG document of [`Figure::size`].
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    register_fonts()?;
    let (w, h) = fig.size();
    let mut out = String::new();
    {
        let size = (w * SVG_PRECISION, h * SVG_PRECISION);
        let root = Svg(SVGBackend::with_string(&mut out, size)).into_drawing_area();
        crate::chart::draw_figure(&root, fig, f64::from(SVG_PRECISION))
            .map_err(|e| PlotError(format!("{}: {e}", fig.id)))?;
        root.present()
            .map_err(|e| PlotError(format!("{}: {e}", fig.id)))?;
    }
    Ok(svg::finish(out, (w, h)))
}

/// RGB buffers of PNGs drawn before, for the next ones: mapping the pages of a fresh buffer of
/// tens of MB costs as much as filling it. At most one per thread drawing at a time.
static PIXELS: std::sync::Mutex<Vec<Vec<u8>>> = std::sync::Mutex::new(Vec::new());

fn pixels() -> Vec<u8> {
    let mut pool = PIXELS.lock().unwrap_or_else(|p| p.into_inner());
    pool.pop().unwrap_or_default()
}

fn give_back(buffer: Vec<u8>) {
    let mut pool = PIXELS.lock().unwrap_or_else(|p| p.into_inner());
    pool.push(buffer);
    // The largest ones, as many as there are cores.
    pool.sort_by_key(|b| std::cmp::Reverse(b.capacity()));
    pool.truncate(std::thread::available_parallelism().map_or(2, |n| n.get()));
}

/// The figure as a PNG file's bytes, `scale` pixels per figure pixel ([`PNG_SCALE`] by default).
pub fn render_png(fig: &Figure, scale: u32) -> Result<Vec<u8>, PlotError> {
    register_fonts()?;
    let scale = scale.max(1);
    let (w, h) = fig.size();
    let (w, h) = (w * scale, h * scale);
    let mut rgb = pixels();
    rgb.clear();
    rgb.resize(w as usize * h as usize * 3, 255);
    let root = Raster::white(&mut rgb, (w, h), SUBPIXEL).into_drawing_area();
    let drawn = crate::chart::draw_figure(&root, fig, f64::from(scale * SUBPIXEL))
        .map_err(|e| PlotError(format!("{}: {e}", fig.id)));
    drop(root);
    // Fast deflate with the Up filter: about 6x faster than the default level with adaptive
    // filters, for files about 3.7x larger (Case 1: 3.2 MB of PNG against 0.85 MB).
    let mut png = Vec::with_capacity(rgb.len() / 16);
    let encoded = drawn.and_then(|()| {
        image::codecs::png::PngEncoder::new_with_quality(
            &mut png,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Up,
        )
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| PlotError(format!("{}: PNG encoding: {e}", fig.id)))
    });
    give_back(rgb);
    encoded.map(|()| png)
}
