//! Writing a run's report: every figure as SVG and PNG into `figures/`, rendered on every core,
//! then `report.html`.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Instant;

use crate::figures::figures_each;
use crate::page::page;
use crate::plot::Figure;
use crate::render::{render_png, render_svg, PNG_SCALE};
use crate::{ReportError, FIGURES_DIR};
use pilc::design::Design;
use pilc::run_folder::{write_atomic, RunFolder, WRITE_GATE};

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
    /// The page, `report.html`.
    pub html: PathBuf,
    /// Every SVG and PNG file, in the order of the page (each figure's SVG, then its PNG).
    pub images: Vec<PathBuf>,
    /// Wall time of the figures and the page \[s\].
    pub seconds: f64,
}

/// [`write_report_with`] the default options.
pub fn write_report(dir: &Path) -> Result<ReportFiles, ReportError> {
    write_report_with(dir, &ReportOptions::default())
}

/// One file to render: figure `fig` (its place on the page), as PNG or SVG.
#[derive(Clone)]
struct Job {
    fig: Arc<Figure>,
    png: bool,
}

impl Job {
    /// Roughly how long the job takes, for drawing the longest first: its pixels (an SVG,
    /// text with no pixels, takes about a twentieth of its PNG).
    fn cost(&self) -> u64 {
        let (w, h) = self.fig.size();
        let pixels = u64::from(w) * u64::from(h);
        if self.png {
            pixels
        } else {
            pixels / 20
        }
    }

    fn path(&self, dir: &Path) -> PathBuf {
        let ext = if self.png { "png" } else { "svg" };
        dir.join(format!("{}.{ext}", self.fig.id))
    }
}

/// Render jobs handed from the thread that makes the figures to the threads that draw them.
#[derive(Default)]
struct Queue {
    state: Mutex<QueueState>,
    ready: Condvar,
}

#[derive(Default)]
struct QueueState {
    jobs: VecDeque<Job>,
    /// No more jobs will come.
    closed: bool,
    failure: Option<ReportError>,
}

impl Queue {
    fn lock(&self) -> std::sync::MutexGuard<'_, QueueState> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn push(&self, fig: Arc<Figure>) {
        let mut q = self.lock();
        q.jobs.push_back(Job {
            fig: fig.clone(),
            png: true,
        });
        q.jobs.push_back(Job { fig, png: false });
        self.ready.notify_all();
    }

    fn close(&self) {
        self.lock().closed = true;
        self.ready.notify_all();
    }

    /// The next job, the longest of those waiting (so that the last ones to finish are
    /// short, and the threads end together); None when the queue is closed and empty, or a
    /// job failed.
    fn pop(&self) -> Option<Job> {
        let mut q = self.lock();
        loop {
            if q.failure.is_some() {
                return None;
            }
            let longest = (0..q.jobs.len()).max_by_key(|&k| q.jobs[k].cost());
            if let Some(j) = longest.and_then(|k| q.jobs.remove(k)) {
                return Some(j);
            }
            if q.closed {
                return None;
            }
            q = self.ready.wait(q).unwrap_or_else(|p| p.into_inner());
        }
    }

    fn fail(&self, e: ReportError) {
        let mut q = self.lock();
        q.failure.get_or_insert(e);
        q.jobs.clear();
        self.ready.notify_all();
    }

    /// Draws jobs until there are none left.
    fn work(&self, into: &Path, scale: u32) {
        while let Some(job) = self.pop() {
            if let Err(e) = render_and_write(&job.fig, job.png, &job.path(into), scale) {
                self.fail(e);
            }
        }
    }
}

fn render_and_write(fig: &Figure, png: bool, path: &Path, scale: u32) -> Result<(), ReportError> {
    let render_err = |source| ReportError::Render {
        figure: fig.id.clone(),
        source,
    };
    let bytes = if png {
        render_png(fig, scale).map_err(render_err)?
    } else {
        render_svg(fig).map_err(render_err)?.into_bytes()
    };
    // A plain write: the folder is published whole by a rename once every file is in it. Under
    // the write gate, so that a stop at once removes the folder with no writer inside it.
    let _gate = WRITE_GATE.read().unwrap_or_else(|e| e.into_inner());
    std::fs::write(path, &bytes).map_err(write_err(path))
}

