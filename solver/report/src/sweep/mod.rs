//! The summary page of a sweep folder (`pilc sweep`, `pilc sweep merge`): `index.html` with the
//! RMS error after each reported trial against each varied setting per method, heat maps over
//! the first two settings, the share of runs where the paper's claims hold, and the runs that
//! failed. Built from `sweep.json` and `results.csv` alone, as a user reads them.

mod figures;
mod page;
mod table;

pub use table::CellError;

use std::path::{Path, PathBuf};
use std::time::Instant;

use pilc::run_folder::write_atomic;

use crate::plot::Figure;
use crate::render::{render_png, render_svg, PNG_SCALE};
use crate::write::{fresh_dir, replace_dir, write_err};
use crate::{scratch_paths, ReportError, FIGURES_DIR};

pub use figures::sweep_figures;
pub use table::{SweepRow, SweepTable};

/// Why a sweep's page could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SweepPageError {
    /// A file of the sweep folder could not be read.
    #[error("cannot read {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A file of the sweep folder is not as the sweep writes it.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A row of `results.csv` is not as the sweep writes it.
    #[error("{}: line {line}", path.display())]
    Row {
        /// The file.
        path: PathBuf,
        /// Its line (the header is line 1).
        line: usize,
        /// The cell that is wrong.
        #[source]
        source: table::CellError,
    },
    /// The figures or the page could not be drawn or written.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// What [`write_sweep_page`] wrote.
#[derive(Debug)]
pub struct SweepPage {
    /// The page, `index.html`.
    pub html: PathBuf,
    /// Each figure's SVG, then its PNG, in the order of the page.
    pub images: Vec<PathBuf>,
    /// Wall time of the figures and the page \[s\].
    pub seconds: f64,
}

/// Draws the figures of the sweep in `dir` into a fresh folder that then replaces `figures/`
/// whole, then writes `dir/index.html` (atomically, last, so that the page never points to a
/// figure that is not there).
pub fn write_sweep_page(dir: &Path) -> Result<SweepPage, SweepPageError> {
    let start = Instant::now();
    let table = SweepTable::read(dir)?;
    let figs = sweep_figures(&table);
    let fig_dir = dir.join(FIGURES_DIR);
    let [tmp, old] = scratch_paths(dir);
    let drawn = (|| -> Result<(), ReportError> {
        fresh_dir(&tmp)?;
        // Each figure on its own thread: a page has a few.
        std::thread::scope(|scope| {
            let jobs: Vec<_> = figs
                .iter()
                .map(|f| scope.spawn(|| render_pair(f, &tmp)))
                .collect();
            jobs.into_iter()
                .map(|j| j.join().expect("drawing a figure does not panic"))
                .collect::<Result<Vec<()>, _>>()
        })?;
        replace_dir(&tmp, &fig_dir, &old)
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e.into());
    }
    let html = dir.join("index.html");
    write_atomic(&html, page::page(&table, &figs).as_bytes()).map_err(write_err(&html))?;
    let images = figs
        .iter()
        .flat_map(|f| ["svg", "png"].map(|ext| fig_dir.join(format!("{}.{ext}", f.id))))
        .collect();
    Ok(SweepPage {
        html,
        images,
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn render_pair(fig: &Figure, into: &Path) -> Result<(), ReportError> {
    let render_err = |source| ReportError::Render {
        figure: fig.id.clone(),
        source,
    };
    let svg = render_svg(fig).map_err(render_err)?;
    let png = render_png(fig, PNG_SCALE).map_err(render_err)?;
    for (ext, bytes) in [("svg", svg.as_bytes()), ("png", &png[..])] {
        let path = into.join(format!("{}.{ext}", fig.id));
        write_atomic(&path, bytes).map_err(write_err(&path))?;
    }
    Ok(())
}
