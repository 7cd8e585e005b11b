//! The PNG canvas: a plotters backend over an RGB buffer with anti-aliased strokes, discs and
//! markers, crisp axis-parallel lines and the text of [`crate::text`]. plotters hands a backend
//! whole-number coordinates; this one takes `sub` of them per pixel, so curves keep sub-pixel
//! positions (snapped to whole pixels, a sparse curve shows a kink at every vertex).
//!
//! Written here, not taken from plotters' `BitMapBackend` or tiny-skia: plotters fills wide lines
//! as polygons without anti-aliasing and joins them with unbounded miters (a one-sample spike
//! becomes a long needle), and tiny-skia's general path pipeline took 5-10x longer for the
//! report's thousands of short grid lines and dense curves. Strokes here are round-capped
//! capsules, so joins are round by construction and the SVG (drawn with round joins too) matches.

use std::convert::Infallible;
use std::sync::Mutex;

use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontTransform,
};

use crate::text;

type Result = std::result::Result<(), DrawingErrorKind<Infallible>>;

/// The coverage of the stroke being drawn, one byte per pixel, and the runs of cells it touched.
/// All zero (and empty) between strokes, so it is kept for the next image instead of being
/// allocated and cleared for every one.
#[derive(Default)]
struct Scratch {
    mask: Vec<u8>,
    runs: Vec<(u32, u32)>,
}

/// Scratch of canvases drawn before, one per canvas drawing at a time.
static SCRATCH: Mutex<Vec<Scratch>> = Mutex::new(Vec::new());

/// An RGB image being drawn.
pub struct Raster<'a> {
    rgb: &'a mut [u8],
    w: i32,
    h: i32,
    /// plotters' coordinate units per pixel.
    sub: i32,
    /// The whole image is still this one colour (nothing drawn yet).
    blank: Option<[u8; 3]>,
    scratch: Scratch,
}

impl<'a> Raster<'a> {
    /// `rgb` holds `w * h` RGB pixels, row by row, all white; plotters draws on it in `sub`
    /// units per pixel.
    pub fn white(rgb: &'a mut [u8], (w, h): (u32, u32), sub: u32) -> Self {
        assert_eq!(
            rgb.len(),
            w as usize * h as usize * 3,
            "buffer of w x h RGB"
        );
        debug_assert!(rgb.iter().all(|&v| v == 255), "a white buffer");
        let mut scratch = SCRATCH
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .pop()
            .unwrap_or_default();
        let n = w as usize * h as usize;
        if scratch.mask.len() < n {
            scratch.mask.resize(n, 0);
        }
        Self {
            rgb,
            w: w as i32,
            h: h as i32,
            sub: sub.max(1) as i32,
            blank: Some([255; 3]),
            scratch,
        }
    }

    /// A point in pixels (pixel centres at whole numbers).
    fn at(&self, p: BackendCoord) -> (f32, f32) {
        let k = self.sub as f32;
        (p.0 as f32 / k, p.1 as f32 / k)
    }

    /// The pixel nearest to a coordinate.
    fn pixel(&self, v: i32) -> i32 {
        (v as f32 / self.sub as f32).round() as i32
    }

    /// A length in pixels.
    fn len(&self, v: u32) -> f32 {
        v as f32 / self.sub as f32
    }

    /// Mixes `c` into pixel (x, y) with opacity `a` in [0, 1]; outside the image, nothing.
    #[inline]
    fn blend(&mut self, x: i32, y: i32, c: BackendColor, a: f32) {
        self.blank = None;
        if x < 0 || y < 0 || x >= self.w || y >= self.h || a <= 0.0 {
            return;
        }
        let k = (y as usize * self.w as usize + x as usize) * 3;
        let a = (a * c.alpha as f32).min(1.0);
        let px = &mut self.rgb[k..k + 3];
        for (p, v) in px.iter_mut().zip([c.rgb.0, c.rgb.1, c.rgb.2]) {
            *p = (f32::from(*p) + (f32::from(v) - f32::from(*p)) * a + 0.5) as u8;
        }
    }

