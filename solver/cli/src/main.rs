//! `pilc`: S-ILC and P-ILC trial by trial against an FMI 2.0 plant. A thin binary over the
//! `pilc` library (learning), `pilc-report` (figures and page) and `pilc-bench` (the speed
//! figures): the arguments of each command (one module each), progress bar, terminal table and
//! printing live here.

// The doc comments of the commands and arguments are their `--help` text (clap), written for a
// terminal: `<method>` and `[plant]` there are not HTML or links.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod bench;
mod design;
mod export;
mod feedforward;
mod flags;
mod identify;
mod init;
mod interrupt;
mod out;
mod report;
mod run;
mod step;
mod sweep;
mod table;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Iterative learning control of a ball-screw stage through FMI 2.0: standard ILC (S-ILC),
/// conventional P-ILC and the proposed P-ILC with a rolling-friction basis function.
#[derive(Parser)]
#[command(name = "pilc", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case: every trial of its schedule for every method, print the per-trial table and
    /// write summary.json, one CSV per trial and method, report.html and its figures into --out.
    Run(run::RunArgs),
    /// A robustness study: many runs of one base with varied settings, on every core (and in
    /// shards across machines); `pilc sweep merge` joins the shards.
    Sweep(sweep::SweepArgs),
    /// Rebuild report.html and the figures (SVG, PNG) of an existing run folder from its
    /// summary.json and trial CSV files, without running any trial.
    Report {
        /// Run folder written by `pilc run` (for example out/case1).
        dir: PathBuf,
    },
    /// Measure every speed figure beside its anchor (numpy for the learning update, the
    /// embedded model for the FMU, serial for parallel) and print them as a Markdown table.
    /// Build with --release; the numpy anchor needs the project's .venv (scripts/venv.sh).
    Bench(bench::BenchArgs),
    /// Identify the axis (the paper's Section 2): frequency response and rigid model (Fig. 4),
    /// rolling friction (Fig. 5); writes identified.json and nominal.toml into --out.
    Identify(identify::IdentifyArgs),
    /// Print the design: controller, P_n(z), S_n P_n(z) with its zeros, L, Q and eq. (12).
    Design {
        /// TOML file overriding the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Start a learning session for a machine: trial01/<method>.csv (t_s,r_m,f_A),
    /// controller.json and the learner's state.
    Init(init::InitArgs),
    /// Learn from the measured trial of every method of a session; write the next trial's
    /// feedforward files, summary.json and the report.
    Step(step::StepArgs),
    /// Write the P-ILC feedforward a session or a `pilc run` folder learned, for any reference
    /// (t_s,r_m,f_A); S-ILC's learned signal from a run folder.
    Feedforward(feedforward::FeedforwardArgs),
    /// Export the P-ILC feedforward a session or a `pilc run` folder learned: C99 source (--c),
    /// and the controller with it as an FMI 2.0 co-simulation FMU (--fmu).
    Export(export::ExportArgs),
}

/// What a command failed with: the error and its causes, for one `error:` line.
type Failure = Box<dyn std::error::Error>;

fn main() -> ExitCode {
    // First, so that no signal finds the process without it.
    interrupt::install();
    let cli = Cli::parse();
    let mut logger =
        env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"));
    if matches!(&cli.command, Command::Run(args) if args.fmu_log) {
        // Every message of the FMU (its OK-status messages come at level info).
        logger.parse_filters(&format!("{}=trace", pilc::plant::INSTANCE_NAME));
    }
    logger.init();
    let result = match &cli.command {
        Command::Run(args) => run::cmd_run(args),
        Command::Sweep(args) => sweep::cmd_sweep(args),
        Command::Identify(args) => identify::cmd_identify(args),
        Command::Report { dir } => report::cmd_report(dir),
        Command::Design { config } => design::cmd_design(config.as_deref()),
        Command::Bench(args) => bench::cmd_bench(args),
        Command::Init(args) => init::cmd_init(args),
        Command::Step(args) => step::cmd_step(args),
        Command::Feedforward(args) => feedforward::cmd_feedforward(args),
        Command::Export(args) => export::cmd_export(args),
    };
    // A stop at once under way finishes (and exits) first; after this, none starts.
    interrupt::outcome();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<interrupt::Interrupted>() => {
            eprintln!("interrupted: {e}");
            ExitCode::from(interrupt::EXIT_INTERRUPTED)
        }
        Err(e) => {
            eprintln!("error: {}", flags::error_line(e.as_ref()));
            ExitCode::FAILURE
        }
    }
}
