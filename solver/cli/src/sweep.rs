//! `pilc sweep SPEC.toml --out DIR [--shard K/N] [--resume]` and
//! `pilc sweep merge --out DIR SHARD_DIR...`: robustness studies on every core, split into shards
//! for a batch system (see examples/sweep.slurm).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use pilc::plant::FmuLog;
use pilc::sweep::{self, Shard, Sweep, SweepPlant, SweepSpec};

use crate::out::say;
use crate::run::{packaged_fmu, PlantKind};
use crate::{interrupt, Failure};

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
    /// Plant FMU (default: the one packaged beside this pilc, else the embedded model).
    #[arg(long)]
    fmu: Option<PathBuf>,
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the folders of the shards of one sweep into --out (the table one process gives).
    Merge {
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

/// The summary page `DIR/index.html` and its figures, from results.csv and sweep.json.
fn write_page(dir: &Path) -> Result<(), Failure> {
    // A stop at once leaves the old figures or the new ones, never the scratch folders.
    let scratch = pilc_report::scratch_paths(dir);
    interrupt::guard(&scratch);
    let page = pilc_report::sweep::write_sweep_page(dir)?;
    interrupt::release(&scratch);
    say(&format!(
        "wrote {} and {} figure files",
        page.html.display(),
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
        return write_page(dir);
    }
    let (Some(spec_path), Some(dir)) = (&args.spec, &args.out) else {
        unreachable!("clap requires SPEC and --out without a subcommand")
    };
    let spec = SweepSpec::from_file(spec_path)?;
    let sweep = Sweep::new(&spec)?;
    let plant = match fmu_of(args)? {
        Some(path) => SweepPlant::fmu(&path, &sweep.base.plant, FmuLog::Problems)?,
        None => SweepPlant::Embedded,
    };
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
    let already = if args.resume {
        sweep.finished_in(dir, args.shard)
    } else {
        0
    };
    if args.resume {
        say(&format!(
            "resuming {}: {already} of {runs} runs already done",
            dir.display()
        ));
    }
    let bar = (!args.quiet && std::io::IsTerminal::is_terminal(&std::io::stderr())).then(|| {
        let b = ProgressBar::new((runs - already) as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:30} run {pos}/{len} {elapsed} (eta {eta})")
                .expect("valid template"),
        );
        b
    });
    if args.threads == Some(0) {
        return Err("--threads must be at least 1".into());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()?;
    let progress = |done: usize, _total: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    };
    // Each finished run's rows are written as it finishes, and stay.
    interrupt::set_left_on_stop("the finished runs are kept (--resume goes on)");
    let record = pool.install(|| {
        sweep.execute(
            dir,
            args.shard,
            args.resume,
            &plant,
            &interrupt::STOP,
            &progress,
        )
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
    write_page(dir)?;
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
