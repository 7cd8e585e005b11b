//! The report of a run folder: the paper's figures as data ([`figures`]), drawn with plotters
//! ([`chart`]) to SVG ([`svg`]) and to PNG on an anti-aliased canvas ([`raster`]) with correctly
//! set text ([`text`]), and `report.html` ([`page`]), all written by [`write_report`]. It only
//! reads the folder's files (through [`pilc::run_folder`]), so `pilc report DIR` and `pilc run`
//! give the same page.

pub mod axis;
pub mod chart;
pub mod curve;
pub mod figures;
pub mod heat;
pub mod identify;
pub mod page;
pub mod plot;
pub mod raster;
pub mod svg;
pub mod sweep;
pub mod text;
mod write;

pub use write::{
    scratch_paths, write_report, write_report_with, ReportFiles, ReportOptions, FIGURES_DIR,
};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    RunFolder(#[from] pilc::run_folder::RunFolderError),
    #[error("the run's design cannot be rebuilt")]
    Design(#[from] pilc::design::DesignError),
    #[error("reference `{name}` of the run")]
    Reference {
        name: String,
        #[source]
        source: pilc::reference::RefError,
    },
    #[error("the schedule names reference `{0}`, which the settings do not define")]
    UnknownReference(String),
    #[error("cannot draw {figure}")]
    Plot {
        figure: String,
        #[source]
        source: plot::PlotError,
    },
    #[error("cannot write {}", path.display())]
    Write {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
}
