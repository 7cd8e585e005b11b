//! `pilc identify`: the paper's Section 2 on the plant (frequency response and rigid model,
//! rolling friction), written whole into `--out` like a run folder: `identified.json`,
//! `nominal.toml`, the CSVs, Fig. 4 and Fig. 5 and `report.html`.

use std::path::PathBuf;

use clap::Args;

use pilc::config::Config;
use pilc::identify::Identification;
use pilc::identify::{identify, longest_experiment, write_identification};
use pilc::plant::{EmbeddedPlant, FmuPlant, Plant};
use pilc::run_folder::{write_atomic, StopReason};

use crate::interrupt::{self, Guarded, Interrupted};
use crate::run::{packaged_fmu, PlantKind};
use crate::Failure;

#[derive(Args)]
pub struct IdentifyArgs {
    /// Plant FMU (FMI 2.0 or 3.0 co-simulation); its variables are mapped by the config's [plant].
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// TOML file: [nominal] is the prior model the identification controller is designed on,
    /// [plant] maps and sets the FMU's variables, [design] ts the sample time, [identify] the
    /// experiments.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Which plant to use; by default the FMU (--fmu, or the one packaged beside this pilc)
    /// when there is one, else the embedded model.
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Output folder. It must not exist yet, unless --overwrite.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing output folder (whole, once the new one is written).
    #[arg(long)]
    overwrite: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

fn open_plant(
    args: &IdentifyArgs,
    config: &Config,
    stop_time: f64,
) -> Result<Box<dyn Plant>, Failure> {
    let fmu = match (args.plant, &args.fmu) {
        (Some(PlantKind::Embedded), Some(_)) => {
            return Err(
                "--plant embedded and --fmu contradict each other: the embedded model uses no FMU"
                    .into(),
            );
        }
        (Some(PlantKind::Embedded), None) => None,
        (_, Some(path)) => Some(path.clone()),
        (kind, None) => match packaged_fmu().filter(|p| p.is_file()) {
            Some(p) => Some(p),
            None if kind == Some(PlantKind::Fmu) => {
                return Err(format!(
                    "--plant fmu: no --fmu given and no FMU packaged at {}",
                    packaged_fmu().unwrap_or_default().display()
                )
                .into());
            }
            None => {
                eprintln!("note: no --fmu given and no FMU packaged: using the embedded model");
                None
            }
        },
    };
    Ok(match fmu {
        Some(path) => Box::new(FmuPlant::load(&path, &config.plant, stop_time)?),
        None => Box::new(EmbeddedPlant::new(&config.plant)?),
    })
}

pub fn cmd_identify(args: &IdentifyArgs) -> Result<(), Failure> {
    let say = |line: &str| {
        if !args.quiet {
            crate::out::say(line)
        }
    };
    let config = match &args.config {
        Some(p) => Config::from_file(p)?,
        None => Config::default(),
    };
    let settings = config.identify.clone();
    settings.validate(config.design.ts)?;
    let staging = Guarded::begin(&args.out, args.overwrite)?;
    let mut plant = open_plant(
        args,
        &config,
        longest_experiment(&settings, config.design.ts),
    )?;
    say(&format!("== identify: plant {}", plant.describe()));
    let mut run = identify(plant.as_mut(), &config, &settings, &interrupt::STOP, say)?;
    for w in &run.summary.warnings {
        eprintln!("warning: {w}");
    }
    // A signal after the last experiment: everything is kept, and identified.json says so.
    late_interrupt(&mut run.summary);
    write_identification(staging.dir(), &run)?;
    pilc_report::identify::write_identify_report(staging.dir(), &run)?;
    // One while the files were written: identified.json says so too.
    let dir = staging.commit_with(|tmp| {
        if late_interrupt(&mut run.summary) {
            let path = tmp.join("identified.json");
            write_atomic(&path, run.summary.to_json().as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
        Ok(())
    })?;
    say(&format!("wrote {}", dir.display()));
    match (&run.summary.stopped, &run.summary.error) {
        (Some(StopReason::Interrupted), Some(e)) => Err(Interrupted(format!(
            "identify: {e}; what was measured is in {}",
            dir.display()
        ))
        .into()),
        (_, Some(e)) => Err(format!(
            "identification stopped early: {e}; what was measured and identified is in {}",
            dir.display()
        )
        .into()),
        _ => Ok(()),
    }
}

/// Records in `summary` a signal that came after the last experiment (none stopped it):
/// whether it did so now.
fn late_interrupt(summary: &mut Identification) -> bool {
    interrupt::STOP.load(std::sync::atomic::Ordering::SeqCst)
        && summary.mark_interrupted_after_last_experiment()
}
