//! `pilc bench`'s measurements: every speed figure of the README beside its anchor, the same
//! work done another way in the same run, and the ratio; medians of repeated runs, measured side
//! by side in one process; the result is a Markdown table (the README's Speed section is a copy
//! of it).
//!
//! Anchors: the learning update done by numpy and scipy (`scripts/bench_numpy.py`, built into
//! this crate and run with the project's `.venv` python: the same filters and the same least
//! squares on the same inputs, checked by comparing theta; `numpy.rs`); the trial loop and
//! whole runs on the embedded model (the same physics without FMI); serial runs (`--jobs 1`).
//! Each [`Part`] has its file (`update.rs`, `case1.rs`, `sweep.rs`, `long.rs`, `step.rs`), timed with
//! `measure.rs` through the runs of `runs.rs` and written as rows of `table.rs`.

mod case1;
mod field;
mod long;
mod measure;
mod numpy;
mod runs;
mod step;
mod sweep;
mod table;
mod update;

use std::path::{Path, PathBuf};

use pilc::config::Config;

/// A part of the bench.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The learning update against numpy and scipy, and its memory.
    Update,
    /// Case 1: the trial loop, whole processes, the outputs and the report.
    Case1,
    /// 1000 Case 1 runs through `pilc sweep`.
    Sweep,
    /// Trials of N = 1e6 samples with each signal format.
    Long,
    /// One plant step on sliding and on reversal-heavy inputs, through the FMU and alone.
    Step,
}

/// What to measure, and with what.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// The plant FMU of the parts that run through one; if it is no file, those parts are left
    /// out ([`BenchTable::fmu_missing`]).
    pub fmu: PathBuf,
    /// The `pilc` executable whose whole `pilc run` processes are timed.
    pub pilc: PathBuf,
    /// The parts to measure; empty: all.
    pub parts: Vec<Part>,
    /// The machine's cores: the workers of the parallel runs, the sweep's threads, and the
    /// number the table's heading quotes.
    pub cores: usize,
}

/// What [`run`] measured.
#[derive(Clone, Debug)]
pub struct BenchTable {
    /// The heading line, the table's head and one row per figure, in Markdown.
    pub markdown: String,
    /// The FMU parts were wanted but left out, the FMU being no file.
    pub fmu_missing: bool,
}

/// Why the bench stopped.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The settings of a benched run.
    #[error(transparent)]
    Config(#[from] pilc::config::ConfigError),
    /// The design of Case 1.
    #[error(transparent)]
    Design(#[from] pilc::design::DesignError),
    /// The FMU or the embedded plant could not be opened.
    #[error(transparent)]
    Plant(#[from] pilc::plant::PlantError),
    /// A benched run failed.
    #[error(transparent)]
    Learn(#[from] pilc::learner::LearnError),
    /// A run's outputs could not be written.
    #[error(transparent)]
    RunFolder(#[from] pilc::run_folder::RunFolderError),
    /// A run's report could not be written.
    #[error(transparent)]
    Report(#[from] pilc_report::ReportError),
    /// The benched sweep failed.
    #[error(transparent)]
    Sweep(#[from] pilc::sweep::SweepError),
    /// The benched sweep's spec was refused.
    #[error(transparent)]
    SweepSpec(#[from] pilc::sweep::SpecError),
    /// The sweep's thread pool could not be built.
    #[error(transparent)]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// The benched sweep finished without a row for every run and method.
    #[error("the bench sweep gave {rows} rows of {expected}")]
    SweepRows {
        /// Rows with status ok.
        rows: usize,
        /// Rows it should have given.
        expected: usize,
    },
    /// A file or folder of the bench could not be written or read.
    #[error("{}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A `pilc run` process could not be started.
    #[error("{}", program.display())]
    Start {
        /// The executable.
        program: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A timed `pilc run` process failed.
    #[error("pilc {args}: {stderr}")]
    Process {
        /// Its arguments.
        args: String,
        /// What it wrote on standard error.
        stderr: String,
    },
}

/// The error of a failed read or write of `path`.
fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BenchError + '_ {
    move |source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Measures the parts `opts` asks for (the FMU ones only if the FMU is a file), each into its
/// rows of the table, under a heading with the machine's cores and load. The run folders go
/// into a temporary folder that is removed afterwards.
pub fn run(opts: &BenchOptions) -> Result<BenchTable, BenchError> {
    let wanted = |p: Part| opts.parts.is_empty() || opts.parts.contains(&p);
    let config = Config::case(1).expect("case 1");
    // The machine is shared: say how busy it was.
    let load = measure::load_average();
    let mut out = format!(
        "pilc bench: medians, every figure beside its anchor measured in the same run \
         ({} cores, load average {load} at the start)\n\n{}",
        opts.cores,
        table::HEAD
    );
    if wanted(Part::Update) {
        field::field_updates(&mut out, &config)?;
        update::learning_update(&mut out, &config)?;
    }
    let with_fmu = [Part::Case1, Part::Sweep, Part::Long, Part::Step];
    let mut fmu_missing = false;
    if with_fmu.iter().any(|&p| wanted(p)) {
        if !opts.fmu.is_file() {
            fmu_missing = true;
        } else {
            let tmp = std::env::temp_dir().join(format!("pilc-bench-{}", std::process::id()));
            let result = through_fmu(&mut out, &config, &opts.fmu, &tmp, opts, &wanted);
            let _ = std::fs::remove_dir_all(&tmp);
            result?;
        }
    }
    Ok(BenchTable {
        markdown: out,
        fmu_missing,
    })
}

/// The wanted parts that run through the FMU `fmu`, their folders in `tmp`.
fn through_fmu(
    out: &mut String,
    config: &Config,
    fmu: &Path,
    tmp: &Path,
    opts: &BenchOptions,
    wanted: &dyn Fn(Part) -> bool,
) -> Result<(), BenchError> {
    if wanted(Part::Case1) {
        case1::case1(out, config, fmu, tmp, opts)?;
    }
    if wanted(Part::Sweep) {
        sweep::sweep_runs(out, config, fmu, tmp, opts.cores)?;
    }
    if wanted(Part::Long) {
        long::long_trials(out, fmu, tmp, opts.cores)?;
    }
    if wanted(Part::Step) {
        step::step_cost(out, config, fmu)?;
    }
    Ok(())
}
