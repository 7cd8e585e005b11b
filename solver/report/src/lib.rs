//! The report of a run folder: the paper's figures as data ([`figures`], in the vocabulary of
//! [`plot`]), drawn with plotters ([`chart`], heat maps in [`heat`]) and written ([`render`]) as
//! SVG ([`svg`]) and as PNG on an anti-aliased canvas ([`raster`]) with correctly set text
//! ([`text`]), and `report.html` ([`page`]), all written by [`write_report`]. It only reads the
//! folder's files (through [`pilc::run_folder`]), so `pilc report DIR` and `pilc run` give the
//! same page.

pub mod axis;
pub mod chart;
pub mod curve;
pub mod draw_error;
pub mod figures;
pub mod heat;
pub mod identify;
pub mod page;
pub mod plot;
pub mod raster;
pub mod render;
pub mod svg;
pub mod sweep;
pub mod text;
mod write;

pub use write::{scratch_paths, write_report, write_report_with, ReportFiles, ReportOptions};

/// Folder of the figures, relative to the run folder (or the sweep folder).
pub const FIGURES_DIR: &str = "figures";

/// Why a report (of a run, an identification or a sweep) could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The run folder could not be read.
    #[error(transparent)]
    RunFolder(#[from] pilc::run_folder::RunFolderError),
    /// The run's settings give no design (the figures of the filters need it).
    #[error("the run's design cannot be rebuilt")]
    Design(#[from] pilc::design::DesignError),
    /// A reference of the run cannot be sampled again.
    #[error("reference `{name}` of the run")]
    Reference {
        /// The reference's name in the settings.
        name: String,
        /// Why it cannot be sampled.
        #[source]
        source: pilc::reference::RefError,
    },
    /// The schedule names a reference that the settings do not define.
    #[error("the schedule names reference `{0}`, which the settings do not define")]
    UnknownReference(String),
    /// A figure could not be drawn.
    #[error("cannot draw {figure}")]
    Render {
        /// The figure's file stem.
        figure: String,
        /// What went wrong drawing it.
        #[source]
        source: render::RenderError,
    },
    /// A file or folder could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file or folder.
        path: std::path::PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
}
