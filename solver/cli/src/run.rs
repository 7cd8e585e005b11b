//! `pilc run`: the schedule of one or more cases against the chosen plant, with the table on the
//! terminal and the run folder (and its report) on disk.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use pilc::config::{Config, ConfigError, Method};
use pilc::estimator::BoundsSpec;
use pilc::plant::{EmbeddedSource, FmuFile, FmuLog, FmuSource, PlantSource};
use pilc::run_folder::{SignalFormat, Trial};
use pilc::schedule::run_parallel;

use crate::{table, write_report, Failure};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantKind {
    /// The FMU given by --fmu, or the packaged target/fmu/BallScrewStage.fmu.
    Fmu,
    /// The `model` crate in-process, without FMI.
    Embedded,
}

/// `--signals`: how the trials' signals are written.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Signals {
    /// <method>/trial<j>.csv (text; every reader has it).
    Csv,
    /// <method>/trial<j>.parquet: the same columns, typed and columnar (pandas.read_parquet);
    /// for long trials.
    Parquet,
    /// No signal files, summary.json only (the report then has no signal figures).
    None,
}

impl From<Signals> for SignalFormat {
    fn from(s: Signals) -> Self {
        match s {
            Signals::Csv => SignalFormat::Csv,
            Signals::Parquet => SignalFormat::Parquet,
            Signals::None => SignalFormat::None,
        }
    }
}

#[derive(Args)]
pub struct RunArgs {
    /// Case of docs/protocol.md: 1 (ref1 then ref2), 2 (ref3, ref4) or 3 (micro-motion ref5,
    /// ref6). Ignored when --config is given. Several cases: --case 1,2.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    case: Vec<u32>,
    /// TOML file overriding the defaults (see examples/).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Plant FMU (FMI 2.0 co-simulation with input `i` and output `x`).
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Which plant to use; by default the FMU (--fmu or the packaged one) when it exists,
    /// else the embedded model.
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Methods to run, comma-separated: s-ilc, conv-pilc, prop-pilc.
    #[arg(long, value_delimiter = ',')]
    methods: Option<Vec<String>>,
    /// Number of trials (the schedule is cut or its last reference repeated).
    #[arg(long)]
    trials: Option<usize>,
    /// Output folder; with several cases each gets a sub-folder named after the case.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Learn even if eq. (12) gives a convergence figure >= 1.
    #[arg(long)]
    force: bool,
    /// theta estimator: `paper` (eq. 23b, default) or a comma list of `motion-rows`
    /// (fit only where the reference moves) and `filtered` (regressor through Q as well).
    #[arg(long)]
    estimator: Option<String>,
    /// Box bounds on theta, solved with Clarabel: `physical` (all >= 0) or `nominal:P`
    /// (inertia and viscosity within +-P % of the nominal model, T_c/K_T >= 0).
    #[arg(long)]
    bounds: Option<String>,
    /// Also print each estimate's diagnostics (condition number, column correlation and
    /// shares of the fitted signal, active bounds).
    #[arg(long, short)]
    verbose: bool,
    /// Print only the final table, no progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Do not write report.html and the figures (rebuild them later with `pilc report`).
    #[arg(long)]
    no_report: bool,
    /// Switch on every log category of the FMU and show its messages (for debugging; slow: an
    /// FMU may log every step). By default only warnings and errors are asked for.
    #[arg(long)]
    pub fmu_log: bool,
    /// How the trials' signals are written.
    #[arg(long, value_enum, default_value = "csv")]
    signals: Signals,
    /// Methods run in parallel on up to this many threads, one plant each (default: the
    /// number of cores); the results are the same for any number.
    #[arg(long, short)]
    jobs: Option<usize>,
}

/// The packaged FMU of this build's target directory.
pub fn packaged_fmu() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    target.join("fmu").join("BallScrewStage.fmu")
}

