//! Text in the figures: one font (the embedded DejaVu Sans), measured the same way for SVG and
//! PNG, and drawn into PNGs glyph by glyph where the font puts each glyph (advance width, kerning,
//! side bearing, one common baseline, sub-pixel pen position).
//!
//! Written here rather than left to plotters: its ab_glyph text drawing drops every glyph's left
//! side bearing and rounds each glyph's vertical offset on its own, so letters are unevenly
//! spaced (`chan ge`) and a decimal point floats above the baseline (`0·01`).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use ab_glyph::{point, Font, FontRef, Glyph, PxScale, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::FontTransform;

/// The family named in the SVG files: DejaVu Sans where the viewer has it (the metrics the
/// layout was made with), else the viewer's sans-serif.
pub const FAMILY: &str = "DejaVu Sans, sans-serif";

/// plotters gives a font size as a line height and writes `font-size = size / 1.24` into SVG;
/// the PNG uses the same em so that both files have the same text.
pub fn em_of_size(size: f64) -> f32 {
    (size / 1.24) as f32
}

fn face(bold: bool) -> &'static FontRef<'static> {
    static REGULAR: OnceLock<FontRef<'static>> = OnceLock::new();
    static BOLD: OnceLock<FontRef<'static>> = OnceLock::new();
    let (cell, bytes) = if bold {
        (&BOLD, dejavu::sans::bold())
    } else {
        (&REGULAR, dejavu::sans::regular())
    };
    cell.get_or_init(|| FontRef::try_from_slice(bytes).expect("the dejavu crate ships valid fonts"))
}

/// Whether the font has a glyph for `c` (else it would draw the missing-glyph box).
pub fn has_glyph(c: char) -> bool {
    face(false).glyph_id(c).0 != 0 && face(true).glyph_id(c).0 != 0
}

/// A line of text set at a size: glyphs on the baseline y = 0 from pen x = 0.
pub struct Line {
    /// The glyphs, positioned (kerning applied).
    pub glyphs: Vec<Glyph>,
    /// Advance width \[px\] (what SVG's `text-anchor` centres or right-aligns).
    pub width: f32,
    /// The em \[px\] the text is set at ([`em_of_size`]).
    pub em: f32,
    /// Height of a lower-case x \[px\] (SVG's `ex`).
    pub x_height: f32,
    bold: bool,
}

/// Sets `text` at plotters size `size` (see [`em_of_size`]).
pub fn set(text: &str, size: f64, bold: bool) -> Line {
    let font = face(bold);
    let em = em_of_size(size);
    let units = font.units_per_em().unwrap_or(2048.0);
    let scale = PxScale::from(em * font.height_unscaled() / units);
    let scaled = font.as_scaled(scale);
    let mut glyphs = Vec::with_capacity(text.len());
    let mut pen = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(scale, point(pen, 0.0)));
        pen += scaled.h_advance(id);
        prev = Some(id);
    }
    let x_height = font.outline(font.glyph_id('x')).map_or(0.55 * em, |o| {
        (o.bounds.max.y - o.bounds.min.y).abs() * em / units
    });
    Line {
        glyphs,
        width: pen,
        em,
        x_height,
        bold,
    }
}

/// Width and height \[px\] of `text` as plotters asks for them (advance width, one em).
pub fn measure(text: &str, size: f64, bold: bool) -> (u32, u32) {
    let (w, h) = measure_f(text, size, bold);
    (w.ceil() as u32, h.ceil() as u32)
}

/// [`measure`] before rounding up.
pub fn measure_f(text: &str, size: f64, bold: bool) -> (f32, f32) {
    let line = set(text, size, bold);
    (line.width, line.em)
}

/// Where the pen starts relative to the anchor point, in the text's own frame: SVG's
/// `text-anchor` horizontally; vertically the `dy` plotters' SVG backend writes (`0.76em` below a
/// top anchor, `0.5ex` below a centre anchor, `0.5ex` above a bottom anchor).
pub fn origin(line: &Line, h: HPos, v: VPos) -> (f32, f32) {
    let x = match h {
        HPos::Left => 0.0,
        HPos::Center => -line.width / 2.0,
        HPos::Right => -line.width,
    };
    let y = match v {
        VPos::Top => 0.76 * line.em,
        VPos::Center => 0.5 * line.x_height,
        VPos::Bottom => -0.5 * line.x_height,
    };
    (x, y)
}

/// A glyph rasterized at a sub-pixel offset: coverage in 0..=255 of `w` columns of cells from
/// (x0, y0), row by row.
pub struct Bitmap {
    /// Column of the first cell, relative to the whole pixel the glyph is placed at.
    pub x0: i32,
    /// Row of the first cell, relative to the whole pixel the glyph is placed at.
    pub y0: i32,
    /// Columns per row.
    pub w: usize,
    /// Coverage of each cell, row by row.
    pub coverage: Vec<u8>,
}

