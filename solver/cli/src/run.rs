//! `pilc run`: the schedule of one or more cases against the chosen plant, with the table on the
//! terminal and each run folder (with its report) written whole: staged beside `--out`, renamed
//! into place when complete.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use pilc::checks;
use pilc::config::{Config, ConfigError, Method};
use pilc::estimator::BoundsSpec;
use pilc::plant::{run_source, FmuFile, FmuLog, PlantSource};
use pilc::run_folder::{summary_json, write_atomic, SignalFormat, StopReason, Trial};
use pilc::schedule::run_parallel;

use crate::interrupt::{self, Guarded, Interrupted};
use crate::out::say;
use crate::{table, Failure};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlantKind {
    /// The FMU given by --fmu, or the one packaged beside this pilc.
    Fmu,
    /// The `model` crate in-process, without FMI.
    Embedded,
}

/// `--signals`: how the trials' signals are written.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Signals {
    /// <method>/trial<jj>.csv (text; every reader has it).
    Csv,
    /// <method>/trial<jj>.parquet: the same columns, typed and columnar (pandas.read_parquet);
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
    /// Case of docs/protocol.md: 1 (ref1 then ref2, the default), 2 (ref3, ref4) or 3
    /// (micro-motion ref5, ref6). Several cases: --case 1,2.
    #[arg(long, value_delimiter = ',', conflicts_with = "config")]
    case: Option<Vec<u32>>,
    /// TOML file overriding the defaults (see examples/).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Plant FMU (FMI 2.0 or 3.0 co-simulation with input `i` and output `x`).
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Which plant to use; by default the FMU (--fmu, or the one packaged beside this pilc by
    /// `cargo xtask fmu`) when there is one, else the embedded model.
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Methods to run, comma-separated: s-ilc, conv-pilc, prop-pilc (the
    /// default), no-ilc, gradient-ilc, constrained-ilc, hybrid-pilc.
    #[arg(long, value_delimiter = ',')]
    methods: Option<Vec<String>>,
    /// Number of trials (the schedule is cut or its last reference repeated).
    #[arg(long)]
    trials: Option<usize>,
    /// Output folder; with several cases each gets a sub-folder named after the case. It must
    /// not exist yet (a run folder always holds one whole run), unless --overwrite.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Replace an existing output folder (whole, once the new run is written).
    #[arg(long)]
    overwrite: bool,
    /// Learn even if eq. (12) gives a convergence figure >= 1, or a reference needs more than
    /// current_limit.
    #[arg(long)]
    force: bool,
    /// theta estimator: `paper` (eq. 23b, default) or a comma list of `motion-rows`
    /// (fit only where the reference moves), `filtered` (regressor through Q as well) and
    /// `average` (apply the mean of the estimates on the current reference).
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

/// The number of cores.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Where `cargo xtask fmu` puts the FMU for this pilc: `<target>/fmu/BallScrewStage.fmu`, the
/// binary being `<target>/<profile>/pilc`. Found from the binary, not the working directory.
pub fn packaged_fmu() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let target = exe.parent()?.parent()?;
    Some(target.join("fmu").join("BallScrewStage.fmu"))
}

fn open_plant(args: &RunArgs, config: &Config) -> Result<Box<dyn PlantSource>, Failure> {
    let packaged = packaged_fmu();
    let fmu = match (args.plant, &args.fmu) {
        (Some(PlantKind::Embedded), Some(_)) => {
            return Err(
                "--plant embedded and --fmu contradict each other: the embedded model uses no FMU"
                    .into(),
            );
        }
        (Some(PlantKind::Embedded), None) => None,
        (_, Some(path)) => Some(path.clone()),
        (kind, None) => match packaged.filter(|p| p.is_file()) {
            Some(p) => Some(p),
            None if kind == Some(PlantKind::Fmu) => {
                return Err(format!(
                    "--plant fmu: no --fmu given and no FMU packaged at {} (`cargo xtask fmu` \
                     packages it)",
                    packaged_fmu().unwrap_or_default().display()
                )
                .into());
            }
            None => {
                eprintln!(
                    "note: no --fmu given and no FMU packaged at {} (`cargo xtask fmu`): \
                     using the embedded model",
                    packaged_fmu().unwrap_or_default().display()
                );
                None
            }
        },
    };
    let log = if args.fmu_log {
        FmuLog::All
    } else {
        FmuLog::Problems
    };
    let file = fmu
        .map(|path| FmuFile::open(&path, &config.plant))
        .transpose()?;
    // Settings the embedded model cannot take are refused here, before anything is printed.
    Ok(run_source(file, &config.plant, config.trial_length, log)?)
}

/// The config of one case with the command line's overrides.
fn case_config(args: &RunArgs, case: u32) -> Result<Config, Failure> {
    let config = match &args.config {
        Some(p) => Config::from_file(p)?,
        None => Config::case(case).ok_or(ConfigError::UnknownCase(case))?,
    };
    LearnOverrides {
        methods: args.methods.as_deref(),
        trials: args.trials,
        force: args.force,
        estimator: args.estimator.as_deref(),
        bounds: args.bounds.as_deref(),
    }
    .apply(config)
}

/// The learning settings the command line overrides, as `pilc run` and `pilc init` take them.
pub struct LearnOverrides<'a> {
    pub methods: Option<&'a [String]>,
    pub trials: Option<usize>,
    pub force: bool,
    pub estimator: Option<&'a str>,
    pub bounds: Option<&'a str>,
}

