//! Figures as data ([`Figure`], [`Panel`], [`Series`]) and their rendering with plotters to SVG
//! and PNG. Text uses the embedded DejaVu Sans, so a PNG needs no system fonts.

use image::ImageEncoder;
use std::ops::Range;
use std::sync::OnceLock;

use plotters::coord::ranged1d::{
    AsRangedCoord, DefaultFormatting, KeyPointHint, Ranged, ValueFormatter,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Colour of a method or a signal, the same in every figure.
pub use plotters::style::RGBColor as Colour;

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub colour: Colour,
    pub dashed: bool,
    /// Draw a marker at every point (for per-trial curves).
    pub markers: bool,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    pub fn line(label: impl Into<String>, colour: Colour, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            colour,
            dashed: false,
            markers: false,
            points,
        }
    }

    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
}

/// A line across the panel at a fixed value, with a legend label.
#[derive(Clone, Debug)]
pub struct Rule {
    pub value: f64,
    pub label: String,
    pub colour: Colour,
}

/// One chart: axes, curves and rules.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    /// Vertical lines (e.g. the trial where the reference changes).
    pub v_rules: Vec<Rule>,
    /// Horizontal lines (e.g. the true value, the bound 1).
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

impl Figure {
    /// Size of the whole image [px].
    pub fn size(&self) -> (u32, u32) {
        let cols = self.columns.clamp(1, self.panels.len().max(1));
        let rows = self.panels.len().div_ceil(cols).max(1);
        (
            self.panel_size.0 * cols as u32,
            self.panel_size.1 * rows as u32 + TITLE_HEIGHT,
        )
    }
}

const TITLE_HEIGHT: u32 = 36;
const FONT: &str = "sans-serif";

/// The same font for every backend; registered once.
fn register_fonts() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bad = |_| "embedded DejaVu Sans is not a valid font".to_string();
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
                .map_err(bad)?;
            plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).map_err(bad)
        })
        .clone()
}

/// A figure that could not be drawn, and why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    register_fonts().map_err(PlotError)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        draw_figure(&root, fig).map_err(PlotError)?;
        root.present()
            .map_err(|e| PlotError(format!("{}: {e}", fig.id)))?;
    }
    Ok(svg)
}

/// The figure as a PNG file's bytes.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    register_fonts().map_err(PlotError)?;
    let (w, h) = fig.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw_figure(&root, fig).map_err(PlotError)?;
        root.present()
            .map_err(|e| PlotError(format!("{}: {e}", fig.id)))?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| PlotError(format!("{}: PNG encoding: {e}", fig.id)))?;
    Ok(png)
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{}: {e}", fig.id);
    root.fill(&WHITE).map_err(err)?;
    let (title, body) = root.split_vertically(TITLE_HEIGHT);
    title
        .titled(&fig.title, (FONT, 22).into_font().style(FontStyle::Bold))
        .map_err(err)?;
    let cols = fig.columns.clamp(1, fig.panels.len().max(1));
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(area, panel).map_err(|e| format!("{} / {}: {e}", fig.id, panel.title))?;
    }
    Ok(())
}

/// Axis range over the finite (and, on a log axis, positive) values, padded a little.
fn axis_range(values: impl Iterator<Item = f64>, log: bool) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return if log { 0.1..10.0 } else { 0.0..1.0 };
    }
    if log {
        let (lo, hi) = if hi / lo < 1.5 {
            (lo / 1.5, hi * 1.5)
        } else {
            (lo, hi)
        };
        let pad = (hi / lo).powf(0.04);
        lo / pad..hi * pad
    } else {
        let span = if hi > lo {
            hi - lo
        } else {
            lo.abs().max(1e-12)
        };
        lo - 0.05 * span..hi + 0.05 * span
    }
}