    /// Fills the pixels [x0, x1] x [y0, y1] (inclusive, clipped).
    fn fill_box(&mut self, (x0, y0): (i32, i32), (x1, y1): (i32, i32), c: BackendColor) {
        let (x0, x1) = (x0.max(0), x1.min(self.w - 1));
        let (y0, y1) = (y0.max(0), y1.min(self.h - 1));
        if x0 > x1 || y0 > y1 {
            return;
        }
        let rgb = [c.rgb.0, c.rgb.1, c.rgb.2];
        let whole = (x0, y0, x1, y1) == (0, 0, self.w - 1, self.h - 1);
        if whole && c.alpha >= 1.0 && self.blank == Some(rgb) {
            return; // the background it already has
        }
        self.blank = None;
        if c.alpha >= 1.0 {
            let pattern: Vec<u8> = std::iter::repeat_n(rgb, (x1 - x0 + 1) as usize)
                .flatten()
                .collect();
            let w = self.w as usize;
            for y in y0 as usize..=y1 as usize {
                let at = (y * w + x0 as usize) * 3;
                self.rgb[at..at + pattern.len()].copy_from_slice(&pattern);
            }
        } else {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    self.blend(x, y, c, 1.0);
                }
            }
        }
    }

    /// Strokes the polyline `pts` (pixel centres at integer coordinates) `width` px wide with
    /// round caps and joins: the coverage of every pixel is the largest over the segments'
    /// capsules, so overlapping segments do not darken their joints.
    fn stroke(&mut self, pts: &[(f32, f32)], width: f32, c: BackendColor) {
        let r = width.max(1.0) / 2.0;
        // Coverage is zero from r + 0.5 on.
        let reach = r + 0.5;
        let (mut lo, mut hi) = ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN));
        for p in pts {
            lo = (lo.0.min(p.0), lo.1.min(p.1));
            hi = (hi.0.max(p.0), hi.1.max(p.1));
        }
        let bounds = Bounds {
            x0: ((lo.0 - reach).floor() as i32).max(0),
            y0: ((lo.1 - reach).floor() as i32).max(0),
            x1: ((hi.0 + reach).ceil() as i32).min(self.w - 1),
            y1: ((hi.1 + reach).ceil() as i32).min(self.h - 1),
        };
        if bounds.x0 > bounds.x1 || bounds.y0 > bounds.y1 {
            return;
        }
        self.blank = None;
        let mut cover = Cover {
            mask: &mut self.scratch.mask,
            runs: &mut self.scratch.runs,
            w: self.w as usize,
            r,
            bounds,
        };
        match pts {
            [p] => cover.segment(*p, *p),
            _ => pts.windows(2).for_each(|w| cover.segment(w[0], w[1])),
        }
        // Composite the touched cells once each (runs overlap: a cell is zeroed once drawn) and
        // leave the mask zero again.
        for (a, b) in self.scratch.runs.drain(..) {
            let (a, b) = (a as usize, b as usize);
            blend_row(&mut self.rgb[a * 3..b * 3], &self.scratch.mask[a..b], c);
            self.scratch.mask[a..b].fill(0);
        }
    }

    /// An anti-aliased disc (or ring of `width` when not filled).
    fn disc(&mut self, (cx, cy): (f32, f32), radius: f32, width: f32, fill: bool, c: BackendColor) {
        let reach = radius + width / 2.0 + 1.0;
        for y in (cy - reach).floor() as i32..=(cy + reach).ceil() as i32 {
            for x in (cx - reach).floor() as i32..=(cx + reach).ceil() as i32 {
                let d = ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt();
                let cov = if fill {
                    radius + 0.5 - d
                } else {
                    width / 2.0 + 0.5 - (d - radius).abs()
                };
                self.blend(x, y, c, cov.clamp(0.0, 1.0));
            }
        }
    }

    /// An anti-aliased convex polygon: coverage from the distance to the nearest edge.
    fn convex(&mut self, v: &[(f32, f32)], c: BackendColor) {
        // Orientation of the polygon, so that "inside" is the positive side of every edge.
        let area: f32 = (0..v.len())
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum();
        let s = area.signum();
        let edges: Vec<((f32, f32), (f32, f32))> = (0..v.len())
            .filter_map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                let l = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
                (l > 1e-6).then(|| (a, (s * -(b.1 - a.1) / l, s * (b.0 - a.0) / l)))
            })
            .collect();
        let (lo, hi) = v.iter().fold(
            ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN)),
            |(lo, hi), p| {
                (
                    (lo.0.min(p.0), lo.1.min(p.1)),
                    (hi.0.max(p.0), hi.1.max(p.1)),
                )
            },
        );
        for y in (lo.1 - 1.0).floor() as i32..=(hi.1 + 1.0).ceil() as i32 {
            for x in (lo.0 - 1.0).floor() as i32..=(hi.0 + 1.0).ceil() as i32 {
                let p = (x as f32, y as f32);
                let inside = edges
                    .iter()
                    .map(|(a, n)| (p.0 - a.0) * n.0 + (p.1 - a.1) * n.1)
                    .fold(f32::MAX, f32::min);
                self.blend(x, y, c, (inside + 0.5).clamp(0.0, 1.0));
            }
        }
    }
}

