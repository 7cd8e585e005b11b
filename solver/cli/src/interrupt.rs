//! Ctrl-C and SIGTERM. The first stops a run after its current trial (the run then writes what
//! finished, report included); a second stops at once. Either way no temporary file or folder
//! is left: files are written under [`pilc::run_folder::WRITE_GATE`], which the second signal
//! takes before it removes the staging folder and exits.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use pilc::run_folder::WRITE_GATE;

/// Set by the first signal: stop after the current trial.
pub static STOP: AtomicBool = AtomicBool::new(false);
/// The first signal already stops at once (commands without trials).
static IMMEDIATE: AtomicBool = AtomicBool::new(false);
static SIGNALS: AtomicUsize = AtomicUsize::new(0);
/// Folders and files to remove when stopping at once.
static CLEANUP: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Exit status after an interrupt (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

/// Installs the handler (once, first thing in `main`).
pub fn install() {
    // Fails only if a handler is already installed, which this binary never does twice.
    let _ = ctrlc::set_handler(on_signal);
}

/// From now on the first signal already stops at once (a command without trials).
pub fn stop_at_once() {
    IMMEDIATE.store(true, Ordering::SeqCst);
}

fn on_signal() {
    let n = SIGNALS.fetch_add(1, Ordering::SeqCst);
    if n == 0 && !IMMEDIATE.load(Ordering::SeqCst) {
        STOP.store(true, Ordering::SeqCst);
        eprintln!(
            "\ninterrupt: stopping after the current trial and writing what finished \
             (interrupt again to stop at once, writing nothing)"
        );
        return;
    }
    // No file is half-written while the gate is held, and none is started after.
    let _gate = WRITE_GATE.write().unwrap_or_else(|e| e.into_inner());
    let paths = CLEANUP.lock().unwrap_or_else(|e| e.into_inner()).clone();
    for p in paths {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(&p);
        } else {
            let _ = std::fs::remove_file(&p);
        }
    }
    eprintln!("\ninterrupted: stopped at once; this run wrote nothing");
    std::process::exit(i32::from(EXIT_INTERRUPTED));
}

/// Registers paths to remove if the process is stopped at once.
pub fn guard(paths: impl IntoIterator<Item = PathBuf>) {
    CLEANUP
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .extend(paths);
}

/// Forgets the registered paths (the run is in place).
pub fn release() {
    CLEANUP.lock().unwrap_or_else(|e| e.into_inner()).clear();
}
