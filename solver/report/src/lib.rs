//! The report of a run folder: the paper's figures as data ([`figures`]), drawn with plotters to
//! SVG and PNG ([`plot`]), and `report.html` ([`html`]). It only reads the folder's files (through
//! [`pilc::run_folder`]), so `pilc report DIR` and `pilc run` give the same page.

pub mod figures;
pub mod html;
pub mod identify;
pub mod plot;

pub use html::{write_report, ReportFiles, FIGURES_DIR};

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
