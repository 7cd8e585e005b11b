//! Heat maps ([`HeatMap`]: a value on a grid of two settings) drawn as coloured cells with a
//! colour bar in the panel's legend rows: on an axis of categories ([`Axis::categories`]) every
//! cell equally wide with its tick at its centre, else with edges midway between the grid's
//! values (true to scale). The colours are `colorous`'s: viridis for a magnitude, ColorBrewer's
//! RdBu about a centre for a ratio, or its blue or red half alone when every value lies on one
//! side of the centre, so that the colours still span the values.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::axis::{self, Log};
use crate::draw_error::DrawError;
use crate::plot::{Axis, Colour, HeatMap, Palette, Panel};
use crate::text::{self, FAMILY};

/// The colour of a cell without a value.
pub const NO_VALUE: Colour = Colour(215, 215, 215);
const INK: Colour = Colour(20, 20, 20);
/// Height of the colour bar and its tick labels in the legend rows [px at 1x].
pub const BAR_HEIGHT: f64 = 42.0;
const STRIP: f64 = 12.0;
const FONT: f64 = 12.0;
/// The size of the values printed in the cells [px at 1x].
const CELL_FONT: f64 = 15.0;

impl HeatMap {
    fn scaled(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    fn unscaled(&self, u: f64) -> f64 {
        if self.log {
            10f64.powf(u)
        } else {
            u
        }
    }

    fn colourable(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// The values the colours span: the data's range (widened if flat), or for a diverging
    /// palette with values on both sides of its centre the range symmetric about the centre
    /// that holds every value. None without a value that can be coloured (finite, and positive
    /// on a log scale).
    pub fn colour_range(&self) -> Option<Range<f64>> {
        let values = self.values.iter().flatten().flatten().copied();
        let values: Vec<f64> = values.filter(|&v| self.colourable(v)).collect();
        let fitted = axis::fit(values.iter().copied(), self.log, 0.0)?;
        match self.palette {
            Palette::Sequential => Some(fitted),
            Palette::Diverging { centre } if self.side(&fitted, centre).is_some() => Some(fitted),
            Palette::Diverging { centre } => {
                let c = self.scaled(centre);
                let half = values
                    .iter()
                    .map(|&v| (self.scaled(v) - c).abs())
                    .fold(0.0, f64::max);
                // All at the centre: a span of +-10 % (a factor 1.1 on a log scale).
                let half = if half > 0.0 {
                    half
                } else if self.log {
                    1.1f64.log10()
                } else {
                    0.1 * c.abs().max(1.0)
                };
                Some(self.unscaled(c - half)..self.unscaled(c + half))
            }
        }
    }

    /// Where `v` falls on the colour scale over `range`, from 0 to 1.
    pub fn fraction(&self, v: f64, range: &Range<f64>) -> f64 {
        let (a, b) = (self.scaled(range.start), self.scaled(range.end));
        if b > a {
            ((self.scaled(v) - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.5
        }
    }

    /// Below (`Some(false)`) or above (`Some(true)`) `centre` when the whole of `range` is on
    /// that side of it (a range that reaches the centre counts as on both sides).
    fn side(&self, range: &Range<f64>, centre: f64) -> Option<bool> {
        if range.end < centre {
            Some(false)
        } else if range.start > centre {
            Some(true)
        } else {
            None
        }
    }

    /// The colour at `t` (0 to 1) of the scale over `range`.
    pub fn colour_at(&self, t: f64, range: &Range<f64>) -> Colour {
        // How far into its half of RdBu a one-sided scale reaches towards the centre: short of
        // the white, which stands for the centre itself.
        const NEAR_CENTRE: f64 = 0.4;
        let c = match self.palette {
            Palette::Sequential => colorous::VIRIDIS.eval_continuous(t),
            // RdBu runs from red (0) to blue (1): low values blue.
            Palette::Diverging { centre } => {
                let u = match self.side(range, centre) {
                    None => 1.0 - t,
                    // Deep blue for the lowest value, lighter towards the centre.
                    Some(false) => 1.0 - NEAR_CENTRE * t,
                    // Light red nearest the centre, deep red for the highest.
                    Some(true) => NEAR_CENTRE * (1.0 - t),
                };
                colorous::RED_BLUE.eval_continuous(u)
            }
        };
        Colour(c.r, c.g, c.b)
    }

    /// The colour of a cell holding `v`, on the scale over `range`.
    pub fn colour_of(&self, v: Option<f64>, range: Option<&Range<f64>>) -> Colour {
        match (v.filter(|&v| self.colourable(v)), range) {
            (Some(v), Some(r)) => self.colour_at(self.fraction(v, r), r),
            _ => NO_VALUE,
        }
    }

    fn check(&self) -> Result<(), DrawError> {
        if self.values.len() != self.ys.len()
            || self.values.iter().any(|row| row.len() != self.xs.len())
        {
            return Err(DrawError::HeatMapShape {
                columns: self.xs.len(),
                rows: self.ys.len(),
            });
        }
        Ok(())
    }
}

/// Cell edges for cells centred at `centres` (increasing): midway between neighbours (in
/// decades on a log axis), the outer ones as far out as the inner; a single cell gets +-5 % of
/// its value (+-0.5 about zero).
pub fn edges(centres: &[f64], log: bool) -> Vec<f64> {
    let f = |v: f64| if log { v.log10() } else { v };
    let inv = |u: f64| if log { 10f64.powf(u) } else { u };
    let c: Vec<f64> = centres.iter().map(|&v| f(v)).collect();
    let out = match c.len() {
        0 => Vec::new(),
        1 => {
            let half = if log {
                1.05f64.log10()
            } else if c[0] == 0.0 {
                0.5
            } else {
                0.05 * c[0].abs()
            };
            vec![c[0] - half, c[0] + half]
        }
        n => {
            let mut e = vec![c[0] - (c[1] - c[0]) / 2.0];
            e.extend(c.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
            e
        }
    };
    out.into_iter().map(inv).collect()
}

/// The edges of the cells centred at `centres` along axis `a`: `k - 1/2` for the k-th of
/// categories, else [`edges`].
fn cell_edges(centres: &[f64], a: &Axis) -> Vec<f64> {
    if a.categories.is_some() {
        (0..=centres.len()).map(|k| k as f64 - 0.5).collect()
    } else {
        edges(centres, a.log)
    }
}

/// The range of the first heat map's cells along x (or y) of a panel, if it has one.
pub fn extent(p: &Panel, along_x: bool) -> Option<Range<f64>> {
    let h = p.series.iter().find_map(|s| s.heat.as_ref())?;
    let e = if along_x {
        cell_edges(&h.xs, &p.x)
    } else {
        cell_edges(&h.ys, &p.y)
    };
    Some(*e.first()?..*e.last()?)
}

/// The height the legend rows need for a panel's colour bar [px at 1x]: none without a map.
pub fn bar_height(p: &Panel) -> f64 {
    if p.series.iter().any(|s| s.heat.is_some()) {
        BAR_HEIGHT
    } else {
        0.0
    }
}

/// A value as a cell shows it: three significant digits.
pub fn cell_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}").replace('-', "\u{2212}")
}

/// `m x 10^k` inside `r` for each mantissa `m`.
fn log_ticks(r: &Range<f64>, mantissas: &[f64]) -> Vec<f64> {
    let (k0, k1) = (r.start.log10().floor() as i32, r.end.log10().ceil() as i32);
    let all = (k0..=k1).flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)));
    all.filter(|v| *v >= r.start * (1.0 - 1e-12) && *v <= r.end * (1.0 + 1e-12))
        .collect()
}