pub(crate) fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// The scratch folders a report in `dir` uses (the new figures, the old ones on their way
/// out), for a caller that must remove them when stopped at once.
pub fn scratch_paths(dir: &Path) -> [PathBuf; 2] {
    let pid = std::process::id();
    [
        dir.join(format!(".{FIGURES_DIR}.tmp-{pid}")),
        dir.join(format!(".{FIGURES_DIR}.old-{pid}")),
    ]
}

/// Makes `dir` an empty folder, under the write gate: a stop at once that removes it finds no
/// half-made folder and none is made after.
pub(crate) fn fresh_dir(dir: &Path) -> Result<(), ReportError> {
    let _gate = WRITE_GATE.read().unwrap_or_else(|e| e.into_inner());
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(write_err(dir))?;
    }
    std::fs::create_dir_all(dir).map_err(write_err(dir))
}

/// Replaces folder `to` by folder `from` (`to` need not exist), under the write gate so that
/// no stop comes between the two renames.
pub(crate) fn replace_dir(from: &Path, to: &Path, old: &Path) -> Result<(), ReportError> {
    let _gate = WRITE_GATE.read().unwrap_or_else(|e| e.into_inner());
    if to.exists() {
        if old.exists() {
            std::fs::remove_dir_all(old).map_err(write_err(old))?;
        }
        std::fs::rename(to, old).map_err(write_err(to))?;
    }
    std::fs::rename(from, to).map_err(write_err(to))?;
    if old.exists() {
        std::fs::remove_dir_all(old).map_err(write_err(old))?;
    }
    Ok(())
}

/// Makes the figures of `rec` and draws each into `into` while the next ones are being made:
/// the calling thread makes them and then draws too, `threads - 1` others draw from the start.
fn draw_all(
    rec: &RunFolder,
    design: &Design,
    into: &Path,
    threads: usize,
    scale: u32,
) -> Result<Vec<Arc<Figure>>, ReportError> {
    let queue = Queue::default();
    let mut figs: Vec<(usize, Arc<Figure>)> = Vec::new();
    std::thread::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(|| queue.work(into, scale));
        }
        let made = figures_each(rec, design, &mut |k, fig| {
            let fig = Arc::new(fig);
            queue.push(fig.clone());
            figs.push((k, fig));
        });
        if let Err(e) = made {
            queue.fail(e);
        }
        queue.close();
        queue.work(into, scale);
    });
    if let Some(e) = queue.lock().failure.take() {
        return Err(e);
    }
    figs.sort_by_key(|(k, _)| *k);
    Ok(figs.into_iter().map(|(_, f)| f).collect())
}

/// Renders every figure of the run in `dir` into a fresh folder that then replaces `figures/`
/// whole (no file of an earlier report stays beside these, and `figures/` never holds a
/// half-written file), and writes `dir/report.html` last, so a page never points to a figure
/// that is not there.
pub fn write_report_with(dir: &Path, opts: &ReportOptions) -> Result<ReportFiles, ReportError> {
    let start = Instant::now();
    let rec = RunFolder::open(dir)?;
    let settings = &rec.summary.settings;
    let design = Design::new(&settings.nominal, &settings.design)?;
    let threads = match opts.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let fig_dir = dir.join(FIGURES_DIR);
    let [tmp, old] = scratch_paths(dir);
    let drawn = (|| {
        fresh_dir(&tmp)?;
        let figs = draw_all(&rec, &design, &tmp, threads, opts.png_scale.max(1))?;
        replace_dir(&tmp, &fig_dir, &old)?;
        Ok(figs)
    })();
    let figs = match drawn {
        Ok(f) => f,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(e);
        }
    };
    let figs: Vec<Figure> = figs
        .into_iter()
        .map(|f| Arc::try_unwrap(f).unwrap_or_else(|f| (*f).clone()))
        .collect();
    let html = dir.join("report.html");
    write_atomic(&html, page(&rec, &design, &figs).as_bytes()).map_err(write_err(&html))?;
    let images = figs
        .iter()
        .flat_map(|f| ["svg", "png"].map(|ext| fig_dir.join(format!("{}.{ext}", f.id))))
        .collect();
    Ok(ReportFiles {
        html,
        images,
        seconds: start.elapsed().as_secs_f64(),
    })
}
