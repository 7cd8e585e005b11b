//! Writing a run's report: every figure as SVG and PNG into `figures/`, rendered on every core,
//! then `report.html`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use crate::figures::figures;
use crate::page::page;
use crate::plot::{render_png, render_svg, Figure, PNG_SCALE};
use crate::ReportError;
use pilc::run_folder::{write_atomic, RunFolder};

/// Folder of the figures, relative to the run folder.
pub const FIGURES_DIR: &str = "figures";

/// How the report is drawn.
#[derive(Clone, Copy, Debug)]
pub struct ReportOptions {
    /// PNG pixels per figure pixel (the SVG and the page use the figure's own size).
    pub png_scale: u32,
    /// Threads that render figures; 0: one per core.
    pub threads: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            png_scale: PNG_SCALE,
            threads: 0,
        }
    }
}

/// What [`write_report`] wrote.
#[derive(Debug)]
pub struct ReportFiles {
    pub html: PathBuf,
    /// Every SVG and PNG file, in the order of the page (each figure's SVG, then its PNG).
    pub images: Vec<PathBuf>,
    pub seconds: f64,
}

/// [`write_report_with`] the default options.
pub fn write_report(dir: &Path) -> Result<ReportFiles, ReportError> {
    write_report_with(dir, &ReportOptions::default())
}

/// One file to render: figure `fig`, as PNG or SVG.
#[derive(Clone, Copy)]
struct Job {
    fig: usize,
    png: bool,
}

impl Job {
    fn path(self, fig: &Figure, dir: &Path) -> PathBuf {
        let ext = if self.png { "png" } else { "svg" };
        dir.join(format!("{}.{ext}", fig.id))
    }
}

fn render_and_write(fig: &Figure, png: bool, path: &Path, scale: u32) -> Result<(), ReportError> {
    let plot_err = |source| ReportError::Plot {
        figure: fig.id.clone(),
        source,
    };
    let bytes = if png {
        render_png(fig, scale).map_err(plot_err)?
    } else {
        render_svg(fig).map_err(plot_err)?.into_bytes()
    };
    // A plain write: the folder is published whole by a rename once every file is in it.
    std::fs::write(path, &bytes).map_err(|source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    })
}

fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Replaces folder `to` by folder `from` (`to` need not exist).
fn replace_dir(from: &Path, to: &Path) -> Result<(), ReportError> {
    let name = to.file_name().and_then(|n| n.to_str()).unwrap_or("dir");
    let old = to.with_file_name(format!(".{name}.old-{}", std::process::id()));
    if to.exists() {
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(write_err(&old))?;
        }
        std::fs::rename(to, &old).map_err(write_err(to))?;
    }
    std::fs::rename(from, to).map_err(write_err(to))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(write_err(&old))?;
    }
    Ok(())
}

/// Renders every job on `threads` threads into `into`; the first failure stops the others.
fn render_all(
    figs: &[Figure],
    jobs: &[Job],
    into: &Path,
    threads: usize,
    scale: u32,
) -> Result<(), ReportError> {
    let next = AtomicUsize::new(0);
    let failure: Mutex<Option<ReportError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&job) = jobs.get(k) else { break };
                let fig = &figs[job.fig];
                if let Err(e) = render_and_write(fig, job.png, &job.path(fig, into), scale) {
                    let mut slot = failure.lock().unwrap_or_else(|p| p.into_inner());
                    slot.get_or_insert(e);
                    next.store(jobs.len(), Ordering::Relaxed); // the others stop too
                    break;
                }
            });
        }
    });
    match failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Renders every figure of the run in `dir` and writes `dir/report.html` (last, so a page never
/// points to a figure that is not there yet).
pub fn write_report_with(dir: &Path, opts: &ReportOptions) -> Result<ReportFiles, ReportError> {
    let start = Instant::now();
    let rec = RunFolder::open(dir)?;
    let figs = figures(&rec)?;
    // The PNGs of the largest figures first, so that no thread is left with a big one at the end.
    let mut jobs: Vec<Job> = (0..figs.len())
        .flat_map(|fig| [Job { fig, png: true }, Job { fig, png: false }])
        .collect();
    let cost = |j: &Job| {
        let (w, h) = figs[j.fig].size();
        u64::from(w) * u64::from(h) * if j.png { 4 } else { 1 }
    };
    jobs.sort_by_key(|j| std::cmp::Reverse(cost(j)));
    let threads = match opts.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .clamp(1, jobs.len().max(1));

    // Drawn into a fresh folder that then replaces figures/ whole: no file of an earlier report
    // stays beside these, and figures/ never holds a half-written file.
    let fig_dir = dir.join(FIGURES_DIR);
    let tmp = dir.join(format!(".{FIGURES_DIR}.tmp-{}", std::process::id()));
    let drawn = (|| {
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(write_err(&tmp))?;
        }
        std::fs::create_dir_all(&tmp).map_err(write_err(&tmp))?;
        render_all(&figs, &jobs, &tmp, threads, opts.png_scale.max(1))?;
        replace_dir(&tmp, &fig_dir)
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let html = dir.join("report.html");
    write_atomic(&html, page(&rec, &figs).as_bytes()).map_err(write_err(&html))?;
    let images = (0..figs.len())
        .flat_map(|fig| [Job { fig, png: false }, Job { fig, png: true }])
        .map(|j| j.path(&figs[j.fig], &fig_dir))
        .collect();
    Ok(ReportFiles {
        html,
        images,
        seconds: start.elapsed().as_secs_f64(),
    })
}
