//! The SVG canvas: plotters' SVG backend, measuring text with [`crate::text`] so that the SVG and
//! the PNG of a figure are laid out alike; drawn at [`SVG_PRECISION`] times the figure's size and
//! then given the figure's size, so coordinates keep a quarter pixel.

use plotters::prelude::SVGBackend;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

use crate::text;

/// Coordinates of the SVG are drawn at this many units per pixel of the figure.
pub const SVG_PRECISION: u32 = crate::chart::SUBPIXEL;

/// plotters' SVG backend with the report's text metrics.
pub struct Svg<'a>(pub SVGBackend<'a>);

type Error = <SVGBackend<'static> as DrawingBackend>::ErrorType;
type Result = std::result::Result<(), DrawingErrorKind<Error>>;

impl DrawingBackend for Svg<'_> {
    type ErrorType = Error;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> Result {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> Result {
        self.0.present()
    }
    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Result {
        self.0.draw_pixel(p, c)
    }
    fn draw_line<S: BackendStyle>(&mut self, a: BackendCoord, b: BackendCoord, s: &S) -> Result {
        self.0.draw_line(a, b, s)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Result {
        self.0.draw_rect(a, b, s, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Result {
        self.0.draw_path(path, s)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        c: BackendCoord,
        r: u32,
        s: &S,
        fill: bool,
    ) -> Result {
        self.0.draw_circle(c, r, s, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        v: I,
        s: &S,
    ) -> Result {
        self.0.fill_polygon(v, s)
    }
    fn draw_text<T: BackendTextStyle>(&mut self, t: &str, s: &T, p: BackendCoord) -> Result {
        self.0.draw_text(t, s, p)
    }
    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        t: &str,
        s: &T,
    ) -> std::result::Result<(u32, u32), DrawingErrorKind<Error>> {
        let bold = matches!(s.style(), plotters_backend::FontStyle::Bold);
        Ok(text::measure(t, s.size(), bold))
    }
}

/// Gives an SVG document drawn at [`SVG_PRECISION`] times `size` the size `size` (its viewBox
/// keeps the drawing's units), and round joins and caps to every stroke, as in the PNG.
pub fn finish(svg: String, (w, h): (u32, u32)) -> String {
    let Some(end) = svg.find('>') else {
        return svg;
    };
    let (vw, vh) = (w * SVG_PRECISION, h * SVG_PRECISION);
    let head = format!(
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {vw} {vh}\" \
         xmlns=\"http://www.w3.org/2000/svg\"><g stroke-linejoin=\"round\" stroke-linecap=\"round\">"
    );
    let body = svg[end + 1..].trim_end();
    let body = body.strip_suffix("</svg>").unwrap_or(body);
    format!("{head}{body}</g></svg>\n")
}