/// The labelled ticks of a colour bar over `r`, at most `max`: on a log scale the densest of
/// 1..9, 1-2-5, decades (when they give three) and 1-3 x 10^k that fits, else the axis' own
/// choice, else (a range too narrow for two of those) linear ticks.
pub fn bar_ticks(r: &Range<f64>, log: bool, max: usize) -> Vec<(f64, String)> {
    if log {
        let all: [(&[f64], usize); 4] = [
            (&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 2),
            (&[1.0, 2.0, 5.0], 2),
            (&[1.0], 3),
            (&[1.0, 3.0], 2),
        ];
        let fits = all
            .iter()
            .map(|(m, least)| (log_ticks(r, m), *least))
            .find(|(t, least)| t.len() >= *least && t.len() <= max)
            .map(|(t, _)| t);
        let t = fits.unwrap_or_else(|| Log(r.clone()).labelled(max));
        if t.len() >= 2 {
            return t.into_iter().map(|v| (v, axis::log_label(v))).collect();
        }
    }
    let step = axis::linear_step(r, max, false);
    let t = axis::linear_ticks(r, step).into_iter();
    t.map(|v| (v, axis::linear_label(v, step))).collect()
}

fn font(size: f64, c: &'static Colour) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font()).color(c)
}

/// Draws the cells of `h` on the plotting area `base` (its own pixels), `map` taking a point of
/// the chart to them; `axes` are the panel's, `s` drawing units per pixel.
pub fn draw_cells<DB: DrawingBackend>(
    base: &DrawingArea<DB, Shift>,
    h: &HeatMap,
    map: &dyn Fn((f64, f64)) -> (i32, i32),
    (x_axis, y_axis): (&Axis, &Axis),
    s: f64,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    h.check()?;
    let range = h.colour_range();
    let (ex, ey) = (cell_edges(&h.xs, x_axis), cell_edges(&h.ys, y_axis));
    let size = CELL_FONT * s;
    for (r, row) in h.values.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            let (x0, y0) = map((ex[c], ey[r]));
            let (x1, y1) = map((ex[c + 1], ey[r + 1]));
            let fill = h.colour_of(*v, range.as_ref());
            let corners = [(x0.min(x1), y0.min(y1)), (x0.max(x1), y0.max(y1))];
            base.draw(&Rectangle::new(corners, fill.filled()))
                .map_err(DrawError::backend)?;
            if !h.annotate {
                continue;
            }
            let label = v.map_or_else(|| "–".to_string(), cell_label);
            let (tw, th) = text::measure(&label, size, false);
            if f64::from(tw) > 0.9 * f64::from((x1 - x0).abs())
                || f64::from(th) > 0.9 * f64::from((y1 - y0).abs())
            {
                continue;
            }
            // Light text on dark cells (relative luminance below one half).
            let lum = 0.2126 * f64::from(fill.0)
                + 0.7152 * f64::from(fill.1)
                + 0.0722 * f64::from(fill.2);
            let ink: &'static Colour = if lum < 128.0 { &WHITE } else { &INK };
            let style = font(size, ink).pos(Pos::new(HPos::Center, VPos::Center));
            base.draw_text(&label, &style, ((x0 + x1) / 2, (y0 + y1) / 2))
                .map_err(DrawError::backend)?;
        }
    }
    Ok(())
}