impl LearnOverrides<'_> {
    /// `config` with these settings, validated.
    pub fn apply(&self, mut config: Config) -> Result<Config, Failure> {
        if let Some(ms) = self.methods {
            config.methods = ms
                .iter()
                .map(|m| Method::parse(m.trim()))
                .collect::<Result<_, _>>()?;
        }
        if let Some(n) = self.trials {
            if n == 0 {
                return Err("--trials must be at least 1".into());
            }
            config.set_total_trials(n);
        }
        config.force |= self.force;
        if let Some(e) = self.estimator {
            config.estimator.parse_options(e)?;
        }
        if let Some(b) = self.bounds {
            config.estimator.bounds = Some(BoundsSpec::Preset(b.to_string()));
        }
        config.validate()?;
        Ok(config)
    }
}

/// Prints a finished trial's rows (and diagnostics, warnings).
fn print_trial(trials: &[Trial], bar: Option<&ProgressBar>, verbose: bool) {
    let print = |line: String| match bar {
        Some(b) => b.suspend(|| say(&line)),
        None => say(&line),
    };
    for t in trials {
        print(table::row(&t.record));
    }
    for t in trials {
        let r = &t.record;
        if let (true, Some(est)) = (verbose, &r.estimate) {
            print(table::diagnostics(r.trial, r.method, est));
        }
        for w in &r.warnings {
            let line = format!("warning: trial {} {}: {w}", r.trial, r.method.name());
            match bar {
                Some(b) => b.suspend(|| eprintln!("{line}")),
                None => eprintln!("{line}"),
            }
        }
    }
    if let Some(b) = bar {
        b.inc(1);
    }
}

pub fn cmd_run(args: &RunArgs) -> Result<(), Failure> {
    let cases = args.case.clone().unwrap_or_else(|| vec![1]);
    let cases: Vec<u32> = if args.config.is_some() {
        vec![0]
    } else {
        cases
    };
    // Every config first: a bad one stops the command before anything runs.
    let configs = cases
        .iter()
        .map(|&c| case_config(args, c))
        .collect::<Result<Vec<_>, _>>()?;
    for config in &configs {
        let dest = if configs.len() > 1 {
            args.out.join(&config.name)
        } else {
            args.out.clone()
        };
        // The output folder is checked (free, writable, not locked) before the first trial; a
        // signal that came before (during an earlier case) starts no further case.
        let staging = Guarded::begin(&dest, args.overwrite)?;
        let plant = open_plant(args, config)?;
        say(&format!("== {}: plant {}", config.name, plant.describe()));
        say(&table::header());
        let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(config.total_trials() as u64);
            b.set_style(
                ProgressStyle::with_template("{bar:30} trial {pos}/{len} {elapsed}")
                    .expect("valid template"),
            );
            b
        });
        // Eq. (12) on the measured response is told before learning, not after it.
        let early = early_warnings(config)?;
        for w in &early {
            eprintln!("warning: {w}");
        }
        let jobs = args.jobs.unwrap_or_else(cores);
        if jobs == 0 {
            return Err("--jobs must be at least 1".into());
        }
        let mut run = run_parallel(
            config,
            plant.as_ref(),
            jobs,
            |trials| print_trial(trials, bar.as_ref(), args.verbose),
            &interrupt::STOP,
        )?;
        run.summary.signals = args.signals.into();
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        let gain = run.summary.convergence.max_gain;
        say(&format!(
            "convergence figure max|Q(1 - S_n P_n L)| = {}",
            checks::format_gain(gain)
        ));
        for w in run.summary.warnings.iter().filter(|w| !early.contains(w)) {
            eprintln!("warning: {w}");
        }
        if run.summary.trials_done() == 0 && run.summary.stopped == Some(StopReason::Interrupted) {
            // Interrupted before the first trial finished: nothing to keep.
            return Err(Interrupted(format!(
                "{}: interrupted before the first trial finished; nothing written",
                config.name
            ))
            .into());
        }
        // A signal after the last trial: every trial is kept, and the run says it was stopped.
        late_interrupt(&mut run.summary);
        run.write(staging.dir())?;
        if !args.no_report {
            pilc_report::write_report(staging.dir())?;
        }
        // One while the files were written: summary.json says so too (the report's page says
        // what it said, that every trial finished).
        let dir = staging.commit_with(|tmp| {
            if late_interrupt(&mut run.summary) {
                let path = tmp.join("summary.json");
                write_atomic(&path, summary_json(&run.summary).as_bytes())
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            Ok(())
        })?;
        say(&format!("wrote {}", dir.display()));
        match (&run.summary.stopped, &run.summary.error) {
            (Some(StopReason::Interrupted), Some(e)) => {
                return Err(Interrupted(format!(
                    "{}: {e}; the {} finished trials are in {}",
                    config.name,
                    run.summary.trials_done(),
                    dir.display()
                ))
                .into());
            }
            (_, Some(e)) => {
                return Err(format!("{}: run stopped early: {e}", config.name).into());
            }
            _ => {}
        }
    }
    Ok(())
}

/// Records in `summary` a signal that came after the schedule's last trial (none stopped it):
/// whether it did so now.
fn late_interrupt(summary: &mut pilc::run_folder::Summary) -> bool {
    interrupt::STOP.load(std::sync::atomic::Ordering::SeqCst)
        && summary.mark_interrupted_after_last_trial()
}

/// The warnings a run can give before its first trial: eq. (12) on `measured_frf`.
fn early_warnings(config: &Config) -> Result<Vec<String>, Failure> {
    if config.measured_frf.is_none() {
        return Ok(Vec::new());
    }
    let design = pilc::design::Design::new(&config.nominal, &config.design)
        .map_err(pilc::learner::LearnError::from)?;
    Ok(checks::measured_frf(config, &design)?
        .and_then(|m| m.1)
        .into_iter()
        .collect())
}
