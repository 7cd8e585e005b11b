//! Text in the PNGs sits where the font puts it. A known string is rendered and the ink of every
//! glyph is compared with the glyph's box in the font's own layout (advance widths, kerning, side
//! bearings, one baseline), computed here from DejaVu Sans directly.
//!
//! Tolerance: 1 px on every edge of every glyph box. The rendered box is thresholded at half
//! coverage, so an edge can sit up to about half a pixel either side of the outline's exact edge;
//! the errors this test is about are whole side bearings (2-4 px at these sizes) and a baseline
//! that moves per glyph.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

use pilc_report::plot::{Axis, Figure, Panel, TITLE_HEIGHT};
use pilc_report::raster::Raster;
use pilc_report::render::{render_png, PNG_SCALE};
use pilc_report::text::FAMILY;

/// A box [px]: left, top, right, bottom.
type Box = [f32; 4];

/// The ink box of each glyph of `text` (spaces skipped) with the pen starting at `pen` on the
/// baseline, at plotters size `size` (one em is size / 1.24, as plotters writes SVG font sizes).
fn font_boxes(text: &str, size: f32, bold: bool, pen: (f32, f32)) -> Vec<Box> {
    let bytes = if bold {
        dejavu::sans::bold()
    } else {
        dejavu::sans::regular()
    };
    let font = FontRef::try_from_slice(bytes).unwrap();
    let em = size / 1.24;
    let upem = font.units_per_em().unwrap();
    let scaled = font.as_scaled(PxScale::from(em * font.height_unscaled() / upem));
    let k = em / upem; // px per font unit
    let (mut x, mut prev) = (pen.0, None);
    let mut out = Vec::new();
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            x += scaled.kern(p, id);
        }
        if let Some(o) = font.outline(id) {
            // ab_glyph keeps y up in font units: min.y is the top, max.y the bottom.
            let b = o.bounds;
            out.push([
                x + b.min.x * k,
                pen.1 - b.min.y * k,
                x + b.max.x * k,
                pen.1 - b.max.y * k,
            ]);
        }
        x += scaled.h_advance(id);
        prev = Some(id);
    }
    out
}

/// Ink boxes of an RGB image: one per run of columns with a pixel at least half covered.
fn ink_boxes(rgb: &[u8], w: usize, h: usize) -> Vec<Box> {
    let dark = |x: usize, y: usize| {
        let p = &rgb[(y * w + x) * 3..(y * w + x) * 3 + 3];
        (u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])) / 3 < 128
    };
    let mut out = Vec::new();
    let mut x = 0;
    while x < w {
        if !(0..h).any(|y| dark(x, y)) {
            x += 1;
            continue;
        }
        let start = x;
        while x < w && (0..h).any(|y| dark(x, y)) {
            x += 1;
        }
        let rows: Vec<usize> = (0..h).filter(|&y| (start..x).any(|c| dark(c, y))).collect();
        // Pixel i covers [i, i + 1].
        out.push([
            start as f32,
            rows[0] as f32,
            x as f32,
            *rows.last().unwrap() as f32 + 1.0,
        ]);
    }
    out
}

/// The largest difference between matching box edges after removing the mean offset, and the
/// mean offset itself; None when the glyph counts differ.
fn misplacement(found: &[Box], want: &[Box]) -> Option<(f32, (f32, f32))> {
    if found.len() != want.len() {
        return None;
    }
    let n = (found.len() * 2) as f32;
    let dx = found
        .iter()
        .zip(want)
        .map(|(f, w)| f[0] - w[0] + f[2] - w[2])
        .sum::<f32>()
        / n;
    let dy = found
        .iter()
        .zip(want)
        .map(|(f, w)| f[1] - w[1] + f[3] - w[3])
        .sum::<f32>()
        / n;
    let worst = found
        .iter()
        .zip(want)
        .flat_map(|(f, w)| {
            [
                f[0] - w[0] - dx,
                f[2] - w[2] - dx,
                f[1] - w[1] - dy,
                f[3] - w[3] - dy,
            ]
        })
        .fold(0.0f32, |m, e| m.max(e.abs()));
    Some((worst, (dx, dy)))
}

const W: u32 = 900;
const H: u32 = 140;
const TOP: (i32, i32) = (20, 20);

fn style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font()).pos(Pos::new(HPos::Left, VPos::Top))
}

/// `text` drawn by the report's PNG canvas, top-left anchored at [`TOP`].
fn report_raster(text: &str, size: f64) -> Vec<u8> {
    let mut rgb = vec![255u8; (W * H * 3) as usize];
    {
        let area = Raster::white(&mut rgb, (W, H), 1).into_drawing_area();
        area.draw_text(text, &style(size), TOP).unwrap();
    }
    rgb
}

