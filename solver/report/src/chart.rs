//! Drawing a [`Figure`] with plotters on any backend, every length times a scale: drawing units
//! per pixel of the figure ([`SUBPIXEL`] for the SVG, that times the pixel scale for a PNG).
//! Each panel: its title, a legend row above the chart (so no curve is hidden and the axes need
//! no headroom), the chart with fitted axes, grid, frame, curves, rules and markers.

use crate::draw_error::DrawError;
use std::ops::Range;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

use crate::axis::{self, Linear, Log};
use crate::curve;
use crate::heat;
use crate::plot::{Axis, Colour, Figure, Marker, Panel, Series, Stroke, TITLE_HEIGHT};
use crate::text::{self, FAMILY};

/// Drawing units per device pixel of both canvases (SVG and PNG): plotters works in whole
/// numbers, and a quarter pixel keeps curves smooth.
pub const SUBPIXEL: u32 = 4;

const INK: Colour = Colour(20, 20, 20);
const GRID: Colour = Colour(222, 222, 222);
const GRID_MINOR: Colour = Colour(240, 240, 240);
/// Dash and gap of dashed curves, rules and their legend swatches [px at 1x].
const DASH: f64 = 8.0;
const GAP: f64 = 5.0;
/// Length of a legend swatch [px at 1x]: three dashes.
const SWATCH: f64 = 3.0 * DASH + 2.0 * GAP;
/// Curves with more points than this are drawn thinner (signals, not per-trial values).
const DENSE: usize = 200;

type Res = Result<(), DrawError>;

fn err<E: std::error::Error + Send + Sync + 'static>(e: DrawingAreaErrorKind<E>) -> DrawError {
    DrawError::backend(e)
}

/// Lengths scaled to the canvas.
#[derive(Clone, Copy)]
struct Scale(f64);

impl Scale {
    fn i(self, v: f64) -> i32 {
        (v * self.0).round() as i32
    }
    fn u(self, v: f64) -> u32 {
        (v * self.0).round().max(1.0) as u32
    }
    fn font(self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FAMILY, size * self.0).into_font()).color(&INK)
    }
    fn bold(self, size: f64) -> TextStyle<'static> {
        let font = (FAMILY, size * self.0).into_font().style(FontStyle::Bold);
        TextStyle::from(font).color(&INK)
    }
}

/// Draws `fig` on `root` (white first), `s` drawing units per pixel of the figure: the title
/// band, then each panel in its cell of the grid.
pub fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure, s: f64) -> Res
where
    DB::ErrorType: 'static,
{
    let s = Scale(s);
    root.fill(&WHITE).map_err(err)?;
    let (title, body) = root.split_vertically(s.i(f64::from(TITLE_HEIGHT)));
    let w = title.dim_in_pixel().0 as i32;
    // 20 px, smaller for a title that would not fit the width.
    let natural = f64::from(text::measure(&fig.title, 20.0 * s.0, true).0);
    let size = (20.0 * f64::from(w) * 0.96 / natural.max(1.0)).clamp(11.0, 20.0);
    let style = s.bold(size).pos(Pos::new(HPos::Center, VPos::Center));
    title
        .draw_text(
            &fig.title,
            &style,
            (w / 2, s.i(f64::from(TITLE_HEIGHT) / 2.0)),
        )
        .map_err(err)?;
    let (cols, rows) = fig.grid();
    for (panel, area) in fig
        .panels
        .iter()
        .zip(body.split_evenly((rows, cols)).iter())
    {
        draw_panel(area, panel, s).map_err(|e| DrawError::Panel {
            title: panel.title.clone(),
            source: Box::new(e),
        })?;
    }
    Ok(())
}

/// One legend entry: what the swatch shows and the label.
struct Entry<'a> {
    label: &'a str,
    colour: Colour,
    stroke: Stroke,
    marker: Option<Marker>,
}

fn entries(p: &Panel) -> Vec<Entry<'_>> {
    // A heat map shows its colour bar instead (crate::heat).
    let series = p.series.iter().filter(|s| s.heat.is_none()).map(|s| Entry {
        label: &s.label,
        colour: s.colour,
        stroke: s.stroke,
        marker: s.marker,
    });
    let rules = p.v_rules.iter().chain(&p.h_rules).map(|r| Entry {
        label: &r.label,
        colour: r.colour,
        stroke: Stroke::Dashed,
        marker: None,
    });
    series
        .chain(rules)
        .filter(|e| !e.label.is_empty())
        .collect()
}

const LEGEND_FONT: f64 = 13.0;
const LEGEND_ROW: f64 = 20.0;
const Y_LABELS: f64 = 64.0;
const X_LABELS: f64 = 46.0;
const RIGHT: f64 = 18.0;
const PANEL_TITLE: f64 = 30.0;

