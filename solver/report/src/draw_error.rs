//! Why a figure could not be drawn: the error of the drawing layer ([`crate::chart`],
//! [`crate::heat`]) that [`crate::render`] reports per figure.

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum DrawError {
    /// The canvas (plotters' SVG backend or the RGB raster) refused a drawing operation; its
    /// error type is the backend's, so it is kept boxed.
    #[error(transparent)]
    Backend(Box<dyn std::error::Error + Send + Sync>),
    /// A heat map whose values do not fill its grid.
    #[error("a heat map of {columns} x {rows} cells needs {rows} rows of {columns} values")]
    HeatMapShape {
        /// Cells across (x values).
        columns: usize,
        /// Cells down (y values).
        rows: usize,
    },
    /// One panel of the figure could not be drawn.
    #[error("panel \"{title}\"")]
    Panel {
        /// The panel's title.
        title: String,
        /// Why.
        #[source]
        source: Box<DrawError>,
    },
}

impl DrawError {
    /// A plotters drawing-area error, whatever its backend.
    pub fn backend<E>(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self
    where
        E: std::error::Error + Send + Sync + 'static,
    {
        DrawError::Backend(Box::new(e))
    }
}