/// Tick labels: plain decimals, exponents for very large or small magnitudes.
pub fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A tick that is zero but for rounding (plotters' key points are sums of steps) reads "0".
fn snap_zero(v: f64, range: &Range<f64>) -> f64 {
    if v.abs() < 1e-9 * (range.end - range.start).abs() {
        0.0
    } else {
        v
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let xs = axis_range(
        p.series
            .iter()
            .flat_map(|s| s.points.iter().map(|q| q.0))
            .chain(p.v_rules.iter().map(|r| r.value)),
        p.log_x,
    );
    let ys = axis_range(
        p.series
            .iter()
            .flat_map(|s| s.points.iter().map(|q| q.1))
            .chain(p.h_rules.iter().map(|r| r.value)),
        p.log_y,
    );
    let entries = p
        .series
        .iter()
        .map(|s| &s.label)
        .chain(p.v_rules.iter().map(|r| &r.label))
        .chain(p.h_rules.iter().map(|r| &r.label))
        .filter(|l| !l.is_empty())
        .count();
    let ys = if entries > 0 {
        legend_headroom(ys, p.log_y, entries)
    } else {
        ys
    };
    let (lx, ly) = (LogAxis(xs.clone()), LogAxis(ys.clone()));
    match (p.log_x, p.log_y) {
        (false, false) => draw_chart(area, p, xs.clone(), ys.clone(), &xs, &ys),
        (true, false) => draw_chart(area, p, lx, ys.clone(), &xs, &ys),
        (false, true) => draw_chart(area, p, xs.clone(), ly, &xs, &ys),
        (true, true) => draw_chart(area, p, lx, ly, &xs, &ys),
    }
}

/// A logarithmic axis over a positive range, labelled at 1, 2, 5 x 10^k (or at decades, or
/// every few decades, whichever fits), with light lines at 1..9 x 10^k. Written here because
/// plotters' own log axis leaves ranges of less than about a decade unlabelled.
#[derive(Clone)]
struct LogAxis(Range<f64>);

impl LogAxis {
    /// Candidates `m x 10^k` inside the range.
    fn ticks(&self, mantissas: &[f64], decade_step: i32) -> Vec<f64> {
        let (lo, hi) = (self.0.start, self.0.end);
        let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let mut out = Vec::new();
        for k in (k0..=k1).filter(|k| k.rem_euclid(decade_step) == 0) {
            for m in mantissas {
                let v = m * 10f64.powi(k);
                if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                    out.push(v);
                }
            }
        }
        out
    }
}

impl Ranged for LogAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = (self.0.start.log10(), self.0.end.log10());
        let f = (v.max(f64::MIN_POSITIVE).log10() - a) / (b - a);
        limit.0 + (f * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        let max = hint.max_num_points().max(2);
        if hint.weight().allow_light_points() {
            let all = self.ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1);
            if all.len() <= max {
                return all;
            }
        }
        for (m, step) in [(&[1.0, 2.0, 5.0][..], 1), (&[1.0][..], 1), (&[1.0][..], 2)] {
            let t = self.ticks(m, step);
            if t.len() >= 2 && t.len() <= max {
                return t;
            }
        }
        self.ticks(&[1.0], 3)
    }

    fn range(&self) -> Range<f64> {
        self.0.clone()
    }
}

/// At most about `2 * buckets` points with every bucket's minimum and maximum kept in order, so
/// spikes survive and files stay small.
fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * buckets {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(points[0]);
    for chunk in points.chunks(per) {
        let lo = chunk.iter().min_by(|a, b| a.1.total_cmp(&b.1));
        let hi = chunk.iter().max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some(&lo), Some(&hi)) = (lo, hi) {
            let pair = if lo.0 <= hi.0 { [lo, hi] } else { [hi, lo] };
            for q in pair {
                if out.last() != Some(&q) {
                    out.push(q);
                }
            }
        }
    }
    if let (Some(&last), Some(&end)) = (out.last(), points.last()) {
        if last != end {
            out.push(end);
        }
    }
    out
}

