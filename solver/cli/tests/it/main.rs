//! The integration tests of the `pilc` binary, in one test binary: errors and the basic commands
//! ([`cli`]), the C export ([`export_c`]), a failing FMU ([`fmu_faults`]), loading FMUs
//! ([`fmu_load`]), the help texts against the README ([`help_text`]), identification
//! ([`identify`]), signals once the output is written ([`late_signals`]), messages that name what was typed ([`messages`]), the README's commands
//! ([`readme_commands`]), the report ([`report`]),
//! deploying from a run folder ([`run_folder_deploy`]), the run folder under refusals, pipes and
//! signals ([`run_integrity`], [`signal_timing`]), learning sessions ([`session`]), signal
//! formats and the FMU log ([`signals_and_logs`]) and sweeps ([`sweep`], [`sweep_flags`]).

mod cli;
mod export_c;
mod fmu_faults;
mod fmu_load;
mod help_text;
mod identify;
mod late_signals;
mod messages;
mod readme_commands;
mod report;
mod run_folder_deploy;
mod run_integrity;
mod session;
mod signal_timing;
mod signals_and_logs;
mod sweep;
mod sweep_flags;

#[path = "../../../pilc/tests/it/common.rs"]
mod common;

use std::path::Path;
use std::process::{Command, Output};

/// The `pilc` binary under test, to be run in `dir`.
fn pilc_in(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pilc"));
    c.current_dir(dir);
    c
}

/// `pilc ARGS` run in `dir` to its end.
fn pilc(dir: &Path, args: &[&str]) -> Output {
    pilc_in(dir).args(args).output().expect("pilc runs")
}

/// What the command wrote on standard error.
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fails unless the command succeeded.
fn assert_ok(o: &Output) {
    assert!(o.status.success(), "pilc failed: {}", stderr(o));
}

/// `o`, once [`assert_ok`] passed.
fn ok(o: Output) -> Output {
    assert_ok(&o);
    o
}

/// Fails unless the command failed with exactly one `error:` line containing `needle`.
fn assert_error(o: &Output, needle: &str) {
    let err = stderr(o);
    assert!(!o.status.success(), "expected failure: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(lines.len(), 1, "one error line: {err}");
    assert!(lines[0].contains(needle), "`{needle}` not in {}", lines[0]);
}

/// Sends signal `sig` to the child process `pid`.
fn signal(pid: u32, sig: libc::c_int) {
    // SAFETY: kill(2) with the pid of our own live child and a valid signal number.
    let rc = unsafe { libc::kill(pid as libc::pid_t, sig) };
    assert_eq!(rc, 0, "kill");
}