fn open_plant(
    kind: Option<PlantKind>,
    fmu: Option<&Path>,
    config: &Config,
    log: FmuLog,
) -> Result<Box<dyn PlantSource>, Failure> {
    let fmu_path = fmu.map(Path::to_path_buf).unwrap_or_else(packaged_fmu);
    let kind = kind.unwrap_or(if fmu.is_some() || fmu_path.is_file() {
        PlantKind::Fmu
    } else {
        eprintln!(
            "note: {} not found (package it with `cargo xtask fmu`); using the embedded model",
            fmu_path.display()
        );
        PlantKind::Embedded
    });
    Ok(match kind {
        PlantKind::Fmu => Box::new(FmuSource {
            file: FmuFile::open(&fmu_path, &config.plant)?,
            stop_time: config.trial_length,
            log,
        }),
        PlantKind::Embedded => {
            let source = EmbeddedSource(config.plant.clone());
            // Refuse settings the embedded model cannot take before anything is printed.
            source.open()?;
            Box::new(source)
        }
    })
}

/// The config of one case with the command line's overrides.
fn case_config(args: &RunArgs, case: u32) -> Result<Config, Failure> {
    let mut config = match &args.config {
        Some(p) => Config::from_file(p)?,
        None => Config::case(case).ok_or(ConfigError::UnknownCase(case))?,
    };
    if let Some(ms) = &args.methods {
        config.methods = ms
            .iter()
            .map(|m| Method::parse(m.trim()))
            .collect::<Result<_, _>>()?;
    }
    if let Some(n) = args.trials {
        if n == 0 {
            return Err(ConfigError::invalid("--trials must be at least 1").into());
        }
        config.set_total_trials(n);
    }
    config.force |= args.force;
    if let Some(e) = &args.estimator {
        config.estimator.parse_options(e)?;
    }
    if let Some(b) = &args.bounds {
        config.estimator.bounds = Some(BoundsSpec::Preset(b.clone()));
    }
    config.validate()?;
    Ok(config)
}

/// Prints a finished trial's rows (and diagnostics, warnings) above the progress bar.
fn print_trial(trials: &[Trial], bar: Option<&ProgressBar>, verbose: bool) {
    let say = |line: String| match bar {
        Some(b) => b.println(line),
        None => println!("{line}"),
    };
    for t in trials {
        say(table::row(&t.record));
    }
    for t in trials {
        let r = &t.record;
        if let (true, Some(est)) = (verbose, &r.estimate) {
            say(table::diagnostics(r.trial, r.method, est));
        }
        for w in &r.warnings {
            eprintln!("warning: trial {} {}: {w}", r.trial, r.method.name());
        }
    }
    if let Some(b) = bar {
        b.inc(1);
    }
}

pub fn cmd_run(args: &RunArgs) -> Result<(), Failure> {
    let cases: Vec<u32> = if args.config.is_some() {
        vec![0]
    } else {
        args.case.clone()
    };
    for &case in &cases {
        let config = case_config(args, case)?;
        let dir = if cases.len() > 1 {
            args.out.join(&config.name)
        } else {
            args.out.clone()
        };
        let log = if args.fmu_log {
            FmuLog::All
        } else {
            FmuLog::Problems
        };
        let plant = open_plant(args.plant, args.fmu.as_deref(), &config, log)?;
        println!("== {}: plant {}", config.name, plant.describe());
        println!("{}", table::header());
        let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(config.total_trials() as u64);
            b.set_style(
                ProgressStyle::with_template("{bar:30} trial {pos}/{len} {elapsed}")
                    .expect("valid template"),
            );
            b
        });
        let jobs = args.jobs.unwrap_or_else(cores);
        if jobs == 0 {
            return Err(ConfigError::invalid("--jobs must be at least 1").into());
        }
        let output = run_parallel(&config, plant.as_ref(), jobs, |trials| {
            print_trial(trials, bar.as_ref(), args.verbose)
        })?;
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        println!(
            "convergence figure max|Q(1 - S_n P_n L)| = {:.4}",
            output.summary.convergence.max_gain
        );
        output.write_as(&dir, args.signals.into())?;
        println!("wrote {}", dir.join("summary.json").display());
        if !args.no_report {
            write_report(&dir)?;
        }
        if let Some(e) = &output.summary.error {
            return Err(format!("{}: run stopped early: {e}", config.name).into());
        }
    }
    Ok(())
}

/// The number of cores (1 where it cannot be told).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
