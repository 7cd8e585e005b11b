//! Case 1: the trial loop through the FMU against the embedded model, serial and parallel; the
//! whole run as a process; its outputs in each signal format; the report.

use std::cell::RefCell;
use std::path::Path;

use pilc::config::Config;
use pilc::plant::{EmbeddedPlant, EmbeddedSource, FmuFile, FmuLog, FmuSource};
use pilc::run_folder::SignalFormat;
use pilc::schedule::run_parallel;

use crate::measure::{interleaved, time_median};
use crate::runs::{parallel_run, process_times, serial_run};
use crate::table::{ms, row};
use crate::{BenchError, BenchOptions};

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Case 1's rows of the table, through the FMU `fmu`, the run folders in `tmp`.
pub fn case1(
    out: &mut String,
    config: &Config,
    fmu: &Path,
    tmp: &Path,
    opts: &BenchOptions,
) -> Result<(), BenchError> {
    let file = FmuFile::open(fmu, &config.plant)?;
    let mut emb = EmbeddedPlant::new(&config.plant)?;
    let mut quiet = file.instantiate(config.trial_length, FmuLog::Problems)?;
    let mut loud = file.instantiate(config.trial_length, FmuLog::All)?;
    let err = RefCell::new(None);
    let t = interleaved(
        9,
        &mut [
            &mut serial_run(config, &mut emb, &err),
            &mut serial_run(config, &mut quiet, &err),
            &mut serial_run(config, &mut loud, &err),
        ],
    );
    let (t_emb, t_fmu, t_loud) = (t[0], t[1], t[2]);
    drop((quiet, loud));
    row(
        out,
        [
            "Case 1 trial loop through the FMU (30 trials, serial, warning/error log categories)",
            &ms(t_fmu),
            &format!("embedded model {}", ms(t_emb)),
            &format!("{:.2}x", t_fmu / t_emb),
            "<= 1.3x",
        ],
    );
    row(
        out,
        [
            "the same with every log category on (`--fmu-log`)",
            &ms(t_loud),
            &format!("warning/error categories {}", ms(t_fmu)),
            &format!("{:.2}x", t_loud / t_fmu),
            "",
        ],
    );
    let source = FmuSource {
        file: file.clone(),
        stop_time: config.trial_length,
        log: FmuLog::Problems,
    };
    let jobs = opts.cores;
    let embedded = EmbeddedSource(config.plant.clone());
    let t = interleaved(
        9,
        &mut [
            &mut parallel_run(config, &source, jobs, &err),
            &mut parallel_run(config, &embedded, jobs, &err),
        ],
    );
    let (t_par, t_par_emb) = (t[0], t[1]);
    if let Some(e) = err.into_inner() {
        return Err(e);
    }
    row(
        out,
        [
            &format!("Case 1 trial loop through the FMU, methods on {jobs} cores"),
            &ms(t_par),
            &format!(
                "serial {} (embedded on {jobs} cores: {})",
                ms(t_fmu),
                ms(t_par_emb)
            ),
            &format!("{:.2}x speed-up", t_fmu / t_par),
            "",
        ],
    );

    // Whole processes, as a user runs them.
    let dir = tmp.join("run");
    let dir_s = dir.to_string_lossy().to_string();
    let fmu_s = fmu.to_string_lossy().to_string();
    // Each run replaces the last one's folder (an existing --out is refused otherwise).
    let base = [
        "run",
        "--case",
        "1",
        "--quiet",
        "--overwrite",
        "--out",
        &dir_s,
    ];
    let variant = |extra: &[&str]| -> Vec<String> {
        let mut v = strings(&base);
        v.extend(strings(extra));
        v
    };
    let variants = [
        variant(&["--fmu", &fmu_s, "--no-report"]),
        variant(&["--plant", "embedded", "--no-report"]),
        variant(&["--fmu", &fmu_s, "--no-report", "--jobs", "1"]),
        variant(&["--fmu", &fmu_s]),
    ];
    let t = process_times(&opts.pilc, &variants, 9)?;
    row(
        out,
        [
            "whole `pilc run --case 1 --no-report` through the FMU (process wall time)",
            &ms(t[0]),
            &format!(
                "embedded {}; through the FMU with `--jobs 1` {}",
                ms(t[1]),
                ms(t[2])
            ),
            &format!("{:.2}x embedded", t[0] / t[1]),
            "<= 40 ms",
        ],
    );
    row(
        out,
        [
            "whole `pilc run --case 1` with the report",
            &ms(t[3]),
            &format!("without the report {}", ms(t[0])),
            &format!("{:.2}x", t[3] / t[0]),
            "<= 80 ms",
        ],
    );

    // The outputs of one run.
    let output = run_parallel(config, &source, jobs, |_| {}, &Default::default())?;
    // A fresh folder per format and repetition, as `pilc run` writes into a new folder (into
    // the same one, each write would also free the last one's files); a folder holds the
    // signals of one format only (the report of the CSV one refuses files its summary.json
    // does not name).
    let dir_of = |format: SignalFormat, rep: usize| tmp.join(format!("outputs-{format:?}-{rep}"));
    let out_dir = dir_of(SignalFormat::Csv, 0);
    let err = RefCell::new(None::<BenchError>);
    let write = |format: SignalFormat| {
        let (output, err) = (&output, &err);
        let mut rep = 0;
        move || {
            if let Err(e) = output.write_as(&dir_of(format, rep), format) {
                err.borrow_mut().get_or_insert(e.into());
            }
            rep += 1;
        }
    };
    let t = interleaved(
        9,
        &mut [
            &mut write(SignalFormat::Csv),
            &mut write(SignalFormat::Parquet),
            &mut write(SignalFormat::None),
        ],
    );
    let (t_csv, t_parquet, t_none) = (t[0], t[1], t[2]);
    let mut err = err.into_inner();
    let mut report = |threads| {
        let opts = pilc_report::ReportOptions {
            threads,
            ..Default::default()
        };
        time_median(5, || {
            if let Err(e) = pilc_report::write_report_with(&out_dir, &opts) {
                err = Some(e.into());
            }
        })
    };
    // The anchor: the same report drawn on one thread.
    let (t_report, t_report_1) = (report(0), report(1));
    if let Some(e) = err {
        return Err(e);
    }
    row(
        out,
        [
            "Case 1 `summary.json` + 30 trial CSVs",
            &ms(t_csv),
            &format!(
                "as Parquet {}; `summary.json` alone {}",
                ms(t_parquet),
                ms(t_none)
            ),
            &format!("{:.2}x Parquet", t_csv / t_parquet),
            "<= 15 ms",
        ],
    );
    row(
        out,
        [
            "Case 1 report (its figures as SVG and 2x PNG, and the page)",
            &ms(t_report),
            &format!(
                "on one thread {}; the run's outputs {}",
                ms(t_report_1),
                ms(t_csv)
            ),
            &format!("{:.2}x one thread", t_report / t_report_1),
            "<= 30 ms",
        ],
    );
    Ok(())
}