impl Drop for Raster<'_> {
    fn drop(&mut self) {
        let scratch = std::mem::take(&mut self.scratch);
        let mut pool = SCRATCH.lock().unwrap_or_else(|p| p.into_inner());
        pool.push(scratch);
        pool.sort_by_key(|s| std::cmp::Reverse(s.mask.len()));
        pool.truncate(std::thread::available_parallelism().map_or(2, |n| n.get()));
    }
}

/// The pixels a stroke may touch (inclusive).
#[derive(Clone, Copy)]
struct Bounds {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

/// The coverage mask of one stroke being built.
struct Cover<'m> {
    mask: &'m mut [u8],
    /// The runs of cells written, as [start, end) indices.
    runs: &'m mut Vec<(u32, u32)>,
    w: usize,
    r: f32,
    bounds: Bounds,
}

impl Cover<'_> {
    /// Raises the mask to the coverage of the capsule of radius `r` around segment a-b.
    fn segment(&mut self, a: (f32, f32), b: (f32, f32)) {
        let (r, bd) = (self.r, self.bounds);
        let reach = r + 0.5;
        let d = (b.0 - a.0, b.1 - a.1);
        let len2 = d.0 * d.0 + d.1 * d.1;
        let inv = if len2 > 0.0 { 1.0 / len2 } else { 0.0 };
        let len = len2.sqrt();
        let ys = ((a.1.min(b.1) - reach).floor() as i32).max(bd.y0);
        let ye = ((a.1.max(b.1) + reach).ceil() as i32).min(bd.y1);
        let r2 = reach * reach;
        // The row's chord of a disc of radius `reach` about `c`, if it meets the row.
        let chord = |c: (f32, f32), y: f32| {
            let v = y - c.1;
            (v * v < r2).then(|| {
                let h = (r2 - v * v).sqrt();
                (c.0 - h, c.0 + h)
            })
        };
        for y in ys..=ye {
            let fy = y as f32;
            let py = fy - a.1;
            // The row's chord of the capsule (convex, so one interval): the hull of the end
            // discs' chords and of the chord of the rectangle between them.
            let mut hull: Option<(f32, f32)> = None;
            let mut join = |iv: Option<(f32, f32)>| {
                if let Some((lo, hi)) = iv.filter(|(lo, hi)| lo <= hi) {
                    hull = Some(hull.map_or((lo, hi), |(l, h)| (l.min(lo), h.max(hi))));
                }
            };
            join(chord(a, fy));
            join(chord(b, fy));
            if len > 1e-6 {
                // Within `reach` of the line: |d.0 py - d.1 px| <= reach len.
                let strip = if d.1.abs() > 1e-6 {
                    let (c, h) = (py * d.0 / d.1, reach * len / d.1.abs());
                    Some((c - h, c + h))
                } else {
                    (py.abs() < reach).then_some((f32::MIN, f32::MAX))
                };
                // Projection inside the segment: 0 <= px d.0 + py d.1 <= len2.
                let slab = if d.0.abs() > 1e-6 {
                    let (u, v) = (-py * d.1 / d.0, (len2 - py * d.1) / d.0);
                    Some((u.min(v), u.max(v)))
                } else {
                    (0.0..=len2)
                        .contains(&(py * d.1))
                        .then_some((f32::MIN, f32::MAX))
                };
                if let (Some(s), Some(t)) = (strip, slab) {
                    join(Some((a.0 + s.0.max(t.0), a.0 + s.1.min(t.1))));
                }
            }
            let Some((xa, xb)) = hull else { continue };
            // Coverage is non-zero strictly inside the chord.
            let xs = (xa.ceil() as i32).max(bd.x0);
            let xe = (xb.floor() as i32).min(bd.x1);
            if xs > xe {
                continue;
            }
            let row = y as usize * self.w;
            self.runs
                .push(((row + xs as usize) as u32, (row + xe as usize + 1) as u32));
            let cells = &mut self.mask[row + xs as usize..=row + xe as usize];
            let x0 = xs as f32 - a.0;
            // Branch-free so that it vectorises: coverage from the distance to the segment.
            for (i, m) in cells.iter_mut().enumerate() {
                let px = x0 + i as f32;
                let t = ((px * d.0 + py * d.1) * inv).clamp(0.0, 1.0);
                let (qx, qy) = (px - t * d.0, py - t * d.1);
                let dist = (qx * qx + qy * qy).sqrt();
                let cov = ((reach - dist).clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
                *m = (*m).max(cov);
            }
        }
    }
}