/// Raises the top of a y range so the data fill the lower part and the legend (upper right)
/// covers none of them.
fn legend_headroom(r: Range<f64>, log: bool, entries: usize) -> Range<f64> {
    let share = (0.12 + 0.055 * entries as f64).min(0.45);
    if log {
        let (a, b) = (r.start.log10(), r.end.log10());
        r.start..10f64.powf(a + (b - a) / (1.0 - share))
    } else {
        r.start..r.start + (r.end - r.start) / (1.0 - share)
    }
}

fn draw_chart<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    x: X,
    y: Y,
    xs: &Range<f64>,
    ys: &Range<f64>,
) -> Result<(), String>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 17))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_label_formatter(&|v| tick_label(if p.log_x { *v } else { snap_zero(*v, xs) }))
        .y_label_formatter(&|v| tick_label(if p.log_y { *v } else { snap_zero(*v, ys) }))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(e)?;

    let mut labelled = false;
    let rules = p
        .v_rules
        .iter()
        .map(|r| (r, [(r.value, ys.start), (r.value, ys.end)]))
        .chain(
            p.h_rules
                .iter()
                .map(|r| (r, [(xs.start, r.value), (xs.end, r.value)])),
        );
    for (r, pts) in rules {
        let style = ShapeStyle::from(r.colour).stroke_width(2);
        let s = chart
            .draw_series(DashedLineSeries::new(pts, 6, 5, style))
            .map_err(e)?;
        if !r.label.is_empty() {
            labelled = true;
            let c = r.colour;
            s.label(r.label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
    }
    for s in &p.series {
        // Non-finite points (and non-positive ones on a log axis) are left out.
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|&(a, b)| {
                a.is_finite() && b.is_finite() && (!p.log_x || a > 0.0) && (!p.log_y || b > 0.0)
            })
            .collect();
        let pts = decimate(&pts, 800);
        // Dense curves get 1 px: plotters joins wide bitmap lines with unbounded miters, which
        // turn one-sample spikes into long needles.
        let width = if pts.len() > 200 { 1 } else { 2 };
        let style = ShapeStyle::from(s.colour).stroke_width(width);
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
        } else {
            chart.draw_series(LineSeries::new(pts.clone(), style))
        }
        .map_err(e)?;
        if !s.label.is_empty() {
            labelled = true;
            let c = s.colour;
            drawn
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        if s.markers {
            chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, 3, s.colour.filled())))
                .map_err(e)?;
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT, 13))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(2.5), "2.5");
        assert_eq!(tick_label(-0.125), "-0.125");
        assert_eq!(tick_label(1e-5), "1e-5");
        assert_eq!(tick_label(300.0), "300");
    }

    #[test]
    fn ranges_cover_the_data_and_skip_bad_values() {
        let r = axis_range([1.0, f64::NAN, 3.0].into_iter(), false);
        assert!(r.start < 1.0 && r.end > 3.0);
        let r = axis_range([-1.0, 0.0, 1e-3, 10.0].into_iter(), true);
        assert!(r.start > 0.0 && r.start < 1e-3 && r.end > 10.0);
        let r = axis_range(std::iter::empty(), true);
        assert!(r.start > 0.0);
    }

    #[test]
    fn log_ticks_label_short_ranges() {
        let axis = LogAxis(0.2..4.4);
        assert_eq!(axis.key_points(10usize), vec![0.2, 0.5, 1.0, 2.0]);
        let wide = LogAxis(1e-9..2.0);
        let t = wide.key_points(12usize);
        assert!(
            t.len() <= 12 && t.contains(&1.0) && t.contains(&1e-8),
            "{t:?}"
        );
        assert_eq!(axis.map(&0.2, (0, 100)), 0);
        assert_eq!(axis.map(&4.4, (0, 100)), 100);
    }

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|k| (k as f64, if k == 5_003 { -9.0 } else { (k as f64).sin() }))
            .collect();
        let d = decimate(&pts, 100);
        assert!(d.len() <= 203, "{}", d.len());
        assert!(d.contains(&(5_003.0, -9.0)));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
    }
}
