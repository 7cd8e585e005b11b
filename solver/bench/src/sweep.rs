//! `pilc sweep` of 1000 Case 1 runs through the FMU against 1000 times the trial loop of one
//! serial run.

use std::cell::RefCell;
use std::path::Path;
use std::time::Instant;

use pilc::config::Config;
use pilc::plant::{FmuFile, FmuLog};
use pilc::sweep::{Sweep, SweepPlant, SweepSpec};

use crate::measure::{load_average, median};
use crate::runs::serial_run;
use crate::table::{ms, row};
use crate::{io_error, BenchError};

/// The wall time [s] of a sweep of `runs` Case 1 runs (each with its own T_c, so each sets the
/// parameters of its worker's instance again) on `threads` threads, as `pilc sweep` runs it,
/// rows written into `dir`.
fn sweep_time(fmu: &Path, dir: &Path, runs: usize, threads: usize) -> Result<f64, BenchError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let spec_path = dir.join("sweep.toml");
    std::fs::write(
        &spec_path,
        format!("case = 1\n[vary]\nT_c = {{ from = 2.4, to = 4.0, count = {runs} }}\n"),
    )
    .map_err(io_error(&spec_path))?;
    let sweep = Sweep::new(&SweepSpec::from_file(&spec_path)?)?;
    let plants = SweepPlant::fmu(fmu, &sweep.base.plant, FmuLog::Problems)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let out = dir.join("out");
    let t0 = Instant::now();
    let record = pool
        .install(|| sweep.execute(&out, None, false, &plants, &Default::default(), &|_, _| {}))?;
    let t = t0.elapsed().as_secs_f64();
    let results = out.join("results.csv");
    let table = std::fs::read_to_string(&results).map_err(io_error(&results))?;
    let ok_rows = table.lines().filter(|l| l.contains(",ok,")).count();
    if !record.complete || ok_rows != runs * sweep.methods.len() {
        return Err(BenchError::SweepRows {
            rows: ok_rows,
            expected: runs * 3,
        });
    }
    Ok(t)
}

/// The sweep's row of the table: `pilc sweep` of 1000 Case 1 runs through the FMU on every
/// core, beside 1000 x the trial loop of one `pilc run --jobs 1` (median of 9 before and 9
/// after); and 100 runs on one thread, the sweep's own cost per run without two threads
/// sharing a busy machine.
pub fn sweep_runs(
    out: &mut String,
    config: &Config,
    fmu: &Path,
    tmp: &Path,
    threads: usize,
) -> Result<(), BenchError> {
    const RUNS: usize = 1000;
    const SERIAL_RUNS: usize = 100;
    let file = FmuFile::open(fmu, &config.plant)?;
    let mut plant = file.instantiate(config.trial_length, FmuLog::Problems)?;
    let err = RefCell::new(None);
    let mut loops = Vec::new();
    let mut anchor = |loops: &mut Vec<f64>| {
        let mut once = serial_run(config, &mut plant, &err);
        for _ in 0..9 {
            let t0 = Instant::now();
            once();
            loops.push(t0.elapsed().as_secs_f64());
        }
    };
    anchor(&mut loops);
    let load = load_average();
    let t_sweep = sweep_time(fmu, &tmp.join("sweep"), RUNS, threads)?;
    let t_serial = sweep_time(fmu, &tmp.join("sweep-serial"), SERIAL_RUNS, 1)?;
    anchor(&mut loops);
    if let Some(e) = err.into_inner() {
        return Err(e);
    }
    let t_loop = median(loops);
    let per_run = t_sweep / RUNS as f64;
    let per_serial = t_serial / SERIAL_RUNS as f64;
    row(
        out,
        [
            &format!("{RUNS} Case 1 runs through the FMU (pilc sweep)"),
            &format!(
                "{t_sweep:.1} s on {threads} threads, {} per run (load average {load} before); \
                 on 1 thread {} per run",
                ms(per_run),
                ms(per_serial)
            ),
            &format!(
                "{RUNS} x the trial loop of one `pilc run --jobs 1`: {:.1} s ({} per run)",
                RUNS as f64 * t_loop,
                ms(t_loop)
            ),
            &format!(
                "{:.2}x the anchor; per run on 1 thread {:.2}x the trial loop ({:.2}x on each of \
                 {threads})",
                per_run / t_loop,
                per_serial / t_loop,
                per_run * threads as f64 / t_loop
            ),
            "<= 60 s; per run <= 1.2x",
        ],
    );
    Ok(())
}