/// Draws the colour bar of the panel's heat map (if it has one) on `area` with its top at
/// `top`, centred on `centre`, at most `width` wide [drawing units]: the label, the palette as
/// a strip and its ticks labelled below.
pub fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    (centre, top, width): (f64, i32, f64),
    s: f64,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let Some((label, h)) = p
        .series
        .iter()
        .find_map(|x| x.heat.as_ref().map(|h| (&x.label, h)))
    else {
        return Ok(());
    };
    let Some(range) = h.colour_range() else {
        return Ok(());
    };
    let err = DrawError::backend::<DB::ErrorType>;
    let label_w = f64::from(text::measure(label, 13.0 * s, false).0);
    let strip_w = (0.6 * width).min(340.0 * s);
    let x0 = centre - (label_w + 10.0 * s + strip_w) / 2.0;
    let strip_x = x0 + label_w + 10.0 * s;
    let (y0, y1) = (top + (4.0 * s) as i32, top + ((4.0 + STRIP) * s) as i32);
    let style = font(13.0 * s, &INK).pos(Pos::new(HPos::Left, VPos::Center));
    area.draw_text(label, &style, (x0 as i32, (y0 + y1) / 2))
        .map_err(err)?;
    // One band per pixel of the figure.
    let bands = (strip_w / s).ceil().max(1.0) as usize;
    for k in 0..bands {
        let a = strip_x + strip_w * k as f64 / bands as f64;
        let b = strip_x + strip_w * (k + 1) as f64 / bands as f64;
        let colour = h.colour_at((k as f64 + 0.5) / bands as f64, &range);
        let rect = [(a.floor() as i32, y0), (b.ceil() as i32, y1)];
        area.draw(&Rectangle::new(rect, colour.filled()))
            .map_err(err)?;
    }
    let frame = [(strip_x as i32, y0), ((strip_x + strip_w) as i32, y1)];
    area.draw(&Rectangle::new(frame, INK.stroke_width(s.max(1.0) as u32)))
        .map_err(err)?;
    let max = ((strip_w / (40.0 * s)) as usize).clamp(2, 9);
    let ticks = bar_ticks(&range, h.log, max);
    let style = font(FONT * s, &INK).pos(Pos::new(HPos::Center, VPos::Top));
    for (v, text) in ticks {
        let x = (strip_x + h.fraction(v, &range) * strip_w).round() as i32;
        let tick = [(x, y1), (x, y1 + (4.0 * s) as i32)];
        area.draw(&PathElement::new(tick, INK.stroke_width(s.max(1.0) as u32)))
            .map_err(err)?;
        area.draw_text(&text, &style, (x, y1 + (6.0 * s) as i32))
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(values: Vec<Vec<Option<f64>>>, palette: Palette, log: bool) -> HeatMap {
        HeatMap {
            xs: vec![1.0, 2.0],
            ys: vec![10.0, 20.0],
            values,
            palette,
            log,
            annotate: true,
        }
    }

    #[test]
    fn edges_lie_midway_and_outer_cells_match_the_inner() {
        assert_eq!(edges(&[1.0, 2.0, 4.0], false), vec![0.5, 1.5, 3.0, 5.0]);
        let e = edges(&[1.0, 10.0, 100.0], true);
        let want = [
            10f64.powf(-0.5),
            10f64.powf(0.5),
            10f64.powf(1.5),
            10f64.powf(2.5),
        ];
        for (a, b) in e.iter().zip(want) {
            assert!((a / b - 1.0).abs() < 1e-12, "{e:?}");
        }
        assert_eq!(edges(&[2.0], false), vec![1.9, 2.1]);
        assert!(edges(&[], false).is_empty());
    }

    #[test]
    fn a_diverging_scale_is_symmetric_about_its_centre() {
        let h = map(
            vec![vec![Some(0.1), Some(0.5)], vec![Some(2.0), None]],
            Palette::Diverging { centre: 1.0 },
            true,
        );
        let r = h.colour_range().unwrap();
        // 0.1 is a decade below 1: the scale spans a decade either side.
        assert!(
            (r.start - 0.1).abs() < 1e-12 && (r.end - 10.0).abs() < 1e-9,
            "{r:?}"
        );
        assert!((h.fraction(1.0, &r) - 0.5).abs() < 1e-12);
        // The centre white, below it blue, above it red; no value grey.
        let white = h.colour_of(Some(1.0), Some(&r));
        assert!(white.0 > 230 && white.1 > 230 && white.2 > 230, "{white:?}");
        let below = h.colour_of(Some(0.1), Some(&r));
        assert!(below.2 > below.0, "below the centre is blue: {below:?}");
        let above = h.colour_of(Some(10.0), Some(&r));
        assert!(above.0 > above.2, "above the centre is red: {above:?}");
        assert_eq!(h.colour_of(None, Some(&r)), NO_VALUE);
        assert_eq!(
            h.colour_of(Some(-1.0), Some(&r)),
            NO_VALUE,
            "not on a log scale"
        );
    }

    #[test]
    fn a_one_sided_ratio_scale_spans_its_values_in_one_hue() {
        // Ratios of a robustness sweep, all below 1: the scale is theirs, not 0.08 to 12.
        let h = map(
            vec![vec![Some(0.085), Some(0.1)], vec![Some(0.136), None]],
            Palette::Diverging { centre: 1.0 },
            true,
        );
        let r = h.colour_range().unwrap();
        assert!(r.start <= 0.085 && r.end >= 0.136 && r.end < 1.0, "{r:?}");
        let (lo, hi) = (
            h.colour_of(Some(0.085), Some(&r)),
            h.colour_of(Some(0.136), Some(&r)),
        );
        let lum =
            |c: Colour| 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
        assert!(lo.2 > lo.0 && hi.2 > hi.0, "both blue: {lo:?} {hi:?}");
        // The span is visible: the best ratio much darker than the worst, which is not white.
        assert!(lum(hi) - lum(lo) > 60.0, "{lo:?} {hi:?}");
        assert!(hi.0 < 200, "not the centre's white: {hi:?}");
        // All above: red, deeper for the larger value.
        let up = map(
            vec![vec![Some(1.5), Some(3.0)], vec![None, None]],
            Palette::Diverging { centre: 1.0 },
            true,
        );
        let r = up.colour_range().unwrap();
        let (a, b) = (
            up.colour_of(Some(1.5), Some(&r)),
            up.colour_of(Some(3.0), Some(&r)),
        );
        assert!(a.0 > a.2 && b.0 > b.2 && lum(b) < lum(a), "{a:?} {b:?}");
    }

    #[test]
    fn category_cells_are_equally_wide_about_their_ticks() {
        let a = Axis::categories("T_c", vec!["1.6".into(), "2.4".into(), "6.4".into()]);
        assert_eq!(cell_edges(&[1.6, 2.4, 6.4], &a), vec![-0.5, 0.5, 1.5, 2.5]);
        assert_eq!(a.range, Some(-0.5..2.5));
        // Without categories the cells stay true to scale.
        assert_eq!(
            cell_edges(&[1.0, 2.0, 4.0], &Axis::new("x")),
            vec![0.5, 1.5, 3.0, 5.0]
        );
    }

    #[test]
    fn a_sequential_scale_spans_the_values() {
        let h = map(
            vec![vec![Some(1.0), Some(3.0)], vec![Some(2.0), Some(f64::NAN)]],
            Palette::Sequential,
            false,
        );
        let r = h.colour_range().unwrap();
        assert_eq!(r, 1.0..3.0);
        let (lo, hi) = (h.colour_at(0.0, &r), h.colour_at(1.0, &r));
        assert_eq!(h.colour_of(Some(1.0), Some(&r)), lo);
        assert_eq!(h.colour_of(Some(3.0), Some(&r)), hi);
        assert_ne!(lo, hi);
        let empty = map(
            vec![vec![None, None], vec![None, None]],
            Palette::Sequential,
            true,
        );
        assert!(empty.colour_range().is_none());
    }

    #[test]
    fn colour_bars_get_at_least_two_labels() {
        let at = |r: Range<f64>| -> Vec<String> {
            bar_ticks(&r, true, 6).into_iter().map(|t| t.1).collect()
        };
        assert_eq!(at(0.233..0.768), ["0.3", "0.4", "0.5", "0.6", "0.7"]);
        assert_eq!(at(0.177..5.65), ["0.2", "0.5", "1", "2", "5"]);
        assert_eq!(at(0.1..10.0), ["0.1", "1", "10"]);
        // Too narrow for any 1..9 x 10^k pair: linear ticks.
        let narrow = bar_ticks(&(0.231..0.239), true, 6);
        assert!(narrow.len() >= 2 && narrow.len() <= 6, "{narrow:?}");
        let lin: Vec<String> = bar_ticks(&(0.0..3.0), false, 6)
            .into_iter()
            .map(|t| t.1)
            .collect();
        assert_eq!(lin, ["0", "1", "2", "3"]);
    }

    #[test]
    fn cells_show_three_significant_digits() {
        assert_eq!(cell_label(0.20671), "0.207");
        assert_eq!(cell_label(12.345), "12.3");
        assert_eq!(cell_label(1234.4), "1234");
        assert_eq!(cell_label(-0.5), "\u{2212}0.500");
    }
}