/// Legend entries in rows that fit `width` [px], each with its width.
fn legend_rows<'a>(entries: Vec<Entry<'a>>, width: f64, s: Scale) -> Vec<Vec<(Entry<'a>, f64)>> {
    let mut rows: Vec<Vec<(Entry, f64)>> = Vec::new();
    let mut used = 0.0;
    for e in entries {
        let text_w = f64::from(text::measure(e.label, LEGEND_FONT * s.0, false).0);
        let w = (SWATCH + 6.0 + 18.0) * s.0 + text_w;
        if rows.is_empty() || used + w > width {
            rows.push(Vec::new());
            used = 0.0;
        }
        used += w;
        if let Some(row) = rows.last_mut() {
            row.push((e, w));
        }
    }
    rows
}

fn marker_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: Marker,
    (x, y): (i32, i32),
    c: Colour,
    s: Scale,
) -> Res
where
    DB::ErrorType: 'static,
{
    let style = c.filled();
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), s.u(3.5), style)),
        Marker::Square => {
            let k = s.i(3.2);
            area.draw(&Rectangle::new([(x - k, y - k), (x + k, y + k)], style))
        }
        Marker::Triangle => area.draw(&TriangleMarker::new((x, y), s.i(5.0), style)),
        Marker::Diamond => {
            let k = s.i(4.5);
            area.draw(&Polygon::new(
                vec![(x, y - k), (x + k, y), (x, y + k), (x - k, y)],
                style,
            ))
        }
        Marker::TriangleDown => {
            let k = s.i(5.0);
            area.draw(&Polygon::new(
                vec![(x - k, y - k / 2), (x + k, y - k / 2), (x, y + k)],
                style,
            ))
        }
        Marker::Plus | Marker::Cross => {
            let (k, w) = (s.i(4.5), s.i(1.2).max(1));
            let bars = match m {
                Marker::Plus => [
                    vec![
                        (x - k, y - w),
                        (x + k, y - w),
                        (x + k, y + w),
                        (x - k, y + w),
                    ],
                    vec![
                        (x - w, y - k),
                        (x + w, y - k),
                        (x + w, y + k),
                        (x - w, y + k),
                    ],
                ],
                _ => [
                    vec![
                        (x - k, y - k + w),
                        (x - k + w, y - k),
                        (x + k, y + k - w),
                        (x + k - w, y + k),
                    ],
                    vec![
                        (x + k - w, y - k),
                        (x + k, y - k + w),
                        (x - k + w, y + k),
                        (x - k, y + k - w),
                    ],
                ],
            };
            area.draw(&Polygon::new(bars[0].clone(), style))
                .and_then(|_| area.draw(&Polygon::new(bars[1].clone(), style)))
        }
    }
    .map_err(err)
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: &[Vec<(Entry, f64)>],
    centre: f64,
    top: i32,
    s: Scale,
) -> Res
where
    DB::ErrorType: 'static,
{
    let font = s.font(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, row) in rows.iter().enumerate() {
        let total: f64 = row.iter().map(|(_, w)| w).sum::<f64>() - 18.0 * s.0;
        let mut x = centre - total / 2.0;
        let y = top + s.i(LEGEND_ROW * (k as f64 + 0.5));
        for (e, w) in row {
            let style = e.colour.stroke_width(s.u(2.0));
            let x0 = x.round() as i32;
            match e.stroke {
                Stroke::Solid => {
                    let seg = [(x0, y), (x0 + s.i(SWATCH), y)];
                    area.draw(&PathElement::new(seg, style)).map_err(err)?;
                }
                Stroke::Dashed => {
                    for d in 0..3 {
                        let a = x0 + s.i(d as f64 * (DASH + GAP));
                        let seg = [(a, y), (a + s.i(DASH), y)];
                        area.draw(&PathElement::new(seg, style)).map_err(err)?;
                    }
                }
                Stroke::None => {}
            }
            if let Some(m) = e.marker {
                marker_at(area, m, (x0 + s.i(SWATCH / 2.0), y), e.colour, s)?;
            }
            area.draw_text(e.label, &font, (x0 + s.i(SWATCH + 6.0), y))
                .map_err(err)?;
            x += w;
        }
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel, s: Scale) -> Res
where
    DB::ErrorType: 'static,
{
    let (pw, _) = area.dim_in_pixel();
    let plot_w = f64::from(pw) - (Y_LABELS + RIGHT + 4.0) * s.0;
    let centre = (Y_LABELS + 4.0) * s.0 + plot_w / 2.0;
    let title = s.font(16.0).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw_text(&p.title, &title, (centre.round() as i32, s.i(10.0)))
        .map_err(err)?;
    let rows = legend_rows(entries(p), plot_w, s);
    let top = s.i(PANEL_TITLE);
    draw_legend(area, &rows, centre, top, s)?;
    let bar_top = top + s.i(LEGEND_ROW * rows.len() as f64);
    heat::draw_bar(area, p, (centre, bar_top, plot_w), s.0)?;
    let legend = LEGEND_ROW * rows.len() as f64 + heat::bar_height(p);
    let (_, chart_area) = area.split_vertically(top + s.i(legend + 4.0));

    let (xs, ys) = ranges(p);
    let lin = |r: &Range<f64>, integer| Linear {
        range: r.clone(),
        integer,
    };
    let (lx, ly) = (lin(&xs, p.x.integer), lin(&ys, p.y.integer));
    match (p.x.log, p.y.log) {
        (false, false) => draw_chart(&chart_area, p, lx, ly, (&xs, &ys), s),
        (true, false) => draw_chart(&chart_area, p, Log(xs.clone()), ly, (&xs, &ys), s),
        (false, true) => draw_chart(&chart_area, p, lx, Log(ys.clone()), (&xs, &ys), s),
        (true, true) => draw_chart(
            &chart_area,
            p,
            Log(xs.clone()),
            Log(ys.clone()),
            (&xs, &ys),
            s,
        ),
    }
}

/// The axis ranges of a panel: as set, the cells of its heat map, or fitted to its curves and
/// rules (2 % of the span either side in x, 5 % in y; on a log axis that share of the decades).
pub fn ranges(p: &Panel) -> (Range<f64>, Range<f64>) {
    let fallback = |log| if log { 0.1..10.0 } else { 0.0..1.0 };
    let xs = p.x.range.clone().or_else(|| heat::extent(p, true));
    let xs = xs.unwrap_or_else(|| {
        let v = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0));
        let v = v.chain(p.v_rules.iter().map(|r| r.value));
        axis::fit(v, p.x.log, 0.02).unwrap_or_else(|| fallback(p.x.log))
    });
    let ys = p.y.range.clone().or_else(|| heat::extent(p, false));
    let ys = ys.unwrap_or_else(|| {
        let v = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
        let v = v.chain(p.h_rules.iter().map(|r| r.value));
        axis::fit(v, p.y.log, 0.05).unwrap_or_else(|| fallback(p.y.log))
    });
    (xs, ys)
}

