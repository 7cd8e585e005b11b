//! `pilc init`: a learning session for a machine. Designs the controller and the filters,
//! checks eq. (12), and writes trial 1's feedforward files, the controller and the learner's
//! state into a new folder (staged beside it, renamed in when complete).

use std::path::PathBuf;

use clap::Args;

use pilc::checks;
use pilc::config::{Config, ConfigError};
use pilc::session::{feedforward_rel, Session, CONTROLLER_FILE};

use crate::interrupt::{self, Guarded};
use crate::run::LearnOverrides;
use crate::Failure;

#[derive(Args)]
pub struct InitArgs {
    /// Case of docs/protocol.md whose settings and schedule the session takes: 1 (default), 2
    /// or 3.
    #[arg(long, conflicts_with = "config")]
    case: Option<u32>,
    /// TOML file overriding the defaults (see examples/).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Methods to learn, comma-separated: s-ilc, conv-pilc, prop-pilc (the
    /// default), no-ilc, gradient-ilc, constrained-ilc, hybrid-pilc.
    #[arg(long, value_delimiter = ',')]
    methods: Option<Vec<String>>,
    /// Number of trials planned (the schedule is cut or its last reference repeated; a session
    /// may go on past it).
    #[arg(long)]
    trials: Option<usize>,
    /// The session folder. It must not exist yet, unless --overwrite.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing folder (whole).
    #[arg(long)]
    overwrite: bool,
    /// Learn even if eq. (12) gives a convergence figure >= 1, or a reference needs more than
    /// current_limit.
    #[arg(long)]
    force: bool,
    /// theta estimator: `paper` (eq. 23b, default) or a comma list of `motion-rows`,
    /// `filtered` and `average`.
    #[arg(long)]
    estimator: Option<String>,
    /// Box bounds on theta: `physical` or `nominal:P`.
    #[arg(long)]
    bounds: Option<String>,
}

/// The config with the command line's overrides (as `pilc run` takes them).
fn config_of(args: &InitArgs) -> Result<Config, Failure> {
    let config = match (&args.config, args.case) {
        (Some(p), _) => Config::from_file(p)?,
        (None, case) => {
            let n = case.unwrap_or(1);
            Config::case(n).ok_or(ConfigError::UnknownCase(n))?
        }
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

pub fn cmd_init(args: &InitArgs) -> Result<(), Failure> {
    interrupt::stop_at_once();
    let config = config_of(args)?;
    let methods = config.methods.clone();
    let staging = Guarded::begin(&args.out, args.overwrite)?;
    let outcome = Session::init(config, staging.dir())?;
    let dir = staging.commit()?;
    crate::out::say(&format!(
        "convergence figure max|Q(1 - S_n P_n L)| = {}",
        checks::format_gain(outcome.max_gain)
    ));
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    crate::out::say(&format!(
        "wrote session {} ({}); the controller is {}",
        dir.display(),
        methods
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", "),
        dir.join(CONTROLLER_FILE).display()
    ));
    crate::out::say(&format!(
        "trial 1 ({}, {} samples): run {} on the machine, then `pilc step {} --measured <method>=FILE ...`",
        outcome.first_reference,
        outcome.samples,
        methods
            .iter()
            .map(|&m| dir.join(feedforward_rel(1, m)).display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        dir.display()
    ));
    Ok(())
}
