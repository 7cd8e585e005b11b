//! `pilc step`: learns from the measured trial of every method of a session and writes the
//! next trial's feedforward files, `summary.json` and the report. The folder's next version is
//! written beside it and swapped in at once, so a rejected or interrupted step changes nothing.

use std::path::PathBuf;

use clap::Args;

use pilc::config::Method;
use pilc::session::{feedforward_rel, Session, StepRequest};

use crate::interrupt::{self, Guarded};
use crate::{table, Failure};

#[derive(Args)]
pub struct StepArgs {
    /// The session folder (made by `pilc init`).
    dir: PathBuf,
    /// The measured trial of a method, `<method>=FILE`: a CSV with header `t_s,x_m` (more
    /// columns may follow: `i_A`, `T_f_Nm`, and `r_m`, `f_A` echoing the trial's file), one row
    /// per sample of the trial's time grid. One per method of the session.
    #[arg(long, required = true, num_args = 1.., value_name = "METHOD=FILE")]
    measured: Vec<String>,
    /// The reference of the next trial and the ones after it (built in, ref1 .. ref6, or of
    /// the session's config); by default the schedule's.
    #[arg(long)]
    reference: Option<String>,
    /// Do not write report.html and the figures (`pilc report DIR` makes them later).
    #[arg(long)]
    no_report: bool,
}

fn request(args: &StepArgs) -> Result<StepRequest, Failure> {
    let measured = args
        .measured
        .iter()
        .map(|m| {
            let (method, file) = m.split_once('=').ok_or_else(|| {
                format!("--measured {m}: expected <method>=FILE, e.g. prop-pilc=trial03.csv")
            })?;
            Ok((Method::parse(method.trim())?, PathBuf::from(file)))
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    Ok(StepRequest {
        measured,
        reference: args.reference.clone(),
    })
}

pub fn cmd_step(args: &StepArgs) -> Result<(), Failure> {
    interrupt::stop_at_once();
    let request = request(args)?;
    if !args.dir.is_dir() {
        return Err(format!(
            "{} is not a pilc session: no such folder (`pilc init --out {0}` makes one)",
            args.dir.display()
        )
        .into());
    }
    // The lock first: no other step may change the session between reading and replacing it.
    let staging = Guarded::begin_update(&args.dir).map_err(crate::flags::not_out)?;
    let session = Session::open(&args.dir)?;
    let outcome = session.step(&request, staging.dir())?;
    if !args.no_report {
        pilc_report::write_report(staging.dir())?;
    }
    let dir = staging.commit()?;
    crate::out::say(&table::header());
    for r in &outcome.records {
        crate::out::say(&table::row(r));
    }
    for r in &outcome.records {
        for w in &r.warnings {
            eprintln!("warning: trial {} {}: {w}", r.trial, r.method.name());
        }
    }
    for n in &outcome.notes {
        eprintln!("note: {n}");
    }
    let methods: Vec<Method> = outcome.records.iter().map(|r| r.method).collect();
    crate::out::say(&format!(
        "learned trial {}; trial {} ({}): run {}",
        outcome.next_trial - 1,
        outcome.next_trial,
        outcome.next_reference,
        methods
            .iter()
            .map(|&m| dir
                .join(feedforward_rel(outcome.next_trial, m))
                .display()
                .to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    Ok(())
}