/// The label of tick `v` on axis `a` over `r` with at most `n` labels.
fn tick_label(v: f64, r: &Range<f64>, a: &Axis, n: usize) -> String {
    if let Some(labels) = &a.categories {
        let k = v.round();
        return if k >= 0.0 {
            labels.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        };
    }
    if a.log {
        axis::log_label(v)
    } else {
        axis::linear_label(v, axis::linear_step(r, n, a.integer))
    }
}

/// The points of `s` that the axes can show (finite, positive on a log axis, inside the
/// ranges), decimated to `buckets` minimum-maximum pairs and, for a curve without markers,
/// simplified to within a third of a device pixel of where they are drawn (`(pw, ph)` is the
/// plotting area in drawing units).
fn visible(
    s: &Series,
    p: &Panel,
    (xs, ys): (&Range<f64>, &Range<f64>),
    buckets: usize,
    (pw, ph): (u32, u32),
) -> Vec<(f64, f64)> {
    let inside = |v: f64, r: &Range<f64>| v >= r.start.min(r.end) && v <= r.end.max(r.start);
    let pts: Vec<(f64, f64)> = s
        .points
        .iter()
        .copied()
        .filter(|&(a, b)| {
            a.is_finite()
                && b.is_finite()
                && (!p.x.log || a > 0.0)
                && (!p.y.log || b > 0.0)
                && inside(a, xs)
                && inside(b, ys)
        })
        .collect();
    let pts = curve::decimate(&pts, buckets);
    if s.marker.is_some() {
        return pts;
    }
    // Where a value lands on the canvas [px].
    let frac = |v: f64, r: &Range<f64>, log: bool| {
        if log {
            (v.log10() - r.start.log10()) / (r.end.log10() - r.start.log10())
        } else {
            (v - r.start) / (r.end - r.start)
        }
    };
    let (w, h) = (f64::from(pw), f64::from(ph));
    let third_of_a_pixel = f64::from(SUBPIXEL) / 3.0;
    curve::simplify(&pts, third_of_a_pixel, |(a, b)| {
        (frac(a, xs, p.x.log) * w, frac(b, ys, p.y.log) * h)
    })
}

