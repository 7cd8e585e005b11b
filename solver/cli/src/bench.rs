//! `pilc bench`: its arguments, and the table of `pilc-bench` printed.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use crate::run::{cores, packaged_fmu};
use crate::Failure;

#[derive(Args)]
pub struct BenchArgs {
    /// Plant FMU for the Case 1 timing (default: the packaged one, if it exists).
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Measure only these parts, comma-separated (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    only: Vec<Part>,
}

/// A part of `pilc bench` (`--only`).
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Part {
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

impl From<Part> for pilc_bench::Part {
    fn from(p: Part) -> Self {
        match p {
            Part::Update => Self::Update,
            Part::Case1 => Self::Case1,
            Part::Sweep => Self::Sweep,
            Part::Long => Self::Long,
            Part::Step => Self::Step,
        }
    }
}

/// `pilc bench [--fmu PATH] [--only PARTS]`: everything through the FMU (the packaged one by
/// default); the learning update alone when there is none.
pub fn cmd_bench(args: &BenchArgs) -> Result<(), Failure> {
    let opts = pilc_bench::BenchOptions {
        fmu: args.fmu.clone().or_else(packaged_fmu).unwrap_or_default(),
        // The whole `pilc run` processes timed are this binary's.
        pilc: std::env::current_exe()?,
        parts: args.only.iter().map(|&p| p.into()).collect(),
        cores: cores(),
    };
    let table = pilc_bench::run(&opts)?;
    if table.fmu_missing {
        eprintln!(
            "note: {} not found; only the learning update was measured",
            opts.fmu.display()
        );
    }
    crate::out::say_raw(&table.markdown);
    Ok(())
}
