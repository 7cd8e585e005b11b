//! Ctrl-C and SIGTERM. The first stops a run after its current trial (the run then writes what
//! finished, report included); a second stops at once. Either way no temporary file or folder
//! is left, and the process says how it ended once.
//!
//! How: what the command has on disk ([`Disk`]) changes only under one lock: a staging folder
//! begun ([`Guarded::begin`]), committed or dropped, a report's scratch folders registered. A
//! stop at once takes that lock, then [`pilc::run_folder::WRITE_GATE`] (no file is half-written
//! while it is held, none is started after), removes what is being written and exits. `main`
//! takes the lock for good before it reports the command's outcome ([`outcome`]), so the two
//! never both speak, and a stop at once never removes what a failing command is still reading.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use pilc::run_folder::{RunFolderError, Staging, WRITE_GATE};

use crate::Failure;

/// Set by the first signal: stop after the current trial.
pub static STOP: AtomicBool = AtomicBool::new(false);
/// The first signal already stops at once (commands without trials).
static IMMEDIATE: AtomicBool = AtomicBool::new(false);
static SIGNALS: AtomicUsize = AtomicUsize::new(0);

/// Exit status after an interrupt (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

/// What the command has on disk, as a stop at once must know it.
struct Disk {
    /// Folders and files being written: a stop at once removes them.
    writing: Vec<PathBuf>,
    /// The command's output is in place: a stop at once lets the command say so.
    written: bool,
    /// What a stop at once says it leaves, when nothing is in place.
    left: &'static str,
    /// Files the command wrote whole ([`write_file`]): a stop at once keeps them and names them.
    files: Vec<PathBuf>,
}

static DISK: Mutex<Disk> = Mutex::new(Disk {
    writing: Vec::new(),
    written: false,
    left: "this run wrote nothing",
    files: Vec::new(),
});

fn disk() -> MutexGuard<'static, Disk> {
    DISK.lock().unwrap_or_else(|e| e.into_inner())
}

/// How a run was cut short by a signal, for the exit status.
#[derive(Debug)]
pub struct Interrupted(pub String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// Installs the handler (once, first thing in `main`).
pub fn install() {
    // Fails only if a handler is already installed, which this binary never does twice.
    let _ = ctrlc::set_handler(on_signal);
}

/// From now on the first signal already stops at once (a command without trials).
pub fn stop_at_once() {
    IMMEDIATE.store(true, Ordering::SeqCst);
}

/// What a stop at once says it leaves when no output of the command is in place yet (the
/// default: `this run wrote nothing`).
pub fn set_left_on_stop(left: &'static str) {
    disk().left = left;
}

fn on_signal() {
    let n = SIGNALS.fetch_add(1, Ordering::SeqCst);
    STOP.store(true, Ordering::SeqCst);
    if n == 0 && !IMMEDIATE.load(Ordering::SeqCst) {
        eprintln!(
            "\ninterrupt: stopping after the current trial and writing what finished \
             (interrupt again to stop at once, writing nothing)"
        );
        return;
    }
    // Waits while the disk changes; forever once `main` reports the outcome.
    let disk = disk();
    if disk.written && disk.writing.is_empty() {
        // The output is in place; the command only has left to say so (and a next case of
        // `pilc run` does not start: STOP is set).
        return;
    }
    // No file is half-written while the gate is held, and none is started after.
    let _gate = WRITE_GATE.write().unwrap_or_else(|e| e.into_inner());
    for p in &disk.writing {
        remove(p);
    }
    if disk.files.is_empty() {
        eprintln!("\ninterrupted: stopped at once; {}", disk.left);
    } else {
        let files: Vec<String> = disk.files.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "\ninterrupted: stopped at once, after it wrote {}",
            files.join(" and ")
        );
    }
    std::process::exit(i32::from(EXIT_INTERRUPTED));
}

fn remove(p: &Path) {
    if p.is_dir() {
        let _ = std::fs::remove_dir_all(p);
    } else {
        let _ = std::fs::remove_file(p);
    }
}

/// From here on `main` alone says how the process ended: a signal no longer stops it (it has
/// nothing left to do but say so). Call it once, after the command returned.
pub fn outcome() {
    std::mem::forget(disk());
}

/// [`pilc::run_folder::write_atomic`] under the lock a stop at once takes: the file is in
/// place whole or not at all, and a stop at once after it says it was written.
pub fn write_file(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut disk = disk();
    pilc::run_folder::write_atomic(path, bytes)?;
    disk.files.push(path.to_path_buf());
    Ok(())
}

/// Registers paths a stop at once removes until [`release`] (a report's scratch folders).
pub fn guard(paths: &[PathBuf]) {
    disk().writing.extend_from_slice(paths);
}

/// The paths [`guard`] registered are gone or in place (a report is written).
pub fn release(paths: &[PathBuf]) {
    let mut disk = disk();
    disk.writing.retain(|p| !paths.contains(p));
    disk.written |= disk.writing.is_empty();
}

/// A [`Staging`] folder that a stop at once removes, begun and committed under the lock of
/// what is on disk.
pub struct Guarded(Option<Staging>);

impl Guarded {
    /// [`Staging::begin`], unless a signal came already (then nothing is made).
    pub fn begin(dest: &Path, overwrite: bool) -> Result<Self, Failure> {
        Self::start(dest, || Staging::begin(dest, overwrite))
    }

    /// [`Staging::begin_update`] (a session's next version).
    pub fn begin_update(dest: &Path) -> Result<Self, Failure> {
        Self::start(dest, || Staging::begin_update(dest))
    }

    fn start(
        dest: &Path,
        make: impl FnOnce() -> Result<Staging, RunFolderError>,
    ) -> Result<Self, Failure> {
        let mut disk = disk();
        if STOP.load(Ordering::SeqCst) {
            return Err(Interrupted(format!(
                "{}: interrupted before it was begun; nothing written",
                dest.display()
            ))
            .into());
        }
        let staging = make()?;
        disk.writing.extend(staging.cleanup_paths());
        Ok(Self(Some(staging)))
    }

    fn staging(&self) -> &Staging {
        self.0
            .as_ref()
            .expect("a Guarded holds its staging until committed")
    }

    /// The folder to write into.
    pub fn dir(&self) -> &Path {
        self.staging().dir()
    }

    /// [`Staging::commit`]: puts the folder in place.
    pub fn commit(self) -> Result<PathBuf, Failure> {
        self.commit_with(|_| Ok(()))
    }

    /// Runs `last` on the staging folder, then commits it, both under the lock a stop at once
    /// takes: what `last` sees is what is put in place.
    pub fn commit_with(
        mut self,
        last: impl FnOnce(&Path) -> Result<(), Failure>,
    ) -> Result<PathBuf, Failure> {
        let mut disk = disk();
        let staging = self.0.take().expect("committed once");
        let paths = staging.cleanup_paths();
        let result = match last(staging.dir()) {
            Ok(()) => staging.commit().map_err(Failure::from),
            // Dropped here, under the lock: the staging folder goes.
            Err(e) => Err(e),
        };
        disk.writing.retain(|p| !paths.contains(p));
        disk.written |= result.is_ok();
        result
    }
}

impl Drop for Guarded {
    fn drop(&mut self) {
        if let Some(staging) = self.0.take() {
            let mut disk = disk();
            let paths = staging.cleanup_paths();
            drop(staging);
            disk.writing.retain(|p| !paths.contains(p));
        }
    }
}