fn draw_chart<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    x: X,
    y: Y,
    (xs, ys): (&Range<f64>, &Range<f64>),
    s: Scale,
) -> Res
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .margin_top(s.i(4.0))
        .margin_right(s.i(RIGHT))
        .margin_left(s.i(4.0))
        .margin_bottom(s.i(2.0))
        .x_label_area_size(s.i(X_LABELS))
        .y_label_area_size(s.i(Y_LABELS))
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let mut nx = ((f64::from(pw) / (85.0 * s.0)) as usize).clamp(2, 12);
    if p.x.integer {
        // Every trial labelled while there are at most 12.
        nx = nx.max(axis::linear_ticks(xs, 1.0).len()).min(12);
    }
    let mut ny = ((f64::from(ph) / (42.0 * s.0)) as usize).clamp(2, 10);
    if p.y.categories.is_some() {
        ny = ny.max(axis::linear_ticks(ys, 1.0).len()).min(12);
    }
    let fx = |v: &f64| tick_label(*v, xs, &p.x, nx);
    let fy = |v: &f64| tick_label(*v, ys, &p.y, ny);
    let line = |c: Colour| c.stroke_width(s.u(1.0));
    chart
        .configure_mesh()
        .x_desc(p.x.label.as_str())
        .y_desc(p.y.label.as_str())
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(s.font(13.0))
        .axis_desc_style(s.font(14.0))
        .bold_line_style(line(GRID))
        .light_line_style(line(GRID_MINOR))
        .axis_style(line(INK))
        .set_all_tick_mark_size(s.i(4.0))
        .draw()
        .map_err(err)?;

    // Heat maps first: the grid lines under them, rules and curves over them.
    for heat in p.series.iter().filter_map(|s| s.heat.as_ref()) {
        let plot = chart.plotting_area();
        let (dx, dy) = plot.get_base_pixel();
        let map = |q: (f64, f64)| {
            let (px, py) = plot.map_coordinate(&q);
            (px - dx, py - dy)
        };
        heat::draw_cells(&plot.strip_coord_spec(), heat, &map, (&p.x, &p.y), s.0)?;
    }
    let dashed = |pts: Vec<(f64, f64)>, c: Colour, w: f64| {
        DashedLineSeries::new(pts, s.i(DASH), s.i(GAP), c.stroke_width(s.u(w)))
    };
    let rules = p
        .v_rules
        .iter()
        .map(|r| (r, vec![(r.value, ys.start), (r.value, ys.end)]))
        .chain(
            p.h_rules
                .iter()
                .map(|r| (r, vec![(xs.start, r.value), (xs.end, r.value)])),
        );
    for (r, pts) in rules {
        chart.draw_series(dashed(pts, r.colour, 1.5)).map_err(err)?;
    }
    // One minimum-maximum pair per pixel column of the figure (two per column of a 2x PNG).
    let buckets = ((f64::from(pw) / s.0) as usize).max(100);
    let mut sparse = Vec::new();
    for series in p.series.iter().filter(|s| s.heat.is_none()) {
        let w = if series.points.len() > DENSE {
            1.5
        } else {
            2.0
        };
        let pts = visible(series, p, (xs, ys), buckets, (pw, ph));
        match series.stroke {
            Stroke::Solid => chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    series.colour.stroke_width(s.u(w)),
                ))
                .map(drop),
            Stroke::Dashed => chart
                .draw_series(dashed(pts.clone(), series.colour, w))
                .map(drop),
            Stroke::None => Ok(()),
        }
        .map_err(err)?;
        match (series.marker, series.marker_count) {
            (Some(m), Some(n)) if n < pts.len() => sparse.push((m, n, series.colour, pts)),
            (Some(m), _) => {
                let plot = chart.plotting_area();
                let (dx, dy) = plot.get_base_pixel();
                let base = plot.strip_coord_spec();
                for &q in &pts {
                    let (px, py) = plot.map_coordinate(&q);
                    marker_at(&base, m, (px - dx, py - dy), series.colour, s)?;
                }
            }
            (None, _) => {}
        }
    }
    // Sparse markers over every curve, so that none hides under a neighbour: the k-th of n on
    // the i-th of c such curves at (k + (i + 1) / (c + 1)) / n of its points, staggered.
    let curves = sparse.len();
    for (i, (m, n, colour, pts)) in sparse.into_iter().enumerate() {
        let plot = chart.plotting_area();
        let (dx, dy) = plot.get_base_pixel();
        let base = plot.strip_coord_spec();
        let offset = (i + 1) as f64 / (curves + 1) as f64;
        for k in 0..n {
            let at = ((k as f64 + offset) / n as f64 * pts.len() as f64) as usize;
            let (px, py) = plot.map_coordinate(&pts[at.min(pts.len() - 1)]);
            marker_at(&base, m, (px - dx, py - dy), colour, s)?;
        }
    }
    // A frame around the plotting area, as in a paper's figure.
    let plot = chart.plotting_area().strip_coord_spec();
    let (w, h) = plot.dim_in_pixel();
    plot.draw(&Rectangle::new(
        [(0, 0), (w as i32 - 1, h as i32 - 1)],
        line(INK),
    ))
    .map_err(err)?;
    Ok(())
}