/// Mixes colour `c` into the RGB pixels `px` with the 0..=255 coverages `cov`.
fn blend_row(px: &mut [u8], cov: &[u8], c: BackendColor) {
    let rgb = [c.rgb.0, c.rgb.1, c.rgb.2];
    let alpha = (c.alpha.clamp(0.0, 1.0) * 255.0).round() as u32;
    for (p, &m) in px.chunks_exact_mut(3).zip(cov) {
        let k = u32::from(m) * alpha; // 0 ..= 255^2
        if k == 0 {
            continue;
        }
        for (p, v) in p.iter_mut().zip(rgb) {
            let (p0, v) = (u32::from(*p), u32::from(v));
            *p = ((p0 * (65025 - k) + v * k + 32512) / 65025) as u8;
        }
    }
}

fn is_convex(v: &[(f32, f32)]) -> bool {
    let n = v.len();
    let mut sign = 0.0f32;
    for i in 0..n {
        let (a, b, c) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
        let cross = (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0);
        if cross.abs() > 1e-6 {
            if sign != 0.0 && cross.signum() != sign {
                return false;
            }
            sign = cross.signum();
        }
    }
    true
}

impl DrawingBackend for Raster<'_> {
    type ErrorType = Infallible;

    fn get_size(&self) -> (u32, u32) {
        ((self.w * self.sub) as u32, (self.h * self.sub) as u32)
    }

    fn ensure_prepared(&mut self) -> Result {
        Ok(())
    }

    fn present(&mut self) -> Result {
        Ok(())
    }

    fn draw_pixel(&mut self, (x, y): BackendCoord, c: BackendColor) -> Result {
        self.blend(self.pixel(x), self.pixel(y), c, 1.0);
        Ok(())
    }

    fn draw_line<S: BackendStyle>(&mut self, a: BackendCoord, b: BackendCoord, s: &S) -> Result {
        let w = self.len(s.stroke_width()).max(1.0);
        if a.0 == b.0 || a.1 == b.1 {
            // Axis-parallel (grid, ticks, axes): whole pixels, at least one wide.
            let n = w.round() as i32;
            let (lo, hi) = ((a.0.min(b.0), a.1.min(b.1)), (a.0.max(b.0), a.1.max(b.1)));
            let k = self.sub as f32;
            let first = |c: i32| (c as f32 / k - (n - 1) as f32 / 2.0).round() as i32;
            if a.0 == b.0 {
                let x = first(lo.0);
                let (y0, y1) = (self.pixel(lo.1), self.pixel(hi.1));
                self.fill_box((x, y0), (x + n - 1, y1), s.color());
            } else {
                let y = first(lo.1);
                let (x0, x1) = (self.pixel(lo.0), self.pixel(hi.0));
                self.fill_box((x0, y), (x1, y + n - 1), s.color());
            }
            return Ok(());
        }
        self.stroke(&[self.at(a), self.at(b)], w, s.color());
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Result {
        let (lo, hi) = ((a.0.min(b.0), a.1.min(b.1)), (a.0.max(b.0), a.1.max(b.1)));
        if fill {
            let (p, q) = (
                (self.pixel(lo.0), self.pixel(lo.1)),
                (self.pixel(hi.0), self.pixel(hi.1)),
            );
            self.fill_box(p, q, s.color());
            return Ok(());
        }
        for (p, q) in [
            (lo, (hi.0, lo.1)),
            ((hi.0, lo.1), hi),
            (hi, (lo.0, hi.1)),
            ((lo.0, hi.1), lo),
        ] {
            self.draw_line(p, q, s)?;
        }
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Result {
        let pts: Vec<(f32, f32)> = path.into_iter().map(|p| self.at(p)).collect();
        if !pts.is_empty() && s.color().alpha > 0.0 {
            let w = self.len(s.stroke_width()).max(1.0);
            self.stroke(&pts, w, s.color());
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        c: BackendCoord,
        radius: u32,
        s: &S,
        fill: bool,
    ) -> Result {
        let w = self.len(s.stroke_width()).max(1.0);
        self.disc(self.at(c), self.len(radius), w, fill, s.color());
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        s: &S,
    ) -> Result {
        let v: Vec<BackendCoord> = vert.into_iter().collect();
        let vf: Vec<(f32, f32)> = v.iter().map(|&p| self.at(p)).collect();
        if v.len() >= 3 && is_convex(&vf) {
            self.convex(&vf, s.color());
            Ok(())
        } else {
            // Spans in plotters' units, drawn back through this canvas.
            plotters_backend::rasterizer::fill_polygon(self, &v, s)
        }
    }

    fn draw_text<T: BackendTextStyle>(&mut self, s: &str, style: &T, pos: BackendCoord) -> Result {
        let bold = matches!(style.style(), plotters_backend::FontStyle::Bold);
        let line = text::set(s, style.size() / f64::from(self.sub), bold);
        let anchor = style.anchor();
        let (ox, oy) = text::origin(&line, anchor.h_pos, anchor.v_pos);
        let c = style.color();
        let transform = style.transform();
        let (ax, ay) = self.at(pos);
        if matches!(transform, FontTransform::None) {
            // At the anchor's sub-pixel position; integer pixel coordinates are pixel centres,
            // so the text frame starts half a pixel in.
            for ((bx, by), b) in text::glyph_bitmaps(&line, (ax + ox + 0.5, ay + oy + 0.5)) {
                for (j, row) in b.coverage.chunks_exact(b.w.max(1)).enumerate() {
                    let y = by + j as i32;
                    if b.w == 0 || y < 0 || y >= self.h {
                        continue;
                    }
                    // The row, clipped to the image.
                    let skip = (-bx).max(0) as usize;
                    let take = ((self.w - bx).max(0) as usize).min(b.w);
                    if skip >= take {
                        continue;
                    }
                    let at = (y as usize * self.w as usize + (bx + skip as i32) as usize) * 3;
                    let px = &mut self.rgb[at..at + (take - skip) * 3];
                    blend_row(px, &row[skip..take], c);
                }
            }
            self.blank = None;
            return Ok(());
        }
        // Turned text (axis titles): about the anchor's nearest pixel.
        let (px, py) = (ax.round() as i32, ay.round() as i32);
        for ((bx, by), b) in text::glyph_bitmaps(&line, (ox + 0.5, oy + 0.5)) {
            for (k, &cov) in b.coverage.iter().enumerate().filter(|(_, v)| **v != 0) {
                let cell = (bx + (k % b.w) as i32, by + (k / b.w) as i32);
                let (x, y) = text::turn(&transform, cell);
                self.blend(px + x, py + y, c, f32::from(cov) / 255.0);
            }
        }
        Ok(())
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        s: &str,
        style: &T,
    ) -> std::result::Result<(u32, u32), DrawingErrorKind<Infallible>> {
        let bold = matches!(style.style(), plotters_backend::FontStyle::Bold);
        let k = f64::from(self.sub);
        let (w, h) = text::measure_f(s, style.size() / k, bold);
        Ok(((w * k as f32).ceil() as u32, (h * k as f32).ceil() as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::Raster;
    use plotters::prelude::*;

    const W: u32 = 80;

    /// Draws with `f` on a white 80 x 80 canvas; returns the coverage (0 white .. 1 black) of
    /// each pixel.
    fn ink(f: impl FnOnce(&DrawingArea<Raster, plotters::coord::Shift>)) -> Vec<f64> {
        let mut rgb = vec![255u8; (W * W * 3) as usize];
        {
            let area = Raster::white(&mut rgb, (W, W), 1).into_drawing_area();
            f(&area);
        }
        rgb.chunks(3)
            .map(|p| 1.0 - f64::from(p[0]) / 255.0)
            .collect()
    }

    fn at(v: &[f64], x: u32, y: u32) -> f64 {
        v[(y * W + x) as usize]
    }

    #[test]
    fn a_stroke_covers_its_area_with_round_caps() {
        let v = ink(|a| {
            let path = PathElement::new([(10, 40), (60, 40)], BLACK.stroke_width(3));
            a.draw(&path).unwrap();
        });
        // 50 px x 3 px plus two half discs of radius 1.5: 157 px^2, within 3 % (edge pixels
        // are covered by their distance, not by exact area).
        let total: f64 = v.iter().sum();
        assert!((total - 157.07).abs() < 0.03 * 157.07, "{total}");
        assert_eq!(
            (at(&v, 30, 39), at(&v, 30, 40), at(&v, 30, 41)),
            (1.0, 1.0, 1.0)
        );
        assert_eq!((at(&v, 30, 37), at(&v, 30, 43)), (0.0, 0.0));
    }

    #[test]
    fn a_spike_gets_no_needle_and_overlaps_do_not_darken() {
        // A one-sample spike: round joins end within the stroke's radius of the tip.
        let v = ink(|a| {
            let pts = [(10, 60), (11, 60), (12, 10), (13, 60), (14, 60)];
            a.draw(&PathElement::new(pts, BLACK.stroke_width(3)))
                .unwrap();
        });
        let top = (0..W)
            .find(|&y| (0..W).any(|x| at(&v, x, y) > 0.0))
            .unwrap();
        assert!(top >= 8, "ink {} px above the tip", 10 - top);
        // There and back over the same pixels with half-transparent ink: one layer of ink.
        let v = ink(|a| {
            let pts = [(10, 40), (60, 40), (10, 40)];
            a.draw(&PathElement::new(pts, BLACK.mix(0.5).stroke_width(3)))
                .unwrap();
        });
        assert!((at(&v, 30, 40) - 0.5).abs() < 0.01, "{}", at(&v, 30, 40));
    }

    #[test]
    fn coordinates_keep_sub_pixel_positions() {
        // Four units per pixel: a 1 px line at y = 40.5 px lies across rows 40 and 41.
        let mut rgb = vec![255u8; (W * W * 3) as usize];
        {
            let area = Raster::white(&mut rgb, (W, W), 4).into_drawing_area();
            assert_eq!(area.dim_in_pixel(), (4 * W, 4 * W));
            let path = PathElement::new([(40, 162), (240, 162)], BLACK.stroke_width(4));
            area.draw(&path).unwrap();
        }
        let v: Vec<f64> = rgb
            .chunks(3)
            .map(|p| 1.0 - f64::from(p[0]) / 255.0)
            .collect();
        let (a, b) = (at(&v, 30, 40), at(&v, 30, 41));
        assert!((a - 0.5).abs() < 0.02 && (b - 0.5).abs() < 0.02, "{a} {b}");
        let total: f64 = v.iter().sum();
        assert!(
            (total - 51.0).abs() < 1.5,
            "50 px x 1 px with caps: {total}"
        );
    }

    #[test]
    fn discs_and_convex_markers_cover_their_area() {
        let v = ink(|a| {
            a.draw(&Circle::new((40, 40), 10, BLACK.filled())).unwrap();
        });
        let total: f64 = v.iter().sum();
        let want = std::f64::consts::PI * 100.0;
        assert!((total - want).abs() < 0.02 * want, "{total}");
        let v = ink(|a| {
            a.draw(&TriangleMarker::new((40, 40), 20, BLACK.filled()))
                .unwrap();
        });
        let total: f64 = v.iter().sum();
        assert!(total > 300.0 && at(&v, 40, 40) == 1.0, "{total}");
    }
}