/// `text` drawn by plotters' own bitmap backend and ab_glyph text, the same way.
fn plotters_raster(text: &str, size: f64) -> Vec<u8> {
    plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "font")
        .unwrap();
    let mut rgb = vec![255u8; (W * H * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut rgb, (W, H)).into_drawing_area();
        area.draw_text(text, &style(size), TOP).unwrap();
    }
    rgb
}

/// Where the font puts the glyphs for a top-left anchor at [`TOP`]: the pen half a pixel in
/// (integer coordinates are pixel centres) and the baseline 0.76 em below, as SVG's `dy`.
fn expected(text: &str, size: f64) -> Vec<Box> {
    let em = size as f32 / 1.24;
    let pen = (TOP.0 as f32 + 0.5, TOP.1 as f32 + 0.5 + 0.76 * em);
    font_boxes(text, size as f32, false, pen)
}

#[test]
fn glyphs_sit_at_the_fonts_positions_on_one_baseline() {
    // Tick labels, axis labels and panel titles of a 2x PNG, and a large size.
    for size in [26.0, 32.0, 60.0] {
        for text in ["0.01", "change", "Conv. P-ILC", "10.5 µm"] {
            if text == "change" && size < 30.0 {
                continue; // its letters touch at half coverage below ~24 px em
            }
            let found = ink_boxes(&report_raster(text, size), W as usize, H as usize);
            let want = expected(text, size);
            let (worst, (dx, dy)) = misplacement(&found, &want)
                .unwrap_or_else(|| panic!("{text} at {size}: {} glyphs found", found.len()));
            assert!(worst <= 1.0, "{text} at {size}: a glyph {worst} px off");
            assert!(
                dx.abs() <= 0.75 && dy.abs() <= 0.75,
                "{text} at {size}: placed ({dx}, {dy}) px from the anchor's position"
            );
        }
    }
    // The decimal point on the baseline: its bottom level with the digits' bottom.
    let found = ink_boxes(&report_raster("0.01", 60.0), W as usize, H as usize);
    assert!((found[1][3] - found[0][3]).abs() <= 1.0, "{found:?}");
}

#[test]
fn the_check_rejects_misplaced_glyphs() {
    // plotters' own text drawing drops each glyph's left side bearing: the check sees it.
    let size = 60.0;
    for text in ["0.01", "change"] {
        let found = ink_boxes(&plotters_raster(text, size), W as usize, H as usize);
        let bad = misplacement(&found, &expected(text, size)).is_none_or(|(worst, _)| worst > 1.0);
        assert!(bad, "{text}: plotters' drawing passes the check");
    }
    // A glyph moved by 2 px is caught.
    let mut rgb = report_raster("0.01", size);
    let boxes = ink_boxes(&rgb, W as usize, H as usize);
    let [x0, _, x1, _] = boxes[1];
    let w = W as usize;
    for y in 0..H as usize {
        for x in (x0 as usize..x1 as usize).rev() {
            let (from, to) = ((y * w + x) * 3, (y * w + x + 2) * 3);
            let px: [u8; 3] = rgb[from..from + 3].try_into().unwrap();
            rgb[to..to + 3].copy_from_slice(&px);
            rgb[from..from + 3].copy_from_slice(&[255; 3]);
        }
    }
    let (worst, _) =
        misplacement(&ink_boxes(&rgb, w, H as usize), &expected("0.01", size)).unwrap();
    assert!(worst > 1.0, "a 2 px shift found as {worst} px");
}

#[test]
fn a_figure_title_in_the_png_is_set_the_same_way() {
    let fig = Figure {
        id: "t".into(),
        title: "0.01 change".into(),
        caption: String::new(),
        panels: vec![Panel {
            x: Axis::new(""),
            y: Axis::new(""),
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (700, 300),
    };
    let png = render_png(&fig, PNG_SCALE).unwrap();
    let img = image::load_from_memory(&png).unwrap().to_rgb8();
    let (w, band) = (img.width() as usize, (TITLE_HEIGHT * PNG_SCALE) as usize);
    let rgb: Vec<u8> = img.as_raw()[..w * band * 3].to_vec();
    let found = ink_boxes(&rgb, w, band);
    // Bold, 20 px at 1x; where the title starts does not matter here, only the glyphs' layout.
    let size = 20.0 * PNG_SCALE as f32;
    let want = font_boxes(&fig.title, size, true, (0.0, 0.0));
    let (worst, _) = misplacement(&found, &want).expect("one box per glyph");
    assert!(worst <= 1.0, "a title glyph {worst} px off");
}