/// Sub-pixel positions are kept to an eighth of a pixel, so that a glyph at one size is drawn
/// from at most 64 rasterizations however often the report prints it.
const SUBPIXEL: f32 = 8.0;

type BitmapKey = (bool, u16, u32, u8, u8);

/// Every glyph bitmap made so far, shared by the threads that draw figures and kept from one
/// report to the next (a few hundred small bitmaps).
fn bitmaps() -> &'static Mutex<HashMap<BitmapKey, Arc<Bitmap>>> {
    static BITMAPS: OnceLock<Mutex<HashMap<BitmapKey, Arc<Bitmap>>>> = OnceLock::new();
    BITMAPS.get_or_init(Mutex::default)
}

fn bitmap(bold: bool, g: &Glyph, (fx, fy): (u8, u8)) -> Arc<Bitmap> {
    let key = (bold, g.id.0, g.scale.y.to_bits(), fx, fy);
    let cache = bitmaps();
    if let Some(b) = cache.lock().unwrap_or_else(|p| p.into_inner()).get(&key) {
        return b.clone();
    }
    let mut at = g.clone();
    at.position = point(f32::from(fx) / SUBPIXEL, f32::from(fy) / SUBPIXEL);
    let b = Arc::new(match face(bold).outline_glyph(at) {
        Some(outline) => {
            let r = outline.px_bounds();
            let (w, h) = (r.width() as usize, r.height() as usize);
            let mut coverage = vec![0u8; w * h];
            outline.draw(|x, y, c| {
                coverage[y as usize * w + x as usize] = (c.min(1.0) * 255.0 + 0.5) as u8;
            });
            Bitmap {
                x0: r.min.x as i32,
                y0: r.min.y as i32,
                w,
                coverage,
            }
        }
        None => Bitmap {
            x0: 0,
            y0: 0,
            w: 0,
            coverage: Vec::new(),
        }, // a space
    });
    cache
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .insert(key, b.clone());
    b
}

/// The bitmap of every glyph of the line with the pen starting at `(x0, y0)` in the text's frame,
/// each with the cell where its bitmap starts. Pixel (i, j) covers [i, i + 1] x [j, j + 1].
pub fn glyph_bitmaps(line: &Line, (x0, y0): (f32, f32)) -> Vec<((i32, i32), Arc<Bitmap>)> {
    line.glyphs
        .iter()
        .map(|g| {
            let (x, y) = (g.position.x + x0, g.position.y + y0);
            let (ix, iy) = (x.floor(), y.floor());
            let frac =
                |v: f32| (((v * SUBPIXEL).round() as i32).clamp(0, SUBPIXEL as i32 - 1)) as u8;
            let b = bitmap(line.bold, g, (frac(x - ix), frac(y - iy)));
            ((ix as i32 + b.x0, iy as i32 + b.y0), b)
        })
        .collect()
}

/// Where cell (u, v) of the text's frame goes when the text is turned by `transform` about its
/// origin (plotters' rotations): the cell [u, u+1] x [v, v+1] turned.
pub fn turn(transform: &FontTransform, (u, v): (i32, i32)) -> (i32, i32) {
    match transform {
        FontTransform::None => (u, v),
        FontTransform::Rotate90 => (-v - 1, u),
        FontTransform::Rotate180 => (-u - 1, -v - 1),
        FontTransform::Rotate270 => (v, -u - 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kerning_and_advances_add_up() {
        // DejaVu Sans kerns "AV": the pair is narrower than its two advances.
        let av = set("AV", 26.0, false);
        let a = set("A", 26.0, false).width;
        let v = set("V", 26.0, false).width;
        assert!(av.width < a + v - 0.5, "{} vs {}", av.width, a + v);
        // Same em as the SVG: plotters writes font-size = size / 1.24.
        assert!((set("x", 24.8, false).em - 20.0).abs() < 1e-4);
        assert!(has_glyph('µ') && has_glyph('θ') && has_glyph('−') && has_glyph('²'));
        assert!(!has_glyph('\u{10FFFD}'));
    }

    #[test]
    fn anchors_follow_svg() {
        let l = set("0.01", 31.0, false);
        assert_eq!(origin(&l, HPos::Left, VPos::Top), (0.0, 0.76 * l.em));
        let (x, _) = origin(&l, HPos::Center, VPos::Center);
        assert!((x + l.width / 2.0).abs() < 1e-6);
        let (x, y) = origin(&l, HPos::Right, VPos::Bottom);
        assert!((x + l.width).abs() < 1e-6);
        // DejaVu Sans: x-height 1120 of 2048 units per em.
        assert!(
            (y + 0.5 * 1120.0 / 2048.0 * l.em).abs() < 0.02 * l.em,
            "{y}"
        );
    }
}
