//! Long trials: N = 1e6, 3 methods x 2 trials through the FMU, with each signal format.

use std::path::Path;
use std::time::Instant;

use pilc::config::Config;
use pilc::plant::{FmuFile, FmuLog, FmuSource};
use pilc::run_folder::SignalFormat;
use pilc::schedule::run_parallel;

use crate::measure::{folder_size, peak_rss, reset_peak_rss};
use crate::table::{mb, row};
use crate::BenchError;

/// The long trials' rows of the table: per signal format, the wall time and peak memory of the
/// run and its outputs (written into `tmp`), in this process, the methods on `jobs` workers.
pub fn long_trials(
    out: &mut String,
    fmu: &Path,
    tmp: &Path,
    jobs: usize,
) -> Result<(), BenchError> {
    let config = Config::from_toml(include_str!("../../../examples/long.toml"))?;
    let source = FmuSource {
        file: FmuFile::open(fmu, &config.plant)?,
        stop_time: config.trial_length,
        log: FmuLog::Problems,
    };
    let mut measured = Vec::new();
    for (name, format) in [
        ("none", SignalFormat::None),
        ("parquet", SignalFormat::Parquet),
        ("csv", SignalFormat::Csv),
    ] {
        let dir = tmp.join(format!("long-{name}"));
        let reset = reset_peak_rss();
        let t0 = Instant::now();
        let output = run_parallel(&config, &source, jobs, |_| {}, &Default::default())?;
        let t_run = t0.elapsed().as_secs_f64();
        output.write_as(&dir, format)?;
        let t_all = t0.elapsed().as_secs_f64();
        drop(output);
        let size: u64 = folder_size(&dir);
        let _ = std::fs::remove_dir_all(&dir);
        measured.push((name, t_run, t_all, reset.then(peak_rss).flatten(), size));
    }
    for (name, t_run, t_all, peak, size) in &measured {
        row(
            out,
            [
                &format!(
                    "N = 1e6 (1000 s trials), 3 methods x 2 trials through the FMU, `--signals {name}`"
                ),
                &format!("{t_all:.2} s, {}", peak.map_or("?".into(), mb)),
                &format!("trials alone {t_run:.2} s; files {}", mb(*size)),
                &format!("{:.2}x the trials", t_all / t_run),
                "<= 3 s, <= 600 MB",
            ],
        );
    }
    Ok(())
}
