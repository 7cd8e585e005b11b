//! A [`Figure`] written as an SVG document and as a PNG file. Both come from one drawing
//! ([`crate::chart`]) on two canvases: plotters' SVG backend ([`crate::svg`]) and the
//! anti-aliased RGB canvas of [`crate::raster`], with the text of [`crate::text`].

use std::sync::OnceLock;

use image::ImageEncoder;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::chart::{draw_figure, SUBPIXEL};
use crate::draw_error::DrawError;
use crate::plot::Figure;
use crate::raster::Raster;
use crate::svg::{self, Svg, SVG_PRECISION};
use crate::text;

/// PNG pixels per figure pixel by default (the SVG has the figure's own size).
pub const PNG_SCALE: u32 = 2;

/// plotters looks fonts up by family even where the report's canvases set the text themselves.
fn register_fonts() -> Result<(), RenderError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = REGISTERED.get_or_init(|| {
        let (regular, bold) = (dejavu::sans::regular(), dejavu::sans::bold());
        plotters::style::register_font(text::FAMILY, FontStyle::Normal, regular).is_ok()
            && plotters::style::register_font(text::FAMILY, FontStyle::Bold, bold).is_ok()
    });
    if *registered {
        Ok(())
    } else {
        Err(RenderError::Fonts)
    }
}

/// Why a figure could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// plotters did not take the embedded font.
    #[error("embedded DejaVu Sans is not a valid font")]
    Fonts,
    /// The drawing failed.
    #[error(transparent)]
    Draw(#[from] DrawError),
    /// The drawn canvas could not be presented (the SVG backend's last write).
    #[error("the canvas cannot be finished")]
    Present(#[source] DrawError),
    /// The PNG encoder failed.
    #[error("PNG encoding")]
    Png(#[source] image::ImageError),
}

/// The figure as an SVG document of [`Figure::size`].
pub fn render_svg(fig: &Figure) -> Result<String, RenderError> {
    register_fonts()?;
    let (w, h) = fig.size();
    let mut out = String::new();
    {
        let size = (w * SVG_PRECISION, h * SVG_PRECISION);
        let root = Svg(SVGBackend::with_string(&mut out, size)).into_drawing_area();
        draw_figure(&root, fig, f64::from(SVG_PRECISION))?;
        root.present()
            .map_err(|e| RenderError::Present(DrawError::backend(e)))?;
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
pub fn render_png(fig: &Figure, scale: u32) -> Result<Vec<u8>, RenderError> {
    register_fonts()?;
    let scale = scale.max(1);
    let (w, h) = fig.size();
    let (w, h) = (w * scale, h * scale);
    let mut rgb = pixels();
    rgb.clear();
    rgb.resize(w as usize * h as usize * 3, 255);
    let root = Raster::white(&mut rgb, (w, h), SUBPIXEL).into_drawing_area();
    let drawn = draw_figure(&root, fig, f64::from(scale * SUBPIXEL)).map_err(RenderError::from);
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
        .map_err(RenderError::Png)
    });
    give_back(rgb);
    encoded.map(|()| png)
}
