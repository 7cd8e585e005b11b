//! What a figure shows, as plain data: a [`Figure`] of [`Panel`]s with their [`Axis`]es,
//! [`Series`] (curves, or a [`HeatMap`]) and [`Rule`]s. Drawing them is [`crate::chart`]'s, and
//! writing them as SVG and PNG [`crate::render`]'s.

use std::ops::Range;

/// Colour of a method or a signal, the same in every figure.
pub use plotters::style::RGBColor as Colour;

/// How a curve is stroked (the legend shows the same).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
    /// No line: the markers alone (a scatter).
    None,
}

/// A marker drawn at every point of a curve (per-trial curves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A filled square.
    Square,
    /// A filled triangle, pointing up.
    Triangle,
    /// A filled diamond (a square on its corner).
    Diamond,
    /// A filled triangle, pointing down.
    TriangleDown,
    /// An upright cross (+), drawn as two bars.
    Plus,
    /// A diagonal cross (x), drawn as two bars.
    Cross,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend's label (none if empty); a heat map's colour bar title.
    pub label: String,
    /// The line's and the markers' colour.
    pub colour: Colour,
    /// How the line is stroked.
    pub stroke: Stroke,
    /// The marker drawn at every point, if any.
    pub marker: Option<Marker>,
    /// Some(n): the marker at only n points, evenly spread over the curve (a dense, noisy
    /// curve told apart from its neighbours by its markers).
    pub marker_count: Option<usize>,
    /// The points (x, y), in drawing order; points an axis cannot show are left out.
    pub points: Vec<(f64, f64)>,
    /// Some: the series is this heat map (cells and a colour bar titled `label`), not a curve.
    pub heat: Option<HeatMap>,
}

impl Series {
    /// A solid line through `points`, without markers.
    pub fn line(label: impl Into<String>, colour: Colour, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            colour,
            stroke: Stroke::Solid,
            marker: None,
            marker_count: None,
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

    /// The same series, dashed.
    pub fn dashed(mut self) -> Self {
        self.stroke = Stroke::Dashed;
        self
    }

    /// The same series with marker `m` at every point.
    pub fn with_marker(mut self, m: Marker) -> Self {
        self.marker = Some(m);
        self
    }

    /// The same series with marker `m` at `n` points spread evenly along it.
    pub fn with_sparse_marker(mut self, m: Marker, n: usize) -> Self {
        self.marker = Some(m);
        self.marker_count = Some(n.max(1));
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
    /// Where the line is, on the axis it crosses.
    pub value: f64,
    /// The legend's label (none if empty).
    pub label: String,
    /// The line's colour.
    pub colour: Colour,
}

/// One axis of a panel.
#[derive(Clone, Debug, Default)]
pub struct Axis {
    /// The axis title, with its unit.
    pub label: String,
    /// A logarithmic axis (only positive values are shown).
    pub log: bool,
    /// Ticks at whole numbers only (trials).
    pub integer: bool,
    /// The range; None: fitted to the data and the rules.
    pub range: Option<Range<f64>>,
    /// Labels of equally wide categories at 0, 1, 2, ... (a heat map's grid values): each
    /// tick at a category's centre, labelled with its label.
    pub categories: Option<Vec<String>>,
}

impl Axis {
    /// A linear axis titled `label`, fitted to the data.
    pub fn new(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            ..Self::default()
        }
    }

    /// The same axis, logarithmic.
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

    /// An axis of equally wide categories labelled `labels`, over `-0.5 ..= n - 0.5`.
    pub fn categories(label: impl Into<String>, labels: Vec<String>) -> Self {
        Self {
            label: label.into(),
            integer: true,
            range: Some(-0.5..labels.len() as f64 - 0.5),
            categories: Some(labels),
            ..Self::default()
        }
    }

    /// The same axis over `r` instead of fitted.
    pub fn range(mut self, r: Range<f64>) -> Self {
        self.range = Some(r);
        self
    }
}

/// One chart: axes, curves and rules.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// The title above the panel's legend.
    pub title: String,
    /// The horizontal axis.
    pub x: Axis,
    /// The vertical axis.
    pub y: Axis,
    /// The curves (and heat maps), drawn in order, each over the last.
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
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row of the grid (at most the number of panels, at least 1).
    pub columns: usize,
    /// Size of one panel \[px\].
    pub panel_size: (u32, u32),
}

/// Height of the figure title band [px at 1x].
pub const TITLE_HEIGHT: u32 = 36;

impl Figure {
    /// Size of the whole image \[px\] (the SVG's size; a PNG is this times its scale).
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

/// How values map to colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Palette {
    /// viridis: dark blue at the smallest value, yellow at the largest.
    Sequential,
    /// Blue below `centre`, white at it, red above, symmetric about it (on the log scale too).
    Diverging {
        /// The value drawn white.
        centre: f64,
    },
}

/// Values on a grid: `values[row][col]` is at `(xs[col], ys[row])`.
#[derive(Clone, Debug)]
pub struct HeatMap {
    /// The grid's values along x, increasing.
    pub xs: Vec<f64>,
    /// The grid's values along y, increasing.
    pub ys: Vec<f64>,
    /// None: no value there (a run that failed), drawn grey.
    pub values: Vec<Vec<Option<f64>>>,
    /// How the values map to colours.
    pub palette: Palette,
    /// Colours by the logarithm of the value (errors over decades, ratios).
    pub log: bool,
    /// Each cell's value printed in it, where it fits.
    pub annotate: bool,
}
