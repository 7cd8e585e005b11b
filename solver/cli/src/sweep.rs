//! `pilc sweep SPEC.toml --out DIR [--shard K/N] [--resume]` and
//! `pilc sweep merge --out DIR SHARD_DIR...`: robustness studies on every core, split into shards
//! for a batch system (see examples/sweep.slurm).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use pilc::plant::FmuLog;
use pilc::sweep::{self, Shard, Sweep, SweepPlant, SweepSpec};

use crate::interrupt::{self, Guarded};
use crate::out::say;
use crate::run::{packaged_fmu, PlantKind};
use crate::Failure;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// The sweep's spec (see examples/robustness.toml).
    #[arg(required = true)]
    spec: Option<PathBuf>,
    /// The sweep folder: sweep.json, runs/, results.csv, index.html.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Run only the K-th of N shards (0-based): the runs whose index is K modulo N.
    #[arg(long)]
    shard: Option<Shard>,
    /// Go on with an interrupted sweep in --out (same spec and shard), skipping finished runs.
    #[arg(long)]
    resume: bool,
    /// Replace an existing --out (whole: the new sweep is written beside it and put in its
    /// place when it ends, or is interrupted).
    #[arg(long, conflicts_with = "resume")]
    overwrite: bool,
    /// Plant FMU (default: the one packaged beside this pilc, else the embedded model).
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Which plant to use; by default the FMU (--fmu, or the one packaged beside this pilc)
    /// when there is one, else the embedded model.
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar (on a terminal) or progress lines (in a log).
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the folders of the shards of one sweep into --out (the table one process gives).
    Merge {
        /// The merged sweep folder: sweep.json, runs/, results.csv, index.html.
        #[arg(long)]
        out: PathBuf,
        /// The shard folders (every shard of the sweep, once).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

/// The plant one run uses: the FMU, or the embedded model.
fn fmu_of(args: &SweepArgs) -> Result<Option<PathBuf>, Failure> {
    Ok(match (args.plant, &args.fmu) {
        (Some(PlantKind::Embedded), Some(_)) => {
            return Err("--plant embedded and --fmu contradict each other".into())
        }
        (Some(PlantKind::Embedded), None) => None,
        (_, Some(p)) => Some(p.clone()),
        (kind, None) => match packaged_fmu().filter(|p| p.is_file()) {
            Some(p) => Some(p),
            None if kind == Some(PlantKind::Fmu) => {
                return Err("--plant fmu: no --fmu given and none packaged beside pilc".into())
            }
            None => None,
        },
    })
}

/// The summary page `DIR/index.html` and its figures, from results.csv and sweep.json, written
/// in `work` (`dir` itself, or its staging folder); says what it wrote as in `dir`.
fn write_page(work: &Path, dir: &Path) -> Result<(), Failure> {
    // A stop at once leaves the old figures or the new ones, never the scratch folders.
    let scratch = pilc_report::scratch_paths(work);
    interrupt::guard(&scratch);
    let page = pilc_report::sweep::write_sweep_page(work)?;
    interrupt::release(&scratch);
    say(&format!(
        "wrote {} and {} figure files",
        dir.join(page.html.strip_prefix(work).unwrap_or(&page.html))
            .display(),
        page.images.len()
    ));
    Ok(())
}

pub fn cmd_sweep(args: &SweepArgs) -> Result<(), Failure> {
    if let Some(SweepCommand::Merge { out: dir, shards }) = &args.command {
        let rec = sweep::merge(dir, shards)?;
        say(&format!(
            "merged {} shards: {} runs into {}",
            shards.len(),
            rec.runs,
            dir.join("results.csv").display()
        ));
        return write_page(dir, dir);
    }
    let (Some(spec_path), Some(dir)) = (&args.spec, &args.out) else {
        unreachable!("clap requires SPEC and --out without a subcommand")
    };
    let spec = SweepSpec::from_file(spec_path)?;
    let sweep = Sweep::new(&spec)?;
    if args.threads == Some(0) {
        return Err("--threads must be at least 1".into());
    }
    // The folder is checked before anything is said or run.
    let already = if args.resume {
        sweep.check_resume(dir, args.shard)?
    } else {
        0
    };
    let plant = match fmu_of(args)? {
        Some(path) => SweepPlant::fmu(&path, &sweep.base.plant, FmuLog::Problems)?,
        None => SweepPlant::Embedded,
    };
    // --overwrite: the new sweep is written beside the old one and replaces it whole.
    let staging = match args.overwrite {
        true => Some(Guarded::begin(dir, true)?),
        false => None,
    };
    let work = staging.as_ref().map_or(dir.as_path(), |s| s.dir());
    let runs = sweep.shard_runs(args.shard).len();
    say(&format!(
        "sweep {}: {} runs{} of {} ({} per run: {}), plant {}",
        spec_path.display(),
        runs,
        args.shard
            .map_or(String::new(), |s| format!(" (shard {s})")),
        sweep.runs.len(),
        sweep.varied.len(),
        sweep.varied.join(", "),
        plant.describe()
    ));
    if args.resume {
        say(&format!(
            "resuming {}: {already} of {runs} runs already done",
            dir.display()
        ));
    }
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = (!args.quiet && terminal).then(|| {
        let b = ProgressBar::new((runs - already) as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:30} run {pos}/{len} {elapsed} (eta {eta})")
                .expect("valid template"),
        );
        b
    });
    // Not a terminal (a batch system's log): a line every 10 % of the runs, or every 30 s.
    let log = (!args.quiet && !terminal).then(|| ProgressLog::new(already, runs));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()?;
    let progress = |done: usize, _total: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
        if let Some(l) = &log {
            l.finished(done);
        }
    };
    // Each finished run's rows are written as it finishes, and stay.
    interrupt::set_left_on_stop(match args.overwrite {
        true => "this sweep wrote nothing",
        false => "the finished runs are kept (--resume goes on)",
    });
    let record = std::thread::scope(|scope| {
        let (done, ticks) = std::sync::mpsc::channel::<()>();
        if let Some(l) = &log {
            scope.spawn(move || {
                while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
                    ticks.recv_timeout(Duration::from_secs(1))
                {
                    l.tick();
                }
            });
        }
        let record = pool.install(|| {
            sweep.execute(
                work,
                args.shard,
                args.resume,
                &plant,
                &interrupt::STOP,
                &progress,
            )
        });
        drop(done);
        record
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    say(&format!(
        "wrote {} ({} of {} runs)",
        dir.join("results.csv").display(),
        record.finished,
        runs
    ));
    write_page(work, dir)?;
    if let Some(staging) = staging {
        staging.commit()?;
    }
    if !record.complete {
        return Err(interrupt::Interrupted(format!(
            "sweep interrupted after {} of {runs} runs; `pilc sweep {} --out {} --resume` goes on",
            record.finished,
            spec_path.display(),
            dir.display()
        ))
        .into());
    }
    Ok(())
}

/// Progress as lines on standard error, for a log: one each time another tenth of the runs
/// has finished, and one after 30 s without a line.
struct ProgressLog {
    /// Runs finished before this process started (a resumed sweep).
    already: usize,
    /// Runs of the sweep (or shard).
    runs: usize,
    start: Instant,
    /// Runs finished at the last line, and when it was printed.
    last: Mutex<(usize, Instant)>,
    /// Runs finished by this process.
    done: AtomicUsize,
}

/// How long a log goes without a progress line at most.
const LOG_EVERY: Duration = Duration::from_secs(30);

impl ProgressLog {
    fn new(already: usize, runs: usize) -> Self {
        let now = Instant::now();
        Self {
            already,
            runs,
            start: now,
            last: Mutex::new((already, now)),
            done: AtomicUsize::new(0),
        }
    }

    /// `done` runs of this process have finished.
    fn finished(&self, done: usize) {
        self.done.fetch_max(done, Ordering::SeqCst);
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let now = self.already + done;
        let tenth = |n: usize| n * 10 / self.runs.max(1);
        if tenth(now) > tenth(last.0) || last.1.elapsed() >= LOG_EVERY {
            self.print(now, &mut last);
        }
    }

    /// Prints a line if none came for [`LOG_EVERY`].
    fn tick(&self) {
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.1.elapsed() >= LOG_EVERY {
            let now = self.already + self.done.load(Ordering::SeqCst);
            self.print(now, &mut last);
        }
    }

    fn print(&self, now: usize, last: &mut (usize, Instant)) {
        eprintln!(
            "progress: {now} of {} runs ({} %), {:.0} s",
            self.runs,
            now * 100 / self.runs.max(1),
            self.start.elapsed().as_secs_f64()
        );
        *last = (now, Instant::now());
    }
}
